find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per folder (tests/core -> talus_tests_core, ...), mirroring src/.
file(GLOB TALUS_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${TALUS_TEST_DIRS})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(name ${dir} NAME)
  if(name STREQUAL "mpi")  # a tool run under mpirun by its script, below
    continue()
  endif()
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT sources)
    continue()
  endif()
  set(target talus_tests_${name})
  add_executable(${target} ${sources})
  target_compile_options(${target} PRIVATE ${TALUS_WARNINGS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE talus_lib GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    TALUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    TALUS_BINARY="$<TARGET_FILE:talus>")
  add_dependencies(${target} talus)
  gtest_discover_tests(${target} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()

# Script-level tests (CLI end to end, VTK read back through VTK's own reader).
file(GLOB TALUS_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_*.sh)
foreach(script ${TALUS_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME script.${name} COMMAND bash ${script} $<TARGET_FILE:talus> ${CMAKE_SOURCE_DIR})
  set_tests_properties(script.${name} PROPERTIES TIMEOUT 900)
endforeach()

# Shell tests beside a layer's unit tests (tests/study/test_slurm.sh: a study on a one-node Slurm).
file(GLOB TALUS_LAYER_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.sh)
list(FILTER TALUS_LAYER_SCRIPT_TESTS EXCLUDE REGEX "/(scripts|mpi)/test_[^/]*\\.sh$")
foreach(script ${TALUS_LAYER_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  get_filename_component(dir ${script} DIRECTORY)
  get_filename_component(layer ${dir} NAME)
  add_test(NAME ${layer}.${name} COMMAND bash ${script} $<TARGET_FILE:talus> ${CMAKE_SOURCE_DIR})
  set_tests_properties(${layer}.${name} PROPERTIES TIMEOUT 600)
endforeach()

# The include graph against the layer order (docs/ARCHITECTURE.md, "Layers").
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layers.IncludeGraph COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_layers.py ${CMAKE_SOURCE_DIR})
# No function in src/ or apps/ longer than 80 lines (docs/ARCHITECTURE.md, "Layers").
add_test(NAME style.FunctionLength
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/function_lengths.py --max 80
                 ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/apps)

# The same bits on any number of MPI ranks (tests/mpi/test_ranks.sh): a state dump run by one
# process and by mpirun on 1-4 ranks of 1 and 2 threads each, compared byte for byte.
if(TALUS_MPI)
  find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec)
  add_executable(talus_state_dump ${CMAKE_CURRENT_SOURCE_DIR}/mpi/state_dump.cpp)
  target_compile_options(talus_state_dump PRIVATE ${TALUS_WARNINGS})
  target_link_libraries(talus_state_dump PRIVATE talus_lib)
  file(GLOB TALUS_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.sh)
  foreach(script ${TALUS_MPI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME mpi.${name} COMMAND bash ${script} $<TARGET_FILE:talus_state_dump> $<TARGET_FILE:talus>
                                      ${CMAKE_SOURCE_DIR} ${MPIEXEC_PROGRAM})
    set_tests_properties(mpi.${name} PROPERTIES TIMEOUT 900)
  endforeach()
endif()
