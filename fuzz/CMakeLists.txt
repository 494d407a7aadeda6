# libFuzzer targets of the readers (ISOMATCH_FUZZ=ON, Clang only), their seed corpora and
# keyword dictionaries. fuzz/run_fuzzers.sh runs them; see fuzz/README.md.
if(CMAKE_VERSION VERSION_LESS 3.18)
  message(FATAL_ERROR "ISOMATCH_FUZZ needs CMake 3.18 or later (set_source_files_properties(DIRECTORY))")
endif()

# libFuzzer's coverage feedback, only in the sources of the readers (with the CGAL readers and
# the mesh validation they instantiate): the rest of the library, and the sanitizer test suite
# linked to it, run without the cost of the instrumentation.
file(GLOB ISOMATCH_READER_SOURCES ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
set_source_files_properties(
  ${PROJECT_SOURCE_DIR}/src/mesh_io.cpp ${ISOMATCH_READER_SOURCES} ${PROJECT_SOURCE_DIR}/src/descriptors.cpp
  ${PROJECT_SOURCE_DIR}/src/csv.cpp ${PROJECT_SOURCE_DIR}/src/retrieval_evaluation.cpp
  DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)

# The seed corpora are written at build time from the project's shape generators, so that no
# binary file is committed and the seeds follow the writers.
add_executable(isomatch_fuzz_seeds make_seeds.cpp)
target_link_libraries(isomatch_fuzz_seeds PRIVATE isomatch)
set(ISOMATCH_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_custom_command(OUTPUT ${ISOMATCH_FUZZ_SEEDS}/stamp
  COMMAND ${CMAKE_COMMAND} -E remove_directory ${ISOMATCH_FUZZ_SEEDS}
  COMMAND isomatch_fuzz_seeds ${ISOMATCH_FUZZ_SEEDS}
  COMMAND ${CMAKE_COMMAND} -E touch ${ISOMATCH_FUZZ_SEEDS}/stamp
  DEPENDS isomatch_fuzz_seeds
  COMMENT "Writing the fuzz seed corpora")
add_custom_target(isomatch_fuzz_seed_corpora ALL DEPENDS ${ISOMATCH_FUZZ_SEEDS}/stamp)

# fuzz_<name>: one reader. Each target also runs once over its seeds as a ctest test, so the
# sanitizer test suite replays the corpus without fuzzing.
function(isomatch_add_fuzzer name source)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE isomatch)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_${name} isomatch_fuzz_seed_corpora)
  add_test(NAME fuzz_${name}_seeds COMMAND fuzz_${name} -runs=0 ${ISOMATCH_FUZZ_SEEDS}/${name})
endfunction()

foreach(format off ply obj stl xyz)  # xyz: .xyz point clouds (and .pts, the same reader)
  isomatch_add_fuzzer(${format} fuzz_mesh.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE ISOMATCH_FUZZ_EXTENSION=".${format}")
endforeach()
isomatch_add_fuzzer(compressed fuzz_mesh.cpp)  # .off.xz and .off.gz, by the input's magic bytes
isomatch_add_fuzzer(isod fuzz_isod.cpp)
isomatch_add_fuzzer(csv fuzz_csv.cpp)
