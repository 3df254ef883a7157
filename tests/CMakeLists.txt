add_library(rt_test_support STATIC support/shapes.cpp)
target_link_libraries(rt_test_support PUBLIC rigtransfer_core Qt6::Test)
target_include_directories(rt_test_support PUBLIC ${PROJECT_SOURCE_DIR})

rt_add_test(test_model core/test_model.cpp LABELS core)
rt_add_test(test_io core/test_io.cpp LABELS core)
rt_add_test(test_cli cli/test_cli.cpp LABELS cli)
add_dependencies(test_cli rigtransfer-cli)


if(RT_BUILD_GUI)
  rt_add_test(test_ui ui/test_ui.cpp LABELS ui LINK rigtransfer_ui XVFB)
  rt_add_test(test_render ui/test_render.cpp LABELS render LINK rigtransfer_ui XVFB)
endif()
rt_add_test(test_project ui/test_project.cpp LABELS core)
rt_add_test(test_candidates core/test_candidates.cpp LABELS core)
rt_add_test(test_correspondence core/test_correspondence.cpp LABELS core)
rt_add_test(test_cli_correspond cli/test_cli_correspond.cpp LABELS cli)
add_dependencies(test_cli_correspond rigtransfer-cli)
