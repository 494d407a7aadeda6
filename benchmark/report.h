// The benchmark's outputs: the paper's Tables 1 and 2 and Fig. 12 as Markdown, CSV and SVG plots,
// and results.json (schema of issue 5).
#ifndef ISOMATCH_BENCHMARK_REPORT_H
#define ISOMATCH_BENCHMARK_REPORT_H

#include <isomatch/retrieval_evaluation.h>

#include <map>
#include <string>
#include <vector>

namespace isomatch_benchmark {

/// One row of the tables: a method with its sampling and size, named as in the paper.
struct Row {
  std::string name;
  isomatch::Retrieval_measures fine, coarse;
  double match_seconds = 0;  ///< median seconds per match, one core
};

/// Median and max of one extraction stage over the meshes extracted in this run.
struct Stage_summary {
  std::string stage;
  double median = 0, max = 0;
};

struct Report {
  std::string dataset;
  std::size_t shapes = 0, extracted = 0;
  std::vector<Row> rows;
  std::vector<Stage_summary> stages;  ///< "total" (our extraction, reading included) first
  double total_seconds = 0;
  unsigned jobs = 1;
};

/// Tables 1 and 2 (the paper's layout, both classifications, rows ordered by standard P50 as in
/// the paper), Fig. 12 as a table, the other measures of the field, and the timings.
std::string markdown_report(const Report& report);

/// One line per (classification, row) with every measure, fractions in [0, 1].
std::string csv_report(const Report& report);

/// results.json: {"dataset", "classification": {"fine": {row: measures}, "coarse": ...},
/// "timings": {"extraction_seconds": {"median", "max"}, "match_seconds": {row: seconds}}}.
std::string json_report(const Report& report);

/// Precision-recall curves of the listed rows in one classification.
std::string precision_recall_svg(const Report& report, const std::vector<std::string>& rows, bool coarse);

/// Fig. 12: the measures of OurBGM (solid) and OurFV (dashed) against the number of reference
/// points, standard (coarse) classification.
std::string reference_points_svg(const Report& report);

}  // namespace isomatch_benchmark

#endif  // ISOMATCH_BENCHMARK_REPORT_H
