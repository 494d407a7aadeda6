// isomatch named parameters, chainable with each other and with CGAL's own
// (vertex_point_map, geom_traits, vertex_index_map, ...):
//
//   isomatch::parameters::number_of_eigenfunctions(5).histogram_bins(20).vertex_point_map(vpm)
//
// Functions read them with CGAL::parameters::choose_parameter / get_parameter and the tags in
// isomatch::internal_np. Chaining works in any order as long as the chain starts with one of
// ours (CGAL's own list is closed: CGAL::parameters::geom_traits(gt).histogram_bins(20) cannot compile).
#ifndef ISOMATCH_PARAMETERS_H
#define ISOMATCH_PARAMETERS_H

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

namespace isomatch {
namespace internal_np {
#define ISOMATCH_add_named_parameter(X, Y, Z) enum X { Y };
#include <isomatch/internal/parameters_interface.h>
#undef ISOMATCH_add_named_parameter
// The seed is CGAL's parameter (see internal/parameters_interface.h); its tag under our name too, so
// that every descriptor parameter is read as internal_np::<name>.
using CGAL::internal_np::random_seed;
using CGAL::internal_np::random_seed_t;
}  // namespace internal_np

/// A CGAL named-parameter pack whose chain methods return isomatch's type, so that
/// isomatch's parameters can follow CGAL's in one chain. The CGAL base type must keep the name
/// `base` (CGAL's lookup walks `NP::base`), hence `cgal_parameters` here.
template <typename T, typename Tag, typename Base = CGAL::internal_np::No_property>
struct Named_function_parameters : CGAL::Named_function_parameters<T, Tag, Base> {
  using cgal_parameters = CGAL::Named_function_parameters<T, Tag, Base>;  ///< the CGAL pack it is
  using self = Named_function_parameters<T, Tag, Base>;                    ///< this type

  /// An empty pack.
  Named_function_parameters() = default;
  /// A pack of one value.
  explicit Named_function_parameters(const T& v) : cgal_parameters(v) {}
  /// The value `v` in front of the pack `b`.
  Named_function_parameters(const T& v, const Base& b) : cgal_parameters(v, b) {}

// One chain method per CGAL parameter. Doxygen (which defines ISOMATCH_DOXYGEN) skips CGAL's
// list: each function's comment documents the parameters it reads.
#ifndef ISOMATCH_DOXYGEN
#define CGAL_add_named_parameter(X, Y, Z)                                   \
  template <typename K>                                                     \
  Named_function_parameters<K, CGAL::internal_np::X, self> Z(const K& k) const { \
    return Named_function_parameters<K, CGAL::internal_np::X, self>(k, *this);  \
  }
#include <CGAL/STL_Extension/internal/parameters_interface.h>
#undef CGAL_add_named_parameter
#endif

#define ISOMATCH_add_named_parameter(X, Y, Z)                                \
  template <typename K>                                                      \
  Named_function_parameters<K, internal_np::X, self> Z(const K& k) const {   \
    return Named_function_parameters<K, internal_np::X, self>(k, *this);     \
  }
#include <isomatch/internal/parameters_interface.h>
#undef ISOMATCH_add_named_parameter
};

namespace parameters {

/// The type of an empty pack: every parameter takes its default.
using Default_named_parameters = CGAL::parameters::Default_named_parameters;
/// An empty pack, the default argument of every function with named parameters.
inline Default_named_parameters default_values() { return Default_named_parameters(); }

using CGAL::parameters::choose_parameter;
using CGAL::parameters::get_parameter;
using CGAL::parameters::is_default_parameter;

#define ISOMATCH_add_named_parameter(X, Y, Z)                          \
  template <typename K>                                                \
  Named_function_parameters<K, internal_np::X> Z(const K& k) {         \
    return Named_function_parameters<K, internal_np::X>(k);            \
  }
#include <isomatch/internal/parameters_interface.h>
#undef ISOMATCH_add_named_parameter

// CGAL's own parameters, started from isomatch's namespace so that ours can follow them.
#ifndef ISOMATCH_DOXYGEN
#define CGAL_add_named_parameter(X, Y, Z)                              \
  template <typename K>                                                \
  Named_function_parameters<K, CGAL::internal_np::X> Z(const K& k) {   \
    return Named_function_parameters<K, CGAL::internal_np::X>(k);      \
  }
#include <CGAL/STL_Extension/internal/parameters_interface.h>
#undef CGAL_add_named_parameter
#endif

}  // namespace parameters
}  // namespace isomatch

namespace CGAL {
// As CGAL does for its own pack (Polygon_mesh_processing/measure.h): a parameter pack is never a
// mesh, so overloads that take the pack first must not try to read geometric traits from it.
template <typename T, typename Tag, typename Base, typename NP>
class GetGeomTraits<isomatch::Named_function_parameters<T, Tag, Base>, NP> {
 public:
  struct type {};
};
}  // namespace CGAL

#endif  // ISOMATCH_PARAMETERS_H
