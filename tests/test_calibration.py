"""Tests of cograsp.perception.calibration: eq. 2.18 and the least-squares rigid fit."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.errors import CograspError, ConfigError
from cograsp.perception.calibration import (
    DegeneratePoints,
    calibrate_four_points,
    calibrate_least_squares,
)


def _random_T(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    R = q * np.sign(np.diag(r))
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, rng.uniform(-1.0, 1.0, 3)
    return T


def _apply(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ T[:3, :3].T + T[:3, 3]


def test_four_points_exact() -> None:
    """Four exact non-coplanar pairs give T_base_camera exactly (eq. 2.18), residual 0."""
    rng = np.random.default_rng(0)
    T = _random_T(rng)
    p_camera = rng.uniform(-0.5, 0.5, (4, 3)) + [0, 0, 1.2]
    cal = calibrate_four_points(p_camera, _apply(T, p_camera))
    np.testing.assert_allclose(cal.T_base_camera, T, atol=1e-9)
    assert cal.residual_m < 1e-9
    np.testing.assert_allclose(cal.apply(p_camera), _apply(T, p_camera), atol=1e-9)


def test_least_squares_on_ten_noisy_points() -> None:
    """Ten pairs with 2 mm noise: rigid T within a few mm, residual about the noise level."""
    rng = np.random.default_rng(1)
    T = _random_T(rng)
    p_camera = rng.uniform(-0.5, 0.5, (10, 3)) + [0, 0, 1.2]
    sigma = 0.002
    p_base = _apply(T, p_camera) + rng.normal(0, sigma, (10, 3))
    cal = calibrate_least_squares(p_camera, p_base)
    R = cal.T_base_camera[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert np.abs(cal.apply(p_camera) - _apply(T, p_camera)).max() < 0.005
    # E[residual^2] = 3 sigma^2 (N - 2) / N for a 6-parameter fit of N points
    assert 0.5 * sigma * np.sqrt(3) < cal.residual_m < 1.5 * sigma * np.sqrt(3)


def test_least_squares_equals_eq_2_18_on_exact_points() -> None:
    """On exact data both methods give the same transform."""
    rng = np.random.default_rng(2)
    T = _random_T(rng)
    p_camera = rng.uniform(-0.5, 0.5, (4, 3))
    p_base = _apply(T, p_camera)
    np.testing.assert_allclose(
        calibrate_least_squares(p_camera, p_base).T_base_camera,
        calibrate_four_points(p_camera, p_base).T_base_camera,
        atol=1e-9,
    )


def test_coplanar_points_raise() -> None:
    """Four coplanar points make [P^C] singular: DegeneratePoints, a CograspError."""
    p_camera = np.array([[0, 0, 1.0], [0.3, 0, 1.0], [0, 0.3, 1.0], [0.3, 0.3, 1.0]])
    with pytest.raises(DegeneratePoints, match="coplanar"):
        calibrate_four_points(p_camera, p_camera)
    assert issubclass(DegeneratePoints, CograspError)


def test_collinear_points_raise() -> None:
    """Collinear points leave a rotation free: DegeneratePoints."""
    p = np.outer(np.linspace(0, 1, 6), [1.0, 2.0, 0.5])
    with pytest.raises(DegeneratePoints, match="collinear"):
        calibrate_least_squares(p, p)


def test_wrong_shapes_raise() -> None:
    """Eq. 2.18 needs exactly four pairs of 3D points."""
    rng = np.random.default_rng(3)
    with pytest.raises(ConfigError):
        calibrate_four_points(rng.normal(size=(5, 3)), rng.normal(size=(5, 3)))
    with pytest.raises(ConfigError):
        calibrate_least_squares(rng.normal(size=(4, 3)), rng.normal(size=(4, 2)))
