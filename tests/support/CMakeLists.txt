# Replaces global operator new/delete to count allocations; link into dedicated test binaries.
add_library(allocation_counter STATIC allocation_counter.cpp)
target_include_directories(allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(allocation_counter PRIVATE wabench_warnings)

# Header-only helpers for config tests.
add_library(config_test_support INTERFACE)
target_include_directories(config_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
