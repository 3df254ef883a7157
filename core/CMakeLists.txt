# The core without Qt, as two static libraries:
#   rigtransfer_base  the character model with its skinning, import/export (Eigen + Assimp only)
#   rigtransfer_core  everything (adds markers, correspondence, rig transfer, project, pipeline: CGAL, Ceres)
# The split keeps the sanitizer CI variant and the hostile-input suites, which only load files, from
# compiling the CGAL/Ceres code. Each module lists its sources in <module>/sources.cmake.
set(RT_CORE_SOURCES progress.cpp)
foreach(module mesh io markers correspondence rig evaluation project pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
  endif()
endforeach()
set(base_regex "^(progress\\.cpp|mesh/|io/)")
set(RT_BASE_SOURCES ${RT_CORE_SOURCES})
list(FILTER RT_BASE_SOURCES INCLUDE REGEX "${base_regex}")
list(FILTER RT_CORE_SOURCES EXCLUDE REGEX "${base_regex}")

add_library(rigtransfer_base STATIC ${RT_BASE_SOURCES})
target_include_directories(rigtransfer_base PUBLIC ${PROJECT_SOURCE_DIR})
# Independent per-vertex work (closest-point queries, read-offs, welding) runs on every core through OpenMP
# (GCC's libgomp, with build-essential); loops write per-index results and reduce in a fixed order, so the
# output is the same whatever the thread count (tests/cli/thread_determinism.py). No omp.h: the files the
# fuzz project compiles on its own (without OpenMP) must still build.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(rigtransfer_base PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE assimp::assimp)
# Eigen would otherwise split its own products by the thread count (blocking sizes, so sums, would change).
target_compile_definitions(rigtransfer_base PUBLIC EIGEN_DONT_PARALLELIZE)
target_compile_definitions(rigtransfer_base PUBLIC RT_VERSION="${PROJECT_VERSION}")
rt_warnings(rigtransfer_base)

add_library(rigtransfer_core STATIC ${RT_CORE_SOURCES})
target_link_libraries(rigtransfer_core PUBLIC rigtransfer_base Eigen3::Eigen PRIVATE CGAL::CGAL Ceres::ceres)
rt_warnings(rigtransfer_core)
