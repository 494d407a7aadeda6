// Mesh input: OFF (and its NOFF/COFF/STOFF variants), PLY, OBJ and STL files, each also
// compressed with xz or gzip (mesh.off.xz, mesh.ply.gz, ...), read into a validated
// triangle Surface_mesh. Validation repairs what it can and says so in the report: losslessly
// (triangulating polygons, merging duplicated points, removing isolated vertices and duplicated
// faces, orienting faces consistently, keeping the largest component) and, unless `strict`,
// the defects of real scans (splitting non-manifold vertices into one vertex per fan, cutting
// non-manifold edges into manifold sheets, removing zero-area and needle triangles by edge
// collapse). It throws an error naming the file and the problem for what is not a surface
// (unreadable or truncated file, no faces, non-finite coordinates, indices out of range,
// non-orientable surface, no area left after repair) and, when `strict`, for the defects above.
// OFF and PLY are read by isomatch's own parsers, which bound every count by the size of the
// file; OBJ and STL by CGAL's readers.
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
  std::size_t input_faces = 0;            ///< as declared/read from the file
  std::size_t triangulated_polygons = 0;  ///< faces with more than 3 corners, split into triangles
  std::size_t merged_duplicate_points = 0;    ///< points at the same position as an earlier one, merged
  std::size_t removed_duplicate_faces = 0;    ///< faces with the same corners as an earlier one
  std::size_t removed_isolated_vertices = 0;  ///< points no face uses
  std::size_t reoriented_faces = 0;       ///< faces flipped to make the orientation consistent
  std::size_t components = 0;             ///< connected components found
  std::size_t dropped_component_vertices = 0;  ///< vertices of components not kept
  /// The input had points and no faces (a point cloud): their surface was reconstructed.
  std::size_t reconstructed_from_points = 0;
  bool strict = false;                    ///< read with `strict`: the repairs below were refused
  /// Zero-area or needle faces removed: collapsed (with their neighbour across the collapsed
  /// edge) or polygons that repeat a corner. Zero-area: area at most 1e-14 of the squared
  /// bounding-box diagonal; needle: an edge shorter than 2^-23 of the diagonal.
  std::size_t removed_degenerate_faces = 0;
  std::size_t collapsed_edges = 0;        ///< shortest edges of degenerate faces collapsed
  std::size_t cut_non_manifold_edges = 0; ///< edges in more than two faces, cut into manifold sheets
  /// Vertex copies added to split non-manifold vertices (one vertex per fan) and to cut the
  /// non-manifold edges.
  std::size_t split_non_manifold_vertices = 0;
  /// |area after - area before| of the degenerate-face removal (the collapses move vertices).
  double repaired_area_change = 0;
  /// One human-readable line per change above that happened, for `isomatch info`.
  std::vector<std::string> changes;
};

/// A polygon soup: points and polygons as indices into them (any number of corners).
struct Polygon_soup {
  std::vector<std::array<double, 3>> points;       ///< x, y, z
  std::vector<std::vector<std::size_t>> polygons;  ///< corner indices into `points`
};

/// Reads the points and polygons of a mesh file without validating them. The format comes from
/// the extension (.off .ply .obj .stl, optionally followed by .xz or .gz); compressed content is
/// recognized by its magic bytes. Throws Input_error naming `path` if the file is missing,
/// unreadable, truncated, or malformed.
Polygon_soup read_polygon_soup(const std::string& path);

/// Validates a polygon soup and builds the mesh (see the file comment); `source` names the data
/// in messages. With `keep_all_components` false only the component of largest area is kept;
/// with `strict` non-manifold and degenerate input is refused instead of repaired.
Mesh mesh_from_polygon_soup(Polygon_soup soup, const std::string& source, bool keep_all_components,
                            Mesh_report* report = nullptr, bool strict = false);

namespace internal {
struct Triangle_arrays;

/// to_triangle_arrays(mesh_from_polygon_soup(...)) without the halfedge mesh, for the stages
/// that run on arrays (spectrum, eSIG, describe): the same arrays, errors and report. The
/// halfedges are built (and dropped) only when they are the check, in a strict reading or for a
/// soup that had to be reoriented; a repairing reading of a clean soup skips them.
Triangle_arrays triangle_arrays_from_polygon_soup(Polygon_soup soup, const std::string& source,
                                                  bool keep_all_components, Mesh_report* report = nullptr,
                                                  bool strict = false);
}  // namespace internal

/**
 * \brief Reads and validates a triangle mesh file.
 *
 * \tparam NamedParameters a sequence of named parameters
 * \param path    the file (.off/.ply/.obj/.stl, optionally .xz/.gz compressed)
 * \param np      optional named parameters among:
 *   - `keep_all_components` (bool, default `false`): keep every connected component instead of
 *     the one with the largest area. Each kept component then adds a zero eigenvalue to the
 *     Laplace-Beltrami spectrum.
 *   - `strict` (bool, default `false`): refuse non-manifold vertices and edges and zero-area or
 *     needle triangles (an Invalid_mesh_error) instead of repairing them. A mesh without these
 *     defects reads the same either way.
 * \param report  if not null, filled with what validation found and changed.
 * \return the validated mesh: triangles only, oriented, manifold, no isolated vertex, no
 *         zero-area triangle, and (by default) connected.
 * \throws Input_error, Invalid_mesh_error with a message naming `path` and the problem.
 */
template <typename NamedParameters = parameters::Default_named_parameters>
Mesh read_mesh(const std::string& path, Mesh_report* report = nullptr,
               const NamedParameters& np = parameters::default_values()) {
  const bool keep_all = parameters::choose_parameter(
      parameters::get_parameter(np, internal_np::keep_all_components), false);
  const bool strict = parameters::choose_parameter(parameters::get_parameter(np, internal_np::strict), false);
  return mesh_from_polygon_soup(read_polygon_soup(path), path, keep_all, report, strict);
}

/// Reads the points of a file: a point cloud (.xyz or .pts text, a PLY file without faces) or the
/// vertices of a mesh file; compressed as read_polygon_soup(). Throws Input_error naming `path` if
/// the file cannot be read, Invalid_mesh_error if it holds no point or a non-finite coordinate.
/// read_mesh() reads the same files: it reconstructs the surface of a cloud.
std::vector<std::array<double, 3>> read_point_cloud(const std::string& path);

/// The file stem used as a shape's name: "a/b/michael0.off.xz" -> "michael0".
std::string mesh_name_from_path(const std::string& path);

}  // namespace isomatch

#endif  // ISOMATCH_MESH_IO_H
