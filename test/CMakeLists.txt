# One executable per suite (test_<stage>.cpp), so a CGAL-heavy suite compiles in parallel
# with the others and a failure names its stage.
file(GLOB ISOMATCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
set(ISOMATCH_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder holding tosca/ (tests that need real meshes skip without it)")
foreach(source ${ISOMATCH_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  if(name STREQUAL "test_tool_benchmark" AND NOT TARGET isomatch_benchmark)
    continue()  # the benchmark is not built (ISOMATCH_BUILD_BENCHMARK=OFF)
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE isomatch Boost::unit_test_framework)
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK
    ISOMATCH_SHARED_DATA="${ISOMATCH_SHARED_DATA}"
    ISOMATCH_TOOL="$<TARGET_FILE:isomatch_launcher_build>")
  if(name MATCHES "^test_tool_")
    add_dependencies(${name} isomatch_launcher_build)  # these run the built tool
  endif()
  if(name STREQUAL "test_tool_benchmark")
    add_dependencies(${name} isomatch_benchmark)
    target_compile_definitions(${name} PRIVATE ISOMATCH_BENCHMARK="$<TARGET_FILE:isomatch_benchmark>")
  endif()
  if(name STREQUAL "test_packed_database" AND TARGET isomatch_scale_benchmark)
    add_dependencies(${name} isomatch_scale_benchmark)  # --check FILE: the exit code of a damaged file
    target_compile_definitions(${name} PRIVATE ISOMATCH_SCALE_BENCHMARK="$<TARGET_FILE:isomatch_scale_benchmark>")
  endif()
  set(selection)
  if(ISOMATCH_SANITIZE AND (name STREQUAL "test_shape_generators" OR name STREQUAL "test_tool_benchmark"))
    # Instrumented, meshing synthetic databases with CGAL's surface mesher takes over ten minutes
    # (the 42 shapes of the default database, the 14 of the benchmark's synthetic run, the four
    # small databases of the determinism case); the generator and benchmark code of those cases
    # also runs in the other cases, so the sanitizer job leaves them out (CI time).
    set(selection "--run_test=!@synthetic_database_meshing")
  endif()
  add_test(NAME ${name} COMMAND ${name} --log_level=test_suite ${selection})
endforeach()

# The installed package as a user sees it: install into a temporary prefix, build and run
# examples/consumer against it (not in sanitizer builds: their libraries need the sanitizer
# runtime in every program that links them).
if(NOT ISOMATCH_SANITIZE AND NOT ISOMATCH_FUZZ)
  add_test(NAME test_install_consumer COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
endif()

# The public headers' documentation builds without a Doxygen warning (check_public_docs.cmake).
find_program(ISOMATCH_DOXYGEN doxygen)
if(ISOMATCH_DOXYGEN AND NOT ISOMATCH_SANITIZE AND NOT ISOMATCH_FUZZ)
  add_test(NAME doc_public_headers COMMAND ${CMAKE_COMMAND} -DDOXYGEN=${ISOMATCH_DOXYGEN}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/doc_check
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_public_docs.cmake)
elseif(NOT ISOMATCH_DOXYGEN)
  message(STATUS "doxygen not found: the documentation check (test doc_public_headers) is left out")
endif()
