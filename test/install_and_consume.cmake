# ctest script (test_install_consumer): installs the build into a fresh prefix, then configures,
# builds and runs examples/consumer against it, as a user of the installed package would.
# Arguments: -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... [-DCONSUMER_STATIC=ON]
foreach(variable BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${variable})
    message(FATAL_ERROR "${variable} is not set")
  endif()
endforeach()
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "failed (${result}): ${command}")
  endif()
endfunction()
file(REMOVE_RECURSE ${WORK_DIR})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
foreach(file lib/cmake/isomatch/isomatchConfig.cmake lib/cmake/isomatch/isomatchConfigVersion.cmake
        lib/libisomatch.a lib/libisomatch.so include/isomatch/descriptors.h bin/isomatch libexec/isomatch/isomatch)
  if(NOT EXISTS ${WORK_DIR}/prefix/${file})
    message(FATAL_ERROR "the installation lacks ${file}")
  endif()
endforeach()
set(launcher "")
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CCACHE_PROGRAM})
endif()
if(NOT DEFINED CONSUMER_STATIC)
  set(CONSUMER_STATIC OFF)
endif()
# Only the prefix is given: CGAL, Eigen, Boost and TBB must be found by isomatchConfig.cmake.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCONSUMER_STATIC=${CONSUMER_STATIC} ${launcher})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
run(${WORK_DIR}/prefix/bin/isomatch --help)  # the installed launcher finds the installed tool
