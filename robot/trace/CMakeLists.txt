# Result-file primitives (exact CSV numbers, whole-row writes) and the trace schema shared by the
# simulator and the hardware runner, and the recorder that writes it off the real-time thread.
find_package(Threads REQUIRED)
add_library(trace STATIC src/csv.cpp src/trace_schema.cpp src/trace_recorder.cpp)
target_include_directories(trace PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trace PUBLIC controller Threads::Threads PRIVATE wabench_warnings)
