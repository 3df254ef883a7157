# rt_add_test(name source... LABELS l... [LINK lib...] [TIMEOUT s] [XVFB] [BASE_ONLY])
# Tests link rigtransfer_core, or with BASE_ONLY just rigtransfer_base (model, I/O, skinning).
# One Qt Test executable per module, registered with CTest.  XVFB runs it under `xvfb-run -a`
# (VTK and Qt widgets need an X display).
function(rt_add_test name)
  cmake_parse_arguments(T "XVFB;BASE_ONLY" "TIMEOUT" "LABELS;LINK" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE Qt6::Test rt_test_support ${T_LINK})
  if(NOT T_BASE_ONLY)
    target_link_libraries(${name} PRIVATE rigtransfer_core)
  endif()
  target_compile_definitions(${name} PRIVATE
    RT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    RT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/resources/samples"
    RT_CLI_PATH="$<TARGET_FILE:rigtransfer-cli>"
    RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  rt_warnings(${name})
  if(T_XVFB)
    add_test(NAME ${name} COMMAND xvfb-run -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:${name}>)
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()
