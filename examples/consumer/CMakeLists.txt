# A project of its own that uses an installed isomatch:
#   cmake --install build --prefix /opt/isomatch
#   cmake -S examples/consumer -B consumer-build -DCMAKE_PREFIX_PATH=/opt/isomatch
#   cmake --build consumer-build && consumer-build/consumer
cmake_minimum_required(VERSION 3.16)
project(isomatch_consumer LANGUAGES CXX)

find_package(isomatch 0.2 REQUIRED)

add_executable(consumer consumer.cpp)
# isomatch::isomatch is the shared library; isomatch::isomatch_static links libisomatch.a.
option(CONSUMER_STATIC "Link isomatch::isomatch_static instead of isomatch::isomatch" OFF)
if(CONSUMER_STATIC)
  target_link_libraries(consumer PRIVATE isomatch::isomatch_static)
else()
  target_link_libraries(consumer PRIVATE isomatch::isomatch)
endif()
