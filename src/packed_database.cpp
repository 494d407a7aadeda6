#include <isomatch/packed_database.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/l1_kernels.h>
#include <isomatch/internal/parallel_for.h>

#include <boost/crc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <numeric>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace isomatch {
namespace {

// ----- layout (doc/packed_format.md) -----

constexpr char magic[8] = {'I', 'S', 'O', 'M', 'P', 'A', 'C', 'K'};
constexpr std::size_t header_bytes = 256;
constexpr std::size_t alignment = 64;
/// Lengths of the spectrum section a file may have: ShapeDNA's 10 values (format 1 had exactly
/// those) up to the 20 of weyl_spectrum().
constexpr std::size_t shortest_spectrum = static_cast<std::size_t>(stored_eigenvalues) - 1;
constexpr std::size_t longest_spectrum = static_cast<std::size_t>(weyl_spectrum_eigenvalues) - 1;
constexpr double fixed_point_scale = 65535.;

// Byte offsets of the header fields.
enum Header_field : std::size_t {
  field_version = 8,           // u32
  field_header_bytes = 12,     // u32
  field_count = 16,            // u64
  field_references = 24,       // u32
  field_block_size = 28,       // u32
  field_stride = 32,           // u32
  field_spectrum_length = 36,  // u32
  field_parameters = 40,       // u64 offset, u64 bytes
  field_fiedler_rows = 56,     // u64 offset
  field_fiedler_sums = 64,     // u64 offset
  field_spectrum = 72,         // u64 offset
  field_pssd = 80,             // u64 offset
  field_name_offsets = 88,     // u64 offset
  field_names = 96,            // u64 offset, u64 bytes
  field_file_bytes = 112,      // u64
  field_data_checksum = 120,   // u64
  field_header_crc = 252       // u32, CRC-32 of bytes 0..251
};

std::size_t round_up(std::size_t n, std::size_t multiple) { return (n + multiple - 1) / multiple * multiple; }

/// Offsets of the sections of a file of `count` shapes (names excluded: their size is known at
/// the end only).
struct Layout {
  std::size_t count = 0, references = 0, block_size = 0, stride = 0, spectrum_length = 0;
  std::size_t parameters = 0, parameters_bytes = 0;
  std::size_t fiedler_rows = 0, fiedler_sums = 0, spectrum = 0, pssd = 0, name_offsets = 0, names = 0;

  Layout() = default;
  Layout(std::size_t count_, std::size_t references_, std::size_t block_size_, std::size_t spectrum_length_,
         std::size_t parameters_bytes_)
      : count(count_), references(references_), block_size(block_size_),
        stride(round_up(references_ * block_size_, 32)), spectrum_length(spectrum_length_), parameters(header_bytes),
        parameters_bytes(parameters_bytes_) {
    fiedler_rows = round_up(parameters + parameters_bytes, alignment);
    fiedler_sums = round_up(fiedler_rows + count * stride * sizeof(std::uint16_t), alignment);
    spectrum = round_up(fiedler_sums + count * sizeof(std::uint64_t), alignment);
    pssd = round_up(spectrum + count * spectrum_length * sizeof(double), alignment);
    name_offsets = round_up(pssd + count * references * block_size * sizeof(std::uint32_t), alignment);
    names = round_up(name_offsets + (count + 1) * sizeof(std::uint64_t), alignment);
  }
  std::size_t file_bytes(std::size_t names_bytes) const { return round_up(names + names_bytes, alignment); }
};

template <typename T>
void put(unsigned char* header, std::size_t offset, T value) {
  std::memcpy(header + offset, &value, sizeof(T));  // the library targets little-endian x86-64 and arm64
}

template <typename T>
T get(const unsigned char* header, std::size_t offset) {
  T value;
  std::memcpy(&value, header + offset, sizeof(T));
  return value;
}

std::uint32_t header_crc(const unsigned char* header) {
  boost::crc_32_type crc;
  crc.process_bytes(header, field_header_crc);
  return crc.checksum();
}

/// A checksum of the data (the bytes after the header, a multiple of 64 of them): four
/// independent multiply-xor lanes over 64-bit words, so that it runs at memory speed where a
/// byte-wise CRC-32 would take half a minute for a million shapes.
std::uint64_t data_checksum(const unsigned char* data, std::size_t bytes) {
  std::uint64_t lanes[4] = {0x243f6a8885a308d3u, 0x13198a2e03707344u, 0xa4093822299f31d0u, 0x082efa98ec4e6c89u};
  constexpr std::uint64_t multiplier = 0x9e3779b97f4a7c15u;
  for (std::size_t k = 0; k + 32 <= bytes; k += 32)
    for (int lane = 0; lane < 4; ++lane) {
      std::uint64_t word;
      std::memcpy(&word, data + k + 8 * static_cast<std::size_t>(lane), 8);
      lanes[lane] = ((lanes[lane] ^ word) * multiplier) ^ (lanes[lane] >> 29);
    }
  std::uint64_t h = bytes;
  for (std::uint64_t lane : lanes) h = ((h ^ lane) * multiplier) ^ (h >> 31);
  return h;
}

std::uint16_t fixed_point(double value, const std::string& what) {
  // The slack and the rounding of Feature_storage::uint16 (matching.cpp), so that the rows are
  // those of a Fiedler_database.
  if (!(value >= -1e-9 && value <= 1. + 1e-9)) throw Parameter_error(what + ": an FV feature value outside [0, 1]");
  return static_cast<std::uint16_t>(std::clamp(value, 0., 1.) * fixed_point_scale + 0.5);
}

void write_at(int file, const std::string& path, const void* data, std::size_t bytes, std::size_t offset) {
  const auto* p = static_cast<const unsigned char*>(data);
  while (bytes > 0) {
    const ssize_t written = ::pwrite(file, p, bytes, static_cast<off_t>(offset));
    if (written <= 0) throw Input_error(path + ": writing failed (disk full?)");
    p += written;
    bytes -= static_cast<std::size_t>(written);
    offset += static_cast<std::size_t>(written);
  }
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Descriptor_matrix quantized_pssd(const Descriptor_matrix& pssd) {
  Descriptor_matrix result(pssd.rows(), pssd.cols());
  for (Eigen::Index i = 0; i < pssd.size(); ++i) {
    const double value = pssd.data()[i];
    if (!(value >= 0. && value <= 1.)) throw Parameter_error("quantized_pssd: a PSSD entry outside [0, 1]");
    // nearbyint: to nearest, ties to even, as the integer BGM rounds (internal::descriptor_quantum)
    result.data()[i] = std::nearbyint(value / internal::descriptor_quantum) * internal::descriptor_quantum;
  }
  return result;
}

// ---------------------------------------------------------------------------------------------
// Packed_database_writer
// ---------------------------------------------------------------------------------------------

struct Packed_database_writer::State {
  std::string path, temporary;
  Descriptor_parameters parameters;
  std::string parameters_text;
  Layout layout;
  int file = -1;
  std::size_t added = 0;
  std::vector<std::uint64_t> sums;
  std::vector<double> spectrum;
  std::vector<std::uint64_t> name_offsets{0};
  std::string names;
  std::vector<std::uint16_t> row;
  std::vector<std::uint32_t> pssd;
  bool finished = false;
};

Packed_database_writer::Packed_database_writer(const std::string& path, const Descriptor_parameters& parameters,
                                               std::size_t references, std::size_t count)
    : m_state(std::make_unique<State>()) {
  if (references == 0 || count == 0)
    throw Parameter_error(path + ": a packed database needs at least 1 shape and 1 reference point");
  State& s = *m_state;
  s.path = path;
  s.parameters = parameters;
  s.parameters_text = parameters.to_string();
  // Every descriptor with these parameters stores the same eigenvalues (area_scaled_eigenvalues()).
  const std::size_t spectrum_length =
      static_cast<std::size_t>(std::min(eigenvalues_stored(parameters), weyl_spectrum_eigenvalues)) - 1;
  s.layout = Layout(count, references, static_cast<std::size_t>(parameters.histogram_bins) + 4, spectrum_length,
                    s.parameters_text.size());
  s.temporary = path + ".tmp." + std::to_string(::getpid());
  s.file = ::open(s.temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (s.file < 0) throw Input_error(path + ": cannot create the file (is its folder writable?)");
  s.sums.reserve(count);
  s.spectrum.reserve(count * spectrum_length);
  s.name_offsets.reserve(count + 1);
  s.row.resize(s.layout.stride);
  s.pssd.resize(references * s.layout.block_size);
}

Packed_database_writer::~Packed_database_writer() {
  if (m_state && !m_state->finished) {
    if (m_state->file >= 0) ::close(m_state->file);
    std::remove(m_state->temporary.c_str());
  }
}

void Packed_database_writer::add(const Shape_descriptor& descriptor) {
  if (descriptor.parameters != m_state->parameters)
    throw Parameter_error(m_state->path + ": the descriptor of '" + descriptor.name + "' was made with\n  " +
                          descriptor.parameters.to_string() + "\nbut the packed database holds descriptors made with\n  " +
                          m_state->parameters_text);
  add(descriptor.name, descriptor.pssd, descriptor.fiedler.feature, area_scaled_eigenvalues(descriptor));
}

void Packed_database_writer::add(const std::string& name, const Descriptor_matrix& pssd, const Eigen::VectorXd& feature,
                                 const Eigen::VectorXd& scaled_eigenvalues) {
  State& s = *m_state;
  const Layout& layout = s.layout;
  const std::string what = s.path + ": shape '" + name + "'";
  if (s.added == layout.count)
    throw Parameter_error(s.path + ": more shapes than the " + std::to_string(layout.count) + " announced");
  if (!Descriptor_database::is_valid_name(name)) throw Parameter_error(what + ": not a valid shape name");
  if (static_cast<std::size_t>(pssd.rows()) != layout.references ||
      static_cast<std::size_t>(pssd.cols()) != layout.block_size ||
      static_cast<std::size_t>(feature.size()) != layout.references * layout.block_size ||
      static_cast<std::size_t>(scaled_eigenvalues.size()) != layout.spectrum_length)
    throw Parameter_error(what + ": " + std::to_string(pssd.rows()) + " x " + std::to_string(pssd.cols()) +
                          " PSSDs, a feature of " + std::to_string(feature.size()) + " values and " +
                          std::to_string(scaled_eigenvalues.size()) + " eigenvalues; the database holds " +
                          std::to_string(layout.references) + " x " + std::to_string(layout.block_size) +
                          " PSSDs and " + std::to_string(layout.spectrum_length) + " eigenvalues");
  std::uint64_t sum = 0;
  for (std::size_t k = 0; k < layout.references * layout.block_size; ++k) {
    s.row[k] = fixed_point(feature(static_cast<Eigen::Index>(k)), what);
    sum += s.row[k];
  }
  std::fill(s.row.begin() + static_cast<std::ptrdiff_t>(layout.references * layout.block_size), s.row.end(), 0);
  for (Eigen::Index k = 0; k < pssd.size(); ++k) {
    const double value = pssd.data()[k];
    if (!(value >= 0. && value <= 1.)) throw Parameter_error(what + ": a PSSD entry outside [0, 1]");
    s.pssd[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(std::nearbyint(value / internal::descriptor_quantum));
  }
  for (Eigen::Index k = 0; k < scaled_eigenvalues.size(); ++k)
    if (!std::isfinite(scaled_eigenvalues(k))) throw Parameter_error(what + ": an eigenvalue is NaN or infinite");

  const std::size_t k = s.added;
  write_at(s.file, s.path, s.row.data(), layout.stride * sizeof(std::uint16_t),
           layout.fiedler_rows + k * layout.stride * sizeof(std::uint16_t));
  write_at(s.file, s.path, s.pssd.data(), s.pssd.size() * sizeof(std::uint32_t),
           layout.pssd + k * s.pssd.size() * sizeof(std::uint32_t));
  s.sums.push_back(sum);
  s.spectrum.insert(s.spectrum.end(), scaled_eigenvalues.data(), scaled_eigenvalues.data() + scaled_eigenvalues.size());
  s.names += name;
  s.name_offsets.push_back(s.names.size());
  ++s.added;
}

void Packed_database_writer::finish() {
  State& s = *m_state;
  const Layout& layout = s.layout;
  if (s.finished) return;
  if (s.added != layout.count)
    throw Parameter_error(s.path + ": " + std::to_string(s.added) + " shapes added of the " +
                          std::to_string(layout.count) + " announced");
  const std::size_t file_bytes = layout.file_bytes(s.names.size());
  write_at(s.file, s.path, s.parameters_text.data(), s.parameters_text.size(), layout.parameters);
  write_at(s.file, s.path, s.sums.data(), s.sums.size() * sizeof(std::uint64_t), layout.fiedler_sums);
  write_at(s.file, s.path, s.spectrum.data(), s.spectrum.size() * sizeof(double), layout.spectrum);
  write_at(s.file, s.path, s.name_offsets.data(), s.name_offsets.size() * sizeof(std::uint64_t), layout.name_offsets);
  write_at(s.file, s.path, s.names.data(), s.names.size(), layout.names);
  if (::ftruncate(s.file, static_cast<off_t>(file_bytes)) != 0) throw Input_error(s.path + ": writing failed (disk full?)");

  // The checksum is computed over the file as written, mapped back, so that it covers the
  // padding between the sections too.
  std::uint64_t checksum = 0;
  {
    const int reader = ::open(s.temporary.c_str(), O_RDONLY | O_CLOEXEC);
    if (reader < 0) throw Input_error(s.path + ": cannot read back the file");
    void* map = ::mmap(nullptr, file_bytes, PROT_READ, MAP_SHARED, reader, 0);
    ::close(reader);
    if (map == MAP_FAILED) throw Input_error(s.path + ": cannot map the file");
    checksum = data_checksum(static_cast<const unsigned char*>(map) + header_bytes, file_bytes - header_bytes);
    ::munmap(map, file_bytes);
  }
  unsigned char header[header_bytes] = {};
  std::memcpy(header, magic, sizeof magic);
  put<std::uint32_t>(header, field_version, Packed_database::format_version);
  put<std::uint32_t>(header, field_header_bytes, header_bytes);
  put<std::uint64_t>(header, field_count, layout.count);
  put<std::uint32_t>(header, field_references, static_cast<std::uint32_t>(layout.references));
  put<std::uint32_t>(header, field_block_size, static_cast<std::uint32_t>(layout.block_size));
  put<std::uint32_t>(header, field_stride, static_cast<std::uint32_t>(layout.stride));
  put<std::uint32_t>(header, field_spectrum_length, static_cast<std::uint32_t>(layout.spectrum_length));
  put<std::uint64_t>(header, field_parameters, layout.parameters);
  put<std::uint64_t>(header, field_parameters + 8, layout.parameters_bytes);
  put<std::uint64_t>(header, field_fiedler_rows, layout.fiedler_rows);
  put<std::uint64_t>(header, field_fiedler_sums, layout.fiedler_sums);
  put<std::uint64_t>(header, field_spectrum, layout.spectrum);
  put<std::uint64_t>(header, field_pssd, layout.pssd);
  put<std::uint64_t>(header, field_name_offsets, layout.name_offsets);
  put<std::uint64_t>(header, field_names, layout.names);
  put<std::uint64_t>(header, field_names + 8, s.names.size());
  put<std::uint64_t>(header, field_file_bytes, file_bytes);
  put<std::uint64_t>(header, field_data_checksum, checksum);
  put<std::uint32_t>(header, field_header_crc, header_crc(header));
  write_at(s.file, s.path, header, header_bytes, 0);
  if (::close(s.file) != 0) {
    s.file = -1;
    throw Input_error(s.path + ": writing failed (disk full?)");
  }
  s.file = -1;
  if (std::rename(s.temporary.c_str(), s.path.c_str()) != 0) throw Input_error(s.path + ": cannot replace the file");
  s.finished = true;
}

// ---------------------------------------------------------------------------------------------
// Packed_database
// ---------------------------------------------------------------------------------------------

struct Packed_database::State {
  std::string path;
  Descriptor_parameters parameters;
  Layout layout;
  const unsigned char* map = nullptr;
  std::size_t bytes = 0;
  std::uint64_t checksum = 0;

  ~State() {
    if (map) ::munmap(const_cast<unsigned char*>(map), bytes);
  }
  const std::uint64_t* name_offsets() const {
    return reinterpret_cast<const std::uint64_t*>(map + layout.name_offsets);
  }
};

Packed_database::Packed_database(std::unique_ptr<State> state) : m_state(std::move(state)) {}
Packed_database::Packed_database(Packed_database&&) noexcept = default;
Packed_database& Packed_database::operator=(Packed_database&&) noexcept = default;
Packed_database::~Packed_database() = default;

Packed_database Packed_database::open(const std::string& path) {
  auto state = std::make_unique<State>();
  state->path = path;
  const int file = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (file < 0) throw Input_error(path + ": cannot open the packed database");
  struct stat status {};
  if (::fstat(file, &status) != 0 || !S_ISREG(status.st_mode)) {
    ::close(file);
    throw Input_error(path + ": not a regular file");
  }
  const auto bytes = static_cast<std::size_t>(status.st_size);
  if (bytes < header_bytes) {
    ::close(file);
    throw Input_error(path + ": not a packed database (" + std::to_string(bytes) + " bytes, shorter than the header)");
  }
  void* map = ::mmap(nullptr, bytes, PROT_READ, MAP_SHARED, file, 0);
  ::close(file);
  if (map == MAP_FAILED) throw Input_error(path + ": cannot map the packed database");
  state->map = static_cast<const unsigned char*>(map);
  state->bytes = bytes;
  const unsigned char* h = state->map;

  if (std::memcmp(h, magic, sizeof magic) != 0) throw Input_error(path + ": not a packed database (no ISOMPACK magic)");
  if (get<std::uint32_t>(h, field_header_crc) != header_crc(h))
    throw Input_error(path + ": corrupted packed database (header checksum mismatch)");
  const std::uint32_t version = get<std::uint32_t>(h, field_version);
  if (version != 1 && version != format_version)
    throw Input_error(path + ": packed database format " + std::to_string(version) + ", this isomatch reads formats 1 and " +
                      std::to_string(format_version));
  const std::size_t count = get<std::uint64_t>(h, field_count);
  const std::size_t references = get<std::uint32_t>(h, field_references);
  const std::size_t block_size = get<std::uint32_t>(h, field_block_size);
  const std::size_t parameters_bytes = get<std::uint64_t>(h, field_parameters + 8);
  const std::size_t names_bytes = get<std::uint64_t>(h, field_names + 8);
  const std::size_t spectrum_length = get<std::uint32_t>(h, field_spectrum_length);
  // Bounds first, so that the layout's arithmetic cannot overflow. Format 1 held ShapeDNA's 10
  // values only, in the same place.
  if (count == 0 || count > (std::size_t(1) << 40) || references == 0 || references > 100000 || block_size == 0 ||
      block_size > 100000 || parameters_bytes > 100000 || names_bytes > bytes ||
      get<std::uint32_t>(h, field_header_bytes) != header_bytes || spectrum_length < shortest_spectrum ||
      spectrum_length > (version == 1 ? shortest_spectrum : longest_spectrum))
    throw Input_error(path + ": corrupted packed database (impossible sizes in the header)");
  const Layout layout(count, references, block_size, spectrum_length, parameters_bytes);
  if (get<std::uint32_t>(h, field_stride) != layout.stride ||
      get<std::uint64_t>(h, field_parameters) != layout.parameters ||
      get<std::uint64_t>(h, field_fiedler_rows) != layout.fiedler_rows ||
      get<std::uint64_t>(h, field_fiedler_sums) != layout.fiedler_sums ||
      get<std::uint64_t>(h, field_spectrum) != layout.spectrum || get<std::uint64_t>(h, field_pssd) != layout.pssd ||
      get<std::uint64_t>(h, field_name_offsets) != layout.name_offsets ||
      get<std::uint64_t>(h, field_names) != layout.names)
    throw Input_error(path + ": corrupted packed database (section offsets do not follow from the sizes)");
  const std::size_t expected = layout.file_bytes(names_bytes);
  if (get<std::uint64_t>(h, field_file_bytes) != expected || bytes != expected)
    throw Input_error(path + ": truncated or damaged packed database (" + std::to_string(bytes) + " bytes, the header says " +
                      std::to_string(expected) + ")");
  state->layout = layout;
  state->checksum = get<std::uint64_t>(h, field_data_checksum);
  const std::uint64_t* offsets = state->name_offsets();
  if (offsets[0] != 0 || offsets[count] != names_bytes)
    throw Input_error(path + ": corrupted packed database (table of names)");
  for (std::size_t k = 0; k < count; ++k)
    if (offsets[k + 1] <= offsets[k] || offsets[k + 1] - offsets[k] > 200)
      throw Input_error(path + ": corrupted packed database (table of names, shape " + std::to_string(k) + ")");
  try {
    state->parameters = parse_descriptor_parameters(
        std::string(reinterpret_cast<const char*>(h + layout.parameters), parameters_bytes), path);
  } catch (const Error& e) {
    throw Input_error(path + ": corrupted packed database (parameters: " + e.what() + ")");
  }
  if (static_cast<std::size_t>(state->parameters.histogram_bins) + 4 != block_size)
    throw Input_error(path + ": corrupted packed database (PSSD length against the parameters)");
  return Packed_database(std::move(state));
}

void Packed_database::verify() const {
  const State& s = *m_state;
  if (data_checksum(s.map + header_bytes, s.bytes - header_bytes) != s.checksum)
    throw Input_error(s.path + ": corrupted packed database (data checksum mismatch)");
}

const std::string& Packed_database::path() const { return m_state->path; }
const Descriptor_parameters& Packed_database::parameters() const { return m_state->parameters; }
std::size_t Packed_database::size() const { return m_state->layout.count; }
std::size_t Packed_database::references() const { return m_state->layout.references; }
std::size_t Packed_database::block_size() const { return m_state->layout.block_size; }
std::size_t Packed_database::mapped_bytes() const { return m_state->bytes; }

std::string Packed_database::name(std::size_t k) const {
  const std::uint64_t* offsets = m_state->name_offsets();
  return std::string(reinterpret_cast<const char*>(m_state->map + m_state->layout.names + offsets[k]),
                     offsets[k + 1] - offsets[k]);
}

Descriptor_matrix Packed_database::pssd(std::size_t k) const {
  const Layout& layout = m_state->layout;
  const std::size_t values = layout.references * layout.block_size;
  const auto* stored = reinterpret_cast<const std::uint32_t*>(m_state->map + layout.pssd) + k * values;
  Descriptor_matrix result(static_cast<Eigen::Index>(layout.references), static_cast<Eigen::Index>(layout.block_size));
  for (std::size_t i = 0; i < values; ++i) result.data()[i] = static_cast<double>(stored[i]) * internal::descriptor_quantum;
  return result;
}

namespace {
/// Shape k's area-scaled eigenvalues where the file holds them.
Eigen::Map<const Eigen::VectorXd> stored_spectrum(const unsigned char* map, const Layout& layout, std::size_t k) {
  const auto* stored = reinterpret_cast<const double*>(map + layout.spectrum) + k * layout.spectrum_length;
  return Eigen::Map<const Eigen::VectorXd>(stored, static_cast<Eigen::Index>(layout.spectrum_length));
}
}  // namespace

Eigen::VectorXd Packed_database::area_scaled_eigenvalues(std::size_t k) const {
  return stored_spectrum(m_state->map, m_state->layout, k);
}

Eigen::VectorXd Packed_database::shape_dna(std::size_t k) const {
  return area_scaled_eigenvalues(k).head(stored_eigenvalues - 1);
}

Eigen::VectorXd Packed_database::weyl_spectrum(std::size_t k) const {
  // From the mapped values, without a copy: the prefilter of a two-stage search calls this for
  // every shape.
  return isomatch::weyl_spectrum(stored_spectrum(m_state->map, m_state->layout, k));
}

Fiedler_rows_view Packed_database::fiedler_rows() const {
  const Layout& layout = m_state->layout;
  return {layout.references * layout.block_size, layout.block_size, layout.stride, layout.count,
          reinterpret_cast<const std::uint16_t*>(m_state->map + layout.fiedler_rows),
          reinterpret_cast<const std::uint64_t*>(m_state->map + layout.fiedler_sums)};
}

// ---------------------------------------------------------------------------------------------
// Search
// ---------------------------------------------------------------------------------------------

std::vector<Ranked_shape> rank_packed_database(const Shape_descriptor& query, const Packed_database& database,
                                               Matching_method method, const Search_options& search, unsigned threads,
                                               Search_timings* timings) {
  if (search.candidates == 0) throw Parameter_error("the two-stage search needs at least 1 candidate, got 0");
  if (method == Matching_method::sorted)
    throw Parameter_error(database.path() + ": a packed database holds no sorted features; search it by bgm, fv, "
                          "shapedna or combined, or the descriptor database by sorted");
  if (query.parameters != database.parameters())
    throw Input_error(database.path() + ": the query '" + query.name + "' was made with\n  " +
                      query.parameters.to_string() + "\nbut the packed database holds descriptors made with\n  " +
                      database.parameters().to_string());
  const std::size_t r = database.references();
  if (query.number_of_references() != r)
    throw Input_error(database.path() + ": the query '" + query.name + "' has " +
                      std::to_string(query.number_of_references()) + " reference points, the packed database's shapes " +
                      std::to_string(r));
  const std::size_t n = database.size();
  const bool two_stage = is_two_stage_search(method, search, n);
  const Eigen::VectorXd query_dna =
      method == Matching_method::shape_dna ? shape_dna(query) : Eigen::VectorXd();
  const Eigen::VectorXd query_spectrum =
      method == Matching_method::combined || two_stage ? weyl_spectrum(query) : Eigen::VectorXd();
  auto dna_distance = [&](std::size_t k) { return (database.shape_dna(k) - query_dna).norm(); };
  auto spectrum_distance = [&](std::size_t k) { return weyl_spectrum_distance(database.weyl_spectrum(k), query_spectrum); };
  const Descriptor_matrix query_pssd = quantized_pssd(query.pssd);
  auto exact = [&](std::size_t k) {
    const double bgm = bipartite_matching_dissimilarity(query_pssd, database.pssd(k)).dissimilarity;
    return method == Matching_method::bipartite ? bgm : combined_dissimilarity(bgm, r, spectrum_distance(k));
  };

  const auto start = std::chrono::steady_clock::now();
  std::vector<double> values(n);
  std::vector<std::size_t> ranked;  // the positions the result holds
  if (method == Matching_method::fiedler || two_stage) {
    fiedler_scan(query.fiedler, database.fiedler_rows(), values.data(), threads);
    if (two_stage)  // the prefilter of bgm and combined, that of rank_database()
      for (std::size_t k = 0; k < n; ++k) values[k] = combined_dissimilarity(values[k], r, spectrum_distance(k));
  } else if (method == Matching_method::shape_dna) {
    for (std::size_t k = 0; k < n; ++k) values[k] = dna_distance(k);
  }
  if (two_stage) ranked = smallest_positions(values, search.candidates);
  const double prefilter_seconds = seconds_since(start);

  const auto exact_start = std::chrono::steady_clock::now();
  if (!two_stage && method != Matching_method::fiedler && method != Matching_method::shape_dna)
    internal::parallel_for(n, threads, [&](std::size_t k) { values[k] = exact(k); });
  if (!two_stage) {
    ranked.resize(n);
    std::iota(ranked.begin(), ranked.end(), std::size_t(0));
  }
  std::vector<Ranked_shape> ranking(ranked.size());
  internal::parallel_for(ranked.size(), threads, [&](std::size_t m) {
    const std::size_t k = ranked[m];
    ranking[m] = {database.name(k), two_stage ? exact(k) : values[k], k};
  });
  std::sort(ranking.begin(), ranking.end(), [](const Ranked_shape& a, const Ranked_shape& b) {
    return a.dissimilarity < b.dissimilarity || (a.dissimilarity == b.dissimilarity && a.index < b.index);
  });
  if (timings) *timings = {prefilter_seconds, seconds_since(exact_start)};
  return ranking;
}

}  // namespace isomatch
