// Helpers shared by the test suites: temporary folders, whole-file reads and writes, OFF output
// of generated meshes, and running a built executable.
#ifndef ISOMATCH_TEST_SUPPORT_H
#define ISOMATCH_TEST_SUPPORT_H

#include <isomatch/descriptor_parameters.h>
#include <isomatch/mesh.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <cstdlib>
#include <string>
#include <sys/wait.h>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace isomatch {
namespace test_support {

/// A fresh folder under the system's temporary folder, removed with everything in it when the
/// object goes (at the end of the test case).
class Temporary_folder {
 public:
  explicit Temporary_folder(const std::string& tag = "isomatch") {
    static int counter = 0;
    m_path = std::filesystem::temp_directory_path() /
             ("isomatch_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(m_path);
    std::filesystem::create_directories(m_path);
  }
  ~Temporary_folder() {
    std::error_code ignored;
    std::filesystem::remove_all(m_path, ignored);
  }
  Temporary_folder(const Temporary_folder&) = delete;
  Temporary_folder& operator=(const Temporary_folder&) = delete;

  const std::filesystem::path& path() const { return m_path; }
  std::string file(const std::string& name) const { return (m_path / name).string(); }
  std::string operator/(const std::string& name) const { return file(name); }
  /// Names of the entries of the folder, sorted.
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(m_path)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::filesystem::path m_path;
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  if (!out) throw std::runtime_error("test: cannot write " + path);
}

/// The mesh as an ASCII OFF file, coordinates with 17 digits (round trip).
inline void write_off(const Mesh& mesh, const std::string& path) {
  std::ofstream out(path);
  out << "OFF\n" << mesh.number_of_vertices() << " " << mesh.number_of_faces() << " 0\n";
  out.precision(17);
  for (auto v : mesh.vertices()) out << mesh.point(v).x() << " " << mesh.point(v).y() << " " << mesh.point(v).z() << "\n";
  for (auto f : mesh.faces()) {
    out << "3";
    for (auto v : mesh.vertices_around_face(mesh.halfedge(f))) out << " " << static_cast<std::size_t>(v);
    out << "\n";
  }
  if (!out) throw std::runtime_error("test: cannot write " + path);
}

/// A path quoted for the shell (the test folders hold no single quotes).
inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// What a command printed and its exit code (-1 if it did not exit normally).
struct Command_result {
  int code = -1;
  std::string out, err;
};

/// Runs `executable arguments` through the shell, capturing stdout and stderr in `scratch`.
inline Command_result run_command(const std::string& executable, const std::string& arguments,
                                  const std::string& scratch) {
  const std::string out = scratch + "/stdout.txt", err = scratch + "/stderr.txt";
  const std::string command = quoted(executable) + " " + arguments + " >" + quoted(out) + " 2>" + quoted(err);
  const int status = std::system(command.c_str());
  Command_result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_bytes(out);
  r.err = read_bytes(err);
  return r;
}

/// Largest relative error of the unit sphere's eigenvalues l(l+1), l = 1..3 (multiplicity 2l+1).
inline double sphere_relative_error(const std::vector<double>& eigenvalues) {
  double worst = std::abs(eigenvalues[0]);
  std::size_t i = 1;
  for (int l = 1; l <= 3; ++l)
    for (int copy = 0; copy < 2 * l + 1; ++copy, ++i)
      worst = std::max(worst, std::abs(eigenvalues[i] - l * (l + 1)) / (l * (l + 1)));
  return worst;
}

/// Every descriptor parameter at a value other than its default (epsilon_ratio one that needs all
/// 17 digits in text), so that a parameter a round trip drops comes back visibly different.
inline Descriptor_parameters non_default_descriptor_parameters() {
  Descriptor_parameters p;
  p.number_of_eigenfunctions = 7;
  p.lumped_mass = true;
  p.critical_point_simplification = Critical_point_simplification::paper_epsilon;
  p.epsilon_ratio = 0.1 + 0.2;
  p.esig_surface_points = 1234;
  p.esig_use_mesh_vertices = true;
  p.esig_neighbors = 11;
  p.random_seed = 18446744073709551615ull;
  p.anchor_threshold_samples = 77;
  p.sampling_strategy = Sampling_strategy::uniform;
  p.chi2_threshold = 3e-7;
  p.maximum_number_of_samples = 321;
  p.histogram_bins = 9;
  p.number_of_reference_points = 33;
  p.distance = Descriptor_distance::biharmonic;  // the default is diffusion
  p.diffusion_time = 0.25;
  p.distance_eigenfunctions = 13;
  return p;
}

}  // namespace test_support
}  // namespace isomatch

#endif  // ISOMATCH_TEST_SUPPORT_H
