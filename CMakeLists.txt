cmake_minimum_required(VERSION 3.20)
project(RigTransfer VERSION 0.1.0 LANGUAGES C CXX)  # C: VTK's config needs MPI::MPI_C

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RT_BUILD_GUI "Build the Qt6/VTK desktop application" ON)
option(RT_BUILD_TESTS "Build the Qt Test suites" ON)
option(RT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(RT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
find_package(Ceres REQUIRED)
find_package(Qt6 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent Test)

function(rt_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

add_subdirectory(core)
add_executable(rigtransfer-cli app/cli_main.cpp
  app/cli_transfer.cpp
  app/cli_correspond.cpp
  app/cli_suggest.cpp)
target_link_libraries(rigtransfer-cli PRIVATE rigtransfer_core)
rt_warnings(rigtransfer-cli)

if(RT_BUILD_GUI)
  find_package(VTK REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonColor FiltersCore FiltersSources FiltersGeneral
    RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle IOImage)
  add_subdirectory(ui)
  add_executable(rigtransfer app/gui_main.cpp)
  target_link_libraries(rigtransfer PRIVATE rigtransfer_ui)
  rt_warnings(rigtransfer)
  add_executable(rigtransfer-bench-viewport bench/bench_viewport.cpp)
  target_link_libraries(rigtransfer-bench-viewport PRIVATE rigtransfer_ui)
  target_compile_definitions(rigtransfer-bench-viewport PRIVATE RT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/resources/samples")
  rt_warnings(rigtransfer-bench-viewport)
  add_executable(rigtransfer-bench-compose bench/bench_compose.cpp)
  target_link_libraries(rigtransfer-bench-compose PRIVATE rigtransfer_ui)
  rt_warnings(rigtransfer-bench-compose)
endif()

if(RT_BUILD_TESTS)
  enable_testing()
  include(cmake/RtTest.cmake)
  add_subdirectory(tests)
endif()

include(GNUInstallDirs)
install(TARGETS rigtransfer-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(RT_BUILD_GUI)
  install(TARGETS rigtransfer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
add_subdirectory(packaging)

option(RT_BUILD_BENCH "Build the benchmark and sample-data tools (not run by ctest)" ON)
if(RT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

add_executable(rigtransfer-make-targets tools/make_targets.cpp tools/test_set.cpp)
target_link_libraries(rigtransfer-make-targets PRIVATE rigtransfer_core)
rt_warnings(rigtransfer-make-targets)
add_executable(rigtransfer-turn-case tools/turn_case.cpp)
target_link_libraries(rigtransfer-turn-case PRIVATE rigtransfer_core)
rt_warnings(rigtransfer-turn-case)
