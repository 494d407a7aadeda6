// The methods the paper compares against (§5, Tables 1 and 2), built on the same stages as ours
// so that a difference in the tables is a difference of method, not of implementation:
//   Reuter06 (ShapeDNA)  the first non-zero Laplace-Beltrami eigenvalues, Euclidean distance;
//   RuSa08               one histogram of geodesic distances per sample point, chi^2 bipartite
//                        matching;
//   Osada02 G2           one global histogram of the geodesic distances between sample points,
//                        L1 distance;
//   Hamza03              the distribution over the sample points of their root mean squared
//                        geodesic distance to the others, Jensen-Shannon divergence.
// The geodesic baselines take the |Q| x |Q| geodesic distance matrix of a sample set, so that one
// eSIG and any of the three samplings of Table 2 (ours, FPS, uniform) can feed all of them.
// Two later spectral peers (not in the paper's tables) share the eigenpairs of our spectrum stage:
//   Sun09 HKS            heat kernel signature (Sun, Ovsjanikov and Guibas 2009),
//   Aubry11 WKS          wave kernel signature (Aubry, Schlickewei and Cremers 2011),
// each as one area-weighted histogram of the per-vertex signature per time or energy, L1 distance.
//   Memoli05             the Gromov-Hausdorff approximation of Memoli and Sapiro, in the
//                        mass-transport form of Memoli 2007: the Gromov-Wasserstein distance of
//                        farthest-point samples with uniform weights.
#ifndef ISOMATCH_BASELINES_H
#define ISOMATCH_BASELINES_H

#include <isomatch/descriptors.h>
#include <isomatch/matching.h>
#include <isomatch/spectrum.h>

#include <Eigen/Core>

namespace isomatch {

// ---------------------------------------------------------------------------------------------
// Reuter06: ShapeDNA
// ---------------------------------------------------------------------------------------------

/// ShapeDNA (Reuter et al. 2006): the eigenvalues lambda_2 .. lambda_{count+1} (the first `count`
/// non-zero ones) times the surface area. Eigenvalues scale as 1 / area, so the product is scale
/// invariant; it is the area normalization of Reuter et al.
/// @pre spectrum holds at least count + 1 eigenvalues
/// @throws Parameter_error otherwise
Eigen::VectorXd shape_dna(const Spectrum& spectrum, std::size_t count = 10);

/// Euclidean distance of two ShapeDNA vectors of the same length.
double shape_dna_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

// ---------------------------------------------------------------------------------------------
// RuSa08: per-point geodesic histograms, chi^2 bipartite matching
// ---------------------------------------------------------------------------------------------

/// One histogram per sample point of its geodesic distances to the other sample points
/// (Ruggeri and Saupe 2008): row i is geodesic_histogram() of row i of `distances` over
/// (0, g_max], g_max the largest entry, normalized to sum 1. These are the first B entries of our
/// PSSDs, without the four extra ones (§4.1).
/// @param distances symmetric N x N geodesic distances among the samples, N >= 2
/// @param bins B >= 1
/// @throws Parameter_error on a non-square or non-finite matrix, N < 2 or bins < 1
Descriptor_matrix geodesic_distance_histograms(const Eigen::MatrixXd& distances, int bins = 20);

/// RuSa08 dissimilarity: bipartite matching of two sets of histograms with the chi^2 distance of
/// eq. (1) as edge weight (bipartite_matching_dissimilarity() with Descriptor_metric::chi_squared).
double rusa08_dissimilarity(const Descriptor_matrix& a, const Descriptor_matrix& b);

// ---------------------------------------------------------------------------------------------
// Osada02 G2: the global geodesic distance distribution
// ---------------------------------------------------------------------------------------------

/// The G2 shape distribution: the histogram of the geodesic distances of all pairs i < j of
/// sample points, divided by their mean (Osada et al.'s scale normalization of D2), in `bins`
/// bins over [0, 3] (larger ratios fall in the last bin), normalized to sum 1.
/// @param distances symmetric N x N geodesic distances, N >= 2, not all zero
/// @param bins the histogram's bins, at least 1
/// @throws Parameter_error on a non-square or non-finite matrix, N < 2, bins < 1 or all-zero
///         distances
Eigen::VectorXd geodesic_g2_distribution(const Eigen::MatrixXd& distances, int bins = 64);

/// L1 distance of two shape distributions (Osada et al.'s choice for comparing them).
double shape_distribution_l1(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

// ---------------------------------------------------------------------------------------------
// Hamza03: the geodesic shape distribution
// ---------------------------------------------------------------------------------------------

/// The geodesic shape distribution of Hamza and Krim (2003): for each sample point i the root
/// mean squared geodesic distance to all sample points, sqrt(mean_j g_ij^2) (the discrete
/// mu_2 of §2), divided by its mean over the points (scale invariance), then the histogram of
/// these values in `bins` bins over [0, 2] (larger values in the last bin), normalized to sum 1.
/// @throws Parameter_error as geodesic_g2_distribution()
Eigen::VectorXd geodesic_shape_distribution(const Eigen::MatrixXd& distances, int bins = 64);

/// Jensen-Shannon divergence (natural logarithm, in [0, ln 2]) of two probability vectors:
/// (KL(p || m) + KL(q || m)) / 2 with m = (p + q) / 2, terms of zero probability contributing 0.
/// @throws Parameter_error if the lengths differ or an entry is negative or not finite
double jensen_shannon_divergence(const Eigen::VectorXd& p, const Eigen::VectorXd& q);

// ---------------------------------------------------------------------------------------------
// Memoli05: Gromov-Wasserstein distance of sample sets
// ---------------------------------------------------------------------------------------------

/// What gromov_wasserstein_distance() found.
struct Gromov_wasserstein {
  /// GW_2 = 1/2 (sum_ijkl |a_ik - b_jl|^2 T_ij T_kl)^(1/2) at the coupling found (Memoli 2007's
  /// normalization, under which two-point spaces at distances s and t are |s - t| / (2 sqrt 2)
  /// apart while their Gromov-Hausdorff distance is |s - t| / 2).
  double distance = 0;
  /// The coupling T (n x n, rows and columns summing to 1/n).
  Eigen::MatrixXd coupling;
  int iterations = 0;  ///< Frank-Wolfe steps taken
};

/// The Gromov-Wasserstein distance (p = 2) between two metric spaces of n points each with
/// uniform weights: Memoli 2007's relaxation of the Gromov-Hausdorff distance to a quadratic
/// program over couplings (the mass-transport form of Memoli and Sapiro 2005, which the paper's
/// Table 1 compares against). Solved by Frank-Wolfe (conditional gradient) from the permutation
/// that pairs the points in order of eccentricity (the coupling of Memoli's first lower bound;
/// ties in index order): each step's linear subproblem over the couplings of uniform weights is a linear
/// assignment (solve_linear_assignment()), its step length the exact minimizer of the quadratic
/// along the segment. The problem is not convex, so this is a local optimum, an upper bound of
/// the global one; deterministic.
///
/// @param a n x n symmetric distances of the first space (e.g. geodesic distances among
///        farthest-point samples, divided by their largest)
/// @param b n x n distances of the second space, the same n
/// @param max_iterations Frank-Wolfe steps at most; it stops earlier when no step improves by a
///        relative 1e-12
/// @throws Parameter_error if the matrices are not square of the same size n >= 1, or have a
///         negative, NaN or infinite entry
Gromov_wasserstein gromov_wasserstein_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                               int max_iterations = 100);

// ---------------------------------------------------------------------------------------------
// Sun09 HKS and Aubry11 WKS: global kernel signatures
// ---------------------------------------------------------------------------------------------

/// The per-vertex spectral signature a kernel_signature_histograms() summarizes.
enum class Kernel_signature {
  /// HKS(x, t) = sum_i exp(-lambda_i t) phi_i(x)^2 at T times log-spaced over
  /// [4 ln 10 / lambda_max, 4 ln 10 / lambda_min] (Sun et al.'s range; lambda_min the smallest
  /// non-zero eigenvalue), so the times scale with the shape.
  heat,
  /// WKS(x, e) = sum_i phi_i(x)^2 g_i(e) / sum_i g_i(e), g_i(e) = exp(-(e - log lambda_i)^2 / 2 sigma^2),
  /// over the non-zero eigenvalues, at T energies evenly spaced over [log lambda_min + 2 sigma,
  /// log lambda_max - 2 sigma], sigma = 0.07 (log lambda_max - log lambda_min) (Aubry et al.'s
  /// sigma = 7 delta with their 100 energies).
  wave
};

/// Settings of kernel_signature_histograms(); chosen a priori, not on a benchmark.
struct Kernel_signature_options {
  /// T, the times (HKS) or energies (WKS): enough to cover the band, few enough to keep each
  /// histogram's scale distinct from its neighbours'.
  int scales = 16;
  /// B, bins per histogram, over [-4, 4] of log2 of the signature relative to its area-weighted
  /// mean (a factor 16 either way; values beyond fall in the end bins).
  int bins = 16;
};

namespace internal {
/// The compiled core of the face-graph template below.
Eigen::MatrixXd kernel_signature_histograms(const Triangle_arrays& mesh, const Spectrum& spectrum,
                                            Kernel_signature signature, const Kernel_signature_options& options);
}  // namespace internal

/// A global kernel-signature descriptor: for each of T scales, the area-weighted histogram over
/// the vertices of log2 of the signature relative to its area-weighted mean. Dividing by the mean
/// makes it invariant to the mesh's scale (with times in units of 1 / lambda, the HKS is then
/// scale-invariant) and the log2 makes a factor the same bin width anywhere; each row sums to 1.
///
/// @tparam TriangleMesh a model of `FaceListGraph` with triangle faces
/// @param mesh the mesh the spectrum was computed on (its lumped vertex areas weight the histograms)
/// @param spectrum its eigenpairs, at least two of them with a non-zero eigenvalue; the more, the
///        finer the smallest scale (the benchmark's rows use 100)
/// @param signature heat (HKS) or wave (WKS)
/// @param options T and B
/// @param np optional `vertex_point_map` and `vertex_index_map` (rows of the eigenfunctions)
/// @return T x B histograms, row t the scale t (in increasing time or energy)
/// @throws Parameter_error if the spectrum has fewer than two non-zero eigenvalues, its
///         eigenfunctions do not have a row per vertex, or T or B is below 1
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Eigen::MatrixXd kernel_signature_histograms(const TriangleMesh& mesh, const Spectrum& spectrum,
                                            Kernel_signature signature,
                                            const Kernel_signature_options& options = Kernel_signature_options(),
                                            const NamedParameters& np = parameters::default_values()) {
  return internal::kernel_signature_histograms(internal::to_triangle_arrays(mesh, np), spectrum, signature, options);
}

/// Mean L1 distance of two kernel_signature_histograms() of the same size over their rows: in
/// [0, 2], 0 for equal descriptors.
/// @throws Parameter_error if the sizes differ
double kernel_signature_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

namespace internal {

/// The geodesic distances among `count` samples of a shape chosen by `strategy` on the eSIG of
/// an analysis made by describe_shape() (its graph, and its anchors for the strategies that
/// start from them), with the sampling settings of `parameters`. All the strategies are greedy or
/// independent draws, so the distances among the first n < count samples are those of a
/// sampling of n points: one call serves every sample size up to `count`.
Eigen::MatrixXd sample_geodesic_distances(const Triangle_arrays& mesh, const Shape_analysis& analysis,
                                          Sampling_strategy strategy, std::size_t count,
                                          const Descriptor_parameters& parameters);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_BASELINES_H
