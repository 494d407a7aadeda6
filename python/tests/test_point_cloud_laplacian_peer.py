"""The point-cloud Laplacian of benchmark/point_cloud_laplacian_peer.py (Sharp and Crane 2020, the
peer of isomatch's reading of clouds) on its analytic case, and its batched local triangulations
against one triangulation per neighbourhood. Skipped without scipy (a benchmark dependency, not one of
the library's)."""

import os
import sys

import numpy as np
import pytest

pytest.importorskip("scipy", reason="the peer Laplacian needs scipy (Debian: python3-scipy)")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "benchmark"))
import point_cloud_laplacian_peer as peer  # noqa: E402


def test_sphere_cloud_has_the_spectrum_l_l_plus_1():
    error, values, info = peer.sphere_check(count=5000, seed=7)
    assert abs(values[0]) < 1e-8
    assert error.max() < 0.03, (values, info)
    assert info["points_without_mass"] == 0 and info["untriangulated_neighbourhoods"] == 0


def test_batched_triangulations_are_the_per_neighbourhood_ones(monkeypatch):
    # A cloud with boundaries and uneven density, so that some centres lie on their
    # neighbourhood's hull and take the one-at-a-time path.
    rng = np.random.default_rng(3)
    points = rng.random((800, 3)) * [1.0, 1.0, 0.05]
    points[:, 0] **= 2
    batched, _ = peer.local_triangles(points)
    monkeypatch.setattr(peer, "BATCH", 1)
    alone, _ = peer.local_triangles(points)
    assert sorted(map(tuple, np.sort(batched, axis=1))) == sorted(map(tuple, np.sort(alone, axis=1)))
