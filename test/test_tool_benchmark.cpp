#define BOOST_TEST_MODULE tool_benchmark
#include <boost/test/unit_test.hpp>

// The benchmark executable's contract: results.json and the other outputs, the feature cache,
// usage and input errors, and the determinism check.
#include <isomatch/shape_generators.h>

#include <filesystem>
#include <regex>
#include <string>

#include "test_support.h"

namespace fs = std::filesystem;
using namespace isomatch;
using namespace isomatch::test_support;

namespace {

Command_result benchmark(const std::string& arguments, const Temporary_folder& scratch) {
  const Command_result r = run_command(ISOMATCH_BENCHMARK, arguments, scratch.path().string());
  BOOST_TEST_MESSAGE("isomatch_benchmark " << arguments << " -> " << r.code << "\n" << r.err);
  return r;
}

// A four-shape data set on disk: two spheres of different resolution, a torus and a strip.
void write_dataset(const Temporary_folder& folder) {
  fs::create_directories(folder / "meshes");
  write_off(make_icosphere(3), folder / "meshes/sphere_a.off");
  write_off(make_icosphere(2), folder / "meshes/sphere_b.off");
  write_off(make_torus(1.0, 0.4, 32, 12), folder / "meshes/torus.off");
  write_off(make_flat_strip(4.0, 1.0, 32, 8), folder / "meshes/strip.off");
  write_bytes(folder / "classes.csv",
              "shape,fine_class,coarse_class\nsphere_a,sphere,round\nsphere_b,sphere,round\ntorus,torus,round\n"
              "strip,strip,flat\n");
}

// The value of "key": number right after the first occurrence of `anchor` in `text`.
double number_after(const std::string& text, const std::string& anchor, const std::string& key) {
  const std::size_t at = text.find(anchor);
  BOOST_REQUIRE(at != std::string::npos);
  std::smatch m;
  const std::string rest = text.substr(at);
  BOOST_REQUIRE(std::regex_search(rest, m, std::regex("\"" + key + "\": ([-+0-9.eE]+)")));
  return std::stod(m[1]);
}

}  // namespace

// Labelled synthetic_database_meshing: left out by the sanitizer job (test/CMakeLists.txt).
BOOST_AUTO_TEST_CASE(synthetic_run_writes_every_output_in_the_issue_schema,
                     *boost::unit_test::label("synthetic_database_meshing")) {
  Temporary_folder scratch("benchmark_synthetic");
  const Command_result r =
      benchmark("--poses 2 --methods OurBGM,OurFV,Reuter06 --jobs 2 --out " + quoted(scratch / "out"), scratch);
  BOOST_REQUIRE(r.code == 0);
  BOOST_TEST(r.out.find("Table 1") != std::string::npos);
  for (const char* file : {"results.json", "tables.md", "tables.csv", "extraction_stages.csv",
                           "precision_recall_coarse.svg", "precision_recall_fine.svg", "reference_points.svg",
                           "matrix_OurBGM_100.csv", "matrix_OurFV_20.csv", "matrix_Reuter06.csv"})
    BOOST_TEST(fs::exists(scratch / ("out/" + std::string(file))), file);
  const std::string json = read_bytes(scratch / "out/results.json");
  for (const char* key : {"\"dataset\": \"synthetic\"", "\"classification\"", "\"fine\"", "\"coarse\"",
                          "\"OurBGM 100\"", "\"OurBGM 20\"", "\"OurBGM 50\"", "\"OurFV 100\"", "\"Reuter06\"",
                          "\"timings\"", "\"extraction_seconds\"", "\"median\"", "\"max\"", "\"match_seconds\"",
                          "\"pr_curve\"", "\"mAP\"", "\"DCG\""})
    BOOST_TEST(json.find(key) != std::string::npos, key);
  // Seven classes of two poses: a working method finds the other pose of most shapes first.
  const double nn = number_after(json, "\"OurBGM 100\"", "NN");
  BOOST_TEST(nn >= 0.7);
  BOOST_TEST(nn <= 1.0);
  BOOST_TEST(number_after(json, "\"match_seconds\"", "OurBGM 100") > 0);
}

BOOST_AUTO_TEST_CASE(dataset_run_caches_features_and_recomputes_a_damaged_cache) {
  Temporary_folder scratch("benchmark_dataset");
  write_dataset(scratch);
  const std::string data = " --dataset " + quoted(scratch / "meshes") + " --classes " + quoted(scratch / "classes.csv") +
                           " --methods OurBGM,RuSa08,Osada02,Hamza03,Sun09,Aubry11,Memoli05 --jobs 2";
  BOOST_REQUIRE(benchmark(data + " --out " + quoted(scratch / "first"), scratch).code == 0);
  for (const char* file : {"first/cache/torus.isod", "first/cache/torus.features", "first/matrix_RuSa08_100_OURS.csv",
                           "first/matrix_RuSa08_256_FPS.csv", "first/matrix_Osada02_G2_UNIF.csv",
                           "first/matrix_Hamza03_FPS.csv", "first/matrix_Sun09_HKS.csv", "first/matrix_Aubry11_WKS.csv",
                           "first/matrix_Memoli05.csv"})
    BOOST_TEST(fs::exists(scratch / file), file);
  const std::string json = read_bytes(scratch / "first/results.json");
  for (const char* row : {"\"RuSa08 100 OURS\"", "\"RuSa08 100 FPS\"", "\"RuSa08 100 UNIF\"", "\"RuSa08 256 FPS\"",
                          "\"Osada02 G2 OURS\"", "\"Hamza03 UNIF\"", "\"Sun09 HKS\"", "\"Aubry11 WKS\"", "\"Memoli05\""})
    BOOST_TEST(json.find(row) != std::string::npos, row);

  // Second run from the cache: no extraction, the same matrices byte for byte.
  const Command_result cached = benchmark(data + " --cache " + quoted(scratch / "first/cache") + " --out " +
                                              quoted(scratch / "second"), scratch);
  BOOST_REQUIRE(cached.code == 0);
  BOOST_TEST(cached.out.find("All descriptors came from the cache") != std::string::npos);
  for (const char* matrix : {"matrix_OurBGM_100.csv", "matrix_RuSa08_256_FPS.csv", "matrix_Hamza03_OURS.csv",
                             "matrix_Sun09_HKS.csv", "matrix_Aubry11_WKS.csv", "matrix_Memoli05.csv"})
    BOOST_TEST(read_bytes(scratch / ("first/" + std::string(matrix))) ==
                   read_bytes(scratch / ("second/" + std::string(matrix))),
               matrix);

  // A damaged features file is recomputed, not trusted; the results do not change.
  std::string features = read_bytes(scratch / "first/cache/torus.features");
  features.resize(features.size() / 2);
  write_bytes(scratch / "first/cache/torus.features", features);
  const Command_result repaired = benchmark(data + " --cache " + quoted(scratch / "first/cache") + " --out " +
                                                quoted(scratch / "third"), scratch);
  BOOST_REQUIRE(repaired.code == 0);
  BOOST_TEST(repaired.out.find("1 of 4 meshes extracted") != std::string::npos);
  BOOST_TEST(read_bytes(scratch / "first/matrix_Osada02_G2_FPS.csv") ==
             read_bytes(scratch / "third/matrix_Osada02_G2_FPS.csv"));
}

BOOST_AUTO_TEST_CASE(bad_arguments_and_inputs_exit_with_distinct_codes) {
  Temporary_folder scratch("benchmark_errors");
  write_dataset(scratch);
  BOOST_TEST(benchmark("--methods OurBGM,Memoli07", scratch).code == 2);
  BOOST_TEST(benchmark("--dataset " + quoted(scratch / "meshes"), scratch).code == 2);
  BOOST_TEST(benchmark("--jobs many", scratch).code == 2);
  BOOST_TEST(benchmark("--frobnicate", scratch).code == 2);
  const Command_result missing =
      benchmark("--dataset " + quoted(scratch / "meshes") + " --classes " + quoted(scratch / "none.csv"), scratch);
  BOOST_TEST(missing.code == 1);
  BOOST_TEST(missing.err.find("none.csv") != std::string::npos);
  // A shape listed in the classification without a mesh file.
  write_bytes(scratch / "extra.csv", "shape,fine_class,coarse_class\nsphere_a,s,s\nghost,g,g\n");
  const Command_result ghost = benchmark("--dataset " + quoted(scratch / "meshes") + " --classes " +
                                             quoted(scratch / "extra.csv") + " --out " + quoted(scratch / "out"),
                                         scratch);
  BOOST_TEST(ghost.code == 1);
  BOOST_TEST(ghost.err.find("ghost") != std::string::npos);
  BOOST_TEST(!fs::exists(scratch / "out/results.json"));
}

BOOST_AUTO_TEST_CASE(indexing_twice_in_parallel_gives_byte_identical_databases) {
  Temporary_folder scratch("benchmark_determinism");
  write_dataset(scratch);
  const Command_result r = benchmark("--check-determinism --jobs 2 --dataset " + quoted(scratch / "meshes") +
                                         " --classes " + quoted(scratch / "classes.csv"),
                                     scratch);
  BOOST_TEST(r.code == 0);
  BOOST_TEST(r.out.find("5 files compared, 0 differ") != std::string::npos);
}
