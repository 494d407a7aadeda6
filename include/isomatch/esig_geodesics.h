// Geodesic distances on a triangle mesh through an extended sphere-of-influence graph (eSIG,
// paper §3.2; Darom et al. 2006): a graph over a dense point set on the surface whose shortest
// paths (Dijkstra) approximate geodesics much better than paths along the mesh edges, at a cost
// set by the graph size and not by the mesh resolution. The sampling stage (§3.3) runs hundreds
// of Dijkstra searches on it: full distance fields, multi-source fields with the label of the
// nearest source (geodesic Voronoi cells), and incremental updates when one source is added.
//
// The graph is a Boost.Graph `compressed_sparse_row_graph` (both directions of every edge
// stored, bundled weight); the searches use a compiled Dijkstra kernel that returns exactly what
// `boost::dijkstra_shortest_paths` returns on the same graph (the tests cross-check both).
// doc/geodesics.md describes the construction rules, the defaults and their measured trade-off.
#ifndef ISOMATCH_ESIG_GEODESICS_H
#define ISOMATCH_ESIG_GEODESICS_H

#include <isomatch/descriptor_parameters.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/parameters.h>

#include <boost/graph/compressed_sparse_row_graph.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace isomatch {

/// Index of an eSIG node (0 .. number_of_nodes()-1).
using node_index = std::uint32_t;

/// Weight of a graph edge: the Euclidean length of the segment between its two nodes.
struct Esig_edge {
  double weight = 0;  ///< the length
};

/// What the construction found and removed (for reports and tests).
struct Esig_statistics {
  std::size_t candidate_edges = 0;    ///< node pairs whose spheres of influence intersect
  std::size_t long_edges = 0;         ///< of those, removed as too long (outliers)
  std::size_t off_surface_edges = 0;  ///< of those, removed as not lying on the surface
  std::size_t repair_links = 0;       ///< links added to reconnect graph components (usually 0)
  std::size_t components = 0;         ///< connected components of the final graph
  double median_radius = 0;           ///< median sphere-of-influence radius
};

/**
 * \brief The eSIG of a triangle mesh: nodes on the surface, weighted edges, and the links from
 * mesh vertices to nodes.
 *
 * Nodes are numbered with the mesh vertices first when they are included (node v is vertex v),
 * then the surface samples. Every node lies on a face: `faces[i]` and `barycentric[i]` locate it
 * (a vertex node gets one of its faces, with weight 1 at its corner), so any per-vertex function
 * interpolates linearly to the nodes.
 */
struct Esig_graph {
  /// Boost.Graph's CSR graph, node indices as vertices, Esig_edge as edge property.
  using Graph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, Esig_edge,
                                                   boost::no_property, node_index, std::uint32_t>;
  /// "No such node, face or vertex".
  static constexpr std::uint32_t invalid = std::numeric_limits<std::uint32_t>::max();

  std::vector<std::array<double, 3>> positions;    ///< node positions
  std::vector<std::uint32_t> faces;                ///< the face each node lies on
  std::vector<std::array<double, 3>> barycentric;  ///< its barycentric coordinates in that face
  std::vector<std::uint32_t> vertices;             ///< the mesh vertex a node is, or `invalid`
  std::vector<double> radii;                       ///< sphere-of-influence radius of each node
  /// For each mesh vertex, its node when vertices are nodes, `invalid` otherwise.
  std::vector<node_index> vertex_nodes;
  /// The nearest nodes of every mesh vertex along the surface (a vertex that is a node has only
  /// itself, at distance 0): vertex v links to link_nodes[link_offsets[v] .. link_offsets[v+1])
  /// at Euclidean distances link_distances[...], nearest first. A vertex that is not a node gets
  /// its distances through them (see `node_to_vertex_distances`).
  std::vector<std::uint32_t> link_offsets;
  std::vector<node_index> link_nodes;  ///< see link_offsets
  std::vector<double> link_distances;  ///< see link_offsets
  /// The weighted graph; out_edges(i, graph) lists both directions of every undirected edge.
  Graph graph;
  Esig_statistics statistics;  ///< what the construction found (sizes, rejected edges, repairs)

  /// The number of nodes.
  std::size_t number_of_nodes() const { return positions.size(); }
  /// The number of vertices of the mesh the graph was built on.
  std::size_t number_of_mesh_vertices() const { return vertex_nodes.size(); }
  /// Undirected edges (each is stored as two arcs in `graph`).
  std::size_t number_of_edges() const { return boost::num_edges(graph) / 2; }
};

/// Construction parameters of the compiled core; the named parameters of `build_esig` map onto
/// these fields (see there for their meaning and the reasons of the defaults).
struct Esig_options {
  std::size_t esig_surface_points = descriptor_defaults::esig_surface_points;    ///< surface points as nodes
  bool esig_use_mesh_vertices = descriptor_defaults::esig_use_mesh_vertices;     ///< the mesh vertices as nodes too
  int esig_neighbors = descriptor_defaults::esig_neighbors;                      ///< k of the spheres of influence
  std::uint64_t random_seed = descriptor_defaults::random_seed;                  ///< seed of the surface points
  int number_of_threads = 0;  ///< TBB threads of the construction (0: all, see set_thread_limit()); same result for any
  /// Nodes each mesh vertex links to, nearest first: 0 for max(24, 4k), what geodesic distances
  /// from any vertex need; 1 for the nearest node only, all that maps a vertex to the graph.
  std::size_t vertex_links = 0;
};

namespace internal {
/// The compiled core of `build_esig`: every face-graph overload ends here.
Esig_graph build_esig(const Triangle_arrays& mesh, const Esig_options& options);
}  // namespace internal

/**
 * \brief Builds the extended sphere-of-influence graph of a triangle mesh.
 *
 * Nodes: `esig_surface_points` points spread evenly over the surface (uniform random candidates
 * by area, four times too many, thinned by weighted sample elimination to a blue-noise set; the
 * nodes are numbered by face, then in order of generation), plus the mesh vertices if `esig_use_mesh_vertices`.
 * The sphere of influence of a node has as radius r the distance to its k-th nearest node; two
 * nodes whose spheres intersect (|p_i - p_j| <= r_i + r_j) are joined by an edge of weight
 * |p_i - p_j|, unless the edge is
 *  - too long: longer than 3 min(r_i, r_j), i.e. joining a node to a much sparser one far away
 *    (a lone node at a tip, or a sparse patch of mesh vertices, would otherwise reach over its
 *    denser neighbourhood); between nodes of similar radii no edge is that long; or
 *  - off the surface: the shortest path found along the surface from p_i to p_j is longer than
 *    1.5 |p_i - p_j| + 0.5 min(r_i, r_j). Paths are the segment itself when both nodes lie on one
 *    face or (unfolded) on two faces sharing an edge, and otherwise walks p_i -> a corner of its
 *    face -> mesh edges -> a corner of the face of p_j -> p_j (a vertex node walks from itself).
 *    This removes the shortcuts across gaps narrower than the sampling (touching limbs, closed
 *    lips) and next to nothing on a smooth surface.
 * If the graph still has more components than the mesh, they are joined by links between nodes
 * that own neighbouring mesh vertices (counted in `statistics.repair_links`), so that a connected
 * mesh always gives a connected graph. A mesh component that receives no sample gets a node at
 * the centroid of its largest face. Every mesh vertex is linked to its max(24, 4k) nearest nodes
 * among those it reaches along the surface by the rule above. The construction is deterministic
 * for a seed, whatever the number of threads, and invariant (up to the node numbering) under
 * rigid motions and scaling of the mesh.
 *
 * Defaults and their measured trade-off (doc/geodesics.md): on TOSCA meshes the error comes
 * mostly from edges that cut across the curvature of thin parts, so many short edges (more
 * points, small k) beat few long ones; on michael0 (52,565 vertices) the default graph has 8,000
 * nodes and 82k edges, one full Dijkstra search takes about 0.75 ms and the construction about
 * 0.3 s on one core; the mean relative error against exact polyhedral geodesics is about 1%.
 *
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces
 * \tparam NamedParameters a sequence of named parameters
 * \param mesh the mesh
 * \param np optional named parameters among:
 *   - `esig_surface_points` (std::size_t, default 8000): number of points spread on the surface,
 *     independent of the mesh resolution. The cost of a search grows with it.
 *   - `esig_use_mesh_vertices` (bool, default `false`): also make every mesh vertex a node (node
 *     v is vertex v). Vertex distances are then those of the graph exactly, but the graph grows
 *     with the mesh resolution and so do the searches (52k vertices: 12 times slower).
 *   - `esig_neighbors` (int, default 5): k, the neighbour rank that defines the radius of the
 *     sphere of influence. A node has about 4k edges; larger k gives more directions (better on
 *     smooth, gently curved surfaces) but longer edges (which cut across thin parts).
 *   - `random_seed` (std::uint64_t, default 20091): seed of the surface sampling.
 *   - `number_of_threads` (int, default 0 = all cores): threads of the construction, which is
 *     parallel where TBB is available; the result does not depend on it.
 *   - `vertex_links` (std::size_t, default 0 = max(24, 4k)): how many nearest nodes each mesh
 *     vertex links to. Distances from or to a vertex that is not a node go through its links
 *     (24 and more: doc/geodesics.md); 1 keeps only the nearest node, which is all the descriptor
 *     pipeline reads (it maps vertices to nodes), and saves 12 bytes per vertex and link
 *     (15 MB on michael0). The nearest node is the same for every value.
 *   - `vertex_point_map` (default `get_const_property_map(CGAL::vertex_point, mesh)`).
 *   - `vertex_index_map` (default the mesh's internal vertex index): numbering of the mesh
 *     vertices in `vertex_nodes` and the vertex links.
 * \return the graph, with the links from every mesh vertex to its nearest nodes.
 * \throws Parameter_error if k < 1, the number of threads is negative or there are fewer than
 *         k + 1 nodes; Invalid_mesh_error if the mesh has no face, no area, an isolated vertex or
 *         a non-triangle face.
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters,
          typename = std::enable_if_t<!std::is_same_v<NamedParameters, Esig_options>>>
Esig_graph build_esig(const TriangleMesh& mesh, const NamedParameters& np = parameters::default_values()) {
  using parameters::choose_parameter;
  using parameters::get_parameter;
  Esig_options options;
  options.esig_surface_points = static_cast<std::size_t>(
      choose_parameter(get_parameter(np, internal_np::esig_surface_points), options.esig_surface_points));
  options.esig_use_mesh_vertices =
      choose_parameter(get_parameter(np, internal_np::esig_use_mesh_vertices), options.esig_use_mesh_vertices);
  options.esig_neighbors =
      static_cast<int>(choose_parameter(get_parameter(np, internal_np::esig_neighbors), options.esig_neighbors));
  options.random_seed =
      static_cast<std::uint64_t>(choose_parameter(get_parameter(np, internal_np::random_seed), options.random_seed));
  options.number_of_threads = static_cast<int>(
      choose_parameter(get_parameter(np, internal_np::number_of_threads), options.number_of_threads));
  options.vertex_links = static_cast<std::size_t>(
      choose_parameter(get_parameter(np, internal_np::vertex_links), options.vertex_links));
  return internal::build_esig(internal::to_triangle_arrays(mesh, np), options);
}

/// The same with every setting in one struct (e.g. esig_options() of a Descriptor_parameters);
/// `np` gives only `vertex_point_map` and `vertex_index_map`.
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Esig_graph build_esig(const TriangleMesh& mesh, const Esig_options& options,
                      const NamedParameters& np = parameters::default_values()) {
  return internal::build_esig(internal::to_triangle_arrays(mesh, np), options);
}

/// Distance value of nodes a search did not reach (other component, or beyond the bound).
constexpr double unreached = std::numeric_limits<double>::infinity();

/**
 * \brief Geodesic distances from one node to every node (a full Dijkstra search).
 * \param graph the eSIG
 * \param source a node of `graph`
 * \return for each node its graph distance to `source` (`unreached` in another component).
 * \throws Parameter_error if `source` is not a node.
 */
std::vector<double> geodesic_distances(const Esig_graph& graph, node_index source);

/**
 * \brief Geodesic distances from one node into a reusable buffer, optionally only up to a bound.
 * \param graph the eSIG
 * \param source a node of `graph`
 * \param out resized to the number of nodes; the exact distance of every node at most `bound`
 *        from `source`, `unreached` for the others. The search stops as soon as the nearest
 *        unsettled node is farther than `bound`, so its cost is that of the ball it explores.
 * \param bound the largest distance of interest (default: everything).
 * \throws Parameter_error if `source` is not a node.
 */
void geodesic_distances(const Esig_graph& graph, node_index source, std::vector<double>& out,
                        double bound = unreached);

/**
 * \brief Geodesic distances from one node, stopping once every target is settled.
 * \param graph the eSIG
 * \param source a node of `graph`
 * \param targets the nodes whose distances are needed (repetitions allowed)
 * \param out resized to the number of nodes; exact distances of the targets and of every node
 *        nearer than the farthest target (all are settled first), `unreached` elsewhere.
 * \param bound the search also stops beyond this distance; targets farther are `unreached`.
 * \throws Parameter_error if `source` or a target is not a node.
 */
void geodesic_distances_to_targets(const Esig_graph& graph, node_index source,
                                   const std::vector<node_index>& targets, std::vector<double>& out,
                                   double bound = unreached);

/// Distance of every node to the nearest of a set of sources, and which source that is: the
/// geodesic Voronoi diagram of the sources on the graph (paper §3.3).
struct Geodesic_voronoi {
  std::vector<node_index> sources;   ///< the sources, in the order they were given/added
  std::vector<double> distance;      ///< per node: distance to the nearest source
  /// per node: index in `sources` of its nearest source (`Esig_graph::invalid` if unreached).
  /// Ties go to the source that comes first, so equal-distance nodes keep their older label.
  std::vector<std::uint32_t> label;
};

/**
 * \brief Multi-source Dijkstra: distance to the nearest source and its label for every node.
 * \param graph the eSIG
 * \param sources nodes of `graph` (a repeated node keeps its first label)
 * \return the Voronoi diagram; `distance` equals the minimum over the single-source fields.
 * \throws Parameter_error if a source is not a node.
 */
Geodesic_voronoi geodesic_voronoi(const Esig_graph& graph, const std::vector<node_index>& sources);

/**
 * \brief Adds one source to a Voronoi diagram, updating only the nodes it is strictly nearer to.
 *
 * A Dijkstra search from the new source that does not expand a node whose current distance it
 * does not improve: its cost is that of the new cell and its boundary, not of the whole graph.
 * The result equals `geodesic_voronoi` on the extended source list.
 * \param graph the eSIG
 * \param source the new source, a node of `graph`; it gets label `voronoi.sources.size()`
 * \param voronoi a diagram of `graph` (possibly with no source yet), updated in place
 * \param changed if not null, receives the nodes whose distance and label changed, in
 *        increasing order of their new distance.
 * \throws Parameter_error if `source` is not a node or `voronoi` does not belong to `graph`.
 */
void add_voronoi_source(const Esig_graph& graph, node_index source, Geodesic_voronoi& voronoi,
                        std::vector<node_index>* changed = nullptr);

/**
 * \brief Geodesic distances over the graph from a mesh vertex to every node.
 *
 * A vertex that is a node is the source itself; another vertex starts the search from its
 * linked nodes at their Euclidean distances from it.
 * \param graph the eSIG
 * \param vertex a mesh vertex (index in the vertex index map used to build `graph`)
 * \param out resized to the number of nodes
 * \param bound as for `geodesic_distances`
 * \throws Parameter_error if `vertex` is out of range.
 */
void geodesic_distances_from_vertex(const Esig_graph& graph, std::uint32_t vertex, std::vector<double>& out,
                                    double bound = unreached);

/**
 * \brief Transfers a node distance field to the mesh vertices: a vertex gets the minimum over
 * its linked nodes of (distance of the node + Euclidean distance to it).
 * \param graph the eSIG
 * \param node_distances one value per node
 * \param out resized to the number of mesh vertices
 * \throws Parameter_error if `node_distances` does not have one value per node.
 */
void node_to_vertex_distances(const Esig_graph& graph, const std::vector<double>& node_distances,
                              std::vector<double>& out);

/**
 * \brief Geodesic distances from one mesh vertex to every mesh vertex (what
 * `isomatch geodesic MESH --from V` prints): `geodesic_distances_from_vertex` followed by
 * `node_to_vertex_distances`, with distance 0 at the source itself.
 * \param graph the eSIG
 * \param vertex the source vertex
 * \return one distance per mesh vertex.
 * \throws Parameter_error if `vertex` is out of range.
 */
std::vector<double> vertex_geodesic_distances(const Esig_graph& graph, std::uint32_t vertex);

}  // namespace isomatch

#endif  // ISOMATCH_ESIG_GEODESICS_H
