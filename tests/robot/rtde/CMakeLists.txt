# Tests of the RTDE library, layer by layer, plus a loopback fake controller for the client.
find_package(Threads REQUIRED)

wabench_add_test(test_rtde
  test_byte_io.cpp
  test_field_type.cpp
  test_fields.cpp
  test_packages.cpp
  test_recipe.cpp
  test_framing.cpp
  test_socket.cpp
  test_client.cpp
  fake_controller.cpp
)
target_link_libraries(test_rtde PRIVATE rtde Threads::Threads)

# libFuzzer entry point over the framer and every decoder. Clang only; it compiles the rtde
# sources itself so the parsers get the fuzzer's coverage instrumentation.
option(WABENCH_FUZZ "Build the libFuzzer target fuzz_rtde_parser (Clang only)" OFF)
if(WABENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "WABENCH_FUZZ needs Clang (libFuzzer); fuzz_rtde_parser is not built with "
                    "${CMAKE_CXX_COMPILER_ID}")
  else()
    get_target_property(_rtde_sources rtde SOURCES)
    get_target_property(_rtde_dir rtde SOURCE_DIR)
    list(TRANSFORM _rtde_sources PREPEND "${_rtde_dir}/")
    add_executable(fuzz_rtde_parser fuzz_rtde_parser.cpp ${_rtde_sources})
    target_include_directories(fuzz_rtde_parser PRIVATE
                               $<TARGET_PROPERTY:rtde,INTERFACE_INCLUDE_DIRECTORIES>)
    set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
    target_compile_options(fuzz_rtde_parser PRIVATE ${_fuzz_flags})
    target_link_options(fuzz_rtde_parser PRIVATE ${_fuzz_flags})
    target_link_libraries(fuzz_rtde_parser PRIVATE Threads::Threads wabench_warnings)
  endif()
endif()
