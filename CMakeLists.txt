cmake_minimum_required(VERSION 3.16)
project(isomatch VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ISOMATCH_BUILD_TESTS "Build the Boost.Test suites" ON)
option(ISOMATCH_BUILD_BENCHMARK "Build isomatch_benchmark" ON)
option(ISOMATCH_NATIVE "Optimize for the build machine (-march=native)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# CGAL sets up its own flags; we only need its headers and dependencies.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams unit_test_framework)
# liblzma directly too: the OFF reader parses an xz file while it is decompressed
# (Streamed_content), which Boost.Iostreams' stream cannot do.
find_package(LibLZMA REQUIRED)
find_package(TBB QUIET CONFIG)
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)

add_library(isomatch_options INTERFACE)
target_compile_options(isomatch_options INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
# Code-generation options: also part of the installed library's interface, because Eigen's
# alignment (EIGEN_MAX_ALIGN_BYTES) follows -mavx2 and code compiled with another alignment must
# not share Eigen objects with the library.
set(ISOMATCH_CODE_OPTIONS "")
if(ISOMATCH_NATIVE)
  list(APPEND ISOMATCH_CODE_OPTIONS -march=native)
endif()
# Eigen's vectorized kernels are a large part of the spectrum and matching time;
# AVX2/FMA is on every x86-64 machine this targets, and a portable build can turn it off.
option(ISOMATCH_AVX2 "Compile with -mavx2 -mfma" ON)
if(ISOMATCH_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND ISOMATCH_CODE_OPTIONS -mavx2 -mfma)
endif()

# Sanitizers and fuzzing (fuzz/, .ci/sanitizers). ISOMATCH_FUZZ implies the sanitizers: a
# fuzzer without them misses most memory errors.
option(ISOMATCH_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ISOMATCH_FUZZ "Build the libFuzzer targets of fuzz/ (Clang only; implies ISOMATCH_SANITIZE)" OFF)
if(ISOMATCH_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ISOMATCH_FUZZ needs Clang's libFuzzer, but the compiler is ${CMAKE_CXX_COMPILER_ID}: "
                      "configure a fresh build folder with -DCMAKE_CXX_COMPILER=clang++ (or the 'fuzz' preset)")
endif()
if(ISOMATCH_SANITIZE OR ISOMATCH_FUZZ)
  set(ISOMATCH_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  list(APPEND ISOMATCH_CODE_OPTIONS ${ISOMATCH_SANITIZER_FLAGS})
  target_link_options(isomatch_options INTERFACE ${ISOMATCH_SANITIZER_FLAGS})
endif()
target_compile_options(isomatch_options INTERFACE ${ISOMATCH_CODE_OPTIONS})

# The library, compiled once as position-independent objects and linked twice: libisomatch.a
# (`isomatch`, which the tool, the benchmark, the tests and the Python module link) and
# libisomatch.so (`isomatch_shared`). Installed, they are isomatch::isomatch_static and
# isomatch::isomatch (lib/cmake/isomatch/isomatchConfig.cmake).
file(GLOB ISOMATCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
add_library(isomatch_objects OBJECT ${ISOMATCH_SOURCES})
# Without semantic interposition, -fPIC code inlines and clones the library's own functions as
# non-PIC code does (GCC otherwise assumes another library may replace any exported function).
set_target_properties(isomatch_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(isomatch_objects PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-semantic-interposition>)
target_include_directories(isomatch_objects SYSTEM PRIVATE ${SPECTRA_INCLUDE_DIR})
add_library(isomatch STATIC $<TARGET_OBJECTS:isomatch_objects>)
add_library(isomatch_shared SHARED $<TARGET_OBJECTS:isomatch_objects>)
set_target_properties(isomatch PROPERTIES EXPORT_NAME isomatch_static)
set_target_properties(isomatch_shared PROPERTIES OUTPUT_NAME isomatch EXPORT_NAME isomatch
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
add_library(isomatch::isomatch ALIAS isomatch_shared)
add_library(isomatch::isomatch_static ALIAS isomatch)
# The usage requirements, the same on the objects and on both libraries. Spectra is used in src/
# only (header-only), so it is not part of the interface.
foreach(target isomatch_objects isomatch isomatch_shared)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC CGAL::CGAL Eigen3::Eigen Boost::iostreams LibLZMA::LibLZMA
                        $<BUILD_INTERFACE:isomatch_options>)
  target_compile_options(${target} PUBLIC "$<INSTALL_INTERFACE:${ISOMATCH_CODE_OPTIONS}>")
  if(TARGET TBB::tbb)
    target_link_libraries(${target} PUBLIC TBB::tbb)
    target_compile_definitions(${target} PUBLIC ISOMATCH_HAS_TBB=1)
  endif()
  target_compile_definitions(${target} PUBLIC CGAL_DISABLE_ROUNDING_MATH_CHECK=1)
endforeach()

# The tool is libexec/isomatch/isomatch; what users run, isomatch in the build folder and
# bin/isomatch installed, is a launcher that starts it with huge pages for its heap
# (tool/launcher/isomatch_launcher.cpp). The installed launcher is built separately because its
# path to the tool differs.
file(GLOB ISOMATCH_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tool/*.cpp)
add_executable(isomatch_tool ${ISOMATCH_TOOL_SOURCES})
set_target_properties(isomatch_tool PROPERTIES OUTPUT_NAME isomatch
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/libexec/isomatch)
target_link_libraries(isomatch_tool PRIVATE isomatch)
file(RELATIVE_PATH ISOMATCH_INSTALLED_TOOL_PATH ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBEXECDIR}/isomatch/isomatch)
foreach(variant build installed)
  add_executable(isomatch_launcher_${variant} ${PROJECT_SOURCE_DIR}/tool/launcher/isomatch_launcher.cpp)
  set_target_properties(isomatch_launcher_${variant} PROPERTIES OUTPUT_NAME isomatch)
  # The C library alone: each dependency the launcher loaded would lengthen every command.
  target_link_options(isomatch_launcher_${variant} PRIVATE -Wl,--as-needed)
  target_compile_options(isomatch_launcher_${variant} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -fno-exceptions>)
  add_dependencies(isomatch_launcher_${variant} isomatch_tool)
endforeach()
target_compile_definitions(isomatch_launcher_build PRIVATE ISOMATCH_TOOL_PATH="libexec/isomatch/isomatch")
target_compile_definitions(isomatch_launcher_installed PRIVATE ISOMATCH_TOOL_PATH="${ISOMATCH_INSTALLED_TOOL_PATH}")
set_target_properties(isomatch_launcher_installed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/installed)

if(ISOMATCH_BUILD_BENCHMARK AND EXISTS ${PROJECT_SOURCE_DIR}/benchmark/CMakeLists.txt)
  add_subdirectory(benchmark)
endif()

if(ISOMATCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

if(ISOMATCH_FUZZ)
  add_subdirectory(fuzz)
endif()

# The Python module (python/), against the system interpreter: Debian's numpy is installed for
# /usr/bin/python3, and another python3 earlier on the PATH may lack it. Off in sanitizer builds
# (an instrumented module cannot be loaded by an uninstrumented interpreter).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the isomatch module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(Python3_NumPy_FOUND AND pybind11_FOUND AND NOT ISOMATCH_SANITIZE AND NOT ISOMATCH_FUZZ)
  set(ISOMATCH_PYTHON_DEFAULT ON)
else()
  set(ISOMATCH_PYTHON_DEFAULT OFF)
endif()
option(ISOMATCH_PYTHON "Build the Python module (needs pybind11 and numpy)" ${ISOMATCH_PYTHON_DEFAULT})
if(ISOMATCH_PYTHON)
  if(NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
    message(FATAL_ERROR "ISOMATCH_PYTHON needs pybind11 and numpy for ${Python3_EXECUTABLE} "
                        "(Debian: apt-get install pybind11-dev python3-dev python3-numpy)")
  endif()
  add_subdirectory(python)
endif()

# === Installation: headers, both libraries, the tool and the CMake package
# (find_package(isomatch 0.2) -> isomatch::isomatch, isomatch::isomatch_static; examples/consumer).
set(ISOMATCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/isomatch)
install(TARGETS isomatch isomatch_shared EXPORT isomatch_targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS isomatch_tool RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/isomatch)
install(TARGETS isomatch_launcher_installed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/isomatch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT isomatch_targets NAMESPACE isomatch:: FILE isomatchTargets.cmake DESTINATION ${ISOMATCH_CMAKE_DIR})
if(TARGET TBB::tbb)
  set(ISOMATCH_WITH_TBB ON)
else()
  set(ISOMATCH_WITH_TBB OFF)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/isomatchConfig.cmake.in
  ${PROJECT_BINARY_DIR}/isomatchConfig.cmake INSTALL_DESTINATION ${ISOMATCH_CMAKE_DIR})
# 0.x: a minor version may change the API, so only 0.2.* satisfies find_package(isomatch 0.2).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/isomatchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/isomatchConfig.cmake ${PROJECT_BINARY_DIR}/isomatchConfigVersion.cmake
  DESTINATION ${ISOMATCH_CMAKE_DIR})
