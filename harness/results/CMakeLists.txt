# Result statistics (summaries, Welch comparisons); the run-folder files are robot/trace's.
find_package(Boost 1.74 REQUIRED)

add_library(results STATIC src/stats.cpp)
target_include_directories(results PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(results PUBLIC nlohmann_json::nlohmann_json trace
                      PRIVATE Boost::headers wabench_warnings)
