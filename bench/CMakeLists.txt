find_package(benchmark REQUIRED)
file(GLOB TALUS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(TALUS_BENCH_SOURCES)
  add_executable(talus_bench ${TALUS_BENCH_SOURCES})
  target_compile_options(talus_bench PRIVATE ${TALUS_WARNINGS})
  # tests/support/configs.hpp: the benchmark beds' configuration, built like the tests' ones.
  target_include_directories(talus_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(talus_bench PRIVATE talus_lib benchmark::benchmark benchmark::benchmark_main)
endif()
