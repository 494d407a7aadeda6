// The named parameters of isomatch, as an X-list: ISOMATCH_add_named_parameter(tag type, tag, function).
// Included several times by isomatch/parameters.h (no include guard, like CGAL's own list).
// Defaults live next to the functions that read them and are documented there.

// Laplace-Beltrami spectrum (spectrum.h)
ISOMATCH_add_named_parameter(number_of_eigenfunctions_t, number_of_eigenfunctions, number_of_eigenfunctions)
ISOMATCH_add_named_parameter(lumped_mass_t, lumped_mass, lumped_mass)
ISOMATCH_add_named_parameter(eigensolver_tolerance_t, eigensolver_tolerance, eigensolver_tolerance)
ISOMATCH_add_named_parameter(eigensolver_max_iterations_t, eigensolver_max_iterations, eigensolver_max_iterations)

// Critical points (critical_points.h)
ISOMATCH_add_named_parameter(epsilon_ratio_t, epsilon_ratio, epsilon_ratio)
ISOMATCH_add_named_parameter(critical_point_simplification_t, critical_point_simplification, critical_point_simplification)

// eSIG geodesics (esig_geodesics.h)
ISOMATCH_add_named_parameter(esig_neighbors_t, esig_neighbors, esig_neighbors)
ISOMATCH_add_named_parameter(esig_surface_points_t, esig_surface_points, esig_surface_points)
ISOMATCH_add_named_parameter(esig_use_mesh_vertices_t, esig_use_mesh_vertices, esig_use_mesh_vertices)

// Anchors and sampling (sampling.h)
ISOMATCH_add_named_parameter(anchor_threshold_samples_t, anchor_threshold_samples, anchor_threshold_samples)
ISOMATCH_add_named_parameter(chi2_threshold_t, chi2_threshold, chi2_threshold)
ISOMATCH_add_named_parameter(maximum_number_of_samples_t, maximum_number_of_samples, maximum_number_of_samples)
ISOMATCH_add_named_parameter(sampling_strategy_t, sampling_strategy, sampling_strategy)

// Descriptors (descriptors.h)
ISOMATCH_add_named_parameter(histogram_bins_t, histogram_bins, histogram_bins)
ISOMATCH_add_named_parameter(number_of_reference_points_t, number_of_reference_points, number_of_reference_points)

// Mesh input (mesh_io.h)
ISOMATCH_add_named_parameter(keep_all_components_t, keep_all_components, keep_all_components)
ISOMATCH_add_named_parameter(strict_t, strict, strict)

// (The seed of every random choice is CGAL's own `random_seed` parameter.)

// Parallelism: number of threads a stage may use (0 = all cores).
ISOMATCH_add_named_parameter(number_of_threads_t, number_of_threads, number_of_threads)
