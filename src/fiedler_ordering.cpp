// The two halves of the Fiedler ordering (internal/fiedler_ordering.h): the proximity-graph
// Laplacian of the reference points, and the FV feature from a given Fiedler vector.
#include <isomatch/internal/fiedler_ordering.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace isomatch {

namespace internal {

Eigen::MatrixXd proximity_laplacian(const Eigen::MatrixXd& g) {
  const Eigen::Index r = g.rows();
  Eigen::MatrixXd laplacian = Eigen::MatrixXd::Zero(r, r);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = i + 1; j < r; ++j) {
      const double w = std::exp(-0.5 * (g(i, j) + g(j, i)));
      laplacian(i, j) = laplacian(j, i) = -w;
      laplacian(i, i) += w;
      laplacian(j, j) += w;
    }
  return laplacian;
}

Fiedler_feature fiedler_feature_from_vector(const Descriptor_matrix& pssd,
                                            const Eigen::VectorXd& fiedler_vector,
                                            double algebraic_connectivity, double fiedler_gap) {
  const std::size_t r = static_cast<std::size_t>(pssd.rows());
  const std::size_t d = static_cast<std::size_t>(pssd.cols());
  Fiedler_feature result;
  result.order.resize(r);
  std::iota(result.order.begin(), result.order.end(), std::size_t(0));
  if (r > 1)
    std::sort(result.order.begin(), result.order.end(), [&](std::size_t i, std::size_t j) {
      const double fi = fiedler_vector(static_cast<Eigen::Index>(i));
      const double fj = fiedler_vector(static_cast<Eigen::Index>(j));
      return fi > fj || (fi == fj && i < j);
    });
  result.feature.resize(static_cast<Eigen::Index>(r * d));
  for (std::size_t p = 0; p < r; ++p)
    result.feature.segment(static_cast<Eigen::Index>(p * d), static_cast<Eigen::Index>(d)) =
        pssd.row(static_cast<Eigen::Index>(result.order[p])).transpose();
  result.block_size = d;
  result.fiedler_vector = fiedler_vector;
  result.algebraic_connectivity = algebraic_connectivity;
  result.fiedler_gap = fiedler_gap;
  return result;
}

}  // namespace internal

}  // namespace isomatch
