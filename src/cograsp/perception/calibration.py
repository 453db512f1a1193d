"""Camera -> robot base calibration from corresponding points (thesis eq. 2.18).

Thesis 2.2.2: four non-coplanar points are measured in both the camera frame (centroid of a
known object's cloud) and the robot base frame (the object held in the hand, through the
robot's kinematics); with homogeneous columns ``P_i = [x_i, y_i, z_i, 1]^T``,

    T_base_camera = [P^R_1 P^R_2 P^R_3 P^R_4] [P^C_1 P^C_2 P^C_3 P^C_4]^-1      (eq. 2.18)

which is exact for four exact points but, with noise, neither rigid nor the best fit. Over
more points the least-squares rigid transform is the Kabsch / Umeyama solution (S. Umeyama,
"Least-squares estimation of transformation parameters between two point patterns", IEEE
TPAMI 13(4), 1991, without scale), reported with its RMS residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError

__all__ = [
    "Calibration",
    "DegeneratePoints",
    "calibrate_four_points",
    "calibrate_least_squares",
]

FloatArray = NDArray[np.float64]

# Points whose spread along their thinnest principal axis is below this fraction of the widest
# are taken as coplanar (our choice: 1 mm over a 1 m workspace).
DEGENERACY_RATIO = 1e-3


class DegeneratePoints(ConfigError):
    """Calibration points are coplanar (eq. 2.18) or collinear (least squares)."""


@dataclass(frozen=True, eq=False)
class Calibration:
    """T_base_camera: (4, 4) maps camera coordinates into the base frame.

    residual_m: RMS of ``|T p_camera - p_base|`` over the calibration points [m].
    """

    T_base_camera: FloatArray
    residual_m: float

    def apply(self, p_camera_points: FloatArray) -> FloatArray:
        """(N, 3) points camera frame -> base frame."""
        p = np.asarray(p_camera_points, dtype=np.float64)
        return p @ self.T_base_camera[:3, :3].T + self.T_base_camera[:3, 3]


def _check_pairs(
    p_camera: FloatArray, p_base: FloatArray, n_min: int
) -> tuple[FloatArray, FloatArray]:
    c = np.asarray(p_camera, dtype=np.float64)
    b = np.asarray(p_base, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 3 or c.shape != b.shape:
        raise ConfigError(f"need two (N, 3) point arrays of equal shape, got {c.shape}, {b.shape}")
    if len(c) < n_min:
        raise ConfigError(f"need at least {n_min} point pairs, got {len(c)}")
    return c, b


def _spread(points: FloatArray) -> FloatArray:
    """Singular values of the centred points, largest first."""
    return np.linalg.svd(points - points.mean(axis=0), compute_uv=False)


def _rms(T: FloatArray, c: FloatArray, b: FloatArray) -> float:
    return float(np.sqrt(np.mean(np.sum((c @ T[:3, :3].T + T[:3, 3] - b) ** 2, axis=1))))


def calibrate_four_points(p_camera: FloatArray, p_base: FloatArray) -> Calibration:
    """T_base_camera from exactly four non-coplanar point pairs (thesis eq. 2.18).

    p_camera, p_base: (4, 3) [m], the same four points in the camera and base frames.
    Returns the (affine, for exact data rigid) transform; residual is ~0 by construction.
    Raises DegeneratePoints when the camera points are (nearly) coplanar.
    """
    c, b = _check_pairs(p_camera, p_base, 4)
    if len(c) != 4:
        raise ConfigError(
            f"eq. 2.18 takes exactly 4 point pairs, got {len(c)}; "
            "use calibrate_least_squares for more"
        )
    s = _spread(c)
    if s[2] <= DEGENERACY_RATIO * s[0]:
        raise DegeneratePoints(
            "the 4 camera points are coplanar, so [P^C] in eq. 2.18 is singular; "
            "move one point off the plane of the others"
        )
    P_c = np.vstack((c.T, np.ones(4)))
    P_b = np.vstack((b.T, np.ones(4)))
    T = P_b @ np.linalg.inv(P_c)
    T[3] = [0.0, 0.0, 0.0, 1.0]
    return Calibration(T_base_camera=T, residual_m=_rms(T, c, b))


def calibrate_least_squares(p_camera: FloatArray, p_base: FloatArray) -> Calibration:
    """Least-squares rigid T_base_camera over N >= 3 point pairs (Kabsch / Umeyama).

    p_camera, p_base: (N, 3) [m]. Minimises ``sum |R p_camera + t - p_base|^2`` over rotations
    R (det +1) and translations t. Raises DegeneratePoints when the points are collinear.
    """
    c, b = _check_pairs(p_camera, p_base, 3)
    s = _spread(c)
    if s[1] <= DEGENERACY_RATIO * s[0]:
        raise DegeneratePoints(
            "the camera points are collinear; a rotation about their line "
            "is undetermined; add a point off that line"
        )
    mc, mb = c.mean(axis=0), b.mean(axis=0)
    H = (c - mc).T @ (b - mb)
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = mb - R @ mc
    return Calibration(T_base_camera=T, residual_m=_rms(T, c, b))
