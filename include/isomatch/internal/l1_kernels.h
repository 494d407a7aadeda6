// Vectorized distance kernels of the matching stage: descriptor-to-descriptor cost matrices for
// bipartite matching, and the L1 distance of a feature against a database row (in the two block
// orders of a Fiedler feature, or in one order for a sorted feature).
// AVX2 code paths when the library is compiled with AVX2, scalar loops otherwise; the results
// are the same up to rounding.
#ifndef ISOMATCH_INTERNAL_L1_KERNELS_H
#define ISOMATCH_INTERNAL_L1_KERNELS_H

#include <cstddef>
#include <cstdint>
#include <vector>

namespace isomatch {
namespace internal {

/// n rounded up to a multiple of `multiple` (the kernels' padded strides).
inline std::size_t round_up(std::size_t n, std::size_t multiple) { return (n + multiple - 1) / multiple * multiple; }

/// out[i * out_stride + j] = sum_k |a[i * d + k] - b[j * d + k]| for j < rows_b (the entries of
/// a row beyond rows_b are left as they are), computed as
/// max(0, (|a_i|_s + |b_j|_s) - 2 sum_k min(a_ik, b_jk)) with |x|_s the plain sum of a row, all
/// sums in increasing k: absolute error below 2 (d + 1) eps (sum_k |a_ik| + |b_jk|), exactly 0
/// for identical rows. `scratch` holds the transposed, padded copy of b and the row sums.
/// @return false if an entry is NaN or infinite (the output is then meaningless)
bool l1_cost_matrix(const double* a, std::size_t rows_a, const double* b, std::size_t rows_b,
                    std::size_t d, double* out, std::size_t out_stride,
                    std::vector<double>& scratch);

/// Fixed point of the integer bipartite matching: descriptor entries in [0, 1] rounded to
/// multiples of 2^-20 (to nearest, ties to even).
constexpr double descriptor_quantum = 1. / 1048576.;

/// Scratch memory of quantized_l1_cost_matrix().
struct Quantized_cost_scratch {
  std::vector<std::int32_t> a, transposed_b, sum_a, sum_b;
  std::vector<std::int64_t> wide_sums;
};

/// out[i * out_stride + j] = sum_k |qa_ik - qb_jk| for j < rows_b, qx = x / descriptor_quantum
/// rounded: the exact L1 distances of the rounded descriptors, in units of descriptor_quantum
/// (each within d * descriptor_quantum / 2 of the real-valued distance).
/// @return false, `out` then meaningless, if an entry is outside [0, 1] or NaN, or if a cost could
///         exceed max_integer_assignment_cost (the largest row sums of a and b add up to more)
bool quantized_l1_cost_matrix(const double* a, std::size_t rows_a, const double* b,
                              std::size_t rows_b, std::size_t d, std::int32_t* out,
                              std::size_t out_stride, Quantized_cost_scratch& scratch);

/// out[i * out_stride + j] = 1/2 sum_k (a_ik - b_jk)^2 / (a_ik + b_jk), terms with
/// a_ik + b_jk = 0 skipped, k in increasing order, for j < rows_b. @pre entries >= 0
void chi_squared_cost_matrix(const double* a, std::size_t rows_a, const double* b,
                             std::size_t rows_b, std::size_t d, double* out,
                             std::size_t out_stride, std::vector<double>& scratch);

/// L1 distances of a database row x to a query in its two block orders, in one pass over x:
/// *forward = sum_k |query[k] - x[k]|, *reversed = sum_k |reversed_query[k] - x[k]|.
/// @pre n is a multiple of 32 (rows are padded with zeros to the database stride)
void l1_two_orders(const float* query, const float* reversed_query, const float* x,
                   std::size_t n, double* forward, double* reversed);

/// Sums of minima on 16-bit fixed point values, in one pass over x:
/// *forward = sum_k min(query[k], x[k]), *reversed = sum_k min(reversed_query[k], x[k]), exact.
/// (With the plain sums, sum_k |q_k - x_k| = sum_k q_k + sum_k x_k - 2 sum_k min(q_k, x_k).)
/// @pre n is a multiple of 32
void sums_of_minima_two_orders(const std::uint16_t* query, const std::uint16_t* reversed_query,
                               const std::uint16_t* x, std::size_t n, std::uint64_t* forward,
                               std::uint64_t* reversed);

/// L1 distance of a database row x to a query in one order (the sorted features' scan), with the
/// float partial sums of l1_two_orders(): sum_k |query[k] - x[k]|.
/// @pre n is a multiple of 32
double l1_one_order(const float* query, const float* x, std::size_t n);

/// Sum of minima on 16-bit fixed point values in one order, exact: sum_k min(query[k], x[k]).
/// @pre n is a multiple of 32
std::uint64_t sums_of_minima(const std::uint16_t* query, const std::uint16_t* x, std::size_t n);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_L1_KERNELS_H
