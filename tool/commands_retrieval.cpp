// index, match, query, distances, evaluate: descriptor databases, matching and retrieval.
#include "commands.h"

#include <isomatch/descriptor_database.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/json_writer.h>
#include <isomatch/mesh_io.h>
#include <isomatch/retrieval_evaluation.h>
#include <isomatch/threads.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <unistd.h>

namespace isomatch {
namespace tool {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Matching_method method_argument(const Arguments& args) {
  const std::string name = args.value("method", "bgm");
  try {
    return parse_matching_method(name);
  } catch (const Parameter_error&) {
    throw Usage_error("--method expects bgm, fv, sorted, shapedna or combined, got '" + name + "'");
  }
}

/// --jobs N: 0 (the default) = all cores.
unsigned jobs_argument(const Arguments& args) {
  const long jobs = args.integer("jobs", 0, 0, 4096);
  return jobs == 0 ? all_cores() : static_cast<unsigned>(jobs);
}

bool ends_with_lowercase(const std::string& text, const std::string& suffix) {
  if (text.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(text[text.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

bool is_descriptor_file(const std::string& path) { return ends_with_lowercase(path, ".isod"); }

/// The mesh and point-cloud formats read_mesh() knows, possibly compressed.
bool is_mesh_file_name(const std::string& path) {
  std::string base = path;
  for (const char* suffix : {".xz", ".gz"})
    if (ends_with_lowercase(base, suffix)) base.erase(base.size() - 3);
  return ends_with_lowercase(base, ".off") || ends_with_lowercase(base, ".ply") || ends_with_lowercase(base, ".obj") ||
         ends_with_lowercase(base, ".stl") || ends_with_lowercase(base, ".xyz") || ends_with_lowercase(base, ".pts");
}

/// The meshes named by the inputs of `index`: mesh files, folders (every mesh file directly
/// inside, sorted by name; subfolders are not searched) and @LIST files (one mesh path per line;
/// blank lines and lines starting with # skipped; relative paths are relative to the list's
/// folder, so a list can travel with its meshes).
std::vector<std::string> collect_mesh_paths(const std::vector<std::string>& inputs) {
  std::vector<std::string> paths;
  for (const std::string& input : inputs) {
    if (!input.empty() && input[0] == '@') {
      const std::string list = input.substr(1);
      std::ifstream in(list);
      if (!in) throw Input_error(list + ": cannot open the list of meshes");
      const fs::path folder = fs::path(list).parent_path();
      std::string line;
      std::size_t line_number = 0, before = paths.size();
      while (std::getline(in, line)) {
        ++line_number;
        const std::size_t first = line.find_first_not_of(" \t\r"), last = line.find_last_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        const fs::path entry = line.substr(first, last - first + 1);
        if (!is_mesh_file_name(entry.string()))
          throw Input_error(list + ": line " + std::to_string(line_number) + ": '" + entry.string() +
                            "' is not a mesh file name (.off, .ply, .obj, .stl, .xyz or .pts, optionally .xz or .gz)");
        paths.push_back(entry.is_absolute() ? entry.string() : (folder / entry).string());
      }
      if (paths.size() == before) throw Input_error(list + ": the list names no mesh");
      continue;
    }
    std::error_code error;
    if (fs::is_directory(input, error)) {
      std::vector<std::string> found;
      for (fs::directory_iterator it(input, error), end; !error && it != end; it.increment(error)) {
        const std::string file = it->path().string();
        if (is_mesh_file_name(file) && it->is_regular_file(error)) found.push_back(file);
      }
      if (error) throw Input_error(input + ": cannot list the folder (" + error.message() + ")");
      if (found.empty()) throw Input_error(input + ": the folder holds no mesh file (.off, .ply, .obj, .stl, .xyz, .pts[.xz|.gz])");
      std::sort(found.begin(), found.end());
      paths.insert(paths.end(), found.begin(), found.end());
      continue;
    }
    if (!is_mesh_file_name(input))
      throw Usage_error("'" + input + "' is not a mesh file (.off, .ply, .obj, .stl, .xyz or .pts, optionally .xz or .gz), " +
                        "nor a folder; give a list of meshes as @" + input);
    paths.push_back(input);
  }
  return paths;
}

/// A mesh (described with `parameters`) or an .isod file (read as is).
Shape_descriptor descriptor_argument(const Arguments& args, const std::string& path,
                                     const Descriptor_parameters& parameters) {
  if (is_descriptor_file(path)) return read_descriptor(path);
  Mesh_report report;
  const internal::Triangle_arrays mesh = read_triangle_arrays_argument(args, path, &report);
  print_repairs(report);
  Shape_descriptor descriptor = about_file(path, [&] {
    return internal::describe_shape(mesh, parameters);
  });
  descriptor.name = mesh_name_from_path(path);
  return descriptor;
}

/// --shard I/N of index: this run describes the meshes at positions k of the input list with
/// k mod N = I (0-based, so that a Slurm array --array=0-(N-1) passes $SLURM_ARRAY_TASK_ID/N).
/// Round robin rather than blocks: collections listed class by class give every shard a mix of
/// mesh sizes. Default 0/1, the whole list.
struct Shard {
  std::size_t index = 0, count = 1;
};

Shard shard_argument(const Arguments& args) {
  if (!args.has("shard")) return {};
  const std::string text = args.value("shard");
  const std::size_t slash = text.find('/');
  auto is_number = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (slash == std::string::npos || !is_number(text.substr(0, slash)) || !is_number(text.substr(slash + 1)))
    throw Usage_error("--shard expects I/N (shard I of N, I from 0 to N-1), got '" + text + "'");
  Shard shard;
  shard.index = std::stoul(text.substr(0, slash));
  shard.count = std::stoul(text.substr(slash + 1));
  if (shard.count == 0 || shard.index >= shard.count)
    throw Usage_error("--shard " + text + ": shards are numbered 0 to N-1 and N is at least 1");
  return shard;
}

std::vector<Shape_descriptor> load_database(const Descriptor_database& database) {
  std::vector<Shape_descriptor> descriptors = database.load_all();
  if (descriptors.empty()) throw Input_error(database.folder() + ": the database holds no descriptor");
  return descriptors;
}

/// Progress of `index` on stderr: a bar redrawn in place on a terminal, one line per mesh
/// otherwise (logs and pipes get a readable record).
class Progress {
 public:
  explicit Progress(std::size_t total) : m_total(total), m_terminal(::isatty(STDERR_FILENO) == 1) {}

  void done(const std::string& name, const std::string& error, double seconds) {
    std::lock_guard<std::mutex> lock(m_mutex);
    ++m_done;
    if (!error.empty()) ++m_failed;
    if (m_terminal) {
      const int width = 30, filled = static_cast<int>(width * m_done / std::max<std::size_t>(1, m_total));
      std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] " << m_done << "/"
                << m_total;
      if (m_failed) std::cerr << ", " << m_failed << " failed";
      std::cerr << "  " << name << std::string(20, ' ') << std::flush;
      if (m_done == m_total) std::cerr << "\n";
    } else {
      std::cerr << "[" << m_done << "/" << m_total << "] " << name;
      if (error.empty()) std::cerr << std::fixed << std::setprecision(1) << " " << seconds << " s\n";
      else std::cerr << " FAILED: " << error << "\n";
      std::cerr.unsetf(std::ios::floatfield);
    }
  }

 private:
  std::mutex m_mutex;
  std::size_t m_total, m_done = 0, m_failed = 0;
  bool m_terminal;
};

std::string percent(double fraction) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100.0 * fraction;
  return s.str();
}

}  // namespace

namespace {

/// The meshes of this shard and their shape names. Names are checked over the whole list, so
/// that every shard refuses the same inputs.
void shard_inputs(const std::vector<std::string>& all_paths, const Shard& shard, std::vector<std::string>& paths,
                  std::vector<std::string>& names) {
  std::map<std::string, std::string> path_of_name;
  for (std::size_t k = 0; k < all_paths.size(); ++k) {
    const std::string& path = all_paths[k];
    const std::string name = mesh_name_from_path(path);
    if (!Descriptor_database::is_valid_name(name))
      throw Usage_error(path + ": '" + name + "' cannot be a shape name (the file stem names the descriptor)");
    const auto inserted = path_of_name.emplace(name, path);
    if (!inserted.second)
      throw Usage_error("two inputs have the shape name '" + name + "': " + inserted.first->second + " and " + path +
                        " (a shape is named by its file stem; rename one)");
    if (k % shard.count != shard.index) continue;
    names.push_back(name);
    paths.push_back(path);
  }
  if (shard.count > 1)
    std::cerr << "shard " << shard.index << "/" << shard.count << ": " << paths.size() << " of " << all_paths.size()
              << " meshes\n";
}

/// What `index` did: failures and repairs on stderr, the summary (or --json) on stdout.
void print_index_report(const std::vector<Indexed_mesh>& result, const std::string& folder, double seconds,
                        bool json_output) {
  std::size_t indexed = 0, kept = 0, failed = 0;
  for (const Indexed_mesh& mesh : result) {
    indexed += mesh.outcome == Indexed_mesh::Outcome::indexed;
    kept += mesh.outcome == Indexed_mesh::Outcome::kept;
    failed += mesh.outcome == Indexed_mesh::Outcome::failed;
  }
  if (failed > 0) {
    std::cerr << "isomatch index: " << failed << " mesh" << (failed > 1 ? "es" : "") << " failed (not indexed):\n";
    for (const Indexed_mesh& mesh : result)
      if (mesh.outcome == Indexed_mesh::Outcome::failed) std::cerr << "  " << mesh.error << "\n";
  }
  // Printed after the run rather than as each mesh finishes, so that threads do not interleave them.
  for (const Indexed_mesh& mesh : result)
    for (const auto& change : mesh.repairs) std::cerr << mesh.path << ": validation: " << change << "\n";
  if (json_output) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("indexed").value(std::uint64_t(indexed))
        .key("kept").value(std::uint64_t(kept))
        .key("failed").begin_array();
    for (const Indexed_mesh& mesh : result)
      if (mesh.outcome == Indexed_mesh::Outcome::failed)
        json.begin_object().key("file").value(mesh.path).key("error").value(mesh.error).end_object();
    json.end_array().key("changed").begin_array();
    for (const Indexed_mesh& mesh : result)
      if (!mesh.repairs.empty()) {
        json.begin_object().key("file").value(mesh.path).key("changes").begin_array();
        for (const auto& change : mesh.repairs) json.value(change);
        json.end_array().end_object();
      }
    json.end_array().key("seconds").value(seconds).end_object();
    json.finish();
  } else {
    std::cout << folder << ": " << indexed << " indexed, " << kept << " kept, " << failed << " failed, "
              << std::setprecision(3) << seconds << " s\n";
  }
}

}  // namespace

int run_index(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json", "strict", "compact"}, with_descriptor_options({"o", "jobs", "shard"}));
  if (args.positional().empty()) throw Usage_error("expected mesh files, folders or @lists of meshes");
  if (!args.has("o")) throw Usage_error("-o DB_DIR is required");
  const Clock::time_point start = Clock::now();
  const unsigned jobs = jobs_argument(args);
  const Shard shard = shard_argument(args);
  const Descriptor_parameters parameters = descriptor_parameters(args);
  std::vector<std::string> names, paths;
  shard_inputs(collect_mesh_paths(args.positional()), shard, paths, names);
  const Descriptor_database database = Descriptor_database::create(
      args.value("o"), parameters, args.flag("compact") ? Isod_version::compact : Isod_version::full);

  // Resume, one thread per mesh, failures listed (index_meshes()); the progress on stderr.
  Index_options options;
  options.threads = jobs;
  options.strict = args.flag("strict");
  std::unique_ptr<Progress> progress;
  options.on_start = [&](std::size_t kept, std::size_t to_describe) {
    if (kept > 0) std::cerr << "keeping " << kept << " up-to-date descriptor" << (kept > 1 ? "s" : "") << "\n";
    progress = std::make_unique<Progress>(to_describe);
  };
  options.on_done = [&](const Indexed_mesh& mesh) { progress->done(mesh.name, mesh.error, mesh.seconds); };
  const std::vector<Indexed_mesh> result = index_meshes(database, paths, names, options);
  print_index_report(result, args.value("o"), seconds_since(start), args.flag("json"));
  for (const Indexed_mesh& mesh : result)
    if (mesh.outcome == Indexed_mesh::Outcome::failed) return exit_input_error;
  return exit_success;
}

int run_merge(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json"}, {"o"});
  if (args.positional().empty()) throw Usage_error("expected the database folders to merge");
  if (!args.has("o")) throw Usage_error("-o DB_DIR is required");
  const Database_merge_summary summary = merge_descriptor_databases(args.positional(), args.value("o"));
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("databases").value(std::uint64_t(args.positional().size()))
        .key("copied").value(std::uint64_t(summary.copied))
        .key("already_present").value(std::uint64_t(summary.already_present))
        .end_object();
    json.finish();
  } else {
    std::cout << args.value("o") << ": " << summary.copied + summary.already_present << " descriptors ("
              << summary.copied << " copied, " << summary.already_present << " already there) from "
              << args.positional().size() << " database" << (args.positional().size() > 1 ? "s" : "") << "\n";
  }
  return exit_success;
}

int run_match(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json", "strict"}, with_descriptor_options({"method", "correspondence"}));
  args.expect_positional(2, 2, "two meshes or .isod files");
  const Matching_method method = method_argument(args);
  if (args.has("correspondence") && method != Matching_method::bipartite)
    throw Usage_error("--correspondence needs --method bgm (FV matches orderings, not points)");
  const std::string path_a = args.positional()[0], path_b = args.positional()[1];
  // A mesh is described with the settings of the .isod it is compared with (if any), so that the
  // two are comparable; the descriptor options change those settings.
  const bool a_stored = is_descriptor_file(path_a), b_stored = is_descriptor_file(path_b);
  if (a_stored && b_stored && any_descriptor_option(args))
    throw Usage_error("descriptor options apply to meshes, but both inputs are .isod files");
  Shape_descriptor a, b;
  if (a_stored) a = read_descriptor(path_a);
  if (b_stored) b = read_descriptor(path_b);
  const Descriptor_parameters parameters =
      descriptor_parameters(args, a_stored ? a.parameters : b_stored ? b.parameters : Descriptor_parameters());
  if (!a_stored) a = descriptor_argument(args, path_a, parameters);
  if (!b_stored) b = descriptor_argument(args, path_b, parameters);

  const Clock::time_point start = Clock::now();
  Bipartite_matching matching;
  double delta;
  if (method == Matching_method::bipartite) {
    matching = bipartite_matching_dissimilarity(a, b);
    delta = matching.dissimilarity;
  } else {
    delta = dissimilarity(a, b, method);
  }
  const double seconds = seconds_since(start);

  if (args.has("correspondence")) {
    internal::write_file_atomically(args.value("correspondence"), [&](std::ostream& out) {
      out << "reference_a,reference_b,cost,ax,ay,az,bx,by,bz\n" << std::setprecision(17);
      for (std::size_t i = 0; i < matching.correspondence.size(); ++i) {
        const std::size_t j = matching.correspondence[i];
        if (j == Linear_assignment::unmatched) continue;
        const double cost = (a.pssd.row(static_cast<Eigen::Index>(i)) - b.pssd.row(static_cast<Eigen::Index>(j)))
                                .cwiseAbs()
                                .sum();
        const auto &p = a.samples[i], &q = b.samples[j];
        out << i << "," << j << "," << cost << "," << p[0] << "," << p[1] << "," << p[2] << "," << q[0] << "," << q[1]
            << "," << q[2] << "\n";
      }
    });
  }
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("method").value(matching_method_name(method))
        .key("dissimilarity").value(delta)
        .key("seconds").value(seconds)
        .end_object();
    json.finish();
  } else {
    std::cout << std::setprecision(10) << matching_method_name(method) << " dissimilarity of " << a.name << " and "
              << b.name << ": " << delta << "\n"
              << std::setprecision(3) << "# " << a.number_of_references() << " x " << b.number_of_references()
              << " reference points, matching " << seconds << " s\n";
  }
  return exit_success;
}

/// --exact and --candidates K of query: the library's Search_options.
Search_options search_argument(const Arguments& args) {
  Search_options search;
  search.exact = args.flag("exact");
  search.candidates = static_cast<std::size_t>(
      args.integer("candidates", static_cast<long>(Search_options::default_candidates), 1, 1000000000));
  if (search.exact && args.has("candidates"))
    throw Usage_error("--exact ranks every shape; --candidates K is for the two-stage search (give one or the other)");
  return search;
}

int run_query(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json", "strict", "exact"}, {"method", "top", "jobs", "candidates"});
  args.expect_positional(2, 2, "a database folder and a mesh or .isod file");
  const Matching_method method = method_argument(args);
  const long top = args.integer("top", 1000000000, 1, 1000000000);
  const Search_options search = search_argument(args);
  const unsigned jobs = jobs_argument(args);
  const std::string folder = args.positional()[0], query_path = args.positional()[1];
  const Descriptor_database database = Descriptor_database::open(folder);
  const std::vector<Shape_descriptor> descriptors = load_database(database);
  const bool two_stage = is_two_stage_search(method, search, descriptors.size());
  if (two_stage && args.has("top") && static_cast<std::size_t>(top) > search.candidates)
    throw Usage_error("--top " + std::to_string(top) + " is more than the " + std::to_string(search.candidates) +
                      " candidates the two-stage search ranks: raise --candidates or give --exact");
  const Shape_descriptor query = descriptor_argument(args, query_path, database.parameters());
  std::vector<Ranked_shape> ranking = rank_database(query, descriptors, method, search, jobs);
  if (static_cast<unsigned long>(top) < ranking.size()) ranking.resize(static_cast<std::size_t>(top));

  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("method").value(matching_method_name(method))
        .key("query").value(query.name)
        .key("search").value(two_stage ? "two_stage" : "exact")
        .key("candidates");
    if (two_stage) json.value(std::uint64_t(search.candidates));
    else json.null();
    json.key("shapes").value(std::uint64_t(descriptors.size()))
        .key("results").begin_array();
    for (const Ranked_shape& r : ranking)
      json.begin_object().key("name").value(r.name).key("dissimilarity").value(r.dissimilarity).end_object();
    json.end_array().end_object();
    json.finish();
  } else {
    std::cout << "query " << query.name << " (" << matching_method_name(method) << ") against " << descriptors.size()
              << " shapes of " << folder;
    if (two_stage)
      std::cout << ", two-stage search: the " << search.candidates << " FV-nearest shapes ranked by "
                << matching_method_name(method);
    std::cout << "\n" << std::setprecision(8);
    for (std::size_t k = 0; k < ranking.size(); ++k)
      std::cout << std::setw(5) << k + 1 << "  " << std::left << std::setw(24) << ranking[k].name << std::right << " "
                << ranking[k].dissimilarity << "\n";
  }
  return exit_success;
}

int run_distances(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json"}, {"method", "o", "jobs"});
  args.expect_positional(1, 1, "a database folder");
  if (!args.has("o")) throw Usage_error("-o MATRIX.csv is required");
  const Matching_method method = method_argument(args);
  const unsigned jobs = jobs_argument(args);
  const std::vector<Shape_descriptor> descriptors = load_database(Descriptor_database::open(args.positional()[0]));
  Dissimilarity_table table;
  for (const Shape_descriptor& d : descriptors) table.names.push_back(d.name);
  const Clock::time_point start = Clock::now();
  table.values = dissimilarity_matrix(descriptors, method, jobs);
  const double seconds = seconds_since(start);
  write_dissimilarity_csv(args.value("o"), table);
  const std::size_t n = descriptors.size(), pairs = n * (n - 1) / 2;
  const double per_match = pairs > 0 ? seconds / static_cast<double>(pairs) : 0.0;
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("method").value(matching_method_name(method))
        .key("shapes").value(std::uint64_t(n))
        .key("pairs").value(std::uint64_t(pairs))
        .key("threads").value(std::uint64_t(jobs))
        .key("seconds").value(seconds)
        .key("seconds_per_match").value(per_match)
        .end_object();
    json.finish();
  } else {
    std::cout << args.value("o") << ": " << n << " x " << n << " " << matching_method_name(method)
              << " dissimilarities, " << pairs << " pairs in " << std::setprecision(3) << seconds << " s on " << jobs
              << " thread" << (jobs > 1 ? "s" : "") << " (" << per_match << " s per match)\n";
  }
  return exit_success;
}

int run_evaluate(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json"}, {"classes", "column"});
  args.expect_positional(1, 1, "one dissimilarity matrix (CSV)");
  if (!args.has("classes")) throw Usage_error("--classes CLASSES.csv is required");
  const Dissimilarity_table table = read_dissimilarity_csv(args.positional()[0]);
  const Classification classification = read_classification_csv(args.value("classes"));
  const std::string column = args.value("column", classification.column_names.front());
  const std::vector<std::string> labels = class_labels(classification, table.names, column);
  const Retrieval_measures m = evaluate_retrieval(table.values, labels);
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    write_retrieval_json(json, m);
    json.finish();
  } else {
    std::cout << args.positional()[0] << " against " << args.value("classes") << " ("
              << classification.column_names[classification_column(classification, column)] << "): " << m.queries
              << " queries";
    if (m.singleton_queries) std::cout << ", " << m.singleton_queries << " left out (alone in their class)";
    std::cout << "\n      NN     FT     ST      E    DCG    mAP    P50   P100   (%)\n  ";
    for (double v : {m.nn, m.first_tier, m.second_tier, m.e_measure, m.dcg, m.mean_average_precision, m.p50, m.p100})
      std::cout << std::setw(6) << percent(v) << " ";
    std::cout << "\nprecision at recall:\n";
    for (const auto& point : m.precision_recall)
      std::cout << "  " << std::fixed << std::setprecision(2) << point.first << "  " << percent(point.second) << "\n";
  }
  return exit_success;
}

}  // namespace tool
}  // namespace isomatch
