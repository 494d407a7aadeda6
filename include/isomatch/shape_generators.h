// Meshes the project makes itself: analytic shapes for the tests (sphere, torus, flat
// rectangle, exact isometric strip/cylinder pair, slit ring, monkey saddle) and the synthetic
// articulated shapes that form the benchmark's embedded default database.
//
// Every mesh is a triangle mesh without duplicated vertices or degenerate faces, manifold,
// consistently oriented (closed shapes with outward normals) and connected. Every random choice
// takes a seed; the same arguments always give the same mesh, to the bit (with one build).
#ifndef ISOMATCH_SHAPE_GENERATORS_H
#define ISOMATCH_SHAPE_GENERATORS_H

#include <isomatch/mesh.h>

#include <cstdint>
#include <string>
#include <vector>

namespace isomatch {

/// Unit sphere (radius 1, centred at the origin): an icosahedron refined `subdivisions` times by
/// 4:1 midpoint subdivision, every new vertex projected onto the sphere.
///
/// @param subdivisions number of 4:1 refinements, in [0, 8]
/// @return a closed genus-0 mesh with 10*4^s + 2 vertices and 20*4^s faces (s = 4 gives
///         2,562 vertices), outward oriented, every vertex at distance 1 from the origin up to
///         rounding
/// @throws Parameter_error if `subdivisions` is out of range
Mesh make_icosphere(int subdivisions);

/// Torus of revolution around the z axis, the vertex (i, j) at
/// ((R + r cos v) cos u, (R + r cos v) sin u, r sin v) with u = 2 pi i / major_segments,
/// v = 2 pi j / minor_segments.
///
/// @param major_radius R, distance of the tube centre from the z axis
/// @param minor_radius r, tube radius, 0 < r < R
/// @param major_segments vertices around the z axis, at least 3
/// @param minor_segments vertices around the tube, at least 3
/// @return a closed genus-1 mesh (V - E + F = 0) with major_segments * minor_segments vertices
///         and twice as many faces, outward oriented
/// @throws Parameter_error on radii or segment counts out of range
Mesh make_torus(double major_radius, double minor_radius, int major_segments, int minor_segments);

/// Flat rectangle [0,a] x [0,b] in the plane z = 0: a grid of nx x ny quads, (nx+1)(ny+1)
/// vertices, vertex (i, j) = (a i/nx, b j/ny, 0) having index j (nx+1) + i. Each quad is split
/// along the diagonal through its corner (i, j) when i + j is even and along the other one
/// otherwise, so the vertices with i + j even have 8 neighbours and the others 4 (inside).
///
/// @param a, b side lengths, positive
/// @param nx, ny quads along x and y, at least 1
/// @return a mesh with one boundary loop, normals towards +z
/// @throws Parameter_error on non-positive sizes or counts
Mesh make_rectangle(double a, double b, int nx, int ny);

/// The flat half of an isometric pair: the rectangle [0,length] x [0,width] exactly as
/// make_rectangle(length, width, nx, ny) makes it.
/// @throws Parameter_error as make_rectangle
Mesh make_flat_strip(double length, double width, int nx, int ny);

/// The rolled half of an isometric pair: make_flat_strip(length, width, nx, ny) with every vertex
/// mapped by the isometry (x, y) -> (R sin(x/R), y, R (1 - cos(x/R))) onto the cylinder of radius
/// R = `radius` whose axis is the line x = 0, z = R. Vertex and face indices are those of the flat
/// strip, so intrinsic quantities can be compared vertex by vertex: they agree exactly on the
/// smooth surfaces, and an edge of the rolled mesh is a chord of the arc whose length is the flat
/// edge's.
///
/// @param length, width, nx, ny the flat strip (make_flat_strip())
/// @param radius cylinder radius, with length < 2 pi radius so that the rolled strip does not
///        close up or overlap itself
/// @throws Parameter_error as make_rectangle, or if the strip does not fit around the cylinder
Mesh make_rolled_strip(double length, double width, int nx, int ny, double radius);

/// Flat annulus in the plane z = 0 (inner radius r0, outer radius r1, centred at the origin),
/// cut open along the positive x axis. Ring i (i = 0..radial_segments) has radius
/// r = r0 + (r1 - r0) i / radial_segments and angular_segments + 1 vertices whose angles are
/// evenly spread from a(r) to 2 pi - a(r), with sin a(r) = gap / (2 r): the first and last vertex
/// of each ring, the two lips of the cut, lie at (sqrt(r^2 - gap^2/4), +-gap/2, 0), exactly `gap`
/// apart in space but about 2 pi r apart on the surface. Vertex (i, j) has index
/// i (angular_segments + 1) + j.
///
/// @param inner_radius r0 > 0
/// @param outer_radius r1 > r0
/// @param radial_segments quads along the radius, at least 1
/// @param angular_segments quads around the ring, at least 3
/// @param gap distance between the lips, 0 < gap < half the shortest mesh edge
/// @return a connected genus-0 mesh with one boundary loop, normals towards +z
/// @throws Parameter_error on sizes or counts out of range
Mesh make_slit_ring(double inner_radius, double outer_radius, int radial_segments, int angular_segments,
                    double gap);

/// Graph of z = x^3 - 3 x y^2 over [-1,1]^2 on an n x n vertex grid triangulated as
/// make_rectangle does, x_i = (2i - (n-1)) / (n-1): the origin is the vertex (n-1)/2 (n+1)
/// exactly, it has 8 neighbours, and it is a saddle of multiplicity 2 of the height z (its
/// neighbours off the y axis alternate above and below it three times; the two on the y axis
/// have height exactly 0, as every vertex on the y axis).
///
/// @param n vertices per side, odd and at least 3
/// @return a mesh with one boundary loop, normals towards +z
/// @throws Parameter_error if n is even or too small
Mesh make_monkey_saddle(int n);

/// One shape of the synthetic articulated database.
struct Synthetic_shape {
  std::string name;        ///< class name and pose index, e.g. "human_3"
  std::string class_name;  ///< one of synthetic_class_names(), e.g. "human"
  int pose = 0;            ///< pose index, 0 being the rest pose
  Mesh mesh;               ///< the surface
  /// Ground-truth correspondences between the poses of a class: the tips of the class's limbs
  /// (the leaves of its skeleton: head, hands, feet, fingertips, tentacle tips, ...), in the
  /// same order in every pose, each the point of the smooth surface at the far end of its limb
  /// (within one edge of a mesh vertex, usually a vertex itself). Noise does not move them.
  std::vector<Point_3> landmarks;
};

/// Options of make_synthetic_database.
struct Synthetic_database_options {
  int poses_per_class = 6;     ///< poses of each class (pose 0 is the rest pose), in [1, 1000]
  double noise = 0.0;          ///< displacement of every vertex along its normal, uniform in
                               ///< [-noise, noise] times the mean edge length; in [0, 0.5]
  int target_vertices = 4000;  ///< approximate vertex count of each mesh, in [500, 100000]
  std::uint64_t seed = 20091;  ///< seed of the poses and of the noise
};

/// Names of the classes of the synthetic database, in the order make_synthetic_database returns
/// them: "human", "ape", "dog", "horse", "hand", "octopus", "bird".
std::vector<std::string> synthetic_class_names();

/// The synthetic articulated database: for each class of synthetic_class_names(), in that order,
/// `poses_per_class` shapes, pose 0 the rest pose and the others with joint angles drawn from
/// the seed (pose p of a class does not depend on the number of poses or on the other classes).
///
/// The classes: a human and an ape (the same biped skeleton with other proportions: long thick
/// arms, short legs, heavy trunk), a dog and a horse (one quadruped skeleton, the horse with long
/// thin legs and neck), a hand (palm, wrist, five fingers), an octopus (mantle and eight
/// tentacles) and a bird (trunk, neck, head and beak, two-part flat wings, legs, flat tail). The
/// pairs sharing a skeleton make retrieval a fair test: they differ only in lengths and
/// thicknesses, which intrinsic descriptors see.
///
/// A shape is a skeleton of round cones and round slabs (a rectangle thickened by a radius) whose
/// surface is the zero set of a smooth union of their signed distances, each bone blended with its
/// parent only. A pose rotates bones about their joint centres, where adjacent bones overlap, so
/// that lengths along the surface change only near the joints: poses are nearly isometric (in
/// the default database, geodesic distances between landmarks change by 1-4% on average and at
/// most about 11%, the area by less than 1%). Poses in which two limbs would come closer than a
/// clearance of the class are redrawn, so every pose keeps genus 0. Each pose is meshed on its own
/// by CGAL's Delaunay surface mesher (facet angles of at least 30 degrees, manifold output), so
/// the triangulations differ between poses; the size bound of a class is calibrated on its rest
/// pose and shared by its other poses. Meshing takes about 0.4 s per shape of 4,000 vertices on
/// one core, growing somewhat faster than linearly with the size.
///
/// @param options number of poses, noise, mesh size and seed; see Synthetic_database_options
/// @return shapes named "<class>_<pose>", each a closed, manifold, outward-oriented genus-0 mesh
///         of one component with about options.target_vertices vertices (within 25% from 1,000
///         up; smaller targets come out up to 30% larger, as thin limbs need a minimal
///         sampling to stay closed spheres), the same bits for the same options (with one build
///         and C library)
/// @throws Parameter_error on options out of range
std::vector<Synthetic_shape> make_synthetic_database(const Synthetic_database_options& options = {});

}  // namespace isomatch

#endif  // ISOMATCH_SHAPE_GENERATORS_H
