// The baselines of the paper's §5: ShapeDNA, RuSa08, Osada02 G2 and Hamza03.
#include <isomatch/baselines.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/fem_matrices.h>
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

Gromov_wasserstein gromov_wasserstein_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                               int max_iterations) {
  for (const Eigen::MatrixXd* d : {&a, &b})
    if (d->rows() != d->cols() || !d->allFinite() || (d->size() > 0 && d->minCoeff() < 0))
      throw Parameter_error("gromov_wasserstein_distance: a distance matrix is not square or has a negative, NaN or "
                            "infinite entry");
  if (a.rows() != b.rows() || a.rows() == 0)
    throw Parameter_error("gromov_wasserstein_distance: needs two spaces of the same number n >= 1 of points, got " +
                          std::to_string(a.rows()) + " and " + std::to_string(b.rows()));
  const Eigen::Index n = a.rows();
  const double weight = 1.0 / static_cast<double>(n);
  // With uniform weights, sum_ijkl (a_ik - b_jl)^2 T_ij T_kl = |a|^2 / n^2 + |b|^2 / n^2 - 2 f(T),
  // f(T) = <a T b, T> (both symmetric): minimizing the distance maximizes f.
  const double constant = (a.squaredNorm() + b.squaredNorm()) * weight * weight;
  auto f = [&](const Eigen::MatrixXd& t) { return ((a * t * b).array() * t.array()).sum(); };

  // Start at the permutation that pairs the points in order of eccentricity
  // (mean_k d(x, k)^2)^(1/2), the coupling of Memoli's first lower bound. The product coupling,
  // the usual start, is a stationary point whenever every point has the same eccentricity (a
  // symmetric space), where Frank-Wolfe would not move.
  auto by_eccentricity = [n](const Eigen::MatrixXd& d) {
    const Eigen::VectorXd eccentricity = d.rowwise().squaredNorm();
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index i, Eigen::Index j) { return eccentricity(i) < eccentricity(j); });
    return order;
  };
  const std::vector<Eigen::Index> order_a = by_eccentricity(a), order_b = by_eccentricity(b);
  Gromov_wasserstein result;
  result.coupling = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < order_a.size(); ++k) result.coupling(order_a[k], order_b[k]) = weight;
  double value = f(result.coupling);
  for (; result.iterations < max_iterations; ++result.iterations) {
    const Eigen::MatrixXd gradient = a * result.coupling * b;  // half the gradient of f
    // The vertex of the coupling polytope that maximizes <gradient, S>: a permutation over n.
    const Linear_assignment vertex = solve_linear_assignment(-gradient);
    Eigen::MatrixXd direction = -result.coupling;
    for (Eigen::Index i = 0; i < n; ++i)
      direction(i, static_cast<Eigen::Index>(vertex.row_to_column[static_cast<std::size_t>(i)])) += weight;
    // f(T + tau D) = f(T) + 2 tau <a T b, D> + tau^2 <a D b, D>.
    const double slope = (gradient.array() * direction.array()).sum();
    const double curvature = f(direction);
    if (!(slope > 1e-12 * std::max(value, 1e-300))) break;  // no ascent left along any vertex
    double tau = 1;
    if (curvature < 0) tau = std::min(1.0, -slope / curvature);
    const double gain = 2 * tau * slope + tau * tau * curvature;
    if (!(gain > 1e-12 * std::max(value, 1e-300))) break;
    result.coupling += tau * direction;
    value += gain;
  }
  result.distance = 0.5 * std::sqrt(std::max(constant - 2 * value, 0.0));
  return result;
}

double kernel_signature_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.rows() == 0)
    throw Parameter_error("kernel_signature_distance: descriptors of " + std::to_string(a.rows()) + " x " +
                          std::to_string(a.cols()) + " and " + std::to_string(b.rows()) + " x " +
                          std::to_string(b.cols()) + " histograms");
  return (a - b).cwiseAbs().sum() / static_cast<double>(a.rows());
}

namespace internal {

Eigen::MatrixXd kernel_signature_histograms(const Triangle_arrays& mesh, const Spectrum& spectrum,
                                            Kernel_signature signature, const Kernel_signature_options& options) {
  const Eigen::MatrixXd& phi = spectrum.eigenfunctions;
  const Eigen::VectorXd areas = mass_matrix(mesh, true).diagonal();
  if (phi.rows() != areas.size() || phi.cols() != static_cast<Eigen::Index>(spectrum.eigenvalues.size()))
    throw Parameter_error("kernel_signature_histograms: the spectrum has " + std::to_string(phi.rows()) + " x " +
                          std::to_string(phi.cols()) + " eigenfunctions for a mesh of " +
                          std::to_string(areas.size()) + " vertices and " +
                          std::to_string(spectrum.eigenvalues.size()) + " eigenvalues");
  if (options.scales < 1 || options.bins < 1)
    throw Parameter_error("kernel_signature_histograms: needs at least one scale and one bin");
  const double area = areas.sum();
  // The zero eigenvalues of the constant functions (one per component), as in the spectral
  // distances: lambda * area is scale-free.
  std::vector<Eigen::Index> nonzero;
  for (std::size_t i = 0; i < spectrum.eigenvalues.size(); ++i)
    if (spectrum.eigenvalues[i] * area > 1e-8) nonzero.push_back(static_cast<Eigen::Index>(i));
  if (nonzero.size() < 2)
    throw Parameter_error("kernel_signature_histograms: needs at least two non-zero eigenvalues, the spectrum has " +
                          std::to_string(nonzero.size()));
  const double lambda_min = spectrum.eigenvalues[static_cast<std::size_t>(nonzero.front())];
  const double lambda_max = spectrum.eigenvalues[static_cast<std::size_t>(nonzero.back())];
  const Eigen::MatrixXd squares = phi.array().square().matrix();
  const int scales = options.scales;
  auto position = [scales](int j) { return scales == 1 ? 0.5 : static_cast<double>(j) / (scales - 1); };

  // Column j: the signature at scale j, per vertex.
  Eigen::MatrixXd values(phi.rows(), scales);
  if (signature == Kernel_signature::heat) {
    const double log_t_min = std::log(4 * std::log(10.0) / lambda_max);
    const double log_t_max = std::log(4 * std::log(10.0) / lambda_min);
    for (int j = 0; j < scales; ++j) {
      const double t = std::exp(log_t_min + position(j) * (log_t_max - log_t_min));
      Eigen::VectorXd weights(phi.cols());
      for (Eigen::Index i = 0; i < phi.cols(); ++i)
        weights(i) = std::exp(-std::max(spectrum.eigenvalues[static_cast<std::size_t>(i)], 0.0) * t);
      values.col(j) = squares * weights;
    }
  } else {
    const double e_low = std::log(lambda_min), e_high = std::log(lambda_max);
    const double sigma = 0.07 * (e_high - e_low);
    for (int j = 0; j < scales; ++j) {
      const double e = e_low + 2 * sigma + position(j) * (e_high - e_low - 4 * sigma);
      Eigen::VectorXd weights = Eigen::VectorXd::Zero(phi.cols());
      for (const Eigen::Index i : nonzero) {
        const double x = e - std::log(spectrum.eigenvalues[static_cast<std::size_t>(i)]);
        weights(i) = std::exp(-x * x / (2 * sigma * sigma));
      }
      values.col(j) = squares * (weights / weights.sum());
    }
  }

  const int bins = options.bins;
  constexpr double log2_range = 4;
  Eigen::MatrixXd histograms = Eigen::MatrixXd::Zero(scales, bins);
  for (int j = 0; j < scales; ++j) {
    const double mean = areas.dot(values.col(j)) / area;
    if (!(mean > 0) || !std::isfinite(mean))
      throw Parameter_error("kernel_signature_histograms: the signature's mean at scale " + std::to_string(j) +
                            " is " + std::to_string(mean) + " (eigenfunctions of zero or non-finite values?)");
    for (Eigen::Index v = 0; v < values.rows(); ++v) {
      // A vertex where every eigenfunction vanishes has signature 0: the lowest bin.
      const double relative = values(v, j) / mean;
      const double x = relative > 0 ? (std::log2(relative) + log2_range) / (2 * log2_range) : 0.0;
      const int k = static_cast<int>(std::clamp(x * bins, 0.0, static_cast<double>(bins - 1)));
      histograms(j, k) += areas(v) / area;
    }
  }
  return histograms;
}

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
