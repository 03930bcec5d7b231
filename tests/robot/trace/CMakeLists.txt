wabench_add_test(test_trace test_trace.cpp test_trace_recorder.cpp test_run_files.cpp)
target_link_libraries(test_trace PRIVATE trace)
target_compile_definitions(test_trace PRIVATE WABENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/results")
