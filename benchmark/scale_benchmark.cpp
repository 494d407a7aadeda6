// isomatch_scale_benchmark: queries at scale (issue 15, §3). From a descriptor database of real
// shapes (TOSCA), it
//  1. measures recall@10 of the two-stage search against the exhaustive one among the real shapes
//     (each query against the others), for several prefilters and numbers of candidates K;
//  2. writes packed databases (packed_database.h) of N perturbed copies of the real shapes, for
//     each N of --sizes, memory-maps them and times the two-stage BGM search from one core,
//     with the memory it takes;
//  3. measures recall@10 of the two-stage search against exhaustive BGM on those databases;
//  4. times the peers of the two stages in the same run (benchmark/scale_peers.py: scipy's
//     cdist 'cityblock' over the same uint16 prefilter rows, linear_sum_assignment on one cost
//     matrix) and prints every speed as a ratio to its peer, with the sorted method's scan of as
//     many shapes (in memory) against the same cdist.
// Speeds are printed, never checked: they depend on the machine.
//
// With --check FILE it only opens and verifies a packed database (exit code 1 and a message
// naming the file if it is damaged).
//
// Perturbation (shape k of every packed database, whatever N, so that a smaller database is a
// prefix of a larger one): source s = k mod n_real, a generator seeded with (seed, k), an
// amplitude a = jitter * u with u uniform in (0, 1]; every PSSD entry x becomes
// min(1, x (1 + a e)), every area-scaled eigenvalue y becomes y (1 + a e), e uniform in [-1, 1] drawn
// anew for each entry; the Fiedler order of the source is kept, then floor(u F r) random
// transpositions of neighbouring positions are applied to it (the order of a perturbed shape is
// not that of its source: this is what the FV prefilter suffers from and BGM does not). Defaults:
// jitter 0.1, F = --swaps 0.25.
#include <isomatch/descriptor_database.h>
#include <isomatch/exceptions.h>
#include <isomatch/packed_database.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace isomatch;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string database, work = "/tmp/isomatch_scale", peer_script, python = "/usr/bin/python3", check;
  std::vector<std::size_t> sizes{10000, 100000, 1000000};
  std::vector<std::size_t> sweep{10, 20, 30, 50, 100, 200, 300, 500, 1000, 2000, 5000};
  std::vector<std::pair<std::size_t, std::size_t>> recall{{100000, 10}};  // (size, queries)
  std::size_t queries = 20, candidates = Search_options::default_candidates;
  double jitter = 0.1, swaps = 0.25;
  std::uint64_t seed = 1;
  unsigned ground_truth_jobs = 2;
  bool keep = false;
};

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<std::size_t> size_list(const std::string& text) {
  std::vector<std::size_t> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) values.push_back(std::stoul(item));
  return values;
}

/// The splitmix64 generator: one state word, so shape k's generator is seeded from (seed, k)
/// and the copies can be made in any order.
struct Generator {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

/// A perturbed copy (see the header comment).
struct Perturbed {
  std::string name;
  Descriptor_matrix pssd;
  Eigen::VectorXd feature, scaled_eigenvalues;
};

Perturbed perturbed_copy(const std::vector<Shape_descriptor>& real, std::size_t k, const Options& options) {
  const Shape_descriptor& source = real[k % real.size()];
  Generator generator{options.seed * 0x100000001b3u ^ (k * 0x9e3779b97f4a7c15u + 0x632be59bd9b4e019u)};
  const double u = 1.0 - generator.uniform();  // (0, 1]
  const double a = options.jitter * u;
  Perturbed copy;
  std::ostringstream name;
  name << source.name << "~" << std::setw(7) << std::setfill('0') << k;
  copy.name = name.str();
  copy.pssd = source.pssd;
  for (Eigen::Index i = 0; i < copy.pssd.size(); ++i)
    copy.pssd.data()[i] = std::min(1.0, copy.pssd.data()[i] * (1.0 + a * (2.0 * generator.uniform() - 1.0)));
  copy.scaled_eigenvalues = area_scaled_eigenvalues(source);
  for (Eigen::Index i = 0; i < copy.scaled_eigenvalues.size(); ++i)
    copy.scaled_eigenvalues(i) *= 1.0 + a * (2.0 * generator.uniform() - 1.0);
  std::vector<std::size_t> order = source.fiedler.order;
  const std::size_t r = order.size();
  const auto swaps = static_cast<std::size_t>(u * options.swaps * static_cast<double>(r));
  for (std::size_t s = 0; s < swaps && r > 1; ++s) {
    const std::size_t p = static_cast<std::size_t>(generator.next() % (r - 1));
    std::swap(order[p], order[p + 1]);
  }
  const auto d = copy.pssd.cols();
  copy.feature.resize(static_cast<Eigen::Index>(r) * d);
  for (std::size_t p = 0; p < r; ++p)
    copy.feature.segment(static_cast<Eigen::Index>(p) * d, d) = copy.pssd.row(static_cast<Eigen::Index>(order[p])).transpose();
  return copy;
}

std::string packed_path(const Options& options, std::size_t size) {
  return (fs::path(options.work) / ("perturbed_" + std::to_string(size) + ".isop")).string();
}

void write_packed(const std::vector<Shape_descriptor>& real, std::size_t size, const Options& options) {
  const std::string path = packed_path(options, size);
  const Clock::time_point start = Clock::now();
  Packed_database_writer writer(path, real.front().parameters, real.front().number_of_references(), size);
  for (std::size_t k = 0; k < size; ++k) {
    const Perturbed copy = perturbed_copy(real, k, options);
    writer.add(copy.name, copy.pssd, copy.feature, copy.scaled_eigenvalues);
  }
  writer.finish();
  std::cout << "wrote " << path << ": " << size << " shapes, " << std::fixed << std::setprecision(1)
            << static_cast<double>(fs::file_size(path)) / 1e9 << " GB in " << seconds_since(start) << " s\n"
            << std::defaultfloat;
}

/// A field of /proc/self/status in kB (VmRSS, VmHWM, RssAnon, RssFile), 0 if unknown.
double status_kb(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, field.size() + 1, field + ":") == 0) return std::atof(line.c_str() + field.size() + 1);
  return 0;
}

/// recall@10: the fraction of the exhaustive first 10 found among the two-stage first 10.
double recall_at_10(const std::vector<std::size_t>& truth, const std::vector<std::size_t>& found) {
  const std::size_t n = std::min<std::size_t>(10, truth.size());
  const std::set<std::size_t> expected(truth.begin(), truth.begin() + static_cast<std::ptrdiff_t>(n));
  std::size_t hits = 0;
  for (std::size_t m = 0; m < std::min(n, found.size()); ++m) hits += expected.count(found[m]);
  return n ? static_cast<double>(hits) / static_cast<double>(n) : 1.0;
}

/// The first 10 of the two-stage search that keeps the K smallest `prefilter` values and ranks
/// them by `exact` (ties by position), as rank_database() does.
std::vector<std::size_t> two_stage_top(const std::vector<double>& prefilter, const std::vector<double>& exact,
                                       std::size_t k) {
  std::vector<std::size_t> candidates = smallest_positions(prefilter, k);
  std::sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
    return exact[a] < exact[b] || (exact[a] == exact[b] && a < b);
  });
  if (candidates.size() > 10) candidates.resize(10);
  return candidates;
}

/// Recall@10 per K of each prefilter against the exhaustive ranking of each exact method, over
/// queries: recall[(prefilter, method)][K] = values summed over queries.
struct Recall_table {
  std::map<std::string, std::map<std::size_t, double>> sum;
  /// The 10th dissimilarity of the two-stage search over that of the exhaustive one (>= 1): how
  /// much farther the shapes returned in place of the missed ones are.
  std::map<std::string, std::map<std::size_t, double>> tenth_ratio;
  std::size_t queries = 0;

  void add(const std::map<std::string, std::vector<double>>& prefilters, const std::map<std::string, std::vector<double>>& exact,
           const std::vector<std::size_t>& sweep) {
    ++queries;
    for (const auto& [method, values] : exact) {
      const std::vector<std::size_t> truth = smallest_positions(values, 10);
      for (const auto& [prefilter, filter_values] : prefilters)
        for (std::size_t k : sweep)
          if (k <= values.size()) {
            const std::vector<std::size_t> found = two_stage_top(filter_values, values, k);
            sum[method + " <- " + prefilter][k] += recall_at_10(truth, found);
            const double exhaustive_tenth = values[truth.back()], two_stage_tenth = values[found.back()];
            tenth_ratio[method + " <- " + prefilter][k] +=
                exhaustive_tenth > 0 ? two_stage_tenth / exhaustive_tenth : 1.0;
          }
    }
  }

  void print(const std::string& title) const {
    print(sum, "recall@10 of the two-stage search against the exhaustive one: " + title);
    print(tenth_ratio, "mean ratio of the 10th dissimilarity, two-stage / exhaustive: " + title);
  }

  void print(const std::map<std::string, std::map<std::size_t, double>>& values, const std::string& title) const {
    std::cout << "\n### " << title << " (" << queries << " queries)\n\n| exact method <- prefilter |";
    std::set<std::size_t> ks;
    for (const auto& row : values)
      for (const auto& entry : row.second) ks.insert(entry.first);
    for (std::size_t k : ks) std::cout << " K=" << k << " |";
    std::cout << "\n|---|";
    for (std::size_t k = 0; k < ks.size(); ++k) std::cout << "---|";
    std::cout << "\n";
    for (const auto& [name, row] : values) {
      std::cout << "| " << name << " |";
      for (std::size_t k : ks) {
        const auto it = row.find(k);
        if (it == row.end()) std::cout << " |";
        else std::cout << " " << std::fixed << std::setprecision(3) << it->second / static_cast<double>(queries) << " |";
      }
      std::cout << std::defaultfloat << "\n";
    }
  }
};

/// The prefilter values of a query against the shapes `others` of `real` (other = the index into
/// real): FV (the uint16 scan), the Weyl spectrum's distance and FV x Weyl spectrum (the
/// combined formula on the FV value, the library's prefilter of bgm and combined).
std::map<std::string, std::vector<double>> prefilters_of(const Shape_descriptor& query, const std::vector<double>& fv,
                                                         const std::vector<double>& spectrum) {
  std::vector<double> both(fv.size());
  const std::size_t r = query.number_of_references();
  for (std::size_t k = 0; k < fv.size(); ++k) both[k] = combined_dissimilarity(fv[k], r, spectrum[k]);
  return {{"FV", fv}, {"Weyl spectrum", spectrum}, {"FV x Weyl spectrum", both}};
}

/// Part 1: the real shapes, each query against the others.
void real_shape_recall(const std::vector<Shape_descriptor>& real, const Options& options) {
  const std::size_t n = real.size();
  const Eigen::MatrixXd bgm = dissimilarity_matrix(real, Matching_method::bipartite, options.ground_truth_jobs);
  Fiedler_database features(static_cast<std::size_t>(real.front().fiedler.feature.size()), real.front().fiedler.block_size);
  for (const Shape_descriptor& d : real) features.push_back(d.fiedler);
  Recall_table table;
  std::vector<std::size_t> sweep;
  for (std::size_t k : options.sweep)
    if (k < n - 1) sweep.push_back(k);
  sweep.push_back(n - 1);
  for (std::size_t q = 0; q < n; ++q) {
    std::vector<double> scan(n);
    fiedler_scan(real[q].fiedler, features, scan.data());
    std::vector<double> fv, spectrum, exact_bgm, exact_combined;
    const Eigen::VectorXd query_spectrum = weyl_spectrum(real[q]);
    for (std::size_t k = 0; k < n; ++k) {
      if (k == q) continue;
      const auto qq = static_cast<Eigen::Index>(q), kk = static_cast<Eigen::Index>(k);
      fv.push_back(scan[k]);
      spectrum.push_back(weyl_spectrum_distance(weyl_spectrum(real[k]), query_spectrum));
      exact_bgm.push_back(bgm(qq, kk));
      exact_combined.push_back(combined_dissimilarity(bgm(qq, kk), real[q].number_of_references(), spectrum.back()));
    }
    table.add(prefilters_of(real[q], fv, spectrum), {{"bgm", exact_bgm}, {"combined", exact_combined}}, sweep);
  }
  table.print("the " + std::to_string(n) + " real shapes, each query against the " + std::to_string(n - 1) + " others");
}

/// The queries: `count` real shapes evenly spread over the database (all if count >= n).
std::vector<std::size_t> query_positions(std::size_t n, std::size_t count) {
  std::vector<std::size_t> positions;
  count = std::min(count, n);
  for (std::size_t m = 0; m < count; ++m) positions.push_back(m * n / count);
  return positions;
}

struct Peer_times {
  double cdist_per_row = 0, linear_sum_assignment = 0;
  bool ok = false;
};

/// Runs benchmark/scale_peers.py on a packed file and reads its two lines.
Peer_times run_peers(const std::string& packed, const Options& options) {
  Peer_times times;
  if (options.peer_script.empty()) return times;
  const std::string command = options.python + " '" + options.peer_script + "' '" + packed + "'";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return times;
  char line[512];
  while (std::fgets(line, sizeof line, pipe)) {
    std::string text(line);
    std::cout << "peer: " << text;
    std::istringstream in(text);
    std::string key;
    double value = 0;
    in >> key >> value;
    if (key == "cdist_cityblock_seconds_per_row") times.cdist_per_row = value;
    if (key == "linear_sum_assignment_seconds") times.linear_sum_assignment = value;
  }
  times.ok = ::pclose(pipe) == 0 && times.cdist_per_row > 0 && times.linear_sum_assignment > 0;
  return times;
}

/// Part 2: the packed databases of every size, queried from one core; per size the median scan
/// time per shape and BGM time per pair (for the peers' ratios).
struct Query_costs {
  std::map<std::size_t, double> scan_per_shape, bgm_per_pair;
};

Query_costs timed_queries(const std::vector<Shape_descriptor>& real, const std::set<std::size_t>& sizes,
                          const Options& options) {
  const std::vector<std::size_t> queries = query_positions(real.size(), options.queries);
  std::cout << "\n### two-stage BGM search, K = " << options.candidates << ", one core (" << queries.size()
            << " real shapes as queries, median per query)\n\n"
            << "| shapes | file GB | verify s | query s | prefilter s | exact stage s | us per scanned shape | "
               "us per BGM | RSS GB | file-backed RSS GB | anonymous RSS MB |\n"
            << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  Query_costs costs;
  for (std::size_t size : sizes) {
    write_packed(real, size, options);
    const Packed_database packed = Packed_database::open(packed_path(options, size));
    const Clock::time_point verify_start = Clock::now();
    packed.verify();  // also brings the file into the page cache, as a served database would be
    const double verify_seconds = seconds_since(verify_start);
    Search_options search;
    search.candidates = options.candidates;
    rank_packed_database(real[queries.front()], packed, Matching_method::bipartite, search);  // warm-up
    std::vector<double> total, prefilter, exact;
    for (std::size_t q : queries) {
      Search_timings timings;
      const Clock::time_point start = Clock::now();
      rank_packed_database(real[q], packed, Matching_method::bipartite, search, 1, &timings);
      total.push_back(seconds_since(start));
      prefilter.push_back(timings.prefilter);
      exact.push_back(timings.exact);
    }
    const std::size_t ranked = std::min(options.candidates, size);
    costs.scan_per_shape[size] = median(prefilter) / static_cast<double>(size);
    costs.bgm_per_pair[size] = median(exact) / static_cast<double>(ranked);
    std::cout << std::setprecision(3) << "| " << size << " | " << static_cast<double>(packed.mapped_bytes()) / 1e9
              << " | " << verify_seconds << " | " << median(total) << " | " << median(prefilter) << " | "
              << median(exact) << " | " << 1e6 * costs.scan_per_shape[size] << " | " << 1e6 * costs.bgm_per_pair[size]
              << " | " << status_kb("VmRSS") / 1e6 << " | " << status_kb("RssFile") / 1e6 << " | "
              << status_kb("RssAnon") / 1e3 << " |\n"
              << std::flush;
  }
  std::cout << "peak RSS of the process: " << status_kb("VmHWM") / 1e6
            << " GB (file-backed pages of the mapped files included; they belong to the page cache)\n";
  return costs;
}

/// Part 3: recall@10 of the prefilters against exhaustive BGM on a perturbed database of `size`
/// shapes, with and without the query's own copies; the library's two-stage search is checked to
/// keep what the table computes.
void perturbed_recall(const std::vector<Shape_descriptor>& real, std::size_t size, std::size_t count,
                      const Options& options) {
  const Packed_database packed = Packed_database::open(packed_path(options, size));
  const Fiedler_rows_view rows = packed.fiedler_rows();
  // Also without the query's own copies (source = the query): its nearest shapes are then
  // copies of other real shapes, as in part 1, but among `size` shapes.
  Recall_table table, others;
  const std::vector<std::size_t> recall_queries = query_positions(real.size(), count);
  const Clock::time_point start = Clock::now();
  for (std::size_t q : recall_queries) {
    Search_options exhaustive;
    exhaustive.exact = true;
    const std::vector<Ranked_shape> truth =
        rank_packed_database(real[q], packed, Matching_method::bipartite, exhaustive, options.ground_truth_jobs);
    std::vector<double> bgm(size), fv(size), spectrum(size), combined(size);
    for (const Ranked_shape& shape : truth) bgm[shape.index] = shape.dissimilarity;
    fiedler_scan(real[q].fiedler, rows, fv.data());
    const Eigen::VectorXd query_spectrum = weyl_spectrum(real[q]);
    for (std::size_t k = 0; k < size; ++k) {
      spectrum[k] = weyl_spectrum_distance(packed.weyl_spectrum(k), query_spectrum);
      combined[k] = combined_dissimilarity(bgm[k], real[q].number_of_references(), spectrum[k]);
    }
    const auto prefilters = prefilters_of(real[q], fv, spectrum);
    table.add(prefilters, {{"bgm", bgm}, {"combined", combined}}, options.sweep);
    Search_options search;
    search.candidates = options.candidates;
    const std::vector<Ranked_shape> fast = rank_packed_database(real[q], packed, Matching_method::bipartite, search);
    std::vector<std::size_t> found;
    for (std::size_t m = 0; m < std::min<std::size_t>(10, fast.size()); ++m) found.push_back(fast[m].index);
    if (found != two_stage_top(prefilters.at("FV x Weyl spectrum"), bgm, options.candidates))
      throw Error("the library's two-stage search and the benchmark's disagree on " + real[q].name);
    for (std::size_t k = q; k < size; k += real.size())
      fv[k] = spectrum[k] = bgm[k] = combined[k] = std::numeric_limits<double>::infinity();
    others.add(prefilters_of(real[q], fv, spectrum), {{"bgm", bgm}, {"combined", combined}}, options.sweep);
  }
  table.print(std::to_string(size) + " perturbed shapes, the real shapes as queries (ground truth: exhaustive BGM, " +
              std::to_string(options.ground_truth_jobs) + " threads, " + std::to_string(seconds_since(start)) + " s)");
  others.print(std::to_string(size) + " perturbed shapes without the query's own copies (the same queries)");
}

/// The sorted method's scan of `size` shapes from one core (the real shapes' stored sorted
/// features repeated, uint16 in memory, the Sorted_feature_database's default): median seconds per
/// shape over the queries. A packed file holds no sorted features; the rows have the FV rows' length.
double sorted_scan_per_shape(const std::vector<Shape_descriptor>& real, std::size_t size, const Options& options) {
  Sorted_feature_database database(static_cast<std::size_t>(real.front().sorted_feature.size()));
  database.reserve(size);
  for (std::size_t k = 0; k < size; ++k) database.push_back(real[k % real.size()].sorted_feature);
  std::vector<double> distances(size), times;
  for (std::size_t q : query_positions(real.size(), options.queries)) {
    const auto start = Clock::now();
    sorted_pssd_scan(real[q].sorted_feature, database, distances.data(), 1);
    times.push_back(seconds_since(start) / static_cast<double>(size));
  }
  return median(times);
}

/// Part 4: the scans and BGM against scipy's cdist and linear_sum_assignment on the smallest database.
void print_peers(const std::vector<Shape_descriptor>& real, std::size_t smallest, const Query_costs& costs,
                 const Options& options) {
  const Peer_times peers = run_peers(packed_path(options, smallest), options);
  if (!peers.ok) return;
  const double scan = costs.scan_per_shape.at(smallest), bgm = costs.bgm_per_pair.at(smallest);
  const bool have_sorted = std::all_of(real.begin(), real.end(), [&real](const Shape_descriptor& d) {
    return d.has_sorted_feature() && d.sorted_feature.size() == real.front().sorted_feature.size();
  });
  std::cout << "\n### against the peers (same run)\n\n"
            << "FV prefilter scan, " << smallest << " shapes: isomatch " << 1e6 * scan
            << " us per shape, scipy cdist cityblock " << 1e6 * peers.cdist_per_row << " us per row: ratio "
            << scan / peers.cdist_per_row << "\n";
  if (have_sorted) {
    const double sorted = sorted_scan_per_shape(real, smallest, options);
    std::cout << "sorted scan (in memory), " << smallest << " shapes: isomatch " << 1e6 * sorted
              << " us per shape, against the same cdist: ratio " << sorted / peers.cdist_per_row << "\n";
  } else {
    std::cout << "sorted scan: not timed (descriptors of .isod version 3 or older have no sorted feature)\n";
  }
  std::cout << "BGM, one pair: isomatch " << 1e6 * bgm << " us (exact stage / K), scipy "
            << "linear_sum_assignment " << 1e6 * peers.linear_sum_assignment << " us on the cost matrix alone: ratio "
            << bgm / peers.linear_sum_assignment << "\n";
}

int run(const Options& options) {
  if (!options.check.empty()) {
    const Packed_database packed = Packed_database::open(options.check);
    packed.verify();
    std::cout << options.check << ": " << packed.size() << " shapes of " << packed.references()
              << " reference points, verified\n";
    return 0;
  }
  const std::vector<Shape_descriptor> real = Descriptor_database::open(options.database).load_all();
  if (real.size() < 12) throw Input_error(options.database + ": the scale benchmark needs at least 12 shapes");
  for (const Shape_descriptor& d : real)
    if (d.number_of_references() != real.front().number_of_references())
      throw Input_error(options.database + ": '" + d.name + "' has another number of reference points than '" +
                        real.front().name + "' (a packed database holds one r)");
  fs::create_directories(options.work);
  std::cout << "# isomatch_scale_benchmark: " << real.size() << " real shapes from " << options.database
            << ", r = " << real.front().number_of_references() << ", jitter " << options.jitter << ", swaps "
            << options.swaps << ", seed "
            << options.seed << ", K = " << options.candidates << "\n";

  real_shape_recall(real, options);  // 1. recall among the real shapes
  std::set<std::size_t> sizes(options.sizes.begin(), options.sizes.end());
  for (const auto& entry : options.recall) sizes.insert(entry.first);
  const Query_costs costs = timed_queries(real, sizes, options);
  for (const auto& [size, count] : options.recall) perturbed_recall(real, size, count, options);
  print_peers(real, *sizes.begin(), costs, options);
  if (!options.keep)
    for (std::size_t size : sizes) fs::remove(packed_path(options, size));
  return 0;
}

const char* usage =
    "usage: isomatch_scale_benchmark DB_DIR [--work DIR] [--sizes N,N,...] [--queries Q] [--candidates K]\n"
    "         [--sweep K,K,...] [--recall N:Q,...] [--jitter A] [--swaps F] [--seed S] [--ground-truth-jobs J]\n"
    "         [--peers benchmark/scale_peers.py] [--python /usr/bin/python3] [--keep]\n"
    "       isomatch_scale_benchmark --check FILE.isop\n";

}  // namespace

int main(int argc, char** argv) {
  try {
    Options options;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Parameter_error(arg + " expects a value");
        return argv[++i];
      };
      if (arg == "--work") options.work = value();
      else if (arg == "--sizes") options.sizes = size_list(value());
      else if (arg == "--sweep") options.sweep = size_list(value());
      else if (arg == "--queries") options.queries = std::stoul(value());
      else if (arg == "--candidates") options.candidates = std::stoul(value());
      else if (arg == "--jitter") options.jitter = std::stod(value());
      else if (arg == "--swaps") options.swaps = std::stod(value());
      else if (arg == "--seed") options.seed = std::stoull(value());
      else if (arg == "--ground-truth-jobs") options.ground_truth_jobs = static_cast<unsigned>(std::stoul(value()));
      else if (arg == "--peers") options.peer_script = value();
      else if (arg == "--python") options.python = value();
      else if (arg == "--check") options.check = value();
      else if (arg == "--keep") options.keep = true;
      else if (arg == "--recall") {
        options.recall.clear();
        std::stringstream in(value());
        std::string item;
        while (std::getline(in, item, ',')) {
          const std::size_t colon = item.find(':');
          if (colon == std::string::npos) throw Parameter_error("--recall expects SIZE:QUERIES items, got '" + item + "'");
          options.recall.emplace_back(std::stoul(item.substr(0, colon)), std::stoul(item.substr(colon + 1)));
        }
      } else if (arg == "--help" || arg == "-h") {
        std::cout << usage;
        return 0;
      } else if (!arg.empty() && arg[0] == '-') {
        std::cerr << "isomatch_scale_benchmark: unknown option " << arg << "\n" << usage;
        return 2;
      } else {
        positional.push_back(arg);
      }
    }
    if (options.check.empty() && positional.size() != 1) {
      std::cerr << usage;
      return 2;
    }
    if (!positional.empty()) options.database = positional.front();
    if (options.candidates == 0 || options.queries == 0) throw Parameter_error("--candidates and --queries must be >= 1");
    return run(options);
  } catch (const Input_error& e) {
    std::cerr << "isomatch_scale_benchmark: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "isomatch_scale_benchmark: " << e.what() << "\n";
    return 2;
  }
}
