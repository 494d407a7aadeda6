#!/usr/bin/python3
"""Writes a set of defective meshes built from one clean OFF mesh (default TOSCA's wolf0), the
defects of real-world data that `isomatch` repairs unless --strict, plus two that it must still
refuse. Usage: hostile_meshes.py [MESH.off[.xz]] [OUT_DIR]. Deterministic (seed 7)."""
import lzma, gzip, os, sys
import numpy as np


def read_off(path):
    opener = lzma.open if path.endswith('.xz') else gzip.open if path.endswith('.gz') else open
    with opener(path, 'rt') as f:
        words = [w for line in f for w in line.split('#')[0].split()]
    nv, nf = int(words[1]), int(words[2])
    points = np.array(words[4:4 + 3 * nv], float).reshape(nv, 3)
    faces = np.array(words[4 + 3 * nv:4 + 3 * nv + 4 * nf], int).reshape(nf, 4)[:, 1:]
    return points, faces


def write_off(path, points, faces):
    with open(path, 'w') as f:
        f.write(f'OFF\n{len(points)} {len(faces)} 0\n')
        np.savetxt(f, points, fmt='%.17g')
        np.savetxt(f, np.column_stack([np.full(len(faces), len(faces[0]) if len(faces) else 3), faces]), fmt='%d')


def main():
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '../../shared/data/tosca/wolf0.off.xz')
    out = sys.argv[2] if len(sys.argv) > 2 else 'hostile'
    os.makedirs(out, exist_ok=True)
    P, F = read_off(source)
    rng = np.random.default_rng(7)
    edges = np.linalg.norm(P[F[:, 1]] - P[F[:, 0]], axis=1)
    shift = np.array([P[:, 0].max() - P[:, 0].min(), 0, 0])

    # 1. A fin: a triangle glued on an edge (the edge in three faces).
    a, b = F[0, 0], F[0, 1]
    normal = np.cross(P[F[0, 1]] - P[F[0, 0]], P[F[0, 2]] - P[F[0, 0]])
    tip = (P[a] + P[b]) / 2 + 3 * edges.mean() * normal / np.linalg.norm(normal)
    write_off(f'{out}/fin_edge.off', np.vstack([P, tip]), np.vstack([F, [a, b, len(P)]]))
    # 2. Two copies touching at one vertex (a non-manifold vertex, SCAPE-like), the copy smaller.
    v = int(np.argmax(P[:, 0]))
    Q = (P - P[v]) * 0.5 + P[v]
    Q = 2 * P[v] - Q  # mirrored through the vertex: the copies touch only there
    G = F + len(P)
    G[G == v + len(P)] = v
    write_off(f'{out}/touching_copies.off', np.vstack([P, Q]), np.vstack([F, G[:, ::-1]]))
    # 3. Zero-area triangles (SHREC'07-like): 5 edges split at their midpoint on one side only,
    # the gap closed by a collapsed triangle (a, b, m).
    points, faces = [p for p in P], [list(f) for f in F]
    for f in rng.choice(len(F), size=5, replace=False):
        a, b, c = faces[f]
        points.append((P[a] + P[b]) / 2)
        m = len(points) - 1
        faces[f] = [a, m, c]
        faces += [[m, b, c], [a, b, m]]
    write_off(f'{out}/zero_area_faces.off', np.array(points), np.array(faces))
    # 4. Needles: at 50 faces (a, b, c), corner a doubled 1e-9 away and the face moved to the
    # copy a2, the gap closed by the needles (a, b, a2) and (a, a2, c), as exporters leave at seams.
    points, faces = [p for p in P], [list(f) for f in F]
    for f in rng.choice(len(F), size=50, replace=False):
        a, b, c = faces[f]
        points.append(P[a] + 1e-9)
        a2 = len(points) - 1
        faces[f] = [a2, b, c]
        faces += [[a, b, a2], [a, a2, c]]
    write_off(f'{out}/needles.off', np.array(points), np.array(faces))
    # 5. Duplicated faces, flipped faces and isolated vertices (repaired before this work too).
    faces = F.copy()
    flip = rng.choice(len(F), size=len(F) // 10, replace=False)
    faces[flip] = faces[flip][:, ::-1]
    write_off(f'{out}/flipped_duplicated_isolated.off', np.vstack([P, P[:10] + 1000]), np.vstack([faces, F[:20]]))
    # Still refused: a Moebius strip (non-orientable) and a file of collinear faces (no area).
    n = 16
    u = 2 * np.pi * np.arange(n) / n
    strip = []
    for i in range(n):
        for t in (-0.3, 0.3):
            strip.append([(1 + t * np.cos(u[i] / 2)) * np.cos(u[i]), (1 + t * np.cos(u[i] / 2)) * np.sin(u[i]), t * np.sin(u[i] / 2)])
    sf = []
    for i in range(n):
        a, b = 2 * i, 2 * i + 1
        c, d = (2 * (i + 1), 2 * (i + 1) + 1) if i + 1 < n else (1, 0)
        sf += [[a, c, b], [b, c, d]]
    write_off(f'{out}/refused_moebius.off', np.array(strip), np.array(sf))
    write_off(f'{out}/refused_no_area.off', np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], float),
              np.array([[0, 1, 2], [1, 2, 3]]))


if __name__ == '__main__':
    main()
