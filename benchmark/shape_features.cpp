#include "shape_features.h"

#include <isomatch/baselines.h>
#include <isomatch/exceptions.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh_io.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

namespace fs = std::filesystem;
using namespace isomatch;

namespace isomatch_benchmark {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Sampling_name {
  Sampling_strategy strategy;
  const char* name;  // as in the paper's Table 2
};
constexpr Sampling_name samplings[] = {{Sampling_strategy::ours, "OURS"},
                                       {Sampling_strategy::fps, "FPS"},
                                       {Sampling_strategy::uniform, "UNIF"}};

// The cache file's first line: a change of format, parameters or sample count invalidates it.
std::string cache_header() {
  return "isomatch-benchmark-features 1 samples=" + std::to_string(baseline_samples) + " " +
         Descriptor_parameters().to_string();
}

// Every feature row a family needs, so that a cache can be checked for completeness.
std::set<std::string> required_rows(const std::set<std::string>& families) {
  std::set<std::string> rows;
  if (families.count("Reuter06")) rows.insert("Reuter06");
  for (const Sampling_name& s : samplings) {
    if (families.count("RuSa08")) rows.insert(std::string("RuSa08 100 ") + s.name);
    if (families.count("Osada02")) rows.insert(std::string("Osada02 G2 ") + s.name);
    if (families.count("Hamza03")) rows.insert(std::string("Hamza03 ") + s.name);
  }
  if (families.count("RuSa08")) rows.insert("RuSa08 256 FPS");
  if (families.count("Sun09")) rows.insert("Sun09 HKS");
  if (families.count("Aubry11")) rows.insert("Aubry11 WKS");
  if (families.count("Memoli05")) rows.insert("Memoli05");
  return rows;
}

bool is_kernel_signature_row(const std::string& name) { return name == "Sun09 HKS" || name == "Aubry11 WKS"; }

// Text format: the header line, then blocks "vector <n> <row name>" + one line of n values, or
// "matrix <rows> <cols> <row name>" + one line per row; values at full precision.
void write_features(const std::string& path, const Shape_features& f) {
  internal::write_file_atomically(path, [&](std::ostream& out) {
    out << cache_header() << "\n" << std::setprecision(17);
    auto vector = [&](const std::string& name, const Eigen::VectorXd& v) {
      out << "vector " << v.size() << " " << name << "\n";
      for (Eigen::Index k = 0; k < v.size(); ++k) out << (k ? " " : "") << v(k);
      out << "\n";
    };
    if (f.shape_dna.size() > 0) vector("Reuter06", f.shape_dna);
    for (const auto& [name, v] : f.distributions) vector(name, v);
    auto matrix = [&](const std::string& name, const Eigen::MatrixXd& m) {
      out << "matrix " << m.rows() << " " << m.cols() << " " << name << "\n";
      for (Eigen::Index i = 0; i < m.rows(); ++i) {
        for (Eigen::Index k = 0; k < m.cols(); ++k) out << (k ? " " : "") << m(i, k);
        out << "\n";
      }
    };
    for (const auto& [name, m] : f.histogram_sets) matrix(name, m);
    for (const auto& [name, m] : f.kernel_signatures) matrix(name, m);
    if (f.sample_distances.size() > 0) matrix("Memoli05", f.sample_distances);
  });
}

// Reads a cache file into `f`; false if it is missing, stale or malformed (then `f` is unchanged).
bool read_features(const std::string& path, Shape_features& f) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line != cache_header()) return false;
  Shape_features read;
  while (std::getline(in, line)) {
    std::istringstream head(line);
    std::string kind, name;
    long long rows = 0, cols = 1;
    head >> kind >> rows;
    if (kind == "matrix") head >> cols;
    std::getline(head >> std::ws, name);
    if ((kind != "vector" && kind != "matrix") || name.empty() || rows < 1 || cols < 1 || rows * cols > (1 << 24))
      return false;
    Eigen::MatrixXd values(rows, cols);
    for (long long i = 0; i < rows * cols; ++i) {
      double x;
      if (!(in >> x) || !std::isfinite(x)) return false;
      values(kind == "vector" ? i : i / cols, kind == "vector" ? 0 : i % cols) = x;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    if (kind == "vector" && name == "Reuter06") read.shape_dna = values.col(0);
    else if (kind == "vector") read.distributions[name] = values.col(0);
    else if (is_kernel_signature_row(name)) read.kernel_signatures[name] = values;
    else if (name == "Memoli05") read.sample_distances = values;
    else read.histogram_sets[name] = values;
  }
  f.shape_dna = std::move(read.shape_dna);
  f.distributions = std::move(read.distributions);
  f.histogram_sets = std::move(read.histogram_sets);
  f.kernel_signatures = std::move(read.kernel_signatures);
  f.sample_distances = std::move(read.sample_distances);
  return true;
}

bool has_rows(const Shape_features& f, const std::set<std::string>& rows) {
  for (const std::string& row : rows) {
    const bool present = row == "Reuter06"   ? f.shape_dna.size() > 0
                         : row == "Memoli05" ? f.sample_distances.size() > 0
                                             : f.distributions.count(row) || f.histogram_sets.count(row) ||
                                                   f.kernel_signatures.count(row);
    if (!present) return false;
  }
  return true;
}

}  // namespace

const std::map<std::string, Descriptor_distance>& spectral_families() {
  static const std::map<std::string, Descriptor_distance> families = {{"Diffusion", Descriptor_distance::diffusion},
                                                                      {"Biharmonic", Descriptor_distance::biharmonic}};
  return families;
}

const std::set<std::string>& method_families() {
  static const std::set<std::string> families = {"OurBGM",  "OurFV",   "Combined", "Diffusion", "Biharmonic",
                                                 "Reuter06", "RuSa08", "Osada02",  "Hamza03",   "Sun09",
                                                 "Aubry11",  "Memoli05"};
  return families;
}

namespace {

// The paper's parameters: every default, the geodesic distance and the paper's sampling.
Descriptor_parameters paper_parameters() {
  Descriptor_parameters p;
  p.distance = Descriptor_distance::geodesic;
  p.sampling_strategy = Sampling_strategy::ours;
  return p;
}

// Ours over each spectral distance a family asks for, from `cache_stem`.FAMILY.isod when it holds
// one made with the same parameters, described and written there otherwise.
// `mesh` gives the mesh, read only when a descriptor must be made.
void add_spectral_descriptors(Shape_features& f, const std::string& name, const std::function<const Mesh&()>& mesh,
                              const std::set<std::string>& families, const std::string& cache_stem) {
  for (const auto& [family, distance] : spectral_families()) {
    if (!families.count(family)) continue;
    Descriptor_parameters p;
    p.distance = distance;
    const std::string path = cache_stem.empty() ? "" : cache_stem + "." + family + ".isod";
    if (!path.empty() && fs::exists(path)) {
      try {
        Shape_descriptor cached = read_descriptor(path);
        // One from a `.isod` file of version 3 or older lacks the sorted feature (and would be
        // compared the old way): it is made again.
        if (cached.parameters == p && cached.has_sorted_feature()) {
          f.spectral_descriptors[family] = std::move(cached);
          continue;
        }
      } catch (const Error&) {
        // A damaged cache entry is recomputed below.
      }
    }
    Shape_descriptor d = describe_shape(mesh(), p);
    d.name = name;
    if (!path.empty()) write_descriptor(path, d);
    f.spectral_descriptors[family] = std::move(d);
  }
}

bool has_spectral_descriptors(const std::string& cache_stem, const std::set<std::string>& families) {
  for (const auto& [family, distance] : spectral_families())
    if (families.count(family) && !fs::exists(cache_stem + "." + family + ".isod")) return false;
  return true;
}

}  // namespace

Shape_features shape_features(const std::string& name, const std::string& mesh_path, const Mesh* mesh,
                              const std::set<std::string>& families, const std::string& cache_stem) {
  const Descriptor_parameters parameters = paper_parameters();
  const std::set<std::string> rows = required_rows(families);
  Shape_features f;
  if (!cache_stem.empty() && fs::exists(cache_stem + ".isod")) {
    try {
      Shape_descriptor cached = read_descriptor(cache_stem + ".isod");
      if (cached.parameters == parameters && cached.has_sorted_feature() &&
          (rows.empty() || read_features(cache_stem + ".features", f)) &&
          has_rows(f, rows) && has_spectral_descriptors(cache_stem, families)) {
        f.descriptor = std::move(cached);
        Mesh read;
        add_spectral_descriptors(f, name, [&]() -> const Mesh& {
          if (!mesh && read.is_empty()) read = read_mesh(mesh_path);
          return mesh ? *mesh : read;
        }, families, cache_stem);
        return f;
      }
    } catch (const Error&) {
      // A damaged cache entry is recomputed below.
    }
    f = Shape_features();
  }

  const Clock::time_point start = Clock::now();
  const Mesh read = mesh ? Mesh() : read_mesh(mesh_path);
  const Mesh& input = mesh ? *mesh : read;
  Shape_analysis analysis;
  f.descriptor = describe_shape(input, parameters, parameters::default_values(), &analysis);
  f.descriptor.name = name;
  f.extraction_seconds = seconds_since(start);
  const auto arrays = internal::to_triangle_arrays(input, parameters::default_values());

  const Clock::time_point baselines = Clock::now();
  if (families.count("Reuter06")) {
    Spectrum_options eleven;
    eleven.number_of_eigenfunctions = 11;
    f.shape_dna = shape_dna(internal::laplace_beltrami_spectrum(arrays, eleven));
  }
  if (families.count("Sun09") || families.count("Aubry11")) {
    Spectrum_options many;
    many.number_of_eigenfunctions = std::min<int>(kernel_signature_eigenpairs, static_cast<int>(arrays.number_of_vertices()));
    const Spectrum spectrum = internal::laplace_beltrami_spectrum(arrays, many);
    if (families.count("Sun09"))
      f.kernel_signatures["Sun09 HKS"] =
          internal::kernel_signature_histograms(arrays, spectrum, Kernel_signature::heat, Kernel_signature_options());
    if (families.count("Aubry11"))
      f.kernel_signatures["Aubry11 WKS"] =
          internal::kernel_signature_histograms(arrays, spectrum, Kernel_signature::wave, Kernel_signature_options());
  }
  if (families.count("RuSa08") || families.count("Osada02") || families.count("Hamza03") ||
      families.count("Memoli05"))
    for (const Sampling_name& s : samplings) {
      if (s.strategy != Sampling_strategy::fps && !families.count("RuSa08") && !families.count("Osada02") &&
          !families.count("Hamza03"))
        continue;  // Memoli05 alone needs only the FPS samples
      const Eigen::MatrixXd g =
          internal::sample_geodesic_distances(arrays, analysis, s.strategy, baseline_samples, parameters);
      const std::string suffix = s.name;
      if (families.count("Memoli05") && s.strategy == Sampling_strategy::fps) {
        const Eigen::Index n = std::min(memoli05_samples, g.rows());
        f.sample_distances = g.topLeftCorner(n, n) / g.topLeftCorner(n, n).maxCoeff();
      }
      if (families.count("RuSa08")) {
        f.histogram_sets["RuSa08 100 " + suffix] =
            geodesic_distance_histograms(g.topLeftCorner(std::min<Eigen::Index>(100, g.rows()), std::min<Eigen::Index>(100, g.rows())));
        if (s.strategy == Sampling_strategy::fps)
          f.histogram_sets["RuSa08 256 FPS"] = geodesic_distance_histograms(
              g.topLeftCorner(std::min<Eigen::Index>(256, g.rows()), std::min<Eigen::Index>(256, g.rows())));
      }
      if (families.count("Osada02")) f.distributions["Osada02 G2 " + suffix] = geodesic_g2_distribution(g);
      if (families.count("Hamza03")) f.distributions["Hamza03 " + suffix] = geodesic_shape_distribution(g);
    }
  f.baseline_seconds = seconds_since(baselines);
  add_spectral_descriptors(f, name, [&]() -> const Mesh& { return input; }, families, cache_stem);

  if (!cache_stem.empty()) {
    write_descriptor(cache_stem + ".isod", f.descriptor);
    if (!rows.empty()) write_features(cache_stem + ".features", f);
  }
  return f;
}

}  // namespace isomatch_benchmark
