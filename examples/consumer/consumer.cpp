// Uses an installed isomatch: describes two generated shapes and compares them.
#include <isomatch/descriptor_database.h>
#include <isomatch/descriptors.h>
#include <isomatch/shape_generators.h>

#include <iostream>

int main() {
  namespace np = isomatch::parameters;
  const isomatch::Mesh sphere = isomatch::make_icosphere(3);
  const isomatch::Mesh torus = isomatch::make_torus(1.0, 0.4, 48, 20);
  const auto parameters = np::number_of_reference_points(50).esig_surface_points(2000);
  const isomatch::Shape_descriptor a = isomatch::describe_shape(sphere, parameters);
  const isomatch::Shape_descriptor b = isomatch::describe_shape(torus, parameters);

  const double self = isomatch::dissimilarity(a, a, isomatch::Matching_method::bipartite);
  const double other = isomatch::dissimilarity(a, b, isomatch::Matching_method::bipartite);
  std::cout << "sphere: " << a.number_of_references() << " reference points, torus: " << b.number_of_references()
            << "\nBGM dissimilarity sphere-sphere " << self << ", sphere-torus " << other << "\n";
  // A shape is at 0 from itself and farther from a shape of another genus.
  return self == 0.0 && other > 0.0 ? 0 : 1;
}
