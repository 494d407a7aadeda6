// What the readers share: the whole, decompressed content of a file, and the soup of a CGAL reader.
#include <isomatch/internal/mesh_readers.h>

#include <boost/iostreams/copy.hpp>
#include <boost/iostreams/filter/gzip.hpp>
#include <boost/iostreams/filter/lzma.hpp>
#include <boost/iostreams/filtering_stream.hpp>

#include <isomatch/threads.h>

#include <lzma.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace isomatch {
namespace internal {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char lower, char c) { return std::tolower(static_cast<unsigned char>(c)) == lower; });
}

std::string strip_compression_suffix(const std::string& path) {
  for (const char* suffix : {".xz", ".gz"})
    if (ends_with(path, suffix)) return path.substr(0, path.size() - std::strlen(suffix));
  return path;
}

namespace {
enum class Compression { none, xz, gzip };
const unsigned char xz_magic[6] = {0xFD, '7', 'z', 'X', 'Z', 0x00};
}  // namespace

std::string read_raw_file(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) throw Input_error(path + ": no such file");
  if (S_ISDIR(info.st_mode)) throw Input_error(path + ": is a directory, not a mesh file");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Input_error(path + ": cannot open the file for reading");
  std::string raw((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw Input_error(path + ": read error");
  if (raw.empty()) throw Input_error(path + ": the file is empty");
  return raw;
}

std::string decompressed_content(const std::string& path, std::string raw) {
  Compression compression = Compression::none;
  if (raw.size() >= 6 && std::memcmp(raw.data(), xz_magic, 6) == 0) compression = Compression::xz;
  else if (raw.size() >= 2 && static_cast<unsigned char>(raw[0]) == 0x1F &&
           static_cast<unsigned char>(raw[1]) == 0x8B)
    compression = Compression::gzip;
  else if (ends_with(path, ".xz") || ends_with(path, ".gz"))
    throw Input_error(path + ": not a valid " + (ends_with(path, ".xz") ? "xz" : "gzip") +
                      " stream (bad magic bytes)");
  if (compression == Compression::none) return raw;

  std::istringstream compressed(raw, std::ios::binary);
  boost::iostreams::filtering_istream in;
  if (compression == Compression::xz) in.push(boost::iostreams::lzma_decompressor());
  else in.push(boost::iostreams::gzip_decompressor());
  in.push(compressed);
  std::ostringstream out(std::ios::binary);
  try {
    boost::iostreams::copy(in, out);
  } catch (const std::exception& e) {
    throw Input_error(path + ": corrupted or truncated " +
                      std::string(compression == Compression::xz ? "xz" : "gzip") + " data (" + e.what() + ")");
  }
  std::string content = out.str();
  if (content.empty()) throw Input_error(path + ": the compressed file holds no data");
  return content;
}

std::string read_file_content(const std::string& path) { return decompressed_content(path, read_raw_file(path)); }

namespace {

/// The decompressed size that the index of `raw`, an xz file, records, if the file is one
/// stream (the index describes the last stream only) and the size is plausible: a damaged or
/// forged index must not make the reader allocate terabytes (xz's -9 reaches about 1:7 on
/// text meshes; 1:64 is far beyond). 0 when unknown: the file is then read as before.
std::size_t xz_decompressed_size(const std::string& raw) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(raw.data());
  if (raw.size() < 2 * LZMA_STREAM_HEADER_SIZE) return 0;
  lzma_stream_flags header, footer;
  if (lzma_stream_header_decode(&header, bytes) != LZMA_OK) return 0;
  if (lzma_stream_footer_decode(&footer, bytes + raw.size() - LZMA_STREAM_HEADER_SIZE) != LZMA_OK) return 0;
  if (footer.backward_size > raw.size() - 2 * LZMA_STREAM_HEADER_SIZE) return 0;
  lzma_index* index = nullptr;
  std::uint64_t memory_limit = std::uint64_t(64) << 20;
  std::size_t position = 0;
  if (lzma_index_buffer_decode(&index, &memory_limit, nullptr,
                               bytes + raw.size() - LZMA_STREAM_HEADER_SIZE - footer.backward_size, &position,
                               footer.backward_size) != LZMA_OK)
    return 0;
  const bool one_stream = lzma_index_file_size(index) == raw.size();
  const std::uint64_t size = lzma_index_uncompressed_size(index);
  lzma_index_end(index, nullptr);
  if (!one_stream || size == 0 || size > 64 * std::uint64_t(raw.size()) + (std::uint64_t(1) << 20)) return 0;
  return static_cast<std::size_t>(size);
}

std::string lzma_error_text(lzma_ret result) {
  switch (result) {
    case LZMA_MEM_ERROR: return "out of memory";
    case LZMA_FORMAT_ERROR: return "not in the xz format";
    case LZMA_OPTIONS_ERROR: return "unsupported compression options";
    case LZMA_DATA_ERROR: return "the compressed data is corrupt";
    case LZMA_BUF_ERROR: return "the compressed data is truncated";
    case LZMA_UNSUPPORTED_CHECK: return "unsupported integrity check";
    default: return "liblzma error " + std::to_string(static_cast<int>(result));
  }
}

}  // namespace

std::unique_ptr<Streamed_content> Streamed_content::start(const std::string& path, std::string& raw) {
  if (all_cores() < 2 || raw.size() < 6 || std::memcmp(raw.data(), xz_magic, 6) != 0) return nullptr;
  const std::size_t size = xz_decompressed_size(raw);
  if (size == 0) return nullptr;
  return std::unique_ptr<Streamed_content>(new Streamed_content(path, std::move(raw), size));
}

Streamed_content::Streamed_content(const std::string& path, std::string raw, std::size_t size)
    : m_path(path), m_raw(std::move(raw)), m_data(new char[size]), m_size(size) {
  m_thread = std::thread([this] { decompress(); });
}

Streamed_content::~Streamed_content() {
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_cancelled = true;
  }
  m_thread.join();
}

void Streamed_content::decompress() {
  lzma_stream stream = LZMA_STREAM_INIT;
  lzma_ret result = lzma_stream_decoder(&stream, UINT64_MAX, 0);
  stream.next_in = reinterpret_cast<const std::uint8_t*>(m_raw.data());
  stream.avail_in = m_raw.size();
  auto* out = reinterpret_cast<std::uint8_t*>(m_data.get());
  std::size_t produced = 0, published = 0;
  std::uint8_t beyond = 0;  // where a stream longer than its index says would write
  // Chunks of 64 kB, each published up to its last white space (about 27 wake-ups on cat7).
  constexpr std::size_t chunk = std::size_t(64) << 10;
  while (result == LZMA_OK) {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      if (m_cancelled) break;
    }
    const std::size_t room = std::min(chunk, m_size - produced);
    stream.next_out = room > 0 ? out + produced : &beyond;
    stream.avail_out = room > 0 ? room : 1;
    result = lzma_code(&stream, LZMA_FINISH);
    if (room == 0) {
      // All declared bytes are out; what is left is the stream's checks (a full output buffer
      // had stopped the last call before them), or data the index does not declare.
      if (stream.avail_out == 0) break;
      continue;
    }
    produced += room - stream.avail_out;
    std::size_t readable = produced;
    if (produced < m_size)
      while (readable > published && !is_space(m_data[readable - 1])) --readable;
    if (readable == published) continue;  // no white space in this chunk: a token may go on
    published = readable;
    std::lock_guard<std::mutex> lock(m_mutex);
    m_readable = published;
    m_progress.notify_all();
  }
  lzma_end(&stream);
  std::lock_guard<std::mutex> lock(m_mutex);
  if (!m_cancelled && (result != LZMA_STREAM_END || produced != m_size)) {
    const std::string why = result == LZMA_STREAM_END || result == LZMA_OK
                                ? "the data does not match the size in its index"
                                : lzma_error_text(result);
    m_error = std::make_exception_ptr(Input_error(m_path + ": corrupted or truncated xz data (" + why + ")"));
  }
  m_done = true;
  m_progress.notify_all();
}

std::size_t Streamed_content::readable_beyond(std::size_t position) {
  std::unique_lock<std::mutex> lock(m_mutex);
  m_progress.wait(lock, [&] { return m_readable > position || m_readable == m_size || m_done; });
  if (m_error) std::rethrow_exception(m_error);
  return m_readable;
}

void Streamed_content::finish() {
  std::unique_lock<std::mutex> lock(m_mutex);
  m_progress.wait(lock, [&] { return m_done; });
  if (m_error) std::rethrow_exception(m_error);
}

Polygon_soup soup_from_cgal_reader(const std::string& path, const std::vector<Point_3>& points,
                                   std::vector<std::vector<std::size_t>> polygons) {
  Polygon_soup soup;
  soup.points.reserve(points.size());
  for (const Point_3& p : points) soup.points.push_back({p.x(), p.y(), p.z()});
  for (const auto& polygon : polygons)
    for (std::size_t index : polygon)
      if (index >= points.size())
        throw Input_error(path + ": a face refers to vertex " + std::to_string(index) + " of " +
                          std::to_string(points.size()));
  soup.polygons = std::move(polygons);
  return soup;
}

}  // namespace internal
}  // namespace isomatch
