// Matching stage (paper Sect. 4.2): the linear assignment entry points (the solvers themselves are
// in linear_assignment.cpp), descriptor cost matrices (real-valued and quantized), bipartite
// graph matching, Fiedler-vector features and database scans.
#include <isomatch/matching.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/fiedler_ordering.h>
#include <isomatch/internal/parallel_for.h>
#include <isomatch/internal/l1_kernels.h>
#include <isomatch/internal/linear_assignment.h>

#include <Eigen/Eigenvalues>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/successive_shortest_path_nonnegative_weights.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace isomatch {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

std::size_t round_up(std::size_t n, std::size_t multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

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

// =============================================================================================
// Cost-matrix and scan kernels
// =============================================================================================

namespace internal {

namespace {

// b transposed to d x stride (stride = rows_b rounded up to 16, padding zero), so that the
// kernels read 16 consecutive columns of the cost matrix per descriptor component; followed by
// stride + extra zeros of room for the caller.
std::size_t transpose_padded(const double* b, std::size_t rows_b, std::size_t d,
                             std::vector<double>& out, std::size_t extra = 0) {
  const std::size_t stride = round_up(rows_b, 16);
  out.assign(d * stride + stride + extra, 0.);
  for (std::size_t j = 0; j < rows_b; ++j)
    for (std::size_t k = 0; k < d; ++k) out[k * stride + j] = b[j * d + k];
  return stride;
}

#if defined(__AVX2__)

inline double horizontal_sum(__m256d x) {
  const __m128d pair = _mm_add_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd(x, 1));
  return _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)));
}

// Sums in double of the eight float lanes.
inline double horizontal_sum(__m256 x) {
  const __m256d low = _mm256_cvtps_pd(_mm256_castps256_ps128(x));
  const __m256d high = _mm256_cvtps_pd(_mm256_extractf128_ps(x, 1));
  return horizontal_sum(_mm256_add_pd(low, high));
}

// A scan reads the query (in both block orders) from L1 while it streams the database through
// it; prefetching the stream into L2 two pages ahead keeps it from evicting the query, which
// measured 1.4 to 2 times faster scans from memory than the hardware prefetcher alone. Prefetches
// never fault, so the address may lie past the end of the database (hence integer arithmetic).
inline void prefetch_ahead(const void* p) {
  constexpr std::uintptr_t distance = 8192;
  _mm_prefetch(reinterpret_cast<const char*>(reinterpret_cast<std::uintptr_t>(p) + distance),
               _MM_HINT_T1);
}

inline std::int64_t horizontal_sum(__m256i x) {
  const __m256i low = _mm256_cvtepi32_epi64(_mm256_castsi256_si128(x));
  const __m256i high = _mm256_cvtepi32_epi64(_mm256_extracti128_si256(x, 1));
  alignas(32) std::int64_t lanes[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), _mm256_add_epi64(low, high));
  return lanes[0] + lanes[1] + lanes[2] + lanes[3];
}

// Writes a block of 16 results of one row, the part that lies inside the matrix.
inline void store_block(double* out, std::size_t count, __m256d r0, __m256d r1, __m256d r2,
                        __m256d r3) {
  if (count >= 16) {
    _mm256_storeu_pd(out, r0);
    _mm256_storeu_pd(out + 4, r1);
    _mm256_storeu_pd(out + 8, r2);
    _mm256_storeu_pd(out + 12, r3);
  } else {
    alignas(32) double block[16];
    _mm256_store_pd(block, r0);
    _mm256_store_pd(block + 4, r1);
    _mm256_store_pd(block + 8, r2);
    _mm256_store_pd(block + 12, r3);
    std::memcpy(out, block, count * sizeof(double));
  }
}

#endif

}  // namespace

bool l1_cost_matrix(const double* a, std::size_t rows_a, const double* b, std::size_t rows_b,
                    std::size_t d, double* out, std::size_t out_stride,
                    std::vector<double>& scratch) {
  // Row sums, each added in increasing k like the sums of minima below, so that identical rows
  // cancel exactly. A NaN or infinite entry makes its row sum NaN or infinite.
  const std::size_t stride = transpose_padded(b, rows_b, d, scratch, rows_a);
  const double* bt = scratch.data();
  double* sum_b = scratch.data() + d * stride;
  double* sum_a = sum_b + stride;
  for (std::size_t k = 0; k < d; ++k)
    for (std::size_t j = 0; j < rows_b; ++j) sum_b[j] += bt[k * stride + j];
  for (std::size_t i = 0; i < rows_a; ++i) {
    double sum = 0.;
    for (std::size_t k = 0; k < d; ++k) sum += a[i * d + k];
    sum_a[i] = sum;
  }
  double check = 0.;  // x * 0 is NaN exactly when x is NaN or infinite
  for (std::size_t j = 0; j < rows_b; ++j) check += sum_b[j] * 0.;
  for (std::size_t i = 0; i < rows_a; ++i) check += sum_a[i] * 0.;
  if (!(check == 0.)) return false;
#if defined(__AVX2__)
  // |x - y| = x + y - 2 min(x, y): one min and one add a term instead of a subtraction, an
  // absolute value and an add. The adds go to the FMA ports as t * 1 + s (the same rounded
  // sum), which leaves the other ports to the minima.
#if defined(__FMA__)
  const __m256d one = _mm256_set1_pd(1.);
  auto accumulate = [&](__m256d sum, __m256d x, __m256d y) {
    return _mm256_fmadd_pd(_mm256_min_pd(x, y), one, sum);
  };
#else
  auto accumulate = [&](__m256d sum, __m256d x, __m256d y) {
    return _mm256_add_pd(sum, _mm256_min_pd(x, y));
  };
#endif
  const __m256d zero = _mm256_setzero_pd();
  auto finish = [&](__m256d row_sum, const double* column_sums, __m256d minima) {
    return _mm256_max_pd(zero, _mm256_sub_pd(_mm256_add_pd(row_sum, _mm256_loadu_pd(column_sums)),
                                             _mm256_add_pd(minima, minima)));
  };
  // Two rows of a against 16 columns: 8 accumulators stay in registers over the d components,
  // each loaded column vector serves both rows.
  for (std::size_t i = 0; i < rows_a; i += 2) {
    const bool pair = i + 1 < rows_a;
    const double* a0 = a + i * d;
    const double* a1 = pair ? a0 + d : a0;
    const __m256d r0 = _mm256_set1_pd(sum_a[i]), r1 = _mm256_set1_pd(sum_a[pair ? i + 1 : i]);
    for (std::size_t jb = 0; jb < rows_b; jb += 16) {
      __m256d s00 = _mm256_setzero_pd(), s01 = s00, s02 = s00, s03 = s00;
      __m256d s10 = s00, s11 = s00, s12 = s00, s13 = s00;
      const double* column = bt + jb;
      for (std::size_t k = 0; k < d; ++k, column += stride) {
        const __m256d b0 = _mm256_loadu_pd(column), b1 = _mm256_loadu_pd(column + 4);
        const __m256d b2 = _mm256_loadu_pd(column + 8), b3 = _mm256_loadu_pd(column + 12);
        const __m256d x0 = _mm256_broadcast_sd(a0 + k), x1 = _mm256_broadcast_sd(a1 + k);
        s00 = accumulate(s00, x0, b0);
        s01 = accumulate(s01, x0, b1);
        s02 = accumulate(s02, x0, b2);
        s03 = accumulate(s03, x0, b3);
        s10 = accumulate(s10, x1, b0);
        s11 = accumulate(s11, x1, b1);
        s12 = accumulate(s12, x1, b2);
        s13 = accumulate(s13, x1, b3);
      }
      const double* sb = sum_b + jb;
      const std::size_t count = rows_b - jb;
      store_block(out + i * out_stride + jb, count, finish(r0, sb, s00), finish(r0, sb + 4, s01),
                  finish(r0, sb + 8, s02), finish(r0, sb + 12, s03));
      if (pair)
        store_block(out + (i + 1) * out_stride + jb, count, finish(r1, sb, s10),
                    finish(r1, sb + 4, s11), finish(r1, sb + 8, s12), finish(r1, sb + 12, s13));
    }
  }
#else
  for (std::size_t i = 0; i < rows_a; ++i)
    for (std::size_t j = 0; j < rows_b; ++j) {
      double minima = 0.;
      for (std::size_t k = 0; k < d; ++k) minima += std::min(a[i * d + k], b[j * d + k]);
      out[i * out_stride + j] = std::max(0., (sum_a[i] + sum_b[j]) - (minima + minima));
    }
#endif
  return true;
}

namespace {

bool in_unit_interval(double value) { return value >= 0. && value <= 1.; }

// value / descriptor_quantum rounded to nearest; 0 for a value outside [0, 1] or NaN (which the
// caller rejects), whose conversion to int would be undefined.
std::int32_t quantized(double value) {
  return in_unit_interval(value) ? static_cast<std::int32_t>(std::nearbyint(value / descriptor_quantum)) : 0;
}

// Sums of the rows of a rows x d row-major matrix (columns of its d x stride transpose), in 64
// bits, stored clamped to 32 bits; returns the largest. Contiguous inner loops, which GCC
// vectorizes.
std::int64_t row_sums(const std::int32_t* q, std::size_t rows, std::size_t d,
                      std::vector<std::int32_t>& sums) {
  std::int64_t largest = 0;
  sums.assign(rows, 0);
  for (std::size_t i = 0; i < rows; ++i) {
    std::int64_t sum = 0;
    for (std::size_t k = 0; k < d; ++k) sum += q[i * d + k];
    largest = std::max(largest, sum);
    sums[i] = static_cast<std::int32_t>(std::min<std::int64_t>(sum, max_integer_assignment_cost));
  }
  return largest;
}

std::int64_t column_sums(const std::int32_t* transposed, std::size_t rows, std::size_t d,
                         std::size_t stride, std::vector<std::int64_t>& wide,
                         std::vector<std::int32_t>& sums) {
  wide.assign(rows, 0);
  for (std::size_t k = 0; k < d; ++k)
    for (std::size_t j = 0; j < rows; ++j) wide[j] += transposed[k * stride + j];
  std::int64_t largest = 0;
  sums.assign(rows, 0);
  for (std::size_t j = 0; j < rows; ++j) {
    largest = std::max(largest, wide[j]);
    sums[j] = static_cast<std::int32_t>(std::min<std::int64_t>(wide[j], max_integer_assignment_cost));
  }
  return largest;
}

#if defined(__AVX2__)

// Quantizes 4 values; `outside` collects the lanes outside [0, 1] or NaN (unordered
// comparisons). The conversion rounds with the current rounding mode, to nearest by default, as
// nearbyint in quantized().
inline __m128i quantize4(__m256d value, __m256d& outside) {
  outside = _mm256_or_pd(outside, _mm256_cmp_pd(value, _mm256_setzero_pd(), _CMP_NGE_UQ));
  outside = _mm256_or_pd(outside, _mm256_cmp_pd(value, _mm256_set1_pd(1.), _CMP_NLE_UQ));
  return _mm256_cvtpd_epi32(_mm256_mul_pd(value, _mm256_set1_pd(1. / descriptor_quantum)));
}

#endif

}  // namespace

bool quantized_l1_cost_matrix(const double* a, std::size_t rows_a, const double* b,
                              std::size_t rows_b, std::size_t d, std::int32_t* out,
                              std::size_t out_stride, Quantized_cost_scratch& s) {
  // b is quantized into its transpose, d x stride (stride = rows_b rounded up to 16, padding
  // zero), so that the kernel reads 16 consecutive columns of the cost matrix per component.
  const std::size_t stride = round_up(rows_b, 16);
  s.a.resize(rows_a * d);
  s.transposed_b.assign(d * stride, 0);
  std::int32_t* bt = s.transposed_b.data();
  bool in_range = true;
  std::size_t k0 = 0, j0 = 0;  // the scalar loops below finish what the vector loops leave
#if defined(__AVX2__)
  __m256d outside = _mm256_setzero_pd();
  for (; k0 + 4 <= rows_a * d; k0 += 4)
    _mm_storeu_si128(reinterpret_cast<__m128i*>(s.a.data() + k0), quantize4(_mm256_loadu_pd(a + k0), outside));
  // 4 x 4 blocks of b transposed in registers, then quantized 4 columns at a time.
  for (; j0 + 4 <= rows_b; j0 += 4) {
    std::size_t k = 0;
    for (; k + 4 <= d; k += 4) {
      const __m256d r0 = _mm256_loadu_pd(b + j0 * d + k), r1 = _mm256_loadu_pd(b + (j0 + 1) * d + k);
      const __m256d r2 = _mm256_loadu_pd(b + (j0 + 2) * d + k), r3 = _mm256_loadu_pd(b + (j0 + 3) * d + k);
      const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
      const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
      const __m256d columns[4] = {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
                                  _mm256_permute2f128_pd(t0, t2, 0x31), _mm256_permute2f128_pd(t1, t3, 0x31)};
      for (std::size_t c = 0; c < 4; ++c)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(bt + (k + c) * stride + j0), quantize4(columns[c], outside));
    }
    for (; k < d; ++k)
      for (std::size_t j = j0; j < j0 + 4; ++j) {
        in_range &= in_unit_interval(b[j * d + k]);
        bt[k * stride + j] = quantized(b[j * d + k]);
      }
  }
  in_range &= _mm256_movemask_pd(outside) == 0;
#endif
  for (; k0 < rows_a * d; ++k0) {
    in_range &= in_unit_interval(a[k0]);
    s.a[k0] = quantized(a[k0]);
  }
  for (std::size_t j = j0; j < rows_b; ++j)
    for (std::size_t k = 0; k < d; ++k) {
      in_range &= in_unit_interval(b[j * d + k]);
      bt[k * stride + j] = quantized(b[j * d + k]);
    }
  if (!in_range) return false;
  // Checked before the 32-bit kernel: |qa - qb| = qa + qb - 2 min(qa, qb), and every partial sum
  // of minima is at most the smaller row sum.
  if (row_sums(s.a.data(), rows_a, d, s.sum_a) + column_sums(bt, rows_b, d, stride, s.wide_sums, s.sum_b) >
      max_integer_assignment_cost)
    return false;
#if defined(__AVX2__)
  // Four rows of a against 16 columns: 8 accumulators of 8 int32 stay in registers over the d
  // components, and each pair of loaded column vectors serves the four rows.
  s.sum_b.resize(stride, 0);
  auto load = [](const std::int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); };
  for (std::size_t i = 0; i < rows_a; i += 4) {
    const std::int32_t* row[4];
    for (std::size_t t = 0; t < 4; ++t) row[t] = s.a.data() + std::min(i + t, rows_a - 1) * d;
    for (std::size_t jb = 0; jb < rows_b; jb += 16) {
      __m256i m00 = _mm256_setzero_si256(), m01 = m00, m10 = m00, m11 = m00;
      __m256i m20 = m00, m21 = m00, m30 = m00, m31 = m00;
      const std::int32_t* column = bt + jb;
      for (std::size_t k = 0; k < d; ++k, column += stride) {
        const __m256i b0 = load(column), b1 = load(column + 8);
        const __m256i x0 = _mm256_set1_epi32(row[0][k]), x1 = _mm256_set1_epi32(row[1][k]);
        const __m256i x2 = _mm256_set1_epi32(row[2][k]), x3 = _mm256_set1_epi32(row[3][k]);
        m00 = _mm256_add_epi32(_mm256_min_epi32(x0, b0), m00);
        m01 = _mm256_add_epi32(_mm256_min_epi32(x0, b1), m01);
        m10 = _mm256_add_epi32(_mm256_min_epi32(x1, b0), m10);
        m11 = _mm256_add_epi32(_mm256_min_epi32(x1, b1), m11);
        m20 = _mm256_add_epi32(_mm256_min_epi32(x2, b0), m20);
        m21 = _mm256_add_epi32(_mm256_min_epi32(x2, b1), m21);
        m30 = _mm256_add_epi32(_mm256_min_epi32(x3, b0), m30);
        m31 = _mm256_add_epi32(_mm256_min_epi32(x3, b1), m31);
        // Without this (empty) statement GCC 12 computes each sum into a temporary and copies
        // all eight back once per iteration, 30% more instructions in the loop.
        asm("" : "+x"(m00), "+x"(m01), "+x"(m10), "+x"(m11), "+x"(m20), "+x"(m21), "+x"(m30), "+x"(m31));
      }
      const __m256i minima[4][2] = {{m00, m01}, {m10, m11}, {m20, m21}, {m30, m31}};
      const __m256i sum_b0 = load(s.sum_b.data() + jb), sum_b1 = load(s.sum_b.data() + jb + 8);
      // The lanes of the block inside the matrix (a row's entries past rows_b may be the next
      // row's, already written).
      const std::size_t count = std::min<std::size_t>(16, rows_b - jb);
      const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
      const __m256i mask0 = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(count)), lane);
      const __m256i mask1 = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(count) - 8), lane);
      for (std::size_t t = 0; t < 4 && i + t < rows_a; ++t) {
        const __m256i sum_a = _mm256_set1_epi32(s.sum_a[i + t]);
        const __m256i c0 = _mm256_sub_epi32(_mm256_add_epi32(sum_a, sum_b0), _mm256_add_epi32(minima[t][0], minima[t][0]));
        const __m256i c1 = _mm256_sub_epi32(_mm256_add_epi32(sum_a, sum_b1), _mm256_add_epi32(minima[t][1], minima[t][1]));
        std::int32_t* o = out + (i + t) * out_stride + jb;
        if (count == 16) {
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(o), c0);
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + 8), c1);
        } else {
          _mm256_maskstore_epi32(o, mask0, c0);
          if (count > 8) _mm256_maskstore_epi32(o + 8, mask1, c1);
        }
      }
    }
  }
#else
  for (std::size_t i = 0; i < rows_a; ++i)
    for (std::size_t j = 0; j < rows_b; ++j) {
      std::int32_t minima = 0;
      for (std::size_t k = 0; k < d; ++k) minima += std::min(s.a[i * d + k], bt[k * stride + j]);
      out[i * out_stride + j] = s.sum_a[i] + s.sum_b[j] - 2 * minima;
    }
#endif
  return true;
}

void chi_squared_cost_matrix(const double* a, std::size_t rows_a, const double* b,
                             std::size_t rows_b, std::size_t d, double* out,
                             std::size_t out_stride, std::vector<double>& scratch) {
#if defined(__AVX2__)
  const std::size_t stride = transpose_padded(b, rows_b, d, scratch);
  const double* bt = scratch.data();
  const __m256d zero = _mm256_setzero_pd();
  const __m256d half = _mm256_set1_pd(0.5);
  for (std::size_t i = 0; i < rows_a; ++i) {
    const double* ai = a + i * d;
    for (std::size_t jb = 0; jb < rows_b; jb += 16) {
      __m256d s[4] = {zero, zero, zero, zero};
      const double* column = bt + jb;
      for (std::size_t k = 0; k < d; ++k, column += stride) {
        const __m256d x = _mm256_broadcast_sd(ai + k);
        for (int q = 0; q < 4; ++q) {
          const __m256d y = _mm256_loadu_pd(column + 4 * q);
          const __m256d difference = _mm256_sub_pd(x, y);
          const __m256d total = _mm256_add_pd(x, y);
          // 0/0 on empty bins gives NaN, which the mask clears.
          const __m256d term = _mm256_div_pd(_mm256_mul_pd(difference, difference), total);
          s[q] = _mm256_add_pd(s[q], _mm256_and_pd(_mm256_cmp_pd(total, zero, _CMP_GT_OQ), term));
        }
      }
      store_block(out + i * out_stride + jb, rows_b - jb, _mm256_mul_pd(half, s[0]),
                  _mm256_mul_pd(half, s[1]), _mm256_mul_pd(half, s[2]), _mm256_mul_pd(half, s[3]));
    }
  }
#else
  (void)scratch;
  for (std::size_t i = 0; i < rows_a; ++i)
    for (std::size_t j = 0; j < rows_b; ++j) {
      double sum = 0.;
      for (std::size_t k = 0; k < d; ++k) {
        const double x = a[i * d + k], y = b[j * d + k];
        const double difference = x - y;
        if (x + y > 0.) sum += difference * difference / (x + y);
      }
      out[i * out_stride + j] = 0.5 * sum;
    }
#endif
}

void l1_two_orders(const float* query, const float* reversed_query, const float* x,
                   std::size_t n, double* forward, double* reversed) {
#if defined(__AVX2__)
  const __m256 sign = _mm256_set1_ps(-0.f);
  __m256 f0 = _mm256_setzero_ps(), f1 = f0, f2 = f0, f3 = f0;
  __m256 r0 = f0, r1 = f0, r2 = f0, r3 = f0;
  for (std::size_t k = 0; k < n; k += 32) {
    prefetch_ahead(x + k);
    prefetch_ahead(x + k + 16);
    const __m256 x0 = _mm256_loadu_ps(x + k), x1 = _mm256_loadu_ps(x + k + 8);
    const __m256 x2 = _mm256_loadu_ps(x + k + 16), x3 = _mm256_loadu_ps(x + k + 24);
    f0 = _mm256_add_ps(f0, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(query + k), x0)));
    f1 = _mm256_add_ps(f1, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(query + k + 8), x1)));
    f2 = _mm256_add_ps(f2, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(query + k + 16), x2)));
    f3 = _mm256_add_ps(f3, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(query + k + 24), x3)));
    r0 = _mm256_add_ps(r0, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(reversed_query + k), x0)));
    r1 = _mm256_add_ps(r1, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(reversed_query + k + 8), x1)));
    r2 = _mm256_add_ps(r2, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(reversed_query + k + 16), x2)));
    r3 = _mm256_add_ps(r3, _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(reversed_query + k + 24), x3)));
  }
  *forward = horizontal_sum(_mm256_add_ps(_mm256_add_ps(f0, f1), _mm256_add_ps(f2, f3)));
  *reversed = horizontal_sum(_mm256_add_ps(_mm256_add_ps(r0, r1), _mm256_add_ps(r2, r3)));
#else
  // 32 float partial sums, as the vector path.
  float f[32] = {}, r[32] = {};
  for (std::size_t k = 0; k < n; k += 32)
    for (std::size_t l = 0; l < 32; ++l) {
      f[l] += std::abs(query[k + l] - x[k + l]);
      r[l] += std::abs(reversed_query[k + l] - x[k + l]);
    }
  double sf = 0., sr = 0.;
  for (std::size_t l = 0; l < 32; ++l) {
    sf += f[l];
    sr += r[l];
  }
  *forward = sf;
  *reversed = sr;
#endif
}

void sums_of_minima_two_orders(const std::uint16_t* query, const std::uint16_t* reversed_query,
                               const std::uint16_t* x, std::size_t n, std::uint64_t* forward,
                               std::uint64_t* reversed) {
#if defined(__AVX2__)
  // min(q, x) of unsigned 16-bit lanes is in [0, 65535]; biased by -32768 it is a signed 16-bit
  // value that _mm256_madd_epi16 adds pairwise into 32-bit lanes. A 32-bit lane gains at most
  // 2^17 per 32 values, so the partial sums are flushed to 64 bits every 2^13 steps.
  const __m256i bias = _mm256_set1_epi16(static_cast<short>(0x8000));
  const __m256i ones = _mm256_set1_epi16(1);
  auto biased_minimum = [&](__m256i p, __m256i q) {
    return _mm256_madd_epi16(_mm256_xor_si256(_mm256_min_epu16(p, q), bias), ones);
  };
  std::int64_t total_forward = 0, total_reversed = 0;
  for (std::size_t start = 0; start < n; start += std::size_t(32) << 13) {
    const std::size_t end = std::min(n, start + (std::size_t(32) << 13));
    __m256i f0 = _mm256_setzero_si256(), f1 = f0, r0 = f0, r1 = f0;
    for (std::size_t k = start; k < end; k += 32) {
      prefetch_ahead(x + k);
      const __m256i x0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + k));
      const __m256i x1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + k + 16));
      const __m256i q0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + k));
      const __m256i q1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + k + 16));
      const __m256i p0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(reversed_query + k));
      const __m256i p1 =
          _mm256_loadu_si256(reinterpret_cast<const __m256i*>(reversed_query + k + 16));
      f0 = _mm256_add_epi32(f0, biased_minimum(q0, x0));
      f1 = _mm256_add_epi32(f1, biased_minimum(q1, x1));
      r0 = _mm256_add_epi32(r0, biased_minimum(p0, x0));
      r1 = _mm256_add_epi32(r1, biased_minimum(p1, x1));
    }
    total_forward += horizontal_sum(f0) + horizontal_sum(f1);
    total_reversed += horizontal_sum(r0) + horizontal_sum(r1);
  }
  const std::int64_t unbias = static_cast<std::int64_t>(n) * 32768;
  *forward = static_cast<std::uint64_t>(total_forward + unbias);
  *reversed = static_cast<std::uint64_t>(total_reversed + unbias);
#else
  std::uint64_t sf = 0, sr = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sf += std::min(query[k], x[k]);
    sr += std::min(reversed_query[k], x[k]);
  }
  *forward = sf;
  *reversed = sr;
#endif
}

}  // namespace internal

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

namespace internal {

Eigen::MatrixXd proximity_laplacian(const Eigen::MatrixXd& g) {
  const Eigen::Index r = g.rows();
  Eigen::MatrixXd laplacian = Eigen::MatrixXd::Zero(r, r);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = i + 1; j < r; ++j) {
      const double w = std::exp(-0.5 * (g(i, j) + g(j, i)));
      laplacian(i, j) = laplacian(j, i) = -w;
      laplacian(i, i) += w;
      laplacian(j, j) += w;
    }
  return laplacian;
}

Fiedler_feature fiedler_feature_from_vector(const Descriptor_matrix& pssd,
                                            const Eigen::VectorXd& fiedler_vector,
                                            double algebraic_connectivity, double fiedler_gap) {
  const std::size_t r = static_cast<std::size_t>(pssd.rows());
  const std::size_t d = static_cast<std::size_t>(pssd.cols());
  Fiedler_feature result;
  result.order.resize(r);
  std::iota(result.order.begin(), result.order.end(), std::size_t(0));
  if (r > 1)
    std::sort(result.order.begin(), result.order.end(), [&](std::size_t i, std::size_t j) {
      const double fi = fiedler_vector(static_cast<Eigen::Index>(i));
      const double fj = fiedler_vector(static_cast<Eigen::Index>(j));
      return fi > fj || (fi == fj && i < j);
    });
  result.feature.resize(static_cast<Eigen::Index>(r * d));
  for (std::size_t p = 0; p < r; ++p)
    result.feature.segment(static_cast<Eigen::Index>(p * d), static_cast<Eigen::Index>(d)) =
        pssd.row(static_cast<Eigen::Index>(result.order[p])).transpose();
  result.block_size = d;
  result.fiedler_vector = fiedler_vector;
  result.algebraic_connectivity = algebraic_connectivity;
  result.fiedler_gap = fiedler_gap;
  return result;
}

}  // namespace internal

Eigen::VectorXd sorted_pssd_feature(const Descriptor_matrix& pssd) {
  if (pssd.size() == 0) throw Parameter_error("sorted_pssd_feature: empty descriptor set");
  if (!pssd.allFinite()) throw Parameter_error("sorted_pssd_feature: a descriptor has a NaN or infinite entry");
  const Eigen::Index r = pssd.rows();
  Eigen::VectorXd feature(pssd.size());
  for (Eigen::Index c = 0; c < pssd.cols(); ++c) {
    feature.segment(c * r, r) = pssd.col(c);
    std::sort(feature.data() + c * r, feature.data() + (c + 1) * r);
  }
  return feature;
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
      m_stride(round_up(feature_length, 32)),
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
  if (stride != round_up(view.feature_length, 32))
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
  require_fits(query, database, "fiedler_scan");
  if (database.storage() == Feature_storage::uint16) {
    fiedler_scan(query, database.fixed_view(), out_distances, threads);
    return;
  }
  const std::size_t stride = database.stride();
  std::vector<float> float_query(2 * stride);
  auto convert = [](double x) { return static_cast<float>(x); };
  encode(query, false, stride, float_query.data(), convert);
  encode(query, true, stride, float_query.data() + stride, convert);
  const float* rows = database.float_data();
  scan_in_ranges(database.size(), threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      double forward, reversed;
      internal::l1_two_orders(float_query.data(), float_query.data() + stride, rows + k * stride, stride, &forward,
                              &reversed);
      out_distances[k] = std::min(forward, reversed);
    }
  });
}

}  // namespace isomatch
