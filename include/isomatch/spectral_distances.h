// Spectral distances between points of a surface, from the Laplace-Beltrami eigenpairs the
// pipeline already computes: the diffusion distance (Coifman & Lafon 2006; used for shape
// retrieval by Bronstein & Bronstein, "Shape recognition with spectral distances", TPAMI 2011)
// and the biharmonic distance (Lipman, Rustamov & Funkhouser, TOG 2010). They replace the
// geodesic distances of the PSSDs when the descriptor parameter `distance` asks for them:
// geodesic distances change with local stretch and with short cuts between touching parts,
// which vary between poses of one shape; these distances average over the whole surface.
//
// Both are Euclidean distances in a weighted spectral embedding x -> (w_k phi_k(x))_k:
//   diffusion:  w_k = exp(-t lambda_k), t = diffusion_time / lambda_2 (scale-free: lambda scales
//               as 1/area, so t lambda_k depends only on the shape's proportions);
//   biharmonic: w_k = 1 / lambda_k.
// The sum runs over the eigenpairs of non-zero eigenvalue among the first distance_eigenfunctions
// (one zero eigenvalue per connected component, whose eigenfunctions are constant on each and
// carry no distance within one). The truncation is measured in doc/results.md.
#ifndef ISOMATCH_SPECTRAL_DISTANCES_H
#define ISOMATCH_SPECTRAL_DISTANCES_H

#include <isomatch/descriptor_parameters.h>
#include <isomatch/esig_geodesics.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/spectrum.h>

#include <Eigen/Core>

#include <vector>

namespace isomatch {

/// The settings of the spectral distances: the Descriptor_parameters of the same names.
struct Spectral_distance_options {
  Descriptor_distance distance = Descriptor_distance::diffusion;  ///< diffusion or biharmonic
  double diffusion_time = descriptor_defaults::diffusion_time;    ///< t in units of 1 / lambda_2
  int distance_eigenfunctions = descriptor_defaults::distance_eigenfunctions;  ///< including the constant one
};

namespace internal {

/// The weighted spectral embedding of eSIG nodes: row i holds w_k phi_k(node i) for the eigenpairs
/// of non-zero eigenvalue among the first distance_eigenfunctions of `spectrum` (fewer if it has
/// fewer), phi_k interpolated linearly in the face of the node (its barycentric coordinates), so
/// that the Euclidean distance between two rows is the spectral distance of the two points.
/// @param mesh the mesh of the spectrum and of the graph
/// @param spectrum its eigenpairs
/// @param graph its eSIG
/// @param nodes the nodes to embed (rows in this order)
/// @param options the distance, its time and eigenpairs
/// @throws Parameter_error if options.distance is geodesic, Invalid_mesh_error if no eigenvalue
///         of the spectrum is non-zero (too few eigenpairs for the number of components)
Eigen::MatrixXd spectral_embedding(const Triangle_arrays& mesh, const Spectrum& spectrum, const Esig_graph& graph,
                                   const std::vector<node_index>& nodes, const Spectral_distance_options& options);

}  // namespace internal

/// All pairwise Euclidean distances between the rows of an embedding (symmetric, zero diagonal).
Eigen::MatrixXd pairwise_distances(const Eigen::MatrixXd& embedding);

}  // namespace isomatch

#endif  // ISOMATCH_SPECTRAL_DISTANCES_H
