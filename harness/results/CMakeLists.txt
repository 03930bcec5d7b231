# Result statistics (summaries, Welch comparisons) and run-folder writers.
find_package(Boost 1.74 REQUIRED)
add_library(results STATIC src/stats.cpp)
target_include_directories(results PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(results PRIVATE Boost::headers wabench_warnings)
