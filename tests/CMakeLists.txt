add_library(rt_test_support STATIC support/shapes.cpp)
target_link_libraries(rt_test_support PUBLIC rigtransfer_base Qt6::Test)
target_include_directories(rt_test_support PUBLIC ${PROJECT_SOURCE_DIR})

rt_add_test(test_model core/test_model.cpp LABELS core BASE_ONLY)
rt_add_test(test_io core/test_io.cpp LABELS core BASE_ONLY)
rt_add_test(test_robustness core/test_robustness.cpp LABELS core robust BASE_ONLY)
rt_add_test(test_cli cli/test_cli.cpp LABELS cli)
add_dependencies(test_cli rigtransfer-cli)


add_test(NAME test_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/test_package.sh ${PROJECT_BINARY_DIR})
set_tests_properties(test_package PROPERTIES LABELS "packaging" TIMEOUT 600 RUN_SERIAL TRUE)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME test_doc_examples COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_doc_examples.py
         $<TARGET_FILE:rigtransfer-cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(test_doc_examples PROPERTIES LABELS "cli;docs" TIMEOUT 900)
rt_add_test(test_candidates core/test_candidates.cpp LABELS core)
rt_add_test(test_correspondence core/test_correspondence.cpp LABELS core)
rt_add_test(test_transfer core/test_transfer.cpp LABELS core)
rt_add_test(test_cli_transfer cli/test_cli_transfer.cpp LABELS cli)
add_dependencies(test_cli_transfer rigtransfer-cli)
rt_add_test(test_cli_correspond cli/test_cli_correspond.cpp LABELS cli)
add_dependencies(test_cli_correspond rigtransfer-cli)
