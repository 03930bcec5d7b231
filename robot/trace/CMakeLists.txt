# Result-file primitives (exact CSV numbers, whole-row writes) and the trace schema shared by the
# simulator and the hardware runner.
add_library(trace STATIC src/csv.cpp src/trace_schema.cpp)
target_include_directories(trace PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trace PUBLIC controller PRIVATE wabench_warnings)
