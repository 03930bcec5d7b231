# Result statistics (summaries, Welch comparisons) and run-folder files.
find_package(Boost 1.74 REQUIRED)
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

add_library(results STATIC src/stats.cpp src/run_files.cpp)
target_include_directories(results PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(results PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE Boost::headers OpenSSL::Crypto wabench_warnings)
