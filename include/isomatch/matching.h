// Matching of two sets of point-based statistical shape descriptors (PSSDs), paper Sect. 4.2:
//
//  - bipartite graph matching (BGM): delta*(V_a, V_b), the minimum over the bijections pi of
//    sum_i ||v_i^(a) - v_pi(i)^(b)||_1, i.e. a minimum-weight perfect matching on the complete
//    bipartite graph, solved as a dense linear assignment problem;
//  - Fiedler-vector matching (FV): each set is reordered once, off line, by the Fiedler vector of
//    the Laplacian of its proximity graph, and two shapes are compared by the L1 distance of the
//    reordered, concatenated PSSDs; a whole database is scanned with fiedler_scan().
//
// This stage is purely numerical: it takes descriptor matrices and geodesic distance matrices,
// never meshes.
#ifndef ISOMATCH_MATCHING_H
#define ISOMATCH_MATCHING_H

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace isomatch {

/// A set of r PSSDs as an r x d matrix, one descriptor per row (d = B + 4: B histogram bins and
/// the four extra components of Sect. 4.1). Row-major, so that one descriptor is contiguous.
using Descriptor_matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A dense n x m cost matrix of a linear assignment problem: entry (i, j) is the cost of
/// assigning row i to column j. Row-major, the layout the solvers scan.
using Cost_matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ---------------------------------------------------------------------------------------------
// Linear assignment
// ---------------------------------------------------------------------------------------------

/// Solution of a linear assignment problem.
struct Linear_assignment {
  /// Value of `row_to_column` for a row left without a column (only when rows > columns).
  static constexpr std::size_t unmatched = std::numeric_limits<std::size_t>::max();

  /// Sum of cost(i, row_to_column[i]) over the matched rows, summed in increasing row order.
  double cost = 0.;
  /// Column assigned to each row; min(rows, columns) rows are matched, to distinct columns.
  std::vector<std::size_t> row_to_column;
};

/// Minimum-cost assignment on a dense cost matrix (the default solver).
///
/// A shortest-augmenting-path solver in the style of Jonker and Volgenant (1987): column
/// reduction with reduction transfer and two passes of augmenting row reduction find most of the
/// assignment cheaply (all of it, typically, for two near-duplicate descriptor sets), then every
/// row still free is assigned by a Dijkstra search for a shortest augmenting path on reduced
/// costs, O(n m) per row. The whole solve is O(n^2 m) in the worst case and needs O(n + m) memory
/// beyond the matrix.
///
/// Rectangular matrices are supported: when rows <= columns every row is matched (to distinct
/// columns) and the cost is minimal among all such injections; when rows > columns the problem
/// is solved on the transpose, every column is matched and the rows left over are marked
/// Linear_assignment::unmatched. Ties are broken deterministically (the same matrix always gives
/// the same assignment), but which of several optimal assignments is returned is unspecified.
///
/// Exactness: the result is optimal up to floating-point rounding of the reduced costs, i.e. its
/// cost exceeds the true optimum by at most a few units in the last place of
/// n * max|cost(i, j)|.
///
/// @param cost an n x m matrix of finite values (any sign); n = 0 or m = 0 gives an empty
///        assignment of cost 0
/// @return the assignment and its cost
/// @throws Parameter_error if an entry is NaN or infinite
Linear_assignment solve_linear_assignment(const Cost_matrix& cost);

/// Reference solver of the same problem as solve_linear_assignment(), with Boost.Graph: the
/// assignment is a minimum-cost flow of value min(n, m) on the network
/// source -> rows -> columns -> sink (unit capacities, cost(i, j) on the row-column arcs), found
/// by boost::successive_shortest_path_nonnegative_weights. Slow (a binary-heap Dijkstra on
/// n m arcs per augmentation); meant as a test oracle and for benchmarks.
///
/// Boost's Dijkstra throws on any negative reduced arc cost, which floating-point rounding of the
/// potentials produces on real-valued costs. The network therefore carries integer costs: the
/// costs, shifted by their minimum, are multiplied by 2^k and rounded, 2^k the largest power of
/// two with 2^k * range <= 2^59 / (n + m + 2) (range = max - min cost), so that no path length,
/// potential or reduced cost overflows 64 bits. The grid step h = 2^-k is below
/// 2 (n + m + 2) range / 2^59 (1.4e-15 range at n = m = 200). The returned assignment is exactly
/// optimal for the rounded costs, hence within min(n, m) * h of the true optimum; integer costs
/// whose range is at most 2^59 / (n + m + 2) are solved exactly. The returned `cost` is summed
/// from the original entries.
///
/// @param cost an n x m matrix of finite values (any sign)
/// @return the assignment and its cost; rectangular matrices as in solve_linear_assignment()
/// @throws Parameter_error if an entry is NaN or infinite
Linear_assignment solve_linear_assignment_min_cost_flow(const Cost_matrix& cost);

// ---------------------------------------------------------------------------------------------
// Descriptor cost matrices
// ---------------------------------------------------------------------------------------------

/// L1 cost matrix of two descriptor sets: C(i, j) = sum_k |a(i, k) - b(j, k)|, the edge weights
/// of the bipartite graph of Sect. 4.2. Vectorized (AVX2 when the library is built with it) as
/// C(i, j) = sum_k a(i, k) + sum_k b(j, k) - 2 sum_k min(a(i, k), b(j, k)), which takes two
/// floating-point operations a term instead of three; the absolute error of an entry is below
/// 2 (d + 1) eps (sum_k |a(i, k)| + |b(j, k)|) (eps = 2^-52, about 1e-14 for PSSDs), entries
/// are never negative, and two identical rows give exactly 0.
///
/// @param a r1 x d descriptors
/// @param b r2 x d descriptors
/// @return the r1 x r2 cost matrix
/// @throws Parameter_error if the numbers of columns differ or an entry is NaN or infinite
Cost_matrix l1_cost_matrix(const Descriptor_matrix& a, const Descriptor_matrix& b);

/// Chi-squared cost matrix, paper Eq. (1):
/// C(i, j) = 1/2 sum_k (a(i, k) - b(j, k))^2 / (a(i, k) + b(j, k)), the terms with
/// a(i, k) = b(j, k) = 0 skipped. This is the histogram distance of the RuSa08 baseline (Ruggeri
/// and Saupe 2008), which matches sets of histograms by bipartite matching under chi-squared. It
/// is applied to every column given: pass only the histogram columns (e.g. `a.leftCols(B)`) to
/// leave the four extra PSSD components out.
///
/// @param a r1 x d histograms, entries >= 0
/// @param b r2 x d histograms, entries >= 0
/// @return the r1 x r2 cost matrix
/// @throws Parameter_error if the numbers of columns differ or an entry is negative, NaN or
///         infinite
Cost_matrix chi_squared_cost_matrix(const Descriptor_matrix& a, const Descriptor_matrix& b);

// ---------------------------------------------------------------------------------------------
// Bipartite graph matching (BGM)
// ---------------------------------------------------------------------------------------------

/// Distance between two descriptors used as the edge weight of the bipartite graph.
enum class Descriptor_metric {
  l1,          ///< sum_k |a_k - b_k|: the paper's choice for PSSDs (Sect. 4.2)
  chi_squared  ///< paper Eq. (1): the RuSa08 baseline's histogram distance
};

/// Result of a bipartite graph matching.
struct Bipartite_matching {
  /// delta*(V_a, V_b): the sum of the edge weights of the optimal matching.
  double dissimilarity = 0.;
  /// pi*: row i of `a` is matched to row correspondence[i] of `b`
  /// (Linear_assignment::unmatched for the rows of `a` left over when `a` has more rows).
  std::vector<std::size_t> correspondence;
};

/// Bipartite graph matching dissimilarity delta*(V_a, V_b) of two descriptor sets, paper
/// Sect. 4.2: the minimum-weight perfect matching of the complete bipartite graph between the
/// rows of `a` and those of `b`, edges weighted by `metric`; 0 for a set against any permutation
/// of itself.
///
/// Exactness and speed: with the L1 metric and every entry in [0, 1] (all PSSDs), the entries
/// are rounded to multiples of 2^-20 and the costs, now integers in units of 2^-20, are solved by
/// an integer instance of the solve_linear_assignment() solver, whose vector kernels take twice
/// as many columns per instruction (about 1.6 times faster at r = 100 with the cost matrix).
/// delta* is then the exact optimum for the rounded descriptors, exactly symmetric in `a` and
/// `b`, and within min(r1, r2) d 2^-20 of the real-valued optimum (each cost moves by at most
/// d 2^-20; on TOSCA's descriptors the difference is 1e-6 relative on average, at most 5e-6).
/// Other inputs (entries outside [0, 1], chi-squared) take real-valued costs and the double
/// solver, symmetric up to rounding.
///
/// Sets of different sizes r1 != r2 (a shape that yielded fewer reference points) are matched on
/// min(r1, r2) pairs: every descriptor of the smaller set is matched to a distinct descriptor of
/// the larger set and the unmatched ones add nothing. Such a dissimilarity is a sum over fewer
/// pairs, so it is not on the same scale as the r x r ones; callers that mix sizes should
/// normalize or penalize as their retrieval protocol requires.
///
/// @param a r1 x d descriptors of the first shape, r1 >= 1
/// @param b r2 x d descriptors of the second shape, r2 >= 1, same d
/// @param metric edge weight; default Descriptor_metric::l1 (the paper's)
/// @return delta* and the correspondence pi*
/// @throws Parameter_error if a set is empty, the numbers of columns differ, an entry is NaN or
///         infinite, or (chi-squared) an entry is negative
Bipartite_matching bipartite_matching_dissimilarity(const Descriptor_matrix& a,
                                                    const Descriptor_matrix& b,
                                                    Descriptor_metric metric = Descriptor_metric::l1);

// ---------------------------------------------------------------------------------------------
// Fiedler-vector matching (FV)
// ---------------------------------------------------------------------------------------------

/// The Fiedler-ordered feature vector of one shape (paper Sect. 4.2, "Fiedler Vector Based
/// Matching").
struct Fiedler_feature {
  /// order[k] = index of the reference point (row of the PSSD matrix) at position k, by
  /// decreasing Fiedler component.
  std::vector<std::size_t> order;
  /// f = (v_order[0], ..., v_order[r-1]): the reordered PSSD rows, concatenated (r * d values).
  Eigen::VectorXd feature;
  /// d, the length of one PSSD block of `feature`.
  std::size_t block_size = 0;
  /// The Fiedler vector as the eigensolver returned it (unit norm, arbitrary sign); empty for
  /// r = 1.
  Eigen::VectorXd fiedler_vector;
  /// lambda_2, the algebraic connectivity of the proximity graph (0 for r = 1).
  double algebraic_connectivity = 0.;
  /// (lambda_3 - lambda_2) / lambda_2: how well separated the Fiedler vector is. Near 0, lambda_2
  /// is (nearly) repeated and the order is not stable (see fiedler_feature()); +infinity for
  /// r <= 2, where the order is determined up to reversal.
  double fiedler_gap = std::numeric_limits<double>::infinity();
};

/// Fiedler-ordered feature vector of a shape.
///
/// The proximity graph on the r reference points is complete with weights
/// w_ij = exp(-g_ij), g_ij the geodesic distance between reference points i and j divided by the
/// shape's g_max (the normalization of the descriptor stage). Normalized distances lie in [0, 1],
/// so weights lie in [1/e, 1] and the Laplacian is well conditioned; raw distances would make
/// exp(-g) underflow towards 0 on a large shape, leaving a numerically disconnected graph whose
/// Fiedler vector only separates components. The Laplacian L = D - W (D the diagonal of weighted
/// degrees) is diagonalized densely (Eigen::SelfAdjointEigenSolver, O(r^3), done once per shape
/// off line); the eigenvector of its second smallest eigenvalue lambda_2 is the Fiedler vector,
/// and the reference points are ordered by decreasing Fiedler component (ties by increasing
/// index).
///
/// The sign of an eigenvector is arbitrary and flipping it reverses the order: this is not
/// fixed here but absorbed by fiedler_dissimilarity(), which compares both orders of one side.
///
/// Repeated lambda_2: when lambda_2 is (nearly) a double eigenvalue, e.g. for a shape with a
/// symmetry that exchanges reference points, the Fiedler vector is an arbitrary unit vector of a
/// 2D eigenspace and a tiny perturbation of the distances can rotate it, so the order (and the
/// FV dissimilarity) is unstable. This is a limit of the method, not of the solver: the field
/// `fiedler_gap` = (lambda_3 - lambda_2) / lambda_2 reports it; a gap below about 1e-3 means
/// the order should not be trusted and the shape is better compared by BGM.
///
/// @param pssd r x d descriptors of the shape, r >= 1
/// @param normalized_geodesics r x r geodesic distances between the reference points, divided by
///        g_max: finite, in [0, 1.5] (normalized distances are at most 1; the margin allows for
///        approximate geodesics), the mean of (i, j) and (j, i) is used, so approximate
///        distances that are not exactly symmetric are accepted; the diagonal is ignored
/// @return order, feature vector, Fiedler vector, lambda_2 and gap
/// @throws Parameter_error if the sizes disagree, r = 0, a descriptor entry is NaN or infinite,
///         or a distance is NaN, infinite, negative or above 1.5 (not normalized by g_max)
/// @throws Solver_error if the dense eigensolver fails
Fiedler_feature fiedler_feature(const Descriptor_matrix& pssd,
                                const Eigen::MatrixXd& normalized_geodesics);

/// FV dissimilarity delta_L(a, b) = min(||f_a - f_b||_1, ||rev(f_a) - f_b||_1), where rev
/// reverses the order of the d-blocks (the PSSDs) of f_a, keeping each block as it is. The
/// paper's delta_L* = ||f_a - f_b||_1 depends on the arbitrary signs of the two Fiedler
/// vectors; the minimum over both orders does not, and is symmetric. Plain scalar double loop:
/// the reference that fiedler_scan() is checked against.
///
/// @param a feature of the first shape
/// @param b feature of the second shape, same r and d
/// @return delta_L(a, b) >= 0
/// @throws Parameter_error if the block sizes or lengths differ
double fiedler_dissimilarity(const Fiedler_feature& a, const Fiedler_feature& b);

// ---------------------------------------------------------------------------------------------
// Sorted PSSD columns (beyond the paper): an order-free alternative to the Fiedler order
// ---------------------------------------------------------------------------------------------

/// The distribution of each PSSD component over a set of samples, as its quantile function at
/// `levels` equal-mass levels, the components concatenated (component 0's `levels` values, then
/// component 1's, ...): the feature of Matching_method::sorted. Each column of `pssd` (one row
/// per sample) is sorted, and level l holds the mean of the sorted values over the l-th of
/// `levels` equal shares of the rows (a row straddling two shares counts in both with its
/// fraction). With `levels` = the number of rows it is each column sorted: sorting a column is the
/// optimal matching of that one component between two shapes (in 1-D the optimal assignment pairs
/// the values in order), so no order of the reference points has to be found, and none can flip
/// between poses as the Fiedler order does. With more rows than levels (the PSSDs of every sample
/// of Q, r levels: what describe_shape() stores) the L1 distance of two features is r times the
/// 1-D earth mover's distance of the two components' distributions at that resolution, estimated
/// from all of Q instead of its first r samples.
/// @param pssd one PSSD per row, at least `levels` rows
/// @param levels quantile levels, in [1, pssd.rows()]
/// @throws Parameter_error if the matrix is empty, has a NaN or infinite entry, or `levels` is
///         out of range
Eigen::VectorXd sorted_pssd_feature(const Descriptor_matrix& pssd, std::size_t levels);

/// sorted_pssd_feature(pssd, pssd.rows()): every column sorted.
Eigen::VectorXd sorted_pssd_feature(const Descriptor_matrix& pssd);

/// The same quantile functions at fewer levels: `feature` (components of `levels` values each,
/// each nondecreasing, as sorted_pssd_feature() returns them) averaged over `fewer_levels` equal
/// shares, what comparing features of different resolutions needs.
/// @throws Parameter_error if `feature` is not a whole number of components of `levels` values
///         or `fewer_levels` is not in [1, levels]
Eigen::VectorXd coarser_sorted_pssd_feature(const Eigen::VectorXd& feature, std::size_t levels,
                                            std::size_t fewer_levels);

/// L1 distance of two sorted_pssd_feature()s of the same size. Of features of r rows each sorted
/// (one level a row): the sum over the components of the optimal 1-D matching cost of that
/// component, a lower bound of the L1 bipartite matching cost delta* of the same PSSDs (which
/// must match every component with one permutation). Of features at r levels from more rows (the
/// stored ones): the same sum for the components' distributions over all samples, on delta*'s
/// scale.
/// @throws Parameter_error if the sizes differ
double sorted_pssd_dissimilarity(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

/// Number format of the feature vectors stored in a Fiedler_database.
enum class Feature_storage {
  /// 4 bytes a value. Each value is rounded to float (relative error <= 2^-24) and the L1 sums
  /// are accumulated in float in 32 partial sums of n = ceil(L / 32) terms (L the feature length):
  /// a scan distance differs from fiedler_dissimilarity() by at most
  /// 2^-24 (|q|_1 + |x|_1) + 2^-24 (n + 4) delta (rounding of the values, then of the
  /// terms and partial sums), about 5e-6 delta at L = 2,400.
  float32,
  /// 2 bytes a value, half the memory traffic of float32: fixed point q = round(65535 x) for x
  /// in [0, 1] (PSSD entries are normalized into [0, 1]), query quantized the same way, exact
  /// integer sums. A scan distance differs from fiedler_dissimilarity() by at most L / 65535
  /// (both roundings at every term); the typical error is far smaller since rounding errors
  /// are independent.
  uint16
};

/// Uint16 feature rows held elsewhere, e.g. in a memory-mapped Packed_database file: the layout
/// of a Fiedler_database of Feature_storage::uint16 (`count` rows of `stride` values, L =
/// feature_length values then zero padding, and the plain sum of each row), without owning it.
/// The same scan runs over both, so a memory-mapped database gives the distances of an
/// in-memory one to the bit.
struct Fiedler_rows_view {
  std::size_t feature_length = 0;      ///< L = r * d
  std::size_t block_size = 0;          ///< d
  std::size_t stride = 0;              ///< L rounded up to 32
  std::size_t count = 0;               ///< number of rows
  const std::uint16_t* rows = nullptr; ///< count * stride values
  const std::uint64_t* sums = nullptr; ///< count row sums
};

/// A database of Fiedler feature vectors of one length L = r * d, stored contiguously (one row
/// of `stride()` values per shape, the padding zero) in the chosen number format, for scans that
/// read each database vector once. At r = 100, B = 20 a shape takes 4.8 KB in uint16 and
/// 9.6 KB in float32 (48 MB and 96 MB for 10,000 shapes).
class Fiedler_database {
 public:
  /// @param feature_length L = r * d, >= 1
  /// @param block_size d, >= 1, dividing L
  /// @param storage number format of the stored values; default Feature_storage::uint16, since
  ///        a scan is bound by memory bandwidth and PSSD entries lie in [0, 1] (use float32 for
  ///        features with other values)
  /// @throws Parameter_error if the lengths are 0 or d does not divide L
  Fiedler_database(std::size_t feature_length, std::size_t block_size,
                   Feature_storage storage = Feature_storage::uint16);

  /// Appends a feature vector (its index is the previous size()).
  /// @throws Parameter_error if its length or block size differs from the database's, or
  ///         (uint16) a value is outside [0, 1]
  void push_back(const Fiedler_feature& feature);
  /// Reserves memory for `count` vectors.
  void reserve(std::size_t count);

  std::size_t size() const { return m_size; }                      ///< number of vectors
  std::size_t feature_length() const { return m_feature_length; }  ///< L, the values of a vector
  std::size_t block_size() const { return m_block_size; }          ///< c, the values of one PSSD row
  Feature_storage storage() const { return m_storage; }            ///< float32 or 16-bit fixed point
  /// Values between the starts of two consecutive stored vectors (L rounded up to 32).
  std::size_t stride() const { return m_stride; }
  /// Bytes of stored feature data (with the row sums of uint16 storage).
  std::size_t memory_bytes() const;

  /// Stored rows, float32 storage (nullptr otherwise).
  const float* float_data() const { return m_float.empty() ? nullptr : m_float.data(); }
  /// Stored rows, uint16 storage (nullptr otherwise).
  const std::uint16_t* fixed_data() const { return m_fixed.empty() ? nullptr : m_fixed.data(); }
  /// The stored rows as a Fiedler_rows_view, uint16 storage.
  /// @throws Parameter_error for float32 storage
  Fiedler_rows_view fixed_view() const;
  /// Sum of the values of each stored row, uint16 storage (nullptr otherwise).
  const std::uint64_t* fixed_sums() const {
    return m_fixed_sums.empty() ? nullptr : m_fixed_sums.data();
  }

 private:
  std::size_t m_feature_length;
  std::size_t m_block_size;
  std::size_t m_stride;
  Feature_storage m_storage;
  std::size_t m_size = 0;
  std::vector<float> m_float;
  std::vector<std::uint16_t> m_fixed;
  std::vector<std::uint64_t> m_fixed_sums;
};

/// FV dissimilarities of a query against every vector of a database:
/// out_distances[k] ~ fiedler_dissimilarity(query, database feature k), within the tolerance
/// of the database's Feature_storage. Both block orders of the query are held in cache and each
/// database vector is read once, so the scan is bound by memory bandwidth (AVX2 kernels when the
/// library is built with them).
///
/// @param query feature of the query shape, same length and block size as the database
/// @param database the database
/// @param out_distances array of database.size() values, written
/// @param threads number of threads (the database is split into contiguous ranges); 0 = all
///        hardware threads; default 1
/// @throws Parameter_error if the query does not fit the database, or (uint16) a query value is
///         outside [0, 1]
void fiedler_scan(const Fiedler_feature& query, const Fiedler_database& database,
                  double* out_distances, unsigned threads = 1);

/// fiedler_scan() of the database's vectors [begin, end) only (what an all-pairs matrix needs, row
/// i against the vectors after i): out_distances[k - begin] for k in [begin, end), the same numbers
/// as the whole scan.
/// @throws Parameter_error as fiedler_scan(), or if begin > end or end > database.size()
void fiedler_scan(const Fiedler_feature& query, const Fiedler_database& database, std::size_t begin,
                  std::size_t end, double* out_distances, unsigned threads = 1);

/// fiedler_scan() over uint16 rows held elsewhere (see Fiedler_rows_view): the same kernel and
/// the same numbers as a Fiedler_database of Feature_storage::uint16 holding those rows.
/// @param query feature of the query shape, of length rows.feature_length and block size
///        rows.block_size
/// @param rows the rows; rows.stride must be rows.feature_length rounded up to 32
/// @param out_distances array of rows.count values, written
/// @param threads as fiedler_scan()
/// @throws Parameter_error if the query does not fit the rows, the stride is not the padded
///         length, or a query value is outside [0, 1]
void fiedler_scan(const Fiedler_feature& query, const Fiedler_rows_view& rows, double* out_distances,
                  unsigned threads = 1);

/// The sorted features (sorted_pssd_feature()) of a set of shapes, all of one length, stored for
/// sorted_pssd_scan() as a Fiedler_database stores FV features: one padded row a shape in the
/// chosen Feature_storage (each row is one block, since a sorted feature has no block order to
/// reverse). At r = 100, B = 20 a shape takes 4.8 KB in uint16, 9.6 KB in float32.
class Sorted_feature_database {
 public:
  /// @param feature_length r * (B + 4), >= 1
  /// @param storage number format of the stored values; default Feature_storage::uint16 (feature
  ///        values lie in [0, 1], as the PSSD entries they are means of)
  /// @throws Parameter_error if the length is 0
  explicit Sorted_feature_database(std::size_t feature_length, Feature_storage storage = Feature_storage::uint16);

  /// Appends a feature (its index is the previous size()).
  /// @throws Parameter_error if its length differs from the database's, or (uint16) a value is
  ///         outside [0, 1]
  void push_back(const Eigen::VectorXd& feature);
  /// Reserves memory for `count` features.
  void reserve(std::size_t count) { m_rows.reserve(count); }

  std::size_t size() const { return m_rows.size(); }                      ///< number of features
  std::size_t feature_length() const { return m_rows.feature_length(); }  ///< values of a feature
  Feature_storage storage() const { return m_rows.storage(); }            ///< float32 or 16-bit fixed point
  std::size_t memory_bytes() const { return m_rows.memory_bytes(); }      ///< bytes of stored data
  /// The stored rows (feature_length() values in one block each), as the scan reads them.
  const Fiedler_database& rows() const { return m_rows; }

 private:
  Fiedler_database m_rows;
};

/// Matching_method::sorted's dissimilarities of a query against every feature of a database:
/// out_distances[k] ~ sorted_pssd_dissimilarity(query, feature k), within the tolerance of the
/// database's Feature_storage (float32: about 5e-6 relative at L = 2,400; uint16: at most
/// L / 65535). The scan of fiedler_scan() in one order instead of two: each database row is read
/// once against one query row held in cache.
/// @param query a sorted feature of the database's length
/// @param database the database
/// @param out_distances array of database.size() values, written
/// @param threads number of threads (the database is split into contiguous ranges); 0 = all
///        hardware threads; default 1; the result does not depend on it
/// @throws Parameter_error if the query's length differs from the database's, or (uint16) a query
///         value is outside [0, 1]
void sorted_pssd_scan(const Eigen::VectorXd& query, const Sorted_feature_database& database,
                      double* out_distances, unsigned threads = 1);

/// sorted_pssd_scan() of the database's features [begin, end) only (what an all-pairs matrix
/// needs, row i against the features after i): out_distances[k - begin] for k in [begin, end),
/// the same numbers as the whole scan.
/// @throws Parameter_error as sorted_pssd_scan(), or if begin > end or end > database.size()
void sorted_pssd_scan(const Eigen::VectorXd& query, const Sorted_feature_database& database, std::size_t begin,
                      std::size_t end, double* out_distances, unsigned threads = 1);

}  // namespace isomatch

#endif  // ISOMATCH_MATCHING_H
