// isomatch_benchmark: the retrieval experiment of the paper's §5 (Tables 1 and 2, Fig. 12) on a
// data set, with our methods, the baselines and their timings.
//
// Without arguments it runs on the embedded default data: a synthetic database of articulated
// shapes in several poses that the project generates itself. With --dataset DIR --classes CSV it
// runs on real meshes (e.g. TOSCA's .off.xz), caching features in --cache DIR (default
// OUT/cache). It prints the tables as Markdown and with --out DIR writes results.json,
// tables.md, tables.csv, extraction_stages.csv, the dissimilarity matrices and SVG plots.
#include "report.h"
#include "shape_features.h"

#include <isomatch/baselines.h>
#include <isomatch/descriptor_database.h>
#include <isomatch/exceptions.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/parallel_for.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh_io.h>
#include <isomatch/retrieval_evaluation.h>
#include <isomatch/shape_generators.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace isomatch;
using namespace isomatch_benchmark;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string dataset, classes, out, cache;
  unsigned jobs = 0;
  int poses = 6;
  double noise = 0.0;
  std::set<std::string> families = method_families();
  bool check_determinism = false;
};

struct Shape {
  std::string name;
  std::string path;  // empty for synthetic shapes
  Mesh mesh;         // synthetic shapes only
};

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

[[noreturn]] void usage(const std::string& problem) {
  std::cerr << "isomatch_benchmark: " << problem
            << "\nusage: isomatch_benchmark [--dataset DIR --classes CSV] [--methods LIST] [--jobs N]\n"
               "                          [--out DIR] [--cache DIR] [--poses N] [--noise X]\n"
               "       isomatch_benchmark --check-determinism [--dataset DIR --classes CSV] [--jobs N]\n"
               "  LIST: comma-separated among OurBGM,OurFV,Combined,Diffusion,Biharmonic,Reuter06,RuSa08,Osada02,Hamza03,\n"
               "        Sun09,Aubry11,Memoli05\n"
               "  (default all; Diffusion and Biharmonic: ours over that distance, rows OurBGM/OurFV/Combined <distance>;\n"
               "  Sun09, Aubry11: the HKS and WKS histograms of 100 eigenpairs, rows Sun09 HKS, Aubry11 WKS;\n"
               "  Memoli05: Gromov-Wasserstein of 100 FPS samples, slow)\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    auto number = [&](const std::string& text) {
      try {
        std::size_t end = 0;
        const double x = std::stod(text, &end);
        if (end != text.size()) throw std::invalid_argument(text);
        return x;
      } catch (const std::exception&) {
        usage(a + " needs a number, got '" + text + "'");
      }
    };
    if (a == "--dataset") o.dataset = value();
    else if (a == "--classes") o.classes = value();
    else if (a == "--out") o.out = value();
    else if (a == "--cache") o.cache = value();
    else if (a == "--jobs") o.jobs = static_cast<unsigned>(std::max(0.0, number(value())));
    else if (a == "--poses") o.poses = static_cast<int>(number(value()));
    else if (a == "--noise") o.noise = number(value());
    else if (a == "--methods") {
      o.families.clear();
      std::stringstream list(value());
      for (std::string m; std::getline(list, m, ',');) {
        if (!method_families().count(m)) usage("unknown method " + m);
        o.families.insert(m);
      }
      if (o.families.empty()) usage("--methods needs at least one method");
    } else if (a == "--check-determinism") o.check_determinism = true;
    else if (a == "--help" || a == "-h") usage("help");
    else usage("unknown argument " + a);
  }
  if (o.dataset.empty() != o.classes.empty()) usage("--dataset and --classes go together");
  if (o.poses < 2) usage("--poses must be at least 2");
  if (o.jobs == 0) o.jobs = all_cores();
  return o;
}

/// Runs work(i) for i in [0, n) on `jobs` threads (internal::parallel_for) with a progress bar on stderr.
void parallel_for(std::size_t n, unsigned jobs, const std::string& what, const std::function<void(std::size_t)>& work) {
  std::atomic<std::size_t> done{0};
  std::mutex print;
  const bool terminal = ::isatty(2);
  internal::parallel_for(n, jobs, [&](std::size_t i) {
    work(i);
    const std::size_t d = ++done;
    std::lock_guard<std::mutex> lock(print);
    if (terminal) {
      const int width = 40, filled = static_cast<int>(width * d / n);
      std::cerr << "\r" << what << " [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] " << d
                << "/" << n << std::flush;
      if (d == n) std::cerr << "\n";
    } else if (d == n || d % std::max<std::size_t>(1, n / 10) == 0) {
      std::cerr << what << ": " << d << "/" << n << "\n";
    }
  });
}

using Pair_function = std::function<double(std::size_t, std::size_t)>;

/// The symmetric all-pairs matrix of a dissimilarity, rows in parallel.
Eigen::MatrixXd all_pairs(std::size_t n, unsigned jobs, const std::string& what, const Pair_function& delta) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  parallel_for(n, jobs, what, [&](std::size_t i) {
    for (std::size_t j = i + 1; j < n; ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = delta(i, j);
  });
  m.triangularView<Eigen::StrictlyLower>() = m.transpose();
  return m;
}

/// Median seconds per match on one core over all pairs i < j (an evenly spread 20,000 of them on
/// larger data sets), timed in batches of 100 because a fast comparison is shorter than the
/// clock's resolution: the median of the batches' means. The best of up to three passes over
/// all the pairs (no further pass once they took a second), so that a burst of another process
/// on the machine, which can slow a whole short pass, does not become the method's time.
double seconds_per_match(std::size_t n, const Pair_function& delta) {
  const std::size_t all = n * (n - 1) / 2, wanted = std::min<std::size_t>(all, 20000);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  pairs.reserve(wanted);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j, ++k)
      if (k * wanted / all != (k + 1) * wanted / all) pairs.emplace_back(i, j);
  volatile double sink = 0;
  double best = std::numeric_limits<double>::infinity();
  const Clock::time_point begin = Clock::now();
  for (int pass = 0; pass < 3 && (pass == 0 || seconds_since(begin) < 1.); ++pass) {
    std::vector<double> batches;
    for (std::size_t start = 0; start < pairs.size(); start += 100) {
      const std::size_t end = std::min(pairs.size(), start + 100);
      const Clock::time_point t = Clock::now();
      for (std::size_t p = start; p < end; ++p) sink = sink + delta(pairs[p].first, pairs[p].second);
      batches.push_back(seconds_since(t) / static_cast<double>(end - start));
    }
    best = std::min(best, median(batches));
  }
  return best;
}

/// The online use of a scanned method: each of the first 20 shapes scanned as a query against a
/// database of `database_size` shapes (the shapes' features repeated), so that the per-comparison
/// time is that of a memory-bound scan, not a cached one. `scan(i, out)` scans shape i.
double scan_seconds(std::size_t n, std::size_t database_size, const std::function<void(std::size_t, double*)>& scan) {
  std::vector<double> distances(database_size), times;
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 20); ++i) {
    const Clock::time_point t = Clock::now();
    scan(i, distances.data());
    times.push_back(seconds_since(t) / static_cast<double>(database_size));
  }
  return median(times);
}

constexpr std::size_t scanned_database_size = 10000;

/// FV's per-comparison time: fiedler_scan() of uint16 features (Fiedler_database's default).
double fiedler_scan_seconds(const std::vector<Fiedler_feature>& features) {
  Fiedler_database database(static_cast<std::size_t>(features[0].feature.size()), features[0].block_size);
  database.reserve(scanned_database_size);
  for (std::size_t k = 0; k < scanned_database_size; ++k) database.push_back(features[k % features.size()]);
  return scan_seconds(features.size(), scanned_database_size,
                      [&](std::size_t i, double* out) { fiedler_scan(features[i], database, out, 1); });
}

/// The sorted method's per-comparison time: sorted_pssd_scan() of uint16 features (the
/// Sorted_feature_database's default), as FV's.
double sorted_scan_seconds(const std::vector<Shape_descriptor>& descriptors) {
  Sorted_feature_database database(static_cast<std::size_t>(descriptors[0].sorted_feature.size()));
  database.reserve(scanned_database_size);
  for (std::size_t k = 0; k < scanned_database_size; ++k)
    database.push_back(descriptors[k % descriptors.size()].sorted_feature);
  return scan_seconds(descriptors.size(), scanned_database_size, [&](std::size_t i, double* out) {
    sorted_pssd_scan(descriptors[i].sorted_feature, database, out, 1);
  });
}

void write_text(const std::string& path, const std::string& text) {
  internal::write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

/// The shapes and their two classifications: the synthetic database or a data set on disk.
void load_shapes(const Options& options, std::vector<Shape>& shapes, std::vector<std::string>& fine,
                 std::vector<std::string>& coarse) {
  if (options.dataset.empty()) {
    Synthetic_database_options synthetic;
    synthetic.poses_per_class = options.poses;
    synthetic.noise = options.noise;
    std::cerr << "generating the synthetic database (" << options.poses << " poses per class)\n";
    for (Synthetic_shape& s : make_synthetic_database(synthetic)) {
      fine.push_back(s.class_name);
      // The coarse classification merges the two bipeds and the two quadrupeds, like TOSCA's
      // "man" class merges david and michael.
      coarse.push_back(s.class_name == "human" || s.class_name == "ape"   ? "biped"
                       : s.class_name == "dog" || s.class_name == "horse" ? "quadruped"
                                                                          : s.class_name);
      shapes.push_back({s.name, "", std::move(s.mesh)});
    }
    return;
  }
  const Classification classification = read_classification_csv(options.classes);
  for (const std::string& name : classification.shapes) {
    std::string path;
    for (const char* ext : {".off.xz", ".off", ".ply", ".obj", ".stl", ".off.gz", ".ply.xz", ".ply.gz"})
      if (fs::exists(fs::path(options.dataset) / (name + ext))) {
        path = (fs::path(options.dataset) / (name + ext)).string();
        break;
      }
    if (path.empty()) throw Input_error(options.dataset + ": no mesh file for shape " + name);
    shapes.push_back({name, path, Mesh()});
  }
  fine = class_labels(classification, classification.shapes, "fine");
  coarse = class_labels(classification, classification.shapes, "coarse");
}

/// Every row of the tables this run computes, as (name, all-pairs matrix, seconds per match).
struct Method_matrix {
  std::string name;
  Eigen::MatrixXd matrix;
  double match_seconds = 0;
};

/// Appends the row `name`: the all-pairs matrix of `delta` and its time per match.
void add_row(std::vector<Method_matrix>& out, std::size_t n, unsigned jobs, const std::string& name,
             const Pair_function& delta) {
  out.push_back({name, all_pairs(n, jobs, name, delta), seconds_per_match(n, delta)});
}

void spectral_rows(const Options& options, const std::vector<Shape_features>& f, std::vector<Method_matrix>& out);

/// The rows of our methods: the paper's OurBGM and OurFV at r = 20, 50 and all, the sorted and
/// combined methods, and the same over each spectral distance asked for.
void our_rows(const Options& options, const std::vector<Shape_features>& f, std::vector<Method_matrix>& out) {
  const std::size_t n = f.size();
  auto add = [&](const std::string& name, const Pair_function& delta) { add_row(out, n, options.jobs, name, delta); };
  std::vector<Shape_descriptor> descriptors;
  for (const Shape_features& s : f) descriptors.push_back(s.descriptor);
  const std::size_t r = descriptors[0].number_of_references();

  if (options.families.count("OurBGM")) {
    // Fig. 12: the first r' reference points of a descriptor are those of a descriptor made with
    // r' (they are the first r' samples of the same Q, and each PSSD depends on all of Q).
    for (std::size_t rr : {std::size_t(20), std::size_t(50)})
      if (rr < r)
        add("OurBGM " + std::to_string(rr), [&, rr](std::size_t i, std::size_t j) {
          const auto k = static_cast<Eigen::Index>(rr);
          return bipartite_matching_dissimilarity(descriptors[i].pssd.topRows(std::min(k, descriptors[i].pssd.rows())),
                                                  descriptors[j].pssd.topRows(std::min(k, descriptors[j].pssd.rows())))
              .dissimilarity;
        });
    const std::string name = "OurBGM " + std::to_string(r);
    std::cerr << name << ": " << n * (n - 1) / 2 << " matches\n";
    out.push_back({name, dissimilarity_matrix(descriptors, Matching_method::bipartite, options.jobs),
                   seconds_per_match(n, [&](std::size_t i, std::size_t j) {
                     return bipartite_matching_dissimilarity(descriptors[i].pssd, descriptors[j].pssd).dissimilarity;
                   })});
  }
  if (options.families.count("OurFV")) {
    for (std::size_t rr : {std::size_t(20), std::size_t(50)})
      if (rr < r) {
        std::vector<Fiedler_feature> features;
        for (const Shape_descriptor& d : descriptors) {
          const Eigen::Index k = std::min(static_cast<Eigen::Index>(rr), d.pssd.rows());
          features.push_back(fiedler_feature(d.pssd.topRows(k), d.reference_geodesics.topLeftCorner(k, k)));
        }
        const std::string name = "OurFV " + std::to_string(rr);
        out.push_back({name, all_pairs(n, options.jobs, name, [&](std::size_t i, std::size_t j) {
                         return fiedler_dissimilarity(features[i], features[j]);
                       }),
                       fiedler_scan_seconds(features)});
      }
    std::vector<Fiedler_feature> features;
    for (const Shape_descriptor& d : descriptors) features.push_back(d.fiedler);
    out.push_back({"OurFV " + std::to_string(r), dissimilarity_matrix(descriptors, Matching_method::fiedler, options.jobs),
                   fiedler_scan_seconds(features)});
    // Beyond the paper: each PSSD component's distribution over all of Q (the sorted feature)
    // instead of the Fiedler order.
    out.push_back({"OurSorted " + std::to_string(r), dissimilarity_matrix(descriptors, Matching_method::sorted, options.jobs),
                   sorted_scan_seconds(descriptors)});
  }
  if (options.families.count("Combined")) {
    out.push_back({"Combined", dissimilarity_matrix(descriptors, Matching_method::combined, options.jobs),
                   seconds_per_match(n, [&](std::size_t i, std::size_t j) {
                     return dissimilarity(descriptors[i], descriptors[j], Matching_method::combined);
                   })});
  }
  spectral_rows(options, f, out);
}

/// Ours over each spectral distance asked for: the same methods on those descriptors.
void spectral_rows(const Options& options, const std::vector<Shape_features>& f, std::vector<Method_matrix>& out) {
  const std::size_t n = f.size();
  for (const auto& [family, distance] : spectral_families()) {
    if (!options.families.count(family)) continue;
    std::vector<Shape_descriptor> spectral;
    for (const Shape_features& s : f) spectral.push_back(s.spectral_descriptors.at(family));
    std::vector<Fiedler_feature> features;
    for (const Shape_descriptor& d : spectral) features.push_back(d.fiedler);
    const std::string suffix = std::string(" ") + enumerator_name(distance);
    const std::string bgm = "OurBGM " + std::to_string(spectral[0].number_of_references()) + suffix;
    std::cerr << bgm << ": " << n * (n - 1) / 2 << " matches\n";
    out.push_back({bgm, dissimilarity_matrix(spectral, Matching_method::bipartite, options.jobs),
                   seconds_per_match(n, [&](std::size_t i, std::size_t j) {
                     return bipartite_matching_dissimilarity(spectral[i].pssd, spectral[j].pssd).dissimilarity;
                   })});
    out.push_back({"OurFV " + std::to_string(spectral[0].number_of_references()) + suffix,
                   dissimilarity_matrix(spectral, Matching_method::fiedler, options.jobs), fiedler_scan_seconds(features)});
    out.push_back({"OurSorted " + std::to_string(spectral[0].number_of_references()) + suffix,
                   dissimilarity_matrix(spectral, Matching_method::sorted, options.jobs), sorted_scan_seconds(spectral)});
    out.push_back({"Combined" + suffix, dissimilarity_matrix(spectral, Matching_method::combined, options.jobs),
                   seconds_per_match(n, [&](std::size_t i, std::size_t j) {
                     return dissimilarity(spectral[i], spectral[j], Matching_method::combined);
                   })});
  }
}

/// The rows of the baselines asked for (Reuter06, RuSa08, Memoli05, Sun09, Aubry11, Osada02,
/// Hamza03).
void baseline_rows(const Options& options, const std::vector<Shape_features>& f, std::vector<Method_matrix>& out) {
  const std::size_t n = f.size();
  auto add = [&](const std::string& name, const Pair_function& delta) { add_row(out, n, options.jobs, name, delta); };
  if (options.families.count("Reuter06"))
    add("Reuter06", [&](std::size_t i, std::size_t j) { return shape_dna_distance(f[i].shape_dna, f[j].shape_dna); });
  for (const auto& [name, unused] : f[0].histogram_sets)
    add(name, [&, name = name](std::size_t i, std::size_t j) {
      return rusa08_dissimilarity(f[i].histogram_sets.at(name), f[j].histogram_sets.at(name));
    });
  if (options.families.count("Memoli05"))
    add("Memoli05", [&](std::size_t i, std::size_t j) {
      // Farthest-point prefixes of one size: a mesh with fewer samples sets it for its pairs.
      const Eigen::Index n = std::min(f[i].sample_distances.rows(), f[j].sample_distances.rows());
      return gromov_wasserstein_distance(f[i].sample_distances.topLeftCorner(n, n),
                                         f[j].sample_distances.topLeftCorner(n, n))
          .distance;
    });
  for (const auto& [name, unused] : f[0].kernel_signatures)
    add(name, [&, name = name](std::size_t i, std::size_t j) {
      return kernel_signature_distance(f[i].kernel_signatures.at(name), f[j].kernel_signatures.at(name));
    });
  for (const auto& [name, unused] : f[0].distributions) {
    const bool hamza = name.rfind("Hamza03", 0) == 0;
    add(name, [&, name = name, hamza](std::size_t i, std::size_t j) {
      const Eigen::VectorXd &a = f[i].distributions.at(name), &b = f[j].distributions.at(name);
      return hamza ? jensen_shannon_divergence(a, b) : shape_distribution_l1(a, b);
    });
  }
}

std::vector<Method_matrix> compute_matrices(const Options& options, const std::vector<Shape_features>& f) {
  std::vector<Method_matrix> out;
  our_rows(options, f, out);
  baseline_rows(options, f, out);
  return out;
}

/// Indexes every shape twice into fresh databases with `jobs` threads (shapes taken in a
/// different order the second time) and compares the two folders byte for byte: descriptors
/// must not depend on thread scheduling. Returns the number of files that differ.
std::size_t check_determinism(const std::vector<Shape>& shapes, unsigned jobs) {
  const fs::path root = fs::temp_directory_path() / ("isomatch_determinism_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const Descriptor_parameters parameters;
  for (int run = 0; run < 2; ++run) {
    const Descriptor_database database = Descriptor_database::create((root / std::to_string(run)).string(), parameters);
    parallel_for(shapes.size(), jobs, "index run " + std::to_string(run + 1), [&](std::size_t k) {
      const Shape& shape = shapes[run == 0 ? k : shapes.size() - 1 - k];
      const Mesh read = shape.path.empty() ? Mesh() : read_mesh(shape.path);
      Shape_descriptor d = describe_shape(shape.path.empty() ? shape.mesh : read, parameters);
      d.name = shape.name;
      database.add(d);
    });
  }
  std::size_t differing = 0, compared = 0;
  for (const auto& entry : fs::directory_iterator(root / "0")) {
    const fs::path other = root / "1" / entry.path().filename();
    auto bytes = [](const fs::path& p) {
      std::ifstream in(p, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    };
    ++compared;
    if (!fs::exists(other) || bytes(entry.path()) != bytes(other)) {
      std::cerr << "differs: " << entry.path().filename().string() << "\n";
      ++differing;
    }
  }
  std::cout << "determinism: indexed " << shapes.size() << " shapes twice with " << jobs << " jobs; " << compared
            << " files compared, " << differing << " differ\n";
  fs::remove_all(root);
  return differing;
}

/// Step 1: the features of every shape, in parallel, from the cache when it has them.
std::vector<Shape_features> compute_features(const Options& options, const std::vector<Shape>& shapes) {
  const std::size_t n = shapes.size();
  const std::string cache = !options.cache.empty() ? options.cache
                            : !options.dataset.empty() && !options.out.empty() ? (fs::path(options.out) / "cache").string()
                                                                                : "";
  if (!cache.empty()) fs::create_directories(cache);
  std::vector<Shape_features> features(n);
  std::vector<std::string> failures(n);
  parallel_for(n, options.jobs, "features", [&](std::size_t i) {
    try {
      const std::string stem = cache.empty() ? "" : (fs::path(cache) / shapes[i].name).string();
      features[i] = shape_features(shapes[i].name, shapes[i].path, shapes[i].path.empty() ? &shapes[i].mesh : nullptr,
                                   options.families, stem);
    } catch (const std::exception& e) {
      failures[i] = e.what();
    }
  });
  for (std::size_t i = 0; i < n; ++i)
    if (!failures[i].empty()) throw Input_error(shapes[i].name + ": " + failures[i]);
  return features;
}

/// Step 3: the extraction timings of the meshes extracted in this run, into the report (median
/// and largest per stage) and as the per-mesh CSV it returns.
std::string extraction_stages(const std::vector<Shape>& shapes, const std::vector<Shape_features>& features,
                              Report& report) {
  std::vector<std::pair<std::string, std::vector<double>>> stages = {
      {"total (ours, reading included)", {}}, {"spectrum", {}}, {"eSIG", {}}, {"anchors", {}},
      {"sampling", {}}, {"descriptors", {}}, {"baselines (their spectra and samplings of 1024)", {}}};
  std::ostringstream per_mesh;
  per_mesh << "shape,total,spectrum,esig,anchors,sampling,descriptors,baselines\n";
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const Shape_features& s = features[i];
    if (s.extraction_seconds <= 0) continue;
    const Stage_timings& t = s.descriptor.timings;
    const double values[] = {s.extraction_seconds, t.spectrum, t.esig, t.critical_points, t.sampling, t.descriptors,
                             s.baseline_seconds};
    per_mesh << shapes[i].name;
    for (std::size_t k = 0; k < stages.size(); ++k) {
      stages[k].second.push_back(values[k]);
      per_mesh << "," << values[k];
    }
    per_mesh << "\n";
    ++report.extracted;
  }
  for (const auto& [stage, values] : stages)
    if (!values.empty()) report.stages.push_back({stage, median(values), *std::max_element(values.begin(), values.end())});
  return per_mesh.str();
}

/// Step 4: the tables, curves, matrices and JSON of the run in options.out.
void write_outputs(const Options& options, const Report& report, const std::string& markdown,
                   const std::string& per_mesh, const std::vector<Shape>& shapes,
                   const std::vector<Method_matrix>& matrices) {
  const fs::path out(options.out);
  fs::create_directories(out);
  write_text((out / "tables.md").string(), markdown);
  write_text((out / "tables.csv").string(), csv_report(report));
  write_text((out / "extraction_stages.csv").string(), per_mesh);
  std::vector<std::string> table_rows, curve_rows;
  for (const Row& row : report.rows) {
    const bool reduced = row.name == "OurBGM 20" || row.name == "OurBGM 50" || row.name == "OurFV 20" ||
                         row.name == "OurFV 50";
    (reduced ? curve_rows : table_rows).push_back(row.name);
  }
  write_text((out / "precision_recall_coarse.svg").string(), precision_recall_svg(report, table_rows, true));
  write_text((out / "precision_recall_fine.svg").string(), precision_recall_svg(report, table_rows, false));
  if (!curve_rows.empty()) write_text((out / "reference_points.svg").string(), reference_points_svg(report));
  std::vector<std::string> names;
  for (const Shape& s : shapes) names.push_back(s.name);
  for (const Method_matrix& m : matrices) {
    std::string file = m.name;
    std::replace(file.begin(), file.end(), ' ', '_');
    write_dissimilarity_csv((out / ("matrix_" + file + ".csv")).string(), {names, m.matrix});
  }
  write_text((out / "results.json").string(), json_report(report));
  std::cerr << "wrote " << options.out << "/results.json, tables.md, tables.csv, extraction_stages.csv, "
            << "matrices and plots\n";
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  const Clock::time_point start = Clock::now();
  try {
    std::vector<Shape> shapes;
    std::vector<std::string> fine, coarse;
    load_shapes(options, shapes, fine, coarse);
    const std::size_t n = shapes.size();
    if (n < 2) throw Input_error("the data set has fewer than 2 shapes");
    if (options.check_determinism) return check_determinism(shapes, options.jobs) == 0 ? 0 : 4;

    const std::vector<Shape_features> features = compute_features(options, shapes);
    // 2. Dissimilarity matrices, evaluation in both classifications.
    Report report;
    report.dataset = options.dataset.empty() ? "synthetic" : options.dataset;
    report.shapes = n;
    report.jobs = options.jobs;
    const std::vector<Method_matrix> matrices = compute_matrices(options, features);
    for (const Method_matrix& m : matrices)
      report.rows.push_back({m.name, evaluate_retrieval(m.matrix, fine), evaluate_retrieval(m.matrix, coarse), m.match_seconds});
    const std::string per_mesh = extraction_stages(shapes, features, report);
    report.total_seconds = seconds_since(start);

    const std::string markdown = markdown_report(report);
    std::cout << markdown;
    if (!options.out.empty()) write_outputs(options, report, markdown, per_mesh, shapes, matrices);
  } catch (const Input_error& e) {
    std::cerr << "isomatch_benchmark: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "isomatch_benchmark: " << e.what() << "\n";
    return 4;
  }
  return 0;
}
