"""Cartesian motion of the tool by damped least squares on the DH chain.

Small tool-frame moves (the 10 cm lift of the grasp check, the increments of the IR assistance)
are resolved into joint motion with the arm's geometric Jacobian from
:mod:`cograsp.robot.kinematics`; large moves to a grasp pose use the analytic IK of
:mod:`cograsp.robot.ik` instead. :func:`move_tool_with_torso` adds the T2 torso's yaw and pitch
to the chain, for a tool pose the arm alone cannot reach (thesis 2.2.2: "the torso would bend
and rotate around to reach the desired position").
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from cograsp.robot import kinematics as kin
from cograsp.robot.limits import JointLimits

__all__ = ["arm_jacobian", "move_tool", "move_tool_with_torso", "orientation_error"]

FloatArray = NDArray[np.float64]


def arm_jacobian(q_arm: FloatArray, side: kin.Side = "right") -> tuple[FloatArray, FloatArray]:
    """(T_armbase_tool (4, 4), J (6, 7)): geometric Jacobian [linear; angular] in the arm base.

    Column i is [z_i x (p_tool - p_i); z_i] with z_i the axis of joint i (the z axis of the frame
    after DH row i, which the joint rotates about, signed by ARM_JOINT_SIGN).
    """
    frames = kin.arm_frames(q_arm, side)
    sign = kin.ARM_JOINT_SIGN[side]
    T_tool = frames[-1]
    p = T_tool[:3, 3]
    J = np.empty((6, 7))
    for i in range(7):
        z = sign[i] * frames[i][:3, 2]
        J[:3, i] = np.cross(z, p - frames[i][:3, 3])
        J[3:, i] = z
    return T_tool, J


def orientation_error(R_current: FloatArray, R_target: FloatArray) -> FloatArray:
    """Rotation vector (3,) [rad] that turns R_current into R_target, in the parent frame."""
    return Rotation.from_matrix(R_target @ R_current.T).as_rotvec()


def move_tool(
    q_arm: FloatArray,
    T_armbase_target: FloatArray,
    limits: JointLimits,
    side: kin.Side = "right",
    iterations: int = 50,
    damping: float = 0.02,
    tol: float = 1e-4,
    orientation_weight: float = 0.3,
) -> FloatArray:
    """Joint angles (7,) that bring the tool toward a target pose, by damped least squares.

    Starts from ``q_arm`` and stays within ``limits``; returns the best angles found even when
    the target is out of reach (check with forward kinematics). orientation_weight [m/rad]
    trades orientation error against position error.
    """
    q = limits.clip(np.asarray(q_arm, dtype=float).copy())
    return _damped_least_squares(
        q, limits.lower, limits.upper, lambda q: arm_jacobian(q, side), T_armbase_target,
        iterations, damping, tol, orientation_weight,
    )


def _damped_least_squares(
    q: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    pose_jacobian: Callable[[FloatArray], tuple[FloatArray, FloatArray]],
    T_target: FloatArray,
    iterations: int,
    damping: float,
    tol: float,
    orientation_weight: float,
    w_inv: FloatArray | None = None,
) -> FloatArray:
    """The DLS iteration of :func:`move_tool` and :func:`move_tool_with_torso` from q (n,):
    ``pose_jacobian(q)`` gives (T (4, 4), J (6, n)) in T_target's frame; w_inv (n,) are the
    inverse joint weights of a weighted least-norm step (None: all 1)."""
    W = np.array([1.0, 1.0, 1.0, orientation_weight, orientation_weight, orientation_weight])
    lam2 = damping**2
    for _ in range(iterations):
        T, J = pose_jacobian(q)
        err = np.concatenate(
            [
                T_target[:3, 3] - T[:3, 3],
                orientation_error(T[:3, :3], T_target[:3, :3]),
            ]
        )
        if np.linalg.norm(err[:3]) < tol and np.linalg.norm(err[3:]) < 10 * tol:
            break
        Jw = J * W[:, None]
        JWi = Jw if w_inv is None else Jw * w_inv[None, :]
        dq = JWi.T @ np.linalg.solve(JWi @ Jw.T + lam2 * np.eye(6), err * W)
        q = np.clip(q + dq, lower, upper)
    return q


TORSO_FD_STEP_RAD = 1e-6
"""Finite-difference step [rad] of the torso columns of the whole-body Jacobian."""


def _world_jacobian(
    q_arm: FloatArray, q_torso: FloatArray, side: kin.Side
) -> tuple[FloatArray, FloatArray]:
    """(T_world_tool (4, 4), J (6, 9)) [linear; angular] in the world, columns torso yaw,
    pitch (by finite differences of :func:`cograsp.robot.kinematics.fk_chest`), then arm."""
    T_w_ab = kin.fk_chest(q_torso)
    T_ab, J_arm = arm_jacobian(q_arm, side)
    T = T_w_ab @ T_ab
    R = T_w_ab[:3, :3]
    J = np.empty((6, 9))
    J[:3, 2:] = R @ J_arm[:3]
    J[3:, 2:] = R @ J_arm[3:]
    for i in range(2):
        dq = np.zeros(2)
        dq[i] = TORSO_FD_STEP_RAD
        Ti = kin.fk_chest(q_torso + dq) @ T_ab
        J[:3, i] = (Ti[:3, 3] - T[:3, 3]) / TORSO_FD_STEP_RAD
        J[3:, i] = orientation_error(T[:3, :3], Ti[:3, :3]) / TORSO_FD_STEP_RAD
    return T, J


def move_tool_with_torso(
    q_arm: FloatArray,
    q_torso: FloatArray,
    T_world_target: FloatArray,
    limits: JointLimits,
    torso_limits: JointLimits,
    side: kin.Side = "right",
    iterations: int = 50,
    damping: float = 0.02,
    tol: float = 1e-4,
    orientation_weight: float = 0.3,
    torso_cost: float = 1.0,
) -> tuple[FloatArray, FloatArray]:
    """(q_arm (7,), q_torso (2,)) [rad] that bring the tool toward a world pose: damped least
    squares over torso yaw, pitch and the seven arm joints.

    As :func:`move_tool` with two more columns; the joint step minimises
    sum(w_i dq_i^2) + |J dq - e|^2 / lambda^2 with w = torso_cost for the torso joints and 1
    for the arm's (weighted least norm: dq = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 e), so a
    torso_cost above 1 leaves as much of the motion as it can to the arm. Stays within both
    limit profiles; returns the best angles found even when the target is out of reach.
    """
    q = np.concatenate([torso_limits.clip(np.asarray(q_torso, dtype=float)),
                        limits.clip(np.asarray(q_arm, dtype=float))])
    lo = np.concatenate([torso_limits.lower, limits.lower])
    hi = np.concatenate([torso_limits.upper, limits.upper])
    w_inv = np.ones(9)
    w_inv[:2] = 1.0 / torso_cost
    q = _damped_least_squares(
        q, lo, hi, lambda q: _world_jacobian(q[2:], q[:2], side), T_world_target,
        iterations, damping, tol, orientation_weight, w_inv,
    )
    return q[2:], q[:2]
