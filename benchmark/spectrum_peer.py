#!/usr/bin/python3
"""Extraction speed against the scipy peer, timed in the same run.

For each mesh: the peer is scipy's shift-invert `eigsh` on the same linear-FEM cotangent stiffness
and consistent mass matrix as isomatch (what LaPy's Solver.eigs does: splu of S - sigma B, then
eigsh with that inverse), on the mesh scaled to unit area with isomatch's shift sigma = -0.01.
The peer's time is the solve alone (factorization + eigsh), not reading or assembly; it is timed
twice, with the eigenvectors (the reference of the ratios) and without (`isomatch spectrum` prints
eigenvalues only and computes no eigenfunction beyond the constant one). isomatch is
timed as whole processes, reading included: `isomatch spectrum MESH --k K` and
`isomatch describe MESH`. The three timings are interleaved, repeated, and the medians reported;
the ratios (isomatch / peer) are what to compare across machines and days.

The peer's eigenvalues are checked against isomatch's (relative difference printed), so the two
solve the same problem.

With --baseline OTHER, a second build (say the previous commit's) is timed in the same repeats,
interleaved with the first (the two take turns at going first): a before/after comparison on a machine
whose speed drifts.

Each timed isomatch process follows an untimed run of the same command (--no-warm-up: not). On
the project's virtual machines memory that a process has just freed is cheap for the next one,
while memory the host has taken back (a second or two later) costs up to 1-2 ms per MB at first
touch, up to 0.08 s of `isomatch spectrum michael0` (peak 63 MB): which of the two a run gets
depended on what ran before it. The peer, solving in this Python process again and again, gets the
cheap kind; after the warm-up so does isomatch, and the two builds get the same.

Usage: spectrum_peer.py --isomatch build/isomatch [--baseline OTHER] [--repeats 3] [--k 11] [--no-warm-up]
                        MESH_OR_FOLDER...
A folder stands for its median mesh by vertex count (ties broken by file name).
"""
import argparse
import json
import lzma
import gzip
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.sparse as sparse
from scipy.sparse.linalg import LinearOperator, eigsh, splu

SHIFT = -0.01  # isomatch's unit_area_shift (src/spectrum.cpp); LaPy's default sigma


def open_mesh_text(path):
    opener = lzma.open if path.endswith(".xz") else gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return f.read()


def read_off(path):
    """Vertices (n x 3) and triangles (m x 3) of an ASCII OFF file, comments dropped."""
    lines = [l.split("#", 1)[0] for l in open_mesh_text(path).splitlines()]
    tokens = " ".join(lines).split()
    if not tokens or not tokens[0].endswith("OFF"):
        raise SystemExit(f"{path}: not an OFF file")
    nv, nf = int(tokens[1]), int(tokens[2])
    pos = 4
    points = np.array(tokens[pos:pos + 3 * nv], dtype=float).reshape(nv, 3)
    pos += 3 * nv
    faces = []
    for _ in range(nf):
        count = int(tokens[pos])
        if count != 3:
            raise SystemExit(f"{path}: a face with {count} corners (triangles only)")
        faces.append(tokens[pos + 1:pos + 4])
        pos += 1 + count
    triangles = np.array(faces, dtype=np.int64)
    # Drop unreferenced vertices, as isomatch's reader does.
    used = np.unique(triangles)
    if used.size != nv:
        remap = -np.ones(nv, dtype=np.int64)
        remap[used] = np.arange(used.size)
        points, triangles = points[used], remap[triangles]
    return points, triangles


def vertex_count(path):
    """The vertex count in the OFF header, without parsing the whole file."""
    opener = lzma.open if path.endswith(".xz") else gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        for line in f:
            fields = line.split("#", 1)[0].split()
            if fields and not fields[0].endswith("OFF"):
                return int(fields[0])
            if len(fields) > 1:  # "OFF nv nf ne" on one line
                return int(fields[1])
    raise SystemExit(f"{path}: no OFF header")


def median_mesh(folder):
    meshes = [os.path.join(folder, f) for f in sorted(os.listdir(folder))
              if f.endswith((".off", ".off.xz", ".off.gz"))]
    if not meshes:
        raise SystemExit(f"{folder}: no OFF meshes")
    ranked = sorted(meshes, key=lambda p: (vertex_count(p), os.path.basename(p)))
    return ranked[len(ranked) // 2]


def fem_matrices(points, triangles):
    """Cotangent stiffness S (positive semi-definite) and consistent mass B, as src/fem_matrices.cpp."""
    n = points.shape[0]
    p0, p1, p2 = (points[triangles[:, c]] for c in range(3))
    twice_area = np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1)
    rows, cols, values = [], [], []
    for c in range(3):
        corner, i, j = triangles[:, c], triangles[:, (c + 1) % 3], triangles[:, (c + 2) % 3]
        u, v = points[i] - points[corner], points[j] - points[corner]
        half_cot = 0.5 * np.einsum("ij,ij->i", u, v) / twice_area
        rows += [i, j, i, j]
        cols += [j, i, i, j]
        values += [-half_cot, -half_cot, half_cot, half_cot]
    stiffness = sparse.csc_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                                  shape=(n, n))
    area = 0.5 * twice_area
    rows, cols, values = [], [], []
    for c in range(3):
        a, b = triangles[:, c], triangles[:, (c + 1) % 3]
        rows += [a, a, b]
        cols += [a, b, a]
        values += [area / 6, area / 12, area / 12]
    mass = sparse.csc_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return stiffness, mass, area.sum()


def peer_solve(stiffness, unit_mass, k, vectors=True):
    """LaPy's Solver.eigs: splu of S - sigma B, eigsh in shift-invert mode with it; with
    vectors=False the eigenvalues alone (what `isomatch spectrum` prints and computes)."""
    lu = splu((stiffness - SHIFT * unit_mass).tocsc())
    op_inv = LinearOperator(matvec=lu.solve, shape=stiffness.shape, dtype=stiffness.dtype)
    found = eigsh(stiffness, k, unit_mass, sigma=SHIFT, OPinv=op_inv, return_eigenvectors=vectors)
    return np.sort(found[0] if vectors else found)


def run_seconds(command, warm_up=False):
    if warm_up:
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    start = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.strip()}")
    return seconds, done.stdout


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--isomatch", required=True, help="the isomatch executable")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--k", type=int, default=11, help="eigenpairs of `isomatch spectrum` and of the peer")
    parser.add_argument("--no-describe", action="store_true", help="time the spectrum only")
    parser.add_argument("--baseline", help="a second isomatch executable (another build), timed in the same repeats")
    parser.add_argument("--no-warm-up", action="store_true",
                        help="time every isomatch process without an untimed run of the same command before it")
    parser.add_argument("meshes", nargs="+")
    args = parser.parse_args()

    builds = [("isomatch", args.isomatch)] + ([("baseline", args.baseline)] if args.baseline else [])
    for given in args.meshes:
        path = median_mesh(given) if os.path.isdir(given) else given
        points, triangles = read_off(path)
        stiffness, mass, area = fem_matrices(points, triangles)
        unit_mass = mass / area
        peer = []
        peer_values_only = []
        ours = {name: [] for name, _ in builds}
        describe = {name: [] for name, _ in builds}
        stages = {name: [] for name, _ in builds}
        our_values = {}
        with tempfile.TemporaryDirectory() as scratch:
            for repeat in range(args.repeats):
                start = time.perf_counter()
                peer_values = peer_solve(stiffness, unit_mass, args.k)
                peer.append(time.perf_counter() - start)
                start = time.perf_counter()
                peer_solve(stiffness, unit_mass, args.k, vectors=False)
                peer_values_only.append(time.perf_counter() - start)
                # The builds take turns at going first (what ran before a process matters on a
                # virtual machine; see the warm-up above).
                for name, executable in builds if repeat % 2 == 0 else builds[::-1]:
                    seconds, out = run_seconds([executable, "spectrum", path, "--k", str(args.k), "--json"],
                                               not args.no_warm_up)
                    ours[name].append(seconds)
                    our_values[name] = np.array(json.loads(out)["eigenvalues"]) * area
                    if not args.no_describe:
                        seconds, out = run_seconds([executable, "describe", path, "--json",
                                                    "-o", os.path.join(scratch, "shape.isod")], not args.no_warm_up)
                        describe[name].append(seconds)
                        stages[name].append(json.loads(out)["seconds"])
        peer_median = statistics.median(peer)
        print(f"{os.path.basename(path)}: {points.shape[0]} vertices, {triangles.shape[0]} faces, "
              f"median of {args.repeats}")
        print(f"  scipy eigsh solve (k={args.k})     {peer_median:7.3f} s   1.00x")
        values_only_median = statistics.median(peer_values_only)
        print(f"  scipy eigsh, eigenvalues only   {values_only_median:7.3f} s   {values_only_median / peer_median:.2f}x")
        for name, executable in builds:
            values = our_values[name]
            if values.size != peer_values.size:
                raise SystemExit(f"{path}: {executable} returned {values.size} eigenvalues, the peer {peer_values.size}")
            difference = np.max(np.abs(values[1:] - peer_values[1:]) / np.abs(peer_values[1:]))
            median = statistics.median(ours[name])
            print(f"  {name} spectrum --k {args.k:<3}        {median:7.3f} s   {median / peer_median:.2f}x   "
                  f"({median / values_only_median:.2f}x of the eigenvalues-only solve; process, reading included; "
                  f"max rel. difference of lambda_2..{args.k} to the peer: {difference:.1e})")
            if describe[name]:
                split = {key: statistics.median(s[key] for s in stages[name]) for key in stages[name][0]}
                median = statistics.median(describe[name])
                print(f"  {name} describe                {median:7.3f} s   {median / peer_median:.2f}x   "
                      f"(process; stages: " + ", ".join(f"{key} {value:.3f}" for key, value in split.items()) + ")")
        sys.stdout.flush()

if __name__ == "__main__":
    main()
