// Matching stage (paper Sect. 4.2): the linear assignment entry points (the solvers themselves are
// in linear_assignment.cpp), descriptor cost matrices (their kernels in l1_kernels.cpp), bipartite
// graph matching, Fiedler-vector features (the ordering in fiedler_ordering.cpp) and database
// scans.
#include <isomatch/matching.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/fiedler_ordering.h>
#include <isomatch/internal/l1_kernels.h>
#include <isomatch/internal/linear_assignment.h>
#include <isomatch/internal/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/successive_shortest_path_nonnegative_weights.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace isomatch {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// Eigen's allFinite() is not vectorized; a NaN or infinity makes x * 0 NaN, and a NaN survives
// the (vectorized) sum.
bool all_finite(const Eigen::Ref<const Cost_matrix>& x) { return (x.array() * 0.).sum() == 0.; }

void require_finite(const Cost_matrix& cost, const char* function) {
  if (!all_finite(cost))
    throw Parameter_error(std::string(function) + ": the cost matrix has a NaN or infinite entry");
}

void require_same_length(const Descriptor_matrix& a, const Descriptor_matrix& b,
                         const char* function) {
  if (a.cols() != b.cols())
    throw Parameter_error(std::string(function) + ": descriptors of different lengths (" +
                          std::to_string(a.cols()) + " and " + std::to_string(b.cols()) + ")");
}

[[noreturn]] void throw_not_finite(const char* function) {
  throw Parameter_error(std::string(function) + ": a descriptor has a NaN or infinite entry");
}

// Chi-squared needs histograms: finite and nonnegative.
void require_histograms(const Descriptor_matrix& a, const Descriptor_matrix& b,
                        const char* function) {
  if (!all_finite(a) || !all_finite(b)) throw_not_finite(function);
  if ((a.size() > 0 && a.minCoeff() < 0.) || (b.size() > 0 && b.minCoeff() < 0.))
    throw Parameter_error(std::string(function) + ": chi-squared of a histogram with a negative entry");
}

}  // namespace


Linear_assignment solve_linear_assignment(const Cost_matrix& cost) {
  require_finite(cost, "solve_linear_assignment");
  const std::size_t n = static_cast<std::size_t>(cost.rows());
  const std::size_t m = static_cast<std::size_t>(cost.cols());
  Linear_assignment result;
  result.row_to_column.assign(n, Linear_assignment::unmatched);
  if (n == 0 || m == 0) return result;
  // The solver wants rows <= columns, padded with +inf to a multiple of 4 columns.
  const bool transpose = n > m;
  const std::size_t rows = transpose ? m : n, columns = transpose ? n : m;
  const std::size_t stride = internal::assignment_stride(columns);
  std::vector<double> padded(rows * stride, infinity);
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < columns; ++j)
      padded[i * stride + j] = transpose ? cost(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i))
                                         : cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  internal::Assignment_workspace workspace;
  std::vector<std::size_t> assigned(rows);
  internal::solve_dense_assignment(padded.data(), rows, columns, stride, assigned.data(), workspace);
  for (std::size_t i = 0; i < rows; ++i) {
    if (transpose)
      result.row_to_column[assigned[i]] = i;
    else
      result.row_to_column[i] = assigned[i];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (result.row_to_column[i] != Linear_assignment::unmatched)
      result.cost += cost(static_cast<Eigen::Index>(i),
                          static_cast<Eigen::Index>(result.row_to_column[i]));
  return result;
}

// =============================================================================================
// Min-cost flow reference (Boost.Graph)
// =============================================================================================

Linear_assignment solve_linear_assignment_min_cost_flow(const Cost_matrix& cost) {
  require_finite(cost, "solve_linear_assignment_min_cost_flow");
  const std::size_t n = static_cast<std::size_t>(cost.rows());
  const std::size_t m = static_cast<std::size_t>(cost.cols());
  Linear_assignment result;
  result.row_to_column.assign(n, Linear_assignment::unmatched);
  if (n == 0 || m == 0) return result;

  using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
  using Graph = boost::adjacency_list<
      boost::vecS, boost::vecS, boost::directedS, boost::no_property,
      boost::property<boost::edge_capacity_t, long long,
                      boost::property<boost::edge_residual_capacity_t, long long,
                                      boost::property<boost::edge_reverse_t, Traits::edge_descriptor,
                                                      boost::property<boost::edge_weight_t, long long>>>>>;

  // Integer arc costs on a power-of-two grid (see the header): every path of the network has at
  // most n + m + 2 arcs, and Boost's potentials and reduced costs stay within a few path lengths,
  // so arc costs below 2^59 / (n + m + 2) cannot overflow.
  const double lowest = cost.minCoeff();
  const double range = cost.maxCoeff() - lowest;
  const double max_arc_cost = std::ldexp(1., 59) / static_cast<double>(n + m + 2);
  int exponent = 0;
  if (range > 0.) {
    std::frexp(max_arc_cost / range, &exponent);
    exponent = std::min(exponent - 1, 1000);
  }
  const double scale = std::ldexp(1., exponent);

  const std::size_t source = 0, sink = n + m + 1;
  Graph graph(n + m + 2);
  auto capacity = boost::get(boost::edge_capacity, graph);
  auto reverse = boost::get(boost::edge_reverse, graph);
  auto weight = boost::get(boost::edge_weight, graph);
  auto add_arc = [&](std::size_t from, std::size_t to, long long arc_cost) {
    const auto forward = boost::add_edge(from, to, graph).first;
    const auto backward = boost::add_edge(to, from, graph).first;
    capacity[forward] = 1;
    capacity[backward] = 0;
    weight[forward] = arc_cost;
    weight[backward] = -arc_cost;
    reverse[forward] = backward;
    reverse[backward] = forward;
  };
  for (std::size_t i = 0; i < n; ++i) add_arc(source, 1 + i, 0);
  for (std::size_t j = 0; j < m; ++j) add_arc(1 + n + j, sink, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j)
      add_arc(1 + i, 1 + n + j,
              std::llround((cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) -
                            lowest) * scale));

  boost::successive_shortest_path_nonnegative_weights(graph, source, sink);

  auto residual = boost::get(boost::edge_residual_capacity, graph);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto [e, end] = boost::out_edges(1 + i, graph); e != end; ++e) {
      const std::size_t to = boost::target(*e, graph);
      if (to > n && to <= n + m && capacity[*e] == 1 && residual[*e] == 0) {
        result.row_to_column[i] = to - 1 - n;
        result.cost += cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(to - 1 - n));
      }
    }
  }
  return result;
}


Cost_matrix l1_cost_matrix(const Descriptor_matrix& a, const Descriptor_matrix& b) {
  require_same_length(a, b, "l1_cost_matrix");
  Cost_matrix cost(a.rows(), b.rows());
  std::vector<double> scratch;
  if (!internal::l1_cost_matrix(a.data(), static_cast<std::size_t>(a.rows()), b.data(),
                                static_cast<std::size_t>(b.rows()),
                                static_cast<std::size_t>(a.cols()), cost.data(),
                                static_cast<std::size_t>(b.rows()), scratch))
    throw_not_finite("l1_cost_matrix");
  return cost;
}

Cost_matrix chi_squared_cost_matrix(const Descriptor_matrix& a, const Descriptor_matrix& b) {
  require_same_length(a, b, "chi_squared_cost_matrix");
  require_histograms(a, b, "chi_squared_cost_matrix");
  Cost_matrix cost(a.rows(), b.rows());
  std::vector<double> scratch;
  internal::chi_squared_cost_matrix(a.data(), static_cast<std::size_t>(a.rows()), b.data(),
                                    static_cast<std::size_t>(b.rows()),
                                    static_cast<std::size_t>(a.cols()), cost.data(),
                                    static_cast<std::size_t>(b.rows()), scratch);
  return cost;
}

// =============================================================================================
// Bipartite graph matching
// =============================================================================================

namespace {

// Scratch memory of bipartite matching. Matches are computed by the thousand in a database
// scan: one per thread.
struct Matching_buffers {
  std::vector<double> cost, transposed;
  std::vector<std::int32_t> integer_cost;
  internal::Quantized_cost_scratch quantized;
  internal::Assignment_workspace assignment;
  internal::Integer_assignment_workspace integer_assignment;
};

// delta* with L1 weights on exact integer costs (rows <= columns); false, with nothing done, if
// an entry is outside [0, 1] or the costs do not fit in 32 bits.
bool integer_l1_matching(const Descriptor_matrix& rows, const Descriptor_matrix& columns,
                         std::size_t* row_to_column, Matching_buffers& buffers,
                         double* dissimilarity) {
  const std::size_t n = static_cast<std::size_t>(rows.rows());
  const std::size_t m = static_cast<std::size_t>(columns.rows());
  const std::size_t stride = internal::integer_assignment_stride(m);
  buffers.integer_cost.resize(n * stride);
  if (!internal::quantized_l1_cost_matrix(rows.data(), n, columns.data(), m,
                                          static_cast<std::size_t>(rows.cols()),
                                          buffers.integer_cost.data(), stride, buffers.quantized))
    return false;
  for (std::size_t i = 0; i < n; ++i)
    std::fill(buffers.integer_cost.begin() + static_cast<std::ptrdiff_t>(i * stride + m),
              buffers.integer_cost.begin() + static_cast<std::ptrdiff_t>((i + 1) * stride),
              internal::integer_padding_cost);
  std::int64_t total = 0;
  if (!internal::solve_integer_assignment(buffers.integer_cost.data(), n, m, stride, row_to_column,
                                          buffers.integer_assignment, &total)) {
    // The same integer costs on the double solver: exact too, as all its sums are integers far
    // below 2^53.
    const std::size_t double_stride = internal::assignment_stride(m);
    buffers.cost.assign(n * double_stride, infinity);
    for (std::size_t i = 0; i < n; ++i)
      std::copy(buffers.integer_cost.begin() + static_cast<std::ptrdiff_t>(i * stride),
                buffers.integer_cost.begin() + static_cast<std::ptrdiff_t>(i * stride + m),
                buffers.cost.begin() + static_cast<std::ptrdiff_t>(i * double_stride));
    total = static_cast<std::int64_t>(internal::solve_dense_assignment(
        buffers.cost.data(), n, m, double_stride, row_to_column, buffers.assignment));
  }
  *dissimilarity = static_cast<double>(total) * internal::descriptor_quantum;
  return true;
}

// delta* on real-valued costs (rows <= columns).
double real_matching(const Descriptor_matrix& rows, const Descriptor_matrix& columns,
                     Descriptor_metric metric, std::size_t* row_to_column,
                     Matching_buffers& buffers) {
  const std::size_t n = static_cast<std::size_t>(rows.rows());
  const std::size_t m = static_cast<std::size_t>(columns.rows());
  const std::size_t d = static_cast<std::size_t>(rows.cols());
  const std::size_t stride = internal::assignment_stride(m);
  buffers.cost.resize(n * stride);
  if (metric == Descriptor_metric::l1) {
    if (!internal::l1_cost_matrix(rows.data(), n, columns.data(), m, d, buffers.cost.data(), stride,
                                  buffers.transposed))
      throw_not_finite("bipartite_matching_dissimilarity");
  } else {
    internal::chi_squared_cost_matrix(rows.data(), n, columns.data(), m, d, buffers.cost.data(),
                                      stride, buffers.transposed);
  }
  for (std::size_t i = 0; i < n; ++i)
    std::fill(buffers.cost.begin() + static_cast<std::ptrdiff_t>(i * stride + m),
              buffers.cost.begin() + static_cast<std::ptrdiff_t>((i + 1) * stride), infinity);
  return internal::solve_dense_assignment(buffers.cost.data(), n, m, stride, row_to_column,
                                          buffers.assignment);
}

}  // namespace

Bipartite_matching bipartite_matching_dissimilarity(const Descriptor_matrix& a,
                                                    const Descriptor_matrix& b,
                                                    Descriptor_metric metric) {
  if (a.rows() == 0 || b.rows() == 0)
    throw Parameter_error("bipartite_matching_dissimilarity: empty descriptor set");
  require_same_length(a, b, "bipartite_matching_dissimilarity");
  if (metric == Descriptor_metric::chi_squared)
    require_histograms(a, b, "bipartite_matching_dissimilarity");
  thread_local Matching_buffers buffers;

  // The smaller set indexes the rows, so that the solvers always see rows <= columns.
  const bool swap = a.rows() > b.rows();
  const Descriptor_matrix& rows = swap ? b : a;
  const Descriptor_matrix& columns = swap ? a : b;
  const std::size_t n = static_cast<std::size_t>(rows.rows());
  const std::size_t m = static_cast<std::size_t>(columns.rows());
  std::vector<std::size_t> row_to_column(n);
  Bipartite_matching result;
  // L1 on descriptors in [0, 1] (every PSSD) takes the exact integer path.
  if (metric != Descriptor_metric::l1 ||
      !integer_l1_matching(rows, columns, row_to_column.data(), buffers, &result.dissimilarity))
    result.dissimilarity = real_matching(rows, columns, metric, row_to_column.data(), buffers);
  if (!swap) {
    result.correspondence = std::move(row_to_column);
  } else {
    result.correspondence.assign(m, Linear_assignment::unmatched);
    for (std::size_t i = 0; i < n; ++i) result.correspondence[row_to_column[i]] = i;
  }
  return result;
}

// =============================================================================================
// Fiedler-vector matching
// =============================================================================================


namespace {

/// Means of the nondecreasing values `sorted[0..n)` over `levels` equal shares of them: share l
/// covers [l n, (l + 1) n) and value j covers [j levels, (j + 1) levels) in units of 1 / levels
/// of a value, so every weight is an exact ratio of integers (and 1 when levels = n: the values
/// themselves, bit for bit).
void share_means(const double* sorted, std::size_t n, std::size_t levels, double* out) {
  std::size_t j = 0;
  for (std::size_t l = 0; l < levels; ++l) {
    const std::size_t begin = l * n, end = (l + 1) * n;
    double mean = 0;
    for (; j < n && j * levels < end; ++j) {
      const std::size_t overlap = std::min((j + 1) * levels, end) - std::max(j * levels, begin);
      mean += sorted[j] * (static_cast<double>(overlap) / static_cast<double>(n));
    }
    // A value straddling this share and the next is counted again in the next one.
    if (j > 0 && j * levels > end) --j;
    // The means of consecutive shares of sorted values never decrease; their sums of rounded
    // products can, by an ulp, where equal values meet other weights (readers check the order).
    out[l] = l > 0 ? std::max(mean, out[l - 1]) : mean;
  }
}

}  // namespace

Eigen::VectorXd sorted_pssd_feature(const Descriptor_matrix& pssd, std::size_t levels) {
  if (pssd.size() == 0) throw Parameter_error("sorted_pssd_feature: empty descriptor set");
  if (!pssd.allFinite()) throw Parameter_error("sorted_pssd_feature: a descriptor has a NaN or infinite entry");
  const auto rows = static_cast<std::size_t>(pssd.rows());
  if (levels < 1 || levels > rows)
    throw Parameter_error("sorted_pssd_feature: " + std::to_string(levels) + " levels for " + std::to_string(rows) +
                          " descriptors (expected 1 to " + std::to_string(rows) + ")");
  const auto width = static_cast<Eigen::Index>(levels);
  Eigen::VectorXd feature(width * pssd.cols());
  std::vector<double> column(rows);
  for (Eigen::Index c = 0; c < pssd.cols(); ++c) {
    Eigen::Map<Eigen::VectorXd>(column.data(), pssd.rows()) = pssd.col(c);
    std::sort(column.begin(), column.end());
    share_means(column.data(), rows, levels, feature.data() + c * width);
  }
  return feature;
}

Eigen::VectorXd sorted_pssd_feature(const Descriptor_matrix& pssd) {
  return sorted_pssd_feature(pssd, static_cast<std::size_t>(pssd.rows()));
}

Eigen::VectorXd coarser_sorted_pssd_feature(const Eigen::VectorXd& feature, std::size_t levels,
                                            std::size_t fewer_levels) {
  const auto size = static_cast<std::size_t>(feature.size());
  if (levels == 0 || size == 0 || size % levels != 0 || fewer_levels < 1 || fewer_levels > levels)
    throw Parameter_error("coarser_sorted_pssd_feature: a feature of " + std::to_string(size) + " values at " +
                          std::to_string(levels) + " levels cannot be brought to " + std::to_string(fewer_levels));
  const std::size_t components = size / levels;
  Eigen::VectorXd coarser(static_cast<Eigen::Index>(components * fewer_levels));
  for (std::size_t c = 0; c < components; ++c)
    share_means(feature.data() + c * levels, levels, fewer_levels, coarser.data() + c * fewer_levels);
  return coarser;
}

double sorted_pssd_dissimilarity(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size())
    throw Parameter_error("sorted_pssd_dissimilarity: features of lengths " + std::to_string(a.size()) + " and " +
                          std::to_string(b.size()));
  return (a - b).cwiseAbs().sum();
}

Fiedler_feature fiedler_feature(const Descriptor_matrix& pssd,
                                const Eigen::MatrixXd& normalized_geodesics) {
  const Eigen::Index r = pssd.rows();
  if (r == 0 || pssd.cols() == 0)
    throw Parameter_error("fiedler_feature: empty descriptor set");
  if (normalized_geodesics.rows() != r || normalized_geodesics.cols() != r)
    throw Parameter_error("fiedler_feature: the geodesic matrix is " +
                          std::to_string(normalized_geodesics.rows()) + " x " +
                          std::to_string(normalized_geodesics.cols()) + " for " +
                          std::to_string(r) + " descriptors");
  if (!pssd.allFinite())
    throw Parameter_error("fiedler_feature: a descriptor has a NaN or infinite entry");
  if (!normalized_geodesics.allFinite() || normalized_geodesics.minCoeff() < 0.)
    throw Parameter_error("fiedler_feature: a geodesic distance is negative, NaN or infinite");
  // Normalized distances are at most 1; the margin allows for approximate geodesics. Anything
  // larger means raw distances, for which exp(-g) degenerates (see the header).
  const double largest = normalized_geodesics.maxCoeff();
  if (largest > 1.5)
    throw Parameter_error("fiedler_feature: geodesic distances not normalized by g_max (largest " +
                          std::to_string(largest) + ")");
  if (r == 1) return internal::fiedler_feature_from_vector(pssd, Eigen::VectorXd(), 0., infinity);

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      internal::proximity_laplacian(normalized_geodesics));
  if (solver.info() != Eigen::Success)
    throw Solver_error("fiedler_feature: the dense eigensolver did not converge");
  const Eigen::VectorXd& lambda = solver.eigenvalues();
  const double gap = r >= 3 ? (lambda(2) - lambda(1)) / lambda(1) : infinity;
  return internal::fiedler_feature_from_vector(pssd, solver.eigenvectors().col(1), lambda(1), gap);
}

double fiedler_dissimilarity(const Fiedler_feature& a, const Fiedler_feature& b) {
  if (a.block_size != b.block_size || a.feature.size() != b.feature.size() || a.block_size == 0)
    throw Parameter_error("fiedler_dissimilarity: features of different shapes (" +
                          std::to_string(a.feature.size()) + " values in blocks of " +
                          std::to_string(a.block_size) + ", and " +
                          std::to_string(b.feature.size()) + " in blocks of " +
                          std::to_string(b.block_size) + ")");
  const std::size_t d = a.block_size;
  const std::size_t r = static_cast<std::size_t>(a.feature.size()) / d;
  const double* fa = a.feature.data();
  const double* fb = b.feature.data();
  double forward = 0., reversed = 0.;
  for (std::size_t p = 0; p < r; ++p)
    for (std::size_t k = 0; k < d; ++k) {
      forward += std::abs(fa[p * d + k] - fb[p * d + k]);
      reversed += std::abs(fa[(r - 1 - p) * d + k] - fb[p * d + k]);
    }
  return std::min(forward, reversed);
}

// =============================================================================================
// Fiedler database and scan
// =============================================================================================

namespace {

constexpr double fixed_point_scale = 65535.;
// Values just outside [0, 1] by rounding of the descriptor stage are accepted and clamped.
constexpr double fixed_point_slack = 1e-9;

std::uint16_t to_fixed_point(double value, const char* function) {
  if (!(value >= -fixed_point_slack && value <= 1. + fixed_point_slack))
    throw Parameter_error(std::string(function) +
                          ": uint16 storage needs feature values in [0, 1], got " +
                          std::to_string(value));
  // Round half up (= std::lround on values >= 0); y + 0.5 is exact for y <= 65535.
  return static_cast<std::uint16_t>(std::clamp(value, 0., 1.) * fixed_point_scale + 0.5);
}

// Writes f (forward) or rev(f) (blocks in reverse order) into a row of `stride` values.
template <typename T, typename Convert>
void encode(const Fiedler_feature& feature, bool reverse_blocks, std::size_t stride, T* out,
            Convert convert) {
  const std::size_t d = feature.block_size;
  const std::size_t r = static_cast<std::size_t>(feature.feature.size()) / d;
  for (std::size_t p = 0; p < r; ++p) {
    const std::size_t source = reverse_blocks ? r - 1 - p : p;
    for (std::size_t k = 0; k < d; ++k) out[p * d + k] = convert(feature.feature(source * d + k));
  }
  std::fill(out + r * d, out + stride, T(0));
}

void require_fits(const Fiedler_feature& feature, const Fiedler_database& database,
                  const char* function) {
  if (feature.block_size != database.block_size() ||
      static_cast<std::size_t>(feature.feature.size()) != database.feature_length())
    throw Parameter_error(std::string(function) + ": a feature of " +
                          std::to_string(feature.feature.size()) + " values in blocks of " +
                          std::to_string(feature.block_size) + " for a database of " +
                          std::to_string(database.feature_length()) + " in blocks of " +
                          std::to_string(database.block_size()));
}

}  // namespace

Fiedler_database::Fiedler_database(std::size_t feature_length, std::size_t block_size,
                                   Feature_storage storage)
    : m_feature_length(feature_length),
      m_block_size(block_size),
      m_stride(internal::round_up(feature_length, 32)),
      m_storage(storage) {
  if (feature_length == 0 || block_size == 0 || feature_length % block_size != 0)
    throw Parameter_error("Fiedler_database: feature length " + std::to_string(feature_length) +
                          " is not a positive multiple of the block size " +
                          std::to_string(block_size));
}

void Fiedler_database::reserve(std::size_t count) {
  if (m_storage == Feature_storage::float32) {
    m_float.reserve(count * m_stride);
  } else {
    m_fixed.reserve(count * m_stride);
    m_fixed_sums.reserve(count);
  }
}

std::size_t Fiedler_database::memory_bytes() const {
  return m_float.size() * sizeof(float) + m_fixed.size() * sizeof(std::uint16_t) +
         m_fixed_sums.size() * sizeof(std::uint64_t);
}

void Fiedler_database::push_back(const Fiedler_feature& feature) {
  require_fits(feature, *this, "Fiedler_database::push_back");
  if (m_storage == Feature_storage::float32) {
    m_float.resize((m_size + 1) * m_stride);
    encode(feature, false, m_stride, m_float.data() + m_size * m_stride,
           [](double x) { return static_cast<float>(x); });
  } else {
    std::vector<std::uint16_t> row(m_stride);
    encode(feature, false, m_stride, row.data(),
           [](double x) { return to_fixed_point(x, "Fiedler_database::push_back"); });
    m_fixed.insert(m_fixed.end(), row.begin(), row.end());
    m_fixed_sums.push_back(std::accumulate(row.begin(), row.end(), std::uint64_t(0)));
  }
  ++m_size;
}

namespace {

/// Runs scan_range(begin, end) over [0, count) split into thread_count(threads, count) contiguous
/// ranges, one a thread (a range is the unit of the SIMD scan).
template <typename Scan>
void scan_in_ranges(std::size_t count, unsigned threads, const Scan& scan_range) {
  threads = internal::thread_count(threads, count);
  const std::size_t chunk = (count + threads - 1) / threads;
  internal::parallel_for(threads, threads, [&](std::size_t t) {
    scan_range(std::min(count, t * chunk), std::min(count, (t + 1) * chunk));
  });
}

}  // namespace

Fiedler_rows_view Fiedler_database::fixed_view() const {
  if (m_storage != Feature_storage::uint16)
    throw Parameter_error("Fiedler_database::fixed_view: the database stores float32 values");
  return {m_feature_length, m_block_size, m_stride, m_size, m_fixed.data(), m_fixed_sums.data()};
}

void fiedler_scan(const Fiedler_feature& query, const Fiedler_rows_view& view, double* out_distances,
                  unsigned threads) {
  if (query.block_size != view.block_size || static_cast<std::size_t>(query.feature.size()) != view.feature_length)
    throw Parameter_error("fiedler_scan: a feature of " + std::to_string(query.feature.size()) +
                          " values in blocks of " + std::to_string(query.block_size) + " for rows of " +
                          std::to_string(view.feature_length) + " in blocks of " + std::to_string(view.block_size));
  const std::size_t stride = view.stride;
  if (stride != internal::round_up(view.feature_length, 32))
    throw Parameter_error("fiedler_scan: rows of stride " + std::to_string(stride) + " for features of " +
                          std::to_string(view.feature_length) + " values (expected the length rounded up to 32)");
  std::vector<std::uint16_t> fixed_query(2 * stride);
  auto convert = [](double x) { return to_fixed_point(x, "fiedler_scan"); };
  encode(query, false, stride, fixed_query.data(), convert);
  encode(query, true, stride, fixed_query.data() + stride, convert);
  const std::uint64_t fixed_query_sum =
      std::accumulate(fixed_query.begin(), fixed_query.begin() + static_cast<std::ptrdiff_t>(stride), std::uint64_t(0));
  // Exact integers: sum |q - x| = sum q + sum x - 2 sum min(q, x), with one min a term instead
  // of two saturated subtractions and an or; the larger sum of minima is the smaller distance.
  scan_in_ranges(view.count, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      std::uint64_t forward, reversed;
      internal::sums_of_minima_two_orders(fixed_query.data(), fixed_query.data() + stride, view.rows + k * stride,
                                          stride, &forward, &reversed);
      const std::uint64_t distance = fixed_query_sum + view.sums[k] - 2 * std::max(forward, reversed);
      out_distances[k] = static_cast<double>(distance) / fixed_point_scale;
    }
  });
}

void fiedler_scan(const Fiedler_feature& query, const Fiedler_database& database,
                  double* out_distances, unsigned threads) {
  fiedler_scan(query, database, 0, database.size(), out_distances, threads);
}

void fiedler_scan(const Fiedler_feature& query, const Fiedler_database& database, std::size_t begin,
                  std::size_t end, double* out_distances, unsigned threads) {
  require_fits(query, database, "fiedler_scan");
  if (begin > end || end > database.size())
    throw Parameter_error("fiedler_scan: the range [" + std::to_string(begin) + ", " + std::to_string(end) +
                          ") of a database of " + std::to_string(database.size()) + " features");
  const std::size_t stride = database.stride();
  if (database.storage() == Feature_storage::uint16) {
    Fiedler_rows_view range = database.fixed_view();
    range.rows += begin * stride;
    range.sums += begin;
    range.count = end - begin;
    fiedler_scan(query, range, out_distances, threads);
    return;
  }
  std::vector<float> float_query(2 * stride);
  auto convert = [](double x) { return static_cast<float>(x); };
  encode(query, false, stride, float_query.data(), convert);
  encode(query, true, stride, float_query.data() + stride, convert);
  const float* rows = database.float_data() + begin * stride;
  scan_in_ranges(end - begin, threads, [&](std::size_t first, std::size_t last) {
    for (std::size_t k = first; k < last; ++k) {
      double forward, reversed;
      internal::l1_two_orders(float_query.data(), float_query.data() + stride, rows + k * stride, stride, &forward,
                              &reversed);
      out_distances[k] = std::min(forward, reversed);
    }
  });
}

namespace {

std::size_t positive_feature_length(std::size_t length) {
  if (length == 0) throw Parameter_error("Sorted_feature_database: a feature length of 0");
  return length;
}

}  // namespace

Sorted_feature_database::Sorted_feature_database(std::size_t feature_length, Feature_storage storage)
    : m_rows(positive_feature_length(feature_length), feature_length, storage) {}

void Sorted_feature_database::push_back(const Eigen::VectorXd& feature) {
  if (static_cast<std::size_t>(feature.size()) != feature_length())
    throw Parameter_error("Sorted_feature_database::push_back: a feature of " + std::to_string(feature.size()) +
                          " values for a database of " + std::to_string(feature_length()));
  if (storage() == Feature_storage::uint16)
    for (double value : feature) to_fixed_point(value, "Sorted_feature_database::push_back");
  Fiedler_feature one_block;
  one_block.feature = feature;
  one_block.block_size = feature_length();
  m_rows.push_back(one_block);
}

void sorted_pssd_scan(const Eigen::VectorXd& query, const Sorted_feature_database& database,
                      double* out_distances, unsigned threads) {
  sorted_pssd_scan(query, database, 0, database.size(), out_distances, threads);
}

void sorted_pssd_scan(const Eigen::VectorXd& query, const Sorted_feature_database& database, std::size_t begin,
                      std::size_t end, double* out_distances, unsigned threads) {
  const Fiedler_database& rows = database.rows();
  const std::size_t length = rows.feature_length(), stride = rows.stride();
  if (static_cast<std::size_t>(query.size()) != length)
    throw Parameter_error("sorted_pssd_scan: a feature of " + std::to_string(query.size()) +
                          " values for a database of " + std::to_string(length));
  if (begin > end || end > rows.size())
    throw Parameter_error("sorted_pssd_scan: the range [" + std::to_string(begin) + ", " + std::to_string(end) +
                          ") of a database of " + std::to_string(rows.size()) + " features");
  const std::size_t count = end - begin;
  if (rows.storage() == Feature_storage::uint16) {
    std::vector<std::uint16_t> fixed_query(stride, 0);
    for (std::size_t k = 0; k < length; ++k)
      fixed_query[k] = to_fixed_point(query(static_cast<Eigen::Index>(k)), "sorted_pssd_scan");
    const std::uint64_t query_sum = std::accumulate(fixed_query.begin(), fixed_query.end(), std::uint64_t(0));
    const std::uint16_t* fixed = rows.fixed_data() + begin * stride;
    const std::uint64_t* sums = rows.fixed_sums() + begin;
    // sum |q - x| = sum q + sum x - 2 sum min(q, x), exact in integers (see fiedler_scan()).
    scan_in_ranges(count, threads, [&](std::size_t first, std::size_t last) {
      for (std::size_t k = first; k < last; ++k) {
        const std::uint64_t minima = internal::sums_of_minima(fixed_query.data(), fixed + k * stride, stride);
        out_distances[k] = static_cast<double>(query_sum + sums[k] - 2 * minima) / fixed_point_scale;
      }
    });
    return;
  }
  std::vector<float> float_query(stride, 0.f);
  for (std::size_t k = 0; k < length; ++k) float_query[k] = static_cast<float>(query(static_cast<Eigen::Index>(k)));
  const float* values = rows.float_data() + begin * stride;
  scan_in_ranges(count, threads, [&](std::size_t first, std::size_t last) {
    for (std::size_t k = first; k < last; ++k)
      out_distances[k] = internal::l1_one_order(float_query.data(), values + k * stride, stride);
  });
}

}  // namespace isomatch
