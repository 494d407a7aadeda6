#include <isomatch/descriptors.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/atomic_file.h>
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

namespace internal {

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
  // (select_anchors() reads no further), the descriptor keeps stored_eigenvalues eigenvalues,
  // a spectral distance takes distance_eigenfunctions.
  const bool spectral_distance = p.distance != Descriptor_distance::geodesic;
  spectrum.number_of_eigenfunctions =
      std::min<int>(std::max({p.number_of_eigenfunctions, stored_eigenvalues, spectral_distance ? p.distance_eigenfunctions : 0}),
                    static_cast<int>(mesh.number_of_vertices()));
  const Esig_options esig = esig_options(p);
  // The eSIG does not depend on the spectrum, and the spectrum's Lanczos iteration is sequential:
  // with TBB the two are computed at once (one core each on two cores; describe michael0 in
  // about the time of the longer one). Neither reads the other's data, so the results are the
  // same bits as one after the other.
  auto compute_spectrum = [&] {
    const Clock::time_point start = Clock::now();
    a.spectrum = laplace_beltrami_spectrum(mesh, spectrum);
    descriptor.timings.spectrum = seconds(start, Clock::now());
  };
  auto compute_esig = [&] {
    const Clock::time_point start = Clock::now();
    a.graph = build_esig(mesh, esig);
    descriptor.timings.esig = seconds(start, Clock::now());
  };
#if defined(ISOMATCH_HAS_TBB)
  tbb::parallel_invoke(compute_spectrum, compute_esig);
#else
  compute_spectrum();
  compute_esig();
#endif
  const Clock::time_point t2 = Clock::now();

  const Sampling_options sampling = sampling_options(p);
  if (p.sampling_strategy == Sampling_strategy::ours)
    a.anchors = select_anchors(mesh, vertex_links(mesh), a.spectrum, a.graph, sampling, critical_point_options(p));
  const Clock::time_point t3 = Clock::now();
  a.samples = sample_shape(mesh, a.graph, a.anchors, sampling);
  const Clock::time_point t4 = Clock::now();

  // The distances among Q that the PSSDs are made of: Q was sampled with geodesic distances
  // in every case, the paper's sampling.
  Eigen::MatrixXd spectral;
  if (spectral_distance) {
    spectral = pairwise_distances(
        internal::spectral_embedding(mesh, a.spectrum, a.graph, a.samples.nodes, spectral_distance_options(p)));
    if (!(spectral.maxCoeff() > 0))
      throw Solver_error("mesh: the " + std::string(enumerator_name(p.distance)) +
                         " distances among the samples are all zero (eigenfunctions constant on the samples)");
  }
  const Eigen::MatrixXd& distances = spectral_distance ? spectral : a.samples.distances;
  const double maximum_distance = spectral_distance ? spectral.maxCoeff() : a.samples.g_max;
  descriptor.pssd = point_statistical_descriptors(a.graph, a.samples, distances, maximum_distance,
                                                  p.number_of_reference_points, p.histogram_bins);
  const Eigen::Index r = descriptor.pssd.rows();
  descriptor.reference_geodesics = distances.topLeftCorner(r, r) / maximum_distance;
  descriptor.fiedler = fiedler_feature(descriptor.pssd, descriptor.reference_geodesics);
  for (node_index node : a.samples.nodes) descriptor.samples.push_back(a.graph.positions[node]);
  descriptor.anchors = a.samples.anchors;
  descriptor.critical_points = a.anchors.critical_points;
  descriptor.g_max = a.samples.g_max;
  descriptor.area = a.spectrum.area;
  descriptor.eigenvalues = a.spectrum.eigenvalues;
  const Clock::time_point t5 = Clock::now();

  descriptor.timings.critical_points = seconds(t2, t3);
  descriptor.timings.sampling = seconds(t3, t4);
  descriptor.timings.descriptors = seconds(t4, t5);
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
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) m_buffer.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) m_buffer.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void f64s(const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) f64(v[i]);
  }
  void text(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::vector<unsigned char>& buffer() { return m_buffer; }

 private:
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
  std::uint32_t u32() {
    need(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(m_data[m_offset++]) << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t(m_data[m_offset++]) << (8 * i);
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    if (!std::isfinite(v)) fail("non-finite value");
    return v;
  }
  /// A count of items of `item_bytes` each that must fit in what is left of the file.
  std::size_t count(std::size_t item_bytes, const char* what) {
    const std::uint64_t n = u64();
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
  read_enumerator<Sampling_strategy, Sampling_strategy::uniform>(r, name, v);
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

}  // namespace

void write_descriptor(const std::string& path, const Shape_descriptor& d) {
  Byte_writer w;
  w.bytes(isod_magic, 4);
  w.u32(isod_format_version);
  w.text(d.name);
  write_parameters(w, d.parameters);
  const std::size_t r = static_cast<std::size_t>(d.pssd.rows()), cols = static_cast<std::size_t>(d.pssd.cols());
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
  boost::crc_32_type crc;
  crc.process_bytes(w.buffer().data(), w.buffer().size());
  w.u32(crc.checksum());
  internal::write_file_atomically(
      path, [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(w.buffer().data()), w.buffer().size()); },
      true);
}

Shape_descriptor read_descriptor(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path + ": cannot open the descriptor file");
  const std::vector<unsigned char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.size() < 12 || std::memcmp(data.data(), isod_magic, 4) != 0)
    throw Input_error(path + ": not an isomatch descriptor file (.isod)");
  Byte_reader header(path, data.data() + 4, 4);
  const std::uint32_t version = header.u32();
  if (version < 1 || version > isod_format_version)
    throw Input_error(path + ": descriptor format version " + std::to_string(version) + ", this isomatch reads versions 1 to " +
                      std::to_string(isod_format_version) + " (extract the descriptor again)");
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
  const Descriptor_parameters& p = d.parameters;
  const std::size_t refs = r.count(8, "reference point");
  const std::size_t cols = r.count(8, "descriptor column");
  if (refs == 0 || static_cast<long long>(cols) != static_cast<long long>(p.histogram_bins) + 4)
    r.fail("descriptor size does not match its parameters");
  if (refs > 0 && cols > (std::size_t(1) << 40) / refs) r.fail("impossible descriptor size");
  r.need(8 * (refs * cols + refs * refs));
  // Every PSSD component and every geodesic divided by g_max lies in [0, 1] by construction; a
  // larger value, even finite, overflows the matching's sums of differences to infinity.
  auto unit_interval = [&r](const char* what) {
    const double v = r.f64();
    if (!(v >= 0 && v <= 1)) r.fail(std::string(what) + " outside [0, 1]");
    return v;
  };
  d.pssd.resize(static_cast<Eigen::Index>(refs), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < refs * cols; ++i) d.pssd.data()[i] = unit_interval("a descriptor value");
  d.reference_geodesics.resize(static_cast<Eigen::Index>(refs), static_cast<Eigen::Index>(refs));
  for (std::size_t i = 0; i < refs * refs; ++i)
    d.reference_geodesics.data()[i] = unit_interval("a normalized reference geodesic distance");
  const std::size_t samples = r.count(24, "sample");
  d.anchors = r.u64();
  d.critical_points = r.u64();
  if (samples < refs || d.anchors > samples) r.fail("inconsistent sample counts");
  d.samples.resize(samples);
  for (auto& s : d.samples)
    for (double& c : s) c = r.f64();
  d.g_max = r.f64();
  d.area = r.f64();
  const std::size_t k = r.count(8, "eigenvalue");
  d.eigenvalues.resize(k);
  for (double& lambda : d.eigenvalues) lambda = r.f64();
  r.need(8 * refs);
  d.fiedler.order.resize(refs);
  std::vector<char> seen(refs, 0);
  for (std::size_t& i : d.fiedler.order) {
    i = r.u64();
    if (i >= refs || seen[i]) r.fail("the Fiedler order is not a permutation");
    seen[i] = 1;
  }
  d.fiedler.algebraic_connectivity = r.f64();
  const double gap = r.f64();
  d.fiedler.fiedler_gap = gap < 0 ? std::numeric_limits<double>::infinity() : gap;
  const std::size_t fiedler_size = r.count(8, "Fiedler vector");
  if (fiedler_size != (refs > 1 ? refs : 0)) r.fail("Fiedler vector size");
  d.fiedler.fiedler_vector.resize(static_cast<Eigen::Index>(fiedler_size));
  for (Eigen::Index i = 0; i < d.fiedler.fiedler_vector.size(); ++i) d.fiedler.fiedler_vector(i) = r.f64();
  d.fiedler.block_size = cols;
  r.need(8 * refs * cols);
  d.fiedler.feature.resize(static_cast<Eigen::Index>(refs * cols));
  for (std::size_t i = 0; i < refs * cols; ++i) d.fiedler.feature(static_cast<Eigen::Index>(i)) = r.f64();
  if (!r.at_end()) r.fail("unexpected data after the descriptor");
  // The stored feature must be the PSSD rows in the stored order.
  for (std::size_t k2 = 0; k2 < refs; ++k2)
    for (std::size_t c = 0; c < cols; ++c)
      if (d.fiedler.feature(static_cast<Eigen::Index>(k2 * cols + c)) !=
          d.pssd(static_cast<Eigen::Index>(d.fiedler.order[k2]), static_cast<Eigen::Index>(c)))
        r.fail("the Fiedler feature does not match the descriptors");
  return d;
}

}  // namespace isomatch
