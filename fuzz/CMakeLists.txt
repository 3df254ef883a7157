# libFuzzer harnesses for the readers of user-editable files (marker files, project files).
# A project of its own, built with clang:  CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz
# (scripts/fuzz.sh does that and runs each harness for a bounded time over its corpus).
cmake_minimum_required(VERSION 3.20)
project(RigTransferFuzz C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer): CC=clang CXX=clang++")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(top ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(flags -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g -O1)

function(rt_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${top})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE RT_VERSION="fuzz")
  target_compile_options(${name} PRIVATE ${flags})
  target_link_options(${name} PRIVATE ${flags})
endfunction()

rt_add_fuzzer(fuzz_marker_file fuzz_marker_file.cpp ${top}/core/markers/marker_io.cpp ${top}/core/mesh/tri_mesh.cpp ${top}/core/io/json_file.cpp
              ${top}/core/io/atomic_file.cpp)
rt_add_fuzzer(fuzz_project_file fuzz_project_file.cpp ${top}/core/project/project.cpp ${top}/core/io/json_file.cpp
              ${top}/core/io/atomic_file.cpp
              ${top}/core/correspondence/solver_names.cpp)
