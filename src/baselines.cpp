// The baselines of the paper's §5: ShapeDNA, RuSa08, Osada02 G2 and Hamza03.
#include <isomatch/baselines.h>

#include <isomatch/exceptions.h>
#include <isomatch/sampling.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace isomatch {

namespace {

// The geodesic baselines all start from a sample set's distance matrix.
void require_distance_matrix(const Eigen::MatrixXd& distances, int bins, const char* function) {
  if (distances.rows() != distances.cols())
    throw Parameter_error(std::string(function) + ": the distance matrix is " + std::to_string(distances.rows()) +
                          " x " + std::to_string(distances.cols()) + ", not square");
  if (distances.rows() < 2)
    throw Parameter_error(std::string(function) + ": needs at least 2 sample points, got " +
                          std::to_string(distances.rows()));
  if (!distances.allFinite() || distances.minCoeff() < 0)
    throw Parameter_error(std::string(function) + ": the distance matrix has a negative, NaN or infinite entry");
  if (bins < 1) throw Parameter_error(std::string(function) + ": needs at least one bin");
}

// Histogram of values already divided by their scale, over [0, upper] in `bins` equal bins
// (values above `upper` in the last one), normalized to sum 1.
Eigen::VectorXd normalized_histogram(const std::vector<double>& values, double upper, int bins) {
  Eigen::VectorXd histogram = Eigen::VectorXd::Zero(bins);
  for (const double x : values) {
    // Clamped in double: a ratio far above `upper` would not fit an int.
    const int k = static_cast<int>(std::min(x / upper * bins, static_cast<double>(bins - 1)));
    histogram(k) += 1;
  }
  return histogram / static_cast<double>(values.size());
}

}  // namespace

Eigen::VectorXd shape_dna(const Spectrum& spectrum, std::size_t count) {
  if (spectrum.eigenvalues.size() < count + 1)
    throw Parameter_error("shape_dna: " + std::to_string(count) + " non-zero eigenvalues need a spectrum of " +
                          std::to_string(count + 1) + ", got " + std::to_string(spectrum.eigenvalues.size()));
  Eigen::VectorXd dna(static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) dna(static_cast<Eigen::Index>(i)) = spectrum.eigenvalues[i + 1] * spectrum.area;
  return dna;
}

double shape_dna_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size())
    throw Parameter_error("shape_dna_distance: vectors of lengths " + std::to_string(a.size()) + " and " +
                          std::to_string(b.size()));
  return (a - b).norm();
}

Descriptor_matrix geodesic_distance_histograms(const Eigen::MatrixXd& distances, int bins) {
  require_distance_matrix(distances, bins, "geodesic_distance_histograms");
  const Eigen::Index n = distances.rows();
  const double g_max = distances.maxCoeff();
  Descriptor_matrix histograms(n, bins);
  std::vector<double> row(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) row[static_cast<std::size_t>(j)] = distances(i, j);
    geodesic_histogram(row.data(), row.size(), g_max, bins, &histograms(i, 0));
  }
  return histograms;
}

double rusa08_dissimilarity(const Descriptor_matrix& a, const Descriptor_matrix& b) {
  return bipartite_matching_dissimilarity(a, b, Descriptor_metric::chi_squared).dissimilarity;
}

Eigen::VectorXd geodesic_g2_distribution(const Eigen::MatrixXd& distances, int bins) {
  require_distance_matrix(distances, bins, "geodesic_g2_distribution");
  const Eigen::Index n = distances.rows();
  std::vector<double> pairs;
  pairs.reserve(static_cast<std::size_t>(n * (n - 1) / 2));
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      pairs.push_back(distances(i, j));
      sum += distances(i, j);
    }
  const double mean = sum / static_cast<double>(pairs.size());
  if (!(mean > 0)) throw Parameter_error("geodesic_g2_distribution: all sample points coincide");
  for (double& d : pairs) d /= mean;
  return normalized_histogram(pairs, 3.0, bins);
}

double shape_distribution_l1(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size())
    throw Parameter_error("shape_distribution_l1: distributions of " + std::to_string(a.size()) + " and " +
                          std::to_string(b.size()) + " bins");
  return (a - b).lpNorm<1>();
}

Eigen::VectorXd geodesic_shape_distribution(const Eigen::MatrixXd& distances, int bins) {
  require_distance_matrix(distances, bins, "geodesic_shape_distribution");
  const Eigen::Index n = distances.rows();
  std::vector<double> root_mean_square(static_cast<std::size_t>(n));
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    root_mean_square[static_cast<std::size_t>(i)] = std::sqrt(distances.row(i).squaredNorm() / static_cast<double>(n));
    sum += root_mean_square[static_cast<std::size_t>(i)];
  }
  const double mean = sum / static_cast<double>(n);
  if (!(mean > 0)) throw Parameter_error("geodesic_shape_distribution: all sample points coincide");
  for (double& x : root_mean_square) x /= mean;
  return normalized_histogram(root_mean_square, 2.0, bins);
}

double jensen_shannon_divergence(const Eigen::VectorXd& p, const Eigen::VectorXd& q) {
  if (p.size() != q.size())
    throw Parameter_error("jensen_shannon_divergence: distributions of " + std::to_string(p.size()) + " and " +
                          std::to_string(q.size()) + " bins");
  if (!p.allFinite() || !q.allFinite() || (p.size() > 0 && (p.minCoeff() < 0 || q.minCoeff() < 0)))
    throw Parameter_error("jensen_shannon_divergence: a probability is negative, NaN or infinite");
  double divergence = 0;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    const double m = 0.5 * (p(k) + q(k));
    if (p(k) > 0) divergence += p(k) * std::log(p(k) / m);
    if (q(k) > 0) divergence += q(k) * std::log(q(k) / m);
  }
  return 0.5 * divergence;
}

namespace internal {

Eigen::MatrixXd sample_geodesic_distances(const Triangle_arrays& mesh, const Shape_analysis& analysis,
                                          Sampling_strategy strategy, std::size_t count,
                                          const Descriptor_parameters& parameters) {
  Sampling_options options = sampling_options(parameters);
  options.sampling_strategy = strategy;
  options.maximum_number_of_samples = count;
  return sample_shape(mesh, analysis.graph, analysis.anchors, options).distances;
}

}  // namespace internal
}  // namespace isomatch
