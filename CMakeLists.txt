cmake_minimum_required(VERSION 3.16)
project(isomatch VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ISOMATCH_BUILD_TESTS "Build the Boost.Test suites" ON)
option(ISOMATCH_BUILD_BENCHMARK "Build isomatch_benchmark" ON)
option(ISOMATCH_NATIVE "Optimize for the build machine (-march=native)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# CGAL sets up its own flags; we only need its headers and dependencies.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams unit_test_framework)
find_package(TBB QUIET CONFIG)
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)

add_library(isomatch_options INTERFACE)
target_compile_options(isomatch_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>
  $<$<BOOL:${ISOMATCH_NATIVE}>:-march=native>)
# Eigen's vectorized kernels are a large part of the spectrum and matching time;
# AVX2/FMA is on every x86-64 machine this targets, and a portable build can turn it off.
option(ISOMATCH_AVX2 "Compile with -mavx2 -mfma" ON)
if(ISOMATCH_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(isomatch_options INTERFACE -mavx2 -mfma)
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
  target_compile_options(isomatch_options INTERFACE ${ISOMATCH_SANITIZER_FLAGS})
  target_link_options(isomatch_options INTERFACE ${ISOMATCH_SANITIZER_FLAGS})
endif()

file(GLOB ISOMATCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
add_library(isomatch STATIC ${ISOMATCH_SOURCES})
target_include_directories(isomatch PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(isomatch SYSTEM PUBLIC ${SPECTRA_INCLUDE_DIR})
target_link_libraries(isomatch PUBLIC CGAL::CGAL Eigen3::Eigen Boost::iostreams isomatch_options)
if(TARGET TBB::tbb)
  target_link_libraries(isomatch PUBLIC TBB::tbb)
  target_compile_definitions(isomatch PUBLIC ISOMATCH_HAS_TBB=1)
endif()
target_compile_definitions(isomatch PUBLIC CGAL_DISABLE_ROUNDING_MATH_CHECK=1)

file(GLOB ISOMATCH_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tool/*.cpp)
add_executable(isomatch_tool ${ISOMATCH_TOOL_SOURCES})
set_target_properties(isomatch_tool PROPERTIES OUTPUT_NAME isomatch)
target_link_libraries(isomatch_tool PRIVATE isomatch)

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
