#include <isomatch/spectral_distances.h>

#include <isomatch/exceptions.h>

#include <algorithm>
#include <cmath>

namespace isomatch {
namespace internal {

Eigen::MatrixXd spectral_embedding(const Triangle_arrays& mesh, const Spectrum& spectrum, const Esig_graph& graph,
                                   const std::vector<node_index>& nodes, const Spectral_distance_options& options) {
  if (options.distance == Descriptor_distance::geodesic)
    throw Parameter_error("spectral_embedding: the geodesic distance has no spectral embedding");
  const std::size_t available =
      std::min({spectrum.eigenvalues.size(), static_cast<std::size_t>(spectrum.eigenfunctions.cols()),
                static_cast<std::size_t>(options.distance_eigenfunctions)});
  if (available == 0) throw Invalid_mesh_error("mesh: the spectral distance needs eigenpairs, the spectrum has none");
  // lambda scales as 1 / area: an eigenvalue below 1e-8 / area is a zero eigenvalue of a
  // component up to the solver's round-off (measured about 1e-13 / area), while the smallest
  // non-zero one is pi^2 w / L / area even for a strip of length L and width w, above 1e-4 / area
  // for L / w up to 10^5.
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < available; ++k)
    if (spectrum.eigenvalues[k] * spectrum.area > 1e-8) kept.push_back(k);
  if (kept.empty())
    throw Invalid_mesh_error("mesh: every one of the " + std::to_string(available) +
                             " eigenvalues of the spectral distance is zero (one per connected component): "
                             "raise distance_eigenfunctions above the number of components");
  const double lambda_2 = spectrum.eigenvalues[kept.front()];
  const double t = options.diffusion_time / lambda_2;
  std::vector<double> weight;
  for (std::size_t k : kept)
    weight.push_back(options.distance == Descriptor_distance::diffusion ? std::exp(-t * spectrum.eigenvalues[k])
                                                                         : 1.0 / spectrum.eigenvalues[k]);

  Eigen::MatrixXd embedding(static_cast<Eigen::Index>(nodes.size()), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::array<std::uint32_t, 3>& corners = mesh.triangles[graph.faces[nodes[i]]];
    const std::array<double, 3>& b = graph.barycentric[nodes[i]];
    for (std::size_t c = 0; c < kept.size(); ++c) {
      const auto column = static_cast<Eigen::Index>(kept[c]);
      const double value = b[0] * spectrum.eigenfunctions(corners[0], column) +
                           b[1] * spectrum.eigenfunctions(corners[1], column) +
                           b[2] * spectrum.eigenfunctions(corners[2], column);
      embedding(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = weight[c] * value;
    }
  }
  return embedding;
}

}  // namespace internal

Eigen::MatrixXd pairwise_distances(const Eigen::MatrixXd& embedding) {
  const Eigen::Index n = embedding.rows();
  Eigen::MatrixXd distances = Eigen::MatrixXd::Zero(n, n);
  // Differences, not the Gram-matrix identity |a|^2 + |b|^2 - 2ab, which cancels for near points.
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i)
      distances(i, j) = distances(j, i) = (embedding.row(i) - embedding.row(j)).norm();
  return distances;
}

}  // namespace isomatch
