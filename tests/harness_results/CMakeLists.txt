wabench_add_test(test_results test_stats.cpp test_run_files.cpp)
target_link_libraries(test_results PRIVATE results)

wabench_add_test(test_analysis test_grasp_friction.cpp)
target_link_libraries(test_analysis PRIVATE analysis)
