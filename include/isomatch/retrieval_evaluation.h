// Retrieval effectiveness of a dissimilarity matrix against a classification: the measures of
// the paper's Sect. 5 (Tables 1-2: P50, P100, BEP, RP, NN; Fig. 11: precision-recall) and the
// standard ones of the Princeton Shape Benchmark, plus the CSV files the command-line tool
// reads and writes (dissimilarity matrices, classifications) and the JSON report.
//
// References
//  - [PSB] P. Shilane, P. Min, M. Kazhdan, T. Funkhouser, "The Princeton Shape Benchmark",
//    Shape Modeling International 2004, Sect. 4 (nearest neighbour, first and second tier,
//    E-measure, discounted cumulative gain).
//  - [BKS05] B. Bustos, D. Keim, D. Saupe, T. Schreck, D. Vranic, "Feature-based similarity
//    search in 3D object databases", ACM Computing Surveys 37(4), 2005 (precision-recall,
//    R-precision); [TV04] J. Tangelder, R. Veltkamp, "A survey of content based 3D shape
//    retrieval methods", SMI 2004. The paper cites both for its measures.
//  - [MRS08] C. Manning, P. Raghavan, H. Schuetze, "Introduction to Information Retrieval",
//    Cambridge 2008, Sect. 8.4 (average precision, interpolated precision at recall levels).
//
// Conventions shared by every measure (n shapes, query q, class size C of q):
//  - Row q of the matrix holds the dissimilarities of q to every database shape; the matrix
//    need not be symmetric and its diagonal is ignored: q is never among its own results, so
//    each query ranks the n-1 other shapes and has R = C-1 relevant ones.
//  - Ranking: ascending dissimilarity; equal dissimilarities are ordered by increasing column
//    index. This makes every measure a deterministic function of the matrix, but it favours
//    whichever class has the smaller indices among tied shapes; a method that outputs many
//    exact ties should be read with that in mind (see the "ties" test).
//  - A query whose class has no other member (R = 0) cannot retrieve anything relevant: it is
//    left out of every average and counted in Retrieval_measures::singleton_queries.
//  - Every value is a fraction in [0,1] (multiply by 100 for the paper's percentages).
#ifndef ISOMATCH_RETRIEVAL_EVALUATION_H
#define ISOMATCH_RETRIEVAL_EVALUATION_H

#include <Eigen/Core>

#include <cstddef>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace isomatch {

namespace internal {
class Json_writer;
}

/// Number of results the E-measure looks at, as in [PSB] ("the first 32 retrieved models",
/// about one page of thumbnails). A database with fewer than 33 shapes uses its n-1.
constexpr std::size_t e_measure_cutoff = 32;

/// Recall levels of the precision-recall curve: 0.05, 0.10, ..., 1.00.
constexpr std::size_t precision_recall_levels = 20;

/// The measures of one query (one row of the dissimilarity matrix).
/// See Retrieval_measures for the definition of each field.
struct Query_retrieval_measures {
  std::size_t query = 0;     ///< row index of the query
  std::size_t relevant = 0;  ///< R = C-1, the shapes of the query's class other than itself
  double nn = 0;           ///< 1 if the nearest other shape is relevant, else 0
  double first_tier = 0;   ///< relevant shapes among the R nearest, over R
  double second_tier = 0;  ///< relevant shapes among the 2R nearest, over R
  double e_measure = 0;    ///< the E-measure of the 32 nearest
  double dcg = 0;          ///< discounted cumulative gain, normalized
  double average_precision = 0;  ///< equals p100
  double p50 = 0;          ///< average precision over recall [0, 50%] (see Retrieval_measures)
  double p100 = 0;         ///< average precision over recall [0, 100%]
  /// Interpolated precision at recall i/20, i = 1..20 (index i-1).
  std::vector<double> interpolated_precision;
};

/// Retrieval measures averaged over the queries (arithmetic mean over the evaluated queries,
/// every query weighted equally, as in [PSB] and the paper).
///
/// For one query with R relevant shapes, let rel(k) = 1 when the k-th ranked shape (k = 1..n-1)
/// is of the query's class, r_j the rank of the j-th relevant shape (j = 1..R) and
/// p_j = j / r_j the precision at that rank. Then:
struct Retrieval_measures {
  /// Nearest neighbour: rel(1) [PSB]; the paper's NN ("recognition ability").
  double nn = 0;
  /// First tier: (number of relevant shapes in the top R) / R [PSB]. With R retrieved shapes
  /// this is also the R-precision [BKS05]: the paper's RP.
  double first_tier = 0;
  /// Second tier: (relevant shapes in the top 2R) / R [PSB]; the paper's BEP ("Bull's Eye
  /// Performance (second tier)").
  double second_tier = 0;
  /// E-measure [PSB]: with m = min(32, n-1) retrieved shapes, P = (relevant in top m)/m and
  /// Rc = (relevant in top m)/R, E = 2/(1/P + 1/Rc) = 2 P Rc/(P + Rc), and E = 0 when P + Rc = 0.
  double e_measure = 0;
  /// Normalized discounted cumulative gain [PSB] over the whole ranking: DCG_1 = rel(1),
  /// DCG_k = DCG_{k-1} + rel(k)/log2(k), divided by the ideal value 1 + sum_{k=2..R} 1/log2(k)
  /// (all relevant shapes first), so a perfect ranking gives 1.
  double dcg = 0;
  /// Mean average precision [MRS08]: mean over queries of AP = (1/R) sum_j p_j.
  double mean_average_precision = 0;
  /// Average precision over the recall range [0, 50%] (the paper's P̄50).
  ///
  /// The paper gives no formula. We take the mean of the precision-recall step function
  /// p(r) over [0, x] (x = 0.5 here): P̄_x = (1/x) integral_0^x p(r) dr, where p(r) is the
  /// precision at the first rank whose recall reaches r, i.e. p(r) = p_j for r in ((j-1)/R, j/R].
  /// In terms of the relevant shapes: P̄_x = (1/x) sum_j p_j |((j-1)/R, j/R] ∩ [0, x]|.
  ///  - When xR is an integer (R even for x = 0.5) this is exactly the mean of p_j over the
  ///    relevant shapes with recall j/R <= x.
  ///  - Otherwise the shape whose recall interval straddles x enters with the fraction of its
  ///    interval below x (for R = 3: P̄50 = (2 p_1 + p_2)/3), and P̄50 stays defined for R = 1
  ///    (P̄50 = p_1), where no relevant shape has recall <= 50%.
  ///  - P̄_100 is then exactly AP, and P̄50 >= P̄100 whenever p_j does not increase with j
  ///    (the usual case, and the paper's tables).
  /// The step function is not interpolated, so P̄50 and P̄100 differ from the area under the
  /// (interpolated) precision_recall curve.
  double p50 = 0;
  /// Average precision over the recall range [0, 100%] (the paper's P̄100); definition of p50
  /// with x = 1, hence equal to mean_average_precision up to rounding.
  double p100 = 0;
  /// Averaged precision-recall curve, 20 points (recall, precision) at recall 0.05, ..., 1.0.
  /// Per query the precision at level L is interpolated [MRS08]: the largest precision at any
  /// rank whose recall is >= L, i.e. max_{j >= ceil(L R)} p_j (computed in integers, so
  /// L = 0.15 with R = 20 uses j >= 3 exactly).
  std::vector<std::pair<double, double>> precision_recall;
  /// Number of queries averaged (those with R >= 1).
  std::size_t queries = 0;
  /// Number of queries left out because their class has a single member.
  std::size_t singleton_queries = 0;
};

/// Measures of every query with at least one other shape in its class, in row order
/// (singleton queries are absent; `query` gives the row).
///
/// @param dissimilarity n x n matrix, row = query, column = database shape; entries may be
///        +-infinity (ranked last / first) but not NaN; the diagonal is not read.
/// @param labels class of each shape (n entries, the order of the rows and columns).
/// @return the measures of each evaluated query.
/// @throws Input_error if the matrix is not square or is empty, its size differs from the
///         number of labels, or an off-diagonal entry is NaN (the message names row and column).
std::vector<Query_retrieval_measures> evaluate_retrieval_per_query(
    const Eigen::MatrixXd& dissimilarity, const std::vector<int>& labels);

/// Same with string labels (two shapes are of the same class when their labels are equal).
/// @param dissimilarity as above.
/// @param labels class name of each shape.
std::vector<Query_retrieval_measures> evaluate_retrieval_per_query(
    const Eigen::MatrixXd& dissimilarity, const std::vector<std::string>& labels);

/// Averages per-query measures (as returned by evaluate_retrieval_per_query) into
/// Retrieval_measures, e.g. to evaluate a subset of the queries.
/// @param per_query measures of the queries to average (each with 20 interpolated precisions).
/// @param singleton_queries number of queries left out for being alone in their class, copied
///        into the result.
/// @return the means, with `queries = per_query.size()`.
/// @throws Input_error if `per_query` is empty (no class has two members: nothing to average).
Retrieval_measures average_retrieval_measures(const std::vector<Query_retrieval_measures>& per_query,
                                              std::size_t singleton_queries);

/// Retrieval measures of `dissimilarity` against `labels`, averaged over all queries whose
/// class has another member. See Retrieval_measures for the definitions and the header comment
/// for ranking, ties and singleton classes.
///
/// @param dissimilarity n x n matrix, row = query, column = database shape (not necessarily
///        symmetric; diagonal ignored; no NaN).
/// @param labels class label of each of the n shapes.
/// @return the averaged measures, `queries` evaluated queries and `singleton_queries` skipped.
/// @throws Input_error on a malformed matrix (see evaluate_retrieval_per_query) or when no
///         class has two members.
Retrieval_measures evaluate_retrieval(const Eigen::MatrixXd& dissimilarity, const std::vector<int>& labels);

/// Same with string labels.
Retrieval_measures evaluate_retrieval(const Eigen::MatrixXd& dissimilarity,
                                      const std::vector<std::string>& labels);

// ----------------------------------------------------------------------------------------------
// Files

/// A dissimilarity matrix with the names of its shapes (rows and columns in the same order).
struct Dissimilarity_table {
  std::vector<std::string> names;  ///< the shapes, the order of the rows and of the columns
  Eigen::MatrixXd values;          ///< values(i, j): the dissimilarity of shape i to shape j
};

/// Reads a dissimilarity matrix CSV:
/// \code
/// ,cat0,cat1,dog0
/// cat0,0,0.25,1.5
/// cat1,0.3,0,1.25
/// dog0,1.5,1.2,0
/// \endcode
/// The first header cell is free (empty or a title such as "query"), the other header cells are
/// the shape names; each following line is a shape name and its n dissimilarities. Fields may be
/// quoted (RFC 4180, no line breaks inside fields); blank lines are skipped; numbers are read
/// independently of the locale, "inf"/"-inf" are accepted.
///
/// @param path file to read.
/// @return names and n x n values.
/// @throws Input_error naming `path:line` when the file cannot be opened or is empty, a header
///         name is empty or repeated, a row has too few or too many cells, a row name differs
///         from the header name at that position (rows must be in the header's order), a cell
///         is not a number or is NaN, or the number of rows differs from the number of columns.
Dissimilarity_table read_dissimilarity_csv(const std::string& path);

/// Writes `table` in the format read by read_dissimilarity_csv (first header cell empty), with
/// the shortest decimal text of each value that reads back to the same double, through
/// internal::write_file_atomically (a reader never sees a half-written file).
///
/// @param path file to write (replaced if it exists).
/// @param table names (n, non-empty, distinct, without line breaks) and an n x n matrix.
/// @throws Input_error if the table is inconsistent, a value is NaN, or the file cannot be written.
void write_dissimilarity_csv(const std::string& path, const Dissimilarity_table& table);

/// A classification file: one row per shape, one or more label columns.
struct Classification {
  std::string path;                        ///< the file it was read from (for messages)
  std::vector<std::string> column_names;   ///< header names of the label columns (not the first)
  std::vector<std::string> shapes;         ///< first column, in file order
  std::vector<std::vector<std::string>> labels;  ///< labels[c][i]: column c of shape i
};

/// Reads a classification CSV such as the TOSCA one:
/// \code
/// shape,fine_class,coarse_class
/// david0,david,man
/// michael0,michael,man
/// \endcode
/// The header names the columns; the first column holds the shape names, each other column a
/// classification.
/// @param path file to read.
/// @throws Input_error naming `path:line` when the file cannot be opened or is empty, the header
///         has fewer than two columns or a repeated or empty name, a row has a different number
///         of cells than the header, a shape name repeats or a cell is empty.
Classification read_classification_csv(const std::string& path);

/// Index in `classification.column_names` of the column called `column`: an exact header name,
/// or a short name `s` standing for the header `s_class` ("fine" -> "fine_class",
/// "coarse" -> "coarse_class"). An exact match wins over a short one.
/// @throws Input_error naming the file and listing the available columns when none matches.
std::size_t classification_column(const Classification& classification, const std::string& column);

/// The labels of `shapes` (in that order) in the column `column` (see classification_column),
/// ready for evaluate_retrieval.
/// @param classification a classification read by read_classification_csv.
/// @param shapes names to look up, e.g. Dissimilarity_table::names.
/// @param column "fine", "coarse", or an exact header name.
/// @throws Input_error naming the file when the column does not exist or shapes are missing
///         from it; the message gives the number of missing shapes and the first five.
std::vector<std::string> class_labels(const Classification& classification,
                                      const std::vector<std::string>& shapes, const std::string& column);

// ----------------------------------------------------------------------------------------------
// JSON

/// Writes `measures` as one JSON object with exactly these members, in this order:
/// `{"NN": .., "FT": .., "ST": .., "E": .., "DCG": .., "mAP": .., "P50": .., "P100": ..,
///   "pr_curve": [[recall, precision], ...]}` (fractions in [0,1], 20 pairs).
/// The object is written as the next value of `json`, so it can be embedded in a larger report.
/// The counts `queries` and `singleton_queries` are not part of this object; a report that
/// wants them adds them next to it.
/// @param json writer positioned where a value may go (top level, after a key, in an array).
/// @param measures finite values, as produced by evaluate_retrieval.
/// @throws isomatch::Error if a value is NaN or infinite.
void write_retrieval_json(internal::Json_writer& json, const Retrieval_measures& measures);

/// `measures` as a single-line JSON object (see write_retrieval_json), without a newline.
/// @param measures finite values, as produced by evaluate_retrieval.
/// @return the JSON text.
std::string retrieval_json(const Retrieval_measures& measures);

}  // namespace isomatch

#endif  // ISOMATCH_RETRIEVAL_EVALUATION_H
