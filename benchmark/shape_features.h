// What one shape contributes to the benchmark: our descriptor and the baselines' descriptors,
// extracted once per shape (in parallel) and cached on disk between runs.
#ifndef ISOMATCH_BENCHMARK_SHAPE_FEATURES_H
#define ISOMATCH_BENCHMARK_SHAPE_FEATURES_H

#include <isomatch/descriptors.h>
#include <isomatch/mesh.h>

#include <Eigen/Core>

#include <map>
#include <set>
#include <string>

namespace isomatch_benchmark {

/// Sample points of the geodesic baselines: Osada02 G2 and Hamza03 use all of them (the paper's
/// 1024), RuSa08 the first 100 or 256 (every sampling is greedy or a random prefix).
constexpr std::size_t baseline_samples = 1024;

/// Eigenpairs of the kernel signatures (Sun09 HKS, Aubry11 WKS): the constant one and 99 others,
/// the order of magnitude both papers and the retrieval contests that compared them used
/// (a hundred to a few hundred); fixed before any run.
constexpr int kernel_signature_eigenpairs = 100;

/// Farthest-point samples of Memoli05, the first of the baselines' FPS sampling (the RuSa08 100
/// size): a Gromov-Wasserstein step costs O(n^3), so n stays at the paper's descriptor size.
constexpr Eigen::Index memoli05_samples = 100;

/// The method families a run can ask for.
const std::set<std::string>& method_families();

/// The families of our method over a spectral distance and the distance each uses: ours with the
/// parameter `distance` set to it, every other parameter at its default.
const std::map<std::string, isomatch::Descriptor_distance>& spectral_families();

struct Shape_features {
  isomatch::Shape_descriptor descriptor;              ///< ours, the paper's (OurBGM, OurFV, Combined): geodesic
  /// Ours over a spectral distance, by family (spectral_families(): Diffusion, Biharmonic)
  std::map<std::string, isomatch::Shape_descriptor> spectral_descriptors;
  Eigen::VectorXd shape_dna;                          ///< Reuter06
  std::map<std::string, isomatch::Descriptor_matrix> histogram_sets;  ///< by row name (RuSa08)
  std::map<std::string, Eigen::VectorXd> distributions;               ///< by row name (Osada02, Hamza03)
  std::map<std::string, Eigen::MatrixXd> kernel_signatures;           ///< by row name (Sun09 HKS, Aubry11 WKS)
  /// Memoli05: geodesic distances among the first memoli05_samples FPS samples, over their largest
  Eigen::MatrixXd sample_distances;
  /// Seconds of our extraction (reading the mesh included) and of the baselines' extra work;
  /// 0 when the features came from the cache.
  double extraction_seconds = 0, baseline_seconds = 0;
};

/// Extracts the features `families` need from a mesh. With a non-empty `cache_stem`, features are
/// read from `cache_stem`.isod / `cache_stem`.features when present, made with the same
/// parameters and complete, and written there (atomically) otherwise; an unreadable cache file is
/// recomputed, never trusted.
Shape_features shape_features(const std::string& name, const std::string& mesh_path, const isomatch::Mesh* mesh,
                              const std::set<std::string>& families, const std::string& cache_stem);

}  // namespace isomatch_benchmark

#endif  // ISOMATCH_BENCHMARK_SHAPE_FEATURES_H
