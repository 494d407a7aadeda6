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
// Memoli05 (Gromov-Hausdorff) is not implemented (see the README).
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

namespace internal {

/// The geodesic distances among `count` samples of a shape chosen by `strategy` on the eSIG of
/// an analysis made by describe_shape() (its graph, and its anchors for Sampling_strategy::ours),
/// with the sampling settings of `parameters`. All three strategies are greedy or
/// independent draws, so the distances among the first n < count samples are those of a
/// sampling of n points: one call serves every sample size up to `count`.
Eigen::MatrixXd sample_geodesic_distances(const Triangle_arrays& mesh, const Shape_analysis& analysis,
                                          Sampling_strategy strategy, std::size_t count,
                                          const Descriptor_parameters& parameters);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_BASELINES_H
