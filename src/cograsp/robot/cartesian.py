"""Cartesian motion of the tool by damped least squares on the DH chain.

Small tool-frame moves (the 10 cm lift of the grasp check, the increments of the IR assistance)
are resolved into joint motion with the arm's geometric Jacobian from
:mod:`cograsp.robot.kinematics`; large moves to a grasp pose use the analytic IK of
:mod:`cograsp.robot.ik` instead.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from cograsp.robot import kinematics as kin
from cograsp.robot.limits import JointLimits

__all__ = ["arm_jacobian", "move_tool", "orientation_error"]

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
    W = np.array([1.0, 1.0, 1.0, orientation_weight, orientation_weight, orientation_weight])
    lam2 = damping**2
    for _ in range(iterations):
        T, J = arm_jacobian(q, side)
        err = np.concatenate(
            [
                T_armbase_target[:3, 3] - T[:3, 3],
                orientation_error(T[:3, :3], T_armbase_target[:3, :3]),
            ]
        )
        if np.linalg.norm(err[:3]) < tol and np.linalg.norm(err[3:]) < 10 * tol:
            break
        Jw = J * W[:, None]
        dq = Jw.T @ np.linalg.solve(Jw @ Jw.T + lam2 * np.eye(6), err * W)
        q = limits.clip(q + dq)
    return q
