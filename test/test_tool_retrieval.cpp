// The retrieval commands of the isomatch tool (index, merge, match, query, distances, evaluate), run as
// a user runs them: the built binary (ISOMATCH_TOOL) on meshes written to a temporary folder.
// Checks the JSON layouts, the exit codes (2 usage, 1 bad input), that index skips and lists a
// corrupt mesh, that it resumes without rewriting up-to-date descriptors, that shards merge into
// the database of one run, and that a failing command leaves no half-written output.
#define BOOST_TEST_MODULE tool_retrieval
#include <boost/test/unit_test.hpp>

#include <isomatch/descriptor_database.h>
#include <isomatch/descriptors.h>
#include <isomatch/retrieval_evaluation.h>
#include <isomatch/shape_generators.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "test_support.h"

namespace fs = std::filesystem;
using namespace isomatch;
using namespace isomatch::test_support;

namespace {

const std::string number = R"(-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)";

/// Small descriptor settings so that every mesh is indexed in a fraction of a second.
const std::string small_options = " --refs 12 --bins 10 --esig-surface-points 600 --maximum-number-of-samples 40";

Mesh scaled(Mesh mesh, double sx, double sy, double sz) {
  for (auto v : mesh.vertices()) {
    const Point_3 p = mesh.point(v);
    mesh.point(v) = Point_3(sx * p.x(), sy * p.y(), sz * p.z());
  }
  return mesh;
}

using Result = Command_result;

/// The folder of the whole suite: the meshes, and one subfolder per test for its outputs.
class Workspace {
 public:
  Workspace() : m_root(fs::temp_directory_path() / ("isomatch_test_tool_retrieval_" + std::to_string(::getpid()))) {
    fs::remove_all(m_root);
    fs::create_directories(m_root / "meshes");
    write_off(make_icosphere(2), mesh("sphere"));
    write_off(scaled(make_icosphere(2), 1.6, 1.0, 0.7), mesh("ellipsoid"));
    write_off(make_torus(1.0, 0.4, 24, 10), mesh("torus"));
    write_off(make_flat_strip(4.0, 1.0, 24, 6), mesh("flat_strip"));
    write_off(make_rolled_strip(4.0, 1.0, 24, 6, 1.0), mesh("rolled_strip"));
    write_bytes(mesh("broken"), "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n");  // truncated: vertices and faces missing
    write_bytes((m_root / "classes.csv").string(),
               "shape,fine_class,coarse_class\nsphere,sphere,round\nellipsoid,ellipsoid,round\ntorus,torus,torus\n"
               "flat_strip,strip,strip\nrolled_strip,strip,strip\n");
  }
  ~Workspace() {
    std::error_code ignored;
    fs::remove_all(m_root, ignored);
  }
  std::string meshes() const { return (m_root / "meshes").string(); }
  std::string mesh(const std::string& name) const { return (m_root / "meshes" / (name + ".off")).string(); }
  std::string classes() const { return (m_root / "classes.csv").string(); }
  /// A new empty folder for one test.
  std::string folder(const std::string& name) const {
    const fs::path p = m_root / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p.string();
  }

  /// Runs `isomatch ARGUMENTS` through the shell, capturing stdout, stderr and the exit code.
  Result run(const std::string& arguments) const {
    const Result r = run_command(ISOMATCH_TOOL, arguments, m_root.string());
    BOOST_TEST_MESSAGE("isomatch " << arguments << " -> " << r.code << "\n" << r.out << r.err);
    return r;
  }

 private:
  fs::path m_root;
};

const Workspace& workspace() {
  static const Workspace w;
  return w;
}

/// The five good meshes, indexed once into a database shared by the read-only tests.
const std::string& shared_database() {
  static const std::string db = [] {
    const std::string folder = workspace().folder("shared") + "/db";
    std::string inputs;
    for (const char* name : {"sphere", "ellipsoid", "torus", "flat_strip", "rolled_strip"})
      inputs += " " + quoted(workspace().mesh(name));
    const Result r = workspace().run("index" + inputs + " -o " + quoted(folder) + small_options + " --jobs 2");
    BOOST_TEST_REQUIRE(r.code == 0);
    return folder;
  }();
  return db;
}

std::vector<std::string> files_in(const std::string& folder) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder)) files.push_back(entry.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

bool matches(const std::string& text, const std::string& pattern) {
  return std::regex_match(text, std::regex(pattern));
}

double json_number(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\"" + key + "\": (" + number + ")")))
    throw std::runtime_error("no number " + key + " in " + text);
  return std::stod(m[1]);
}

std::string isod(const std::string& db, const std::string& name) { return quoted(db + "/" + name + ".isod"); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// index
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(index_skips_a_corrupt_mesh_lists_it_and_resumes) {
  const Workspace& w = workspace();
  const std::string db = w.folder("resume") + "/db";
  const std::string command = "index " + quoted(w.meshes()) + " -o " + quoted(db) + small_options + " --json";

  // A folder input: every mesh inside, the broken one reported, the others indexed, exit 1.
  const Result first = w.run(command);
  BOOST_TEST(first.code == 1);
  BOOST_TEST(matches(first.out, R"(\{"indexed": 5, "kept": 0, "failed": \[\{"file": "[^"]*/broken\.off", "error": "[^"]+"\}\], "changed": \[\], "seconds": )" +
                                    number + R"(\}\n)"));
  BOOST_TEST(first.err.find("broken.off") != std::string::npos);
  const std::vector<std::string> expected = {"ellipsoid.isod", "flat_strip.isod", "isomatch_database.txt",
                                             "rolled_strip.isod", "sphere.isod", "torus.isod"};
  BOOST_TEST(files_in(db) == expected, boost::test_tools::per_element());  // no temporary left over
  for (const char* name : {"sphere", "ellipsoid", "torus", "flat_strip", "rolled_strip"}) {
    const Shape_descriptor d = read_descriptor(db + "/" + name + ".isod");
    BOOST_TEST(d.name == name);
    BOOST_TEST(d.parameters.number_of_reference_points == 12u);
    BOOST_TEST(d.parameters.histogram_bins == 10);
    BOOST_TEST(d.parameters.esig_surface_points == 600u);
    BOOST_TEST(d.parameters.maximum_number_of_samples == 40u);
  }

  // Resume: nothing recomputed, files untouched (the broken mesh is tried again and fails again).
  std::map<std::string, fs::file_time_type> times;
  for (const auto& file : expected) times[file] = fs::last_write_time(db + "/" + file);
  const Result second = w.run(command);
  BOOST_TEST(second.code == 1);
  BOOST_TEST(json_number(second.out, "indexed") == 0);
  BOOST_TEST(json_number(second.out, "kept") == 5);
  for (const auto& file : expected) BOOST_CHECK_MESSAGE(fs::last_write_time(db + "/" + file) == times[file], file + " was rewritten");

  // A mesh edited after its descriptor is described again; the others are kept.
  fs::last_write_time(w.mesh("torus"), times["torus.isod"] + std::chrono::seconds(2));
  const Result third = w.run(command);
  BOOST_TEST(third.code == 1);
  BOOST_TEST(json_number(third.out, "indexed") == 1);
  BOOST_TEST(json_number(third.out, "kept") == 4);
  BOOST_TEST((fs::last_write_time(db + "/torus.isod") != times["torus.isod"]));
  BOOST_TEST((fs::last_write_time(db + "/sphere.isod") == times["sphere.isod"]));
  fs::last_write_time(w.mesh("torus"), times["torus.isod"] - std::chrono::seconds(60));

  // Other settings on the same database: refused (usage), nothing written.
  const Result other = w.run("index " + quoted(w.mesh("sphere")) + " -o " + quoted(db) + " --refs 13 --bins 10");
  BOOST_TEST(other.code == 2);
  BOOST_TEST(other.err.find("number_of_reference_points=12") != std::string::npos);
  BOOST_TEST(other.err.find("number_of_reference_points=13") != std::string::npos);
  BOOST_TEST((fs::last_write_time(db + "/sphere.isod") == times["sphere.isod"]));
}

BOOST_AUTO_TEST_CASE(index_reads_lists_of_meshes) {
  const Workspace& w = workspace();
  const std::string folder = w.folder("list");
  // Relative paths are relative to the list's folder; blank and # lines are skipped.
  write_bytes(folder + "/list.txt", "# two shapes\n../meshes/sphere.off\n\n  " + w.mesh("torus") + "  \n");
  const Result r = w.run("index @" + quoted(folder + "/list.txt") + " -o " + quoted(folder + "/db") + small_options);
  BOOST_TEST(r.code == 0);
  BOOST_TEST(r.out.find("2 indexed, 0 kept, 0 failed") != std::string::npos);
  BOOST_TEST(fs::exists(folder + "/db/sphere.isod"));
  BOOST_TEST(fs::exists(folder + "/db/torus.isod"));

  write_bytes(folder + "/bad_list.txt", "sphere.off\nnotes.txt\n");
  BOOST_TEST(w.run("index @" + quoted(folder + "/bad_list.txt") + " -o " + quoted(folder + "/db2")).code == 1);
  BOOST_TEST(w.run("index @" + quoted(folder + "/missing.txt") + " -o " + quoted(folder + "/db2")).code == 1);
  BOOST_TEST(!fs::exists(folder + "/db2"));
}

BOOST_AUTO_TEST_CASE(index_lists_what_validation_repaired) {
  const Workspace& w = workspace();
  const std::string folder = w.folder("index_repairs");
  // The sphere with its last face written twice: removed, and said so.
  std::istringstream off(read_bytes(w.mesh("sphere")));
  std::string magic, line;
  std::size_t vertices = 0, faces = 0, edges = 0;
  off >> magic >> vertices >> faces >> edges;
  std::getline(off, line);
  std::vector<std::string> body;
  while (std::getline(off, line))
    if (!line.empty()) body.push_back(line);
  BOOST_TEST_REQUIRE(body.size() == vertices + faces);
  std::string text = magic + "\n" + std::to_string(vertices) + " " + std::to_string(faces + 1) + " 0\n";
  for (const auto& l : body) text += l + "\n";
  write_bytes(folder + "/twice.off", text + body.back() + "\n");
  const Result r = w.run("index " + quoted(folder + "/twice.off") + " " + quoted(w.mesh("torus")) + " -o " +
                         quoted(folder + "/db") + small_options + " --json");
  BOOST_TEST(r.code == 0);
  BOOST_TEST(matches(r.out, R"(.*"changed": \[\{"file": "[^"]*/twice\.off", "changes": \["1 duplicated faces removed"\]\}\].*\n)"),
             r.out);
  BOOST_TEST(r.err.find("twice.off: validation: 1 duplicated faces removed") != std::string::npos, r.err);
  BOOST_TEST(r.err.find("torus.off: validation") == std::string::npos, r.err);
}

BOOST_AUTO_TEST_CASE(index_usage_errors) {
  const Workspace& w = workspace();
  const std::string folder = w.folder("index_usage");
  const std::string sphere = quoted(w.mesh("sphere")), db = quoted(folder + "/db");
  BOOST_TEST(w.run("index " + sphere).code == 2);                         // no -o
  BOOST_TEST(w.run("index -o " + db).code == 2);                          // no input
  BOOST_TEST(w.run("index " + sphere + " -o " + db + " --sampling best").code == 2);
  BOOST_TEST(w.run("index " + sphere + " -o " + db + " --refs 0").code == 2);
  BOOST_TEST(w.run("index " + sphere + " -o " + db + " --jobs x").code == 2);
  BOOST_TEST(w.run("index " + sphere + " -o " + db + " --colour red").code == 2);
  BOOST_TEST(w.run("index " + quoted(w.classes()) + " -o " + db).code == 2);  // not a mesh: use @list
  // Two inputs with the same shape name.
  fs::create_directories(folder + "/copy");
  fs::copy_file(w.mesh("sphere"), folder + "/copy/sphere.off");
  const Result duplicate = w.run("index " + sphere + " " + quoted(folder + "/copy/sphere.off") + " -o " + db);
  BOOST_TEST(duplicate.code == 2);
  BOOST_TEST(duplicate.err.find("'sphere'") != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/db"));  // refused before anything was created
}

BOOST_AUTO_TEST_CASE(shards_merge_into_the_database_of_one_run) {
  const Workspace& w = workspace();
  const std::string whole = shared_database(), folder = w.folder("shards");
  std::string inputs;  // the order of shared_database()
  for (const char* name : {"sphere", "ellipsoid", "torus", "flat_strip", "rolled_strip"})
    inputs += " " + quoted(w.mesh(name));

  // Round robin over the input list: shard 0/2 gets positions 0, 2, 4, shard 1/2 positions 1, 3.
  const Result zero = w.run("index" + inputs + " -o " + quoted(folder + "/db0") + small_options + " --shard 0/2 --json");
  const Result one = w.run("index" + inputs + " -o " + quoted(folder + "/db1") + small_options + " --shard 1/2 --json");
  BOOST_TEST(zero.code == 0);
  BOOST_TEST(one.code == 0);
  BOOST_TEST(json_number(zero.out, "indexed") == 3);
  BOOST_TEST(json_number(one.out, "indexed") == 2);
  BOOST_TEST(fs::exists(folder + "/db0/torus.isod"));
  BOOST_TEST(fs::exists(folder + "/db1/ellipsoid.isod"));

  const Result merged = w.run("merge " + quoted(folder + "/db0") + " " + quoted(folder + "/db1") + " -o " +
                              quoted(folder + "/merged") + " --json");
  BOOST_TEST(merged.code == 0);
  BOOST_TEST(merged.out == "{\"databases\": 2, \"copied\": 5, \"already_present\": 0}\n");
  BOOST_TEST(files_in(folder + "/merged") == files_in(whole), boost::test_tools::per_element());
  for (const std::string& file : files_in(whole))
    BOOST_CHECK_MESSAGE(read_bytes(folder + "/merged/" + file) == read_bytes(whole + "/" + file), file + " differs");

  // Merging again, or into one of the inputs, copies only what is missing.
  const Result again = w.run("merge " + quoted(folder + "/db0") + " " + quoted(folder + "/db1") + " -o " +
                             quoted(folder + "/merged"));
  BOOST_TEST(again.code == 0);
  BOOST_TEST(again.out.find("5 descriptors (0 copied, 5 already there) from 2 databases") != std::string::npos);
  BOOST_TEST(w.run("merge " + quoted(folder + "/db1") + " -o " + quoted(folder + "/db0")).code == 0);
  BOOST_TEST(files_in(folder + "/db0") == files_in(whole), boost::test_tools::per_element());

  // Several shards may also write into one shared folder.
  for (const char* shard : {"0/3", "1/3", "2/3"})
    BOOST_TEST(w.run("index" + inputs + " -o " + quoted(folder + "/shared") + small_options + " --shard " + shard).code == 0);
  for (const std::string& file : files_in(whole))
    BOOST_CHECK_MESSAGE(read_bytes(folder + "/shared/" + file) == read_bytes(whole + "/" + file), file + " differs");
}

BOOST_AUTO_TEST_CASE(merge_refuses_other_parameters_and_conflicting_descriptors) {
  const Workspace& w = workspace();
  const std::string whole = shared_database(), folder = w.folder("merge_errors");
  const std::string sphere = quoted(w.mesh("sphere")), torus = quoted(w.mesh("torus"));
  BOOST_TEST_REQUIRE(w.run("index " + sphere + " -o " + quoted(folder + "/refs13") + " --refs 13 --bins 10 --esig-surface-points 600 --maximum-number-of-samples 40").code == 0);
  const Result other = w.run("merge " + quoted(whole) + " " + quoted(folder + "/refs13") + " -o " + quoted(folder + "/out"));
  BOOST_TEST(other.code == 2);
  BOOST_TEST(other.err.find("number_of_reference_points=12") != std::string::npos);
  BOOST_TEST(other.err.find("number_of_reference_points=13") != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/out"));
  // An existing output made with other parameters is refused as well, and left as it was.
  BOOST_TEST(w.run("merge " + quoted(whole) + " -o " + quoted(folder + "/refs13")).code == 2);
  BOOST_TEST(files_in(folder + "/refs13") == std::vector<std::string>({"isomatch_database.txt", "sphere.isod"}),
             boost::test_tools::per_element());

  // The name "sphere" with another shape's descriptor (the torus mesh copied as sphere.off).
  fs::create_directories(folder + "/impostor");
  fs::copy_file(w.mesh("torus"), folder + "/impostor/sphere.off");
  BOOST_TEST_REQUIRE(w.run("index " + quoted(folder + "/impostor/sphere.off") + " -o " + quoted(folder + "/impostor_db") + small_options).code == 0);
  const Result conflict = w.run("merge " + quoted(whole) + " " + quoted(folder + "/impostor_db") + " -o " + quoted(folder + "/out"));
  BOOST_TEST(conflict.code == 1);
  BOOST_TEST(conflict.err.find("'sphere' has different descriptors") != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/out"));

  // A damaged descriptor in an input: refused before anything is written.
  fs::create_directories(folder + "/damaged");
  for (const std::string& file : files_in(whole)) fs::copy_file(whole + "/" + file, folder + "/damaged/" + file);
  std::string bytes = read_bytes(folder + "/damaged/torus.isod");
  bytes[bytes.size() / 2] ^= 0x20;
  write_bytes(folder + "/damaged/torus.isod", bytes);
  const Result damaged = w.run("merge " + quoted(folder + "/damaged") + " -o " + quoted(folder + "/out"));
  BOOST_TEST(damaged.code == 1);
  BOOST_TEST(damaged.err.find("torus.isod") != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/out"));

  BOOST_TEST(w.run("merge -o " + quoted(folder + "/out")).code == 2);
  BOOST_TEST(w.run("merge " + quoted(whole)).code == 2);
  BOOST_TEST(w.run("merge " + quoted(folder + "/impostor") + " -o " + quoted(folder + "/out")).code == 1);  // not a database
  for (const char* shard : {"2/2", "0/0", "1", "a/2", "-1/2", "1/2/3"})
    BOOST_TEST(w.run("index " + torus + " -o " + quoted(folder + "/out") + " --shard " + shard).code == 2);
  BOOST_TEST(!fs::exists(folder + "/out"));
}

// ---------------------------------------------------------------------------------------------
// match
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(a_compact_database_ranks_as_the_full_one) {
  const Workspace& w = workspace();
  const std::string full = shared_database(), folder = w.folder("compact"), db = folder + "/db";
  std::string inputs;
  for (const char* name : {"sphere", "ellipsoid", "torus", "flat_strip", "rolled_strip"})
    inputs += " " + quoted(w.mesh(name));
  BOOST_TEST_REQUIRE(w.run("index" + inputs + " -o " + quoted(db) + small_options + " --compact --jobs 2").code == 0);
  BOOST_TEST(read_bytes(db + "/isomatch_database.txt").find("\nisod_format 5\n") != std::string::npos);
  for (const char* name : {"sphere", "ellipsoid", "torus", "flat_strip", "rolled_strip"}) {
    BOOST_TEST(read_isod_version(db + "/" + name + ".isod") == 5u);
    BOOST_TEST(fs::file_size(db + "/" + name + ".isod") < fs::file_size(full + "/" + name + ".isod"));
  }
  // describe --compact writes the file index --compact writes.
  BOOST_TEST(w.run("describe " + quoted(w.mesh("torus")) + " -o " + quoted(folder + "/torus.isod") + small_options +
                   " --compact").code == 0);
  BOOST_TEST(read_bytes(folder + "/torus.isod") == read_bytes(db + "/torus.isod"));
  // BGM, ShapeDNA and combined: the full database's matrices, to the last digit.
  for (const char* method : {"bgm", "shapedna", "combined"}) {
    BOOST_TEST_CONTEXT(method) {
      const std::string a = folder + "/full_" + method + ".csv", b = folder + "/compact_" + method + ".csv";
      BOOST_TEST(w.run("distances " + quoted(full) + " --method " + method + " -o " + quoted(a)).code == 0);
      BOOST_TEST(w.run("distances " + quoted(db) + " --method " + method + " -o " + quoted(b)).code == 0);
      BOOST_TEST(read_bytes(a) == read_bytes(b));
    }
  }
  // A database keeps its layout: indexing into it with the other one is refused, nothing written.
  const Result mixed = w.run("index " + quoted(w.mesh("sphere")) + " -o " + quoted(db) + small_options);
  BOOST_TEST(mixed.code != 0);
  BOOST_TEST(mixed.err.find("compact") != std::string::npos);
  BOOST_TEST(read_isod_version(db + "/sphere.isod") == 5u);
}

BOOST_AUTO_TEST_CASE(match_json_and_correspondence) {
  const Workspace& w = workspace();
  const std::string db = shared_database(), folder = w.folder("match");
  const std::string pattern = R"(\{"method": "bgm", "dissimilarity": )" + number + R"(, "seconds": )" + number + R"(\}\n)";

  const Result self = w.run("match " + isod(db, "torus") + " " + isod(db, "torus") + " --json");
  BOOST_TEST(self.code == 0);
  BOOST_TEST(matches(self.out, pattern));
  BOOST_TEST(json_number(self.out, "dissimilarity") == 0.0);

  const std::string csv = folder + "/pairs.csv";
  const Result pair =
      w.run("match " + isod(db, "sphere") + " " + isod(db, "torus") + " --json --correspondence " + quoted(csv));
  BOOST_TEST(pair.code == 0);
  BOOST_TEST(matches(pair.out, pattern));
  const double delta = json_number(pair.out, "dissimilarity");
  BOOST_TEST(delta > 0.0);

  // One line per reference point of A: a permutation of B's, costs summing to delta.
  std::istringstream lines(read_bytes(csv));
  std::string line;
  std::getline(lines, line);
  BOOST_TEST(line == "reference_a,reference_b,cost,ax,ay,az,bx,by,bz");
  const Shape_descriptor a = read_descriptor(db + "/sphere.isod"), b = read_descriptor(db + "/torus.isod");
  std::vector<bool> used(b.number_of_references(), false);
  double sum = 0;
  std::size_t rows = 0;
  while (std::getline(lines, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) v.push_back(std::stod(cell));
    BOOST_REQUIRE(v.size() == 9u);
    BOOST_TEST(v[0] == static_cast<double>(rows));
    const auto j = static_cast<std::size_t>(v[1]);
    BOOST_REQUIRE(j < used.size());
    BOOST_TEST(!used[j]);
    used[j] = true;
    sum += v[2];
    for (int c = 0; c < 3; ++c) {
      BOOST_TEST(v[3 + c] == a.samples[rows][c]);
      BOOST_TEST(v[6 + c] == b.samples[j][c]);
    }
    ++rows;
  }
  BOOST_TEST(rows == a.number_of_references());
  // Each row's cost is the real L1 distance of the pair; delta* is the optimum of the descriptors
  // rounded to multiples of 2^-20, so the sum is within r d 2^-20 of it.
  const double rounding = static_cast<double>(rows * a.pssd.cols()) * std::ldexp(1., -20);
  BOOST_TEST(std::abs(sum - delta) <= rounding);

  // Symmetric; FV names its method.
  const Result reverse = w.run("match " + isod(db, "torus") + " " + isod(db, "sphere") + " --json");
  BOOST_TEST(json_number(reverse.out, "dissimilarity") == delta, boost::test_tools::tolerance(1e-12));
  const Result fv = w.run("match " + isod(db, "sphere") + " " + isod(db, "torus") + " --method fv --json");
  BOOST_TEST(fv.code == 0);
  BOOST_TEST(matches(fv.out, R"(\{"method": "fv", "dissimilarity": )" + number + R"(, "seconds": )" + number + R"(\}\n)"));
  // combined is the geometric mean of BGM per reference point and the distance of the Weyl
  // spectra (combined_dissimilarity()).
  const double spectrum = weyl_spectrum_distance(weyl_spectrum(a), weyl_spectrum(b));
  const Result combined = w.run("match " + isod(db, "sphere") + " " + isod(db, "torus") + " --method combined --json");
  BOOST_TEST(combined.code == 0);
  BOOST_TEST(spectrum > 0.0);
  BOOST_TEST(json_number(combined.out, "dissimilarity") ==
                 combined_dissimilarity(delta, a.number_of_references(), spectrum),
             boost::test_tools::tolerance(1e-9));

  // A mesh against an .isod is described with the .isod's settings: its own descriptor is at 0.
  const Result mesh = w.run("match " + quoted(w.mesh("ellipsoid")) + " " + isod(db, "ellipsoid") + " --json");
  BOOST_TEST(mesh.code == 0);
  BOOST_TEST(json_number(mesh.out, "dissimilarity") == 0.0);
}

BOOST_AUTO_TEST_CASE(match_errors_leave_no_output) {
  const Workspace& w = workspace();
  const std::string db = shared_database(), folder = w.folder("match_errors");
  const std::string csv = quoted(folder + "/pairs.csv");
  // Descriptors of other settings: bad input, and no correspondence file.
  const std::string other = folder + "/other";
  BOOST_TEST(w.run("index " + quoted(w.mesh("sphere")) + " -o " + quoted(other) + " --refs 8 --bins 10 --esig-surface-points 600 "
                   "--maximum-number-of-samples 40").code == 0);
  const Result mismatch = w.run("match " + isod(db, "sphere") + " " + isod(other, "sphere") + " --correspondence " + csv);
  BOOST_TEST(mismatch.code == 1);
  BOOST_TEST(mismatch.err.find("number_of_reference_points=8") != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/pairs.csv"));
  // A corrupted descriptor.
  std::string bytes = read_bytes(db + "/torus.isod");
  bytes[bytes.size() / 2] ^= 0x40;
  write_bytes(folder + "/corrupt.isod", bytes);
  BOOST_TEST(w.run("match " + isod(db, "sphere") + " " + quoted(folder + "/corrupt.isod") + " --correspondence " + csv).code == 1);
  BOOST_TEST(!fs::exists(folder + "/pairs.csv"));
  BOOST_TEST(w.run("match " + isod(db, "sphere") + " " + quoted(folder + "/missing.off")).code == 1);
  // Usage.
  BOOST_TEST(w.run("match " + isod(db, "sphere")).code == 2);
  BOOST_TEST(w.run("match " + isod(db, "sphere") + " " + isod(db, "torus") + " --method lsa").code == 2);
  BOOST_TEST(w.run("match " + isod(db, "sphere") + " " + isod(db, "torus") + " --method fv --correspondence " + csv).code == 2);
  BOOST_TEST(w.run("match " + isod(db, "sphere") + " " + isod(db, "torus") + " --refs 5").code == 2);
  BOOST_TEST(!fs::exists(folder + "/pairs.csv"));
}

// ---------------------------------------------------------------------------------------------
// query
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(query_ranks_the_database) {
  const Workspace& w = workspace();
  const std::string db = shared_database();
  const std::string result = R"(\{"name": "[a-z_]+", "dissimilarity": )" + number + R"(\})";
  for (const char* method : {"bgm", "fv", "shapedna", "combined"}) {
    const Result r = w.run("query " + quoted(db) + " " + isod(db, "rolled_strip") + " --method " + method + " --json");
    BOOST_TEST(r.code == 0);
    // The default K (1000) exceeds the 5 shapes: the search is the exhaustive one.
    BOOST_TEST(matches(r.out, R"(\{"method": ")" + std::string(method) +
                                  R"(", "query": "rolled_strip", "search": "exact", "candidates": null, "shapes": 5, )"
                                  R"("results": \[)" + result + "(?:, " + result + R"()*\]\}\n)"));
    // Every shape once, best first: the query itself at 0.
    std::vector<double> values;
    const std::regex one(R"("dissimilarity": ()" + number + ")");
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), one); it != std::sregex_iterator(); ++it)
      values.push_back(std::stod((*it)[1]));
    BOOST_TEST(values.size() == 5u);
    BOOST_TEST(std::is_sorted(values.begin(), values.end()));
    BOOST_TEST(r.out.find(R"("results": [{"name": "rolled_strip", "dissimilarity": 0})") != std::string::npos);

    // --top K, and a mesh query (described with the database's settings) ranks the same.
    const Result top = w.run("query " + quoted(db) + " " + isod(db, "rolled_strip") + " --method " + method + " --top 2 --json");
    const Result mesh = w.run("query " + quoted(db) + " " + quoted(w.mesh("rolled_strip")) + " --method " + method + " --top 2 --json");
    BOOST_TEST(top.code == 0);
    BOOST_TEST(mesh.code == 0);
    BOOST_TEST(std::distance(std::sregex_iterator(top.out.begin(), top.out.end(), one), std::sregex_iterator()) == 2);
    BOOST_TEST(mesh.out == top.out);
  }
}

BOOST_AUTO_TEST_CASE(query_exact_and_two_stage) {
  const Workspace& w = workspace();
  const std::string db = shared_database();
  const std::string query = "query " + quoted(db) + " " + isod(db, "rolled_strip");
  const std::regex one(R"re("name": "([a-z_]+)", "dissimilarity": ()re" + number + ")");
  auto results = [&](const std::string& out) {
    std::vector<std::pair<std::string, std::string>> list;
    for (auto it = std::sregex_iterator(out.begin(), out.end(), one); it != std::sregex_iterator(); ++it)
      list.emplace_back((*it)[1], (*it)[2]);
    return list;
  };
  for (const char* method : {"bgm", "combined", "fv", "shapedna"}) {
    const std::string with_method = query + " --method " + method;
    const Result exact = w.run(with_method + " --exact --json");
    const Result text = w.run(with_method + " --exact");
    BOOST_TEST(exact.code == 0);
    BOOST_TEST(exact.out.find(R"("search": "exact", "candidates": null)") != std::string::npos);
    // --exact prints what query printed before the two-stage search existed: no search line.
    BOOST_TEST(text.out.rfind("query rolled_strip (" + std::string(method) + ") against 5 shapes of " + db + "\n", 0) == 0);
    // K >= the database: the exhaustive ranking, to the printed bit.
    BOOST_TEST(w.run(with_method + " --json").out == exact.out);
    BOOST_TEST(w.run(with_method + " --candidates 5 --json").out == exact.out);
    const Result two = w.run(with_method + " --candidates 2 --json");
    BOOST_TEST(two.code == 0);
    const bool has_exact_stage = std::string(method) == "bgm" || std::string(method) == "combined";
    if (has_exact_stage) {
      // Two shapes, each with its exact dissimilarity (the same digits as in the exhaustive run).
      BOOST_TEST(two.out.find(R"("search": "two_stage", "candidates": 2, "shapes": 5)") != std::string::npos);
      const auto all = results(exact.out), kept = results(two.out);
      BOOST_TEST(kept.size() == 2u);
      for (const auto& entry : kept) BOOST_TEST((std::find(all.begin(), all.end(), entry) != all.end()));
      BOOST_TEST(kept.front().first == "rolled_strip");
      BOOST_TEST(w.run(with_method + " --candidates 2").out.find("two-stage search: the 2 FV-nearest shapes") !=
                 std::string::npos);
      // --top beyond the candidates cannot be honoured.
      BOOST_TEST(w.run(with_method + " --candidates 2 --top 3").code == 2);
    } else {
      BOOST_TEST(two.out == exact.out);  // fv and shapedna are exhaustive scans whatever K
    }
  }
  BOOST_TEST(w.run(query + " --exact --candidates 3").code == 2);
  BOOST_TEST(w.run(query + " --candidates 0").code == 2);
}

BOOST_AUTO_TEST_CASE(query_errors) {
  const Workspace& w = workspace();
  const std::string db = shared_database(), folder = w.folder("query_errors");
  BOOST_TEST(w.run("query " + quoted(folder + "/none") + " " + isod(db, "torus")).code == 1);   // no database
  BOOST_TEST(w.run("query " + quoted(folder) + " " + isod(db, "torus")).code == 1);             // no manifest
  BOOST_TEST(w.run("query " + quoted(db) + " " + quoted(w.mesh("broken"))).code == 1);
  BOOST_TEST(w.run("query " + quoted(db)).code == 2);
  BOOST_TEST(w.run("query " + quoted(db) + " " + isod(db, "torus") + " --top 0").code == 2);
  // An .isod of other settings cannot be ranked against the database.
  const std::string other = folder + "/other";
  BOOST_TEST(w.run("index " + quoted(w.mesh("torus")) + " -o " + quoted(other) + " --refs 8 --bins 10 --esig-surface-points 600 "
                   "--maximum-number-of-samples 40").code == 0);
  BOOST_TEST(w.run("query " + quoted(db) + " " + isod(other, "torus")).code == 1);
}

// ---------------------------------------------------------------------------------------------
// distances and evaluate
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(distances_then_evaluate) {
  const Workspace& w = workspace();
  const std::string db = shared_database(), folder = w.folder("distances");
  for (const char* method : {"bgm", "fv", "sorted", "shapedna", "combined"}) {
    const std::string matrix = folder + "/" + method + ".csv";
    const Result r = w.run("distances " + quoted(db) + " --method " + method + " -o " + quoted(matrix) + " --jobs 2");
    BOOST_TEST(r.code == 0);
    const Dissimilarity_table table = read_dissimilarity_csv(matrix);
    const std::vector<std::string> names = {"ellipsoid", "flat_strip", "rolled_strip", "sphere", "torus"};
    BOOST_TEST(table.names == names, boost::test_tools::per_element());
    BOOST_TEST((table.values == table.values.transpose()));
    BOOST_TEST((table.values.diagonal().array() == 0.0).all());
    BOOST_TEST((table.values.array() >= 0.0).all());
    // The same numbers with one thread.
    const Result one = w.run("distances " + quoted(db) + " --method " + method + " -o " + quoted(matrix + ".1") + " --jobs 1");
    BOOST_TEST(one.code == 0);
    BOOST_TEST(read_bytes(matrix + ".1") == read_bytes(matrix));

    const std::string measures = R"(\{"NN": )" + number + R"(, "FT": )" + number + R"(, "ST": )" + number + R"(, "E": )" +
                                 number + R"(, "DCG": )" + number + R"(, "mAP": )" + number + R"(, "P50": )" + number +
                                 R"(, "P100": )" + number + R"(, "pr_curve": \[\[)" + number + ", " + number +
                                 R"(\](?:, \[)" + number + ", " + number + R"(\]){19}\]\}\n)";
    for (const char* column : {"fine", "coarse"}) {
      const Result e = w.run("evaluate " + quoted(matrix) + " --classes " + quoted(w.classes()) + " --column " + column + " --json");
      BOOST_TEST(e.code == 0);
      BOOST_TEST(matches(e.out, measures));
      const Result text = w.run("evaluate " + quoted(matrix) + " --classes " + quoted(w.classes()) + " --column " + column);
      BOOST_TEST(text.code == 0);
      BOOST_TEST(text.out.find("NN") != std::string::npos);
    }
    // The fine classification (the first column, the default) has three singleton classes:
    // they are reported, not averaged.
    const Result fine = w.run("evaluate " + quoted(matrix) + " --classes " + quoted(w.classes()));
    BOOST_TEST(fine.out.find("2 queries, 3 left out") != std::string::npos);
  }
  const std::string matrix = quoted(folder + "/bgm.csv");
  BOOST_TEST(w.run("evaluate " + matrix).code == 2);  // no --classes
  BOOST_TEST(w.run("evaluate " + matrix + " --classes " + quoted(w.classes()) + " --column medium").code == 1);
  BOOST_TEST(w.run("evaluate " + quoted(folder + "/missing.csv") + " --classes " + quoted(w.classes())).code == 1);
  BOOST_TEST(w.run("distances " + quoted(db)).code == 2);  // no -o
  BOOST_TEST(w.run("distances " + quoted(db) + " -o " + matrix + " --method xyz").code == 2);
}

BOOST_AUTO_TEST_CASE(distances_of_a_damaged_database_writes_nothing) {
  const Workspace& w = workspace();
  const std::string folder = w.folder("damaged");
  const std::string db = folder + "/db";
  fs::copy(shared_database(), db);
  std::string bytes = read_bytes(db + "/torus.isod");
  bytes.resize(bytes.size() / 2);  // as if truncated by a crash of another program
  write_bytes(db + "/torus.isod", bytes);
  const Result fresh = w.run("distances " + quoted(db) + " -o " + quoted(folder + "/m.csv"));
  BOOST_TEST(fresh.code == 1);
  BOOST_TEST(fresh.err.find("torus.isod") != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/m.csv"));
  // An existing output keeps its previous content.
  write_bytes(folder + "/old.csv", "previous\n");
  BOOST_TEST(w.run("distances " + quoted(db) + " -o " + quoted(folder + "/old.csv")).code == 1);
  BOOST_TEST(read_bytes(folder + "/old.csv") == "previous\n");
  const std::vector<std::string> expected = {"db", "old.csv"};
  BOOST_TEST(files_in(folder) == expected, boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(errors_about_a_mesh_name_its_file_and_keep_their_exit_code) {
  const std::string folder = workspace().folder("named_errors");
  const std::string triangle = folder + "/triangle.off";
  write_bytes(triangle, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  // Too many eigenvalues for 3 vertices: a parameter problem (usage exit code), about this file.
  const Result spectrum = workspace().run("spectrum " + quoted(triangle) + " --k 11");
  BOOST_TEST(spectrum.code == 2);
  BOOST_TEST(spectrum.err.find(triangle + ": 11 eigenvalues asked for") != std::string::npos);
  // A mesh the reader rejects: input exit code, the file named once.
  const Result broken = workspace().run("describe " + quoted(workspace().mesh("broken")) + " -o " +
                                        quoted(folder + "/broken.isod"));
  BOOST_TEST(broken.code == 1);
  BOOST_TEST(broken.err.find(workspace().mesh("broken")) != std::string::npos);
  BOOST_TEST(!fs::exists(folder + "/broken.isod"));
}
