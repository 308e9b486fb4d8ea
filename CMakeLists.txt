cmake_minimum_required(VERSION 3.25)
project(talus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TALUS_WERROR "Treat warnings as errors" OFF)
option(TALUS_NATIVE "Tune for the build machine (-march=native): the binary may not start on another CPU" OFF)
option(TALUS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TALUS_BUILD_TESTS "Build the test suite" ON)
option(TALUS_BUILD_BENCH "Build Google Benchmark micro-benchmarks" ON)
option(TALUS_MPI "Build the MPI domain decomposition (mpirun -np N talus run ...; on when MPI is found)" ON)
option(TALUS_FUZZ "Build the libFuzzer targets of fuzz/ (clang; scripts/fuzz.sh runs them)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(hwy REQUIRED)
# xxHash (checkpoint checksums): Debian libxxhash-dev ships no CMake package
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)

set(TALUS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TALUS_WERROR)
  list(APPEND TALUS_WARNINGS -Werror)
endif()

if(TALUS_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found: talus is built without domain decomposition (TALUS_MPI off)")
    set(TALUS_MPI OFF)
  endif()
endif()

file(GLOB_RECURSE TALUS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
if(NOT TALUS_MPI)
  list(FILTER TALUS_SOURCES EXCLUDE REGEX ".*/src/domain/comm_mpi\\.cpp$")
endif()
add_library(talus_lib STATIC ${TALUS_SOURCES})
if(TALUS_MPI)
  target_link_libraries(talus_lib PUBLIC MPI::MPI_CXX)
  target_compile_definitions(talus_lib PUBLIC TALUS_HAVE_MPI)
endif()
target_include_directories(talus_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_include_directories(talus_lib SYSTEM PRIVATE ${XXHASH_INCLUDE_DIR})
target_compile_options(talus_lib PRIVATE ${TALUS_WARNINGS})
# One binary for every CPU of its architecture: the vector loops are compiled for each SIMD
# target (Google Highway: AVX-512, AVX2, NEON and one lane) and the best one the CPU has runs
# (core/simd.hpp). SSSE3 and SSE4 add nothing over one lane for doubles without FMA; SVE's
# sizeless vectors cannot be held in the law's structs (NEON serves ARM). Every target is compiled
# even where the baseline has a better one, so that tests can compare each with one lane.
target_compile_definitions(talus_lib PUBLIC
  TALUS_VERSION="${PROJECT_VERSION}"
  HWY_COMPILE_ALL_ATTAINABLE
  "HWY_DISABLED_TARGETS=(HWY_SSSE3|HWY_SSE4|HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128)")
# The same bits on every CPU: no multiply-add contraction anywhere. The compiler would fuse
# a * b + c where the target has FMA (not on baseline x86-64, always on ARMv8) and choose where
# differently for each target; the fused operations talus wants are written out (std::fma,
# core/simd-inl.hpp's fma).
target_compile_options(talus_lib PUBLIC -ffp-contract=off)
if(TALUS_NATIVE)
  # (Highway 1.0.3 cannot compile its dispatch when the baseline is AVX-512 with VNNI/VBMI2, as
  # -march=native gives on Ice Lake and Zen 4 or later, unless that target is wanted too)
  target_compile_options(talus_lib PUBLIC -march=native)
  target_compile_definitions(talus_lib PUBLIC HWY_WANT_AVX3_DL)
endif()
if(TALUS_SANITIZE)
  # (-Wmaybe-uninitialized: GCC 12 reports false positives inside the standard library once the
  # sanitizers' checks are inlined)
  target_compile_options(talus_lib PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(talus_lib PUBLIC -Wno-maybe-uninitialized)  # (clang has no such warning)
  endif()
  target_link_options(talus_lib PUBLIC -fsanitize=address,undefined)
endif()
target_link_libraries(talus_lib PUBLIC OpenMP::OpenMP_CXX hwy::hwy fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                      PRIVATE ${XXHASH_LIBRARY})

add_executable(talus apps/talus/main.cpp)
target_compile_options(talus PRIVATE ${TALUS_WARNINGS})
target_link_libraries(talus PRIVATE talus_lib CLI11::CLI11)

if(TALUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TALUS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TALUS_FUZZ)
  add_subdirectory(fuzz)
endif()
