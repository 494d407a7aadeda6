// Descriptor databases (manifest, parameter checks, resume detection) and the dissimilarities
// between shape descriptors (symmetry, zero diagonal, thread-count independence, ranking).
#define BOOST_TEST_MODULE descriptor_database
#include <boost/test/unit_test.hpp>

#include <isomatch/descriptor_database.h>
#include <isomatch/exceptions.h>
#include <isomatch/mesh_io.h>
#include <isomatch/shape_generators.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <unistd.h>

#include "test_support.h"

namespace fs = std::filesystem;
using namespace isomatch;
using namespace isomatch::test_support;

namespace {

const Matching_method all_methods[] = {Matching_method::bipartite, Matching_method::fiedler, Matching_method::sorted,
                                       Matching_method::shape_dna,
                                       Matching_method::combined};

/// Small settings so that each shape is described in well under a second.
Descriptor_parameters small_parameters() {
  Descriptor_parameters p;
  p.esig_surface_points = 1000;
  p.number_of_reference_points = 20;
  p.maximum_number_of_samples = 60;
  return p;
}

Mesh scaled(Mesh mesh, double sx, double sy, double sz) {
  for (auto v : mesh.vertices()) {
    const Point_3 p = mesh.point(v);
    mesh.point(v) = Point_3(sx * p.x(), sy * p.y(), sz * p.z());
  }
  return mesh;
}

Shape_descriptor describe(const Mesh& mesh, const std::string& name) {
  Shape_descriptor d =
      internal::describe_shape(internal::to_triangle_arrays(mesh, parameters::default_values()), small_parameters());
  d.name = name;
  return d;
}

/// The test shapes, described once for the whole suite. sphere_x2 is the sphere scaled by 2
/// (exact in floating point) and flat_strip / rolled_strip are an exactly isometric pair.
const std::vector<Shape_descriptor>& shapes() {
  static const std::vector<Shape_descriptor> descriptors = [] {
    std::vector<Shape_descriptor> d;
    d.push_back(describe(make_icosphere(3), "sphere"));
    d.push_back(describe(scaled(make_icosphere(3), 2, 2, 2), "sphere_x2"));
    d.push_back(describe(scaled(make_icosphere(3), 1.6, 1.0, 0.7), "ellipsoid"));
    d.push_back(describe(make_torus(1.0, 0.4, 40, 16), "torus_thick"));
    d.push_back(describe(make_torus(1.0, 0.25, 48, 12), "torus_thin"));
    d.push_back(describe(make_flat_strip(4.0, 1.0, 40, 10), "flat_strip"));
    d.push_back(describe(make_rolled_strip(4.0, 1.0, 40, 10, 1.0), "rolled_strip"));
    return d;
  }();
  return descriptors;
}

/// The descriptor `d` would have with only its first r reference points: the PSSD rows and
/// geodesics truncated and the Fiedler order recomputed (a PSSD depends on Q, not on r).
Shape_descriptor truncated(const Shape_descriptor& d, std::size_t r, const std::string& name) {
  Shape_descriptor t = d;
  const auto rows = static_cast<Eigen::Index>(r);
  t.name = name;
  t.pssd = d.pssd.topRows(rows);
  t.reference_geodesics = d.reference_geodesics.topLeftCorner(rows, rows);
  t.fiedler = fiedler_feature(t.pssd, t.reference_geodesics);
  // The distributions over all of Q at r levels (from the finer levels, as dissimilarity() does).
  t.sorted_feature = coarser_sorted_pssd_feature(d.sorted_feature, d.number_of_references(), r);
  return t;
}

bool message_contains(const std::exception& e, const std::string& text) {
  return std::string(e.what()).find(text) != std::string::npos;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Parameters text and manifest
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(parameters_text_round_trips) {
  const Descriptor_parameters p = non_default_descriptor_parameters();
  BOOST_TEST((parse_descriptor_parameters(p.to_string(), "test") == p));
  BOOST_TEST((parse_descriptor_parameters(Descriptor_parameters().to_string(), "test") == Descriptor_parameters()));
}

BOOST_AUTO_TEST_CASE(parameters_text_refuses_what_to_string_does_not_write) {
  const std::string text = Descriptor_parameters().to_string();
  const std::string without_refs = text.substr(0, text.rfind(" number_of_reference_points="));
  BOOST_CHECK_THROW(parse_descriptor_parameters(without_refs, "test"), Input_error);        // missing key
  BOOST_CHECK_THROW(parse_descriptor_parameters(text + " number_of_reference_points=100", "test"), Input_error);  // repeated key
  BOOST_CHECK_THROW(parse_descriptor_parameters(text + " colour=red", "test"), Input_error);  // unknown key
  std::string bad_value = text;
  bad_value.replace(bad_value.find("histogram_bins=20"), 17, "histogram_bins=x");
  BOOST_CHECK_EXCEPTION(parse_descriptor_parameters(bad_value, "manifest.txt"), Input_error,
                        [](const Input_error& e) { return message_contains(e, "manifest.txt") && message_contains(e, "bins"); });
  std::string bad_choice = text;
  bad_choice.replace(bad_choice.find("sampling_strategy=anchored_fps"), 30, "sampling_strategy=best");
  BOOST_CHECK_THROW(parse_descriptor_parameters(bad_choice, "test"), Input_error);
}

BOOST_AUTO_TEST_CASE(create_writes_a_manifest_that_open_reads) {
  Temporary_folder folder("manifest");
  const std::string db_path = folder / "db/nested";  // parents are created
  Descriptor_parameters p = small_parameters();
  p.sampling_strategy = Sampling_strategy::fps;
  const Descriptor_database created = Descriptor_database::create(db_path, p);
  BOOST_TEST((created.parameters() == p));
  const std::string manifest = read_bytes((fs::path(db_path) / Descriptor_database::manifest_name).string());
  BOOST_TEST(manifest.find("\nformat 1\n") != std::string::npos);
  BOOST_TEST(manifest.find("\nisod_format " + std::to_string(static_cast<std::uint32_t>(Isod_version::full)) + "\n") != std::string::npos);
  BOOST_TEST(manifest.find("\nparameters " + p.to_string() + "\n") != std::string::npos);
  BOOST_TEST((Descriptor_database::open(db_path).parameters() == p));
  BOOST_TEST(Descriptor_database::open(db_path).names().empty());
  // Creating again with the same parameters opens it.
  BOOST_TEST((Descriptor_database::create(db_path, p).parameters() == p));
}

BOOST_AUTO_TEST_CASE(create_refuses_a_database_of_other_parameters) {
  Temporary_folder folder("other_parameters");
  const Descriptor_parameters p = small_parameters();
  Descriptor_parameters q = p;
  q.histogram_bins = 12;
  Descriptor_database::create(folder / "db", p);
  BOOST_CHECK_EXCEPTION(Descriptor_database::create(folder / "db", q), Parameter_error, [&](const Parameter_error& e) {
    return message_contains(e, p.to_string()) && message_contains(e, q.to_string());
  });
}

BOOST_AUTO_TEST_CASE(open_and_create_refuse_folders_that_are_not_databases) {
  Temporary_folder folder("not_database");
  BOOST_CHECK_THROW(Descriptor_database::open(folder / "missing"), Input_error);
  BOOST_CHECK_THROW(Descriptor_database::open(folder.path().string()), Input_error);  // no manifest
  // .isod files of unknown settings are never adopted.
  fs::create_directories(folder / "loose");
  write_bytes(folder / "loose/a.isod", "ISOD");
  BOOST_CHECK_THROW(Descriptor_database::create(folder / "loose", small_parameters()), Input_error);
  // A file where the folder should be.
  write_bytes(folder / "file", "x");
  BOOST_CHECK_THROW(Descriptor_database::create(folder / "file", small_parameters()), Input_error);
  // Manifests of another format, or of another .isod version.
  const std::string parameters_line = "parameters " + small_parameters().to_string() + "\n";
  fs::create_directories(folder / "future");
  write_bytes(folder / "future/isomatch_database.txt", "format 2\nisod_format 1\n" + parameters_line);
  BOOST_CHECK_THROW(Descriptor_database::open(folder / "future"), Input_error);
  fs::create_directories(folder / "old_isod");
  write_bytes(folder / "old_isod/isomatch_database.txt", "format 1\nisod_format 0\n" + parameters_line);
  BOOST_CHECK_THROW(Descriptor_database::open(folder / "old_isod"), Input_error);
  // A database of .isod files without the sorted feature (versions 2 and 3) says what to do.
  fs::create_directories(folder / "version_2");
  write_bytes(folder / "version_2/isomatch_database.txt", "format 1\nisod_format 2\n" + parameters_line);
  try {
    Descriptor_database::open(folder / "version_2");
    BOOST_ERROR("a database of version 2 files was opened");
  } catch (const Input_error& e) {
    BOOST_TEST(std::string(e.what()).find("index the meshes again into a new folder") != std::string::npos);
  }
  fs::create_directories(folder / "incomplete");
  write_bytes(folder / "incomplete/isomatch_database.txt", "format 1\nisod_format 1\n");
  BOOST_CHECK_THROW(Descriptor_database::open(folder / "incomplete"), Input_error);
}

// ---------------------------------------------------------------------------------------------
// Adding, loading, resuming
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(add_and_load_round_trip_in_name_order) {
  Temporary_folder folder("add_load");
  const Descriptor_database db = Descriptor_database::create(folder / "db", small_parameters());
  for (std::size_t k : {3u, 0u, 5u}) db.add(shapes()[k]);  // not in name order
  const std::vector<std::string> expected = {"flat_strip", "sphere", "torus_thick"};
  BOOST_TEST(db.names() == expected, boost::test_tools::per_element());
  BOOST_TEST(db.contains("sphere"));
  BOOST_TEST(!db.contains("torus_thin"));
  const Shape_descriptor loaded = db.load("sphere");
  BOOST_TEST(loaded.name == "sphere");
  BOOST_TEST((loaded.pssd == shapes()[0].pssd));
  BOOST_TEST((loaded.fiedler.feature == shapes()[0].fiedler.feature));
  const std::vector<Shape_descriptor> all = db.load_all();
  BOOST_REQUIRE(all.size() == 3u);
  for (std::size_t k = 0; k < all.size(); ++k) BOOST_TEST(all[k].name == expected[k]);
  // Temporary files of an interrupted write are not shapes.
  write_bytes(folder / "db/cat.isod.tmp.123.0", "partial");
  BOOST_TEST(db.names().size() == 3u);
  BOOST_CHECK_THROW(db.load("torus_thin"), Input_error);
}

BOOST_AUTO_TEST_CASE(add_refuses_other_parameters_and_bad_names) {
  Temporary_folder folder("add_refuses");
  const Descriptor_parameters p = small_parameters();
  Descriptor_parameters q = p;
  q.number_of_reference_points = 10;
  const Descriptor_database db = Descriptor_database::create(folder / "db", q);
  BOOST_CHECK_EXCEPTION(db.add(shapes()[0]), Parameter_error, [&](const Parameter_error& e) {
    return message_contains(e, p.to_string()) && message_contains(e, q.to_string());
  });
  BOOST_TEST(db.names().empty());
  const Descriptor_database good = Descriptor_database::create(folder / "good", p);
  for (const std::string& name : std::vector<std::string>{"", ".", "..", "a/b", "a\\b", "a\nb"}) {
    Shape_descriptor d = shapes()[0];
    d.name = name;
    BOOST_CHECK_THROW(good.add(d), Input_error);
  }
  BOOST_TEST(good.names().empty());
}

BOOST_AUTO_TEST_CASE(load_refuses_a_file_of_another_shape_or_other_parameters) {
  Temporary_folder folder("load_refuses");
  const Descriptor_database db = Descriptor_database::create(folder / "db", small_parameters());
  db.add(shapes()[0]);
  fs::copy_file(db.path("sphere"), db.path("renamed"));
  BOOST_CHECK_THROW(db.load("renamed"), Input_error);
  // A descriptor with other parameters smuggled into the folder.
  Shape_descriptor other = shapes()[3];
  other.parameters.random_seed += 1;
  write_descriptor(db.path("torus_thick"), other);
  BOOST_CHECK_THROW(db.load("torus_thick"), Input_error);
  BOOST_CHECK_THROW(db.load_all(), Input_error);
}

BOOST_AUTO_TEST_CASE(a_compact_database_writes_compact_files_and_matches_as_a_full_one) {
  Temporary_folder folder("compact");
  const Descriptor_parameters p = small_parameters();
  const Descriptor_database full = Descriptor_database::create(folder / "full", p);
  const Descriptor_database compact = Descriptor_database::create(folder / "compact", p, Isod_version::compact);
  BOOST_TEST((compact.isod_version() == Isod_version::compact));
  const std::string manifest = read_bytes((fs::path(compact.folder()) / Descriptor_database::manifest_name).string());
  BOOST_TEST(manifest.find("\nisod_format 5\n") != std::string::npos);
  BOOST_TEST((Descriptor_database::open(compact.folder()).isod_version() == Isod_version::compact));
  for (const Shape_descriptor& d : shapes()) {
    full.add(d);
    compact.add(d);
    BOOST_TEST(read_isod_version(compact.path(d.name)) == 5u);
    BOOST_TEST(fs::file_size(compact.path(d.name)) < fs::file_size(full.path(d.name)));
  }
  // BGM and ShapeDNA read the same values from both layouts: the same matrices, bit for bit.
  const std::vector<Shape_descriptor> a = full.load_all(), b = compact.load_all();
  for (const Matching_method method : {Matching_method::bipartite, Matching_method::shape_dna})
    BOOST_TEST((dissimilarity_matrix(a, method) == dissimilarity_matrix(b, method)));
  // The layout is the database's: another one is refused when creating, loading and merging.
  BOOST_CHECK_THROW(Descriptor_database::create(compact.folder(), p), Parameter_error);
  BOOST_CHECK_THROW(Descriptor_database::create(full.folder(), p, Isod_version::compact), Parameter_error);
  fs::copy_file(full.path(a[0].name), compact.path(a[0].name), fs::copy_options::overwrite_existing);
  BOOST_CHECK_EXCEPTION(compact.load(a[0].name), Input_error,
                        [&](const Input_error& e) { return message_contains(e, compact.path(a[0].name)); });
  BOOST_CHECK_THROW(merge_descriptor_databases({full.folder(), compact.folder()}, folder / "merged"), Parameter_error);
  BOOST_TEST(!fs::exists(folder / "merged"));
}

BOOST_AUTO_TEST_CASE(up_to_date_detection) {
  Temporary_folder folder("up_to_date");
  const std::string mesh_path = folder / "sphere.off";
  write_off(make_icosphere(1), mesh_path);
  const Descriptor_database db = Descriptor_database::create(folder / "db", small_parameters());
  BOOST_TEST(!db.contains_up_to_date("sphere", mesh_path));  // not there yet
  // Times are set explicitly: the test must not depend on the clock's resolution.
  const auto t0 = fs::last_write_time(mesh_path);
  db.add(shapes()[0]);
  fs::last_write_time(db.path("sphere"), t0 + std::chrono::seconds(10));
  BOOST_TEST(db.contains_up_to_date("sphere", mesh_path));
  // Mesh edited after the descriptor, or at the same time.
  fs::last_write_time(mesh_path, t0 + std::chrono::seconds(20));
  BOOST_TEST(!db.contains_up_to_date("sphere", mesh_path));
  fs::last_write_time(mesh_path, t0 + std::chrono::seconds(10));
  BOOST_TEST(!db.contains_up_to_date("sphere", mesh_path));
  fs::last_write_time(mesh_path, t0);
  BOOST_TEST(db.contains_up_to_date("sphere", mesh_path));
  // Missing mesh, corrupted descriptor, descriptor of other parameters.
  BOOST_TEST(!db.contains_up_to_date("sphere", folder / "missing.off"));
  {
    std::fstream file(db.path("sphere"), std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(100);
    file.put('\x5a');
  }
  fs::last_write_time(db.path("sphere"), t0 + std::chrono::seconds(10));
  BOOST_TEST(!db.contains_up_to_date("sphere", mesh_path));
  Shape_descriptor other = shapes()[0];
  other.parameters.random_seed += 1;
  write_descriptor(db.path("sphere"), other);
  fs::last_write_time(db.path("sphere"), t0 + std::chrono::seconds(10));
  BOOST_TEST(!db.contains_up_to_date("sphere", mesh_path));
}

BOOST_AUTO_TEST_CASE(index_meshes_describes_keeps_and_reports) {
  Temporary_folder folder("index_meshes");
  const std::vector<std::string> paths = {folder / "sphere.off", folder / "torus.off", folder / "broken.off"};
  write_off(make_icosphere(2), paths[0]);
  write_off(make_torus(2.0, 0.7, 24, 12), paths[1]);
  write_bytes(paths[2], "OFF\n3 1 0\n0 0 0\n1 0 0\n");  // truncated
  const std::vector<std::string> names = {"sphere", "torus", "broken"};
  const Descriptor_database db = Descriptor_database::create(folder / "db", small_parameters());
  Index_options options;
  options.threads = 2;
  std::size_t started_kept = 99, started_todo = 99, done = 0;
  options.on_start = [&](std::size_t kept, std::size_t todo) { started_kept = kept, started_todo = todo; };
  options.on_done = [&](const Indexed_mesh&) { ++done; };
  const std::vector<Indexed_mesh> first = index_meshes(db, paths, names, options);
  BOOST_TEST(started_kept == 0u);
  BOOST_TEST(started_todo == 3u);
  BOOST_TEST(done == 3u);
  BOOST_TEST_REQUIRE(first.size() == 3u);
  BOOST_TEST((first[0].outcome == Indexed_mesh::Outcome::indexed));
  BOOST_TEST((first[1].outcome == Indexed_mesh::Outcome::indexed));
  BOOST_TEST((first[2].outcome == Indexed_mesh::Outcome::failed));
  BOOST_TEST(first[2].error.rfind(paths[2], 0) == 0u);  // the message starts with the file
  BOOST_TEST(db.names() == std::vector<std::string>({"sphere", "torus"}));
  // The same descriptor as reading and describing the file by hand, byte for byte.
  Shape_descriptor by_hand = describe_shape(read_mesh(paths[0]), small_parameters());
  by_hand.name = "sphere";
  write_descriptor(folder / "by_hand.isod", by_hand);
  BOOST_TEST((read_bytes(db.path("sphere")) == read_bytes(folder / "by_hand.isod")));

  // A second run keeps what is up to date and tries the broken file again.
  const auto t0 = fs::last_write_time(paths[0]);
  for (const auto& name : {"sphere", "torus"}) fs::last_write_time(db.path(name), t0 + std::chrono::seconds(10));
  fs::last_write_time(paths[1], t0);
  done = 0;
  const std::vector<Indexed_mesh> second = index_meshes(db, paths, names, options);
  BOOST_TEST(started_kept == 2u);
  BOOST_TEST(started_todo == 1u);
  BOOST_TEST(done == 1u);
  BOOST_TEST((second[0].outcome == Indexed_mesh::Outcome::kept));
  BOOST_TEST((second[2].outcome == Indexed_mesh::Outcome::failed));

  BOOST_CHECK_THROW(index_meshes(db, paths, {"sphere"}), Parameter_error);
  BOOST_CHECK_THROW(index_meshes(db, {paths[0]}, {"bad/name"}), Parameter_error);
}

// ---------------------------------------------------------------------------------------------
// Dissimilarities
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(method_names) {
  BOOST_TEST(std::string(matching_method_name(Matching_method::bipartite)) == "bgm");
  BOOST_TEST(std::string(matching_method_name(Matching_method::fiedler)) == "fv");
  BOOST_TEST((parse_matching_method("bgm") == Matching_method::bipartite));
  BOOST_TEST((parse_matching_method("fv") == Matching_method::fiedler));
  for (Matching_method method : all_methods) BOOST_TEST((parse_matching_method(matching_method_name(method)) == method));
  BOOST_TEST(std::string(matching_method_name(Matching_method::shape_dna)) == "shapedna");
  BOOST_TEST(std::string(matching_method_name(Matching_method::combined)) == "combined");
  BOOST_TEST(std::string(matching_method_name(Matching_method::sorted)) == "sorted");
  BOOST_CHECK_THROW(parse_matching_method("BGM"), Parameter_error);
}

BOOST_AUTO_TEST_CASE(shape_dna_of_the_sphere_is_its_analytic_spectrum) {
  // The unit sphere's Laplace-Beltrami eigenvalues are l (l + 1), 2l + 1 times each, and its area
  // 4 pi: lambda_2..4 x area = 8 pi, lambda_5..9 = 24 pi, lambda_10,11 = 48 pi (of the seven of
  // l = 3). The FEM eigenvalues of a 642-vertex icosphere lie above them, by at most 1.6% (for
  // l = 3: the discretization error grows with the eigenvalue).
  const Eigen::VectorXd dna = shape_dna(shapes()[0]);
  BOOST_REQUIRE(dna.size() == 10);
  // stored_eigenvalues at least (21 with the default diffusion distance's eigenpairs).
  BOOST_REQUIRE(shapes()[0].eigenvalues.size() >= static_cast<std::size_t>(stored_eigenvalues));
  const double pi = std::acos(-1.0);
  for (Eigen::Index k = 0; k < 10; ++k) {
    const double exact = (k < 3 ? 8 : k < 8 ? 24 : 48) * pi;
    BOOST_TEST(dna(k) >= exact);
    BOOST_TEST(dna(k) <= exact * 1.02);
  }
  // Scale invariance: the sphere scaled by 2 has the same ShapeDNA.
  BOOST_TEST((shape_dna(shapes()[1]) - dna).norm() <= 1e-9 * dna.norm());
}

BOOST_AUTO_TEST_CASE(weyl_spectrum_of_the_sphere_is_its_analytic_spectrum_over_the_index) {
  // lambda_{j+1} x area = 4 pi l (l + 1) on the unit sphere (l = 1 for j = 1..3, 2 for 4..8, 3 for
  // 9..15, 4 for 16..20), so entry j - 1 of the Weyl spectrum is l (l + 1) / j: about 1 (0.67 to
  // 2), as Weyl's law says, where ShapeDNA's values grow from 25 to 250. The FEM eigenvalues of the
  // 642-vertex icosphere lie above the exact ones, by at most 3% up to l = 4.
  const Shape_descriptor& sphere = shapes()[0];
  BOOST_REQUIRE(sphere.eigenvalues.size() == static_cast<std::size_t>(weyl_spectrum_eigenvalues));
  const Eigen::VectorXd scaled = area_scaled_eigenvalues(sphere);
  const Eigen::VectorXd weyl = weyl_spectrum(sphere);
  BOOST_REQUIRE(scaled.size() == 20);
  BOOST_REQUIRE(weyl.size() == 20);
  BOOST_TEST((scaled.head(10) == shape_dna(sphere)));  // to the bit
  for (Eigen::Index i = 0; i < 20; ++i) {
    const int j = static_cast<int>(i) + 1;
    const int l = j <= 3 ? 1 : j <= 8 ? 2 : j <= 15 ? 3 : 4;
    const double exact = l * (l + 1) / static_cast<double>(j);
    BOOST_TEST(weyl(i) >= exact);
    BOOST_TEST(weyl(i) <= exact * 1.03);
    BOOST_TEST(weyl(i) == scaled(i) / (4 * std::acos(-1.0) * j), boost::test_tools::tolerance(1e-15));
  }
  // Scale invariance: the sphere scaled by 2 has the same Weyl spectrum.
  BOOST_TEST((weyl_spectrum(shapes()[1]) - weyl).norm() <= 1e-9 * weyl.norm());

  // A descriptor storing stored_eigenvalues only (the geodesic distance's) has 10 entries, and two
  // spectra are compared over the entries both have.
  Shape_descriptor eleven = shapes()[2];
  eleven.eigenvalues.resize(stored_eigenvalues);
  const Eigen::VectorXd short_weyl = weyl_spectrum(eleven);
  BOOST_REQUIRE(short_weyl.size() == 10);
  BOOST_TEST((short_weyl == weyl_spectrum(shapes()[2]).head(10)));
  BOOST_TEST(weyl_spectrum_distance(weyl, short_weyl) == (weyl.head(10) - short_weyl).norm());
  BOOST_TEST(weyl_spectrum_distance(short_weyl, weyl) == weyl_spectrum_distance(weyl, short_weyl));
}

BOOST_AUTO_TEST_CASE(shape_dna_and_combined_dissimilarities) {
  const auto& d = shapes();
  const double four_pi = 4 * std::acos(-1.0);
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = 0; j < d.size(); ++j) {
      double dna_by_hand = 0, weyl_by_hand = 0;
      for (std::size_t k = 1; k < 21; ++k) {
        const double difference = d[i].eigenvalues[k] * d[i].area - d[j].eigenvalues[k] * d[j].area;
        if (k < 11) dna_by_hand += difference * difference;
        weyl_by_hand += std::pow(difference / (four_pi * static_cast<double>(k)), 2);
      }
      const double dna = dissimilarity(d[i], d[j], Matching_method::shape_dna);
      BOOST_TEST(dna == std::sqrt(dna_by_hand), boost::test_tools::tolerance(1e-12));
      const double bgm = dissimilarity(d[i], d[j], Matching_method::bipartite);
      const double r = static_cast<double>(d[i].number_of_references());
      BOOST_TEST(dissimilarity(d[i], d[j], Matching_method::combined) == std::sqrt(bgm / r * std::sqrt(weyl_by_hand)),
                 boost::test_tools::tolerance(1e-12));
    }
  // Neither term has a unit: scaling one scales the value, never the ranking.
  BOOST_TEST(combined_dissimilarity(4.0, 2, 8.0) == 4.0);
  BOOST_TEST(combined_dissimilarity(4.0, 2, 32.0) == 2.0 * combined_dissimilarity(4.0, 2, 8.0));
  BOOST_TEST(combined_dissimilarity(16.0, 8, 8.0) == combined_dissimilarity(4.0, 2, 8.0));  // delta* / r
}

BOOST_AUTO_TEST_CASE(too_few_eigenvalues_are_refused_by_name) {
  Shape_descriptor old = shapes()[2];
  old.eigenvalues.resize(5);  // as describe stored them before stored_eigenvalues
  for (Matching_method method : {Matching_method::shape_dna, Matching_method::combined}) {
    BOOST_CHECK_EXCEPTION(dissimilarity(shapes()[0], old, method), Input_error,
                          [](const Input_error& e) { return message_contains(e, "'ellipsoid' stores 5 eigenvalues"); });
    BOOST_CHECK_THROW(dissimilarity_matrix({shapes()[0], old}, method), Input_error);
  }
  BOOST_TEST(dissimilarity(shapes()[0], old, Matching_method::bipartite) > 0.0);  // the other methods need none
}

BOOST_AUTO_TEST_CASE(pair_dissimilarities_are_those_of_the_matching_stage) {
  const auto& d = shapes();
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = 0; j < d.size(); ++j) {
      BOOST_TEST(dissimilarity(d[i], d[j], Matching_method::bipartite) ==
                 bipartite_matching_dissimilarity(d[i].pssd, d[j].pssd).dissimilarity);
      BOOST_TEST(dissimilarity(d[i], d[j], Matching_method::fiedler) == fiedler_dissimilarity(d[i].fiedler, d[j].fiedler));
    }
  const Bipartite_matching m = bipartite_matching_dissimilarity(d[0], d[3]);
  BOOST_TEST(m.correspondence.size() == d[0].number_of_references());
}

BOOST_AUTO_TEST_CASE(scaled_copy_is_at_zero_and_shapes_differ) {
  // Descriptors are normalized by g_max and the sphere is scaled by a power of two, so every
  // floating-point step of the pipeline scales exactly: delta = 0 within rounding (1e-9 of the
  // sphere-torus dissimilarity, far below the differences between shapes).
  const auto& d = shapes();
  for (Matching_method method : all_methods) {
    const double different = dissimilarity(d[0], d[3], method);
    BOOST_TEST(different > 0.0);
    BOOST_TEST(dissimilarity(d[0], d[1], method) <= 1e-9 * different);
    BOOST_TEST(dissimilarity(d[0], d[0], method) == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(bgm_ignores_the_order_of_the_reference_points) {
  const auto& d = shapes();
  Shape_descriptor permuted = d[2];
  const auto r = static_cast<Eigen::Index>(permuted.number_of_references());
  for (Eigen::Index i = 0; i < r; ++i) permuted.pssd.row(i) = d[2].pssd.row((i * 7 + 3) % r);  // 7 coprime with r = 20
  BOOST_REQUIRE(r == 20);
  BOOST_TEST(dissimilarity(d[2], permuted, Matching_method::bipartite) == 0.0);
}

BOOST_AUTO_TEST_CASE(different_numbers_of_reference_points) {
  // A shape with r' < r references is compared on the first r' references of the other,
  // scaled by r / r'; so a shape against its own truncation is at 0 by both methods.
  const auto& d = shapes();
  const std::size_t r = d[3].number_of_references(), small = 12;
  const Shape_descriptor torus_12 = truncated(d[3], small, "torus_12");
  const double scale = static_cast<double>(r) / static_cast<double>(small);
  for (Matching_method method : all_methods) {
    BOOST_TEST(dissimilarity(d[3], torus_12, method) == 0.0);
    BOOST_TEST(dissimilarity(torus_12, d[3], method) == 0.0);
  }
  const Shape_descriptor sphere_12 = truncated(d[0], small, "sphere_12");
  BOOST_TEST(dissimilarity(d[0], torus_12, Matching_method::bipartite) ==
             bipartite_matching_dissimilarity(sphere_12.pssd, torus_12.pssd).dissimilarity * scale);
  BOOST_TEST(dissimilarity(d[0], torus_12, Matching_method::fiedler) ==
             fiedler_dissimilarity(sphere_12.fiedler, torus_12.fiedler) * scale);
  BOOST_TEST(dissimilarity(d[0], torus_12, Matching_method::sorted) ==
             sorted_pssd_dissimilarity(sphere_12.sorted_feature, torus_12.sorted_feature) * scale);
  const Bipartite_matching m = bipartite_matching_dissimilarity(d[0], torus_12);
  BOOST_TEST(m.correspondence.size() == small);

  // The matrix and the ranking handle mixed sizes the same way.
  std::vector<Shape_descriptor> mixed = d;
  mixed.push_back(torus_12);
  mixed.push_back(truncated(d[5], 15, "strip_15"));
  for (Matching_method method : all_methods) {
    const Eigen::MatrixXd matrix = dissimilarity_matrix(mixed, method, 2);
    const bool scanned = method == Matching_method::fiedler || method == Matching_method::sorted;
    const double tolerance = scanned ? 1e-4 : 1e-12;
    for (std::size_t i = 0; i < mixed.size(); ++i)
      for (std::size_t j = 0; j < mixed.size(); ++j) {
        if (i == j) continue;
        const double expected = dissimilarity(mixed[i], mixed[j], method);
        BOOST_TEST(matrix(i, j) == expected, boost::test_tools::tolerance(tolerance));
      }
    const std::vector<Ranked_shape> ranking = rank_database(torus_12, mixed, method, 2);
    BOOST_TEST(ranking[0].dissimilarity == 0.0);
    BOOST_TEST((ranking[0].name == "torus_thick" || ranking[0].name == "torus_12"));
  }
}

BOOST_AUTO_TEST_CASE(comparing_other_parameters_is_refused) {
  const auto& d = shapes();
  Shape_descriptor other = d[1];
  other.parameters.histogram_bins += 1;
  for (Matching_method method : all_methods) {
    BOOST_CHECK_EXCEPTION(dissimilarity(d[0], other, method), Input_error, [&](const Input_error& e) {
      return message_contains(e, "sphere_x2") && message_contains(e, other.parameters.to_string());
    });
    std::vector<Shape_descriptor> set = d;
    set.push_back(other);
    BOOST_CHECK_THROW(dissimilarity_matrix(set, method), Input_error);
    BOOST_CHECK_THROW(rank_database(d[0], set, method), Input_error);
  }
}

BOOST_AUTO_TEST_CASE(matrix_is_symmetric_with_zero_diagonal_and_matches_the_pairs) {
  const auto& d = shapes();
  // FV and sorted entries come from a float32 scan: within 1e-5 relative of the double
  // computation (Feature_storage::float32 bounds the error by about 2^-23 L delta, L = 20 x 24 here).
  for (Matching_method method : all_methods) {
    const Eigen::MatrixXd m = dissimilarity_matrix(d, method, 1);
    BOOST_REQUIRE(m.rows() == static_cast<Eigen::Index>(d.size()));
    BOOST_REQUIRE(m.cols() == static_cast<Eigen::Index>(d.size()));
    BOOST_TEST((m == m.transpose()));
    for (std::size_t i = 0; i < d.size(); ++i) {
      BOOST_TEST(m(i, i) == 0.0);
      for (std::size_t j = i + 1; j < d.size(); ++j) {
        BOOST_TEST(m(i, j) >= 0.0);
        if (method != Matching_method::fiedler && method != Matching_method::sorted)
          BOOST_TEST(m(i, j) == dissimilarity(d[i], d[j], method));
        else
          BOOST_TEST(m(i, j) == dissimilarity(d[i], d[j], method), boost::test_tools::tolerance(1e-5));
      }
    }
  }
  BOOST_TEST(dissimilarity_matrix({}, Matching_method::bipartite).size() == 0);
  BOOST_TEST(dissimilarity_matrix({d[0]}, Matching_method::fiedler).size() == 1);
}

BOOST_AUTO_TEST_CASE(sorted_scans_the_stored_features_and_compares_the_others_pair_by_pair) {
  // A descriptor without a stored sorted feature (read from a `.isod` of version 3 or older) is
  // compared by dissimilarity() with every shape, both in the matrix and in a ranking; the pairs
  // of shapes with stored features come from the float32 scan.
  std::vector<Shape_descriptor> d = shapes();
  d[2].sorted_feature.resize(0);
  BOOST_REQUIRE(!d[2].has_sorted_feature());
  const Eigen::MatrixXd matrix = dissimilarity_matrix(d, Matching_method::sorted, 2);
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = 0; j < d.size(); ++j) {
      if (i == j) continue;
      const double pair = dissimilarity(d[i], d[j], Matching_method::sorted);
      if (i == 2 || j == 2) BOOST_TEST(matrix(i, j) == pair);
      else BOOST_TEST(matrix(i, j) == pair, boost::test_tools::tolerance(1e-5));
    }
  for (std::size_t q = 0; q < d.size(); ++q) {
    // The query's row j > q of the matrix is the same scan (or the same pair) as its ranking.
    for (const Ranked_shape& ranked : rank_database(d[q], d, Matching_method::sorted, 2))
      if (ranked.index > q) BOOST_TEST(ranked.dissimilarity == matrix(q, ranked.index));
  }
}

BOOST_AUTO_TEST_CASE(matrix_does_not_depend_on_the_number_of_threads) {
  std::vector<Shape_descriptor> d = shapes();
  d.push_back(truncated(d[4], 11, "torus_thin_11"));  // exercise the mixed-size path too
  for (Matching_method method : all_methods) {
    const Eigen::MatrixXd one = dissimilarity_matrix(d, method, 1);
    for (unsigned threads : {2u, 3u, 8u, 0u}) BOOST_TEST((dissimilarity_matrix(d, method, threads) == one));
  }
}

BOOST_AUTO_TEST_CASE(ranking_is_sorted_and_deterministic) {
  const auto& d = shapes();
  for (Matching_method method : all_methods) {
    const Eigen::MatrixXd matrix = dissimilarity_matrix(d, method, 1);
    for (std::size_t q = 0; q < d.size(); ++q) {
      const std::vector<Ranked_shape> ranking = rank_database(d[q], d, method, 2);
      BOOST_REQUIRE(ranking.size() == d.size());
      // The query itself first (or its exactly scaled copy, also at 0, when it comes earlier).
      BOOST_TEST(ranking[0].dissimilarity == 0.0);
      std::vector<bool> seen(d.size(), false);
      for (std::size_t k = 0; k < ranking.size(); ++k) {
        BOOST_TEST(ranking[k].name == d[ranking[k].index].name);
        seen[ranking[k].index] = true;
        if (k > 0) {
          BOOST_TEST(ranking[k - 1].dissimilarity <= ranking[k].dissimilarity);
          if (ranking[k - 1].dissimilarity == ranking[k].dissimilarity)
            BOOST_TEST(ranking[k - 1].index < ranking[k].index);
        }
        // Same values as the query's row of the matrix (BGM: up to the rounding of delta*(a, b)
        // against delta*(b, a); FV: float32 scans in both).
        BOOST_TEST(ranking[k].dissimilarity == matrix(q, ranking[k].index), boost::test_tools::tolerance(1e-5));
      }
      BOOST_TEST(std::all_of(seen.begin(), seen.end(), [](bool s) { return s; }));
      for (unsigned threads : {1u, 0u}) {
        const std::vector<Ranked_shape> again = rank_database(d[q], d, method, threads);
        for (std::size_t k = 0; k < ranking.size(); ++k) {
          BOOST_TEST(again[k].index == ranking[k].index);
          BOOST_TEST(again[k].dissimilarity == ranking[k].dissimilarity);
        }
      }
    }
  }
  // Exact ties keep the database order.
  std::vector<Shape_descriptor> copies = {d[3], d[3], d[3]};
  copies[0].name = "c", copies[1].name = "a", copies[2].name = "b";
  const std::vector<Ranked_shape> tied = rank_database(d[0], copies, Matching_method::bipartite);
  BOOST_TEST(tied[0].index == 0u);
  BOOST_TEST(tied[1].index == 1u);
  BOOST_TEST(tied[2].index == 2u);
  BOOST_TEST(rank_database(d[0], {}, Matching_method::fiedler).empty());
}

BOOST_AUTO_TEST_CASE(isometric_strips_are_nearer_than_other_shapes) {
  // The rolled strip is an exact isometry of the flat one (up to the chords of the mesh), so its
  // nearest neighbour among the test shapes must be the flat strip, for both methods.
  const auto& d = shapes();
  for (Matching_method method : all_methods) {
    const std::vector<Ranked_shape> ranking = rank_database(d[6], d, method);
    BOOST_TEST(ranking[0].name == "rolled_strip");
    BOOST_TEST(ranking[1].name == "flat_strip");
  }
}
