#include "report.h"

#include <isomatch/internal/json_writer.h>

#include <algorithm>
#include <iomanip>
#include <sstream>

using isomatch::Retrieval_measures;

namespace isomatch_benchmark {

namespace {

std::string percent(double x) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100 * x;
  return s.str();
}

const Row* find_row(const Report& report, const std::string& name) {
  for (const Row& row : report.rows)
    if (row.name == name) return &row;
  return nullptr;
}

// The paper's values (standard P50 P100 BEP RP NN, then finest the same) by our row name; its
// Tables 1 and 2 share rows, which have the same values in both.
struct Paper_values {
  const char* name;
  double values[10];
};

constexpr Paper_values paper_values[] = {
    {"OurBGM 100", {99.0, 92.1, 91.9, 87.2, 100, 99.4, 95.8, 95.2, 93.3, 100}},
    {"Reuter06", {98.2, 90.7, 89.1, 87.8, 98.9, 98.7, 95.7, 95.2, 94.0, 98.9}},
    {"OurFV 100", {98.1, 89.0, 90.0, 81.9, 98.9, 98.7, 93.9, 96.2, 88.1, 98.9}},
    {"RuSa08 256 FPS", {97.2, 91.5, 94.0, 85.5, 96.7, 97.5, 94.3, 95.6, 90.0, 96.7}},
    {"RuSa08 100 OURS", {95.7, 91.2, 95.0, 85.8, 96.7, 97.2, 93.8, 95.6, 89.8, 96.7}},
    {"RuSa08 100 FPS", {93.7, 87.4, 92.1, 77.1, 92.2, 94.1, 90.2, 94.3, 81.2, 92.2}},
    {"RuSa08 100 UNIF", {77.2, 65.1, 69.2, 53.5, 75.6, 78.8, 66.8, 68.9, 55.5, 75.6}},
    {"Osada02 G2 OURS", {91.4, 82.3, 83.1, 73.4, 92.2, 92.2, 86.4, 89.0, 78.5, 92.2}},
    {"Osada02 G2 FPS", {91.2, 83.7, 84.3, 74.9, 91.1, 91.9, 87.4, 89.8, 79.7, 91.1}},
    {"Osada02 G2 UNIF", {84.6, 75.9, 80.5, 65.7, 83.3, 85.6, 79.4, 85.0, 69.3, 83.3}},
    {"Hamza03 OURS", {91.4, 81.3, 81.3, 70.7, 92.2, 92.0, 85.8, 86.9, 76.6, 92.2}},
    {"Hamza03 FPS", {90.7, 82.5, 83.3, 74.3, 88.9, 91.2, 87.1, 88.6, 80.5, 88.9}},
    {"Hamza03 UNIF", {90.4, 79.4, 81.8, 67.8, 88.9, 90.9, 83.9, 87.1, 74.0, 88.9}},
    {"Memoli05", {56.5, 50.3, 63.8, 34.2, 47.8, 57.3, 52.7, 64.5, 36.7, 47.8}},
};

// A row of one of the paper's tables: our row name and the label the table prints (Table 1
// names the FPS variants of RuSa08 without the suffix).
struct Paper_row {
  const char* name;
  const char* label;
};

constexpr Paper_row table_1[] = {{"OurBGM 100", "OurBGM 100"},         {"Reuter06", "Reuter06"},
                                 {"OurFV 100", "OurFV 100"},           {"RuSa08 256 FPS", "RuSa08 256"},
                                 {"RuSa08 100 FPS", "RuSa08 100"},     {"Osada02 G2 FPS", "Osada02 G2 FPS"},
                                 {"Hamza03 FPS", "Hamza03 FPS"},       {"Memoli05", "Memoli05"}};

constexpr Paper_row table_2[] = {
    {"OurBGM 100", "OurBGM 100"},           {"OurFV 100", "OurFV 100"},
    {"RuSa08 256 FPS", "RuSa08 256 FPS"},   {"RuSa08 100 OURS", "RuSa08 100 OURS"},
    {"RuSa08 100 FPS", "RuSa08 100 FPS"},   {"RuSa08 100 UNIF", "RuSa08 100 UNIF"},
    {"Osada02 G2 OURS", "Osada02 G2 OURS"}, {"Osada02 G2 FPS", "Osada02 G2 FPS"},
    {"Osada02 G2 UNIF", "Osada02 G2 UNIF"}, {"Hamza03 OURS", "Hamza03 OURS"},
    {"Hamza03 FPS", "Hamza03 FPS"},         {"Hamza03 UNIF", "Hamza03 UNIF"}};

const double* paper_values_of(const std::string& name) {
  for (const Paper_values& p : paper_values)
    if (name == p.name) return p.values;
  return nullptr;
}

void five_measures(std::ostringstream& md, const Retrieval_measures& m) {
  md << " | " << percent(m.p50) << " | " << percent(m.p100) << " | " << percent(m.second_tier) << " | "
     << percent(m.first_tier) << " | " << percent(m.nn);
}

// One of the paper's tables with the rows this run computed, ordered by standard P50 (the
// paper's order), each followed by the paper's own values on its (different) database.
template <std::size_t N>
void paper_table(std::ostringstream& md, const Report& report, const std::string& title, const Paper_row (&rows)[N]) {
  std::vector<std::pair<const Paper_row*, const Row*>> present;
  for (const Paper_row& p : rows)
    if (const Row* row = find_row(report, p.name)) present.emplace_back(&p, row);
  if (present.empty()) return;
  std::stable_sort(present.begin(), present.end(),
                   [](const auto& a, const auto& b) { return a.second->coarse.p50 > b.second->coarse.p50; });
  md << "### " << title << "\n\n"
     << "| Matching method | standard P50 | P100 | BEP | RP | NN | finest P50 | P100 | BEP | RP | NN |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [paper, row] : present) {
    md << "| " << paper->label;
    five_measures(md, row->coarse);
    five_measures(md, row->fine);
    md << " |\n| *paper*";
    const double* values = paper_values_of(paper->name);
    for (int k = 0; k < 10; ++k) md << " | *" << std::fixed << std::setprecision(1) << values[k] << "*";
    md << " |\n";
  }
  md << "\n";
}

const char* svg_colours[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                             "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#000000", "#aec7e8"};

// A square plot area with axes 0..1 on both sides and a legend on the right.
void svg_frame(std::ostringstream& s, const std::string& title, const std::string& x_label, double x_min, double x_max,
               const std::vector<double>& x_ticks) {
  const int left = 60, top = 40, size = 320;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='640' height='420' font-family='sans-serif' font-size='12'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n<text x='" << left << "' y='24' font-size='14'>" << title
    << "</text>\n<rect x='" << left << "' y='" << top << "' width='" << size << "' height='" << size
    << "' fill='none' stroke='black'/>\n";
  for (double t : x_ticks)
    s << "<text x='" << left + (t - x_min) / (x_max - x_min) * size - 8 << "' y='" << top + size + 16 << "'>" << t
      << "</text>";
  for (int t = 0; t <= 10; t += 2)
    s << "<text x='" << left - 30 << "' y='" << top + (1 - t / 10.0) * size + 4 << "'>" << t / 10.0 << "</text>";
  s << "\n<text x='" << left + size / 2 - 20 << "' y='" << top + size + 34 << "'>" << x_label << "</text>\n";
}

/// A table of the paper's five measures in both classifications for `rows` (none if empty).
void five_measure_table(std::ostringstream& md, const std::string& title, const std::vector<const Row*>& rows) {
  if (rows.empty()) return;
  md << "### " << title << "\n\n"
     << "| Matching method | standard P50 | P100 | BEP | RP | NN | finest P50 | P100 | BEP | RP | NN |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row* row : rows) {
    md << "| " << row->name;
    five_measures(md, row->coarse);
    five_measures(md, row->fine);
    md << " |\n";
  }
  md << "\n";
}

/// Extraction per stage, time per match and the run's total.
void timings_section(std::ostringstream& md, const Report& report) {
  md << "\n## Timings\n\n";
  if (report.extracted > 0) {
    md << "Extraction per mesh, one core per mesh, " << report.extracted << " of " << report.shapes
       << " meshes extracted in this run (the others came from the cache):\n\n| stage | median s | max s |\n|---|---|---|\n";
    for (const Stage_summary& s : report.stages)
      md << "| " << s.stage << " | " << std::setprecision(3) << std::defaultfloat << s.median << " | " << s.max << " |\n";
  } else {
    md << "All descriptors came from the cache (no extraction timings in this run).\n";
  }
  md << "\n| Matching method | µs per match (median, one core) |\n|---|---|\n";
  for (const Row& row : report.rows)
    md << "| " << row.name << " | " << std::setprecision(3) << std::defaultfloat << row.match_seconds * 1e6 << " |\n";
  md << "\nTotal benchmark time " << std::setprecision(4) << report.total_seconds << " s with " << report.jobs
     << " jobs.\n";
}

}  // namespace

std::string markdown_report(const Report& report) {
  std::ostringstream md;
  md << "## Retrieval effectiveness on " << report.dataset << " (" << report.shapes << " shapes)\n\n"
     << "Values in percent; standard = the coarse classification, finest = the fine one. P50/P100: average "
        "precision over 50%/100% recall, BEP = second tier, RP = first tier (R-precision), NN = nearest "
        "neighbour, as named in the paper. Rows ordered by standard P50; the italic row under each is the "
        "paper's value on its own 90-shape database, for reference only.\n\n";
  paper_table(md, report, "Table 1: matching methods", table_1);
  paper_table(md, report, "Table 2: samplings (OURS, FPS, UNIF) for the geodesic baselines", table_2);

  std::vector<const Row*> curve;
  for (const char* family : {"OurBGM", "OurFV"})
    for (const char* r : {"20", "50", "100"})
      if (const Row* row = find_row(report, std::string(family) + " " + r)) curve.push_back(row);
  five_measure_table(md, "Fig. 12: effectiveness against the number of reference points r", curve);

  // Rows of methods beyond the paper (in none of its tables), same columns.
  std::vector<const Row*> beyond;
  for (const Row& row : report.rows) {
    bool in_paper = std::find(curve.begin(), curve.end(), &row) != curve.end();
    for (const Paper_row& p : table_1) in_paper = in_paper || row.name == p.name;
    for (const Paper_row& p : table_2) in_paper = in_paper || row.name == p.name;
    if (!in_paper) beyond.push_back(&row);
  }
  five_measure_table(md, "Beyond the paper", beyond);

  md << "### Other measures\n\n| Matching method | classification | NN | FT | ST | E | DCG | mAP |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const char* c : {"coarse", "fine"})
    for (const Row& row : report.rows) {
      const Retrieval_measures& m = std::string(c) == "coarse" ? row.coarse : row.fine;
      md << "| " << row.name << " | " << c << " | " << percent(m.nn) << " | " << percent(m.first_tier) << " | "
         << percent(m.second_tier) << " | " << percent(m.e_measure) << " | " << percent(m.dcg) << " | "
         << percent(m.mean_average_precision) << " |\n";
    }

  timings_section(md, report);
  return md.str();
}

std::string csv_report(const Report& report) {
  std::ostringstream csv;
  csv << std::setprecision(17) << "classification,method,NN,FT,ST,E,DCG,mAP,P50,P100,match_seconds\n";
  for (const char* c : {"coarse", "fine"})
    for (const Row& row : report.rows) {
      const Retrieval_measures& m = std::string(c) == "coarse" ? row.coarse : row.fine;
      csv << c << "," << row.name << "," << m.nn << "," << m.first_tier << "," << m.second_tier << "," << m.e_measure
          << "," << m.dcg << "," << m.mean_average_precision << "," << m.p50 << "," << m.p100 << ","
          << row.match_seconds << "\n";
    }
  return csv.str();
}

std::string json_report(const Report& report) {
  std::ostringstream text;
  isomatch::internal::Json_writer json(text, 2);
  json.begin_object().key("dataset").value(report.dataset).key("classification").begin_object();
  for (const char* c : {"fine", "coarse"}) {
    json.key(c).begin_object();
    for (const Row& row : report.rows) {
      json.key(row.name);
      isomatch::write_retrieval_json(json, std::string(c) == "fine" ? row.fine : row.coarse);
    }
    json.end_object();
  }
  const Stage_summary total = report.stages.empty() ? Stage_summary{} : report.stages.front();
  json.end_object().key("timings").begin_object().key("extraction_seconds").begin_object()
      .key("median").value(total.median).key("max").value(total.max).end_object()
      .key("match_seconds").begin_object();
  for (const Row& row : report.rows) json.key(row.name).value(row.match_seconds);
  json.end_object().end_object().end_object();
  json.finish();
  return text.str();
}

std::string precision_recall_svg(const Report& report, const std::vector<std::string>& names, bool coarse) {
  std::ostringstream s;
  svg_frame(s, std::string("Precision-recall, ") + (coarse ? "standard (coarse)" : "finest (fine)") +
                   " classification, " + report.dataset,
            "recall", 0, 1, {0, 0.2, 0.4, 0.6, 0.8, 1});
  s << "<text x='14' y='200' transform='rotate(-90 14 200)'>precision</text>\n";
  std::size_t k = 0;
  for (const std::string& name : names) {
    const Row* row = find_row(report, name);
    if (!row) continue;
    const char* colour = svg_colours[k % 12];
    s << "<polyline fill='none' stroke-width='2' stroke='" << colour << "' points='";
    for (const auto& [recall, precision] : (coarse ? row->coarse : row->fine).precision_recall)
      s << 60 + recall * 320 << "," << 40 + (1 - precision) * 320 << " ";
    s << "'/>\n<text x='392' y='" << 54 + 18 * k << "' fill='" << colour << "'>" << name << "</text>\n";
    ++k;
  }
  s << "</svg>\n";
  return s.str();
}

std::string reference_points_svg(const Report& report) {
  std::ostringstream s;
  svg_frame(s, "Fig. 12: effectiveness against r, standard classification, " + report.dataset,
            "reference points r", 0, 100, {0, 20, 50, 100});
  s << "<text x='14' y='200' transform='rotate(-90 14 200)'>measure</text>\n";
  struct Measure {
    const char* name;
    double Retrieval_measures::*field;
  };
  const Measure measures[] = {{"P50", &Retrieval_measures::p50}, {"P100", &Retrieval_measures::p100},
                              {"BEP", &Retrieval_measures::second_tier}, {"RP", &Retrieval_measures::first_tier},
                              {"NN", &Retrieval_measures::nn}};
  std::size_t legend = 0;
  for (const char* family : {"OurBGM", "OurFV"})
    for (std::size_t q = 0; q < 5; ++q) {
      std::ostringstream points;
      int count = 0;
      for (int r : {20, 50, 100})
        if (const Row* row = find_row(report, std::string(family) + " " + std::to_string(r))) {
          points << 60 + r / 100.0 * 320 << "," << 40 + (1 - row->coarse.*measures[q].field) * 320 << " ";
          ++count;
        }
      if (count == 0) continue;
      const bool dashed = std::string(family) == "OurFV";
      s << "<polyline fill='none' stroke-width='2' stroke='" << svg_colours[q] << "'"
        << (dashed ? " stroke-dasharray='6,4'" : "") << " points='" << points.str() << "'/>\n"
        << "<text x='392' y='" << 54 + 18 * legend++ << "' fill='" << svg_colours[q] << "'>" << family << " "
        << measures[q].name << (dashed ? " (dashed)" : "") << "</text>\n";
    }
  s << "</svg>\n";
  return s.str();
}

}  // namespace isomatch_benchmark
