add_executable(rigtransfer-make-sample-markers make_sample_markers.cpp)
target_link_libraries(rigtransfer-make-sample-markers PRIVATE rigtransfer_core)
rt_warnings(rigtransfer-make-sample-markers)

add_executable(rigtransfer-bench-corr bench_correspondence.cpp)
target_link_libraries(rigtransfer-bench-corr PRIVATE rigtransfer_core)
target_compile_definitions(rigtransfer-bench-corr PRIVATE
  RT_BENCH_SAMPLES="${PROJECT_SOURCE_DIR}/resources/samples"
  RT_BENCH_MARKERS="${PROJECT_SOURCE_DIR}/tests/data/markers")
rt_warnings(rigtransfer-bench-corr)

add_executable(rigtransfer-bench-transfer bench_transfer.cpp)
target_link_libraries(rigtransfer-bench-transfer PRIVATE rigtransfer_core)
target_compile_definitions(rigtransfer-bench-transfer PRIVATE
  RT_BENCH_SAMPLES="${PROJECT_SOURCE_DIR}/resources/samples"
  RT_BENCH_MARKERS="${PROJECT_SOURCE_DIR}/tests/data/markers"
  RT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
rt_warnings(rigtransfer-bench-transfer)

add_executable(rigtransfer-bench-suggest bench_suggest.cpp)
target_link_libraries(rigtransfer-bench-suggest PRIVATE rigtransfer_core)
target_compile_definitions(rigtransfer-bench-suggest PRIVATE RT_BENCH_SAMPLES="${PROJECT_SOURCE_DIR}/resources/samples")
rt_warnings(rigtransfer-bench-suggest)

add_executable(rigtransfer-count-strays count_strays.cpp)
target_link_libraries(rigtransfer-count-strays PRIVATE rigtransfer_core)
rt_warnings(rigtransfer-count-strays)
