cmake_minimum_required(VERSION 3.25)
project(talus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TALUS_WERROR "Treat warnings as errors" OFF)
option(TALUS_NATIVE "Tune for the build machine (-march=native)" ON)
option(TALUS_BUILD_TESTS "Build the test suite" ON)
option(TALUS_BUILD_BENCH "Build Google Benchmark micro-benchmarks" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

set(TALUS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TALUS_WERROR)
  list(APPEND TALUS_WARNINGS -Werror)
endif()

file(GLOB_RECURSE TALUS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
add_library(talus_lib STATIC ${TALUS_SOURCES})
target_include_directories(talus_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(talus_lib PRIVATE ${TALUS_WARNINGS})
# The pair loop's one-pair-at-a-time and eight-lane paths give the same bits
# (contact/hooke_lanes.hpp) only if neither contracts a multiply and an add into one rounding:
# GCC does so by default, even in ISO mode, and chooses where differently for the two.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/contact/pair_forces.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_definitions(talus_lib PUBLIC TALUS_VERSION="${PROJECT_VERSION}")
if(TALUS_NATIVE)
  target_compile_options(talus_lib PUBLIC -march=native)
endif()
target_link_libraries(talus_lib PUBLIC OpenMP::OpenMP_CXX fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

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
