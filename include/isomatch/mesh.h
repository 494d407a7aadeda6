// The mesh type that isomatch reads files into and that its compiled stages are instantiated for.
// Library calls accept any CGAL face graph; this is the one the tool, benchmark and tests use.
#ifndef ISOMATCH_MESH_H
#define ISOMATCH_MESH_H

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

namespace isomatch {

/// The CGAL kernel of isomatch's own mesh type (exact predicates, double coordinates).
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
/// A point of Kernel.
using Point_3 = Kernel::Point_3;
/// The mesh read_mesh() returns and the Surface_mesh conveniences (store_*()) take; every
/// algorithm also takes any other CGAL face graph.
using Mesh = CGAL::Surface_mesh<Point_3>;

}  // namespace isomatch

#endif  // ISOMATCH_MESH_H
