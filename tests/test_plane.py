"""Tests of cograsp.perception.plane: RANSAC iteration count (eq. 2.14-2.15) and table fit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cograsp.errors import ConfigError, ObjectNotFound
from cograsp.perception.plane import (
    PlaneFit,
    RansacConfig,
    TableBounds,
    fit_plane_ransac,
    points_above_plane,
    ransac_iterations,
    table_frame,
    to_table,
)

# A table seen by a camera 1 m away looking down at 45 deg: in the optical camera frame the
# table normal (toward the camera) is (0, -sin 45, -cos 45) and the table passes 1 m ahead.
NORMAL = np.array([0.0, -math.sqrt(0.5), -math.sqrt(0.5)])
CENTRE = np.array([0.0, 0.0, 1.0])


def _basis() -> tuple[np.ndarray, np.ndarray]:
    u = np.array([1.0, 0.0, 0.0])
    return u, np.cross(NORMAL, u)


def _scene(rng: np.random.Generator, n_table: int = 20000, n_objects: int = 8000) -> np.ndarray:
    """A noisy 0.8 x 0.6 m table plus points 2-20 cm above it (objects)."""
    u, v = _basis()
    a, b = rng.uniform(-0.4, 0.4, n_table), rng.uniform(-0.3, 0.3, n_table)
    table = (
        CENTRE + a[:, None] * u + b[:, None] * v + rng.normal(0, 0.002, n_table)[:, None] * NORMAL
    )
    a, b = rng.uniform(-0.3, 0.3, n_objects), rng.uniform(-0.2, 0.2, n_objects)
    h = rng.uniform(0.02, 0.2, n_objects)
    objects = CENTRE + a[:, None] * u + b[:, None] * v + h[:, None] * NORMAL
    return np.concatenate([table, objects])


def test_iteration_count_analytic_case() -> None:
    """p = 0.5, n = 3, p_fail = 0.01: k = log(0.01) / log(0.875) = 34.5 -> 35 (eq. 2.15)."""
    assert ransac_iterations(0.5, 0.01, 3) == 35
    assert ransac_iterations(1.0, 0.01) == 1


@pytest.mark.parametrize("p", [0.1, 0.3, 0.7, 0.95])
def test_iteration_count_satisfies_eq_2_14(p: float) -> None:
    """k is the least integer with (1 - p^3)^k <= p_fail (eq. 2.14)."""
    k = ransac_iterations(p, 0.001)
    assert (1 - p**3) ** k <= 0.001 < (1 - p**3) ** (k - 1)


def test_bad_probabilities_raise() -> None:
    """p outside (0, 1] or p_fail outside (0, 1) raise ConfigError."""
    for p, p_fail in [(0.0, 0.01), (1.5, 0.01), (0.5, 0.0), (0.5, 1.0)]:
        with pytest.raises(ConfigError):
            ransac_iterations(p, p_fail)
    with pytest.raises(ConfigError):
        RansacConfig(threshold_m=0.0)


def test_normal_within_one_degree() -> None:
    """With 29 % of the points off the table the fitted normal is within 1 deg, offset 3 mm."""
    points = _scene(np.random.default_rng(0))
    fit = fit_plane_ransac(points, rng=1)
    angle = math.degrees(math.acos(min(1.0, float(fit.normal @ NORMAL))))
    assert angle < 1.0
    assert fit.offset == pytest.approx(-float(NORMAL @ CENTRE), abs=0.003)
    assert abs(int(fit.inliers[:20000].sum()) - 20000) < 200
    assert fit.inliers[20000:].mean() < 0.05


def test_normal_points_toward_the_viewpoint() -> None:
    """The camera (origin) has a positive height above the fitted plane."""
    fit = fit_plane_ransac(_scene(np.random.default_rng(2)), rng=0)
    assert fit.signed_distance(np.zeros((1, 3)))[0] > 0
    assert fit.normal @ NORMAL > 0


def test_same_seed_same_fit() -> None:
    """A seed makes the fit reproducible."""
    points = _scene(np.random.default_rng(3))
    a, b = fit_plane_ransac(points, rng=7), fit_plane_ransac(points, rng=7)
    np.testing.assert_array_equal(a.normal, b.normal)
    np.testing.assert_array_equal(a.inliers, b.inliers)


def test_few_points_raise() -> None:
    """Fewer than three points: ObjectNotFound."""
    with pytest.raises(ObjectNotFound):
        fit_plane_ransac(np.zeros((2, 3)))


def test_points_above_plane_within_bounds() -> None:
    """Points between min_h and max_h above the table and over its hull are kept, others not."""
    rng = np.random.default_rng(4)
    points = _scene(rng, n_objects=0)
    fit = fit_plane_ransac(points, rng=0)
    T = table_frame(fit, origin_hint=CENTRE, x_hint=np.array([1.0, 0.0, 0.0]))
    bounds = TableBounds.from_plane(points, fit, T)
    u, v = _basis()
    probes = np.array(
        [
            CENTRE + 0.1 * NORMAL,  # over the table: kept
            CENTRE + 0.005 * NORMAL,  # too low: table noise
            CENTRE + 0.6 * NORMAL,  # too high
            CENTRE + 0.6 * u + 0.1 * NORMAL,  # beyond the table's edge
            CENTRE - 0.1 * NORMAL,  # below the table
            CENTRE + 0.35 * u - 0.25 * v + 0.05 * NORMAL,  # near a corner, inside: kept
        ]
    )
    mask = points_above_plane(probes, fit, 0.015, 0.5, bounds)
    np.testing.assert_array_equal(mask, [True, False, False, False, False, True])
    assert to_table(probes[:1], T)[0, 2] == pytest.approx(0.1, abs=0.003)


def test_table_frame_axes() -> None:
    """The table frame has z along the normal and x along the projected hint."""
    fit = PlaneFit(normal=NORMAL, offset=-float(NORMAL @ CENTRE), inliers=np.ones(1, bool))
    T = table_frame(fit, origin_hint=CENTRE + 0.2 * NORMAL, x_hint=np.array([1.0, 0.0, 0.3]))
    np.testing.assert_allclose(T[:3, 2], NORMAL)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], CENTRE, atol=1e-12)
    assert T[0, 0] > 0.9
