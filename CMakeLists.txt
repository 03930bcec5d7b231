cmake_minimum_required(VERSION 3.22)
project(wabench VERSION 0.1.0 LANGUAGES CXX)

# Release unless the caller chose; executables in build/bin.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# -Werror is on in CI (the CI environment variable is set there) and on request elsewhere.
if(DEFINED ENV{CI})
  set(WABENCH_WERROR_DEFAULT ON)
else()
  set(WABENCH_WERROR_DEFAULT OFF)
endif()
option(WABENCH_WERROR "Treat compiler warnings as errors" ${WABENCH_WERROR_DEFAULT})
option(WABENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WABENCH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_library(wabench_warnings INTERFACE)
target_compile_options(wabench_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
                       -Wconversion -Wsign-conversion -Wdouble-promotion
                       -Wformat=2 -Wimplicit-fallthrough)
if(WABENCH_WERROR)
  target_compile_options(wabench_warnings INTERFACE -Werror)
endif()

if(WABENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(valijson REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(GTest REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
if(WABENCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(controller)
add_subdirectory(robot)
add_subdirectory(harness)

enable_testing()
add_subdirectory(tests)
