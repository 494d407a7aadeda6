#!/usr/bin/python3
"""The peer of isomatch's reading of point clouds: the point-cloud Laplacian of Sharp and Crane,
"A Laplacian for Nonmanifold Triangle Meshes" (SGP 2020, its section on point clouds), against
the shipped advancing-front reconstruction followed by the mesh pipeline, on the same clouds.

  point_cloud_laplacian_peer.py ISOMATCH MESH... [--points 20000] [--jitter 0 0.1] [--seed 1]
                                [--work DIR] [--csv FILE]
  point_cloud_laplacian_peer.py --self-check

For each mesh and jitter, the cloud of point_cloud_accuracy.py (same sampling, seed and jitter);
its eigenvalues 2..11 with the Sharp-Crane Laplacian and with `isomatch spectrum CLOUD`, each as
the relative error |l_i(cloud) - l_i(mesh)| / l_i(mesh) against `isomatch spectrum MESH` (median
and largest over 2..11), then per jitter and method the median, 90th percentile and worst of these
over the clouds and how many exceed 0.1. The clouds are written to DIR as NAME_jJITTER.xyz (for
point_cloud_retrieval.py).

The Laplacian, as in the paper and its code (`robust_laplacian.point_cloud_laplacian`):
- for each point its 30 nearest neighbours (itself included), projected onto the plane of their
  two principal directions (PCA), and a 2-D Delaunay triangulation of them; the triangles that
  contain the point are kept, with the points' 3-D positions;
- all these local triangles together are one triangle soup in which a triangle appears up to
  three times (once per corner whose neighbourhood made it); its cotangent stiffness and lumped
  (one third of each triangle's area per corner) mass, both divided by 3;
- intrinsic mollification: every edge length is increased by the smallest delta >= 0 for which
  every triangle satisfies the triangle inequality with margin eps = 1e-5 x the mean edge length
  (the code's default factor), so that no cotangent of a near-degenerate triangle is unbounded.
Left out: the paper's tufted cover and intrinsic Delaunay flips on it (they remove the negative
cotangent weights that remain; a 3-D triangle of a tangent-plane Delaunay triangulation is close
to Delaunay but not exactly). The count of negative edge weights is printed per cloud.

Eigenvalues: scipy's eigsh in shift-invert mode, shift -0.01 / area (isomatch's unit-area shift).
The self-check (also python/tests/test_point_cloud_laplacian_peer.py) is the analytic case: a cloud
of the unit sphere, whose eigenvalues are l(l+1): 0, 2 (x3), 6 (x5), 12 (x7)."""
import argparse
import os
import sys
import tempfile

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.linalg import eigsh
from scipy.spatial import Delaunay, QhullError, cKDTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import point_cloud_accuracy  # noqa: E402  (the shared sampling, OFF reader and isomatch spectrum)

#: Neighbours of each local triangulation, the point itself included (the paper's code: 30).
NEIGHBOURS = 30
#: Mollification margin as a ratio of the mean edge length (the paper's code: 1e-5).
MOLLIFY_FACTOR = 1e-5
#: isomatch's shift on the unit-area surface (src/spectrum.cpp).
UNIT_AREA_SHIFT = -1e-2


def local_triangles(points, neighbours=NEIGHBOURS):
    """The soup: for each point, the triangles containing it of the 2-D Delaunay triangulation of
    its neighbourhood in its PCA tangent plane, as rows of point indices. Also returns how many
    neighbourhoods Qhull could not triangulate (all neighbours on one line)."""
    _, knn = cKDTree(points).query(points, k=neighbours)
    # The point itself first (a duplicate point may come first in the query's order).
    for i in np.flatnonzero(knn[:, 0] != np.arange(len(points))):
        row = knn[i][knn[i] != i]
        knn[i] = np.concatenate([[i], row[:neighbours - 1]])
    neighbourhood = points[knn]
    centred = neighbourhood - neighbourhood.mean(axis=1, keepdims=True)
    _, axes = np.linalg.eigh(np.einsum('nki,nkj->nij', centred, centred))  # ascending: normal first
    tangent = np.einsum('nki,nij->nkj', neighbourhood - points[:, None, :], axes[:, :, 1:])
    # Delaunay triangulations are invariant under similarity: each neighbourhood in its unit disk.
    tangent /= np.maximum(np.linalg.norm(tangent, axis=2).max(axis=1), np.finfo(float).tiny)[:, None, None]
    soup, failed = [], 0
    for first in range(0, len(points), BATCH):
        try:
            local, again = batched_centre_triangles(tangent[first:first + BATCH])
            soup.append(knn[(first + local[:, 0])[:, None], local[:, 1:]])
        except QhullError:  # only when all of the batch is on one line: each alone below
            again = np.arange(min(BATCH, len(points) - first))
        for i in first + again:
            try:
                simplices = Delaunay(tangent[i]).simplices
            except QhullError:
                failed += 1
                continue
            soup.append(knn[i][simplices[(simplices == 0).any(axis=1)]])
    return np.concatenate(soup), failed


#: Neighbourhoods triangulated by one Qhull call, and the distance between their centres there.
BATCH, SPACING = 100, 16.0


def batched_centre_triangles(tangent):
    """The triangles containing the centre (index 0) of the Delaunay triangulations of several
    neighbourhoods (b x k x 2, each in its unit disk) from ONE triangulation of all of them placed
    on a grid SPACING apart (Qhull's cost per call far exceeds its cost per point at k = 30).
    Exact: a triangle of the joint triangulation with its corners in one neighbourhood has an empty
    circumcircle, so it is one of that neighbourhood's own; when all triangles around a centre are
    of this kind they are its complete fan. The neighbourhoods whose centre has a triangle reaching
    another neighbourhood (circumcircle wider than the gap; a centre on its neighbourhood's hull)
    are returned to be triangulated alone. Returns (rows of [neighbourhood, a, b, c] in local
    indices, neighbourhoods to redo)."""
    count, k = tangent.shape[:2]
    side = int(np.ceil(np.sqrt(count)))
    grid = SPACING * np.stack([np.arange(count) % side, np.arange(count) // side], axis=1)
    simplices = Delaunay((tangent + grid[:, None, :]).reshape(-1, 2)).simplices
    at_centre = (simplices % k == 0).any(axis=1)
    simplices = simplices[at_centre]
    owner = simplices // k
    within = (owner == owner[:, :1]).all(axis=1)
    centres_reaching_out = simplices[~within][simplices[~within] % k == 0] // k
    again = np.unique(centres_reaching_out)
    keep = within & ~np.isin(owner[:, 0], again)
    return np.column_stack([owner[keep, 0], simplices[keep] % k]), again


def mollified_lengths(points, triangles, mollify_factor=MOLLIFY_FACTOR):
    """Edge lengths (m x 3, column j opposite corner j) increased by the paper's delta."""
    corner = points[triangles]
    lengths = np.linalg.norm(corner[:, [1, 2, 0]] - corner[:, [2, 0, 1]], axis=2)
    eps = mollify_factor * lengths.mean()
    slack = lengths.sum(axis=1, keepdims=True) - 2 * lengths  # l_j + l_k - l_i for each i
    delta = max(0.0, float((eps - slack).max()))
    return lengths + delta, delta


def cotangent_matrices(triangles, lengths, count):
    """Cotangent stiffness and lumped mass of a triangle soup given by its edge lengths, both
    divided by 3 (each local triangle stands for up to three copies of itself)."""
    a, b, c = lengths.T
    area = 0.25 * np.sqrt(np.maximum((a + b + c) * (-a + b + c) * (a - b + c) * (a + b - c), 0.0))
    squared = lengths ** 2
    cotangent = (squared.sum(axis=1, keepdims=True) - 2 * squared) / (4 * area[:, None])
    rows, columns, weights = [], [], []
    for j in range(3):  # the edge opposite corner j joins corners j+1 and j+2
        p, q = triangles[:, (j + 1) % 3], triangles[:, (j + 2) % 3]
        half = 0.5 * cotangent[:, j]
        rows += [p, q, p, q]
        columns += [q, p, p, q]
        weights += [-half, -half, half, half]
    stiffness = coo_matrix((np.concatenate(weights) / 3, (np.concatenate(rows), np.concatenate(columns))),
                           shape=(count, count)).tocsr()
    mass = np.bincount(triangles.ravel(), weights=np.repeat(area / 3, 3), minlength=count) / 3
    return stiffness, mass


def point_cloud_laplacian(points, neighbours=NEIGHBOURS, mollify_factor=MOLLIFY_FACTOR):
    """Stiffness (csr) and lumped mass (vector) of the cloud, and diagnostics."""
    triangles, failed = local_triangles(points, neighbours)
    lengths, delta = mollified_lengths(points, triangles, mollify_factor)
    stiffness, mass = cotangent_matrices(triangles, lengths, len(points))
    off_diagonal = stiffness.copy()
    off_diagonal.setdiag(0)
    off_diagonal.eliminate_zeros()
    info = {'triangles': len(triangles), 'untriangulated_neighbourhoods': failed, 'mollification': delta,
            'negative_weights': int((off_diagonal.data > 0).sum() // 2),
            'edges': int(off_diagonal.nnz // 2), 'points_without_mass': int((mass == 0).sum())}
    return stiffness, mass, info


def smallest_eigenvalues(stiffness, mass, k):
    """The k smallest eigenvalues of stiffness f = lambda mass f (points without mass left out)."""
    kept = mass > 0
    stiffness, mass = stiffness[kept][:, kept], mass[kept]
    shift = UNIT_AREA_SHIFT / mass.sum()
    values = eigsh(stiffness, k=k, M=coo_matrix((mass, (np.arange(len(mass)),) * 2)).tocsc(),
                   sigma=shift, which='LM', return_eigenvectors=False)
    return np.sort(values)


def sphere_cloud(count, seed):
    """`count` uniform points on the unit sphere."""
    points = np.random.default_rng(seed).normal(size=(count, 3))
    return points / np.linalg.norm(points, axis=1, keepdims=True)


#: The unit sphere's eigenvalues l(l+1), l = 0..3 with multiplicity 2l+1.
SPHERE_EIGENVALUES = np.repeat([0.0, 2.0, 6.0, 12.0], [1, 3, 5, 7])


def sphere_check(count=5000, seed=7):
    """Relative error of eigenvalues 2..16 of a sphere cloud against l(l+1)."""
    stiffness, mass, info = point_cloud_laplacian(sphere_cloud(count, seed))
    values = smallest_eigenvalues(stiffness, mass, len(SPHERE_EIGENVALUES))
    return np.abs(values[1:] - SPHERE_EIGENVALUES[1:]) / SPHERE_EIGENVALUES[1:], values, info


def summary(error):
    return f'{np.median(error):.4f} / {error.max():.4f}'


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('isomatch', nargs='?')
    parser.add_argument('meshes', nargs='*')
    parser.add_argument('--points', type=int, default=20000)
    parser.add_argument('--jitter', type=float, nargs='+', default=[0.0, 0.1])
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--work', default=None, help='folder of the clouds (default: a temporary one)')
    parser.add_argument('--csv', default=None, help='also write the per-cloud errors to this CSV file')
    parser.add_argument('--self-check', action='store_true', help='only the sphere check')
    args = parser.parse_args()
    error, values, info = sphere_check()
    print(f'sphere check (5000 points): eigenvalues 2..16 {np.round(values[1:], 3).tolist()}, relative error '
          f'median / largest {summary(error)}; {info}', flush=True)
    if args.self_check:
        return
    if not args.isomatch or not args.meshes:
        parser.error('ISOMATCH and at least one MESH are needed (or --self-check)')
    work = args.work or tempfile.mkdtemp(prefix='isomatch_clouds_')
    os.makedirs(work, exist_ok=True)
    csv = open(args.csv, 'w') if args.csv else None
    if csv:
        csv.write('mesh,jitter,reconstruction_median,reconstruction_max,sharp_crane_median,sharp_crane_max,'
                  'negative_weights,edges\n')
    errors = []  # (jitter, reconstruction's errors, Sharp-Crane's errors) per cloud
    for mesh in args.meshes:
        name = os.path.basename(mesh).split('.')[0]
        points, faces = point_cloud_accuracy.read_off(mesh)
        reference = point_cloud_accuracy.eigenvalues(args.isomatch, mesh)[1:]
        for jitter in args.jitter:
            cloud = point_cloud_accuracy.mesh_cloud(points, faces, name, args.points, jitter, args.seed)
            path = os.path.join(work, f'{name}_j{jitter:g}.xyz')
            np.savetxt(path, cloud, fmt='%.9g')
            try:
                shipped = np.abs(point_cloud_accuracy.eigenvalues(args.isomatch, path)[1:] - reference) / reference
            except RuntimeError as e:
                print(f'{name} jitter {jitter:g}: reconstruction FAILED {e}', flush=True)
                shipped = np.full(len(reference), np.nan)
            stiffness, mass, info = point_cloud_laplacian(cloud)
            peer = np.abs(smallest_eigenvalues(stiffness, mass, len(reference) + 1)[1:] - reference) / reference
            print(f'{name} jitter {jitter:g}: relative error of eigenvalues 2..11, median / largest: '
                  f'reconstruction {summary(shipped)}, Sharp-Crane {summary(peer)} '
                  f'({info["negative_weights"]} of {info["edges"]} edge weights negative, '
                  f'{info["untriangulated_neighbourhoods"]} neighbourhoods not triangulated)', flush=True)
            if csv:
                csv.write(f'{name},{jitter:g},{np.median(shipped):.6g},{shipped.max():.6g},{np.median(peer):.6g},'
                          f'{peer.max():.6g},{info["negative_weights"]},{info["edges"]}\n')
                csv.flush()
            errors.append((jitter, shipped, peer))
    for jitter in args.jitter:
        for method, column in (('reconstruction', 1), ('Sharp-Crane', 2)):
            per_cloud = np.array([row[column] for row in errors if row[0] == jitter])
            for statistic, values in (('median', np.median(per_cloud, axis=1)), ('largest', per_cloud.max(axis=1))):
                failed = np.isnan(values)
                values = values[~failed]
                print(f'jitter {jitter:g}, {method}, per-cloud {statistic} error over {len(values)} clouds'
                      f'{f" ({failed.sum()} failed)" if failed.any() else ""}: median {np.median(values):.4f}, '
                      f'90th percentile {np.percentile(values, 90):.4f}, worst {values.max():.4f}, '
                      f'above 0.1: {(values > 0.1).sum()}')
    print('clouds in', work)


if __name__ == '__main__':
    main()
