#include <isomatch/descriptor_database.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/parallel_for.h>
#include <isomatch/mesh_io.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>

namespace isomatch {
namespace {

namespace fs = std::filesystem;

constexpr const char* isod_extension = ".isod";

std::string quoted_name(const Shape_descriptor& d) {
  return d.name.empty() ? std::string("(unnamed shape)") : "'" + d.name + "'";
}

void require_same_parameters(const Shape_descriptor& a, const Shape_descriptor& b) {
  if (a.parameters != b.parameters)
    throw Input_error("shapes " + quoted_name(a) + " and " + quoted_name(b) +
                      " were described with different parameters and cannot be compared:\n  " +
                      a.parameters.to_string() + "\n  " + b.parameters.to_string());
}

/// Factor that puts a comparison of min(r_a, r_b) pairs on the scale of max(r_a, r_b) pairs.
double size_scale(std::size_t ra, std::size_t rb) {
  return ra == rb ? 1.0 : static_cast<double>(std::max(ra, rb)) / static_cast<double>(std::min(ra, rb));
}

/// The FV feature of the first r reference points of `d`: d.fiedler itself for r = r_d, else
/// the Fiedler order recomputed on the truncated set (what describing with r references gives).
Fiedler_feature truncated_fiedler_feature(const Shape_descriptor& d, std::size_t r) {
  if (r == d.number_of_references()) return d.fiedler;
  const auto rows = static_cast<Eigen::Index>(r);
  return fiedler_feature(d.pssd.topRows(rows), d.reference_geodesics.topLeftCorner(rows, rows));
}

/// Matching_method::sorted of two shapes: their stored features (the distributions over all of Q
/// at r levels), at min(r_a, r_b) levels when the two differ, on the scale of max(r_a, r_b) pairs.
/// A descriptor from a file of format version 3 or older has no stored feature: then both are
/// compared as those versions did, by the sorted PSSDs of their first min(r_a, r_b) reference
/// points, so that a pair is never measured half one way and half the other.
double sorted_dissimilarity(const Shape_descriptor& a, const Shape_descriptor& b) {
  const std::size_t ra = a.number_of_references(), rb = b.number_of_references();
  const std::size_t r = std::min(ra, rb);
  const bool stored = a.has_sorted_feature() && b.has_sorted_feature();
  // The stored feature when it has r levels (the usual case, no copy), else computed.
  Eigen::VectorXd computed_a, computed_b;
  auto feature = [r, stored](const Shape_descriptor& d, Eigen::VectorXd& computed) -> const Eigen::VectorXd& {
    if (!stored) return computed = sorted_pssd_feature(d.pssd.topRows(static_cast<Eigen::Index>(r)));
    const std::size_t levels = d.number_of_references();
    if (levels == r) return d.sorted_feature;
    return computed = coarser_sorted_pssd_feature(d.sorted_feature, levels, r);
  };
  return sorted_pssd_dissimilarity(feature(a, computed_a), feature(b, computed_b)) * size_scale(ra, rb);
}

/// FV of two shapes with different numbers of reference points, from their truncated features.
double fiedler_dissimilarity_of_sizes(const Fiedler_feature& a, const Fiedler_feature& b, std::size_t ra,
                                      std::size_t rb) {
  return fiedler_dissimilarity(a, b) * size_scale(ra, rb);
}

/// A float32 Fiedler_database of the shapes `members` (all with the same number of references).
Fiedler_database make_fiedler_database(const std::vector<Shape_descriptor>& descriptors,
                                       const std::vector<std::size_t>& members) {
  const Fiedler_feature& first = descriptors[members.front()].fiedler;
  Fiedler_database database(static_cast<std::size_t>(first.feature.size()), first.block_size, Feature_storage::float32);
  database.reserve(members.size());
  for (std::size_t k : members) database.push_back(descriptors[k].fiedler);
  return database;
}

/// The stored sorted features of `members` (equal r, each has_sorted_feature()) in a float32
/// Sorted_feature_database, in the order of `members`.
Sorted_feature_database make_sorted_feature_database(const std::vector<Shape_descriptor>& descriptors,
                                                     const std::vector<std::size_t>& members) {
  Sorted_feature_database database(static_cast<std::size_t>(descriptors[members.front()].sorted_feature.size()),
                                   Feature_storage::float32);
  database.reserve(members.size());
  for (std::size_t k : members) database.push_back(descriptors[k].sorted_feature);
  return database;
}

/// The position in `members` (indices in increasing order, as a group's database holds them) of
/// the first member after index i: the rows an all-pairs matrix's row i scans.
std::size_t members_after(const std::vector<std::size_t>& members, std::size_t i) {
  return static_cast<std::size_t>(std::upper_bound(members.begin(), members.end(), i) - members.begin());
}

/// The indices of `descriptors` grouped by number of reference points, in increasing index order.
std::map<std::size_t, std::vector<std::size_t>> groups_by_size(const std::vector<Shape_descriptor>& descriptors) {
  std::map<std::size_t, std::vector<std::size_t>> groups;
  for (std::size_t k = 0; k < descriptors.size(); ++k) groups[descriptors[k].number_of_references()].push_back(k);
  return groups;
}

/// The indices of the descriptors with a stored sorted feature, grouped by number of reference
/// points (the pairs Matching_method::sorted compares by a scan), in increasing index order.
std::map<std::size_t, std::vector<std::size_t>> sorted_feature_groups(const std::vector<Shape_descriptor>& descriptors) {
  std::map<std::size_t, std::vector<std::size_t>> groups;
  for (std::size_t k = 0; k < descriptors.size(); ++k)
    if (descriptors[k].has_sorted_feature()) groups[descriptors[k].number_of_references()].push_back(k);
  return groups;
}

/// Row i of Matching_method::sorted's upper triangle (pairs (i, j > i)): the scan of shape i's
/// feature against its group's database where i has one, dissimilarity() for every other pair.
void sorted_matrix_row(const std::vector<Shape_descriptor>& descriptors, std::size_t i,
                       const std::map<std::size_t, std::vector<std::size_t>>& groups,
                       const std::map<std::size_t, Sorted_feature_database>& databases, double* upper_row) {
  const std::size_t n = descriptors.size(), ri = descriptors[i].number_of_references();
  std::vector<bool> scanned(n, false);
  if (descriptors[i].has_sorted_feature()) {
    const std::vector<std::size_t>& members = groups.at(ri);
    const std::size_t after = members_after(members, i);
    std::vector<double> scan(members.size() - after);
    sorted_pssd_scan(descriptors[i].sorted_feature, databases.at(ri), after, members.size(), scan.data(), 1);
    for (std::size_t m = after; m < members.size(); ++m) {
      upper_row[members[m]] = scan[m - after];
      scanned[members[m]] = true;
    }
  }
  for (std::size_t j = i + 1; j < n; ++j)
    if (!scanned[j]) upper_row[j] = dissimilarity(descriptors[i], descriptors[j], Matching_method::sorted);
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (!in || in.bad()) throw Input_error(path + ": cannot read the file");
  return bytes.str();
}

// ----- manifest -----

std::string manifest_path(const std::string& folder) {
  return (fs::path(folder) / Descriptor_database::manifest_name).string();
}

bool has_isod_files(const std::string& folder) {
  std::error_code error;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::string file = it->path().filename().string();
    if (file.size() > std::strlen(isod_extension) &&
        file.compare(file.size() - std::strlen(isod_extension), std::string::npos, isod_extension) == 0)
      return true;
  }
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Descriptor_database
// ---------------------------------------------------------------------------------------------

const char* const Descriptor_database::manifest_name = "isomatch_database.txt";

Descriptor_database Descriptor_database::open(const std::string& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error))
    throw Input_error(folder + ": no such descriptor database (not a folder)");
  const std::string path = manifest_path(folder);
  std::ifstream in(path);
  if (!in)
    throw Input_error(folder + ": not a descriptor database (no " + std::string(manifest_name) +
                      "; create one with `isomatch index`)");
  std::map<std::string, std::string> entries;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::size_t space = line.find(' ');
    const std::string key = line.substr(0, space);
    if (space == std::string::npos || entries.count(key))
      throw Input_error(path + ": line " + std::to_string(line_number) + ": expected 'key value' once per key, found '" +
                        line + "'");
    entries[key] = line.substr(space + 1);
  }
  for (const char* key : {"format", "isod_format", "parameters"})
    if (!entries.count(key)) throw Input_error(path + ": the manifest has no '" + std::string(key) + "' line");
  if (entries["format"] != std::to_string(format_version))
    throw Input_error(path + ": database format " + entries["format"] + ", this isomatch reads format " +
                      std::to_string(format_version));
  const std::string& isod_format = entries["isod_format"];
  const std::string full = std::to_string(static_cast<std::uint32_t>(Isod_version::full));
  const std::string compact = std::to_string(static_cast<std::uint32_t>(Isod_version::compact));
  if (isod_format != full && isod_format != compact)
    throw Input_error(path + ": the database holds .isod files of format version " + isod_format +
                      ", this isomatch reads databases of versions " + full + " and " + compact +
                      " (index the meshes again into a new folder)");
  return Descriptor_database(folder, parse_descriptor_parameters(entries["parameters"], path),
                             isod_format == full ? Isod_version::full : Isod_version::compact);
}

Descriptor_database Descriptor_database::create(const std::string& folder, const Descriptor_parameters& parameters,
                                                Isod_version isod_version) {
  std::error_code error;
  if (fs::exists(manifest_path(folder), error)) {
    Descriptor_database existing = open(folder);
    if (existing.parameters() != parameters)
      throw Parameter_error(folder + ": the database holds descriptors made with\n  " +
                            existing.parameters().to_string() + "\nbut these would be made with\n  " +
                            parameters.to_string() + "\nuse the database's settings or another folder");
    if (existing.isod_version() != isod_version)
      throw Parameter_error(folder + ": the database holds " + isod_version_name(existing.isod_version()) +
                            " .isod files, not " + isod_version_name(isod_version) +
                            " ones: use its layout or another folder");
    return existing;
  }
  if (fs::exists(folder, error) && !fs::is_directory(folder, error))
    throw Input_error(folder + ": exists and is not a folder");
  fs::create_directories(folder, error);
  if (error) throw Input_error(folder + ": cannot create the database folder (" + error.message() + ")");
  if (has_isod_files(folder))
    throw Input_error(folder + ": holds .isod files but no " + std::string(manifest_name) +
                      ", so their parameters are unknown: use an empty folder for a new database");
  internal::write_file_atomically(manifest_path(folder), [&](std::ostream& out) {
    out << "# isomatch descriptor database: one <name>.isod file per shape in this folder, every one made with\n"
           "# the parameters below (Descriptor_parameters::to_string()).\n"
        << "format " << format_version << "\n"
        << "isod_format " << static_cast<std::uint32_t>(isod_version) << "\n"
        << "parameters " << parameters.to_string() << "\n";
  });
  return Descriptor_database(folder, parameters, isod_version);
}

std::vector<std::string> Descriptor_database::names() const {
  std::vector<std::string> result;
  std::error_code error;
  fs::directory_iterator it(m_folder, error);
  if (error) throw Input_error(m_folder + ": cannot list the database folder (" + error.message() + ")");
  const std::size_t extension = std::strlen(isod_extension);
  for (fs::directory_iterator end; it != end; it.increment(error)) {
    if (error) throw Input_error(m_folder + ": cannot list the database folder (" + error.message() + ")");
    const std::string file = it->path().filename().string();
    if (file.size() <= extension || file.compare(file.size() - extension, extension, isod_extension) != 0) continue;
    if (!it->is_regular_file(error)) continue;
    result.push_back(file.substr(0, file.size() - extension));
  }
  std::sort(result.begin(), result.end());
  return result;
}

std::string Descriptor_database::path(const std::string& name) const {
  return (fs::path(m_folder) / (name + isod_extension)).string();
}

bool Descriptor_database::contains(const std::string& name) const {
  std::error_code error;
  return is_valid_name(name) && fs::is_regular_file(path(name), error);
}

Shape_descriptor Descriptor_database::load(const std::string& name) const {
  if (!is_valid_name(name)) throw Input_error(m_folder + ": '" + name + "' is not a valid shape name");
  const std::string file = path(name);
  std::uint32_t version = 0;
  Shape_descriptor descriptor = read_descriptor(file, &version);  // one read: the version comes with it
  if (version != static_cast<std::uint32_t>(m_isod_version))
    throw Input_error(file + ": .isod format version " + std::to_string(version) + " in a database of " +
                      isod_version_name(m_isod_version) + " files (version " +
                      std::to_string(static_cast<std::uint32_t>(m_isod_version)) + ")");
  if (descriptor.name != name)
    throw Input_error(file + ": holds the descriptor of '" + descriptor.name + "', not of '" + name + "'");
  if (descriptor.parameters != m_parameters)
    throw Input_error(file + ": made with the parameters\n  " + descriptor.parameters.to_string() +
                      "\nbut the database's are\n  " + m_parameters.to_string());
  return descriptor;
}

std::vector<Shape_descriptor> Descriptor_database::load_all() const {
  std::vector<Shape_descriptor> descriptors;
  for (const std::string& name : names()) descriptors.push_back(load(name));
  return descriptors;
}

void Descriptor_database::add(const Shape_descriptor& descriptor) const {
  if (!is_valid_name(descriptor.name))
    throw Input_error(m_folder + ": '" + descriptor.name + "' is not a valid shape name (it must be usable as a file name)");
  if (descriptor.parameters != m_parameters)
    throw Parameter_error(m_folder + ": the descriptor of '" + descriptor.name + "' was made with\n  " +
                          descriptor.parameters.to_string() + "\nbut the database holds descriptors made with\n  " +
                          m_parameters.to_string());
  write_descriptor(path(descriptor.name), descriptor, m_isod_version);
}

std::vector<Indexed_mesh> index_meshes(const Descriptor_database& database, const std::vector<std::string>& paths,
                                       const std::vector<std::string>& names, const Index_options& options) {
  if (names.size() != paths.size())
    throw Parameter_error("index_meshes: " + std::to_string(paths.size()) + " paths but " +
                          std::to_string(names.size()) + " names");
  std::vector<Indexed_mesh> result(paths.size());
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    if (!Descriptor_database::is_valid_name(names[k]))
      throw Parameter_error("index_meshes: '" + names[k] + "' (of " + paths[k] + ") cannot be a shape name");
    result[k].path = paths[k];
    result[k].name = names[k];
    if (database.contains_up_to_date(names[k], paths[k])) result[k].outcome = Indexed_mesh::Outcome::kept;
    else todo.push_back(k);
  }
  if (options.on_start) options.on_start(paths.size() - todo.size(), todo.size());
  std::mutex report;
  internal::parallel_for(todo.size(), options.threads, [&](std::size_t t) {
    Indexed_mesh& entry = result[todo[t]];
    const auto start = std::chrono::steady_clock::now();
    try {
      Mesh_report mesh_report;
      // The arrays describe runs on, without a halfedge mesh.
      const internal::Triangle_arrays mesh = internal::triangle_arrays_from_polygon_soup(
          read_polygon_soup(entry.path), entry.path, false, &mesh_report, options.strict);
      entry.repairs = std::move(mesh_report.changes);
      Shape_descriptor descriptor = internal::describe_shape(mesh, database.parameters());
      descriptor.name = entry.name;
      database.add(descriptor);
      entry.outcome = Indexed_mesh::Outcome::indexed;
    } catch (const std::bad_alloc&) {
      entry.error = entry.path + ": out of memory";
    } catch (const std::exception& e) {
      // Reading errors name the file already; the pipeline's do not.
      const std::string message = *e.what() ? e.what() : "unknown error";
      entry.error = message.compare(0, entry.path.size(), entry.path) == 0 ? message : entry.path + ": " + message;
    }
    if (entry.outcome == Indexed_mesh::Outcome::failed) entry.repairs.clear();
    entry.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.on_done) {
      std::lock_guard<std::mutex> lock(report);
      options.on_done(entry);
    }
  });
  return result;
}

Database_merge_summary merge_descriptor_databases(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.empty()) throw Parameter_error("no database to merge");
  std::vector<Descriptor_database> databases;
  for (const std::string& folder : inputs) databases.push_back(Descriptor_database::open(folder));
  std::error_code error;
  if (fs::exists(manifest_path(output), error)) databases.push_back(Descriptor_database::open(output));
  const Descriptor_database& first = databases.front();
  for (const Descriptor_database& database : databases)
    if (database.parameters() != first.parameters())
      throw Parameter_error(database.folder() + ": made with other descriptor parameters than " + first.folder() +
                            ", the databases cannot be merged:\n  " + database.parameters().to_string() + "\n  " +
                            first.parameters().to_string());
  for (const Descriptor_database& database : databases)
    if (database.isod_version() != first.isod_version())
      throw Parameter_error(database.folder() + " holds " + isod_version_name(database.isod_version()) + " .isod files and " +
                            first.folder() + " " + isod_version_name(first.isod_version()) +
                            " ones: the databases cannot be merged");

  // Name -> the file it is copied from: the first database holding it; an existing output
  // comes last, so its own files are compared with the inputs' like any other.
  std::map<std::string, std::string> source_of_name;
  for (const Descriptor_database& database : databases) {
    for (const std::string& name : database.names()) {
      database.load(name);  // a damaged file, another shape's or other parameters: refused here
      const std::string path = database.path(name);
      const auto inserted = source_of_name.emplace(name, path);
      if (!inserted.second && !fs::equivalent(inserted.first->second, path, error) &&
          read_file_bytes(inserted.first->second) != read_file_bytes(path))
        throw Input_error("'" + name + "' has different descriptors in two databases: " + inserted.first->second +
                          " and " + path);
    }
  }

  const Descriptor_database merged = Descriptor_database::create(output, first.parameters(), first.isod_version());
  Database_merge_summary summary;
  for (const auto& [name, source] : source_of_name) {
    if (merged.contains(name)) {  // identical, as checked above
      ++summary.already_present;
      continue;
    }
    const std::string bytes = read_file_bytes(source);
    internal::write_file_atomically(merged.path(name), [&](std::ostream& out) { out << bytes; }, true);
    ++summary.copied;
  }
  return summary;
}

bool Descriptor_database::contains_up_to_date(const std::string& name, const std::string& source_mesh_path) const {
  if (!contains(name)) return false;
  std::error_code error;
  const auto mesh_time = fs::last_write_time(source_mesh_path, error);
  if (error) return false;
  const auto descriptor_time = fs::last_write_time(path(name), error);
  if (error || !(descriptor_time > mesh_time)) return false;
  try {
    load(name);
  } catch (const Input_error&) {
    return false;  // corrupted or foreign: recompute it
  }
  return true;
}

bool Descriptor_database::is_valid_name(const std::string& name) {
  if (name.empty() || name.size() > 200 || name == "." || name == "..") return false;
  return std::none_of(name.begin(), name.end(), [](char c) {
    return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
}

// ---------------------------------------------------------------------------------------------
// Dissimilarities
// ---------------------------------------------------------------------------------------------

const char* matching_method_name(Matching_method method) {
  switch (method) {
    case Matching_method::bipartite: return "bgm";
    case Matching_method::fiedler: return "fv";
    case Matching_method::sorted: return "sorted";
    case Matching_method::shape_dna: return "shapedna";
    case Matching_method::combined: return "combined";
  }
  return "";
}

Matching_method parse_matching_method(const std::string& name) {
  for (Matching_method method : {Matching_method::bipartite, Matching_method::fiedler, Matching_method::sorted,
                                 Matching_method::shape_dna, Matching_method::combined})
    if (name == matching_method_name(method)) return method;
  throw Parameter_error("unknown matching method '" + name + "' (expected bgm, fv, sorted, shapedna or combined)");
}

Eigen::VectorXd area_scaled_eigenvalues(const Shape_descriptor& descriptor) {
  const std::size_t stored = descriptor.eigenvalues.size();
  if (stored < static_cast<std::size_t>(stored_eigenvalues))
    throw Input_error("shape " + quoted_name(descriptor) + " stores " + std::to_string(stored) +
                      " eigenvalues, ShapeDNA and combined need " + std::to_string(stored_eigenvalues) +
                      " (a mesh of fewer vertices, or a descriptor of an older isomatch: describe it again)");
  Eigen::VectorXd scaled(std::min<std::size_t>(stored, weyl_spectrum_eigenvalues) - 1);
  for (Eigen::Index i = 0; i < scaled.size(); ++i)
    scaled(i) = descriptor.eigenvalues[static_cast<std::size_t>(i) + 1] * descriptor.area;
  return scaled;
}

Eigen::VectorXd shape_dna(const Shape_descriptor& descriptor) {
  return area_scaled_eigenvalues(descriptor).head(stored_eigenvalues - 1);
}

Eigen::VectorXd weyl_spectrum(const Eigen::Ref<const Eigen::VectorXd>& scaled) {
  constexpr double four_pi = 4 * 3.14159265358979323846;
  Eigen::VectorXd normalized(scaled.size());
  for (Eigen::Index i = 0; i < scaled.size(); ++i) normalized(i) = scaled(i) / (four_pi * static_cast<double>(i + 1));
  return normalized;
}

Eigen::VectorXd weyl_spectrum(const Shape_descriptor& descriptor) {
  return weyl_spectrum(area_scaled_eigenvalues(descriptor));
}

double weyl_spectrum_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index m = std::min(a.size(), b.size());
  return (a.head(m) - b.head(m)).norm();
}

Bipartite_matching bipartite_matching_dissimilarity(const Shape_descriptor& a, const Shape_descriptor& b) {
  require_same_parameters(a, b);
  const std::size_t ra = a.number_of_references(), rb = b.number_of_references();
  if (ra == rb) return bipartite_matching_dissimilarity(a.pssd, b.pssd, Descriptor_metric::l1);
  const auto r = static_cast<Eigen::Index>(std::min(ra, rb));
  Bipartite_matching matching =
      bipartite_matching_dissimilarity(Descriptor_matrix(a.pssd.topRows(r)), Descriptor_matrix(b.pssd.topRows(r)));
  matching.dissimilarity *= size_scale(ra, rb);
  return matching;
}

double combined_dissimilarity(double bipartite, std::size_t references, double spectrum) {
  return std::sqrt(bipartite / static_cast<double>(references) * spectrum);
}

double dissimilarity(const Shape_descriptor& a, const Shape_descriptor& b, Matching_method method) {
  require_same_parameters(a, b);
  switch (method) {
    case Matching_method::bipartite: return bipartite_matching_dissimilarity(a, b).dissimilarity;
    case Matching_method::shape_dna: return (shape_dna(a) - shape_dna(b)).norm();
    case Matching_method::sorted: return sorted_dissimilarity(a, b);
    case Matching_method::combined:
      return combined_dissimilarity(bipartite_matching_dissimilarity(a, b).dissimilarity,
                                    std::max(a.number_of_references(), b.number_of_references()),
                                    weyl_spectrum_distance(weyl_spectrum(a), weyl_spectrum(b)));
    case Matching_method::fiedler: break;
  }
  const std::size_t ra = a.number_of_references(), rb = b.number_of_references();
  if (ra == rb) return fiedler_dissimilarity(a.fiedler, b.fiedler);
  const std::size_t r = std::min(ra, rb);
  return fiedler_dissimilarity_of_sizes(truncated_fiedler_feature(a, r), truncated_fiedler_feature(b, r), ra, rb);
}

Eigen::MatrixXd dissimilarity_matrix(const std::vector<Shape_descriptor>& descriptors, Matching_method method,
                                     unsigned threads) {
  const std::size_t n = descriptors.size();
  Eigen::MatrixXd matrix = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  if (n == 0) return matrix;
  for (const Shape_descriptor& d : descriptors) require_same_parameters(descriptors.front(), d);
  // Row i holds the pairs (i, j > i), written by one thread only, then mirrored.
  std::vector<double> upper(n * n, 0.0);
  if (method == Matching_method::sorted) {
    const auto groups = sorted_feature_groups(descriptors);
    std::map<std::size_t, Sorted_feature_database> databases;
    for (const auto& group : groups)
      databases.emplace(group.first, make_sorted_feature_database(descriptors, group.second));
    internal::parallel_for(n, threads,
                           [&](std::size_t i) { sorted_matrix_row(descriptors, i, groups, databases, &upper[i * n]); });
  } else if (method != Matching_method::fiedler) {
    internal::parallel_for(n, threads, [&](std::size_t i) {
      for (std::size_t j = i + 1; j < n; ++j) upper[i * n + j] = dissimilarity(descriptors[i], descriptors[j], method);
    });
  } else {
    const auto groups = groups_by_size(descriptors);
    // Shape i's features truncated to every smaller size present, computed once.
    std::vector<std::map<std::size_t, Fiedler_feature>> truncated(n);
    if (groups.size() > 1)
      internal::parallel_for(n, threads, [&](std::size_t i) {
        for (const auto& group : groups)
          if (group.first < descriptors[i].number_of_references())
            truncated[i].emplace(group.first, truncated_fiedler_feature(descriptors[i], group.first));
      });
    auto feature = [&](std::size_t i, std::size_t r) -> const Fiedler_feature& {
      return r == descriptors[i].number_of_references() ? descriptors[i].fiedler : truncated[i].at(r);
    };
    std::map<std::size_t, Fiedler_database> databases;
    for (const auto& group : groups) databases.emplace(group.first, make_fiedler_database(descriptors, group.second));
    internal::parallel_for(n, threads, [&](std::size_t i) {
      const std::size_t ri = descriptors[i].number_of_references();
      const std::vector<std::size_t>& members = groups.at(ri);
      const std::size_t after = members_after(members, i);
      std::vector<double> scan(members.size() - after);
      fiedler_scan(descriptors[i].fiedler, databases.at(ri), after, members.size(), scan.data(), 1);
      for (std::size_t m = after; m < members.size(); ++m) upper[i * n + members[m]] = scan[m - after];
      for (std::size_t j = i + 1; j < n; ++j) {
        const std::size_t rj = descriptors[j].number_of_references();
        if (rj == ri) continue;
        const std::size_t r = std::min(ri, rj);
        upper[i * n + j] = fiedler_dissimilarity_of_sizes(feature(i, r), feature(j, r), ri, rj);
      }
    });
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      matrix(ii, jj) = matrix(jj, ii) = upper[i * n + j];
    }
  return matrix;
}

std::vector<Ranked_shape> rank_database(const Shape_descriptor& query, const std::vector<Shape_descriptor>& database,
                                        Matching_method method, unsigned threads) {
  for (const Shape_descriptor& d : database) require_same_parameters(query, d);
  std::vector<double> distances(database.size(), 0.0);
  if (method == Matching_method::fiedler || method == Matching_method::sorted) {
    // The shapes the method scans (the query's r; for sorted, a stored feature on both sides),
    // the others by dissimilarity().
    const bool sorted = method == Matching_method::sorted;
    const std::size_t rq = query.number_of_references();
    std::vector<std::size_t> same, other;
    for (std::size_t k = 0; k < database.size(); ++k) {
      const bool scanned = database[k].number_of_references() == rq &&
                           (!sorted || (query.has_sorted_feature() && database[k].has_sorted_feature()));
      (scanned ? same : other).push_back(k);
    }
    if (!same.empty()) {
      std::vector<double> scan(same.size());
      if (sorted)
        sorted_pssd_scan(query.sorted_feature, make_sorted_feature_database(database, same), scan.data(), threads);
      else
        fiedler_scan(query.fiedler, make_fiedler_database(database, same), scan.data(), threads);
      for (std::size_t m = 0; m < same.size(); ++m) distances[same[m]] = scan[m];
    }
    internal::parallel_for(other.size(), threads,
                           [&](std::size_t m) { distances[other[m]] = dissimilarity(query, database[other[m]], method); });
  } else {
    internal::parallel_for(database.size(), threads,
                           [&](std::size_t k) { distances[k] = dissimilarity(query, database[k], method); });
  }
  std::vector<Ranked_shape> ranking(database.size());
  for (std::size_t k = 0; k < database.size(); ++k) ranking[k] = {database[k].name, distances[k], k};
  std::stable_sort(ranking.begin(), ranking.end(),
                   [](const Ranked_shape& a, const Ranked_shape& b) { return a.dissimilarity < b.dissimilarity; });
  return ranking;
}

bool is_two_stage_search(Matching_method method, const Search_options& options, std::size_t size) {
  return !options.exact && (method == Matching_method::bipartite || method == Matching_method::combined) &&
         options.candidates < size;
}

std::vector<std::size_t> smallest_positions(const std::vector<double>& values, std::size_t count) {
  std::vector<std::size_t> positions(values.size());
  std::iota(positions.begin(), positions.end(), std::size_t(0));
  count = std::min(count, positions.size());
  const auto before = [&](std::size_t a, std::size_t b) { return values[a] < values[b] || (values[a] == values[b] && a < b); };
  std::partial_sort(positions.begin(), positions.begin() + static_cast<std::ptrdiff_t>(count), positions.end(), before);
  positions.resize(count);
  return positions;
}

std::vector<Ranked_shape> rank_database(const Shape_descriptor& query, const std::vector<Shape_descriptor>& database,
                                        Matching_method method, const Search_options& search, unsigned threads) {
  if (search.candidates == 0) throw Parameter_error("the two-stage search needs at least 1 candidate, got 0");
  if (!is_two_stage_search(method, search, database.size())) return rank_database(query, database, method, threads);
  for (const Shape_descriptor& d : database) require_same_parameters(query, d);

  // Stage 1, the prefilter: FV on uint16 features (what a Packed_database scans, so both
  // searches keep the same candidates), shapes of other sizes by dissimilarity(); then, for both
  // methods, the combined formula on it (doc/design.md §3.16). For bgm, descriptors older than
  // stored_eigenvalues have no spectrum: FV alone prefilters those databases.
  const std::size_t rq = query.number_of_references();
  std::vector<double> prefilter(database.size(), 0.0);
  std::vector<std::size_t> same, other;
  for (std::size_t k = 0; k < database.size(); ++k) (database[k].number_of_references() == rq ? same : other).push_back(k);
  if (!same.empty()) {
    Fiedler_database features(static_cast<std::size_t>(query.fiedler.feature.size()), query.fiedler.block_size,
                              Feature_storage::uint16);
    features.reserve(same.size());
    for (std::size_t k : same) features.push_back(database[k].fiedler);
    std::vector<double> scan(same.size());
    fiedler_scan(query.fiedler, features, scan.data(), threads);
    for (std::size_t m = 0; m < same.size(); ++m) prefilter[same[m]] = scan[m];
  }
  internal::parallel_for(other.size(), threads, [&](std::size_t m) {
    prefilter[other[m]] = dissimilarity(query, database[other[m]], Matching_method::fiedler);
  });
  const auto has_spectrum = [](const Shape_descriptor& d) {
    return d.eigenvalues.size() >= static_cast<std::size_t>(stored_eigenvalues);
  };
  if (method == Matching_method::combined ||
      (has_spectrum(query) && std::all_of(database.begin(), database.end(), has_spectrum))) {
    const Eigen::VectorXd query_spectrum = weyl_spectrum(query);
    for (std::size_t k = 0; k < database.size(); ++k)
      prefilter[k] = combined_dissimilarity(prefilter[k], std::max(rq, database[k].number_of_references()),
                                            weyl_spectrum_distance(weyl_spectrum(database[k]), query_spectrum));
  }

  // Stage 2, the exact stage on the candidates, ranked as the exhaustive scan ranks.
  const std::vector<std::size_t> candidates = smallest_positions(prefilter, search.candidates);
  std::vector<Ranked_shape> ranking(candidates.size());
  internal::parallel_for(candidates.size(), threads, [&](std::size_t m) {
    const std::size_t k = candidates[m];
    ranking[m] = {database[k].name, dissimilarity(query, database[k], method), k};
  });
  std::sort(ranking.begin(), ranking.end(), [](const Ranked_shape& a, const Ranked_shape& b) {
    return a.dissimilarity < b.dissimilarity || (a.dissimilarity == b.dissimilarity && a.index < b.index);
  });
  return ranking;
}

}  // namespace isomatch
