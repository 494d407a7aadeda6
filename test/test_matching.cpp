// Matching stage (paper Sect. 4.2): the dense assignment solver against Boost.Graph's min-cost
// flow and brute force, the cost-matrix kernels against plain loops, the invariants of bipartite
// matching (zero on a permutation of itself, symmetry), the Fiedler ordering (sign of the
// eigenvector, seriation of points on a line, repeated lambda_2) and the database scan against
// the scalar double reference.
#define BOOST_TEST_MODULE matching
#include <boost/test/unit_test.hpp>

#include <isomatch/exceptions.h>
#include <isomatch/internal/fiedler_ordering.h>
#include <isomatch/internal/l1_kernels.h>
#include <isomatch/internal/linear_assignment.h>
#include <isomatch/matching.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

using namespace isomatch;

namespace {

constexpr double epsilon = std::numeric_limits<double>::epsilon();

// PSSD-like rows: B histogram bins summing to 1 with a decaying profile, then 4 values in [0, 1].
Descriptor_matrix random_descriptors(Eigen::Index r, Eigen::Index bins, std::mt19937_64& rng) {
  Descriptor_matrix m(r, bins + 4);
  std::gamma_distribution<double> gamma(2., 1.);
  std::uniform_real_distribution<double> uniform(0., 1.);
  for (Eigen::Index i = 0; i < r; ++i) {
    double sum = 0.;
    for (Eigen::Index k = 0; k < bins; ++k) sum += m(i, k) = gamma(rng) * std::exp(-0.1 * k);
    m.row(i).head(bins) /= sum;
    for (Eigen::Index k = bins; k < bins + 4; ++k) m(i, k) = uniform(rng);
  }
  return m;
}

std::vector<std::size_t> random_permutation(std::size_t n, std::mt19937_64& rng) {
  std::vector<std::size_t> p(n);
  std::iota(p.begin(), p.end(), std::size_t(0));
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

// b.row(p[i]) = a.row(i).
Descriptor_matrix permute_rows(const Descriptor_matrix& a, const std::vector<std::size_t>& p) {
  Descriptor_matrix b(a.rows(), a.cols());
  for (std::size_t i = 0; i < p.size(); ++i)
    b.row(static_cast<Eigen::Index>(p[i])) = a.row(static_cast<Eigen::Index>(i));
  return b;
}

// Checks that `assignment` is an injection of min(n, m) rows into distinct columns, unmatched
// rows marked, and that its cost is the sum of its entries: exactly when summed in row order as
// documented for Linear_assignment, else within `tolerance`.
void check_assignment(const Cost_matrix& cost, const Linear_assignment& assignment,
                      double tolerance = 0.) {
  const std::size_t n = static_cast<std::size_t>(cost.rows());
  const std::size_t m = static_cast<std::size_t>(cost.cols());
  BOOST_REQUIRE_EQUAL(assignment.row_to_column.size(), n);
  std::vector<char> used(m, 0);
  std::size_t matched = 0;
  double sum = 0.;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = assignment.row_to_column[i];
    if (j == Linear_assignment::unmatched) continue;
    BOOST_REQUIRE_LT(j, m);
    BOOST_REQUIRE(!used[j]);
    used[j] = 1;
    ++matched;
    sum += cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
  BOOST_REQUIRE_EQUAL(matched, std::min(n, m));
  if (tolerance == 0.)
    BOOST_TEST(assignment.cost == sum);
  else
    BOOST_TEST(std::abs(assignment.cost - sum) <= tolerance);
}

// Minimum over all injections of the rows into the columns (n <= m small).
double brute_force_assignment(const Cost_matrix& cost) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  std::vector<Eigen::Index> columns(static_cast<std::size_t>(m));
  std::iota(columns.begin(), columns.end(), Eigen::Index(0));
  double best = std::numeric_limits<double>::infinity();
  // Every injection is the first n entries of some permutation of the columns.
  do {
    double sum = 0.;
    for (Eigen::Index i = 0; i < n; ++i) sum += cost(i, columns[static_cast<std::size_t>(i)]);
    best = std::min(best, sum);
  } while (std::next_permutation(columns.begin(), columns.end()));
  return best;
}

enum class Cost_kind { uniform, small_integers, all_equal, zeros, dynamic_range, signed_values };

Cost_matrix random_costs(Eigen::Index n, Eigen::Index m, Cost_kind kind, std::mt19937_64& rng) {
  Cost_matrix c(n, m);
  std::uniform_real_distribution<double> uniform(0., 1.);
  std::uniform_int_distribution<int> small(0, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      switch (kind) {
        case Cost_kind::uniform: c(i, j) = uniform(rng); break;
        case Cost_kind::small_integers: c(i, j) = small(rng); break;
        case Cost_kind::all_equal: c(i, j) = 2.5; break;
        case Cost_kind::zeros: c(i, j) = uniform(rng) < 0.7 ? 0. : uniform(rng); break;
        case Cost_kind::dynamic_range: c(i, j) = std::pow(10., 12. * uniform(rng) - 6.); break;
        case Cost_kind::signed_values: c(i, j) = 200. * uniform(rng) - 100.; break;
      }
    }
  return c;
}

bool integer_valued(const Cost_matrix& c) { return (c.array() == c.array().round()).all(); }

// The integer costs that bipartite matching solves on descriptors in [0, 1], by plain loops:
// sum_k |round(a_ik 2^20) - round(b_jk 2^20)|.
Cost_matrix quantized_l1_costs(const Descriptor_matrix& a, const Descriptor_matrix& b) {
  auto quantized = [](double x) { return std::nearbyint(std::ldexp(x, 20)); };
  Cost_matrix c(a.rows(), b.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < b.rows(); ++j) {
      double sum = 0.;
      for (Eigen::Index k = 0; k < a.cols(); ++k) sum += std::abs(quantized(a(i, k)) - quantized(b(j, k)));
      c(i, j) = sum;
    }
  return c;
}

// How far bipartite matching's optimum on rounded descriptors can be from the real-valued one:
// each entry moves by at most 2^-21, each cost by d 2^-20, the optimum by min(r1, r2) d 2^-20.
double quantization_bound(const Descriptor_matrix& a, const Descriptor_matrix& b) {
  return static_cast<double>(std::min(a.rows(), b.rows()) * a.cols()) * std::ldexp(1., -20);
}

// Tolerance between two optimal costs: 1e-9 relative, plus the rounding of the reduced costs
// (16 ulp of the largest entry per matched row) and the min-cost flow's grid step h, documented
// as h < 2 (n + m + 2) range / 2^59.
double optimal_cost_tolerance(const Cost_matrix& c, double optimum) {
  const double n = static_cast<double>(c.rows()), m = static_cast<double>(c.cols());
  const double range = c.maxCoeff() - c.minCoeff();
  const double grid = 2. * (n + m + 2.) * range / std::ldexp(1., 59);
  return 1e-9 * std::abs(optimum) + std::min(n, m) * (16. * epsilon * c.cwiseAbs().maxCoeff() + grid);
}

}  // namespace

// =============================================================================================
// Linear assignment
// =============================================================================================

BOOST_AUTO_TEST_CASE(dense_solver_matches_min_cost_flow_on_random_and_degenerate_costs) {
  std::mt19937_64 rng(20240601);
  const Cost_kind kinds[] = {Cost_kind::uniform,      Cost_kind::small_integers,
                             Cost_kind::all_equal,    Cost_kind::zeros,
                             Cost_kind::dynamic_range, Cost_kind::signed_values};
  std::uniform_int_distribution<int> size(1, 12);
  std::size_t instances = 0;
  double worst_relative = 0.;
  for (int trial = 0; trial < 3000; ++trial) {
    const Cost_kind kind = kinds[trial % 6];
    const Eigen::Index n = size(rng);
    // Two thirds square, one third rectangular either way.
    const Eigen::Index m = trial % 3 == 2 ? size(rng) : n;
    const Cost_matrix cost = random_costs(n, m, kind, rng);
    const Linear_assignment dense = solve_linear_assignment(cost);
    const Linear_assignment flow = solve_linear_assignment_min_cost_flow(cost);
    check_assignment(cost, dense);
    check_assignment(cost, flow);
    if (integer_valued(cost)) {
      // Integer costs are solved exactly by both (the flow's grid holds them exactly).
      BOOST_TEST(dense.cost == flow.cost);
    } else {
      BOOST_TEST(std::abs(dense.cost - flow.cost) <= optimal_cost_tolerance(cost, flow.cost));
    }
    if (flow.cost != 0.)
      worst_relative = std::max(worst_relative, std::abs(dense.cost - flow.cost) / std::abs(flow.cost));
  }
  BOOST_TEST_MESSAGE("dense vs min-cost flow: " << instances << " instances, largest relative "
                                                << "difference " << worst_relative);
}

BOOST_AUTO_TEST_CASE(dense_solver_matches_min_cost_flow_on_larger_descriptor_costs) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index r = 10 + 5 * (trial % 11);  // 10 .. 60
    const Descriptor_matrix a = random_descriptors(r, 20, rng);
    // Independent sets, and near-duplicates (a perturbed permutation, the retrieval case).
    Descriptor_matrix b = random_descriptors(r, 20, rng);
    if (trial % 2 == 1) {
      b = permute_rows(a, random_permutation(static_cast<std::size_t>(r), rng));
      std::normal_distribution<double> noise(0., 0.01);
      for (Eigen::Index i = 0; i < b.size(); ++i)
        b.data()[i] = std::clamp(b.data()[i] + noise(rng), 0., 1.);
    }
    const Cost_matrix cost = l1_cost_matrix(a, b);
    const Linear_assignment dense = solve_linear_assignment(cost);
    const Linear_assignment flow = solve_linear_assignment_min_cost_flow(cost);
    check_assignment(cost, dense);
    BOOST_TEST(std::abs(dense.cost - flow.cost) <= 1e-9 * flow.cost);
    // Bipartite matching: the exact optimum of the rounded descriptors' costs, near the real one.
    const Bipartite_matching bgm = bipartite_matching_dissimilarity(a, b);
    const Linear_assignment rounded = solve_linear_assignment_min_cost_flow(quantized_l1_costs(a, b));
    BOOST_TEST(bgm.dissimilarity == std::ldexp(rounded.cost, -20));
    BOOST_TEST(std::abs(bgm.dissimilarity - flow.cost) <= quantization_bound(a, b));
  }
}

BOOST_AUTO_TEST_CASE(dense_solver_matches_brute_force_on_small_problems) {
  std::mt19937_64 rng(99);
  const Cost_kind kinds[] = {Cost_kind::uniform, Cost_kind::small_integers, Cost_kind::zeros,
                             Cost_kind::dynamic_range, Cost_kind::signed_values};
  for (int trial = 0; trial < 1500; ++trial) {
    const Eigen::Index n = 1 + trial % 6;
    const Eigen::Index m = n + (trial / 6) % 3;  // square and up to two extra columns
    const Cost_matrix cost = random_costs(n, m, kinds[trial % 5], rng);
    const double optimum = brute_force_assignment(cost);
    const Linear_assignment dense = solve_linear_assignment(cost);
    check_assignment(cost, dense);
    // Brute force and the solver sum the same entries in different orders.
    BOOST_TEST(std::abs(dense.cost - optimum) <=
               1e-12 * std::abs(optimum) + 16. * epsilon * static_cast<double>(n) * cost.cwiseAbs().maxCoeff());
    // More rows than columns: the transpose is solved.
    const Linear_assignment transposed = solve_linear_assignment(cost.transpose());
    check_assignment(cost.transpose(), transposed);
    BOOST_TEST(std::abs(transposed.cost - optimum) <=
               1e-12 * std::abs(optimum) + 16. * epsilon * static_cast<double>(n) * cost.cwiseAbs().maxCoeff());
  }
}

BOOST_AUTO_TEST_CASE(assignment_of_trivial_sizes) {
  Cost_matrix one(1, 1);
  one << 3.5;
  for (const Linear_assignment& a :
       {solve_linear_assignment(one), solve_linear_assignment_min_cost_flow(one)}) {
    BOOST_TEST(a.cost == 3.5);
    BOOST_TEST(a.row_to_column[0] == 0u);
  }
  Cost_matrix two(2, 2);
  two << 1., 0., 0., 1.;
  const Linear_assignment swap = solve_linear_assignment(two);
  BOOST_TEST(swap.cost == 0.);
  BOOST_TEST(swap.row_to_column[0] == 1u);
  BOOST_TEST(swap.row_to_column[1] == 0u);

  // A single row picks its cheapest column; a single column its cheapest row.
  Cost_matrix row(1, 5);
  row << 4., 2., 7., 1.5, 3.;
  BOOST_TEST(solve_linear_assignment(row).row_to_column[0] == 3u);
  const Linear_assignment column = solve_linear_assignment(row.transpose());
  BOOST_TEST(column.cost == 1.5);
  BOOST_TEST(column.row_to_column[3] == 0u);
  BOOST_TEST(std::count(column.row_to_column.begin(), column.row_to_column.end(),
                        Linear_assignment::unmatched) == 4);

  const Linear_assignment empty = solve_linear_assignment(Cost_matrix(0, 0));
  BOOST_TEST(empty.cost == 0.);
  BOOST_TEST(empty.row_to_column.empty());
  const Linear_assignment no_columns = solve_linear_assignment(Cost_matrix(3, 0));
  BOOST_TEST(no_columns.row_to_column.size() == 3u);
  BOOST_TEST(std::count(no_columns.row_to_column.begin(), no_columns.row_to_column.end(),
                        Linear_assignment::unmatched) == 3);
}

BOOST_AUTO_TEST_CASE(assignment_rejects_non_finite_costs) {
  Cost_matrix cost = Cost_matrix::Ones(3, 3);
  cost(1, 2) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(solve_linear_assignment(cost), Parameter_error);
  BOOST_CHECK_THROW(solve_linear_assignment_min_cost_flow(cost), Parameter_error);
  cost(1, 2) = std::numeric_limits<double>::infinity();
  BOOST_CHECK_THROW(solve_linear_assignment(cost), Parameter_error);
  BOOST_CHECK_THROW(solve_linear_assignment_min_cost_flow(cost), Parameter_error);
}

BOOST_AUTO_TEST_CASE(assignment_is_deterministic_and_exact_on_ties) {
  // Every assignment of an all-equal matrix costs n * c; a matrix of 0/1 with a zero diagonal
  // must find the zero diagonal (or another all-zero assignment).
  std::mt19937_64 rng(5);
  for (Eigen::Index n : {3, 17, 64, 101}) {
    const Cost_matrix equal = Cost_matrix::Constant(n, n, 0.25);
    const Linear_assignment a = solve_linear_assignment(equal);
    check_assignment(equal, a);
    BOOST_TEST(a.cost == 0.25 * static_cast<double>(n));
    Cost_matrix binary = random_costs(n, n, Cost_kind::small_integers, rng).cwiseMin(1.);
    binary.diagonal().setZero();
    const Linear_assignment b = solve_linear_assignment(binary);
    check_assignment(binary, b);
    BOOST_TEST(b.cost == 0.);
    const Linear_assignment again = solve_linear_assignment(binary);
    BOOST_TEST(again.row_to_column == b.row_to_column);
  }
}

// The integer solver behind bipartite matching is the double solver's driver on other vector
// kernels: both must reach the same optimum, exactly, on integer costs of every kind.
BOOST_AUTO_TEST_CASE(integer_solver_matches_the_double_solver_exactly) {
  std::mt19937_64 rng(271828);
  internal::Integer_assignment_workspace integer_workspace;
  internal::Assignment_workspace double_workspace;
  int gave_up = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const std::size_t n = 1 + static_cast<std::size_t>(trial % 37) * (trial % 5 == 0 ? 4 : 1);
    const std::size_t m = n + (trial % 7 == 0 ? static_cast<std::size_t>(trial % 11) : 0);
    // Costs up to the largest accepted, few distinct values (ties), mostly zeros, or one value.
    const std::int32_t top = trial % 4 == 0 ? internal::max_integer_assignment_cost
                             : trial % 4 == 1 ? 3
                                              : 1000;
    std::uniform_int_distribution<std::int32_t> value(0, top);
    std::uniform_real_distribution<double> uniform(0., 1.);
    const std::size_t integer_stride = internal::integer_assignment_stride(m);
    const std::size_t double_stride = internal::assignment_stride(m);
    std::vector<std::int32_t> integer_cost(n * integer_stride, internal::integer_padding_cost);
    std::vector<double> double_cost(n * double_stride, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < m; ++j) {
        std::int32_t c = value(rng);
        if (trial % 9 == 4) c = uniform(rng) < 0.8 ? 0 : c;
        if (trial % 13 == 6) c = top;
        integer_cost[i * integer_stride + j] = c;
        double_cost[i * double_stride + j] = c;
      }
    std::vector<std::size_t> integer_assignment(n), double_assignment(n);
    std::int64_t integer_total = -1;
    BOOST_REQUIRE(internal::solve_integer_assignment(integer_cost.data(), n, m, integer_stride,
                                                     integer_assignment.data(), integer_workspace,
                                                     &integer_total));
    const double double_total =
        internal::solve_dense_assignment(double_cost.data(), n, m, double_stride,
                                         double_assignment.data(), double_workspace);
    BOOST_TEST(static_cast<double>(integer_total) == double_total);
    // A valid injection whose entries add up to the total.
    std::vector<char> used(m, 0);
    std::int64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      BOOST_REQUIRE_LT(integer_assignment[i], m);
      BOOST_REQUIRE(!used[integer_assignment[i]]);
      used[integer_assignment[i]] = 1;
      sum += integer_cost[i * integer_stride + integer_assignment[i]];
    }
    BOOST_TEST(sum == integer_total);
    // With a floor of 0 on the duals the solver gives up on some instances (the caller then
    // solves on doubles); when it does not, its result is the same.
    std::int64_t guarded_total = -1;
    if (internal::solve_integer_assignment(integer_cost.data(), n, m, integer_stride,
                                           integer_assignment.data(), integer_workspace,
                                           &guarded_total, 0))
      BOOST_TEST(guarded_total == integer_total);
    else
      ++gave_up;
  }
  BOOST_TEST(gave_up > 0);
}

BOOST_AUTO_TEST_CASE(quantized_cost_matrix_is_the_exact_distance_of_the_rounded_descriptors) {
  std::mt19937_64 rng(31);
  for (Eigen::Index r : {1, 7, 16, 33, 100}) {
    Descriptor_matrix a = random_descriptors(r, 20, rng), b = random_descriptors(r + 3, 20, rng);
    a(0, 0) = 0.;  // the ends of [0, 1], and a value halfway between two multiples of 2^-20
    a(0, 1) = 1.;
    b(0, 2) = std::ldexp(3., -21);
    const std::size_t stride = internal::integer_assignment_stride(static_cast<std::size_t>(b.rows()));
    std::vector<std::int32_t> out(static_cast<std::size_t>(r) * stride, -1);
    internal::Quantized_cost_scratch scratch;
    BOOST_REQUIRE(internal::quantized_l1_cost_matrix(a.data(), static_cast<std::size_t>(r), b.data(),
                                                     static_cast<std::size_t>(b.rows()), 24,
                                                     out.data(), stride, scratch));
    const Cost_matrix expected = quantized_l1_costs(a, b);
    const Cost_matrix real = l1_cost_matrix(a, b);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < b.rows(); ++j) {
        const std::int32_t c = out[static_cast<std::size_t>(i) * stride + static_cast<std::size_t>(j)];
        BOOST_TEST(c == expected(i, j));
        BOOST_TEST(std::abs(std::ldexp(c, -20) - real(i, j)) <= 24. * std::ldexp(1., -20));
      }
  }
}

// Descriptors the integer path cannot take (outside [0, 1], or row sums too large for 32-bit
// costs) are matched on the real-valued costs with the double solver instead.
BOOST_AUTO_TEST_CASE(bipartite_matching_outside_the_integer_range_uses_real_costs) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> uniform(0., 1.);
  internal::Quantized_cost_scratch scratch;
  std::vector<std::int32_t> out(64 * 64);
  Descriptor_matrix negative = random_descriptors(20, 20, rng), other = random_descriptors(20, 20, rng);
  negative(3, 21) = -0.5;
  Descriptor_matrix above_one = other;
  above_one(7, 2) = 1.5;
  // Row sums near 100: two of them exceed 2^27 units of 2^-20.
  Descriptor_matrix wide(20, 200), wide_other(20, 200);
  for (Eigen::Index i = 0; i < wide.size(); ++i) {
    wide.data()[i] = uniform(rng);
    wide_other.data()[i] = uniform(rng);
  }
  const std::pair<Descriptor_matrix, Descriptor_matrix> cases[] = {
      {negative, other}, {other, above_one}, {wide, wide_other}};
  for (const auto& [a, b] : cases) {
    BOOST_TEST(!internal::quantized_l1_cost_matrix(a.data(), 20, b.data(), 20,
                                                   static_cast<std::size_t>(a.cols()), out.data(),
                                                   24, scratch));
    const Cost_matrix cost = l1_cost_matrix(a, b);
    const double optimum = solve_linear_assignment_min_cost_flow(cost).cost;
    const Bipartite_matching m = bipartite_matching_dissimilarity(a, b);
    BOOST_TEST(std::abs(m.dissimilarity - optimum) <= 1e-9 * optimum);
    Linear_assignment as_assignment{m.dissimilarity, m.correspondence};
    check_assignment(cost, as_assignment, 1e-13 * optimum);
  }
}

// =============================================================================================
// Cost matrices
// =============================================================================================

BOOST_AUTO_TEST_CASE(l1_and_chi_squared_cost_matrices_match_plain_loops) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(0., 1.);
  for (int trial = 0; trial < 200; ++trial) {
    // Sizes around the kernels' blocks of 2 rows and 16 columns.
    const Eigen::Index r1 = 1 + trial % 37, r2 = 1 + (trial * 7) % 41, d = 1 + trial % 30;
    Descriptor_matrix a(r1, d), b(r2, d);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = uniform(rng) < 0.3 ? 0. : uniform(rng);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = uniform(rng) < 0.3 ? 0. : uniform(rng);
    const Cost_matrix l1 = l1_cost_matrix(a, b);
    const Cost_matrix chi = chi_squared_cost_matrix(a, b);
    // L1 of any sign and scale, against the plain loop, within the documented bound.
    const double scale = std::pow(10., trial % 9 - 4);
    const Descriptor_matrix sa = scale * (2. * a.array() - 1.).matrix();
    const Descriptor_matrix sb = scale * (2. * b.array() - 1.).matrix();
    const Cost_matrix signed_l1 = l1_cost_matrix(sa, sb);
    for (Eigen::Index i = 0; i < r1; ++i)
      for (Eigen::Index j = 0; j < r2; ++j) {
        const double plain = (sa.row(i) - sb.row(j)).cwiseAbs().sum();
        const double magnitude = sa.row(i).cwiseAbs().sum() + sb.row(j).cwiseAbs().sum();
        BOOST_TEST(std::abs(signed_l1(i, j) - plain) <= 2. * static_cast<double>(d + 1) * epsilon * magnitude);
      }
    BOOST_REQUIRE_EQUAL(l1.rows(), r1);
    BOOST_REQUIRE_EQUAL(l1.cols(), r2);
    for (Eigen::Index i = 0; i < r1; ++i)
      for (Eigen::Index j = 0; j < r2; ++j) {
        double plain_l1 = 0., plain_chi = 0., magnitude = 0.;
        for (Eigen::Index k = 0; k < d; ++k) {
          const double x = a(i, k), y = b(j, k);
          plain_l1 += std::abs(x - y);
          if (x + y > 0.) plain_chi += (x - y) * (x - y) / (x + y);  // empty bins skipped
          magnitude += x + y;
        }
        plain_chi *= 0.5;
        // The documented bound of the sum-minus-minima form, 2 (d + 1) eps (|a_i|_1 + |b_j|_1);
        // chi-squared adds the same terms as the plain loop, in the same order.
        BOOST_TEST(std::abs(l1(i, j) - plain_l1) <= 2. * static_cast<double>(d + 1) * epsilon * magnitude);
        BOOST_TEST(l1(i, j) >= 0.);
        BOOST_TEST(std::abs(chi(i, j) - plain_chi) <= 8. * epsilon * magnitude);
      }
  }
}

BOOST_AUTO_TEST_CASE(chi_squared_of_known_histograms) {
  Descriptor_matrix a(1, 4), b(2, 4);
  a << 0.5, 0.5, 0., 0.;
  b << 0.5, 0.5, 0., 0.,  // identical: 0
      0., 0.5, 0.5, 0.;   // bins: (0.25/0.5) + 0 + (0.25/0.5) + skipped = 1, halved
  const Cost_matrix chi = chi_squared_cost_matrix(a, b);
  BOOST_TEST(chi(0, 0) == 0.);
  BOOST_TEST(std::abs(chi(0, 1) - 0.5) <= 1e-15);
}

BOOST_AUTO_TEST_CASE(cost_matrices_reject_bad_descriptors) {
  Descriptor_matrix a = Descriptor_matrix::Constant(3, 4, 0.25), b = a, c(3, 5);
  c.setConstant(0.2);
  BOOST_CHECK_THROW(l1_cost_matrix(a, c), Parameter_error);
  BOOST_CHECK_THROW(chi_squared_cost_matrix(a, c), Parameter_error);
  BOOST_CHECK_THROW(bipartite_matching_dissimilarity(a, c), Parameter_error);
  b(1, 1) = -0.1;
  BOOST_CHECK_THROW(chi_squared_cost_matrix(a, b), Parameter_error);
  BOOST_CHECK_THROW(bipartite_matching_dissimilarity(a, b, Descriptor_metric::chi_squared),
                    Parameter_error);
  BOOST_CHECK_NO_THROW(bipartite_matching_dissimilarity(a, b));  // L1 takes any sign
  b(1, 1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(l1_cost_matrix(a, b), Parameter_error);
  BOOST_CHECK_THROW(bipartite_matching_dissimilarity(a, b), Parameter_error);
  BOOST_CHECK_THROW(bipartite_matching_dissimilarity(a, Descriptor_matrix(0, 4)), Parameter_error);
}

// =============================================================================================
// Bipartite graph matching
// =============================================================================================

BOOST_AUTO_TEST_CASE(set_against_a_permutation_of_itself_is_zero_and_recovers_it) {
  std::mt19937_64 rng(11);
  for (Eigen::Index r : {1, 2, 3, 20, 100, 150}) {
    const Descriptor_matrix a = random_descriptors(r, 20, rng);
    const std::vector<std::size_t> p = random_permutation(static_cast<std::size_t>(r), rng);
    const Descriptor_matrix b = permute_rows(a, p);
    for (Descriptor_metric metric : {Descriptor_metric::l1, Descriptor_metric::chi_squared}) {
      // Rows are distinct, so the zero-cost matching is the only optimal one.
      const Bipartite_matching m = bipartite_matching_dissimilarity(a, b, metric);
      BOOST_TEST(m.dissimilarity == 0.);
      BOOST_TEST(m.correspondence == p);
    }
  }
}

BOOST_AUTO_TEST_CASE(near_duplicate_sets_recover_the_permutation) {
  std::mt19937_64 rng(12);
  const Descriptor_matrix a = random_descriptors(100, 20, rng);
  const std::vector<std::size_t> p = random_permutation(100, rng);
  Descriptor_matrix b = permute_rows(a, p);
  // Noise of 1e-5 per entry is far below the L1 distance between distinct rows (~0.3).
  std::uniform_real_distribution<double> noise(-1e-5, 1e-5);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] += noise(rng);
  const Bipartite_matching m = bipartite_matching_dissimilarity(a, b);
  BOOST_TEST(m.correspondence == p);
  BOOST_TEST(m.dissimilarity > 0.);
  BOOST_TEST(m.dissimilarity <= 100. * 24. * 1e-5);
}

BOOST_AUTO_TEST_CASE(bipartite_matching_is_symmetric) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index r1 = 1 + trial * 3 % 60, r2 = trial % 4 == 0 ? r1 : 1 + trial * 7 % 60;
    const Descriptor_matrix a = random_descriptors(r1, 20, rng);
    const Descriptor_matrix b = random_descriptors(r2, 20, rng);
    for (Descriptor_metric metric : {Descriptor_metric::l1, Descriptor_metric::chi_squared}) {
      const Bipartite_matching ab = bipartite_matching_dissimilarity(a, b, metric);
      const Bipartite_matching ba = bipartite_matching_dissimilarity(b, a, metric);
      // min(r1, r2) pairs, to distinct rows, whose weights add up to the dissimilarity, and the
      // optimum of Boost.Graph's solver.
      Linear_assignment as_assignment;
      as_assignment.row_to_column = ab.correspondence;
      if (metric == Descriptor_metric::l1) {
        // Integer costs (in units of 2^-20): exact, so exactly symmetric too.
        BOOST_TEST(ab.dissimilarity == ba.dissimilarity);
        const Cost_matrix cost = quantized_l1_costs(a, b);
        as_assignment.cost = std::ldexp(ab.dissimilarity, 20);
        check_assignment(cost, as_assignment);
        BOOST_TEST(as_assignment.cost == solve_linear_assignment_min_cost_flow(cost).cost);
        BOOST_TEST(std::abs(ab.dissimilarity - solve_linear_assignment_min_cost_flow(l1_cost_matrix(a, b)).cost) <=
                   quantization_bound(a, b));
      } else {
        // Same optimum; the sums run over the same edges or equally cheap ones, in other orders
        // (summed over the smaller set, so in another order when r1 > r2).
        BOOST_TEST(std::abs(ab.dissimilarity - ba.dissimilarity) <= 1e-12 * ab.dissimilarity);
        const Cost_matrix cost = chi_squared_cost_matrix(a, b);
        as_assignment.cost = ab.dissimilarity;
        check_assignment(cost, as_assignment, 1e-13 * ab.dissimilarity);
        BOOST_TEST(std::abs(ab.dissimilarity - solve_linear_assignment_min_cost_flow(cost).cost) <=
                   1e-9 * ab.dissimilarity);
      }
    }
  }
}

// =============================================================================================
// Fiedler-vector matching
// =============================================================================================

namespace {

// Reference points at positions t on a segment: geodesics |t_i - t_j| (g_max = 1).
Eigen::MatrixXd line_geodesics(const std::vector<double>& t) {
  const Eigen::Index r = static_cast<Eigen::Index>(t.size());
  Eigen::MatrixXd g(r, r);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < r; ++j)
      g(i, j) = std::abs(t[static_cast<std::size_t>(i)] - t[static_cast<std::size_t>(j)]);
  return g;
}

// r distinct positions in [0, 1], at least 1e-3 apart, in random order.
std::vector<double> spread_positions(std::size_t r, std::mt19937_64& rng) {
  std::vector<double> t(r);
  for (std::size_t i = 0; i < r; ++i)
    t[i] = r == 1 ? 0. : static_cast<double>(i) / static_cast<double>(r - 1);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  const double step = r > 1 ? 1. / static_cast<double>(r - 1) : 0.;
  for (std::size_t i = 1; i + 1 < r; ++i) t[i] += jitter(rng) * step;
  std::shuffle(t.begin(), t.end(), rng);
  return t;
}

// out(p[i], p[j]) = g(i, j): the distances of the relabelled points.
Eigen::MatrixXd permute_square(const Eigen::MatrixXd& g, const std::vector<std::size_t>& p) {
  const Eigen::Index r = g.rows();
  Eigen::MatrixXd out(r, r);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < r; ++j)
      out(static_cast<Eigen::Index>(p[static_cast<std::size_t>(i)]),
          static_cast<Eigen::Index>(p[static_cast<std::size_t>(j)])) = g(i, j);
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(proximity_laplacian_is_d_minus_w) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> uniform(0., 1.);
  Eigen::MatrixXd g(6, 6);
  for (Eigen::Index i = 0; i < 36; ++i) g.data()[i] = uniform(rng);  // deliberately asymmetric
  const Eigen::MatrixXd l = internal::proximity_laplacian(g);
  for (Eigen::Index i = 0; i < 6; ++i) {
    BOOST_TEST(std::abs(l.row(i).sum()) <= 8. * epsilon * l(i, i));
    for (Eigen::Index j = 0; j < 6; ++j)
      if (i != j) BOOST_TEST(std::abs(l(i, j) + std::exp(-0.5 * (g(i, j) + g(j, i)))) <= epsilon);
  }
  BOOST_TEST((l - l.transpose()).cwiseAbs().maxCoeff() == 0.);
}

BOOST_AUTO_TEST_CASE(fiedler_order_sorts_points_on_a_line) {
  // exp(-|t_i - t_j|) ordered by t is a Robinson matrix, whose Fiedler vector is monotone
  // (spectral seriation): the order must be that of t, in one direction or the other.
  std::mt19937_64 rng(22);
  for (std::size_t r : {3u, 8u, 30u, 100u}) {
    const std::vector<double> t = spread_positions(r, rng);
    const Descriptor_matrix pssd = random_descriptors(static_cast<Eigen::Index>(r), 20, rng);
    const Fiedler_feature f = fiedler_feature(pssd, line_geodesics(t));
    BOOST_REQUIRE_EQUAL(f.order.size(), r);
    std::vector<double> ordered;
    for (std::size_t i : f.order) ordered.push_back(t[i]);
    const bool increasing = std::is_sorted(ordered.begin(), ordered.end());
    const bool decreasing = std::is_sorted(ordered.rbegin(), ordered.rend());
    BOOST_TEST((increasing || decreasing));
    BOOST_TEST(f.fiedler_gap > 0.01);
    BOOST_TEST(f.algebraic_connectivity > 0.);
    BOOST_REQUIRE_EQUAL(f.feature.size(), static_cast<Eigen::Index>(r * 24));
    BOOST_TEST(f.block_size == 24u);
    for (std::size_t p = 0; p < r; ++p)
      BOOST_TEST(f.feature.segment(static_cast<Eigen::Index>(24 * p), 24).transpose() ==
                 pssd.row(static_cast<Eigen::Index>(f.order[p])));
  }
}

BOOST_AUTO_TEST_CASE(self_match_is_zero_whatever_the_eigenvector_sign) {
  std::mt19937_64 rng(23);
  for (std::size_t r : {2u, 5u, 40u, 100u}) {
    const std::vector<double> t = spread_positions(r, rng);
    const Eigen::MatrixXd g = line_geodesics(t);
    const Descriptor_matrix pssd = random_descriptors(static_cast<Eigen::Index>(r), 20, rng);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(internal::proximity_laplacian(g));
    const Eigen::VectorXd v = solver.eigenvectors().col(1);
    const Fiedler_feature plus = internal::fiedler_feature_from_vector(pssd, v, 1., 1.);
    const Fiedler_feature minus = internal::fiedler_feature_from_vector(pssd, -v, 1., 1.);
    // Distinct components: flipping the sign exactly reverses the order.
    std::vector<std::size_t> reversed(plus.order.rbegin(), plus.order.rend());
    BOOST_TEST(minus.order == reversed);
    BOOST_TEST(fiedler_dissimilarity(plus, minus) == 0.);
    BOOST_TEST(fiedler_dissimilarity(minus, plus) == 0.);
    const Fiedler_feature computed = fiedler_feature(pssd, g);
    BOOST_TEST(fiedler_dissimilarity(computed, plus) == 0.);
    BOOST_TEST(fiedler_dissimilarity(computed, minus) == 0.);
    // The paper's one-order distance ||f_a - f_b||_1 is not sign invariant.
    BOOST_TEST((plus.feature - minus.feature).cwiseAbs().sum() > 0.);
  }
}

BOOST_AUTO_TEST_CASE(fiedler_feature_is_invariant_to_relabelling_the_reference_points) {
  std::mt19937_64 rng(24);
  for (std::size_t r : {10u, 60u}) {
    const std::vector<double> t = spread_positions(r, rng);
    const Eigen::MatrixXd g = line_geodesics(t);
    const Descriptor_matrix pssd = random_descriptors(static_cast<Eigen::Index>(r), 20, rng);
    const std::vector<std::size_t> p = random_permutation(r, rng);
    const Eigen::MatrixXd g_permuted = permute_square(g, p);
    const Fiedler_feature f = fiedler_feature(pssd, g);
    const Fiedler_feature f_permuted = fiedler_feature(permute_rows(pssd, p), g_permuted);
    BOOST_TEST(fiedler_dissimilarity(f, f_permuted) == 0.);
    BOOST_TEST(std::abs(f.algebraic_connectivity - f_permuted.algebraic_connectivity) <=
               1e-12 * f.algebraic_connectivity * static_cast<double>(r));
  }
}

BOOST_AUTO_TEST_CASE(repeated_lambda_2_shows_as_a_zero_gap) {
  // Equally spaced points on a circle: the Laplacian is circulant, lambda_2 is double.
  const Eigen::Index r = 24;
  Eigen::MatrixXd g(r, r);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < r; ++j) {
      const Eigen::Index steps = std::min((i - j + r) % r, (j - i + r) % r);
      g(i, j) = static_cast<double>(steps) / static_cast<double>(r / 2);  // g_max: half the loop
    }
  std::mt19937_64 rng(25);
  const Fiedler_feature f = fiedler_feature(random_descriptors(r, 20, rng), g);
  BOOST_TEST(f.fiedler_gap <= 1e-10);
  // Breaking the symmetry (one point moved) opens the gap.
  const std::vector<double> t = spread_positions(static_cast<std::size_t>(r), rng);
  BOOST_TEST(fiedler_feature(random_descriptors(r, 20, rng), line_geodesics(t)).fiedler_gap > 0.01);
}

BOOST_AUTO_TEST_CASE(fiedler_feature_of_one_and_two_points) {
  std::mt19937_64 rng(26);
  const Descriptor_matrix one = random_descriptors(1, 20, rng);
  const Fiedler_feature f1 = fiedler_feature(one, Eigen::MatrixXd::Zero(1, 1));
  BOOST_TEST(f1.order == std::vector<std::size_t>{0});
  BOOST_TEST(std::isinf(f1.fiedler_gap));
  BOOST_TEST(fiedler_dissimilarity(f1, f1) == 0.);

  const Descriptor_matrix two = random_descriptors(2, 20, rng);
  Eigen::MatrixXd g(2, 2);
  g << 0., 1., 1., 0.;
  const Fiedler_feature f2 = fiedler_feature(two, g);
  BOOST_TEST(std::isinf(f2.fiedler_gap));
  const Fiedler_feature swapped = fiedler_feature(permute_rows(two, {1, 0}), g);
  BOOST_TEST(fiedler_dissimilarity(f2, swapped) == 0.);
}

BOOST_AUTO_TEST_CASE(fiedler_dissimilarity_is_symmetric_and_takes_the_better_order) {
  std::mt19937_64 rng(27);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t r = 5 + static_cast<std::size_t>(trial);
    const Fiedler_feature a = fiedler_feature(random_descriptors(static_cast<Eigen::Index>(r), 20, rng),
                                              line_geodesics(spread_positions(r, rng)));
    const Fiedler_feature b = fiedler_feature(random_descriptors(static_cast<Eigen::Index>(r), 20, rng),
                                              line_geodesics(spread_positions(r, rng)));
    const double ab = fiedler_dissimilarity(a, b), ba = fiedler_dissimilarity(b, a);
    BOOST_TEST(std::abs(ab - ba) <= 1e-12 * ab);
    // Closed forms of the two orders.
    const double forward = (a.feature - b.feature).cwiseAbs().sum();
    Eigen::VectorXd reversed_a(a.feature.size());
    for (std::size_t p = 0; p < r; ++p)
      reversed_a.segment(static_cast<Eigen::Index>(24 * p), 24) =
          a.feature.segment(static_cast<Eigen::Index>(24 * (r - 1 - p)), 24);
    const double reversed = (reversed_a - b.feature).cwiseAbs().sum();
    BOOST_TEST(std::abs(ab - std::min(forward, reversed)) <= 1e-12 * ab);
  }
}

BOOST_AUTO_TEST_CASE(fiedler_feature_rejects_bad_input) {
  std::mt19937_64 rng(28);
  const Descriptor_matrix pssd = random_descriptors(4, 20, rng);
  const Eigen::MatrixXd g = line_geodesics({0., 0.3, 0.6, 1.});
  BOOST_CHECK_THROW(fiedler_feature(pssd, Eigen::MatrixXd::Zero(3, 3)), Parameter_error);
  BOOST_CHECK_THROW(fiedler_feature(Descriptor_matrix(0, 24), Eigen::MatrixXd(0, 0)), Parameter_error);
  Eigen::MatrixXd bad = g;
  bad(0, 1) = -0.1;
  BOOST_CHECK_THROW(fiedler_feature(pssd, bad), Parameter_error);
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(fiedler_feature(pssd, bad), Parameter_error);
  BOOST_CHECK_THROW(fiedler_feature(pssd, 100. * g), Parameter_error);  // raw distances
  const Fiedler_feature four = fiedler_feature(pssd, g);
  const Fiedler_feature three =
      fiedler_feature(random_descriptors(3, 20, rng), line_geodesics({0., 0.5, 1.}));
  BOOST_CHECK_THROW(fiedler_dissimilarity(four, three), Parameter_error);
}

// =============================================================================================
// Database scan
// =============================================================================================

namespace {

std::vector<Fiedler_feature> random_features(std::size_t count, std::size_t r, std::mt19937_64& rng) {
  std::vector<Fiedler_feature> features;
  for (std::size_t k = 0; k < count; ++k)
    features.push_back(fiedler_feature(random_descriptors(static_cast<Eigen::Index>(r), 20, rng),
                                       line_geodesics(spread_positions(r, rng))));
  return features;
}

Eigen::VectorXd reverse_blocks(const Eigen::VectorXd& f, std::size_t d) {
  const std::size_t r = static_cast<std::size_t>(f.size()) / d;
  Eigen::VectorXd out(f.size());
  for (std::size_t p = 0; p < r; ++p)
    out.segment(static_cast<Eigen::Index>(d * p), static_cast<Eigen::Index>(d)) =
        f.segment(static_cast<Eigen::Index>(d * (r - 1 - p)), static_cast<Eigen::Index>(d));
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(float_scan_matches_the_double_reference) {
  std::mt19937_64 rng(31);
  for (std::size_t r : {1u, 7u, 50u}) {
    const std::size_t length = 24 * r;
    const std::vector<Fiedler_feature> features = random_features(150, r, rng);
    Fiedler_database database(length, 24, Feature_storage::float32);
    database.reserve(features.size());
    for (const Fiedler_feature& f : features) database.push_back(f);
    BOOST_REQUIRE_EQUAL(database.size(), features.size());
    BOOST_TEST(database.stride() % 32 == 0u);
    BOOST_TEST(database.memory_bytes() == features.size() * database.stride() * sizeof(float));
    Fiedler_feature query = random_features(1, r, rng)[0];
    std::vector<double> one(features.size()), two(features.size()), all(features.size());
    fiedler_scan(query, database, one.data(), 1);
    fiedler_scan(query, database, two.data(), 2);
    fiedler_scan(query, database, all.data(), 0);
    // Each vector is scanned by the same kernel whatever the thread that takes it.
    BOOST_TEST(one == two);
    BOOST_TEST(one == all);
    // A range of the database gives the whole scan's numbers for those vectors.
    std::vector<double> part(features.size() - 37);
    fiedler_scan(query, database, 37, features.size(), part.data(), 2);
    BOOST_TEST(std::equal(part.begin(), part.end(), one.begin() + 37));
    BOOST_CHECK_THROW(fiedler_scan(query, database, 5, 4, part.data()), Parameter_error);
    BOOST_CHECK_THROW(fiedler_scan(query, database, 0, features.size() + 1, part.data()), Parameter_error);
    const double q_norm = query.feature.cwiseAbs().sum();
    const double unit = std::ldexp(1., -24);
    for (std::size_t k = 0; k < features.size(); ++k) {
      const double exact = fiedler_dissimilarity(query, features[k]);
      // The documented bound: rounding of the values to float, then of the float sums.
      const double bound = unit * (q_norm + features[k].feature.cwiseAbs().sum()) +
                           unit * (static_cast<double>(database.stride()) / 32. + 4.) * exact;
      BOOST_TEST(std::abs(one[k] - exact) <= bound);
    }
    // A database vector equal to the reversed query is at distance 0.
    Fiedler_feature reversed = query;
    reversed.feature = reverse_blocks(query.feature, 24);
    Fiedler_database mirror(length, 24, Feature_storage::float32);
    mirror.push_back(reversed);
    double distance = -1.;
    fiedler_scan(query, mirror, &distance);
    BOOST_TEST(distance == 0.);
  }
}

BOOST_AUTO_TEST_CASE(fixed_point_scan_is_the_exact_distance_of_the_quantized_values) {
  std::mt19937_64 rng(32);
  const std::size_t r = 30, length = 24 * r;
  const std::vector<Fiedler_feature> features = random_features(120, r, rng);
  Fiedler_database database(length, 24, Feature_storage::uint16);
  for (const Fiedler_feature& f : features) database.push_back(f);
  BOOST_TEST(database.memory_bytes() == features.size() * (database.stride() * 2u + 8u));
  const Fiedler_feature query = random_features(1, r, rng)[0];
  std::vector<double> one(features.size()), two(features.size());
  fiedler_scan(query, database, one.data(), 1);
  fiedler_scan(query, database, two.data(), 2);
  BOOST_TEST(one == two);
  std::vector<double> part(3);  // a range: the same numbers, from the view of those rows
  fiedler_scan(query, database, 100, 103, part.data());
  BOOST_TEST(std::equal(part.begin(), part.end(), one.begin() + 100));
  auto quantize = [](const Eigen::VectorXd& f) {
    std::vector<long> q(static_cast<std::size_t>(f.size()));
    for (Eigen::Index i = 0; i < f.size(); ++i) q[static_cast<std::size_t>(i)] = std::lround(f(i) * 65535.);
    return q;
  };
  const std::vector<long> q = quantize(query.feature);
  const std::vector<long> q_reversed = quantize(reverse_blocks(query.feature, 24));
  for (std::size_t k = 0; k < features.size(); ++k) {
    const std::vector<long> x = quantize(features[k].feature);
    long forward = 0, reversed = 0;
    for (std::size_t i = 0; i < length; ++i) {
      forward += std::abs(q[i] - x[i]);
      reversed += std::abs(q_reversed[i] - x[i]);
    }
    // Integer sums are exact: the scan must give exactly this value.
    BOOST_TEST(one[k] == static_cast<double>(std::min(forward, reversed)) / 65535.);
    // And it is within the documented L / 65535 of the double reference.
    BOOST_TEST(std::abs(one[k] - fiedler_dissimilarity(query, features[k])) <=
               static_cast<double>(length) / 65535.);
  }
}

BOOST_AUTO_TEST_CASE(database_rejects_features_that_do_not_fit) {
  std::mt19937_64 rng(33);
  const Fiedler_feature f = random_features(1, 5, rng)[0];
  BOOST_CHECK_THROW(Fiedler_database(0, 24), Parameter_error);
  BOOST_CHECK_THROW(Fiedler_database(100, 24), Parameter_error);
  Fiedler_database other_length(24 * 6, 24, Feature_storage::float32);
  BOOST_CHECK_THROW(other_length.push_back(f), Parameter_error);
  double out = 0.;
  BOOST_CHECK_THROW(fiedler_scan(f, other_length, &out), Parameter_error);
  Fiedler_database fixed(24 * 5, 24, Feature_storage::uint16);
  Fiedler_feature out_of_range = f;
  out_of_range.feature(3) = 1.5;
  BOOST_CHECK_THROW(fixed.push_back(out_of_range), Parameter_error);
  BOOST_CHECK_NO_THROW(fixed.push_back(f));
  BOOST_CHECK_THROW(fiedler_scan(out_of_range, fixed, &out), Parameter_error);
  // The float database stores any value; the default one is uint16.
  BOOST_TEST((Fiedler_database(24 * 5, 24).storage() == Feature_storage::uint16));
  Fiedler_database floats(24 * 5, 24, Feature_storage::float32);
  BOOST_CHECK_NO_THROW(floats.push_back(out_of_range));
}

// ---------------------------------------------------------------------------------------------
// Sorted PSSD columns
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(sorted_pssd_feature_by_hand_and_order_free) {
  Descriptor_matrix pssd(3, 2);
  pssd << 0.5, 0.1, 0.2, 0.9, 0.7, 0.3;
  Eigen::VectorXd expected(6);
  expected << 0.2, 0.5, 0.7, 0.1, 0.3, 0.9;
  BOOST_TEST((sorted_pssd_feature(pssd) == expected));
  // Any order of the reference points gives the same feature: distance 0.
  Descriptor_matrix permuted(3, 2);
  permuted << 0.7, 0.3, 0.5, 0.1, 0.2, 0.9;
  BOOST_TEST(sorted_pssd_dissimilarity(sorted_pssd_feature(pssd), sorted_pssd_feature(permuted)) == 0.0);
  BOOST_CHECK_THROW(sorted_pssd_dissimilarity(expected, Eigen::VectorXd::Zero(4)), Parameter_error);
  BOOST_CHECK_THROW(sorted_pssd_feature(Descriptor_matrix(0, 3)), Parameter_error);
  pssd(1, 1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(sorted_pssd_feature(pssd), Parameter_error);
}

BOOST_AUTO_TEST_CASE(sorted_pssd_feature_at_fewer_levels_by_hand) {
  Descriptor_matrix pssd(4, 2);
  pssd << 0.4, 1.0, 0.1, 0.0, 0.3, 0.5, 0.2, 0.5;
  // Two levels of four rows: the means of the two lower and the two upper values.
  Eigen::VectorXd two(4);
  two << 0.15, 0.35, 0.25, 0.75;
  BOOST_TEST(((sorted_pssd_feature(pssd, 2) - two).cwiseAbs().maxCoeff() < 1e-15));
  // Three levels of four rows: level l is rows [4l/3, 4(l+1)/3), so each level takes 3/4 of one
  // value and 1/4 of its neighbour, or half of two.
  Eigen::VectorXd three(6);
  three << 0.75 * 0.1 + 0.25 * 0.2, 0.5 * 0.2 + 0.5 * 0.3, 0.25 * 0.3 + 0.75 * 0.4,  //
      0.0 + 0.25 * 0.5, 0.5 * 0.5 + 0.5 * 0.5, 0.25 * 0.5 + 0.75 * 1.0;
  BOOST_TEST(((sorted_pssd_feature(pssd, 3) - three).cwiseAbs().maxCoeff() < 1e-15));
  // One level: the column means.
  Eigen::VectorXd one(2);
  one << 0.25, 0.5;
  BOOST_TEST(((sorted_pssd_feature(pssd, 1) - one).cwiseAbs().maxCoeff() < 1e-15));
  // As many levels as rows: the columns sorted, bit for bit.
  BOOST_TEST((sorted_pssd_feature(pssd, 4) == sorted_pssd_feature(pssd)));
  BOOST_CHECK_THROW(sorted_pssd_feature(pssd, 0), Parameter_error);
  BOOST_CHECK_THROW(sorted_pssd_feature(pssd, 5), Parameter_error);
  // Coarsening a feature of every row gives the feature at fewer levels.
  BOOST_TEST((coarser_sorted_pssd_feature(sorted_pssd_feature(pssd), 4, 3) == sorted_pssd_feature(pssd, 3)));
  BOOST_TEST((coarser_sorted_pssd_feature(three, 3, 3) == three));
  BOOST_CHECK_THROW(coarser_sorted_pssd_feature(three, 4, 2), Parameter_error);  // 6 values are not components of 4
  BOOST_CHECK_THROW(coarser_sorted_pssd_feature(three, 3, 4), Parameter_error);
  BOOST_CHECK_THROW(coarser_sorted_pssd_feature(three, 3, 0), Parameter_error);
}

BOOST_AUTO_TEST_CASE(sorted_pssd_features_never_decrease_within_a_component) {
  // Ties at shares of other weights (0.3 + 0.3 + 0.3 + 0.1 against 0.1 + 0.3 + ...) round
  // differently; the feature must still be nondecreasing, as read_descriptor() checks. Values
  // from a few histogram-like fractions, so that ties are everywhere.
  std::mt19937 random(11);
  const double values[] = {0.0, 0.1, 0.025, 1.0 / 3.0, 0.7, 1.0 / 39.0};
  std::uniform_int_distribution<int> pick(0, 5);
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::Index n = 2 + trial % 59;
    Descriptor_matrix pssd(n, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      pssd(i, 0) = values[pick(random)];
      pssd(i, 1) = values[1 + trial % 5];  // one value repeated n times
    }
    for (std::size_t levels = 1; levels <= static_cast<std::size_t>(n); levels += 1 + static_cast<std::size_t>(trial % 7)) {
      const Eigen::VectorXd f = sorted_pssd_feature(pssd, levels);
      const auto width = static_cast<Eigen::Index>(levels);
      for (Eigen::Index c = 0; c < 2; ++c)
        for (Eigen::Index l = 1; l < width; ++l) BOOST_TEST_REQUIRE(f(c * width + l) >= f(c * width + l - 1));
      ++checked;
    }
  }
  BOOST_TEST(checked > 1000);
}

BOOST_AUTO_TEST_CASE(sorted_features_of_many_samples_estimate_the_earth_movers_distance) {
  // n samples at r levels: the L1 distance of the features is at most r times the 1-D earth
  // mover's distance of the two empirical distributions, (r / n) times the L1 distance of all
  // values sorted, and equals it when one distribution lies wholly above the other; the feature
  // does not depend on the order of the rows, and coarsening 60 levels to 20 gives the feature
  // at 20 levels.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Index n = 240;
  const std::size_t r = 20;
  for (int trial = 0; trial < 10; ++trial) {
    Descriptor_matrix a(n, 3), b(n, 3);
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      a.data()[i] = unit(random);
      b.data()[i] = unit(random) * unit(random);
    }
    const double earth_mover = sorted_pssd_dissimilarity(sorted_pssd_feature(a), sorted_pssd_feature(b)) *
                               static_cast<double>(r) / static_cast<double>(n);
    const double levels = sorted_pssd_dissimilarity(sorted_pssd_feature(a, r), sorted_pssd_feature(b, r));
    BOOST_TEST(levels <= earth_mover * (1 + 1e-12));
    BOOST_TEST(levels > 0.5 * earth_mover);
    const Descriptor_matrix above = (a.array() + 1.0).matrix();
    BOOST_TEST(std::abs(sorted_pssd_dissimilarity(sorted_pssd_feature(above, r), sorted_pssd_feature(a, r)) -
                        static_cast<double>(r) * 3.0) < 1e-9);
    Descriptor_matrix shuffled = a;
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), random);
    for (Eigen::Index i = 0; i < n; ++i) shuffled.row(i) = a.row(order[static_cast<std::size_t>(i)]);
    BOOST_TEST((sorted_pssd_feature(shuffled, r) == sorted_pssd_feature(a, r)));
    const Eigen::VectorXd coarse = coarser_sorted_pssd_feature(sorted_pssd_feature(a, 3 * r), 3 * r, r);
    BOOST_TEST(((coarse - sorted_pssd_feature(a, r)).cwiseAbs().maxCoeff() < 1e-15));
  }
}

BOOST_AUTO_TEST_CASE(sorted_pssd_dissimilarity_is_a_lower_bound_of_bgm_exact_in_one_dimension) {
  // One permutation for all components (BGM) costs at least one per component (sorted); with a
  // single component both are the optimal 1-D matching. BGM rounds entries to 2^-20, so the
  // comparison allows r * d * 2^-20.
  std::mt19937 random(2024);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Eigen::Index columns : {Eigen::Index(1), Eigen::Index(24)}) {
    for (int trial = 0; trial < 20; ++trial) {
      Descriptor_matrix a(30, columns), b(30, columns);
      for (Eigen::Index i = 0; i < a.size(); ++i) {
        a.data()[i] = unit(random);
        b.data()[i] = unit(random);
      }
      const double sorted = sorted_pssd_dissimilarity(sorted_pssd_feature(a), sorted_pssd_feature(b));
      const double bgm = bipartite_matching_dissimilarity(a, b).dissimilarity;
      const double rounding = static_cast<double>(a.size()) * internal::descriptor_quantum;
      BOOST_TEST(sorted <= bgm + rounding);
      if (columns == 1) BOOST_TEST(std::abs(sorted - bgm) <= rounding);
      else BOOST_TEST(sorted < bgm);
    }
  }
}

BOOST_AUTO_TEST_CASE(sorted_scan_matches_the_double_reference_in_both_storages) {
  std::mt19937_64 rng(34);
  for (std::size_t levels : {1u, 7u, 50u}) {
    // Features of 24 components at `levels` levels, from twice as many samples.
    auto feature = [&] {
      return sorted_pssd_feature(random_descriptors(static_cast<Eigen::Index>(2 * levels), 20, rng), levels);
    };
    std::vector<Eigen::VectorXd> features;
    for (int k = 0; k < 150; ++k) features.push_back(feature());
    const std::size_t length = 24 * levels;
    Sorted_feature_database floats(length, Feature_storage::float32), fixed(length);
    BOOST_TEST((fixed.storage() == Feature_storage::uint16));  // the default
    floats.reserve(features.size());
    for (const Eigen::VectorXd& f : features) {
      floats.push_back(f);
      fixed.push_back(f);
    }
    BOOST_REQUIRE_EQUAL(floats.size(), features.size());
    BOOST_TEST(floats.feature_length() == length);
    const std::size_t stride = internal::round_up(length, 32);
    BOOST_TEST(floats.memory_bytes() == features.size() * stride * sizeof(float));
    BOOST_TEST(fixed.memory_bytes() == features.size() * (stride * 2u + 8u));
    const Eigen::VectorXd query = feature();
    for (Sorted_feature_database* database : {&floats, &fixed}) {
      std::vector<double> one(features.size()), two(features.size()), all(features.size());
      sorted_pssd_scan(query, *database, one.data(), 1);
      sorted_pssd_scan(query, *database, two.data(), 2);
      sorted_pssd_scan(query, *database, all.data(), 0);
      BOOST_TEST(one == two);  // the same kernel on each row whatever the thread
      BOOST_TEST(one == all);
      // A range of the database gives the whole scan's numbers for those features.
      for (const auto& [begin, end] : {std::pair<std::size_t, std::size_t>{0, 150}, {37, 150}, {5, 6}, {149, 150}, {80, 80}}) {
        std::vector<double> part(end - begin + 1, -1.);
        sorted_pssd_scan(query, *database, begin, end, part.data(), 2);
        BOOST_TEST(std::equal(part.begin(), part.end() - 1, one.begin() + static_cast<std::ptrdiff_t>(begin)));
        BOOST_TEST(part.back() == -1.);  // nothing written past the range
      }
      double ignored = 0.;
      BOOST_CHECK_THROW(sorted_pssd_scan(query, *database, 10, 9, &ignored), Parameter_error);
      BOOST_CHECK_THROW(sorted_pssd_scan(query, *database, 0, 151, &ignored), Parameter_error);
      const double unit = std::ldexp(1., -24);
      for (std::size_t k = 0; k < features.size(); ++k) {
        const double exact = sorted_pssd_dissimilarity(query, features[k]);
        if (database == &floats) {  // Feature_storage::float32's bound
          const double bound = unit * (query.sum() + features[k].sum()) +
                               unit * (static_cast<double>(stride) / 32. + 4.) * exact;
          BOOST_TEST(std::abs(one[k] - exact) <= bound);
        } else {  // uint16: exactly the L1 distance of the quantized values
          long distance = 0;
          for (Eigen::Index i = 0; i < query.size(); ++i)
            distance += std::abs(std::lround(query(i) * 65535.) - std::lround(features[k](i) * 65535.));
          BOOST_TEST(one[k] == static_cast<double>(distance) / 65535.);
          BOOST_TEST(std::abs(one[k] - exact) <= static_cast<double>(length) / 65535.);
        }
      }
      // A feature against itself is at 0; no second order is tried (its reversal is not at 0).
      Sorted_feature_database self(length, database->storage());
      self.push_back(query);
      self.push_back(query.reverse());
      double distances[2] = {-1., -1.};
      sorted_pssd_scan(query, self, distances);
      BOOST_TEST(distances[0] == 0.);
      if (levels > 1) BOOST_TEST(distances[1] > 0.);
    }
  }
}

BOOST_AUTO_TEST_CASE(sorted_feature_database_rejects_features_that_do_not_fit) {
  std::mt19937_64 rng(35);
  const Eigen::VectorXd f = sorted_pssd_feature(random_descriptors(10, 20, rng), 5);
  BOOST_CHECK_THROW(Sorted_feature_database(0), Parameter_error);
  Sorted_feature_database other_length(f.size() + 1, Feature_storage::float32);
  BOOST_CHECK_THROW(other_length.push_back(f), Parameter_error);
  double out = 0.;
  BOOST_CHECK_THROW(sorted_pssd_scan(f, other_length, &out), Parameter_error);
  Sorted_feature_database fixed(static_cast<std::size_t>(f.size()));
  Eigen::VectorXd out_of_range = f;
  out_of_range(3) = 1.5;
  BOOST_CHECK_THROW(fixed.push_back(out_of_range), Parameter_error);
  BOOST_TEST(fixed.size() == 0u);  // nothing half-added
  BOOST_CHECK_NO_THROW(fixed.push_back(f));
  BOOST_CHECK_THROW(sorted_pssd_scan(out_of_range, fixed, &out), Parameter_error);
  Sorted_feature_database floats(static_cast<std::size_t>(f.size()), Feature_storage::float32);
  BOOST_CHECK_NO_THROW(floats.push_back(out_of_range));  // float32 stores any value
}
