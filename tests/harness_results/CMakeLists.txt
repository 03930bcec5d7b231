wabench_add_test(test_results test_stats.cpp)
target_link_libraries(test_results PRIVATE results)
