// The dense linear assignment solvers behind isomatch::solve_linear_assignment() and the
// bipartite matching of descriptors, on raw padded row-major arrays and with reusable scratch
// memory, so that a database scan that solves many assignments of one size allocates nothing per
// solve. Two instances of one Jonker-Volgenant solver: on doubles (any finite costs), and on
// 32-bit integers (small nonnegative costs), whose vector kernels handle twice as many columns
// per instruction and whose arithmetic is exact.
#ifndef ISOMATCH_INTERNAL_LINEAR_ASSIGNMENT_H
#define ISOMATCH_INTERNAL_LINEAR_ASSIGNMENT_H

#include <cstddef>
#include <cstdint>
#include <vector>

namespace isomatch {
namespace internal {

/// Row stride that solve_dense_assignment() needs for `columns` columns: a multiple of 4.
constexpr std::size_t assignment_stride(std::size_t columns) { return (columns + 3) / 4 * 4; }

/// Row stride that solve_integer_assignment() needs for `columns` columns: a multiple of 8.
constexpr std::size_t integer_assignment_stride(std::size_t columns) { return (columns + 7) / 8 * 8; }

/// Largest cost solve_integer_assignment() accepts. With costs up to 2^27, column duals kept
/// at or above lowest_integer_dual (the solver gives up below) and the padding cost 2^30, every
/// reduced cost and tentative distance stays below 2^31.
constexpr std::int32_t max_integer_assignment_cost = std::int32_t(1) << 27;
constexpr std::int32_t lowest_integer_dual = -(std::int32_t(1) << 28);

/// Cost of the padding entries of solve_integer_assignment()'s rows.
constexpr std::int32_t integer_padding_cost = std::int32_t(1) << 30;

/// Scratch memory of the solvers; grows to the largest problem solved with it. `Index` has the
/// width of `Value`, so that a vector of column indices lines up with a vector of values.
template <class Value, class Index>
struct Basic_assignment_workspace {
  std::vector<Value> column_dual;       // v_j: reduced cost of (i, j) is cost(i, j) - v_j - u_i
  std::vector<Value> distance;          // tentative augmenting path lengths to the columns
  std::vector<Index> row_column;        // column of each row, -1 if free
  std::vector<Index> column_row;        // row of each column, -1 if free
  std::vector<Index> predecessor;       // row from which each column was reached
  std::vector<std::size_t> free_rows, next_free_rows, free_columns, scanned;
  std::vector<Value> scanned_distance;
  std::vector<unsigned> column_minima;  // how many columns have their minimum on each row
};

using Assignment_workspace = Basic_assignment_workspace<double, std::int64_t>;
using Integer_assignment_workspace = Basic_assignment_workspace<std::int32_t, std::int32_t>;

/// Minimum-cost assignment of every row of a rows x columns cost array to a distinct column
/// (Jonker-Volgenant: column reduction with reduction transfer when square, augmenting row
/// reduction, then shortest augmenting paths; see isomatch::solve_linear_assignment()).
///
/// @pre 1 <= rows <= columns, stride == assignment_stride(columns), entries finite, and the
///      padding entries (i, j), columns <= j < stride, equal +infinity
/// @param cost row-major array, entry (i, j) at cost[i * stride + j]
/// @param row_to_column output array of `rows` column indices
/// @return sum of the assigned entries, in increasing row order
double solve_dense_assignment(const double* cost, std::size_t rows, std::size_t columns,
                              std::size_t stride, std::size_t* row_to_column,
                              Assignment_workspace& workspace);

/// The same solver on integer costs, exact. Returns false, leaving `row_to_column` and `total`
/// meaningless, if a column dual would fall below `lowest_dual` (the duals start at the column
/// minima and only decrease; 200,000 random and adversarial instances went no lower than
/// -2 max_integer_assignment_cost, so this guard is a safety net): solve_dense_assignment() on
/// the same costs, converted to double (exactly), then gives the optimum.
///
/// @pre 1 <= rows <= columns, stride == integer_assignment_stride(columns), entries in
///      [0, max_integer_assignment_cost], and the padding entries equal integer_padding_cost
/// @param total output: sum of the assigned entries
/// @param lowest_dual at least lowest_integer_dual (higher only to test the fallback)
bool solve_integer_assignment(const std::int32_t* cost, std::size_t rows, std::size_t columns,
                              std::size_t stride, std::size_t* row_to_column,
                              Integer_assignment_workspace& workspace, std::int64_t* total,
                              std::int32_t lowest_dual = lowest_integer_dual);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_LINEAR_ASSIGNMENT_H
