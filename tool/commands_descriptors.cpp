// geodesic, describe, export: the commands over one mesh's eSIG geodesics, sampling and descriptors.
#include "commands.h"

#include <isomatch/descriptors.h>
#include <isomatch/internal/atomic_file.h>
#include <isomatch/internal/json_writer.h>
#include <isomatch/mesh_io.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace isomatch {
namespace tool {
namespace {

using Clock = std::chrono::steady_clock;

std::uint32_t vertex_argument(const std::string& text, std::size_t vertices, const std::string& option) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || static_cast<unsigned long long>(v) >= vertices)
    throw Usage_error(option + " expects a vertex index in [0, " + std::to_string(vertices) + "), got '" + text + "'");
  return static_cast<std::uint32_t>(v);
}

/// Distinct colours for labels: golden-ratio hue steps.
std::array<unsigned char, 3> label_colour(std::uint32_t label) {
  const double h = std::fmod(label * 0.618033988749895, 1.0) * 6.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  double rgb[3];
  switch (static_cast<int>(h)) {
    case 0: rgb[0] = 1, rgb[1] = x, rgb[2] = 0; break;
    case 1: rgb[0] = x, rgb[1] = 1, rgb[2] = 0; break;
    case 2: rgb[0] = 0, rgb[1] = 1, rgb[2] = x; break;
    case 3: rgb[0] = 0, rgb[1] = x, rgb[2] = 1; break;
    case 4: rgb[0] = x, rgb[1] = 0, rgb[2] = 1; break;
    default: rgb[0] = 1, rgb[1] = 0, rgb[2] = x; break;
  }
  return {static_cast<unsigned char>(55 + 200 * rgb[0]), static_cast<unsigned char>(55 + 200 * rgb[1]),
          static_cast<unsigned char>(55 + 200 * rgb[2])};
}

/// Blue-white-red colour map over [lo, hi].
std::array<unsigned char, 3> value_colour(double value, double lo, double hi) {
  const double t = hi > lo ? std::min(1.0, std::max(0.0, (value - lo) / (hi - lo))) : 0.5;
  const double r = t < 0.5 ? 2 * t : 1.0, b = t < 0.5 ? 1.0 : 2 * (1 - t), g = 1.0 - std::fabs(2 * t - 1);
  return {static_cast<unsigned char>(255 * r), static_cast<unsigned char>(255 * (0.3 + 0.7 * g)),
          static_cast<unsigned char>(255 * b)};
}

template <typename T>
void put(std::ostream& out, T value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));  // PLY binary_little_endian on x86/ARM
}

}  // namespace

namespace {

struct Descriptor_option {
  const char* name;
  const char* flag;
  const char* help;
};

// The flag and help columns of the list, with the default in its text form.
const std::vector<Descriptor_option>& descriptor_option_table() {
  static const std::vector<Descriptor_option> table = {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  {#name, flag, help},
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  };
  return table;
}

}  // namespace

std::set<std::string> descriptor_options(const std::vector<std::string>& names) {
  std::set<std::string> options;
  for (const Descriptor_option& o : descriptor_option_table())
    if (names.empty() || std::find(names.begin(), names.end(), o.name) != names.end()) options.insert(o.flag);
  if (!names.empty() && options.size() != names.size()) throw std::logic_error("descriptor_options: unknown name");
  return options;
}

std::set<std::string> with_descriptor_options(std::set<std::string> valued) {
  const std::set<std::string> options = descriptor_options();
  valued.insert(options.begin(), options.end());
  return valued;
}

bool any_descriptor_option(const Arguments& args) {
  for (const Descriptor_option& o : descriptor_option_table())
    if (args.has(o.flag)) return true;
  return false;
}

Descriptor_parameters descriptor_parameters(const Arguments& args, Descriptor_parameters p) {
  for (const Descriptor_option& o : descriptor_option_table()) {
    if (!args.has(o.flag)) continue;
    try {
      set_descriptor_parameter(p, o.name, args.value(o.flag));
      validate_descriptor_parameters(p);
    } catch (const Parameter_error& e) {
      throw Usage_error("--" + std::string(o.flag) + ": " + e.what());
    }
  }
  return p;
}

std::string descriptor_options_help() {
  const Descriptor_parameters defaults;
  std::istringstream default_values(defaults.to_string());
  std::string out, name_value;
  for (const Descriptor_option& o : descriptor_option_table()) {
    default_values >> name_value;
    out += "  --" + std::string(o.flag) + " VALUE: " + o.help + " (" + name_value + ")\n";
  }
  return out;
}

int run_geodesic(int argc, char** argv) {
  std::set<std::string> valued =
      descriptor_options({"esig_surface_points", "esig_use_mesh_vertices", "esig_neighbors", "random_seed"});
  valued.insert({"from", "to", "o"});
  Arguments args(argc, argv, 1, {"json", "all-components", "strict"}, valued);
  args.expect_positional(1, 1, "one mesh file");
  if (!args.has("from")) throw Usage_error("--from V is required");
  Mesh_report report;
  const Mesh mesh = read_mesh_argument(args, args.positional()[0], &report);
  const std::uint32_t from = vertex_argument(args.value("from"), mesh.number_of_vertices(), "--from");
  std::vector<std::uint32_t> to;
  for (const std::string& t : args.values("to")) to.push_back(vertex_argument(t, mesh.number_of_vertices(), "--to"));
  const Esig_options options = esig_options(descriptor_parameters(args));
  const Esig_graph graph = about_file(args.positional()[0], [&] { return build_esig(mesh, options); });
  const std::vector<double> all = vertex_geodesic_distances(graph, from);
  std::vector<double> selected;
  if (to.empty()) selected = all;
  for (std::uint32_t v : to) selected.push_back(all[v]);
  if (args.has("o"))
    internal::write_file_atomically(args.value("o"), [&](std::ostream& out) {
      out << std::setprecision(17);
      for (double d : selected) out << d << "\n";
    });
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object().key("distances").begin_array();
    for (double d : selected) json.value(d);
    json.end_array().end_object();
    json.finish();
  } else if (!args.has("o")) {
    std::cout << std::setprecision(10);
    for (std::size_t i = 0; i < selected.size(); ++i)
      std::cout << (to.empty() ? i : to[i]) << " " << selected[i] << "\n";
  }
  return exit_success;
}

int run_describe(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"json", "all-components", "strict", "compact"}, with_descriptor_options({"o"}));
  args.expect_positional(1, 1, "one mesh file");
  if (!args.has("o")) throw Usage_error("-o FILE.isod is required");
  const Descriptor_parameters p = descriptor_parameters(args);
  const Clock::time_point start = Clock::now();
  const std::string path = args.positional()[0];
  Mesh_report report;
  const internal::Triangle_arrays mesh = read_triangle_arrays_argument(args, path, &report);
  print_repairs(report);
  Shape_descriptor descriptor = about_file(path, [&] {
    return internal::describe_shape(mesh, p);
  });
  descriptor.name = mesh_name_from_path(path);
  write_descriptor(args.value("o"), descriptor, args.flag("compact") ? Isod_version::compact : Isod_version::full);
  const double total = std::chrono::duration<double>(Clock::now() - start).count();
  const Stage_timings& t = descriptor.timings;
  if (args.flag("json")) {
    internal::Json_writer json(std::cout);
    json.begin_object()
        .key("anchors").value(std::uint64_t(descriptor.anchors))
        .key("samples").value(std::uint64_t(descriptor.samples.size()))
        .key("references").value(std::uint64_t(descriptor.number_of_references()))
        .key("seconds").begin_object()
        .key("spectrum").value(t.spectrum)
        .key("multiplicity_check").value(t.multiplicity_check)
        .key("esig").value(t.esig)
        .key("sampling").value(t.critical_points + t.sampling)
        .key("descriptors").value(t.descriptors)
        .key("total").value(total)
        .end_object()
        .end_object();
    json.finish();
  } else {
    std::cout << descriptor.name << ": " << descriptor.anchors << " anchors (from " << descriptor.critical_points
              << " extrema), " << descriptor.samples.size() << " samples, " << descriptor.number_of_references()
              << " reference points -> " << args.value("o") << "\n"
              << std::setprecision(3) << "seconds: spectrum " << t.spectrum << " (its multiplicity check "
              << t.multiplicity_check << ", beside the sampling), eSIG " << t.esig << ", sampling "
              << t.critical_points + t.sampling << ", descriptors " << t.descriptors << ", total " << total << "\n";
  }
  return exit_success;
}

namespace {

/// The mesh with every stage's vertex maps (eigenfunctions 2..k, their critical types, the
/// Voronoi labels) as binary PLY properties, coloured by `colour`.
void write_stage_ply(const std::string& out_path, const std::string& source, const Mesh& mesh, int k,
                     const std::string& colour) {
  std::vector<Mesh::Property_map<Mesh::Vertex_index, double>> functions;
  std::vector<Mesh::Property_map<Mesh::Vertex_index, std::int8_t>> types;
  for (int e = 2; e <= k; ++e) {
    functions.push_back(mesh.property_map<Mesh::Vertex_index, double>(eigenfunction_map_name(e)).first);
    types.push_back(mesh.property_map<Mesh::Vertex_index, std::int8_t>(critical_type_map_name(e)).first);
  }
  const auto voronoi = mesh.property_map<Mesh::Vertex_index, std::uint32_t>(voronoi_label_map_name()).first;
  const auto& f2 = functions.front();
  const auto& type2 = types.front();
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (auto v : mesh.vertices()) lo = std::min(lo, f2[v]), hi = std::max(hi, f2[v]);
  internal::write_file_atomically(
      out_path,
      [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\ncomment isomatch export of " << source
            << "\nelement vertex " << mesh.number_of_vertices()
            << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
               "property uchar blue\n";
        for (int e = 2; e <= k; ++e) out << "property float eigenfunction_" << e << "\n";
        for (int e = 2; e <= k; ++e) out << "property char critical_type_" << e << "\n";
        out << "property int voronoi_label\nelement face " << mesh.number_of_faces()
            << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (auto v : mesh.vertices()) {
          const Point_3& point = mesh.point(v);
          put<float>(out, static_cast<float>(point.x()));
          put<float>(out, static_cast<float>(point.y()));
          put<float>(out, static_cast<float>(point.z()));
          std::array<unsigned char, 3> c;
          if (colour == "voronoi") c = label_colour(voronoi[v]);
          else if (colour == "eigenfunction") c = value_colour(f2[v], lo, hi);
          else c = type2[v] == 1 ? std::array<unsigned char, 3>{40, 80, 255}
                   : type2[v] == 2 ? std::array<unsigned char, 3>{255, 40, 40}
                   : type2[v] == 3 ? std::array<unsigned char, 3>{20, 20, 20}
                                   : std::array<unsigned char, 3>{200, 200, 200};
          for (unsigned char channel : c) put<unsigned char>(out, channel);
          for (const auto& f : functions) put<float>(out, static_cast<float>(f[v]));
          for (const auto& t : types) put<std::int8_t>(out, t[v]);
          put<std::int32_t>(out, static_cast<std::int32_t>(voronoi[v]));
        }
        for (auto f : mesh.faces()) {
          put<unsigned char>(out, 3);
          for (auto v : mesh.vertices_around_face(mesh.halfedge(f))) put<std::int32_t>(out, static_cast<std::int32_t>(v));
        }
      },
      true);
}

/// The samples as an ASCII point cloud: anchors red, the other reference points yellow, the rest
/// white, with their order and roles as properties.
void write_samples_ply(const std::string& samples_path, const Shape_descriptor& descriptor) {
  internal::write_file_atomically(samples_path, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\ncomment isomatch samples in sampling order\nelement vertex "
        << descriptor.samples.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
           "property uchar blue\nproperty int order\nproperty uchar anchor\nproperty uchar reference\nend_header\n";
    out << std::setprecision(9);
    for (std::size_t i = 0; i < descriptor.samples.size(); ++i) {
      const bool anchor = i < descriptor.anchors, reference = i < descriptor.number_of_references();
      const auto& s = descriptor.samples[i];
      out << s[0] << " " << s[1] << " " << s[2] << " "
          << (anchor ? "255 30 30" : reference ? "255 220 0" : "255 255 255") << " " << i << " " << anchor << " "
          << reference << "\n";
    }
  });
}

}  // namespace

int run_export(int argc, char** argv) {
  Arguments args(argc, argv, 1, {"all-components", "strict"}, with_descriptor_options({"o", "colour"}));
  args.expect_positional(1, 1, "one mesh file");
  if (!args.has("o")) throw Usage_error("-o OUT.ply is required");
  const std::string out_path = args.value("o");
  const std::string colour = args.value("colour", "voronoi");
  if (colour != "voronoi" && colour != "eigenfunction" && colour != "critical")
    throw Usage_error("--colour expects voronoi, eigenfunction or critical, got '" + colour + "'");
  const Descriptor_parameters p = descriptor_parameters(args);
  Mesh_report report;
  Mesh mesh = read_mesh_argument(args, args.positional()[0], &report);
  print_repairs(report);
  Shape_analysis analysis;
  const Shape_descriptor descriptor =
      about_file(args.positional()[0], [&] { return describe_shape(mesh, p, parameters::default_values(), &analysis); });

  // Every stage in the mesh's property maps, then written from them; the critical points are
  // classified from the eigenfunction maps themselves.
  const auto eigenfunctions = store_eigenfunctions(mesh, analysis.spectrum);
  // The anchors' eigenfunctions only (for a spectral distance the spectrum holds more).
  const int k = std::min(p.number_of_eigenfunctions, static_cast<int>(analysis.spectrum.eigenfunctions.cols()));
  const Critical_point_options critical_options = critical_point_options(p);
  for (int e = 2; e <= k; ++e)
    store_critical_types(mesh, classify_critical_points(mesh, eigenfunctions[e - 1], critical_options), e);
  store_voronoi_labels(mesh, analysis.graph, analysis.samples);
  write_stage_ply(out_path, args.positional()[0], mesh, k, colour);

  std::string samples_path = out_path;
  if (samples_path.size() > 4 && samples_path.compare(samples_path.size() - 4, 4, ".ply") == 0)
    samples_path.erase(samples_path.size() - 4);
  samples_path += "_samples.ply";
  write_samples_ply(samples_path, descriptor);
  std::cout << "wrote " << out_path << " (mesh, colour by " << colour << ") and " << samples_path << " ("
            << descriptor.samples.size() << " samples, " << descriptor.anchors << " anchors)\n";
  return exit_success;
}

}  // namespace tool
}  // namespace isomatch
