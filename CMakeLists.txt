cmake_minimum_required(VERSION 3.25)
project(rocksweep VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROCKSWEEP_WERROR "Treat warnings as errors" ON)
option(ROCKSWEEP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROCKSWEEP_ENABLE_MPI "Build the Open MPI master-worker transport" ON)
option(ROCKSWEEP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ROCKSWEEP_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
# Unity build: each target's sources are compiled in batches of 8, so nlohmann/json, GoogleTest and
# Eigen are parsed and their templates instantiated once per batch instead of once per file (the
# clean build's CPU time, docs/HARDENING.md "CI time"). -DCMAKE_UNITY_BUILD=OFF builds file by file.
# Sources with their own compile options (the -O3 step loop, engine/CMakeLists.txt) stay alone.
set(CMAKE_UNITY_BUILD ON CACHE BOOL "Compile each target's sources in batches (unity build)")

include(cmake/warnings.cmake)
include(cmake/embed_schemas.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(valijson REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(SQLiteCpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_library(VOROPP_LIBRARY NAMES voro++ REQUIRED)
find_path(VOROPP_INCLUDE_DIR NAMES voro++/voro++.hh REQUIRED)
if(ROCKSWEEP_ENABLE_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
endif()

if(ROCKSWEEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 + ASan reports false -Wmaybe-uninitialized inside std::regex/std::function (valijson).
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ROCKSWEEP_FUZZ)
  # Coverage instrumentation for every library the harnesses reach (docs/HARDENING.md).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

rocksweep_embed_schemas(${CMAKE_CURRENT_SOURCE_DIR}/schemas)

add_subdirectory(common)
add_subdirectory(engine)
add_subdirectory(sweep)
add_subdirectory(results)
add_subdirectory(studies)
add_subdirectory(cli)
add_subdirectory(bench)  # benchmark driver (bench/run_vs_liggghts.sh)
if(ROCKSWEEP_FUZZ)
  add_subdirectory(fuzz)
endif()

if(ROCKSWEEP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
