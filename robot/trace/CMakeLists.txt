# Result-file primitives (exact CSV numbers, whole-row writes, run-folder files: atomic JSON, the
# config hash, the folder lock, the build identity) and the trace schema shared by the simulator
# and the hardware runner, and the recorder that writes it off the real-time thread.
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)

# Program version: project version plus the git description at configure time.
execute_process(COMMAND git describe --always --dirty --abbrev=10
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE WABENCH_GIT_DESCRIBE
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(WABENCH_GIT_DESCRIBE)
  set(WABENCH_VERSION_STRING "${PROJECT_VERSION}+g${WABENCH_GIT_DESCRIBE}")
else()
  set(WABENCH_VERSION_STRING "${PROJECT_VERSION}")
endif()
configure_file(build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/wabench_build_info.hpp @ONLY)

add_library(trace STATIC src/csv.cpp src/trace_schema.cpp src/trace_recorder.cpp src/trace_reader.cpp
            src/run_files.cpp)
target_include_directories(trace PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(trace PUBLIC controller nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE OpenSSL::Crypto fmt::fmt wabench_warnings)
