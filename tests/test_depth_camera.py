"""Tests of cograsp.perception.depth_camera: Kinect v1 intrinsics, noise, missing returns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cograsp.errors import ConfigError
from cograsp.perception.depth_camera import (
    KINECT_SIGMA_Z_COEFF,
    DepthCameraSpec,
    R_mjcamera_camera,
    T_mjcamera_camera,
    add_kinect_noise,
    deproject,
    incidence_cosine,
)

SPEC = DepthCameraSpec()


def _wall(depth: float) -> np.ndarray:
    return np.full((SPEC.height, SPEC.width), depth)


def _tilted_plane(tilt_deg: float, depth: float = 1.5) -> np.ndarray:
    """Optical depth of a plane through (0, 0, depth) whose normal is tilted about the y axis."""
    n = np.array([math.sin(math.radians(tilt_deg)), 0.0, -math.cos(math.radians(tilt_deg))])
    u = (np.arange(SPEC.width) - SPEC.cx) / SPEC.fx
    v = (np.arange(SPEC.height) - SPEC.cy) / SPEC.fy
    rays = np.stack(np.broadcast_arrays(u[None, :], v[:, None], 1.0), axis=-1)
    return (n @ [0.0, 0.0, depth]) / (rays @ n)


def test_intrinsics_give_the_kinect_field_of_view() -> None:
    """fx, fy reproduce the 57 x 43 deg field of view over 640 x 480 pixels."""
    assert (SPEC.width, SPEC.height) == (640, 480)
    assert math.degrees(2 * math.atan(SPEC.width / 2 / SPEC.fx)) == pytest.approx(57.0)
    assert math.degrees(2 * math.atan(SPEC.height / 2 / SPEC.fy)) == pytest.approx(43.0)
    assert SPEC.K[0, 0] == SPEC.fx and SPEC.K[1, 2] == SPEC.cy


def test_near_mode_range() -> None:
    """Near mode is 0.4-3.0 m; the default range 0.8-4.0 m."""
    assert (SPEC.min_range_m, SPEC.max_range_m) == (0.8, 4.0)
    near = DepthCameraSpec.near_mode()
    assert (near.min_range_m, near.max_range_m) == (0.4, 3.0)


def test_deproject_is_the_inverse_of_the_pinhole_projection() -> None:
    """Projecting deprojected points with K gives back their pixels and depths."""
    depth = _tilted_plane(20.0)
    points = deproject(depth, SPEC)
    uvw = points @ SPEC.K.T
    v, u = np.divmod(np.arange(SPEC.height * SPEC.width), SPEC.width)
    np.testing.assert_allclose(uvw[:, 0] / uvw[:, 2], u, atol=1e-9)
    np.testing.assert_allclose(uvw[:, 1] / uvw[:, 2], v, atol=1e-9)
    np.testing.assert_allclose(points[:, 2], depth.ravel())


def test_deproject_uses_the_optical_frame_and_skips_missing() -> None:
    """Top-left pixel -> x < 0 (left), y < 0 (up), z > 0; zero or nan pixels are dropped."""
    depth = _wall(2.0)
    depth[0, 1] = 0.0
    depth[0, 2] = np.nan
    points = deproject(depth, SPEC)
    assert len(points) == SPEC.width * SPEC.height - 2
    assert points[0, 0] < 0 and points[0, 1] < 0 and points[0, 2] == 2.0
    assert len(deproject(_wall(2.0), SPEC, stride=2)) == (SPEC.width // 2) * (SPEC.height // 2)


def test_mujoco_camera_conversion() -> None:
    """Optical forward (+z) is MuJoCo's -z, optical down (+y) is MuJoCo's -y."""
    np.testing.assert_array_equal(R_mjcamera_camera @ [0, 0, 1], [0, 0, -1])
    np.testing.assert_array_equal(R_mjcamera_camera @ [0, 1, 0], [0, -1, 0])
    np.testing.assert_array_equal(T_mjcamera_camera[:3, :3], R_mjcamera_camera)
    attrs = SPEC.mjcf_camera_attributes()
    assert attrs["resolution"] == "640 480"


@pytest.mark.parametrize("z", [1.0, 2.0, 3.5])
def test_axial_noise_grows_with_the_square_of_distance(z: float) -> None:
    """Depth std ~ sqrt((c z^2)^2 + q^2 / 12), q the 1/8 px disparity step in depth."""
    spec = DepthCameraSpec(dropout_probability=0.0)
    noisy = add_kinect_noise(_wall(z), np.random.default_rng(0), spec)
    fb = spec.fx * spec.baseline_m
    step = z**2 / fb * spec.disparity_step_px
    expected = math.sqrt((KINECT_SIGMA_Z_COEFF * z**2) ** 2 + step**2 / 12)
    valid = noisy > 0
    assert valid.mean() > 0.99
    assert noisy[valid].std() == pytest.approx(expected, rel=0.15)
    assert noisy[valid].mean() == pytest.approx(z, abs=0.2 * expected + 1e-4)


def test_disparity_is_quantised_to_one_eighth_pixel() -> None:
    """Without Gaussian noise every depth is f b / (k/8) for an integer k."""
    spec = DepthCameraSpec(sigma_z_coeff=0.0, dropout_probability=0.0)
    noisy = add_kinect_noise(_tilted_plane(30.0), np.random.default_rng(0), spec)
    disparity_eighths = 8 * spec.fx * spec.baseline_m / noisy[noisy > 0]
    np.testing.assert_allclose(disparity_eighths, np.round(disparity_eighths), atol=1e-3)
    assert len(np.unique(np.round(disparity_eighths))) > 10


def test_out_of_range_returns_are_missing() -> None:
    """0.5 m is too near for the default range but seen in near mode; 4.5 m is too far."""
    rng = np.random.default_rng(1)
    assert not add_kinect_noise(_wall(0.5), rng, SPEC).any()
    assert not add_kinect_noise(_wall(4.5), rng, SPEC).any()
    assert (add_kinect_noise(_wall(0.5), rng, DepthCameraSpec.near_mode()) > 0).mean() > 0.99


def test_grazing_surfaces_are_missing() -> None:
    """Returns beyond 75 deg incidence are missing, those well below it are kept."""
    spec = DepthCameraSpec(dropout_probability=0.0, min_range_m=0.1, max_range_m=100.0)
    np.testing.assert_allclose(incidence_cosine(_wall(2.0), spec)[240, 320], 1.0, atol=1e-4)
    tilt = 70.0
    depth = _tilted_plane(tilt, 2.0)
    n = np.array([math.sin(math.radians(tilt)), 0.0, -math.cos(math.radians(tilt))])
    u = (np.arange(spec.width) - spec.cx) / spec.fx
    v = (np.arange(spec.height) - spec.cy) / spec.fy
    rays = np.stack(np.broadcast_arrays(u[None, :], v[:, None], 1.0), axis=-1)
    incidence = np.degrees(np.arccos(np.abs(rays @ n) / np.linalg.norm(rays, axis=-1)))
    seen = add_kinect_noise(depth, np.random.default_rng(2), spec) > 0
    ahead = depth > 0
    assert ((incidence > 77.0) & ahead).sum() > 10000 and ((incidence < 73.0) & ahead).sum() > 10000
    assert seen[(incidence > 77.0) & ahead].mean() < 0.01
    assert seen[(incidence < 73.0) & ahead].mean() > 0.99


def test_random_dropout_rate() -> None:
    """About dropout_probability of an otherwise valid frame is lost."""
    spec = DepthCameraSpec(dropout_probability=0.05)
    noisy = add_kinect_noise(_wall(2.0), np.random.default_rng(3), spec)
    assert (noisy == 0).mean() == pytest.approx(0.05, abs=0.005)


def test_same_rng_state_same_frame() -> None:
    """The noise is a function of the rng state."""
    a = add_kinect_noise(_wall(2.0), np.random.default_rng(4), SPEC)
    b = add_kinect_noise(_wall(2.0), np.random.default_rng(4), SPEC)
    np.testing.assert_array_equal(a, b)


def test_bad_parameters_raise() -> None:
    """Invalid specs and image shapes raise ConfigError."""
    with pytest.raises(ConfigError):
        DepthCameraSpec(min_range_m=5.0)
    with pytest.raises(ConfigError):
        DepthCameraSpec(fov_h_deg=190.0)
    with pytest.raises(ConfigError):
        deproject(np.ones((10, 10)), SPEC)
