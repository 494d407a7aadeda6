# The Python package `isomatch`: the compiled module isomatch._isomatch (pybind11, linked to the
# static, position-independent libisomatch.a, so it needs no other isomatch file at run time) and
# the pure-Python files of python/isomatch/, assembled in <build>/python/isomatch so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import isomatch"
# works from the build tree. Installed into ISOMATCH_PYTHON_INSTALL_DIR.
pybind11_add_module(isomatch_python MODULE bindings_module.cpp bindings_mesh.cpp bindings_descriptors.cpp)
target_link_libraries(isomatch_python PRIVATE isomatch)
target_compile_definitions(isomatch_python PRIVATE ISOMATCH_VERSION="${PROJECT_VERSION}")
set(ISOMATCH_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/isomatch)
set_target_properties(isomatch_python PROPERTIES OUTPUT_NAME _isomatch
  LIBRARY_OUTPUT_DIRECTORY ${ISOMATCH_PYTHON_PACKAGE_DIR})

# The pure-Python part, copied next to the module at build time (edits reach the build tree).
file(GLOB ISOMATCH_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/isomatch/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/isomatch/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/isomatch/py.typed)
set(copied "")
foreach(file ${ISOMATCH_PYTHON_FILES})
  get_filename_component(name ${file} NAME)
  add_custom_command(OUTPUT ${ISOMATCH_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy ${file} ${ISOMATCH_PYTHON_PACKAGE_DIR}/${name} DEPENDS ${file})
  list(APPEND copied ${ISOMATCH_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(isomatch_python_files ALL DEPENDS ${copied})
add_dependencies(isomatch_python isomatch_python_files)

# Debian's interpreter looks in /usr/local/lib/python3.X/dist-packages for a /usr/local prefix.
set(ISOMATCH_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the isomatch package, relative to the prefix")
install(TARGETS isomatch_python LIBRARY DESTINATION ${ISOMATCH_PYTHON_INSTALL_DIR}/isomatch)
install(FILES ${ISOMATCH_PYTHON_FILES} DESTINATION ${ISOMATCH_PYTHON_INSTALL_DIR}/isomatch)

if(ISOMATCH_BUILD_TESTS)
  # One ctest test per pytest file (they run in parallel), from the build tree, with the tool for
  # the round trips through it.
  file(GLOB ISOMATCH_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${ISOMATCH_PYTHON_TESTS})
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME python_${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ISOMATCH_TOOL=$<TARGET_FILE:isomatch_launcher_build>;ISOMATCH_SHARED_DATA=${ISOMATCH_SHARED_DATA}")
  endforeach()
endif()
