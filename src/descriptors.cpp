#include <isomatch/descriptors.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/l1_kernels.h>
#include <isomatch/internal/mesh_topology.h>

#include <Eigen/Eigenvalues>
#include <boost/crc.hpp>
#if defined(ISOMATCH_HAS_TBB)
#include <tbb/parallel_invoke.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

namespace isomatch {

Descriptor_matrix point_statistical_descriptors(const Esig_graph& graph, const Shape_samples& samples,
                                                const Eigen::MatrixXd& distances, double maximum_distance,
                                                std::size_t number_of_reference_points, int bins) {
  const std::size_t m = samples.number_of_samples();
  const std::size_t r = std::min(number_of_reference_points, m);
  Descriptor_matrix pssd(static_cast<Eigen::Index>(r), bins + 4);
  // Cells of the Voronoi diagram of the whole Q: accumulate first and second moments per cell,
  // about the cell's sample: moments about the origin lose the cell's small variances to
  // cancellation when the shape lies far from the origin (translation invariance).
  std::vector<Eigen::Vector3d> sum(r, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> outer(r, Eigen::Matrix3d::Zero());
  std::vector<std::size_t> count(r, 0);
  for (std::size_t v = 0; v < graph.number_of_nodes(); ++v) {
    const std::uint32_t label = samples.voronoi.label[v];
    if (label >= r) continue;
    const auto& origin = graph.positions[samples.nodes[label]];
    const Eigen::Vector3d p(graph.positions[v][0] - origin[0], graph.positions[v][1] - origin[1],
                            graph.positions[v][2] - origin[2]);
    sum[label] += p;
    outer[label] += p * p.transpose();
    ++count[label];
  }
  std::vector<double> row(m);
  for (std::size_t i = 0; i < r; ++i) {
    for (std::size_t j = 0; j < m; ++j) row[j] = distances(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    double* out = &pssd(static_cast<Eigen::Index>(i), 0);
    geodesic_histogram(row.data(), m, maximum_distance, bins, out);
    const double b_max = *std::max_element(out, out + bins), b_min = *std::min_element(out, out + bins);
    out[bins] = b_max;
    out[bins + 1] = b_max - b_min;
    double mean_square = 0;
    for (std::size_t j = 0; j < m; ++j) mean_square += std::pow(row[j] / maximum_distance, 2);
    out[bins + 2] = mean_square / static_cast<double>(m);
    // Surface variation 3 l1 / (l1 + l2 + l3) of the cell's covariance (Pauly et al. 2002, scaled
    // to [0, 1] as in the paper). A cell of fewer than 3 nodes has no covariance: 0.
    double variation = 0;
    if (count[i] >= 3) {
      const Eigen::Vector3d mean = sum[i] / static_cast<double>(count[i]);
      const Eigen::Matrix3d covariance = outer[i] / static_cast<double>(count[i]) - mean * mean.transpose();
      const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance, Eigen::EigenvaluesOnly)
                                    .eigenvalues()
                                    .cwiseMax(0.0);
      const double total = l.sum();
      if (total > 0) variation = std::min(1.0, 3.0 * l(0) / total);
    }
    out[bins + 3] = variation;
  }
  return pssd;
}

Spectrum_options spectrum_options(const Descriptor_parameters& p) {
  Spectrum_options spectrum;
  spectrum.number_of_eigenfunctions = p.number_of_eigenfunctions;
  spectrum.lumped_mass = p.lumped_mass;
  return spectrum;
}

Critical_point_options critical_point_options(const Descriptor_parameters& p) {
  Critical_point_options critical;
  critical.critical_point_simplification = p.critical_point_simplification;
  critical.epsilon_ratio = p.epsilon_ratio;
  return critical;
}

Esig_options esig_options(const Descriptor_parameters& p) {
  Esig_options esig;
  esig.esig_surface_points = p.esig_surface_points;
  esig.esig_use_mesh_vertices = p.esig_use_mesh_vertices;
  esig.esig_neighbors = p.esig_neighbors;
  esig.random_seed = p.random_seed;
  return esig;
}

Spectral_distance_options spectral_distance_options(const Descriptor_parameters& p) {
  Spectral_distance_options spectral;
  spectral.distance = p.distance;
  spectral.diffusion_time = p.diffusion_time;
  spectral.distance_eigenfunctions = p.distance_eigenfunctions;
  return spectral;
}

Sampling_options sampling_options(const Descriptor_parameters& p) {
  Sampling_options sampling;
  sampling.sampling_strategy = p.sampling_strategy;
  sampling.number_of_eigenfunctions = p.number_of_eigenfunctions;
  sampling.anchor_threshold_samples = p.anchor_threshold_samples;
  sampling.histogram_bins = p.histogram_bins;
  sampling.chi2_threshold = p.chi2_threshold;
  sampling.maximum_number_of_samples = p.maximum_number_of_samples;
  sampling.random_seed = p.random_seed;
  return sampling;
}

int eigenvalues_stored(const Descriptor_parameters& p) {
  return std::max({p.number_of_eigenfunctions, stored_eigenvalues,
                   p.distance != Descriptor_distance::geodesic ? p.distance_eigenfunctions : 0});
}

namespace internal {

namespace {

/// The descriptor from the pipeline's results: the PSSDs and reference distances over the
/// distances among Q of the kind `distance` chooses (Q was sampled with geodesic distances in
/// every case), the FV and sorted features, the samples and the spectrum's eigenvalues.
void assemble_descriptor(const Triangle_arrays& mesh, const Descriptor_parameters& p, const Shape_analysis& a,
                         Shape_descriptor& descriptor) {
  Eigen::MatrixXd spectral;
  const bool spectral_distance = p.distance != Descriptor_distance::geodesic;
  if (spectral_distance) {
    spectral = pairwise_distances(
        internal::spectral_embedding(mesh, a.spectrum, a.graph, a.samples.nodes, spectral_distance_options(p)));
    if (!(spectral.maxCoeff() > 0))
      throw Solver_error("mesh: the " + std::string(enumerator_name(p.distance)) +
                         " distances among the samples are all zero (eigenfunctions constant on the samples)");
  }
  const Eigen::MatrixXd& distances = spectral_distance ? spectral : a.samples.distances;
  const double maximum_distance = spectral_distance ? spectral.maxCoeff() : a.samples.g_max;
  // The PSSDs of every sample: the first r are the reference points' (a row depends on Q, not on
  // r), and the sorted feature describes the components' distributions over all of Q.
  const Descriptor_matrix sample_pssds = point_statistical_descriptors(
      a.graph, a.samples, distances, maximum_distance, a.samples.number_of_samples(), p.histogram_bins);
  const std::size_t references =
      std::min(p.number_of_reference_points, static_cast<std::size_t>(sample_pssds.rows()));
  const auto r = static_cast<Eigen::Index>(references);
  descriptor.pssd = sample_pssds.topRows(r);
  descriptor.reference_geodesics = distances.topLeftCorner(r, r) / maximum_distance;
  descriptor.fiedler = fiedler_feature(descriptor.pssd, descriptor.reference_geodesics);
  descriptor.sorted_feature = sorted_pssd_feature(sample_pssds, references);
  for (node_index node : a.samples.nodes) descriptor.samples.push_back(a.graph.positions[node]);
  descriptor.number_of_samples = descriptor.samples.size();
  descriptor.anchors = a.samples.anchors;
  descriptor.critical_points = a.anchors.critical_points;
  descriptor.g_max = a.samples.g_max;
  descriptor.area = a.spectrum.area;
  descriptor.eigenvalues = a.spectrum.eigenvalues;
}

}  // namespace

Shape_descriptor describe_shape(const Triangle_arrays& mesh, const Descriptor_parameters& p, Shape_analysis* analysis) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  validate_descriptor_parameters(p);

  Shape_descriptor descriptor;
  descriptor.parameters = p;
  Shape_analysis local;
  Shape_analysis& a = analysis ? *analysis : local;

  const Clock::time_point t0 = Clock::now();
  Spectrum_options spectrum = spectrum_options(p);
  // One solve for every use: the anchors take eigenfunctions 2..number_of_eigenfunctions
  // (select_anchors() reads no further), a spectral distance takes distance_eigenfunctions, and
  // the descriptor keeps stored_eigenvalues eigenvalues, without their eigenfunctions.
  const bool spectral_distance = p.distance != Descriptor_distance::geodesic;
  const int vertices = static_cast<int>(mesh.number_of_vertices());
  spectrum.number_of_eigenvalues = std::min(eigenvalues_stored(p), vertices);
  spectrum.number_of_eigenfunctions =
      std::min(std::max(p.number_of_eigenfunctions, spectral_distance ? p.distance_eigenfunctions : 0), vertices);
  Esig_options esig = esig_options(p);
  // The pipeline maps a vertex to its nearest node and never measures from a vertex (anchors and
  // samples are nodes), so it keeps one link per vertex instead of 24 (15 MB fewer on michael0).
  esig.vertex_links = 1;
  // The eSIG does not depend on the spectrum, and the spectrum's Lanczos iteration is sequential:
  // with TBB the two are computed at once (one core each on two cores; describe michael0 in
  // about the time of the longer one). Neither reads the other's data, so the results are the
  // same bits as one after the other. The spectrum's multiplicity check is left for later (below).
  Multiplicity_check check;
  auto compute_spectrum = [&] {
    const Clock::time_point start = Clock::now();
    a.spectrum = laplace_beltrami_spectrum(mesh, spectrum, check);
    descriptor.timings.spectrum = seconds(start, Clock::now());
  };
  auto compute_esig = [&] {
    const Clock::time_point start = Clock::now();
    a.graph = build_esig(mesh, esig);
    descriptor.timings.esig = seconds(start, Clock::now());
  };
  // The anchors' critical points need the vertex links, which need neither of the two.
  const bool anchored = starts_from_anchors(p.sampling_strategy);
  Vertex_links links;
  auto compute_links = [&] {
    if (anchored) links = vertex_links(mesh);
  };
#if defined(ISOMATCH_HAS_TBB)
  tbb::parallel_invoke(compute_spectrum, compute_esig, compute_links);
#else
  compute_spectrum();
  compute_esig();
  compute_links();
#endif

  Sampling_options sampling = sampling_options(p);
  // A spectral descriptor reads Q's geodesic distances nowhere (its distances come from the
  // embedding), so every sampling but the chi^2 test of `ours` can do without them.
  sampling.geodesic_fields = !spectral_distance;
  Clock::time_point t2, t3, t4;
  auto anchors_and_samples = [&] {
    t2 = Clock::now();
    if (anchored) a.anchors = select_anchors(mesh, links, a.spectrum, a.graph, sampling, critical_point_options(p));
    t3 = Clock::now();
    a.samples = sample_shape(mesh, a.graph, a.anchors, sampling);
    t4 = Clock::now();
  };
  // The multiplicity check (an LDL^T factorization, about a tenth of the spectrum's time on
  // michael0) needs only the solver's state, the anchors and samples only the eigenfunctions: on
  // two cores they run side by side. If the check finds a missed copy of a repeated eigenvalue
  // (rare), the completed spectrum replaces the one the sampling saw, which is then done again:
  // the result is always that of the checked spectrum.
  bool confirmed = true;
  auto run_check = [&] {
    const Clock::time_point start = Clock::now();
    confirmed = check.confirms();
    descriptor.timings.multiplicity_check = seconds(start, Clock::now());
  };
#if defined(ISOMATCH_HAS_TBB)
  tbb::parallel_invoke(run_check, anchors_and_samples);
#else
  run_check();
  anchors_and_samples();
#endif
  if (!confirmed) {
    a.spectrum = check.completed_spectrum();
    anchors_and_samples();
  }
  const Clock::time_point checked = Clock::now();  // after t4 when the check outlasts the sampling
  assemble_descriptor(mesh, p, a, descriptor);
  const Clock::time_point t5 = Clock::now();

  descriptor.timings.critical_points = seconds(t2, t3);
  descriptor.timings.sampling = seconds(t3, t4);
  descriptor.timings.descriptors = seconds(checked, t5);
  descriptor.timings.total = seconds(t0, t5);
  return descriptor;
}

}  // namespace internal

// ------------------------------------------------------------------------------------------
// .isod files
// ------------------------------------------------------------------------------------------
namespace {

constexpr char isod_magic[4] = {'I', 'S', 'O', 'D'};

class Byte_writer {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    m_buffer.insert(m_buffer.end(), p, p + size);
  }
  void u8(std::uint8_t v) { m_buffer.push_back(v); }
  void u16(std::uint16_t v) { little_endian(v, 2); }
  void u24(std::uint32_t v) { little_endian(v, 3); }  // the low 3 bytes
  void u32(std::uint32_t v) { little_endian(v, 4); }
  void u64(std::uint64_t v) { little_endian(v, 8); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void f64s(const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) f64(v[i]);
  }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void text(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::vector<unsigned char>& buffer() { return m_buffer; }

 private:
  void little_endian(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) m_buffer.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }

  std::vector<unsigned char> m_buffer;
};

class Byte_reader {
 public:
  Byte_reader(const std::string& path, const unsigned char* data, std::size_t size)
      : m_path(path), m_data(data), m_size(size) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw Input_error(m_path + ": corrupted descriptor file (" + what + " at byte " + std::to_string(m_offset) + ")");
  }
  void need(std::size_t n) const {
    if (n > m_size - m_offset) fail("truncated");
  }
  std::uint8_t u8() {
    need(1);
    return m_data[m_offset++];
  }
  std::uint32_t u16() { return static_cast<std::uint32_t>(little_endian(2)); }
  std::uint32_t u24() { return static_cast<std::uint32_t>(little_endian(3)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(little_endian(4)); }
  std::uint64_t u64() { return little_endian(8); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() { return finite_real<double>(u64()); }
  float f32() { return finite_real<float>(u32()); }
  /// A count (u64 in the full layout, u32 in the compact one) of items of `item_bytes` each that
  /// must fit in what is left of the file.
  std::size_t count(std::size_t item_bytes, const char* what, bool wide = true) {
    const std::uint64_t n = wide ? u64() : u32();
    if (item_bytes > 0 && n > (m_size - m_offset) / item_bytes) fail(std::string("impossible ") + what + " count");
    return static_cast<std::size_t>(n);
  }
  std::string text() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(reinterpret_cast<const char*>(m_data + m_offset), n);
    m_offset += n;
    return s;
  }
  bool at_end() const { return m_offset == m_size; }

 private:
  /// The IEEE-754 value of these bits; a NaN or infinity is refused.
  template <class Real, class Bits>
  Real finite_real(Bits bits) const {
    static_assert(sizeof(Real) == sizeof(Bits), "a real and its bits have one size");
    Real v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) fail("non-finite value");
    return v;
  }
  /// The next `bytes` bytes as an unsigned little-endian integer.
  std::uint64_t little_endian(int bytes) {
    need(static_cast<std::size_t>(bytes));
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= std::uint64_t(m_data[m_offset++]) << (8 * i);
    return v;
  }

  std::string m_path;
  const unsigned char* m_data;
  std::size_t m_size;
  std::size_t m_offset = 0;
};

// The parameter fields, one per entry of internal/descriptor_parameter_list.h in its order, each
// encoded by its type: int as i32, bool and enumerations as u8, double as f64, sizes and the
// seed as u64 (doc/isod_format.md).
void write_field(Byte_writer& w, int v) { w.i32(v); }
void write_field(Byte_writer& w, bool v) { w.u8(v); }
void write_field(Byte_writer& w, double v) { w.f64(v); }
void write_field(Byte_writer& w, std::uint64_t v) { w.u64(v); }
void write_field(Byte_writer& w, Critical_point_simplification v) { w.u8(static_cast<std::uint8_t>(v)); }
void write_field(Byte_writer& w, Sampling_strategy v) { w.u8(static_cast<std::uint8_t>(v)); }
void write_field(Byte_writer& w, Descriptor_distance v) { w.u8(static_cast<std::uint8_t>(v)); }
static_assert(std::is_same_v<std::size_t, std::uint64_t>, "sizes are stored as u64 by the std::uint64_t overloads");

void read_field(Byte_reader& r, const char*, int& v) { v = r.i32(); }
void read_field(Byte_reader& r, const char*, bool& v) { v = r.u8() != 0; }
void read_field(Byte_reader& r, const char*, double& v) { v = r.f64(); }
void read_field(Byte_reader& r, const char*, std::uint64_t& v) { v = r.u64(); }
template <typename Enum, Enum last>
void read_enumerator(Byte_reader& r, const char* name, Enum& v) {
  const std::uint8_t value = r.u8();
  if (value > static_cast<std::uint8_t>(last)) r.fail(std::string("unknown ") + name);
  v = static_cast<Enum>(value);
}
void read_field(Byte_reader& r, const char* name, Critical_point_simplification& v) {
  read_enumerator<Critical_point_simplification, Critical_point_simplification::persistence>(r, name, v);
}
void read_field(Byte_reader& r, const char* name, Sampling_strategy& v) {
  read_enumerator<Sampling_strategy, Sampling_strategy::anchored_fps>(r, name, v);
}
void read_field(Byte_reader& r, const char* name, Descriptor_distance& v) {
  read_enumerator<Descriptor_distance, Descriptor_distance::biharmonic>(r, name, v);
}

void write_parameters(Byte_writer& w, const Descriptor_parameters& p) {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  write_field(w, p.name);
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
}

// A version 1 file has the first isod_version_1_parameters fields; the later ones are what
// isomatch computed before they existed: geodesic distances (diffusion_time and
// distance_eigenfunctions then play no part and keep their defaults).
void read_parameters(Byte_reader& r, std::uint32_t version, Descriptor_parameters& p) {
  std::size_t field = 0;
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  if (version >= 2 || field++ < isod_version_1_parameters) read_field(r, #name, p.name);
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  if (version == 1) p.distance = Descriptor_distance::geodesic;
}

// ---- The compact layout (version 3) --------------------------------------------------------
// What matching reads, compactly (doc/isod_format.md): the histograms as the integer counts they
// are made of (exact), b_max and b_max - b_min recomputed from them, the two real PSSD columns as
// multiples of descriptor_quantum (the rounding BGM applies anyway), the upper triangle of the
// reference distances in 12-bit fixed point, two values in three bytes, and the positions of the
// reference points in float32.

/// Scale of the 12-bit fixed point of the normalized reference distances.
constexpr double reference_distance_scale = 4095.0;

/// The total T and the counts of a PSSD row whose histogram entries are all count / T (as
/// geodesic_histogram() computes them, T at most 65535), and whose b_max and b_max - b_min are
/// those of the histogram, bit for bit. False if the row is not of that form.
bool histogram_counts(const double* row, int bins, std::uint32_t& total, std::vector<std::uint16_t>& counts) {
  counts.assign(static_cast<std::size_t>(bins), 0);
  const double b_max = *std::max_element(row, row + bins), b_min = *std::min_element(row, row + bins);
  if (row[bins] != b_max || row[bins + 1] != b_max - b_min) return false;
  if (b_max == 0) {  // no distance counted: geodesic_histogram() leaves every bin at 0
    total = 0;
    return true;
  }
  double smallest = b_max;
  for (int b = 0; b < bins; ++b)
    if (row[b] > 0) smallest = std::min(smallest, row[b]);
  // The smallest non-zero entry is c / T for a small count c: try c = 1, 2, ... until T is too large.
  for (double c = 1;; ++c) {
    const double t = std::nearbyint(c / smallest);
    if (t > 65535) return false;
    if (t < 1) continue;
    std::uint64_t sum = 0;
    bool exact = true;
    for (int b = 0; b < bins && exact; ++b) {
      const double count = std::nearbyint(row[b] * t);
      exact = count >= 0 && count <= t && count / t == row[b];
      counts[static_cast<std::size_t>(b)] = static_cast<std::uint16_t>(count);
      sum += static_cast<std::uint64_t>(count);
    }
    if (exact && sum == static_cast<std::uint64_t>(t)) {
      total = static_cast<std::uint32_t>(t);
      return true;
    }
  }
}

/// Every PSSD row's total and counts, row by row (histogram_counts()), if every row is a
/// histogram of counts followed by two real columns: then the compact layout stores the PSSD as
/// counts, else (false) as f64.
bool pssd_histogram_counts(const Descriptor_matrix& pssd, int bins, std::vector<std::uint32_t>& totals,
                           std::vector<std::uint16_t>& counts) {
  if (pssd.cols() != bins + 4LL) return false;
  std::vector<std::uint16_t> row_counts;
  for (Eigen::Index i = 0; i < pssd.rows(); ++i) {
    std::uint32_t total = 0;
    if (!histogram_counts(&pssd(i, 0), bins, total, row_counts)) return false;
    totals.push_back(total);
    counts.insert(counts.end(), row_counts.begin(), row_counts.end());
  }
  return true;
}

enum Pssd_encoding : std::uint8_t { histogram_counts_encoding = 0, f64_encoding = 1 };

/// The upper triangle (i < j, row by row) of a normalized distance matrix in 12-bit fixed point.
std::vector<std::uint32_t> quantized_upper_triangle(const Eigen::MatrixXd& distances) {
  std::vector<std::uint32_t> values;
  for (Eigen::Index i = 0; i < distances.rows(); ++i)
    for (Eigen::Index j = i + 1; j < distances.cols(); ++j)
      values.push_back(static_cast<std::uint32_t>(
          std::nearbyint(std::min(std::max(distances(i, j), 0.0), 1.0) * reference_distance_scale)));
  return values;
}

void write_full_layout(Byte_writer& w, const Shape_descriptor& d) {
  const std::size_t r = static_cast<std::size_t>(d.pssd.rows()), cols = static_cast<std::size_t>(d.pssd.cols());
  if (static_cast<std::size_t>(d.fiedler.fiedler_vector.size()) != (r > 1 ? r : 0) || d.samples.size() < r)
    throw Parameter_error("write_descriptor: the descriptor of '" + d.name +
                          "' has no Fiedler vector or too few samples for a full .isod file (it was read "
                          "from a compact one): write it compact");
  w.u64(r);
  w.u64(cols);
  w.f64s(d.pssd.data(), r * cols);
  const Eigen::MatrixXd geodesics = d.reference_geodesics;  // column-major, symmetric
  w.f64s(geodesics.data(), r * r);
  w.u64(d.samples.size());
  w.u64(d.anchors);
  w.u64(d.critical_points);
  for (const auto& s : d.samples) w.f64s(s.data(), 3);
  w.f64(d.g_max);
  w.f64(d.area);
  w.u64(d.eigenvalues.size());
  w.f64s(d.eigenvalues.data(), d.eigenvalues.size());
  for (std::size_t i : d.fiedler.order) w.u64(i);
  w.f64(d.fiedler.algebraic_connectivity);
  w.f64(std::isfinite(d.fiedler.fiedler_gap) ? d.fiedler.fiedler_gap : -1.0);  // -1: undefined (r <= 2)
  w.u64(static_cast<std::uint64_t>(d.fiedler.fiedler_vector.size()));
  w.f64s(d.fiedler.fiedler_vector.data(), static_cast<std::size_t>(d.fiedler.fiedler_vector.size()));
  w.f64s(d.fiedler.feature.data(), static_cast<std::size_t>(d.fiedler.feature.size()));
  w.f64s(d.sorted_feature.data(), static_cast<std::size_t>(d.sorted_feature.size()));
}

/// A value of [0, 1] as a u24 multiple of descriptor_quantum (the rounding BGM applies anyway).
void write_quantized(Byte_writer& w, double value) {
  const double v = std::min(std::max(value, 0.0), 1.0);
  w.u24(static_cast<std::uint32_t>(std::nearbyint(v / internal::descriptor_quantum)));
}

void write_compact_layout(Byte_writer& w, const Shape_descriptor& d) {
  const std::size_t r = static_cast<std::size_t>(d.pssd.rows()), cols = static_cast<std::size_t>(d.pssd.cols());
  const int bins = d.parameters.histogram_bins;
  // A descriptor read from a compact file has fewer positions than samples.
  const std::size_t samples = std::max(d.number_of_samples, d.samples.size());
  if (r > 65535 || samples > 0xFFFFFFFFu || d.samples.size() < r)
    throw Parameter_error("write_descriptor: " + std::to_string(r) + " reference points and " +
                          std::to_string(d.samples.size()) +
                          " samples cannot be stored in a compact .isod file (at most 65535 reference points, "
                          "each with its sample position)");
  w.u32(static_cast<std::uint32_t>(r));
  w.u32(static_cast<std::uint32_t>(cols));
  std::vector<std::uint32_t> totals;
  std::vector<std::uint16_t> counts;
  const bool counts_encoding = pssd_histogram_counts(d.pssd, bins, totals, counts);
  w.u8(counts_encoding ? histogram_counts_encoding : f64_encoding);
  if (counts_encoding) {
    const std::size_t row_bins = static_cast<std::size_t>(bins);
    for (Eigen::Index i = 0; i < d.pssd.rows(); ++i) {
      const std::size_t row = static_cast<std::size_t>(i);
      w.u16(static_cast<std::uint16_t>(totals[row]));
      for (std::size_t b = 0; b < row_bins; ++b) w.u16(counts[row * row_bins + b]);
      for (int c = bins + 2; c < bins + 4; ++c) write_quantized(w, d.pssd(i, c));
    }
  } else {
    w.f64s(d.pssd.data(), r * cols);
  }
  const std::vector<std::uint32_t> distances = quantized_upper_triangle(d.reference_geodesics);
  for (std::size_t i = 0; i < distances.size(); i += 2)  // two 12-bit values in three bytes, the first low
    w.u24(distances[i] | (i + 1 < distances.size() ? distances[i + 1] << 12 : 0u));
  w.u32(static_cast<std::uint32_t>(samples));
  w.u32(static_cast<std::uint32_t>(std::min<std::size_t>(d.anchors, 0xFFFFFFFFu)));
  w.u32(static_cast<std::uint32_t>(std::min<std::size_t>(d.critical_points, 0xFFFFFFFFu)));
  for (std::size_t i = 0; i < r; ++i)
    for (double c : d.samples[i]) w.f32(static_cast<float>(c));
  w.f64(d.g_max);
  w.f64(d.area);
  w.u32(static_cast<std::uint32_t>(d.eigenvalues.size()));
  w.f64s(d.eigenvalues.data(), d.eigenvalues.size());
  for (std::size_t i : d.fiedler.order) w.u16(static_cast<std::uint16_t>(i));
  w.f64(d.fiedler.algebraic_connectivity);
  w.f64(std::isfinite(d.fiedler.fiedler_gap) ? d.fiedler.fiedler_gap : -1.0);  // -1: undefined (r <= 2)
  for (Eigen::Index i = 0; i < d.sorted_feature.size(); ++i) write_quantized(w, d.sorted_feature(i));
}

/// Every PSSD component and every distance divided by its maximum lies in [0, 1] by
/// construction; a larger value, even finite, overflows the matching's sums of differences.
double unit_interval(Byte_reader& r, double v, const char* what) {
  if (!(v >= 0 && v <= 1)) r.fail(std::string(what) + " outside [0, 1]");
  return v;
}

void read_fiedler_order(Byte_reader& r, Shape_descriptor& d, std::size_t refs, bool wide) {
  r.need((wide ? 8 : 2) * refs);
  d.fiedler.order.resize(refs);
  std::vector<char> seen(refs, 0);
  for (std::size_t& i : d.fiedler.order) {
    i = wide ? r.u64() : r.u16();
    if (i >= refs || seen[i]) r.fail("the Fiedler order is not a permutation");
    seen[i] = 1;
  }
  d.fiedler.algebraic_connectivity = r.f64();
  const double gap = r.f64();
  d.fiedler.fiedler_gap = gap < 0 ? std::numeric_limits<double>::infinity() : gap;
}

/// The sorted feature, r levels of each of the c components, as f64 (full layout) or as u24
/// multiples of descriptor_quantum (compact): each component's values are a quantile function in
/// [0, 1], so they must not decrease.
void read_sorted_feature(Byte_reader& r, Shape_descriptor& d, std::size_t refs, std::size_t cols, bool wide) {
  r.need((wide ? 8 : 3) * refs * cols);
  Eigen::VectorXd& feature = d.sorted_feature;
  feature.resize(static_cast<Eigen::Index>(refs * cols));
  for (Eigen::Index i = 0; i < feature.size(); ++i)
    feature(i) = unit_interval(r, wide ? r.f64() : r.u24() * internal::descriptor_quantum, "a sorted feature value");
  for (std::size_t c = 0; c < cols; ++c)
    for (std::size_t l = 1; l < refs; ++l)
      if (feature(static_cast<Eigen::Index>(c * refs + l)) < feature(static_cast<Eigen::Index>(c * refs + l - 1)))
        r.fail("the sorted feature is not sorted");
}

void read_full_layout(Byte_reader& r, Shape_descriptor& d, bool with_sorted_feature) {
  const Descriptor_parameters& p = d.parameters;
  const std::size_t refs = r.count(8, "reference point");
  const std::size_t cols = r.count(8, "descriptor column");
  if (refs == 0 || static_cast<long long>(cols) != static_cast<long long>(p.histogram_bins) + 4)
    r.fail("descriptor size does not match its parameters");
  if (refs > 0 && cols > (std::size_t(1) << 40) / refs) r.fail("impossible descriptor size");
  r.need(8 * (refs * cols + refs * refs));
  d.pssd.resize(static_cast<Eigen::Index>(refs), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < refs * cols; ++i) d.pssd.data()[i] = unit_interval(r, r.f64(), "a descriptor value");
  d.reference_geodesics.resize(static_cast<Eigen::Index>(refs), static_cast<Eigen::Index>(refs));
  for (std::size_t i = 0; i < refs * refs; ++i)
    d.reference_geodesics.data()[i] = unit_interval(r, r.f64(), "a normalized reference geodesic distance");
  const std::size_t samples = r.count(24, "sample");
  d.anchors = r.u64();
  d.critical_points = r.u64();
  if (samples < refs || d.anchors > samples) r.fail("inconsistent sample counts");
  d.samples.resize(samples);
  d.number_of_samples = samples;
  for (auto& s : d.samples)
    for (double& c : s) c = r.f64();
  d.g_max = r.f64();
  d.area = r.f64();
  const std::size_t k = r.count(8, "eigenvalue");
  d.eigenvalues.resize(k);
  for (double& lambda : d.eigenvalues) lambda = r.f64();
  read_fiedler_order(r, d, refs, true);
  const std::size_t fiedler_size = r.count(8, "Fiedler vector");
  if (fiedler_size != (refs > 1 ? refs : 0)) r.fail("Fiedler vector size");
  d.fiedler.fiedler_vector.resize(static_cast<Eigen::Index>(fiedler_size));
  for (Eigen::Index i = 0; i < d.fiedler.fiedler_vector.size(); ++i) d.fiedler.fiedler_vector(i) = r.f64();
  d.fiedler.block_size = cols;
  r.need(8 * refs * cols);
  d.fiedler.feature.resize(static_cast<Eigen::Index>(refs * cols));
  for (std::size_t i = 0; i < refs * cols; ++i) d.fiedler.feature(static_cast<Eigen::Index>(i)) = r.f64();
  if (with_sorted_feature) read_sorted_feature(r, d, refs, cols, true);
  if (!r.at_end()) r.fail("unexpected data after the descriptor");
  // The stored feature must be the PSSD rows in the stored order.
  for (std::size_t k2 = 0; k2 < refs; ++k2)
    for (std::size_t c = 0; c < cols; ++c)
      if (d.fiedler.feature(static_cast<Eigen::Index>(k2 * cols + c)) !=
          d.pssd(static_cast<Eigen::Index>(d.fiedler.order[k2]), static_cast<Eigen::Index>(c)))
        r.fail("the Fiedler feature does not match the descriptors");
}

void read_compact_layout(Byte_reader& r, Shape_descriptor& d, bool with_sorted_feature) {
  const std::size_t refs = r.count(2, "reference point", false);
  const std::size_t cols = r.count(1, "descriptor column", false);
  const int bins = d.parameters.histogram_bins;
  if (refs == 0 || refs > 65535 || static_cast<long long>(cols) != static_cast<long long>(bins) + 4)
    r.fail("descriptor size does not match its parameters");
  const std::uint8_t encoding = r.u8();
  if (encoding != histogram_counts_encoding && encoding != f64_encoding) r.fail("unknown descriptor encoding");
  d.pssd.resize(static_cast<Eigen::Index>(refs), static_cast<Eigen::Index>(cols));
  if (encoding == histogram_counts_encoding) {
    r.need(refs * (2 + 2 * cols - 2));
    for (Eigen::Index i = 0; i < d.pssd.rows(); ++i) {
      const std::uint32_t total = r.u16();
      std::uint64_t sum = 0;
      double* row = &d.pssd(i, 0);
      for (int b = 0; b < bins; ++b) {
        const std::uint32_t count = r.u16();
        sum += count;
        row[b] = total > 0 ? static_cast<double>(count) / static_cast<double>(total) : 0.0;
      }
      if (sum != total) r.fail("histogram counts do not add up to their total");
      const double b_max = *std::max_element(row, row + bins), b_min = *std::min_element(row, row + bins);
      row[bins] = b_max;
      row[bins + 1] = b_max - b_min;
      for (int c = bins + 2; c < bins + 4; ++c)
        row[c] = unit_interval(r, r.u24() * internal::descriptor_quantum, "a descriptor value");
    }
  } else {
    r.need(8 * refs * cols);
    for (std::size_t i = 0; i < refs * cols; ++i) d.pssd.data()[i] = unit_interval(r, r.f64(), "a descriptor value");
  }
  const std::size_t pairs = refs * (refs - 1) / 2;
  r.need(3 * ((pairs + 1) / 2));
  std::vector<double> upper(pairs);
  for (std::size_t i = 0; i < pairs; i += 2) {
    const std::uint32_t two = r.u24();
    upper[i] = (two & 0xFFFu) / reference_distance_scale;
    if (i + 1 < pairs) upper[i + 1] = (two >> 12) / reference_distance_scale;
    else if (two >> 12) r.fail("padding of the reference distances not zero");
  }
  d.reference_geodesics = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(refs), static_cast<Eigen::Index>(refs));
  std::size_t next = 0;
  for (Eigen::Index i = 0; i < d.reference_geodesics.rows(); ++i)
    for (Eigen::Index j = i + 1; j < d.reference_geodesics.cols(); ++j)
      d.reference_geodesics(i, j) = d.reference_geodesics(j, i) = upper[next++];
  const std::size_t samples = r.u32();
  d.anchors = r.u32();
  d.critical_points = r.u32();
  if (samples < refs || d.anchors > samples) r.fail("inconsistent sample counts");
  r.need(12 * refs);
  d.number_of_samples = samples;
  d.samples.resize(refs);  // the reference points' positions only
  for (auto& s : d.samples)
    for (double& c : s) c = r.f32();
  d.g_max = r.f64();
  d.area = r.f64();
  const std::size_t k = r.count(8, "eigenvalue", false);
  d.eigenvalues.resize(k);
  for (double& lambda : d.eigenvalues) lambda = r.f64();
  read_fiedler_order(r, d, refs, false);
  if (with_sorted_feature) read_sorted_feature(r, d, refs, cols, false);
  if (!r.at_end()) r.fail("unexpected data after the descriptor");
  // The feature is the PSSD rows in the stored order; the Fiedler vector itself is not stored.
  d.fiedler.block_size = cols;
  d.fiedler.feature.resize(static_cast<Eigen::Index>(refs * cols));
  for (std::size_t k2 = 0; k2 < refs; ++k2)
    for (std::size_t c = 0; c < cols; ++c)
      d.fiedler.feature(static_cast<Eigen::Index>(k2 * cols + c)) =
          d.pssd(static_cast<Eigen::Index>(d.fiedler.order[k2]), static_cast<Eigen::Index>(c));
}

/// The format version in the first 8 bytes of a file of `size` bytes, checked before the
/// checksum, so that a file of another version is reported as such, not as damaged.
std::uint32_t checked_isod_version(const std::string& path, const unsigned char* header, std::size_t size) {
  if (size < 12 || std::memcmp(header, isod_magic, 4) != 0)
    throw Input_error(path + ": not an isomatch descriptor file (.isod)");
  Byte_reader reader(path, header + 4, 4);
  const std::uint32_t version = reader.u32();
  if (version < 1 || version > isod_format_version)
    throw Input_error(path + ": descriptor format version " + std::to_string(version) + ", this isomatch reads versions 1 to " +
                      std::to_string(isod_format_version) + " (extract the descriptor again)");
  return version;
}

}  // namespace

Isod_version isod_layout(std::uint32_t version) {
  return version == 3 || version == static_cast<std::uint32_t>(Isod_version::compact) ? Isod_version::compact
                                                                                      : Isod_version::full;
}

const char* isod_version_name(Isod_version version) {
  return version == Isod_version::compact ? "compact" : "full";
}

void write_descriptor(const std::string& path, const Shape_descriptor& d, Isod_version version) {
  if (version != Isod_version::full && version != Isod_version::compact)
    throw Parameter_error("write_descriptor: .isod layout " + std::to_string(static_cast<std::uint32_t>(version)) +
                          " does not exist (Isod_version::full or Isod_version::compact)");
  if (!d.has_sorted_feature())
    throw Parameter_error("write_descriptor: the descriptor of '" + d.name +
                          "' has no sorted feature of its samples (it was read from a .isod file of format "
                          "version 3 or older, or not made by describe_shape()): extract it again");
  Byte_writer w;
  w.bytes(isod_magic, 4);
  w.u32(static_cast<std::uint32_t>(version));
  w.text(d.name);
  write_parameters(w, d.parameters);
  if (version == Isod_version::full) write_full_layout(w, d);
  else write_compact_layout(w, d);
  boost::crc_32_type crc;
  crc.process_bytes(w.buffer().data(), w.buffer().size());
  w.u32(crc.checksum());
  internal::write_file_atomically(
      path, [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(w.buffer().data()), w.buffer().size()); },
      true);
}

std::uint32_t read_isod_version(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path + ": cannot open the descriptor file");
  unsigned char header[12] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  return checked_isod_version(path, header, static_cast<std::size_t>(in.gcount()));
}

Shape_descriptor read_descriptor(const std::string& path, std::uint32_t* file_version) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path + ": cannot open the descriptor file");
  const std::vector<unsigned char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::uint32_t version = checked_isod_version(path, data.data(), data.size());
  if (file_version) *file_version = version;
  boost::crc_32_type crc;
  crc.process_bytes(data.data(), data.size() - 4);
  Byte_reader tail(path, data.data() + data.size() - 4, 4);
  if (crc.checksum() != tail.u32()) throw Input_error(path + ": corrupted descriptor file (checksum mismatch)");

  // Over the whole file but the checksum, so that the offsets in messages are the file's.
  Byte_reader r(path, data.data(), data.size() - 4);
  r.u32();  // magic
  r.u32();  // version
  Shape_descriptor d;
  d.name = r.text();
  read_parameters(r, version, d.parameters);
  // The layouts' sizes follow from the parameters (a PSSD row has histogram_bins + 4 columns):
  // a parameter out of its range is a corrupted file, refused before any size is derived from it.
  try {
    validate_descriptor_parameters(d.parameters);
  } catch (const Parameter_error& e) {
    r.fail(std::string("a parameter out of its range: ") + e.what());
  }
  // Versions 1 to 3 have no sorted feature: Matching_method::sorted then sorts the PSSDs of the r
  // reference points instead of describing all of Q (descriptor_database.cpp).
  const bool with_sorted_feature = version >= static_cast<std::uint32_t>(Isod_version::full);
  if (isod_layout(version) == Isod_version::compact)
    read_compact_layout(r, d, with_sorted_feature);
  else
    read_full_layout(r, d, with_sorted_feature);
  return d;
}

}  // namespace isomatch
