add_executable(isomatch_benchmark isomatch_benchmark.cpp shape_features.cpp report.cpp)
target_link_libraries(isomatch_benchmark PRIVATE isomatch)

# Queries at scale (issue 15): packed, memory-mapped databases of up to a million perturbed
# shapes; thin over the library (packed_database.h).
add_executable(isomatch_scale_benchmark scale_benchmark.cpp)
target_link_libraries(isomatch_scale_benchmark PRIVATE isomatch)
