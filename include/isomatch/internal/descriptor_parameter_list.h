// Every setting that changes a shape descriptor, once, as an X-list:
//
//   ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin)
//
//  - name: the one name of the parameter everywhere: the Descriptor_parameters member, the named
//    parameter (isomatch::parameters::name(v)), the key of the database manifest and of
//    Descriptor_parameters::to_string(), the Python keyword and the docs;
//  - type, default_value: the member's type and default (the paper's value where it gives one);
//  - minimum, maximum: the valid range, checked by validate_descriptor_parameters() (numbers only;
//    booleans and enumerations take every value of their type);
//  - flag: the isomatch tool's option `--flag VALUE`, VALUE in the text form of to_string(); it is
//    the name with dashes except where the tool's command-line contract fixed a shorter one before
//    this list existed (--refs, --bins, --sampling, --epsilon), which scripts use;
//  - help: one line for the tool's usage text and the documentation;
//  - origin: ISOMATCH for our own named parameters, CGAL for one CGAL already declares
//    (random_seed: the named parameter is CGAL::parameters::random_seed, read through
//    isomatch::internal_np::random_seed, which is CGAL's tag).
//
// The order is the order of the `.isod` parameter fields (doc/isod_format.md): a new parameter goes
// at the end and changes isod_format_version (a file of an older version has the first fields
// only, the others take their defaults: isod_version_1_parameters). No include guard: included with different
// definitions of the macro, as CGAL's own parameters_interface.h.

ISOMATCH_descriptor_parameter(number_of_eigenfunctions, int, 5, 2, std::numeric_limits<int>::max(), "number-of-eigenfunctions",
    "k: eigenpairs computed, including the constant one; the anchors are the extrema of eigenfunctions 2..k", ISOMATCH)
ISOMATCH_descriptor_parameter(lumped_mass, bool, false, false, true, "lumped-mass",
    "use the diagonal (lumped) mass matrix instead of the consistent one", ISOMATCH)
ISOMATCH_descriptor_parameter(critical_point_simplification, Critical_point_simplification,
    Critical_point_simplification::persistence, Critical_point_simplification::none, Critical_point_simplification::persistence,
    "critical-point-simplification", "none, paper_epsilon or persistence: how critical points are simplified", ISOMATCH)
ISOMATCH_descriptor_parameter(epsilon_ratio, double, 0.2, 0.0, std::numeric_limits<double>::max(), "epsilon",
    "epsilon of the simplification as a ratio of the largest edge variation of the field", ISOMATCH)
ISOMATCH_descriptor_parameter(esig_surface_points, std::size_t, 8000, 0, std::numeric_limits<std::size_t>::max(),
    "esig-surface-points", "points spread on the surface as eSIG nodes", ISOMATCH)
ISOMATCH_descriptor_parameter(esig_use_mesh_vertices, bool, false, false, true, "esig-use-mesh-vertices",
    "add the mesh vertices to the eSIG nodes", ISOMATCH)
ISOMATCH_descriptor_parameter(esig_neighbors, int, 5, 1, std::numeric_limits<int>::max(), "esig-neighbors",
    "nearest neighbours linked to each eSIG node", ISOMATCH)
ISOMATCH_descriptor_parameter(random_seed, std::uint64_t, 20091, 0, std::numeric_limits<std::uint64_t>::max(), "random-seed",
    "seed of every random choice (eSIG points, uniform sampling)", CGAL)
ISOMATCH_descriptor_parameter(anchor_threshold_samples, std::size_t, 100, 0, std::numeric_limits<std::size_t>::max(),
    "anchor-threshold-samples", "farthest-point samples whose smallest distance is the anchor threshold g_t (§3.2)", ISOMATCH)
ISOMATCH_descriptor_parameter(sampling_strategy, Sampling_strategy, Sampling_strategy::anchored_fps, Sampling_strategy::ours,
    Sampling_strategy::anchored_fps, "sampling",
    "ours, fps, uniform (Table 2) or anchored_fps (ours without the chi^2 test): how the sample set Q is chosen", ISOMATCH)
ISOMATCH_descriptor_parameter(chi2_threshold, double, 1e-5, std::numeric_limits<double>::lowest(),
    std::numeric_limits<double>::max(), "chi2-threshold", "chi^2 threshold of the sampling's stopping test (§3.3)", ISOMATCH)
ISOMATCH_descriptor_parameter(maximum_number_of_samples, std::size_t, 400, 2, std::numeric_limits<std::size_t>::max(),
    "maximum-number-of-samples", "cap on |Q| for ours; the number of samples for fps, uniform and anchored_fps", ISOMATCH)
ISOMATCH_descriptor_parameter(histogram_bins, int, 20, 1, 100000, "bins", "B: bins of the geodesic histograms", ISOMATCH)
ISOMATCH_descriptor_parameter(number_of_reference_points, std::size_t, 100, 1, std::numeric_limits<std::size_t>::max(),
    "refs", "r: reference points, the first r samples (fewer if Q is smaller)", ISOMATCH)
ISOMATCH_descriptor_parameter(distance, Descriptor_distance, Descriptor_distance::diffusion, Descriptor_distance::geodesic,
    Descriptor_distance::biharmonic, "distance",
    "geodesic (the paper's), diffusion or biharmonic: the distance of the PSSDs and of the reference points (Q is sampled geodesically)",
    ISOMATCH)
ISOMATCH_descriptor_parameter(diffusion_time, double, 0.1, 0.0, std::numeric_limits<double>::max(), "diffusion-time",
    "t of the diffusion distance in units of 1/lambda_2, so that it does not depend on the shape's scale", ISOMATCH)
ISOMATCH_descriptor_parameter(distance_eigenfunctions, int, 21, 2, std::numeric_limits<int>::max(),
    "distance-eigenfunctions", "eigenpairs, including the constant one, of the diffusion and biharmonic distances", ISOMATCH)
