#include <isomatch/retrieval_evaluation.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/csv.h>
#include <isomatch/internal/json_writer.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <ostream>
#include <sstream>
#include <unordered_map>

namespace isomatch {

namespace {

void check_dissimilarity(const Eigen::MatrixXd& d, std::size_t number_of_labels) {
  if (d.rows() != d.cols())
    throw Input_error("dissimilarity matrix: " + std::to_string(d.rows()) + " x " +
                      std::to_string(d.cols()) + " is not square");
  if (d.rows() == 0) throw Input_error("dissimilarity matrix: empty");
  if (static_cast<std::size_t>(d.rows()) != number_of_labels)
    throw Input_error("dissimilarity matrix: " + std::to_string(d.rows()) + " shapes but " +
                      std::to_string(number_of_labels) + " class labels");
  for (Eigen::Index j = 0; j < d.cols(); ++j)
    for (Eigen::Index i = 0; i < d.rows(); ++i)
      if (i != j && std::isnan(d(i, j)))
        throw Input_error("dissimilarity matrix: NaN at row " + std::to_string(i) + ", column " +
                          std::to_string(j));
}

// P̄_x of the header: (1/x) sum_j p_j |((j-1)/R, j/R] ∩ [0, x]|, with the interval lengths
// computed on the scale of R (integers except at x R) so P̄_1 is bitwise the mean of p_j.
double mean_precision_over_recall(const std::vector<double>& precision_at_relevant, double x) {
  const double relevant = static_cast<double>(precision_at_relevant.size());
  const double end = x * relevant;
  double sum = 0;
  for (std::size_t j = 1; j <= precision_at_relevant.size(); ++j) {
    const double covered = std::min(static_cast<double>(j), end) - static_cast<double>(j - 1);
    if (covered <= 0) break;
    sum += precision_at_relevant[j - 1] * covered;
  }
  return sum / relevant / x;
}

}  // namespace

std::vector<Query_retrieval_measures> evaluate_retrieval_per_query(const Eigen::MatrixXd& dissimilarity,
                                                                   const std::vector<int>& labels) {
  check_dissimilarity(dissimilarity, labels.size());
  const std::size_t n = labels.size();
  std::map<int, std::size_t> class_size;
  for (const int label : labels) ++class_size[label];

  // ideal_dcg[R]: DCG of a ranking that puts its R relevant shapes first.
  std::vector<double> ideal_dcg(n, 0.0);
  for (std::size_t k = 1; k < n; ++k)
    ideal_dcg[k] = ideal_dcg[k - 1] + (k == 1 ? 1.0 : 1.0 / std::log2(static_cast<double>(k)));

  const std::size_t ranked = n - 1;
  const std::size_t e_cutoff = std::min(e_measure_cutoff, ranked);
  std::vector<std::size_t> order;
  order.reserve(ranked);
  std::vector<double> precision_at_relevant;
  std::vector<Query_retrieval_measures> result;

  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t relevant = class_size[labels[q]] - 1;
    if (relevant == 0) continue;

    order.clear();
    for (std::size_t j = 0; j < n; ++j)
      if (j != q) order.push_back(j);
    const Eigen::Index row = static_cast<Eigen::Index>(q);
    // Stable on an index-sorted list: equal dissimilarities stay in increasing column order.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return dissimilarity(row, static_cast<Eigen::Index>(a)) < dissimilarity(row, static_cast<Eigen::Index>(b));
    });

    std::size_t found = 0, in_first_tier = 0, in_second_tier = 0, in_e_cutoff = 0;
    double dcg = 0;
    precision_at_relevant.clear();
    for (std::size_t k = 1; k <= ranked; ++k) {
      if (labels[order[k - 1]] != labels[q]) continue;
      ++found;
      if (k <= relevant) ++in_first_tier;
      if (k <= 2 * relevant) ++in_second_tier;
      if (k <= e_cutoff) ++in_e_cutoff;
      dcg += k == 1 ? 1.0 : 1.0 / std::log2(static_cast<double>(k));
      precision_at_relevant.push_back(static_cast<double>(found) / static_cast<double>(k));
    }

    Query_retrieval_measures m;
    m.query = q;
    m.relevant = relevant;
    const double r = static_cast<double>(relevant);
    m.nn = labels[order[0]] == labels[q] ? 1.0 : 0.0;
    m.first_tier = static_cast<double>(in_first_tier) / r;
    m.second_tier = static_cast<double>(in_second_tier) / r;
    const double e_precision = static_cast<double>(in_e_cutoff) / static_cast<double>(e_cutoff);
    const double e_recall = static_cast<double>(in_e_cutoff) / r;
    m.e_measure = in_e_cutoff == 0 ? 0.0 : 2.0 * e_precision * e_recall / (e_precision + e_recall);
    m.dcg = dcg / ideal_dcg[relevant];
    m.average_precision =
        std::accumulate(precision_at_relevant.begin(), precision_at_relevant.end(), 0.0) / r;
    m.p50 = mean_precision_over_recall(precision_at_relevant, 0.5);
    m.p100 = mean_precision_over_recall(precision_at_relevant, 1.0);

    // Interpolated precision at recall L = i/20: max_{j >= ceil(L R)} p_j, from a suffix maximum.
    std::vector<double> best_from(relevant);
    double best = 0;
    for (std::size_t j = relevant; j-- > 0;) best_from[j] = best = std::max(best, precision_at_relevant[j]);
    m.interpolated_precision.resize(precision_recall_levels);
    for (std::size_t i = 1; i <= precision_recall_levels; ++i) {
      const std::size_t first = (i * relevant + precision_recall_levels - 1) / precision_recall_levels;
      m.interpolated_precision[i - 1] = best_from[first - 1];
    }
    result.push_back(std::move(m));
  }
  return result;
}

std::vector<Query_retrieval_measures> evaluate_retrieval_per_query(const Eigen::MatrixXd& dissimilarity,
                                                                   const std::vector<std::string>& labels) {
  std::map<std::string, int> ids;
  std::vector<int> numeric;
  numeric.reserve(labels.size());
  for (const std::string& label : labels)
    numeric.push_back(ids.emplace(label, static_cast<int>(ids.size())).first->second);
  return evaluate_retrieval_per_query(dissimilarity, numeric);
}

Retrieval_measures average_retrieval_measures(const std::vector<Query_retrieval_measures>& per_query,
                                              std::size_t singleton_queries) {
  if (per_query.empty())
    throw Input_error("retrieval evaluation: no query has another shape of its class (" +
                      std::to_string(singleton_queries) + " singleton queries), nothing to evaluate");
  Retrieval_measures mean;
  std::vector<double> precision(precision_recall_levels, 0.0);
  for (const Query_retrieval_measures& m : per_query) {
    mean.nn += m.nn;
    mean.first_tier += m.first_tier;
    mean.second_tier += m.second_tier;
    mean.e_measure += m.e_measure;
    mean.dcg += m.dcg;
    mean.mean_average_precision += m.average_precision;
    mean.p50 += m.p50;
    mean.p100 += m.p100;
    for (std::size_t i = 0; i < precision_recall_levels; ++i) precision[i] += m.interpolated_precision.at(i);
  }
  const double count = static_cast<double>(per_query.size());
  for (double* value : {&mean.nn, &mean.first_tier, &mean.second_tier, &mean.e_measure, &mean.dcg,
                        &mean.mean_average_precision, &mean.p50, &mean.p100})
    *value /= count;
  for (std::size_t i = 0; i < precision_recall_levels; ++i)
    mean.precision_recall.emplace_back(static_cast<double>(i + 1) / static_cast<double>(precision_recall_levels),
                                       precision[i] / count);
  mean.queries = per_query.size();
  mean.singleton_queries = singleton_queries;
  return mean;
}

namespace {

template <typename Label>
Retrieval_measures evaluate(const Eigen::MatrixXd& dissimilarity, const std::vector<Label>& labels) {
  const std::vector<Query_retrieval_measures> per_query = evaluate_retrieval_per_query(dissimilarity, labels);
  return average_retrieval_measures(per_query, labels.size() - per_query.size());
}

}  // namespace

Retrieval_measures evaluate_retrieval(const Eigen::MatrixXd& dissimilarity, const std::vector<int>& labels) {
  return evaluate(dissimilarity, labels);
}

Retrieval_measures evaluate_retrieval(const Eigen::MatrixXd& dissimilarity,
                                      const std::vector<std::string>& labels) {
  return evaluate(dissimilarity, labels);
}

// ----------------------------------------------------------------------------------------------
// Files

namespace {

std::string at(const std::string& path, std::size_t line) { return path + ":" + std::to_string(line) + ": "; }

}  // namespace

Dissimilarity_table read_dissimilarity_csv(const std::string& path) {
  const std::vector<internal::Csv_row> rows = internal::read_csv_file(path);
  if (rows.empty()) throw Input_error(path + ": empty file, expected a header line ',name1,name2,...'");
  const internal::Csv_row& header = rows.front();
  if (header.fields.size() < 2)
    throw Input_error(at(path, header.line) + "the header has no shape names (expected ',name1,name2,...')");

  Dissimilarity_table table;
  table.names.assign(header.fields.begin() + 1, header.fields.end());
  const std::size_t n = table.names.size();
  std::unordered_map<std::string, std::size_t> column_of;
  for (std::size_t c = 0; c < n; ++c) {
    const std::string& name = table.names[c];
    if (name.empty()) throw Input_error(at(path, header.line) + "empty shape name in header cell " + std::to_string(c + 2));
    const auto [it, inserted] = column_of.emplace(name, c);
    if (!inserted)
      throw Input_error(at(path, header.line) + "shape name '" + name + "' appears twice (header cells " +
                        std::to_string(it->second + 2) + " and " + std::to_string(c + 2) + ")");
  }

  // Grown row by row, not allocated n x n up front: a wide header over few rows must be an
  // error about the rows, not an allocation of n^2 doubles.
  std::vector<double> values;
  std::size_t count = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const internal::Csv_row& row = rows[r];
    const std::string where = at(path, row.line);
    if (count == n)
      throw Input_error(where + "more rows than the " + std::to_string(n) + " shapes of the header");
    if (row.fields.size() != n + 1) {
      std::string message = where + std::to_string(row.fields.size()) + " cells, expected " +
                            std::to_string(n + 1) + " (a shape name and " + std::to_string(n) +
                            " dissimilarities; the matrix must be square)";
      if (row.fields.size() == n + 2) message += "; does the header lack its first (empty) cell?";
      throw Input_error(message);
    }
    const std::string& name = row.fields.front();
    if (name != table.names[count]) {
      const auto it = column_of.find(name);
      if (it == column_of.end())
        throw Input_error(where + "row name '" + name + "' is not a header name");
      if (it->second < count)
        throw Input_error(where + "row name '" + name + "' appears twice");
      throw Input_error(where + "row '" + name + "' out of order: row " + std::to_string(count + 1) +
                        " must be '" + table.names[count] + "', as in the header");
    }
    for (std::size_t c = 0; c < n; ++c) {
      const std::string& cell = row.fields[c + 1];
      double value = 0;
      if (cell.empty())
        throw Input_error(where + "missing value in column '" + table.names[c] + "'");
      switch (internal::parse_csv_double(cell, value)) {
        case internal::Csv_number::valid: break;
        case internal::Csv_number::nan:
          throw Input_error(where + "NaN in column '" + table.names[c] + "'");
        case internal::Csv_number::invalid:
          throw Input_error(where + "value '" + cell + "' in column '" + table.names[c] +
                            "' is not a number (or is out of the double range)");
      }
      values.push_back(value);
    }
    ++count;
  }
  if (count < n)
    throw Input_error(at(path, rows.back().line) + "the file ends after " + std::to_string(count) + " of " +
                      std::to_string(n) + " rows (next expected row: '" + table.names[count] +
                      "'); the matrix must be square");
  const Eigen::Index size = static_cast<Eigen::Index>(n);
  table.values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), size, size);
  return table;
}

void write_dissimilarity_csv(const std::string& path, const Dissimilarity_table& table) {
  const std::size_t n = table.names.size();
  if (n == 0) throw Input_error(path + ": no shapes to write");
  if (table.values.rows() != table.values.cols() || static_cast<std::size_t>(table.values.rows()) != n)
    throw Input_error(path + ": " + std::to_string(n) + " names but a " + std::to_string(table.values.rows()) +
                      " x " + std::to_string(table.values.cols()) + " matrix");
  std::unordered_map<std::string, std::size_t> seen;
  for (std::size_t c = 0; c < n; ++c) {
    if (table.names[c].empty()) throw Input_error(path + ": shape " + std::to_string(c) + " has an empty name");
    if (!seen.emplace(table.names[c], c).second)
      throw Input_error(path + ": shape name '" + table.names[c] + "' appears twice");
  }
  for (Eigen::Index j = 0; j < table.values.cols(); ++j)
    for (Eigen::Index i = 0; i < table.values.rows(); ++i)
      if (std::isnan(table.values(i, j)))
        throw Input_error(path + ": NaN dissimilarity between '" + table.names[static_cast<std::size_t>(i)] +
                          "' and '" + table.names[static_cast<std::size_t>(j)] + "'");
  std::vector<std::string> fields;
  fields.reserve(n);
  for (const std::string& name : table.names) fields.push_back(internal::csv_field(name));

  internal::write_file_atomically(path, [&](std::ostream& out) {
    for (const std::string& field : fields) out << ',' << field;
    out << '\n';
    for (std::size_t i = 0; i < n; ++i) {
      out << fields[i];
      for (std::size_t j = 0; j < n; ++j) {
        out << ',';
        internal::write_csv_double(out, table.values(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
      }
      out << '\n';
    }
  });
}

Classification read_classification_csv(const std::string& path) {
  const std::vector<internal::Csv_row> rows = internal::read_csv_file(path);
  if (rows.empty()) throw Input_error(path + ": empty file, expected a header line 'shape,class,...'");
  const internal::Csv_row& header = rows.front();
  if (header.fields.size() < 2)
    throw Input_error(at(path, header.line) + "the header needs a shape column and at least one class column");
  Classification result;
  result.path = path;
  result.column_names.assign(header.fields.begin() + 1, header.fields.end());
  for (std::size_t c = 0; c < header.fields.size(); ++c) {
    if (header.fields[c].empty())
      throw Input_error(at(path, header.line) + "empty column name in header cell " + std::to_string(c + 1));
    for (std::size_t previous = 0; previous < c; ++previous)
      if (header.fields[previous] == header.fields[c])
        throw Input_error(at(path, header.line) + "column name '" + header.fields[c] + "' appears twice");
  }
  const std::size_t columns = result.column_names.size();
  result.labels.assign(columns, {});
  std::unordered_map<std::string, std::size_t> line_of;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const internal::Csv_row& row = rows[r];
    const std::string where = at(path, row.line);
    if (row.fields.size() != columns + 1)
      throw Input_error(where + std::to_string(row.fields.size()) + " cells, expected " +
                        std::to_string(columns + 1) + " as in the header");
    const std::string& shape = row.fields.front();
    if (shape.empty()) throw Input_error(where + "empty shape name");
    const auto [it, inserted] = line_of.emplace(shape, row.line);
    if (!inserted)
      throw Input_error(where + "shape '" + shape + "' already classified on line " + std::to_string(it->second));
    for (std::size_t c = 0; c < columns; ++c) {
      if (row.fields[c + 1].empty())
        throw Input_error(where + "empty label in column '" + result.column_names[c] + "'");
      result.labels[c].push_back(row.fields[c + 1]);
    }
    result.shapes.push_back(shape);
  }
  return result;
}

std::size_t classification_column(const Classification& classification, const std::string& column) {
  const auto& names = classification.column_names;
  for (const std::string& wanted : {column, column + "_class"}) {
    const auto it = std::find(names.begin(), names.end(), wanted);
    if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  }
  std::string available;
  for (const std::string& name : names) available += (available.empty() ? "" : ", ") + name;
  throw Input_error(classification.path + ": no class column '" + column + "' (columns: " + available +
                    "; a short name 'x' selects 'x_class')");
}

std::vector<std::string> class_labels(const Classification& classification,
                                      const std::vector<std::string>& shapes, const std::string& column) {
  const std::vector<std::string>& column_labels = classification.labels.at(classification_column(classification, column));
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < classification.shapes.size(); ++i) index.emplace(classification.shapes[i], i);
  std::vector<std::string> labels;
  labels.reserve(shapes.size());
  std::vector<std::string> missing;
  for (const std::string& shape : shapes) {
    const auto it = index.find(shape);
    if (it == index.end()) {
      missing.push_back(shape);
      continue;
    }
    labels.push_back(column_labels[it->second]);
  }
  if (!missing.empty()) {
    constexpr std::size_t shown = 5;
    std::string list;
    for (std::size_t i = 0; i < std::min(shown, missing.size()); ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > shown) list += ", ...";
    throw Input_error(classification.path + ": " + std::to_string(missing.size()) + " of " +
                      std::to_string(shapes.size()) + " shapes are not classified: " + list);
  }
  return labels;
}

// ----------------------------------------------------------------------------------------------
// JSON

void write_retrieval_json(internal::Json_writer& json, const Retrieval_measures& measures) {
  json.begin_object();
  json.key("NN").value(measures.nn);
  json.key("FT").value(measures.first_tier);
  json.key("ST").value(measures.second_tier);
  json.key("E").value(measures.e_measure);
  json.key("DCG").value(measures.dcg);
  json.key("mAP").value(measures.mean_average_precision);
  json.key("P50").value(measures.p50);
  json.key("P100").value(measures.p100);
  json.key("pr_curve").begin_array();
  for (const auto& [recall, precision] : measures.precision_recall)
    json.begin_array().value(recall).value(precision).end_array();
  json.end_array();
  json.end_object();
}

std::string retrieval_json(const Retrieval_measures& measures) {
  std::ostringstream out;
  internal::Json_writer json(out);
  write_retrieval_json(json, measures);
  json.finish(false);
  return out.str();
}

}  // namespace isomatch
