// The cost-matrix and scan kernels of the matching stage (internal/l1_kernels.h): AVX2 paths when
// the library is compiled with AVX2, scalar loops otherwise.
#include <isomatch/internal/l1_kernels.h>

#include <isomatch/internal/linear_assignment.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace isomatch {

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

double l1_one_order(const float* query, const float* x, std::size_t n) {
#if defined(__AVX2__)
  const __m256 sign = _mm256_set1_ps(-0.f);
  auto term = [&](std::size_t k) {
    return _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(query + k), _mm256_loadu_ps(x + k)));
  };
  __m256 s0 = _mm256_setzero_ps(), s1 = s0, s2 = s0, s3 = s0;
  for (std::size_t k = 0; k < n; k += 32) {
    prefetch_ahead(x + k);
    prefetch_ahead(x + k + 16);
    s0 = _mm256_add_ps(s0, term(k));
    s1 = _mm256_add_ps(s1, term(k + 8));
    s2 = _mm256_add_ps(s2, term(k + 16));
    s3 = _mm256_add_ps(s3, term(k + 24));
  }
  return horizontal_sum(_mm256_add_ps(_mm256_add_ps(s0, s1), _mm256_add_ps(s2, s3)));
#else
  float partial[32] = {};
  for (std::size_t k = 0; k < n; k += 32)
    for (std::size_t l = 0; l < 32; ++l) partial[l] += std::abs(query[k + l] - x[k + l]);
  double sum = 0.;
  for (std::size_t l = 0; l < 32; ++l) sum += partial[l];
  return sum;
#endif
}

std::uint64_t sums_of_minima(const std::uint16_t* query, const std::uint16_t* x, std::size_t n) {
#if defined(__AVX2__)
  // As sums_of_minima_two_orders(): biased 16-bit minima added pairwise into 32-bit lanes, flushed
  // to 64 bits every 2^13 steps.
  const __m256i bias = _mm256_set1_epi16(static_cast<short>(0x8000));
  const __m256i ones = _mm256_set1_epi16(1);
  auto biased_minimum = [&](__m256i p, __m256i q) {
    return _mm256_madd_epi16(_mm256_xor_si256(_mm256_min_epu16(p, q), bias), ones);
  };
  auto load = [](const std::uint16_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); };
  std::int64_t total = 0;
  for (std::size_t start = 0; start < n; start += std::size_t(32) << 13) {
    const std::size_t end = std::min(n, start + (std::size_t(32) << 13));
    __m256i s0 = _mm256_setzero_si256(), s1 = s0;
    for (std::size_t k = start; k < end; k += 32) {
      prefetch_ahead(x + k);
      s0 = _mm256_add_epi32(s0, biased_minimum(load(query + k), load(x + k)));
      s1 = _mm256_add_epi32(s1, biased_minimum(load(query + k + 16), load(x + k + 16)));
    }
    total += horizontal_sum(s0) + horizontal_sum(s1);
  }
  return static_cast<std::uint64_t>(total + static_cast<std::int64_t>(n) * 32768);
#else
  std::uint64_t sum = 0;
  for (std::size_t k = 0; k < n; ++k) sum += std::min(query[k], x[k]);
  return sum;
#endif
}

}  // namespace internal

}  // namespace isomatch
