// The named parameters of isomatch, as an X-list: ISOMATCH_add_named_parameter(tag type, tag, function).
// Included several times by isomatch/parameters.h (no include guard, like CGAL's own list).
// Defaults live next to the functions that read them and are documented there.

// Every descriptor parameter (internal/descriptor_parameter_list.h) is a named parameter of the
// same name; random_seed is CGAL's own (CGAL::parameters::random_seed) and is not declared again.
#define ISOMATCH_descriptor_parameter_origin_ISOMATCH(name) ISOMATCH_add_named_parameter(name##_t, name, name)
#define ISOMATCH_descriptor_parameter_origin_CGAL(name)
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  ISOMATCH_descriptor_parameter_origin_##origin(name)
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
#undef ISOMATCH_descriptor_parameter_origin_CGAL
#undef ISOMATCH_descriptor_parameter_origin_ISOMATCH

// Laplace-Beltrami eigensolver (spectrum.h)
ISOMATCH_add_named_parameter(number_of_eigenvalues_t, number_of_eigenvalues, number_of_eigenvalues)
ISOMATCH_add_named_parameter(eigensolver_tolerance_t, eigensolver_tolerance, eigensolver_tolerance)
ISOMATCH_add_named_parameter(eigensolver_max_iterations_t, eigensolver_max_iterations, eigensolver_max_iterations)

// eSIG (esig_geodesics.h)
ISOMATCH_add_named_parameter(vertex_links_t, vertex_links, vertex_links)

// Mesh input (mesh_io.h)
ISOMATCH_add_named_parameter(keep_all_components_t, keep_all_components, keep_all_components)
ISOMATCH_add_named_parameter(strict_t, strict, strict)

// Parallelism: number of threads a stage may use (0 = all cores).
ISOMATCH_add_named_parameter(number_of_threads_t, number_of_threads, number_of_threads)
