cmake_minimum_required(VERSION 3.25)
project(armtrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

option(ARMTRACK_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(ARMTRACK_BUILD_TESTS "Build the tests" ON)
option(ARMTRACK_BUILD_BENCH "Build the benchmarks" ON)
option(ARMTRACK_BUILD_EXAMPLES "Build the example programs (examples/)" ON)
# Sanitizer and fuzzing builds (docs/testing.md; scripts/sanitize drives them): a separate build
# tree with clang. ARMTRACK_SANITIZE = "address,undefined" or "thread"; ARMTRACK_FUZZ adds
# libFuzzer coverage to every target and builds the fuzz targets in fuzz/.
set(ARMTRACK_SANITIZE "" CACHE STRING "Sanitizers for every target (address,undefined | thread)")
option(ARMTRACK_FUZZ "Build the libFuzzer targets (clang; fuzz/)" OFF)
# ON: the build registers the sanitizer and fuzz runs as ctest tests (labels sanitize, fuzz),
# each building its own clang tree (docs/testing.md). Off by default until their cost in CI has
# been measured; scripts/sanitize runs them by hand.
option(ARMTRACK_SANITIZER_TESTS "Register the sanitizer and fuzz runs as tests" OFF)
if(ARMTRACK_SANITIZE)
  add_compile_options(-fsanitize=${ARMTRACK_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ARMTRACK_SANITIZE})
endif()
if(ARMTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ARMTRACK_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# One place for the warning set; every armtrack target links this interface target.
add_library(armtrack_warnings INTERFACE)
target_compile_options(armtrack_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough
  $<$<BOOL:${ARMTRACK_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict/-Wstringop-overflow on std::string concatenation at -O2/-O3
  # (GCC bug 105329); the warnings stay on for other compilers.
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)

# Larger reference data for benchmarks (all BROAD trials), fetched by scripts/fetch-data; optional.
# The default tests read only tests/data/, which is part of the repository.
set(ARMTRACK_DATA_DIR "${PROJECT_SOURCE_DIR}/data" CACHE PATH "Fetched reference data (scripts/fetch-data)")

# armtrack_module(NAME DEPS...) — one static library per folder of src/armtrack, sources globbed.
function(armtrack_module name)
  file(GLOB _srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  if(_srcs)
    add_library(armtrack_${name} STATIC ${_srcs})
    target_include_directories(armtrack_${name} PUBLIC "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(armtrack_${name} PUBLIC ${ARGN} PRIVATE armtrack_warnings)
  else()
    add_library(armtrack_${name} INTERFACE)
    target_include_directories(armtrack_${name} INTERFACE "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(armtrack_${name} INTERFACE ${ARGN})
  endif()
  add_library(armtrack::${name} ALIAS armtrack_${name})
endfunction()

add_subdirectory(src/armtrack)
if(ARMTRACK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# `cmake --install` (binary, viewer, docs, systemd unit) and `cpack -G DEB`: packaging/CMakeLists.txt.
add_subdirectory(packaging)

if(ARMTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ARMTRACK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(ARMTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()
