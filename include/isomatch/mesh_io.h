// Mesh input: OFF (and its NOFF/COFF/STOFF variants), PLY, OBJ and STL files, each also
// compressed with xz or gzip (mesh.off.xz, mesh.ply.gz, ...), read into a validated
// triangle Surface_mesh. Validation either repairs losslessly and says so in the report
// (triangulating polygons, merging duplicated points, removing isolated vertices, orienting
// faces consistently, keeping the largest component) or throws an error naming the file and
// the problem (unreadable or truncated file, no faces, non-finite coordinates, indices out of
// range, non-manifold edges or vertices, zero-area faces). OFF and PLY are read by isomatch's own
// parsers, which bound every count by the size of the file; OBJ and STL by CGAL's readers.
#ifndef ISOMATCH_MESH_IO_H
#define ISOMATCH_MESH_IO_H

#include <isomatch/exceptions.h>
#include <isomatch/mesh.h>
#include <isomatch/parameters.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace isomatch {

/// What reading and validating a mesh found and changed.
struct Mesh_report {
  std::string source;                     ///< file name (or the name given to an in-memory soup)
  std::size_t input_vertices = 0;         ///< as declared/read from the file
  std::size_t input_faces = 0;
  std::size_t triangulated_polygons = 0;  ///< faces with more than 3 corners, split into triangles
  std::size_t merged_duplicate_points = 0;
  std::size_t removed_duplicate_faces = 0;
  std::size_t removed_isolated_vertices = 0;
  std::size_t reoriented_faces = 0;       ///< faces flipped to make the orientation consistent
  std::size_t components = 0;             ///< connected components found
  std::size_t dropped_component_vertices = 0;  ///< vertices of components not kept
  /// One human-readable line per change above that happened, for `isomatch info`.
  std::vector<std::string> changes;
};

/// A polygon soup: points and polygons as indices into them (any number of corners).
struct Polygon_soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;
};

/// Reads the points and polygons of a mesh file without validating them. The format comes from
/// the extension (.off .ply .obj .stl, optionally followed by .xz or .gz); compressed content is
/// recognized by its magic bytes. Throws Input_error naming `path` if the file is missing,
/// unreadable, truncated, or malformed.
Polygon_soup read_polygon_soup(const std::string& path);

/// Validates a polygon soup and builds the mesh (see the file comment); `source` names the data
/// in messages. With `keep_all_components` false only the component of largest area is kept.
Mesh mesh_from_polygon_soup(Polygon_soup soup, const std::string& source, bool keep_all_components,
                            Mesh_report* report = nullptr);

/**
 * \brief Reads and validates a triangle mesh file.
 *
 * \tparam NamedParameters a sequence of named parameters
 * \param path    the file (.off/.ply/.obj/.stl, optionally .xz/.gz compressed)
 * \param np      optional named parameters among:
 *   - `keep_all_components` (bool, default `false`): keep every connected component instead of
 *     the one with the largest area. Each kept component then adds a zero eigenvalue to the
 *     Laplace-Beltrami spectrum.
 * \param report  if not null, filled with what validation found and changed.
 * \return the validated mesh: triangles only, oriented, manifold, no isolated vertex, and
 *         (by default) connected.
 * \throws Input_error, Invalid_mesh_error with a message naming `path` and the problem.
 */
template <typename NamedParameters = parameters::Default_named_parameters>
Mesh read_mesh(const std::string& path, Mesh_report* report = nullptr,
               const NamedParameters& np = parameters::default_values()) {
  const bool keep_all = parameters::choose_parameter(
      parameters::get_parameter(np, internal_np::keep_all_components), false);
  return mesh_from_polygon_soup(read_polygon_soup(path), path, keep_all, report);
}

/// The file stem used as a shape's name: "a/b/michael0.off.xz" -> "michael0".
std::string mesh_name_from_path(const std::string& path);

}  // namespace isomatch

#endif  // ISOMATCH_MESH_IO_H
