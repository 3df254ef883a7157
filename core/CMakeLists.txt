# rigtransfer_core: the whole pipeline without Qt.  Each module lists its own sources in
# <module>/sources.cmake (appending to RT_CORE_SOURCES).
set(RT_CORE_SOURCES progress.cpp)
foreach(module mesh io markers correspondence rig project pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
  endif()
endforeach()

add_library(rigtransfer_core STATIC ${RT_CORE_SOURCES})
target_include_directories(rigtransfer_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rigtransfer_core PUBLIC Eigen3::Eigen PRIVATE assimp::assimp CGAL::CGAL Ceres::ceres)
target_compile_definitions(rigtransfer_core PUBLIC RT_VERSION="${PROJECT_VERSION}")
rt_warnings(rigtransfer_core)
