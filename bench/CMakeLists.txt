add_executable(rigtransfer-make-sample-markers make_sample_markers.cpp)
target_link_libraries(rigtransfer-make-sample-markers PRIVATE rigtransfer_core)
rt_warnings(rigtransfer-make-sample-markers)
