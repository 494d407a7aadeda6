#!/usr/bin/python3
"""Point clouds against meshes: clouds of N area-uniform points sampled from meshes (optionally
jittered by Gaussian noise of standard deviation `jitter` x the mean edge length on each axis),
read by `isomatch` like a mesh (surface reconstruction, then the mesh pipeline).

  point_cloud_accuracy.py ISOMATCH MESH... [--points 20000] [--jitter 0 0.1] [--seed 1] [--work DIR]

Prints, per mesh and jitter, the relative error |l_i(cloud) - l_i(mesh)| / l_i(mesh) of the
eigenvalues 2..11 (median and largest), and writes the clouds to DIR (default a temporary folder)
as NAME_jJITTER.xyz for retrieval runs (`isomatch query DB CLOUD`)."""
import argparse, json, lzma, gzip, os, subprocess, tempfile, zlib
import numpy as np


def read_off(path):
    opener = lzma.open if path.endswith('.xz') else gzip.open if path.endswith('.gz') else open
    with opener(path, 'rt') as f:
        words = [w for line in f for w in line.split('#')[0].split()]
    if words[0] not in ('OFF', 'NOFF'):
        raise SystemExit(f'{path}: not an OFF or NOFF file')
    stride = 6 if words[0] == 'NOFF' else 3  # NOFF: a normal after each point
    nv, nf = int(words[1]), int(words[2])
    at = 4
    points = np.array(words[at:at + stride * nv], float).reshape(nv, stride)[:, :3]
    at += stride * nv
    faces = []
    for _ in range(nf):
        k = int(words[at])
        faces.append([int(w) for w in words[at + 1:at + 1 + k]][:3])
        at += 1 + k
    return points, np.array(faces)


def sample(points, faces, n, jitter, rng):
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    face = rng.choice(len(faces), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    cloud = a[face] + u[:, None] * (b[face] - a[face]) + v[:, None] * (c[face] - a[face])
    if jitter > 0:
        edges = np.concatenate([np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1), np.linalg.norm(a - c, axis=1)])
        cloud += rng.normal(scale=jitter * edges.mean(), size=cloud.shape)
    return cloud


def mesh_cloud(points, faces, name, n, jitter, seed):
    """The cloud of mesh `name`: its random choices depend on (seed, jitter, name) only, so a mesh
    gets the same cloud whichever meshes are measured with it and by whichever script."""
    rng = np.random.default_rng([seed, int(round(jitter * 1000)), zlib.crc32(name.encode())])
    return sample(points, faces, n, jitter, rng)


def eigenvalues(isomatch, path):
    out = subprocess.run([isomatch, 'spectrum', path, '--k', '11', '--json'], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip())
    return np.array(json.loads(out.stdout)['eigenvalues'])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('isomatch')
    parser.add_argument('meshes', nargs='+')
    parser.add_argument('--points', type=int, default=20000)
    parser.add_argument('--jitter', type=float, nargs='+', default=[0.0, 0.1])
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--work', default=None)
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix='isomatch_clouds_')
    os.makedirs(work, exist_ok=True)
    rows = []
    for mesh in args.meshes:
        name = os.path.basename(mesh).split('.')[0]
        points, faces = read_off(mesh)
        reference = eigenvalues(args.isomatch, mesh)
        for jitter in args.jitter:
            cloud = mesh_cloud(points, faces, name, args.points, jitter, args.seed)
            path = os.path.join(work, f'{name}_j{jitter:g}.xyz')
            np.savetxt(path, cloud, fmt='%.9g')
            try:
                error = np.abs(eigenvalues(args.isomatch, path)[1:] - reference[1:]) / reference[1:]
                rows.append((name, jitter, float(np.median(error)), float(error.max())))
                print(f'{name} jitter {jitter:g}: eigenvalues 2..11 relative error median {np.median(error):.4f}, '
                      f'max {error.max():.4f}', flush=True)
            except RuntimeError as e:
                rows.append((name, jitter, float('nan'), float('nan')))
                print(f'{name} jitter {jitter:g}: FAILED {e}', flush=True)
    for jitter in args.jitter:
        errors = [r for r in rows if r[1] == jitter and r[2] == r[2]]
        if errors:
            print(f'jitter {jitter:g}: {len(errors)} clouds, median of medians {np.median([r[2] for r in errors]):.4f}, '
                  f'largest error {max(r[3] for r in errors):.4f}')
    print('clouds in', work)


if __name__ == '__main__':
    main()
