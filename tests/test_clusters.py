"""Tests of cograsp.perception.clusters: one cluster per object, objects 3 cm apart."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cograsp.errors import ConfigError
from cograsp.perception.clusters import ClusterConfig, euclidean_clusters


def _box_points(rng: np.random.Generator, lo: tuple, hi: tuple, n: int = 1500) -> np.ndarray:
    """Points filling an axis-aligned box [lo, hi] (table frame, z up)."""
    return rng.uniform(lo, hi, size=(n, 3))


def test_objects_three_cm_apart_are_separate() -> None:
    """Two boxes with a 3.0 cm gap, side by side or corner to corner, give two clusters."""
    rng = np.random.default_rng(0)
    a = _box_points(rng, (0.0, 0.0, 0.02), (0.06, 0.06, 0.12))
    side = _box_points(rng, (0.09, 0.0, 0.02), (0.15, 0.06, 0.2))
    d = 0.03 / math.sqrt(2)  # corner to corner, 3 cm along the diagonal
    corner = _box_points(rng, (0.06 + d, 0.06 + d, 0.02), (0.12 + d, 0.12 + d, 0.1))
    for other in (side, corner):
        clusters = euclidean_clusters(np.concatenate([a, other]))
        assert len(clusters) == 2
        assert sorted(len(c.indices) for c in clusters) == [1500, 1500]


def test_touching_objects_merge() -> None:
    """Objects 5 mm apart are (as the thesis' 3 cm assumption warns) one cluster."""
    rng = np.random.default_rng(1)
    a = _box_points(rng, (0.0, 0.0, 0.02), (0.06, 0.06, 0.12))
    b = _box_points(rng, (0.065, 0.0, 0.02), (0.12, 0.06, 0.12))
    assert len(euclidean_clusters(np.concatenate([a, b]))) == 1


def test_cluster_fields() -> None:
    """points, indices, centroid and height describe the cluster."""
    rng = np.random.default_rng(2)
    points = np.concatenate(
        [
            _box_points(rng, (0.0, 0.0, 0.02), (0.05, 0.05, 0.1), 800),
            _box_points(rng, (0.3, 0.0, 0.02), (0.35, 0.05, 0.25), 400),
        ]
    )
    big, small = euclidean_clusters(points)
    np.testing.assert_array_equal(big.points, points[big.indices])
    np.testing.assert_allclose(big.centroid, points[:800].mean(axis=0))
    assert big.height == pytest.approx(points[:800, 2].max())
    assert small.height == pytest.approx(points[800:, 2].max())
    assert set(small.indices) == set(range(800, 1200))


def test_small_clusters_are_dropped() -> None:
    """Isolated noise points fall below min_points and are dropped."""
    rng = np.random.default_rng(3)
    obj = _box_points(rng, (0.0, 0.0, 0.02), (0.05, 0.05, 0.1), 500)
    noise = np.column_stack((rng.uniform(0.2, 1.0, (20, 2)) * [1, -1], rng.uniform(0.02, 0.1, 20)))
    clusters = euclidean_clusters(np.concatenate([obj, noise]), ClusterConfig(min_points=30))
    assert len(clusters) == 1 and len(clusters[0].indices) == 500


def test_empty_input_and_bad_config() -> None:
    """No points: no clusters; bad sizes raise ConfigError."""
    assert euclidean_clusters(np.zeros((0, 3))) == ()
    with pytest.raises(ConfigError):
        ClusterConfig(min_points=10, max_points=5)
    with pytest.raises(ConfigError):
        ClusterConfig(cell_m=0.0)
