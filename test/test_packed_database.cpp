// The two-stage search (rank_database() with Search_options) and packed databases
// (packed_database.h): the exact stage's values are the exhaustive scan's to the bit, K >= n is
// the exhaustive scan, the packed file round-trips to the same numbers, and a damaged or
// truncated file is refused with a message naming it. No timing here: speeds belong to
// isomatch_scale_benchmark.
#define BOOST_TEST_MODULE packed_database
#include <boost/test/unit_test.hpp>

#include <isomatch/descriptor_database.h>
#include <isomatch/exceptions.h>
#include <isomatch/packed_database.h>
#include <isomatch/shape_generators.h>

#include <boost/crc.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sys/wait.h>
#include <unistd.h>

#include "test_support.h"

namespace fs = std::filesystem;
using namespace isomatch;
using namespace isomatch::test_support;

namespace {

const Matching_method all_methods[] = {Matching_method::bipartite, Matching_method::fiedler, Matching_method::shape_dna,
                                       Matching_method::combined};

Descriptor_parameters small_parameters() {
  Descriptor_parameters p;
  p.esig_surface_points = 1000;
  p.number_of_reference_points = 20;
  p.maximum_number_of_samples = 60;
  return p;
}

Shape_descriptor describe(const Mesh& mesh, const std::string& name) {
  Shape_descriptor d =
      internal::describe_shape(internal::to_triangle_arrays(mesh, parameters::default_values()), small_parameters());
  d.name = name;
  return d;
}

/// Seven shapes with 20 reference points each, described once.
const std::vector<Shape_descriptor>& shapes() {
  static const std::vector<Shape_descriptor> descriptors = [] {
    std::vector<Shape_descriptor> d;
    d.push_back(describe(make_icosphere(3), "sphere"));
    d.push_back(describe(make_torus(1.0, 0.4, 40, 16), "torus_thick"));
    d.push_back(describe(make_torus(1.0, 0.25, 48, 12), "torus_thin"));
    d.push_back(describe(make_torus(1.3, 0.3, 44, 14), "torus_wide"));
    d.push_back(describe(make_flat_strip(4.0, 1.0, 40, 10), "flat_strip"));
    d.push_back(describe(make_rolled_strip(4.0, 1.0, 40, 10, 1.0), "rolled_strip"));
    d.push_back(describe(make_monkey_saddle(13), "saddle"));
    for (const Shape_descriptor& s : d) BOOST_TEST_REQUIRE(s.number_of_references() == 20u);
    return d;
  }();
  return descriptors;
}

Search_options two_stage(std::size_t candidates) {
  Search_options options;
  options.candidates = candidates;
  return options;
}

Search_options exhaustive() {
  Search_options options;
  options.exact = true;
  return options;
}

void require_equal(const std::vector<Ranked_shape>& a, const std::vector<Ranked_shape>& b) {
  BOOST_REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    BOOST_TEST(a[k].name == b[k].name);
    BOOST_TEST(a[k].index == b[k].index);
    BOOST_TEST(a[k].dissimilarity == b[k].dissimilarity);  // to the bit
  }
}

fs::path temporary_root() { return fs::temp_directory_path() / ("isomatch_test_packed_" + std::to_string(::getpid())); }

/// Removes the suite's temporary files when it ends.
struct Remove_temporary_files {
  ~Remove_temporary_files() {
    std::error_code error;
    fs::remove_all(temporary_root(), error);
  }
};

std::string temporary_folder(const std::string& name) {
  const fs::path folder = temporary_root() / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder.string();
}

std::string write_packed(const std::string& path, const std::vector<Shape_descriptor>& d) {
  Packed_database_writer writer(path, d.front().parameters, d.front().number_of_references(), d.size());
  for (const Shape_descriptor& s : d) writer.add(s);
  writer.finish();
  return path;
}

/// The message of the Input_error that `f` throws ("" if none).
template <typename F>
std::string input_error_of(F f) {
  try {
    f();
  } catch (const Input_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

BOOST_TEST_GLOBAL_FIXTURE(Remove_temporary_files);

// ---------------------------------------------------------------------------------------------
// Two-stage search in memory
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(two_stage_with_all_candidates_is_the_exhaustive_search) {
  const auto& d = shapes();
  for (Matching_method method : all_methods)
    for (std::size_t q = 0; q < d.size(); ++q) {
      const std::vector<Ranked_shape> exact = rank_database(d[q], d, method, 1);
      require_equal(rank_database(d[q], d, method, exhaustive()), exact);
      for (std::size_t k : {d.size(), d.size() + 1, std::size_t(1000)})
        require_equal(rank_database(d[q], d, method, two_stage(k)), exact);
      BOOST_TEST(!is_two_stage_search(method, two_stage(d.size()), d.size()));
    }
}

BOOST_AUTO_TEST_CASE(the_exact_stage_gives_exact_dissimilarities_of_the_prefilter_candidates) {
  const auto& d = shapes();
  for (Matching_method method : {Matching_method::bipartite, Matching_method::combined})
    for (std::size_t q = 0; q < d.size(); ++q) {
      // The prefilter of both methods, computed here independently: uint16 FV times the distance
      // of the Weyl spectra (the combined formula on FV).
      Fiedler_database features(d[q].fiedler.feature.size(), d[q].fiedler.block_size, Feature_storage::uint16);
      for (const Shape_descriptor& s : d) features.push_back(s.fiedler);
      std::vector<double> prefilter(d.size());
      fiedler_scan(d[q].fiedler, features, prefilter.data());
      for (std::size_t k = 0; k < d.size(); ++k)
        prefilter[k] = combined_dissimilarity(prefilter[k], 20,
                                              weyl_spectrum_distance(weyl_spectrum(d[k]), weyl_spectrum(d[q])));
      for (std::size_t candidates = 1; candidates < d.size(); ++candidates) {
        BOOST_TEST(is_two_stage_search(method, two_stage(candidates), d.size()));
        const std::vector<Ranked_shape> ranking = rank_database(d[q], d, method, two_stage(candidates), 1);
        BOOST_REQUIRE(ranking.size() == candidates);
        const std::vector<std::size_t> kept = smallest_positions(prefilter, candidates);
        std::set<std::size_t> ranked;
        for (std::size_t m = 0; m < ranking.size(); ++m) {
          const Ranked_shape& r = ranking[m];
          ranked.insert(r.index);
          BOOST_TEST(r.name == d[r.index].name);
          BOOST_TEST(r.dissimilarity == dissimilarity(d[q], d[r.index], method));  // exact, to the bit
          if (m > 0)
            BOOST_TEST((ranking[m - 1].dissimilarity < r.dissimilarity ||
                        (ranking[m - 1].dissimilarity == r.dissimilarity && ranking[m - 1].index < r.index)));
        }
        BOOST_TEST((ranked == std::set<std::size_t>(kept.begin(), kept.end())));
        // The query's own descriptor has FV 0: always a candidate, always first.
        BOOST_TEST(ranking.front().index == q);
        for (unsigned threads : {2u, 0u}) require_equal(rank_database(d[q], d, method, two_stage(candidates), threads), ranking);
      }
    }
}

BOOST_AUTO_TEST_CASE(bgm_prefilters_descriptors_without_a_spectrum_by_fv_alone) {
  // Descriptors of an isomatch before stored_eigenvalues kept 5 eigenvalues: no Weyl spectrum, so
  // the two-stage bgm keeps the K nearest by FV alone (and combined refuses them, naming one).
  std::vector<Shape_descriptor> d = shapes();
  d[3].eigenvalues.resize(5);
  Fiedler_database features(d[0].fiedler.feature.size(), d[0].fiedler.block_size, Feature_storage::uint16);
  for (const Shape_descriptor& s : d) features.push_back(s.fiedler);
  std::vector<std::vector<double>> fv(d.size(), std::vector<double>(d.size()));
  for (std::size_t q = 0; q < d.size(); ++q) {
    fiedler_scan(d[q].fiedler, features, fv[q].data());
    for (std::size_t candidates = 1; candidates < d.size(); ++candidates) {
      std::set<std::size_t> ranked, kept;
      for (const Ranked_shape& r : rank_database(d[q], d, Matching_method::bipartite, two_stage(candidates)))
        ranked.insert(r.index);
      for (std::size_t k : smallest_positions(fv[q], candidates)) kept.insert(k);
      BOOST_TEST((ranked == kept));
    }
  }
  BOOST_CHECK_THROW(rank_database(d[0], d, Matching_method::combined, two_stage(2)), Input_error);

  // With spectra the prefilter is FV x Weyl: the shape farthest from the query by FV, given the
  // query's spectrum (so its prefilter value is 0), is kept at K = 2 next to the query itself.
  std::vector<Shape_descriptor> spectra = shapes();
  const std::size_t q = 0;
  const std::size_t farthest = smallest_positions(fv[q], d.size()).back();
  BOOST_REQUIRE(farthest != q);
  spectra[farthest].eigenvalues = spectra[q].eigenvalues;
  spectra[farthest].area = spectra[q].area;
  std::set<std::size_t> ranked;
  for (const Ranked_shape& r : rank_database(spectra[q], spectra, Matching_method::bipartite, two_stage(2)))
    ranked.insert(r.index);
  BOOST_TEST((ranked == std::set<std::size_t>{q, farthest}));
}

BOOST_AUTO_TEST_CASE(fv_and_shapedna_ignore_the_search_options) {
  const auto& d = shapes();
  for (Matching_method method : {Matching_method::fiedler, Matching_method::shape_dna}) {
    BOOST_TEST(!is_two_stage_search(method, two_stage(2), d.size()));
    require_equal(rank_database(d[1], d, method, two_stage(2)), rank_database(d[1], d, method, 1));
  }
  BOOST_CHECK_THROW(rank_database(d[0], d, Matching_method::bipartite, two_stage(0)), Parameter_error);
}

BOOST_AUTO_TEST_CASE(smallest_positions_breaks_ties_by_position) {
  const std::vector<double> values = {3, 1, 2, 1, 0, 2};
  BOOST_TEST((smallest_positions(values, 4) == std::vector<std::size_t>{4, 1, 3, 2}));
  BOOST_TEST((smallest_positions(values, 10) == std::vector<std::size_t>{4, 1, 3, 2, 5, 0}));
  BOOST_TEST(smallest_positions({}, 3).empty());
}

// ---------------------------------------------------------------------------------------------
// Packed databases
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(quantized_pssds_give_the_same_bgm_to_the_bit) {
  const auto& d = shapes();
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = 0; j < d.size(); ++j)
      BOOST_TEST(bipartite_matching_dissimilarity(quantized_pssd(d[i].pssd), quantized_pssd(d[j].pssd)).dissimilarity ==
                 bipartite_matching_dissimilarity(d[i], d[j]).dissimilarity);
  Descriptor_matrix outside = d[0].pssd;
  outside(0, 0) = 1.5;
  BOOST_CHECK_THROW(quantized_pssd(outside), Parameter_error);
}

BOOST_AUTO_TEST_CASE(packed_database_round_trips) {
  const auto& d = shapes();
  const std::string path = write_packed(temporary_folder("round_trip") + "/shapes.isop", d);
  const Packed_database packed = Packed_database::open(path);
  packed.verify();
  BOOST_TEST(packed.path() == path);
  BOOST_TEST(packed.size() == d.size());
  BOOST_TEST(packed.references() == 20u);
  BOOST_TEST(packed.block_size() == static_cast<std::size_t>(d[0].pssd.cols()));
  BOOST_TEST((packed.parameters() == d[0].parameters));
  BOOST_TEST(packed.mapped_bytes() == fs::file_size(path));
  Fiedler_database features(d[0].fiedler.feature.size(), d[0].fiedler.block_size, Feature_storage::uint16);
  for (std::size_t k = 0; k < d.size(); ++k) {
    BOOST_TEST(packed.name(k) == d[k].name);
    BOOST_TEST((packed.pssd(k) == quantized_pssd(d[k].pssd)));
    BOOST_TEST((packed.shape_dna(k) == shape_dna(d[k])));
    BOOST_TEST(packed.area_scaled_eigenvalues(k).size() == 20);  // the default descriptors' 21 eigenvalues
    BOOST_TEST((packed.area_scaled_eigenvalues(k) == area_scaled_eigenvalues(d[k])));
    BOOST_TEST((packed.weyl_spectrum(k) == weyl_spectrum(d[k])));
    features.push_back(d[k].fiedler);
  }
  // The mapped rows are those of an in-memory uint16 database: the same scan, to the bit.
  for (std::size_t q = 0; q < d.size(); ++q) {
    std::vector<double> mapped(d.size()), in_memory(d.size());
    fiedler_scan(d[q].fiedler, packed.fiedler_rows(), mapped.data());
    fiedler_scan(d[q].fiedler, features, in_memory.data());
    BOOST_TEST(mapped == in_memory);
  }
  // Searches on the file give the in-memory searches' numbers.
  for (std::size_t q = 0; q < d.size(); ++q) {
    for (Matching_method method : {Matching_method::bipartite, Matching_method::combined}) {
      require_equal(rank_packed_database(d[q], packed, method, exhaustive()), rank_database(d[q], d, method, 1));
      for (std::size_t candidates : {std::size_t(1), std::size_t(3), d.size() - 1, d.size(), std::size_t(1000)})
        require_equal(rank_packed_database(d[q], packed, method, two_stage(candidates), 2),
                      rank_database(d[q], d, method, two_stage(candidates)));
    }
    require_equal(rank_packed_database(d[q], packed, Matching_method::shape_dna, two_stage(2)),
                  rank_database(d[q], d, Matching_method::shape_dna, 1));
    const std::vector<Ranked_shape> fv = rank_packed_database(d[q], packed, Matching_method::fiedler, two_stage(2));
    const std::vector<Ranked_shape> fv_memory = rank_database(d[q], d, Matching_method::fiedler, 1);
    BOOST_REQUIRE(fv.size() == d.size());
    for (const Ranked_shape& r : fv)  // uint16 against float32: within L / 65535
      BOOST_TEST(std::abs(r.dissimilarity - dissimilarity(d[q], d[r.index], Matching_method::fiedler)) <=
                 static_cast<double>(d[q].fiedler.feature.size()) / 65535.);
    BOOST_TEST(fv_memory.front().index == fv.front().index);
  }
  // A query of other settings or another r is refused, naming the file.
  Shape_descriptor other = d[0];
  other.parameters.histogram_bins = 10;
  BOOST_TEST(input_error_of([&] { rank_packed_database(other, packed, Matching_method::bipartite, {}); }).find(path) == 0u);
  BOOST_CHECK_THROW(rank_packed_database(d[0], packed, Matching_method::bipartite, two_stage(0)), Parameter_error);
  // The file stores no sorted features: that method is refused, naming the file, not answered by another.
  BOOST_CHECK_EXCEPTION(rank_packed_database(d[0], packed, Matching_method::sorted, exhaustive()), Parameter_error,
                        [&](const Parameter_error& e) { return std::string(e.what()).find(path) == 0u; });
}

BOOST_AUTO_TEST_CASE(a_damaged_or_truncated_packed_database_is_refused_naming_the_file) {
  const auto& d = shapes();
  const std::string folder = temporary_folder("damaged");
  const std::string good = write_packed(folder + "/good.isop", d);
  const std::string bytes = read_bytes(good);
  auto written = [&](const std::string& name, const std::string& content) {
    const std::string path = folder + "/" + name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
  };
  auto refused_at_open = [&](const std::string& path, const std::string& why) {
    const std::string message = input_error_of([&] { Packed_database::open(path); });
    BOOST_TEST(message.find(path) == 0u, path << ": " << message);
    BOOST_TEST(message.find(why) != std::string::npos, path << ": " << message);
  };
  refused_at_open(written("truncated.isop", bytes.substr(0, bytes.size() - 64)), "truncated");
  refused_at_open(written("half.isop", bytes.substr(0, bytes.size() / 2)), "truncated");
  refused_at_open(written("header_only.isop", bytes.substr(0, 100)), "shorter than the header");
  refused_at_open(written("extended.isop", bytes + std::string(64, '\0')), "truncated or damaged");
  std::string header = bytes;
  header[17] ^= 1;  // the count of shapes
  refused_at_open(written("header.isop", header), "header checksum");
  std::string magic = bytes;
  magic[0] = 'X';
  refused_at_open(written("magic.isop", magic), "not a packed database");
  refused_at_open(folder + "/missing.isop", "cannot open");
  // A damaged byte of the data: open() does not read the data, verify() does.
  std::string data = bytes;
  data[data.size() / 2] ^= 0x10;
  const std::string damaged = written("data.isop", data);
  const Packed_database opened = Packed_database::open(damaged);
  const std::string message = input_error_of([&] { opened.verify(); });
  BOOST_TEST(message.find(damaged) == 0u);
  BOOST_TEST(message.find("data checksum") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_format_1_file_is_read_and_its_ten_eigenvalues_serve_combined) {
  // Format 1 differed only in holding ShapeDNA's 10 values whatever the settings. Descriptors
  // that store 11 eigenvalues (those of the geodesic distance) give a format 2 file with a section
  // of 10; with its version set to 1 (and the header's CRC-32 recomputed) it is a format 1 file.
  std::vector<Shape_descriptor> d = shapes();
  for (Shape_descriptor& s : d) {
    s.parameters.distance = Descriptor_distance::geodesic;
    s.eigenvalues.resize(stored_eigenvalues);
  }
  const std::string folder = temporary_folder("format_1");
  std::string bytes = read_bytes(write_packed(folder + "/v2.isop", d));
  auto with_header = [&](std::uint32_t version, std::uint32_t spectrum_length) {
    std::string file = bytes;
    std::memcpy(&file[8], &version, 4);
    std::memcpy(&file[36], &spectrum_length, 4);
    boost::crc_32_type crc;
    crc.process_bytes(file.data(), 252);
    const std::uint32_t checksum = crc.checksum();
    std::memcpy(&file[252], &checksum, 4);
    const std::string path = folder + "/v" + std::to_string(version) + "_" + std::to_string(spectrum_length) + ".isop";
    std::ofstream(path, std::ios::binary) << file;
    return path;
  };
  const Packed_database old = Packed_database::open(with_header(1, 10));
  old.verify();
  for (std::size_t k = 0; k < d.size(); ++k) {
    BOOST_TEST((old.shape_dna(k) == shape_dna(d[k])));
    BOOST_TEST((old.weyl_spectrum(k) == weyl_spectrum(d[k])));
    BOOST_TEST(old.weyl_spectrum(k).size() == 10);
  }
  for (std::size_t q = 0; q < d.size(); ++q)
    require_equal(rank_packed_database(d[q], old, Matching_method::combined, exhaustive()),
                  rank_database(d[q], d, Matching_method::combined, 1));
  // Format 1 never had more than 10; no format has fewer, or more than 20; format 3 is unknown.
  for (const auto& [version, length] : {std::pair<std::uint32_t, std::uint32_t>{1, 11}, {2, 9}, {2, 21}}) {
    const std::string path = with_header(version, length);
    BOOST_TEST(input_error_of([&] { Packed_database::open(path); }).find("impossible sizes") != std::string::npos);
  }
  const std::string future = with_header(3, 10);
  BOOST_TEST(input_error_of([&] { Packed_database::open(future); }).find("format 3") != std::string::npos);

  // A shape that stores fewer eigenvalues than the writer's settings give is refused by name.
  Packed_database_writer writer(folder + "/short.isop", shapes()[0].parameters, 20, 1);
  Shape_descriptor short_spectrum = shapes()[0];
  short_spectrum.eigenvalues.resize(stored_eigenvalues);
  BOOST_CHECK_EXCEPTION(writer.add(short_spectrum), Parameter_error,
                        [](const Parameter_error& e) { return std::string(e.what()).find("shape 'sphere'") != std::string::npos; });
}

BOOST_AUTO_TEST_CASE(an_unfinished_writer_leaves_nothing) {
  const auto& d = shapes();
  const std::string folder = temporary_folder("unfinished");
  const std::string path = folder + "/shapes.isop";
  {
    Packed_database_writer writer(path, d[0].parameters, 20, d.size());
    writer.add(d[0]);
    BOOST_CHECK_THROW(writer.finish(), Parameter_error);  // 1 of 7 shapes
  }
  {
    Packed_database_writer writer(path, d[0].parameters, 20, 1);
    writer.add(d[0]);
    BOOST_CHECK_THROW(writer.add(d[1]), Parameter_error);  // more than announced
    Shape_descriptor other = d[1];
    other.parameters.histogram_bins = 10;
    BOOST_CHECK_THROW(writer.add(other), Parameter_error);
  }
  BOOST_TEST(fs::is_empty(folder));  // neither the file nor a temporary
  // An existing file is replaced only by a complete one.
  write_packed(path, d);
  {
    Packed_database_writer writer(path, d[0].parameters, 20, 2);
    writer.add(d[0]);
  }
  BOOST_TEST(Packed_database::open(path).size() == d.size());
  BOOST_TEST(std::distance(fs::directory_iterator(folder), fs::directory_iterator()) == 1);
  BOOST_CHECK_THROW(Packed_database_writer(folder + "/no/such/folder/x.isop", d[0].parameters, 20, 1), Input_error);
}

#ifdef ISOMATCH_SCALE_BENCHMARK
BOOST_AUTO_TEST_CASE(the_scale_benchmark_checks_a_file_and_names_a_damaged_one) {
  const auto& d = shapes();
  const std::string folder = temporary_folder("check");
  const std::string good = write_packed(folder + "/good.isop", d);
  const std::string bytes = read_bytes(good);
  const std::string truncated = folder + "/truncated.isop";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 64);
  auto check = [&](const std::string& path) {
    return run_command(ISOMATCH_SCALE_BENCHMARK, "--check " + quoted(path), folder);
  };
  BOOST_TEST(check(good).code == 0);
  const Command_result damaged = check(truncated);
  BOOST_TEST(damaged.code == 1);
  BOOST_TEST(damaged.err.find(truncated + ": truncated or damaged packed database") != std::string::npos, damaged.err);
}
#endif
