cmake_minimum_required(VERSION 3.20)
project(prime_workbench VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PRIME_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PRIME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(PRIME_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer harnesses (fuzz/, scripts/fuzz.sh): everything gets coverage instrumentation and
# ASan + UBSan; only the harnesses link the fuzzer's main.
option(PRIME_FUZZ "Build the libFuzzer harnesses in fuzz/ with ASan + UBSan (clang only)" OFF)
if(PRIME_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PRIME_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14); scripts/fuzz.sh sets it")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Libraries exactly as ../shared/STACK.md measured them on this machine kind.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNAPPY REQUIRED IMPORTED_TARGET snappy)
pkg_check_modules(ZSTD IMPORTED_TARGET libzstd)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# Reply compression with measured settings (web/compression.h); the decoder for its tests.
pkg_check_modules(BROTLIENC REQUIRED IMPORTED_TARGET libbrotlienc)
pkg_check_modules(BROTLIDEC REQUIRED IMPORTED_TARGET libbrotlidec)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(Torch 1.13 REQUIRED)
# Well-kept libraries instead of home-made ones (see README, Dependencies).
find_package(pugixml 1.13 REQUIRED)                                 # XML: CommonRoad, Lanelet2 OSM
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)  # Lanelet2's UTM projection
find_package(Freetype REQUIRED)                                     # figure text in PNGs
find_package(CLI11 2.1 CONFIG REQUIRED)                             # the command line

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(engine)
add_subdirectory(renderer)
add_subdirectory(pipeline)
add_subdirectory(web)
add_subdirectory(cli)

option(PRIME_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
if(PRIME_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(PRIME_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# The fuzz harnesses: libFuzzer programs with PRIME_FUZZ, regression replays under ctest otherwise.
if(PRIME_BUILD_TESTS OR PRIME_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
