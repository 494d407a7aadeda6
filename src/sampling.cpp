#include <isomatch/sampling.h>

#include <isomatch/exceptions.h>

#if defined(ISOMATCH_HAS_TBB)
#include <tbb/parallel_for.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace isomatch {

void geodesic_histogram(const double* distances, std::size_t count, double g_max, int bins, double* out) {
  std::fill(out, out + bins, 0.0);
  if (!(g_max > 0)) return;
  std::size_t total = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const double d = distances[i];
    if (!(d > 0) || !std::isfinite(d)) continue;
    // Bin k holds ((k-1) g_max / B, k g_max / B]: ceil(d B / g_max) - 1, clamped to the last bin
    // (in double first: a distance far above g_max would not fit an int).
    const double bin = std::ceil(d * bins / g_max) - 1;
    const int k = static_cast<int>(std::min(std::max(bin, 0.0), static_cast<double>(bins - 1)));
    out[k] += 1;
    ++total;
  }
  if (total > 0)
    for (int k = 0; k < bins; ++k) out[k] /= static_cast<double>(total);
}

double chi2_distance(const double* a, const double* b, int bins) {
  double sum = 0;
  for (int k = 0; k < bins; ++k) {
    const double s = a[k] + b[k];
    if (s > 0) sum += (a[k] - b[k]) * (a[k] - b[k]) / s;
  }
  return 0.5 * sum;
}

std::string voronoi_label_map_name() { return "v:isomatch_voronoi_label"; }

Mesh::Property_map<Mesh::Vertex_index, std::uint32_t> store_voronoi_labels(Mesh& mesh, const Esig_graph& graph,
                                                                          const Shape_samples& samples) {
  if (mesh.has_garbage() || mesh.number_of_vertices() != graph.number_of_mesh_vertices())
    throw Parameter_error("store_voronoi_labels: the graph was not built on this mesh (vertex count differs, or the "
                          "mesh has removed vertices)");
  auto map = mesh.add_property_map<Mesh::Vertex_index, std::uint32_t>(voronoi_label_map_name(), 0).first;
  store_voronoi_labels(mesh, graph, samples, map);
  return map;
}

namespace internal {
namespace {

using Field = std::vector<double>;

node_index nearest_node(const Esig_graph& graph, std::uint32_t vertex) {
  return graph.link_nodes[graph.link_offsets[vertex]];
}

const char* const disconnected_esig =
    "mesh: the eSIG is disconnected, geodesic distances are undefined between its parts";

/// Incremental sample set: full fields, pairwise distances and the Voronoi diagram, or (without
/// fields) the Voronoi diagram alone.
class Sample_set {
 public:
  Sample_set(const Esig_graph& graph, bool keep_fields) : m_graph(graph), m_keep_fields(keep_fields) {
    m_voronoi.distance.assign(graph.number_of_nodes(), unreached);
    m_voronoi.label.assign(graph.number_of_nodes(), Esig_graph::invalid);
  }

  void add(node_index node) {
    if (!m_keep_fields) {
      // Only the new cell changes, and its search settles nothing beyond it: the nodes whose
      // distance it improves are the nodes a full field would have improved, to the same bits
      // (every node on the shortest path to an improved node is improved itself).
      if (!m_nodes.empty() && !std::isfinite(m_voronoi.distance[node])) throw Invalid_mesh_error(disconnected_esig);
      add_voronoi_source(m_graph, node, m_voronoi);  // changed() is read by `ours` only, which keeps fields
      m_nodes.push_back(node);
      return;
    }
    Field field;
    geodesic_distances(m_graph, node, field);
    for (std::size_t i = 0; i < m_nodes.size(); ++i) {
      const double d = field[m_nodes[i]];
      if (!std::isfinite(d)) throw Invalid_mesh_error(disconnected_esig);
      m_distances[i].push_back(d);
      m_g_max = std::max(m_g_max, d);
    }
    std::vector<double> row(m_nodes.size() + 1, 0.0);
    for (std::size_t i = 0; i < m_nodes.size(); ++i) row[i] = field[m_nodes[i]];
    m_distances.push_back(std::move(row));
    // The full field is at hand, so the Voronoi update is a comparison per node rather than
    // another search; `changed` lists the nodes of the new cell.
    const std::uint32_t label = static_cast<std::uint32_t>(m_nodes.size());
    m_changed.clear();
    for (node_index v = 0; v < field.size(); ++v)
      if (field[v] < m_voronoi.distance[v]) {
        m_voronoi.distance[v] = field[v];
        m_voronoi.label[v] = label;
        m_changed.push_back(v);
      }
    m_nodes.push_back(node);
    m_fields.push_back(std::move(field));
  }

  /// Nodes whose nearest sample became the last one added.
  const std::vector<node_index>& changed() const { return m_changed; }

  std::size_t size() const { return m_nodes.size(); }
  const std::vector<node_index>& nodes() const { return m_nodes; }
  const Geodesic_voronoi& voronoi() const { return m_voronoi; }
  double g_max() const { return m_g_max; }
  /// Distances from sample i to every sample.
  const std::vector<double>& distances(std::size_t i) const { return m_distances[i]; }
  /// Distances from any node to every sample.
  void distances_to_samples(node_index node, std::vector<double>& out) const {
    out.resize(m_nodes.size());
    for (std::size_t i = 0; i < m_nodes.size(); ++i) out[i] = m_fields[i][node];
  }

  Shape_samples finish(std::size_t anchors, std::size_t rejected) {
    Shape_samples samples;
    samples.nodes = m_nodes;
    samples.anchors = anchors;
    samples.rejected_candidates = rejected;
    samples.voronoi = std::move(m_voronoi);
    samples.voronoi.sources = m_nodes;
    if (!m_keep_fields) return samples;
    const std::size_t q = m_nodes.size(), n = m_graph.number_of_nodes();
    samples.fields.resize(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(n));
    samples.distances.resize(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(q));
    for (std::size_t i = 0; i < q; ++i) {
      for (std::size_t v = 0; v < n; ++v) samples.fields(i, v) = static_cast<float>(m_fields[i][v]);
      for (std::size_t j = 0; j < q; ++j) samples.distances(i, j) = m_distances[i][j];
    }
    // Both halves from the field of the later sample: make the matrix exactly symmetric.
    samples.distances = (0.5 * (samples.distances + samples.distances.transpose())).eval();
    samples.g_max = m_g_max;
    return samples;
  }

 private:
  const Esig_graph& m_graph;
  const bool m_keep_fields;
  std::vector<node_index> m_nodes;
  std::vector<Field> m_fields;
  std::vector<std::vector<double>> m_distances;
  Geodesic_voronoi m_voronoi;
  std::vector<node_index> m_changed;
  double m_g_max = 0;
};

/// Nodes on a face with a boundary edge: there the boundary acts as one more Voronoi cell, so a
/// node where two cells meet is a Voronoi vertex (the discrete rule for open surfaces).
std::vector<char> boundary_nodes(const Triangle_arrays& mesh, const Esig_graph& graph) {
  std::vector<std::uint64_t> directed;
  directed.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) directed.push_back((std::uint64_t(t[c]) << 32) | t[(c + 1) % 3]);
  std::sort(directed.begin(), directed.end());
  std::vector<char> boundary_face(mesh.triangles.size(), 0), boundary_vertex(mesh.points.size(), 0);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = mesh.triangles[f][c], b = mesh.triangles[f][(c + 1) % 3];
      if (!std::binary_search(directed.begin(), directed.end(), (std::uint64_t(b) << 32) | a)) {
        boundary_face[f] = 1;
        boundary_vertex[a] = boundary_vertex[b] = 1;
      }
    }
  std::vector<char> flags(graph.number_of_nodes(), 0);
  for (std::size_t i = 0; i < flags.size(); ++i)
    flags[i] = graph.vertices[i] != Esig_graph::invalid ? boundary_vertex[graph.vertices[i]] : boundary_face[graph.faces[i]];
  return flags;
}

/// The distinct Voronoi labels at a node and its graph neighbours (stops counting at `limit`).
std::size_t labels_around(const Esig_graph& graph, const Geodesic_voronoi& voronoi, node_index node,
                          std::uint32_t* labels, std::size_t limit) {
  std::size_t count = 0;
  auto add = [&](std::uint32_t label) {
    if (label == Esig_graph::invalid) return;
    for (std::size_t i = 0; i < count; ++i)
      if (labels[i] == label) return;
    if (count < limit) labels[count++] = label;
  };
  add(voronoi.label[node]);
  for (auto e : boost::make_iterator_range(boost::out_edges(node, graph.graph))) {
    add(voronoi.label[boost::target(e, graph.graph)]);
    if (count == limit) break;
  }
  return count;
}

node_index farthest_node(const Geodesic_voronoi& voronoi) {
  node_index best = 0;
  for (node_index v = 1; v < voronoi.distance.size(); ++v)
    if (voronoi.distance[v] > voronoi.distance[best]) best = v;
  return best;
}

/// A start independent of node numbering up to the seed: the node farthest from node 0.
node_index default_start(const Esig_graph& graph) {
  std::vector<double> field;
  geodesic_distances(graph, 0, field);
  node_index best = 0;
  for (node_index v = 1; v < field.size(); ++v)
    if (std::isfinite(field[v]) && field[v] > field[best]) best = v;
  return best;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

Anchor_points select_anchors(const Triangle_arrays& mesh, const Vertex_links& links, const Spectrum& spectrum,
                             const Esig_graph& graph, const Sampling_options& options,
                             const Critical_point_options& critical_options) {
  Anchor_points anchors;
  const int k = std::min<int>(options.number_of_eigenfunctions, static_cast<int>(spectrum.eigenfunctions.cols()));
  // The eigenfunctions' critical points are independent (two thirds of this stage for four of
  // them, 24 of 36 ms on cat7): found at once, then taken in eigenfunction order.
  std::vector<Critical_points> critical_by_eigenfunction(static_cast<std::size_t>(std::max(k - 1, 0)));
  auto classify = [&](std::size_t i) {
    const Eigen::VectorXd f = spectrum.eigenfunctions.col(static_cast<Eigen::Index>(i) + 1);
    critical_by_eigenfunction[i] = classify_critical_points(mesh, links, f.data(), critical_options);
  };
#if defined(ISOMATCH_HAS_TBB)
  tbb::parallel_for(std::size_t(0), critical_by_eigenfunction.size(), classify);
#else
  for (std::size_t i = 0; i < critical_by_eigenfunction.size(); ++i) classify(i);
#endif
  std::vector<node_index> raw;
  for (const Critical_points& critical : critical_by_eigenfunction) {
    for (const auto& vertices : {critical.maximum_vertices(), critical.minimum_vertices()})
      for (std::uint32_t v : vertices) {
        ++anchors.critical_points;
        const node_index node = nearest_node(graph, v);
        if (std::find(raw.begin(), raw.end(), node) == raw.end()) raw.push_back(node);
      }
  }
  if (raw.empty()) return anchors;

  // g_t: the smallest distance among plain FPS points is the selection distance of the last one.
  {
    Geodesic_voronoi fps;
    fps.distance.assign(graph.number_of_nodes(), unreached);
    fps.label.assign(graph.number_of_nodes(), Esig_graph::invalid);
    add_voronoi_source(graph, raw.front(), fps);
    double last = unreached;
    const std::size_t count = std::min(options.anchor_threshold_samples, graph.number_of_nodes());
    for (std::size_t i = 1; i < count; ++i) {
      const node_index next = farthest_node(fps);
      last = fps.distance[next];
      if (!(last > 0)) break;
      add_voronoi_source(graph, next, fps);
    }
    anchors.threshold = std::isfinite(last) ? last : 0.0;
  }

  // Complete-linkage clustering: merge the two clusters whose farthest members are nearest, as
  // long as the merged cluster's diameter stays below g_t.
  const std::size_t a = raw.size();
  Eigen::MatrixXd d(a, a);
  std::vector<double> field;
  for (std::size_t i = 0; i < a; ++i) {
    // The search stops once every anchor is settled: the same distances as a full field.
    geodesic_distances_to_targets(graph, raw[i], raw, field);
    for (std::size_t j = 0; j < a; ++j) d(i, j) = field[raw[j]];
  }
  d = (0.5 * (d + d.transpose())).eval();
  std::vector<std::vector<std::size_t>> clusters(a);
  for (std::size_t i = 0; i < a; ++i) clusters[i] = {i};
  auto diameter = [&](const std::vector<std::size_t>& x, const std::vector<std::size_t>& y) {
    double m = 0;
    for (std::size_t i : x)
      for (std::size_t j : y) m = std::max(m, d(i, j));
    return m;
  };
  while (clusters.size() > 1) {
    double best = unreached;
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < clusters.size(); ++i)
      for (std::size_t j = i + 1; j < clusters.size(); ++j) {
        const double linkage = diameter(clusters[i], clusters[j]);
        if (linkage < best) best = linkage, bi = i, bj = j;
      }
    if (!(best < anchors.threshold)) break;
    clusters[bi].insert(clusters[bi].end(), clusters[bj].begin(), clusters[bj].end());
    clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(bj));
  }
  // Clusters in order of their first anchor; each kept as its geodesic median.
  for (auto& c : clusters) std::sort(c.begin(), c.end());
  std::sort(clusters.begin(), clusters.end());
  for (const auto& c : clusters) {
    std::size_t median = c.front();
    double best = unreached;
    for (std::size_t i : c) {
      double sum = 0;
      for (std::size_t j : c) sum += d(i, j) * d(i, j);
      if (sum < best) best = sum, median = i;
    }
    anchors.nodes.push_back(raw[median]);
  }
  return anchors;
}

namespace {

/// The uniform strategy: eSIG surface points are area-uniform samples already, so Q is a seeded
/// random subset of them.
Shape_samples uniform_samples(const Esig_graph& graph, std::size_t cap, std::uint64_t seed, Sample_set& set) {
  const std::size_t n = graph.number_of_nodes();
  std::vector<node_index> surface;
  for (node_index v = 0; v < n; ++v)
    if (graph.vertices[v] == Esig_graph::invalid) surface.push_back(v);
  if (surface.empty())
    for (node_index v = 0; v < n; ++v) surface.push_back(v);
  std::uint64_t state = seed ^ 0x5EEDull;
  const std::size_t count = std::min(cap, surface.size());
  for (std::size_t i = 0; i < count; ++i) {  // partial Fisher-Yates, portable across libraries
    const std::size_t j = i + static_cast<std::size_t>(splitmix64(state) % (surface.size() - i));
    std::swap(surface[i], surface[j]);
    set.add(surface[i]);
  }
  return set.finish(0, 0);
}

/// The fps strategy, and anchored_fps after its `anchors` first samples: each next sample the
/// node farthest from the set.
Shape_samples farthest_point_samples(std::size_t cap, std::size_t anchors, Sample_set& set) {
  while (set.size() < cap) {
    const node_index next = farthest_node(set.voronoi());
    if (!(set.voronoi().distance[next] > 0)) break;
    set.add(next);
  }
  return set.finish(anchors, 0);
}

/// §3.3, steps 2-11: the paper's statistically controlled sampling. The Voronoi vertices are
/// kept incrementally: adding a sample changes the labels of its new cell only, so only those
/// nodes and their neighbours can change status. Candidates wait in a max-heap by distance to Q,
/// with stale entries dropped when popped.
class Statistical_sampling {
 public:
  Statistical_sampling(const Triangle_arrays& mesh, const Esig_graph& graph, const Sampling_options& options,
                       Sample_set& set)
      : m_graph(graph),
        m_options(options),
        m_set(set),
        m_on_boundary(boundary_nodes(mesh, graph)),
        m_candidate_histogram(options.histogram_bins),
        m_neighbour_histogram(options.histogram_bins),
        m_is_vertex(graph.number_of_nodes(), 0),
        m_touched(graph.number_of_nodes(), 0),
        m_tested_in(graph.number_of_nodes(), SIZE_MAX) {
    for (node_index v = 0; v < graph.number_of_nodes(); ++v) refresh(v);
  }

  /// Adds samples until the cap, or until no candidate passes the test (steps 10-11).
  void run(std::size_t cap) {
    for (std::size_t iteration = 0; m_set.size() < cap; ++iteration) {
      if (!add_one(iteration)) break;
      update_after_adding();
    }
  }

  /// Candidates that failed the chi^2 test, over the whole run.
  std::size_t rejected() const { return m_rejected; }

 private:
  using Entry = std::pair<double, node_index>;
  static bool farther(const Entry& x, const Entry& y) {
    return x.first < y.first || (x.first == y.first && x.second > y.second);
  }

  void push(double distance, node_index v) {
    m_heap.emplace_back(distance, v);
    std::push_heap(m_heap.begin(), m_heap.end(), farther);
  }

  /// Whether v is a Voronoi vertex of Q now (queued as a candidate if so).
  void refresh(node_index v) {
    std::uint32_t labels[3];
    const Geodesic_voronoi& voronoi = m_set.voronoi();
    const bool vertex = voronoi.distance[v] > 0 &&
                        labels_around(m_graph, voronoi, v, labels, 3) >= (m_on_boundary[v] ? 2u : 3u);
    m_is_vertex[v] = vertex;
    if (vertex) push(voronoi.distance[v], v);
  }

  /// Steps 5-9 for one candidate q: H(q, Q), the samples whose cells contain q, the largest chi^2
  /// between their histograms and q's; q joins Q if it exceeds the threshold.
  bool test(node_index q, std::size_t iteration) {
    const int bins = m_options.histogram_bins;
    const Geodesic_voronoi& voronoi = m_set.voronoi();
    m_tested_in[q] = iteration;
    m_set.distances_to_samples(q, m_to_samples);
    geodesic_histogram(m_to_samples.data(), m_to_samples.size(), m_set.g_max(), bins, m_candidate_histogram.data());
    std::uint32_t cells[64];
    const std::size_t cell_count = labels_around(m_graph, voronoi, q, cells, 64);
    double worst = 0;
    for (std::size_t c = 0; c < cell_count; ++c) {
      const auto& row = m_set.distances(cells[c]);
      geodesic_histogram(row.data(), row.size(), m_set.g_max(), bins, m_neighbour_histogram.data());
      worst = std::max(worst, chi2_distance(m_candidate_histogram.data(), m_neighbour_histogram.data(), bins));
    }
    m_tried.emplace_back(voronoi.distance[q], q);
    if (worst > m_options.chi2_threshold) {
      m_set.add(q);
      return true;
    }
    ++m_rejected;
    return false;
  }

  /// One iteration: candidates in order until one joins Q; false if none does.
  bool add_one(std::size_t iteration) {
    const Geodesic_voronoi& voronoi = m_set.voronoi();
    m_tried.clear();
    // The farthest node comes first when it is no Voronoi vertex: with few samples, or when
    // cells meet only in pairs (a limb's cell ringed by the body's), the bisectors have no
    // vertices and the farthest point lies on a bisector instead (Moenning and Dodgson's
    // argument assumes generic vertices).
    const node_index far = farthest_node(voronoi);
    if (voronoi.distance[far] > 0 && !m_is_vertex[far] && test(far, iteration)) return true;
    while (!m_heap.empty()) {
      std::pop_heap(m_heap.begin(), m_heap.end(), farther);
      const Entry candidate = m_heap.back();
      m_heap.pop_back();
      const node_index q = candidate.second;
      if (!m_is_vertex[q] || candidate.first != voronoi.distance[q]) continue;  // stale
      if (m_tested_in[q] == iteration) continue;                                 // duplicate entry
      if (test(q, iteration)) return true;
    }
    return false;
  }

  /// Rejected candidates are tried again against the new Q; nodes near the new cell get a new
  /// status.
  void update_after_adding() {
    const Geodesic_voronoi& voronoi = m_set.voronoi();
    for (const Entry& e : m_tried)
      if (voronoi.distance[e.second] > 0) push(voronoi.distance[e.second], e.second);
    m_to_refresh.clear();
    auto mark = [&](node_index v) {
      if (!m_touched[v]) m_touched[v] = 1, m_to_refresh.push_back(v);
    };
    for (node_index v : m_set.changed()) {
      mark(v);
      for (auto e : boost::make_iterator_range(boost::out_edges(v, m_graph.graph))) mark(boost::target(e, m_graph.graph));
    }
    for (node_index v : m_to_refresh) {
      m_touched[v] = 0;
      refresh(v);
    }
  }

  const Esig_graph& m_graph;
  const Sampling_options& m_options;
  Sample_set& m_set;
  const std::vector<char> m_on_boundary;
  std::vector<double> m_candidate_histogram, m_neighbour_histogram, m_to_samples;
  std::vector<char> m_is_vertex, m_touched;
  std::vector<std::size_t> m_tested_in;
  std::vector<Entry> m_heap, m_tried;
  std::vector<node_index> m_to_refresh;
  std::size_t m_rejected = 0;
};

}  // namespace

Shape_samples sample_shape(const Triangle_arrays& mesh, const Esig_graph& graph, const Anchor_points& anchors,
                           const Sampling_options& options) {
  const std::size_t cap = std::min(options.maximum_number_of_samples, graph.number_of_nodes());
  if (cap < 1) throw Parameter_error("maximum_number_of_samples must be at least 1");
  if (options.histogram_bins < 1) throw Parameter_error("histogram_bins must be at least 1");
  // Only the chi^2 test of `ours` reads the fields while sampling.
  Sample_set set(graph, options.geodesic_fields || options.sampling_strategy == Sampling_strategy::ours);
  if (options.sampling_strategy == Sampling_strategy::uniform)
    return uniform_samples(graph, cap, options.random_seed, set);

  std::size_t anchor_count = 0;
  if (starts_from_anchors(options.sampling_strategy)) {
    for (node_index node : anchors.nodes)
      if (set.size() < cap) set.add(node);
    anchor_count = set.size();
  }
  if (set.size() == 0) set.add(default_start(graph));
  if (options.sampling_strategy != Sampling_strategy::ours) return farthest_point_samples(cap, anchor_count, set);

  Statistical_sampling sampling(mesh, graph, options, set);
  sampling.run(cap);
  return set.finish(anchor_count, sampling.rejected());
}

}  // namespace internal
}  // namespace isomatch
