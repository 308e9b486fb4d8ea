# libFuzzer targets (scripts/fuzz.sh runs them; configure with the `fuzz` preset). Each target
# feeds its input to one reader of hostile input (fuzz/README.md).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TALUS_FUZZ needs clang (libFuzzer): configure with the `fuzz` preset")
endif()

# The readers and what they need, as a library of their own: talus_lib's sources without those
# no reader calls (the runners, outputs, measurements), which take most of the time
# of a sanitized build. Its flags are talus_lib's, plus coverage for libFuzzer
# (-fsanitize=fuzzer-no-link). Link errors after a change mean a reader now needs a file this
# list leaves out: take it off the list.
set(TALUS_FUZZ_SOURCES ${TALUS_SOURCES})
list(FILTER TALUS_FUZZ_SOURCES EXCLUDE REGEX
     "/src/(scenario/(runner|flume_run)|io/(vtk|csv_writer)|analysis/[a-z_]+)\\.cpp$")
add_library(talus_fuzz_lib STATIC ${TALUS_FUZZ_SOURCES})
foreach(prop COMPILE_DEFINITIONS COMPILE_OPTIONS INCLUDE_DIRECTORIES LINK_OPTIONS LINK_LIBRARIES)
  foreach(p ${prop} INTERFACE_${prop})
    get_target_property(value talus_lib ${p})
    if(value)
      set_property(TARGET talus_fuzz_lib PROPERTY ${p} "${value}")
    endif()
  endforeach()
endforeach()
target_compile_options(talus_fuzz_lib PRIVATE -fsanitize=fuzzer-no-link)
# The pair-force loop is compiled for four SIMD targets; under the sanitizers and coverage that one
# file takes some 6 minutes here (15 s without). No reader runs it (the checkpoint target steps
# through it after a load, where a bad index would show in the instrumented loaders and lists),
# so it is built plainly.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/contact/pair_forces.cpp
                            PROPERTIES COMPILE_OPTIONS -fno-sanitize=all)

set(TALUS_FUZZ_TARGETS fuzz_config fuzz_particle_csv fuzz_stl fuzz_checkpoint fuzz_report fuzz_study)
foreach(target ${TALUS_FUZZ_TARGETS})
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE talus_fuzz_lib)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE TALUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()
add_custom_target(fuzz_all DEPENDS ${TALUS_FUZZ_TARGETS})
