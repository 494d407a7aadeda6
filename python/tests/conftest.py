"""Shared fixtures of the Python tests: small generated meshes written as OFF files, the tool."""

import os
import subprocess

import numpy as np
import pytest

#: Small descriptor settings (the tool tests' own), so that every mesh is described in a fraction of a second.
SMALL = {"number_of_reference_points": 12, "histogram_bins": 10, "esig_surface_points": 600,
         "maximum_number_of_samples": 40}
SMALL_OPTIONS = ["--refs", "12", "--bins", "10", "--esig-surface-points", "600",
                 "--maximum-number-of-samples", "40"]


def torus(major_radius, minor_radius, major_segments, minor_segments, bump=0.0):
    """A torus of revolution around z, optionally with a bump of the tube radius along u."""
    u = 2 * np.pi * np.arange(major_segments) / major_segments
    v = 2 * np.pi * np.arange(minor_segments) / minor_segments
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = minor_radius * (1 + bump * np.cos(3 * uu))
    vertices = np.stack([(major_radius + r * np.cos(vv)) * np.cos(uu),
                         (major_radius + r * np.cos(vv)) * np.sin(uu), r * np.sin(vv)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(major_segments), np.arange(minor_segments), indexing="ij")
    a = i * minor_segments + j
    b = ((i + 1) % major_segments) * minor_segments + j
    c = ((i + 1) % major_segments) * minor_segments + (j + 1) % minor_segments
    d = i * minor_segments + (j + 1) % minor_segments
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return vertices, faces


def write_off(path, vertices, faces):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(vertices)} {len(faces)} 0\n")
        for p in vertices:
            out.write(f"{p[0]!r} {p[1]!r} {p[2]!r}\n")
        for f in faces:
            out.write(f"3 {f[0]} {f[1]} {f[2]}\n")


#: The generated shapes: (name, torus arguments).
SHAPES = [
    ("torus_thin", (1.0, 0.25, 32, 12, 0.0)),
    ("torus_thick", (1.0, 0.5, 32, 12, 0.0)),
    ("torus_bumpy", (1.0, 0.35, 36, 12, 0.3)),
    ("torus_wide", (1.6, 0.4, 40, 12, 0.0)),
    ("torus_bumpy_thin", (1.2, 0.25, 36, 10, 0.4)),
    ("torus_small", (0.8, 0.3, 28, 10, 0.1)),
]


@pytest.fixture(scope="session")
def meshes(tmp_path_factory):
    """A folder of OFF files, one per SHAPES entry; returns {name: path}."""
    folder = tmp_path_factory.mktemp("meshes")
    paths = {}
    for name, arguments in SHAPES:
        paths[name] = str(folder / f"{name}.off")
        write_off(paths[name], *torus(*arguments))
    return paths


@pytest.fixture(scope="session")
def tool():
    """Runs the isomatch tool of the build (ISOMATCH_TOOL, set by ctest)."""
    executable = os.environ.get("ISOMATCH_TOOL")
    if not executable:
        pytest.skip("ISOMATCH_TOOL is not set (run the tests through ctest)")

    def run(*arguments, check=True):
        result = subprocess.run([executable, *map(str, arguments)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"isomatch {' '.join(map(str, arguments))} -> {result.returncode}\n{result.stderr}")
        return result

    return run
