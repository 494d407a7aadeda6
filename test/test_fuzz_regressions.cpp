#define BOOST_TEST_MODULE fuzz_regressions
#include <boost/test/unit_test.hpp>

// One case per problem the fuzz targets of fuzz/ found (or that reading the code behind a
// finding showed), with the smallest input that triggered it. Each input used to crash, hang,
// allocate without bound, throw a non-isomatch exception or return garbage; now it reads
// correctly or gives a typed error naming the file and the problem.

#include <isomatch/descriptor_database.h>
#include <isomatch/descriptors.h>
#include <isomatch/exceptions.h>
#include <isomatch/mesh_io.h>
#include <isomatch/retrieval_evaluation.h>

#include <CGAL/Polygon_mesh_processing/measure.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "test_support.h"

using namespace isomatch;
using namespace isomatch::test_support;

namespace {

/// Calls `read` and checks that it throws exactly an `Error` (or a type derived from it) whose
/// message names `path` and contains `fragment`.
template <typename Expected, typename Read>
void expect_error(Read&& read, const std::string& path, const std::string& fragment) {
  try {
    read();
    BOOST_ERROR("no error for " + path);
  } catch (const Expected& e) {
    const std::string message = e.what();
    BOOST_TEST_CONTEXT(message) {
      BOOST_TEST(message.find(path) != std::string::npos);
      BOOST_TEST(message.find(fragment) != std::string::npos);
    }
  }
}

void expect_mesh_error(const std::string& path, const std::string& fragment) {
  expect_error<Input_error>([&] { read_mesh(path); }, path, fragment);
}

const std::string ply_triangle_header =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

/// Big-endian bytes of an unsigned value, for binary_big_endian PLY files.
void append_big_endian(std::string& out, std::uint64_t value, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

}  // namespace

// fuzz_ply: a "property" line before any "element" line made CGAL's PLY reader call back() on
// its empty element list (undefined behaviour, a write through a null pointer). mesh_io now reads
// PLY with its own parser, which checks the header.
BOOST_AUTO_TEST_CASE(ply_property_before_any_element) {
  Temporary_folder folder("fuzz_regressions");
  // The fuzzer's input: a mutated "element" keyword, which CGAL skipped as an unknown line.
  const std::string mutated = folder.file("mutated_keyword.ply");
  const std::string body =
      "property float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  write_bytes(mutated, "ply\nformat ascii 1.0\ne.ement vertex 3\n" + body);
  expect_mesh_error(mutated, "header line 3: unknown header keyword 'e.ement'");
  const std::string first = folder.file("property_first.ply");
  write_bytes(first, "ply\nformat ascii 1.0\n" + body);
  expect_mesh_error(first, "header line 3: a property before any element");
}

// Found reading CGAL's reader behind the previous finding: coordinates of an integer type were
// fetched through a failed dynamic_cast (a call on a null pointer). They are valid PLY.
BOOST_AUTO_TEST_CASE(ply_integer_coordinates_are_read) {
  Temporary_folder folder("fuzz_regressions");
  const std::string path = folder.file("integers.ply");
  write_bytes(path,
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty int x\nproperty short y\nproperty uchar z\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n2 0 0\n0 2 0\n3 0 1 2\n");
  const Mesh mesh = read_mesh(path);
  BOOST_TEST(mesh.number_of_faces() == 1u);
  // The right triangle with legs 2: area 2, exactly.
  BOOST_TEST(CGAL::Polygon_mesh_processing::area(mesh) == 2.0);
}

// An element without properties but with a count of billions made CGAL's reader loop over the
// count doing nothing (and, for "vertex", append a point at each step: unbounded time and memory).
BOOST_AUTO_TEST_CASE(ply_element_without_properties) {
  Temporary_folder folder("fuzz_regressions");
  const std::string path = folder.file("no_properties.ply");
  write_bytes(path, ply_triangle_header + "element face 1\nproperty list uchar int vertex_indices\n"
                                          "element junk 3000000000\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_mesh_error(path, "element 'junk' has no properties");
  write_bytes(path, "ply\nformat ascii 1.0\nelement vertex 3000000000\nend_header\n");
  expect_mesh_error(path, "the vertex element has no number property 'x'");
}

// A list length of four billion (uint length type) made CGAL's reader allocate 16 GB for one
// face; a negative one (int length type) threw std::length_error, not an isomatch error. Lengths
// are now bounded by the bytes left in the file.
BOOST_AUTO_TEST_CASE(ply_list_lengths_are_bounded_by_the_file) {
  Temporary_folder folder("fuzz_regressions");
  const std::string huge = folder.file("huge_list.ply");
  write_bytes(huge, ply_triangle_header + "element face 1\nproperty list uint int vertex_indices\nend_header\n"
                                          "0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n");
  expect_mesh_error(huge, "a list of 4000000000 entries does not fit in the file");

  const std::string negative = folder.file("negative_list.ply");
  write_bytes(negative, ply_triangle_header + "element face 1\nproperty list int int vertex_indices\nend_header\n"
                                              "0 0 0\n1 0 0\n0 1 0\n-1 0 1 2\n");
  expect_mesh_error(negative, "negative list length");

  // The same in binary: a big-endian length of 2^32 - 1 in an 88-byte body.
  std::string binary =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uint uint vertex_indices\nend_header\n";
  for (double c : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0}) {
    std::uint64_t bits;
    std::memcpy(&bits, &c, 8);
    append_big_endian(binary, bits, 8);
  }
  append_big_endian(binary, 0xffffffffu, 4);
  for (std::uint64_t i : {0, 1, 2}) append_big_endian(binary, i, 4);
  const std::string binary_path = folder.file("huge_list_binary.ply");
  write_bytes(binary_path, binary);
  expect_mesh_error(binary_path, "a list of 4294967295 entries does not fit in the file");
  // With the right length the same file is a valid triangle.
  binary[binary.size() - 16 + 3] = 3;
  for (int i = 0; i < 3; ++i) binary[binary.size() - 16 + i] = 0;
  write_bytes(binary_path, binary);
  BOOST_TEST(read_mesh(binary_path).number_of_faces() == 1u);
}

// A vertex element without an x (or y, z) property read as points at the origin, silently.
BOOST_AUTO_TEST_CASE(ply_missing_coordinate) {
  Temporary_folder folder("fuzz_regressions");
  const std::string path = folder.file("no_x.ply");
  write_bytes(path,
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float a\nproperty float y\nproperty float z\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n5 0 0\n6 1 0\n7 0 1\n3 0 1 2\n");
  expect_mesh_error(path, "the vertex element has no number property 'x'");
}

// Other properties, lists of reals among them (per-face texture coordinates), are read and
// skipped; an unknown property type is an error rather than a misaligned read.
BOOST_AUTO_TEST_CASE(ply_other_properties_are_skipped) {
  Temporary_folder folder("fuzz_regressions");
  const std::string path = folder.file("texture.ply");
  write_bytes(path,
              "ply\nformat ascii 1.0\ncomment textured\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nproperty uchar red\nelement face 1\nproperty list uchar float texcoord\n"
              "property list uchar int vertex_indices\nproperty int flags\nelement material 1\nproperty float shine\n"
              "end_header\n0 0 0 255\n1 0 0 0\n0 1 0 9\n6 0 0 1 0 0 1 3 0 1 2 7\n0.5\n");
  const Mesh mesh = read_mesh(path);
  BOOST_TEST(mesh.number_of_faces() == 1u);
  BOOST_TEST(std::abs(CGAL::Polygon_mesh_processing::area(mesh) - 0.5) < 1e-15);

  const std::string unknown = folder.file("unknown_type.ply");
  write_bytes(unknown, "ply\nformat ascii 1.0\nelement vertex 3\nproperty int64 x\nend_header\n");
  expect_mesh_error(unknown, "unknown property type 'int64'");
}

// fuzz_csv (run on a wide input, beyond the fuzzer's default input size): a dissimilarity
// header of n names allocated the n x n matrix before reading a row, so a header of 400,000
// names over no rows asked for 1.3 TB (std::bad_alloc, or an abort under AddressSanitizer)
// instead of saying that the rows are missing. The values now grow with the rows read.
BOOST_AUTO_TEST_CASE(dissimilarity_csv_wide_header_without_rows) {
  Temporary_folder folder("fuzz_regressions");
  const std::string path = folder.file("wide.csv");
  const std::size_t n = 400000;
  std::string header;
  for (std::size_t i = 0; i < n; ++i) header += ",s" + std::to_string(i);
  write_bytes(path, header + "\ns0,0\n");
  expect_error<Input_error>([&] { read_dissimilarity_csv(path); }, path, "2 cells, expected 400001");
  write_bytes(path, header + "\n");
  expect_error<Input_error>([&] { read_dissimilarity_csv(path); }, path, "the file ends after 0 of 400000 rows");
}

namespace {

/// A consistent descriptor with two reference points and B = 2 (rows of 6 values), as
/// read_descriptor() accepts it.
Shape_descriptor two_point_descriptor() {
  Shape_descriptor d;
  d.name = "two";
  d.parameters.histogram_bins = 2;
  d.parameters.number_of_reference_points = 2;
  d.pssd.resize(2, 6);
  d.pssd << 0.25, 0.75, 0.75, 0.5, 0.3, 0.1,  //
      0.5, 0.5, 0.5, 0.0, 0.2, 0.9;
  d.reference_geodesics.resize(2, 2);
  d.reference_geodesics << 0.0, 1.0, 1.0, 0.0;
  d.samples = {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  d.anchors = 1;
  d.critical_points = 2;
  d.g_max = 1.0;
  d.area = 2.0;
  d.eigenvalues = {0.0, 1.5};
  d.fiedler.order = {1, 0};
  d.fiedler.block_size = 6;
  d.fiedler.feature.resize(12);
  d.fiedler.feature << d.pssd.row(1).transpose(), d.pssd.row(0).transpose();
  d.fiedler.fiedler_vector.resize(2);
  d.fiedler.fiedler_vector << -std::sqrt(0.5), std::sqrt(0.5);
  d.fiedler.algebraic_connectivity = 0.7;
  d.fiedler.fiedler_gap = std::numeric_limits<double>::infinity();
  d.sorted_feature = sorted_pssd_feature(d.pssd);  // |Q| = r: every sample is a reference point
  return d;
}

}  // namespace

// fuzz_isod (the self-dissimilarity check): read_descriptor() accepted any finite PSSD value,
// and two rows holding 1e308 and -1e308 made the BGM dissimilarity of the shape to itself
// infinite (the L1 cost between the rows overflows); all values 1e308 made it throw. PSSD
// components and normalized geodesics lie in [0, 1] by construction, and the reader now says
// so for a value outside.
BOOST_AUTO_TEST_CASE(isod_values_outside_the_unit_interval) {
  Temporary_folder folder("fuzz_regressions");
  const std::string path = folder.file("two.isod");
  const Shape_descriptor good = two_point_descriptor();
  write_descriptor(path, good);
  const Shape_descriptor back = read_descriptor(path);
  BOOST_TEST(dissimilarity(back, back, Matching_method::bipartite) == 0.0);
  BOOST_TEST(dissimilarity(back, back, Matching_method::fiedler) == 0.0);

  Shape_descriptor huge = good;
  huge.pssd(0, 0) = 1e308;
  huge.pssd(1, 0) = -1e308;
  huge.fiedler.feature << huge.pssd.row(1).transpose(), huge.pssd.row(0).transpose();
  write_descriptor(path, huge);
  expect_error<Input_error>([&] { read_descriptor(path); }, path, "a descriptor value outside [0, 1]");

  Shape_descriptor far = good;
  far.reference_geodesics(0, 1) = far.reference_geodesics(1, 0) = 2.5;
  write_descriptor(path, far);
  expect_error<Input_error>([&] { read_descriptor(path); }, path,
                            "a normalized reference geodesic distance outside [0, 1]");
}

// fuzz_isod (UBSan, a compact file): the parameters were read and not checked, and a
// histogram_bins of -4 gave PSSD rows of bins + 4 = 0 columns, whose first entry the compact
// reader took the address of (a reference through a null pointer). A parameter out of its range
// is now refused as a corrupted file, for both layouts.
BOOST_AUTO_TEST_CASE(isod_parameters_out_of_their_range) {
  Temporary_folder folder("fuzz_regressions");
  for (const Isod_version version : {Isod_version::full, Isod_version::compact}) {
    const std::string path = folder.file(std::string(isod_version_name(version)) + ".isod");
    Shape_descriptor bad = two_point_descriptor();
    bad.parameters.diffusion_time = -1;  // not used in writing: the file is well formed otherwise
    write_descriptor(path, bad, version);
    expect_error<Input_error>([&] { read_descriptor(path); }, path,
                              "a parameter out of its range: diffusion_time must be at least 0, got -1");
  }
}

// Found reading CGAL's STL reader after the PLY findings (the fuzz oracle cannot see it: the NaN
// disappears): binary STL corners are merged through an ordered map, where a NaN coordinate
// compares equal to other points, so a facet with a NaN corner silently took another vertex
// and the file read as a valid mesh. Binary facets are now checked for non-finite corners,
// also in a binary file whose header starts with "solid" (read as binary after ASCII fails).
BOOST_AUTO_TEST_CASE(binary_stl_with_a_nan_corner) {
  Temporary_folder folder("fuzz_regressions");
  const std::array<std::array<float, 3>, 4> corners = {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  const std::array<std::array<int, 3>, 4> facets = {{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
  auto stl = [&](const std::string& title, bool nan_corner) {
    std::string out = title + std::string(80 - title.size(), ' ');
    auto append = [&out](std::uint32_t bits) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
    };
    append(4);
    for (std::size_t f = 0; f < facets.size(); ++f) {
      for (int i = 0; i < 3; ++i) append(0);  // normal
      for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t k = 0; k < 3; ++k) {
          // The first corner of the last facet is vertex 1, (1, 0, 0): its x becomes a NaN.
          const float x = nan_corner && f == 3 && c == 0 && k == 0 ? std::numeric_limits<float>::quiet_NaN()
                                                                   : corners[facets[f][c]][k];
          std::uint32_t bits;
          std::memcpy(&bits, &x, 4);
          append(bits);
        }
      out += std::string(2, '\0');
    }
    return out;
  };
  for (const std::string title : {"binary tetrahedron", "solid tetrahedron"}) {
    BOOST_TEST_CONTEXT(title) {
      const std::string good = folder.file("good.stl"), bad = folder.file("nan.stl");
      write_bytes(good, stl(title, false));
      BOOST_TEST(read_mesh(good).number_of_faces() == 4u);
      write_bytes(bad, stl(title, true));
      expect_mesh_error(bad, "facet 3 has a non-finite vertex coordinate");
    }
  }
}
