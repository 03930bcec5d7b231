wabench_add_test(test_trace test_trace.cpp test_trace_recorder.cpp test_run_files.cpp)
target_link_libraries(test_trace PRIVATE trace)
target_compile_definitions(test_trace PRIVATE WABENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/results")

# libFuzzer entry point over the strict trace reader (Clang only, with WABENCH_FUZZ as the RTDE
# parser's): it compiles the trace sources itself so they get the fuzzer's instrumentation.
if(WABENCH_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_trace_reader fuzz_trace_reader.cpp ${PROJECT_SOURCE_DIR}/robot/trace/src/csv.cpp
                 ${PROJECT_SOURCE_DIR}/robot/trace/src/trace_schema.cpp
                 ${PROJECT_SOURCE_DIR}/robot/trace/src/trace_reader.cpp)
  # The controller's headers only: the trace code uses its inline field lists, not its sources.
  target_include_directories(fuzz_trace_reader PRIVATE ${PROJECT_SOURCE_DIR}/robot/trace/include
                             ${PROJECT_SOURCE_DIR}/controller/include)
  set(_trace_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer -g)
  target_compile_options(fuzz_trace_reader PRIVATE ${_trace_fuzz_flags})
  target_link_options(fuzz_trace_reader PRIVATE ${_trace_fuzz_flags})
  target_link_libraries(fuzz_trace_reader PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
                        fmt::fmt wabench_warnings)
endif()
