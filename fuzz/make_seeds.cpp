// Writes the seed corpora of the fuzz targets: a few small valid files per format, made from the
// project's own shape generators, and hand-written edge cases (malformed headers, counts and
// indices, odd but valid syntax). Run at build time:
//   isomatch_fuzz_seeds <folder>   ->   <folder>/{off,ply,obj,stl,xyz,compressed,isod,csv}/...
// so the corpora are reproducible from the sources and no binary file is committed.
#include <isomatch/descriptors.h>
#include <isomatch/matching.h>
#include <isomatch/mesh_io.h>
#include <isomatch/shape_generators.h>

#include <boost/iostreams/filter/gzip.hpp>
#include <boost/iostreams/filter/lzma.hpp>
#include <boost/iostreams/filtering_stream.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using isomatch::Mesh;
using isomatch::Polygon_soup;
namespace fs = std::filesystem;

Polygon_soup soup_of(const Mesh& mesh) {
  Polygon_soup soup;
  for (Mesh::Vertex_index v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    soup.points.push_back({p.x(), p.y(), p.z()});
  }
  for (Mesh::Face_index f : mesh.faces()) {
    std::vector<std::size_t> polygon;
    for (Mesh::Vertex_index v : mesh.vertices_around_face(mesh.halfedge(f))) polygon.push_back(static_cast<std::size_t>(v));
    soup.polygons.push_back(polygon);
  }
  return soup;
}

/// `b` appended to `a`, its indices shifted: a soup of two components.
Polygon_soup joined(Polygon_soup a, const Polygon_soup& b, double shift_x) {
  const std::size_t offset = a.points.size();
  for (auto p : b.points) {
    p[0] += shift_x;
    a.points.push_back(p);
  }
  for (auto polygon : b.polygons) {
    for (auto& i : polygon) i += offset;
    a.polygons.push_back(polygon);
  }
  return a;
}

/// The unit cube with quadrilateral faces, outward oriented: the triangulation path.
Polygon_soup cube() {
  Polygon_soup soup;
  for (int i = 0; i < 8; ++i) soup.points.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  soup.polygons = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return soup;
}

/// A hexagonal prism whose caps are single hexagons: ear clipping (more than four corners).
Polygon_soup hexagonal_prism() {
  Polygon_soup soup;
  for (int z = 0; z < 2; ++z)
    for (int i = 0; i < 6; ++i)
      soup.points.push_back({std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), double(z)});
  soup.polygons.push_back({5, 4, 3, 2, 1, 0});
  soup.polygons.push_back({6, 7, 8, 9, 10, 11});
  for (std::size_t i = 0; i < 6; ++i) soup.polygons.push_back({i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i});
  return soup;
}

std::string number(double value) {
  std::ostringstream s;
  s.precision(17);
  s << value;
  return s.str();
}

enum class Off_variant { plain, normals, colours, texture, colours_normals };

std::string off_text(const Polygon_soup& soup, Off_variant variant, bool comments) {
  static const char* headers[] = {"OFF", "NOFF", "COFF", "STOFF", "CNOFF"};
  std::ostringstream s;
  s << headers[static_cast<int>(variant)] << "\n";
  if (comments) s << "# written by isomatch_fuzz_seeds\n";
  s << soup.points.size() << " " << soup.polygons.size() << " 0\n";
  for (const auto& p : soup.points) {
    s << number(p[0]) << " " << number(p[1]) << " " << number(p[2]);
    const double norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) + 1e-300;
    if (variant == Off_variant::normals || variant == Off_variant::colours_normals)
      s << " " << number(p[0] / norm) << " " << number(p[1] / norm) << " " << number(p[2] / norm);
    if (variant == Off_variant::texture) s << " 0.25 0.75";
    if (variant == Off_variant::colours || variant == Off_variant::colours_normals) s << " 255 128 0 255";
    s << (comments ? " # a vertex\n" : "\n");
  }
  for (const auto& polygon : soup.polygons) {
    s << polygon.size();
    for (std::size_t i : polygon) s << " " << i;
    if (variant == Off_variant::colours) s << " 0.5 0.5 0.5";
    s << "\n";
  }
  return s.str();
}

template <typename T>
void append_raw(std::string& out, T value, bool big_endian) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  // The machines this runs on are little-endian (x86-64); big-endian files are byte-swapped here.
  if (big_endian) std::reverse(bytes, bytes + sizeof(T));
  out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

enum class Ply_encoding { ascii, binary_little_endian, binary_big_endian };

/// PLY with float (or double) coordinates, optionally normals and colours, and faces as a list
/// of uchar counts and int (or uint) indices named vertex_indices (or vertex_index).
std::string ply_text(const Polygon_soup& soup, Ply_encoding encoding, bool doubles, bool extras) {
  std::ostringstream header;
  static const char* formats[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  header << "ply\nformat " << formats[static_cast<int>(encoding)] << " 1.0\ncomment isomatch_fuzz_seeds\n";
  header << "element vertex " << soup.points.size() << "\n";
  const char* type = doubles ? "double" : "float";
  for (const char* axis : {"x", "y", "z"}) header << "property " << type << " " << axis << "\n";
  if (extras) header << "property float nx\nproperty float ny\nproperty float nz\n"
                     << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header << "element face " << soup.polygons.size() << "\n"
         << (extras ? "property list uchar uint vertex_index\n" : "property list uchar int vertex_indices\n")
         << "end_header\n";
  std::string out = header.str();
  const bool big = encoding == Ply_encoding::binary_big_endian;
  for (const auto& p : soup.points) {
    if (encoding == Ply_encoding::ascii) {
      out += number(p[0]) + " " + number(p[1]) + " " + number(p[2]) + (extras ? " 0 0 1 200 100 50\n" : "\n");
      continue;
    }
    for (double c : p) doubles ? append_raw(out, c, big) : append_raw(out, static_cast<float>(c), big);
    if (extras) {
      for (float n : {0.f, 0.f, 1.f}) append_raw(out, n, big);
      for (std::uint8_t c : {200, 100, 50}) append_raw(out, c, big);
    }
  }
  for (const auto& polygon : soup.polygons) {
    if (encoding == Ply_encoding::ascii) {
      out += std::to_string(polygon.size());
      for (std::size_t i : polygon) out += " " + std::to_string(i);
      out += "\n";
      continue;
    }
    append_raw(out, static_cast<std::uint8_t>(polygon.size()), big);
    for (std::size_t i : polygon)
      extras ? append_raw(out, static_cast<std::uint32_t>(i), big) : append_raw(out, static_cast<std::int32_t>(i), big);
  }
  return out;
}

/// OBJ: plain "f a b c", or with texture and normal indices ("f a/t/n"), or relative (negative)
/// indices, with the object, group and material statements exporters write.
enum class Obj_style { plain, slashes, relative };

std::string obj_text(const Polygon_soup& soup, Obj_style style) {
  std::ostringstream s;
  s << "# isomatch_fuzz_seeds\nmtllib shape.mtl\no shape\ng part\nusemtl default\n";
  for (const auto& p : soup.points) s << "v " << number(p[0]) << " " << number(p[1]) << " " << number(p[2]) << "\n";
  if (style == Obj_style::slashes) s << "vt 0.5 0.5\nvn 0 0 1\n";
  s << "s off\n";
  for (const auto& polygon : soup.polygons) {
    s << "f";
    for (std::size_t i : polygon) {
      if (style == Obj_style::relative) s << " " << static_cast<long long>(i) - static_cast<long long>(soup.points.size());
      else s << " " << i + 1;
      if (style == Obj_style::slashes) s << "/1/1";
    }
    s << "\n";
  }
  return s.str();
}

/// STL: triangles only (the soup must be a triangle soup), ASCII or binary.
std::string stl_text(const Polygon_soup& soup, bool binary) {
  if (!binary) {
    std::ostringstream s;
    s << "solid isomatch\n";
    for (const auto& t : soup.polygons) {
      s << "  facet normal 0 0 0\n    outer loop\n";
      for (std::size_t i : t)
        s << "      vertex " << number(soup.points[i][0]) << " " << number(soup.points[i][1]) << " "
          << number(soup.points[i][2]) << "\n";
      s << "    endloop\n  endfacet\n";
    }
    s << "endsolid isomatch\n";
    return s.str();
  }
  std::string out(80, ' ');
  out.replace(0, 22, "binary STL by isomatch");
  append_raw(out, static_cast<std::uint32_t>(soup.polygons.size()), false);
  for (const auto& t : soup.polygons) {
    for (int i = 0; i < 3; ++i) append_raw(out, 0.f, false);
    for (std::size_t i : t)
      for (double c : soup.points[i]) append_raw(out, static_cast<float>(c), false);
    append_raw(out, std::uint16_t{0}, false);
  }
  return out;
}

std::string compressed(const std::string& content, bool xz) {
  std::ostringstream out(std::ios::binary);
  {
    boost::iostreams::filtering_ostream filter;
    if (xz) filter.push(boost::iostreams::lzma_compressor());
    else filter.push(boost::iostreams::gzip_compressor());
    filter.push(out);
    filter.write(content.data(), static_cast<std::streamsize>(content.size()));
  }  // the filter writes its last block when it is destroyed
  return out.str();
}

class Corpus {
 public:
  explicit Corpus(fs::path folder) : m_folder(std::move(folder)) {}
  void add(const std::string& target, const std::string& name, const std::string& content) {
    fs::create_directories(m_folder / target);
    const fs::path path = m_folder / target / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    if (!out) throw std::runtime_error("cannot write " + path.string());
    ++m_files;
  }
  std::size_t files() const { return m_files; }
  const fs::path& folder() const { return m_folder; }

 private:
  fs::path m_folder;
  std::size_t m_files = 0;
};

void add_mesh_seeds(Corpus& corpus) {
  const Polygon_soup sphere = soup_of(isomatch::make_icosphere(0));
  const Polygon_soup torus = soup_of(isomatch::make_torus(1.0, 0.4, 6, 4));
  const Polygon_soup patch = soup_of(isomatch::make_rectangle(1.0, 0.5, 2, 1));
  const Polygon_soup two_parts = joined(sphere, patch, 3.0);
  const Polygon_soup quads = cube(), hexagons = hexagonal_prism();
  Polygon_soup flipped = sphere;  // one face against the others: the reorientation path
  std::swap(flipped.polygons[0][0], flipped.polygons[0][1]);

  corpus.add("off", "icosphere.off", off_text(sphere, Off_variant::plain, false));
  corpus.add("off", "torus_comments.off", off_text(torus, Off_variant::plain, true));
  corpus.add("off", "rectangle_noff.off", off_text(patch, Off_variant::normals, false));
  corpus.add("off", "cube_quads_coff.off", off_text(quads, Off_variant::colours, false));
  corpus.add("off", "prism_hexagons_stoff.off", off_text(hexagons, Off_variant::texture, false));
  corpus.add("off", "two_components_cnoff.off", off_text(two_parts, Off_variant::colours_normals, false));
  corpus.add("off", "flipped_face.off", off_text(flipped, Off_variant::plain, false));
  // Edge cases, each on a path of its own in the reader or in validation.
  corpus.add("off", "edge_counts_only.off", "OFF\n0 0 0\n");
  corpus.add("off", "edge_huge_count.off", "OFF\n2000000000 1 0\n0 0 0\n");
  corpus.add("off", "edge_index_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  corpus.add("off", "edge_negative_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
  corpus.add("off", "edge_nan.off", "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 inf\n3 0 1 2\n");
  corpus.add("off", "edge_zero_area.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
  corpus.add("off", "edge_duplicate_points.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 0\n3 3 1 2\n");
  corpus.add("off", "edge_nonmanifold_edge.off",
             "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
  corpus.add("off", "edge_nonmanifold_vertex.off",
             "OFF\n5 2 0\n0 0 0\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n3 0 1 2\n3 0 3 4\n");
  corpus.add("off", "edge_moebius.off",
             "OFF\n6 6 0\n1 0 0\n1 0 1\n-0.5 0.87 0\n-0.5 0.87 1\n-0.5 -0.87 0\n-0.5 -0.87 1\n"
             "3 0 1 2\n3 1 3 2\n3 2 3 4\n3 3 5 4\n3 4 5 1\n3 5 0 1\n");
  corpus.add("off", "edge_extra_data.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n");
  corpus.add("off", "edge_plus_signs.off", "OFF\n3 1 0\n+0 +0 +0\n1e0 0 0\n0 1.0e+0 0\n+3 0 1 2\n");

  corpus.add("ply", "icosphere_ascii.ply", ply_text(sphere, Ply_encoding::ascii, false, false));
  corpus.add("ply", "torus_binary_le.ply", ply_text(torus, Ply_encoding::binary_little_endian, false, false));
  corpus.add("ply", "rectangle_binary_be_double.ply", ply_text(patch, Ply_encoding::binary_big_endian, true, true));
  corpus.add("ply", "cube_quads_ascii_extras.ply", ply_text(quads, Ply_encoding::ascii, false, true));
  corpus.add("ply", "two_components_binary_le_extras.ply",
             ply_text(two_parts, Ply_encoding::binary_little_endian, false, true));
  corpus.add("ply", "edge_huge_count.ply",
             "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n");
  corpus.add("ply", "edge_index_range.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");

  // Point clouds: a PLY with a vertex element only (the surface is reconstructed), .xyz text.
  Polygon_soup cloud = soup_of(isomatch::make_icosphere(1));
  cloud.polygons.clear();
  corpus.add("ply", "cloud_ascii.ply", ply_text(cloud, Ply_encoding::ascii, false, false));
  corpus.add("ply", "cloud_binary_le_extras.ply", ply_text(cloud, Ply_encoding::binary_little_endian, false, true));
  corpus.add("ply", "edge_cloud_three_points.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n");
  std::ostringstream xyz, xyz_normals;
  xyz.precision(9);
  xyz_normals.precision(9);
  for (const auto& p : cloud.points) {
    xyz << p[0] << " " << p[1] << " " << p[2] << "\n";
    xyz_normals << p[0] << " " << p[1] << " " << p[2] << " " << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  corpus.add("xyz", "icosphere_points.xyz", xyz.str());
  corpus.add("xyz", "icosphere_points_normals.xyz", "# x y z nx ny nz\n" + xyz_normals.str());
  corpus.add("xyz", "tetrahedron_count.pts", "4\n0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n");
  corpus.add("xyz", "edge_plane.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0.5 0.5 0\n");
  corpus.add("xyz", "edge_duplicates.xyz", "0 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 1\n");
  corpus.add("xyz", "edge_collinear.xyz", "0 0 0\n1 0 0\n2 0 0\n3 0 0\n");
  corpus.add("xyz", "edge_nan.xyz", "0 0 0\nnan 0 0\n0 1 0\n0 0 1\n");
  corpus.add("xyz", "edge_columns.xyz", "0 0 0\n1 0 0 1\n");

  corpus.add("obj", "icosphere.obj", obj_text(sphere, Obj_style::plain));
  corpus.add("obj", "torus_slashes.obj", obj_text(torus, Obj_style::slashes));
  corpus.add("obj", "cube_quads_relative.obj", obj_text(quads, Obj_style::relative));
  corpus.add("obj", "prism_hexagons.obj", obj_text(hexagons, Obj_style::plain));
  corpus.add("obj", "edge_index_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  corpus.add("obj", "edge_zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");

  corpus.add("stl", "icosphere_ascii.stl", stl_text(sphere, false));
  corpus.add("stl", "icosphere_binary.stl", stl_text(sphere, true));
  corpus.add("stl", "torus_binary.stl", stl_text(torus, true));
  corpus.add("stl", "rectangle_ascii.stl", stl_text(patch, false));
  std::string huge = stl_text(patch, true);
  huge.replace(80, 4, std::string("\xff\xff\xff\x7f", 4));  // declares 2^31 - 1 facets
  corpus.add("stl", "edge_huge_count_binary.stl", huge);
  const std::string ascii = stl_text(patch, false);
  corpus.add("stl", "edge_truncated_ascii.stl", ascii.substr(0, ascii.size() / 2));

  const std::string sphere_off = off_text(sphere, Off_variant::plain, false);
  corpus.add("compressed", "icosphere.off.xz", compressed(sphere_off, true));
  corpus.add("compressed", "icosphere.off.gz", compressed(sphere_off, false));
  corpus.add("compressed", "cube_quads.off.xz", compressed(off_text(quads, Off_variant::plain, false), true));
  corpus.add("compressed", "torus.off.gz", compressed(off_text(torus, Off_variant::plain, true), false));
  corpus.add("compressed", "edge_empty.off.gz", compressed("", false));
  corpus.add("compressed", "edge_two_members.off.gz",
             compressed(sphere_off.substr(0, 40), false) + compressed(sphere_off.substr(40), false));
  const std::string xz = compressed(sphere_off, true);
  corpus.add("compressed", "edge_truncated.off.xz", xz.substr(0, xz.size() - 9));
}

/// A `.isod` file without its CRC-32 trailer, as fuzz_isod takes it.
std::string isod_body(const isomatch::Shape_descriptor& descriptor, const fs::path& scratch,
                      isomatch::Isod_version layout = isomatch::Isod_version::full) {
  isomatch::write_descriptor(scratch.string(), descriptor, layout);
  std::ifstream in(scratch, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(scratch);
  return bytes.substr(0, bytes.size() - 4);
}

void add_descriptor_seeds(Corpus& corpus) {
  const fs::path scratch = corpus.folder() / "scratch.isod";
  // A real descriptor of a small shape, with parameters that keep the pipeline fast.
  isomatch::Shape_descriptor real = isomatch::describe_shape(
      isomatch::make_torus(1.0, 0.4, 16, 8),
      isomatch::parameters::esig_surface_points(300).histogram_bins(4).number_of_reference_points(6).maximum_number_of_samples(12).anchor_threshold_samples(12));
  real.name = "torus";
  corpus.add("isod", "torus.isod", isod_body(real, scratch));
  corpus.add("isod", "torus_compact.isod", isod_body(real, scratch, isomatch::Isod_version::compact));

  // The smallest consistent descriptor: one reference point, so no Fiedler vector.
  isomatch::Shape_descriptor single;
  single.name = "single";
  single.parameters.histogram_bins = 2;
  single.parameters.number_of_reference_points = 1;
  single.pssd = isomatch::Descriptor_matrix::Constant(1, 6, 0.5);
  single.reference_geodesics = Eigen::MatrixXd::Zero(1, 1);
  single.samples = {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  single.anchors = 1;
  single.critical_points = 2;
  single.g_max = 1.0;
  single.area = 2.0;
  single.eigenvalues = {0.0, 1.5};
  single.fiedler.order = {0};
  single.fiedler.feature = single.pssd.row(0).transpose();
  single.fiedler.block_size = 6;
  single.sorted_feature = isomatch::sorted_pssd_feature(single.pssd);
  corpus.add("isod", "single_reference.isod", isod_body(single, scratch));
  corpus.add("isod", "single_reference_compact.isod", isod_body(single, scratch, isomatch::Isod_version::compact));
}

void add_csv_seeds(Corpus& corpus) {
  corpus.add("csv", "matrix.csv", ",cat0,cat1,dog0\ncat0,0,0.25,1.5\ncat1,0.3,0,1.25\ndog0,1.5,1.2,0\n");
  corpus.add("csv", "matrix_quoted_crlf.csv",
             "query,\"a,b\",\"say \"\"hi\"\"\", c \r\n\r\n\"a,b\",+0,inf,-0\r\n\"say \"\"hi\"\"\",1e-300,0,-inf\r\n"
             "c,1.7976931348623157e308,2,0\r\n");
  corpus.add("csv", "classes.csv", "shape,fine_class,coarse_class\ncat0,cat,animal\ncat1,cat,animal\ndog0,dog,animal\n");
  corpus.add("csv", "classes_quoted.csv", "\"shape\",\"fine\"\n\"x 1\", \"a\" \n\"y,2\",\"b\"\"c\"\n");
  corpus.add("csv", "edge_nan.csv", ",a,b\na,0,nan\nb,1,0\n");
  corpus.add("csv", "edge_unterminated.csv", ",a\na,\"0\n");
  corpus.add("csv", "edge_short.csv", ",a,b,c\na,0,1,2\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " <output folder>\n";
    return 2;
  }
  try {
    Corpus corpus{fs::path(argv[1])};
    add_mesh_seeds(corpus);
    add_descriptor_seeds(corpus);
    add_csv_seeds(corpus);
    std::cout << "isomatch_fuzz_seeds: " << corpus.files() << " files in " << argv[1] << "\n";
  } catch (const std::exception& e) {
    std::cerr << "isomatch_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
