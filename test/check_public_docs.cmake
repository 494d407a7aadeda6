# The reference documentation of the public headers must build without a Doxygen warning:
# doc/Doxyfile on include/isomatch without internal/, each undocumented member, broken reference
# or incomplete parameter list a failure. Per-function \param lists are not demanded where a
# function's prose names its arguments (WARN_NO_PARAMDOC = NO), but a list, once started, must be
# complete (WARN_IF_INCOMPLETE_DOC).
#   cmake -DDOXYGEN=... -DSOURCE_DIR=... -DWORK_DIR=... -P check_public_docs.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
file(READ "${SOURCE_DIR}/doc/Doxyfile" doxyfile)
string(APPEND doxyfile "
OUTPUT_DIRECTORY = ${WORK_DIR}
EXCLUDE = include/isomatch/internal
GENERATE_HTML = NO
GENERATE_XML = YES
WARN_NO_PARAMDOC = NO
WARN_LOGFILE = ${WORK_DIR}/warnings.log
")
file(WRITE "${WORK_DIR}/Doxyfile" "${doxyfile}")
execute_process(COMMAND "${DOXYGEN}" "${WORK_DIR}/Doxyfile" WORKING_DIRECTORY "${SOURCE_DIR}"
                RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "doxygen failed (exit status ${status})")
endif()
file(READ "${WORK_DIR}/warnings.log" warnings)
if(NOT warnings STREQUAL "")
  message(FATAL_ERROR "Doxygen warnings on the public headers:\n${warnings}")
endif()
message(STATUS "public headers: no Doxygen warning")
