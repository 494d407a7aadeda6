// info, spectrum, critical: the commands over one mesh's topology, spectrum and critical points.
#include "commands.h"

#include <isomatch/critical_points.h>
#include <isomatch/internal/json_writer.h>
#include <isomatch/internal/mesh_topology.h>
#include <isomatch/mesh_io.h>
#include <isomatch/spectrum.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>

namespace isomatch {
namespace tool {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// A per-vertex field file: one finite number per line (blank lines and # comments skipped).
std::vector<double> read_field_file(const std::string& path, std::size_t expected) {
  std::ifstream in(path);
  if (!in) throw Input_error(path + ": cannot open the field file");
  std::vector<double> values;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    char* end = nullptr;
    const double v = std::strtod(line.c_str() + first, &end);
    const std::size_t rest = std::string(end).find_first_not_of(" \t\r");
    if (end == line.c_str() + first || rest != std::string::npos || !std::isfinite(v))
      throw Input_error(path + ": line " + std::to_string(line_number) + ": expected one finite number, found '" +
                        line + "'");
    values.push_back(v);
  }
  if (values.size() != expected)
    throw Input_error(path + ": " + std::to_string(values.size()) + " values, but the mesh has " +
                      std::to_string(expected) + " vertices (one value per vertex, in file order)");
  return values;
}

}  // namespace

const char* const mesh_reading_help =
    "--all-components keeps every connected component (default: the largest); --strict refuses non-manifold "
    "and zero-area or needle input instead of repairing it";

Mesh read_mesh_argument(const Arguments& args, const std::string& path, Mesh_report* report) {
  return read_mesh(path, report,
                   parameters::keep_all_components(args.flag("all-components")).strict(args.flag("strict")));
}

internal::Triangle_arrays read_triangle_arrays_argument(const Arguments& args, const std::string& path,
                                                        Mesh_report* report) {
  return internal::triangle_arrays_from_polygon_soup(read_polygon_soup(path), path, args.flag("all-components"),
                                                     report, args.flag("strict"));
}

void print_repairs(const Mesh_report& report) {
  for (const auto& change : report.changes) std::cerr << report.source << ": validation: " << change << "\n";
}

int run_info(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json", "all-components", "strict"}, {});
  args.expect_positional(1, 1, "one mesh file");
  const std::string path = args.positional()[0];
  Mesh_report report;
  const Mesh mesh = read_mesh_argument(args, path, &report);
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  const internal::Mesh_topology topology = internal::mesh_topology(arrays);
  double area = 0;
  for (const auto& t : arrays.triangles) {
    const auto &a = arrays.points[t[0]], &b = arrays.points[t[1]], &c = arrays.points[t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    area += 0.5 * std::sqrt(std::pow(u[1] * v[2] - u[2] * v[1], 2) + std::pow(u[2] * v[0] - u[0] * v[2], 2) +
                            std::pow(u[0] * v[1] - u[1] * v[0], 2));
  }
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("file").value(path)
        .key("vertices").value(std::uint64_t(topology.vertices))
        .key("faces").value(std::uint64_t(topology.faces))
        .key("edges").value(std::uint64_t(topology.edges))
        .key("components").value(std::uint64_t(report.components))
        .key("kept_components").value(std::uint64_t(topology.components))
        .key("boundary_loops").value(std::uint64_t(topology.boundary_loops))
        .key("euler_characteristic").value(std::int64_t(topology.euler_characteristic))
        .key("genus").value(std::int64_t(topology.genus))
        .key("area").value(area)
        .key("input_vertices").value(std::uint64_t(report.input_vertices))
        .key("input_faces").value(std::uint64_t(report.input_faces))
        .key("strict").value(report.strict)
        .key("repairs").begin_object()
        .key("removed_degenerate_faces").value(std::uint64_t(report.removed_degenerate_faces))
        .key("collapsed_edges").value(std::uint64_t(report.collapsed_edges))
        .key("cut_non_manifold_edges").value(std::uint64_t(report.cut_non_manifold_edges))
        .key("split_non_manifold_vertices").value(std::uint64_t(report.split_non_manifold_vertices))
        .key("dropped_component_vertices").value(std::uint64_t(report.dropped_component_vertices))
        .key("repaired_area_change").value(report.repaired_area_change)
        .end_object()
        .key("changes").begin_array();
    for (const auto& change : report.changes) json.value(change);
    json.end_array().end_object();
    json.finish();
  } else {
    std::cout << path << "\n  vertices " << topology.vertices << ", faces " << topology.faces << ", edges "
              << topology.edges << "\n  components in the file " << report.components << ", kept "
              << topology.components << "\n  boundary loops " << topology.boundary_loops << ", Euler characteristic "
              << topology.euler_characteristic << ", genus " << topology.genus << "\n  area " << area << "\n";
    if (report.changes.empty()) std::cout << "  validation changed nothing\n";
    for (const auto& change : report.changes) std::cout << "  validation: " << change << "\n";
  }
  return exit_success;
}

int run_spectrum(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json", "lumped", "all-components", "strict"}, {"k"});
  args.expect_positional(1, 1, "one mesh file");
  const Clock::time_point start = Clock::now();
  const int k = static_cast<int>(args.integer("k", 11, 1, 100000));
  Mesh_report report;
  const internal::Triangle_arrays mesh = read_triangle_arrays_argument(args, args.positional()[0], &report);
  Spectrum_options options;
  options.number_of_eigenfunctions = 1;  // prints eigenvalues only
  options.number_of_eigenvalues = k;
  options.lumped_mass = args.flag("lumped");
  const Spectrum spectrum =
      about_file(args.positional()[0], [&] { return internal::laplace_beltrami_spectrum(mesh, options); });
  const double seconds = seconds_since(start);
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object().key("eigenvalues").begin_array();
    for (double lambda : spectrum.eigenvalues) json.value(lambda);
    json.end_array()
        .key("vertices").value(std::uint64_t(mesh.number_of_vertices()))
        .key("faces").value(std::uint64_t(mesh.number_of_faces()))
        .key("seconds").value(seconds)
        .end_object();
    json.finish();
  } else {
    for (const auto& change : report.changes) std::cerr << "validation: " << change << "\n";
    std::cout << std::setprecision(10);
    for (std::size_t i = 0; i < spectrum.eigenvalues.size(); ++i)
      std::cout << "lambda_" << i + 1 << " " << spectrum.eigenvalues[i] << "\n";
    std::cout << "# " << mesh.number_of_vertices() << " vertices, " << mesh.number_of_faces() << " faces, "
              << std::setprecision(3) << seconds << " s\n";
  }
  return exit_success;
}

int run_critical(int argc, char** argv) {
  std::set<std::string> valued = descriptor_options({"epsilon_ratio", "critical_point_simplification"});
  valued.insert({"eigenfunctions", "function"});
  Arguments args(argc, argv, 1, {"json", "all-components", "strict"}, valued);
  args.expect_positional(1, 1, "one mesh file");
  if (args.has("function") && args.has("eigenfunctions"))
    throw Usage_error("give either --eigenfunctions or --function, not both");
  const Critical_point_options options = critical_point_options(descriptor_parameters(args));

  Mesh_report report;
  const Mesh mesh = read_mesh_argument(args, args.positional()[0], &report);
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  const internal::Vertex_links links = internal::vertex_links(arrays);
  const internal::Mesh_topology topology = internal::mesh_topology(arrays);

  struct Field_result {
    int index;
    Critical_points critical;
    Euler_relation euler;
  };
  std::vector<Field_result> results;
  if (args.has("function")) {
    const std::vector<double> f = read_field_file(args.value("function"), arrays.number_of_vertices());
    Critical_points critical = classify_critical_points(arrays, links, f.data(), options);
    const Euler_relation euler = euler_relation(arrays, links, critical);
    results.push_back({0, std::move(critical), euler});
  } else {
    const std::vector<int> indices = parse_index_list(args.value("eigenfunctions", "2-5"), "--eigenfunctions");
    const int k = *std::max_element(indices.begin(), indices.end());
    const Spectrum spectrum = about_file(args.positional()[0], [&] {
      return laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(k));
    });
    for (int index : indices) {
      const Eigen::VectorXd f = spectrum.eigenfunctions.col(index - 1);
      Critical_points critical = classify_critical_points(arrays, links, f.data(), options);
      const Euler_relation euler = euler_relation(arrays, links, critical);
      results.push_back({index, std::move(critical), euler});
    }
  }

  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object().key("fields").begin_array();
    for (const auto& r : results) {
      json.begin_object().key("index").value(r.index);
      if (r.index == 0) json.key("function").value(args.value("function"));
      json.key("maxima").value(std::uint64_t(r.critical.maxima))
          .key("minima").value(std::uint64_t(r.critical.minima))
          .key("saddles").value(std::uint64_t(r.critical.saddles))
          .key("euler_relation_holds").value(r.euler.holds())
          .end_object();
    }
    json.end_array()
        .key("euler_characteristic").value(std::int64_t(topology.euler_characteristic))
        .key("genus").value(std::int64_t(topology.genus))
        .key("boundary_loops").value(std::uint64_t(topology.boundary_loops))
        .end_object();
    json.finish();
  } else {
    std::cout << "Euler characteristic " << topology.euler_characteristic << ", genus " << topology.genus
              << ", boundary loops " << topology.boundary_loops << "\n";
    for (const auto& r : results) {
      std::cout << (r.index == 0 ? std::string("field ") + args.value("function") : "f_" + std::to_string(r.index))
                << ": " << r.critical.maxima << " maxima, " << r.critical.minima << " minima, " << r.critical.saddles
                << " saddles (min - saddles + max = " << r.euler.critical_sum() << "; Euler relation "
                << (r.euler.holds() ? "holds" : "FAILS") << ")\n";
    }
  }
  return exit_success;
}

}  // namespace tool
}  // namespace isomatch
