"""Forward kinematics of the Meka from its modified Denavit-Hartenberg tables.

Thesis Table 2.1 (first four rows of the right arm); the remaining rows, the tool frame and the
T2 torso are Meka Robotics' published A2R2/T2R2 parameters (shared/reference/meka-robot.md).

Convention (Craig 1989, "modified" DH), one row i per joint::

    T_{i-1,i} = Rx(alpha_i) Tx(a_i) Rz(theta_offset_i + q_i) Tz(d_i)

Frames:
- ``world``: the floor under the robot, x forward, y to the robot's left, z up; the torso
  base (``base``) stands BASE_HEIGHT above it with the same axes.
- ``chest``: the T2 torso's upper frame, re-oriented x forward, y left, z up; both arms' DH
  chains start there (row 0's d carries the chain out to the shoulder).
- ``tool``: row 7 of the arm table, 0.04414 m past the spherical wrist, z along the hand.

At q = 0 the arm hangs straight down; J0 > 0 swings it forward, J1 > 0 lifts it sideways
(outward), J3 > 0 bends the elbow forward; the left arm mirrors the right (ARM_JOINT_SIGN).

This module is the single source of the robot's geometry: the MJCF model is generated from it
(:mod:`cograsp.robot.model_builder`) and the analytic IK inverts it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError

__all__ = [
    "ARM_DH",
    "ARM_JOINTS",
    "ARM_JOINT_SIGN",
    "BASE_HEIGHT",
    "DHRow",
    "TORSO_DH",
    "TORSO_JOINTS",
    "Side",
    "T_chest_armbase",
    "arm_dh",
    "arm_frames",
    "chain",
    "dh_transform",
    "fk_arm",
    "fk_chest",
    "fk_tool_world",
]

Side = Literal["right", "left"]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DHRow:
    """One modified-DH row: lengths [m], angles [rad]."""

    a: float
    alpha: float
    d: float
    theta_offset: float


def _row(a: float, alpha_deg: float, d: float, offset_deg: float) -> DHRow:
    # Plain floats: numpy scalars make every scalar use of a row several times slower.
    return DHRow(float(a), math.radians(alpha_deg), float(d), math.radians(offset_deg))


ARM_JOINTS = ("j0", "j1", "j2", "j3", "j4", "j5", "j6")
"""Arm joint suffixes: shoulder flexion, abduction, humeral rotation, elbow, forearm roll,
wrist pitch, wrist yaw."""

# Right arm A2R2: rows 0-3 = thesis Table 2.1; rows 4-7 = Meka m3dynamatics A2R2 (meka-robot.md).
ARM_DH: tuple[DHRow, ...] = (
    _row(0.0, 90.0, 0.18465, -90.0),
    _row(0.0, 90.0, 0.0, 90.0),
    _row(0.03175, 90.0, 0.27857, 90.0),
    _row(-0.00502, 90.0, 0.0, 0.0),
    _row(0.0, -90.0, 0.27747, 0.0),
    _row(0.0, 90.0, 0.0, 90.0),
    _row(0.0, 90.0, 0.0, 90.0),
    _row(0.0, 90.0, 0.04414, 0.0),  # fixed tool (hand mount) frame
)

TORSO_JOINTS = ("j0", "j1", "j2")
"""Torso joint suffixes: yaw, pitch, slave pitch (coupled 1:1 to pitch)."""

# T2R2 torso, Meka m3dynamatics (meka-robot.md); the last row is the fixed chest frame.
TORSO_DH: tuple[DHRow, ...] = (
    _row(0.0, 0.0, 0.167875, 0.0),
    _row(0.0, -90.0, 0.0, 270.0),
    _row(0.1397, 0.0, 0.0, 0.0),
    _row(0.233738, 0.0, 0.0, 0.0),
)

BASE_HEIGHT = 0.62
"""Height [m] of the torso base above the floor. Not published; chosen so that the shoulders
stand at 1.16 m, a seated-adult shoulder height, above a 0.75 m table (see the model README)."""

# The torso DH chain ends with x up, y forward, z left; the arm chains start from an upright
# frame (x forward, y left, z up) at the same point.
T_chest_armbase: FloatArray = np.array(
    [[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


ARM_JOINT_SIGN: dict[str, FloatArray] = {
    "right": np.ones(7),
    # The left arm is the mirror image of the right: its DH geometry flips d0 and a2
    # (meka-robot.md), and the joints whose axes lie in the sagittal plane at q = 0 (J1, J2, J4,
    # J6: fore-aft or vertical axes) turn the other way, so that equal angles give mirrored
    # postures and both arms share one limit profile and one retargeting convention.
    "left": np.array([1.0, -1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
}


def arm_dh(side: Side) -> tuple[DHRow, ...]:
    """The arm's DH rows; the left arm mirrors the right (d0 and a2 change sign).

    The left arm's DH angle is theta_offset + ARM_JOINT_SIGN['left'][i] * q_i: use
    :func:`arm_frames` rather than :func:`chain` for arms.
    """
    if side == "right":
        return ARM_DH
    if side == "left":
        rows = list(ARM_DH)
        rows[0] = DHRow(rows[0].a, rows[0].alpha, -rows[0].d, rows[0].theta_offset)
        rows[2] = DHRow(-rows[2].a, rows[2].alpha, rows[2].d, rows[2].theta_offset)
        return tuple(rows)
    raise ConfigError(f"side must be 'right' or 'left', got {side!r}")


def dh_transform(row: DHRow, q: float) -> FloatArray:
    """Homogeneous transform (4, 4) of one modified-DH row at joint angle q [rad]."""
    ca, sa = np.cos(row.alpha), np.sin(row.alpha)
    th = row.theta_offset + q
    ct, st = np.cos(th), np.sin(th)
    # Rx(alpha) Tx(a) Rz(theta) Tz(d), multiplied out.
    return np.array(
        [
            [ct, -st, 0.0, row.a],
            [st * ca, ct * ca, -sa, -sa * row.d],
            [st * sa, ct * sa, ca, ca * row.d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def chain(rows: tuple[DHRow, ...], q: FloatArray) -> list[FloatArray]:
    """Frames of a DH chain: element i is T_0_{i+1}, the frame after row i.

    ``q`` has one angle [rad] per row; rows past ``len(q)`` are fixed (q = 0).
    """
    q = np.asarray(q, dtype=float)
    T = np.eye(4)
    frames = []
    for i, row in enumerate(rows):
        T = T @ dh_transform(row, float(q[i]) if i < q.size else 0.0)
        frames.append(T)
    return frames


def arm_frames(q_arm: FloatArray, side: Side = "right") -> list[FloatArray]:
    """Frames T_armbase_{i+1} (4, 4) after each arm row (element 7 is the tool frame).

    The axis of joint i, in the arm base frame, is ARM_JOINT_SIGN[side][i] * frames[i][:3, 2].
    """
    q_arm = np.asarray(q_arm, dtype=float)
    if q_arm.shape != (7,):
        raise ConfigError(f"q_arm must have shape (7,), got {q_arm.shape}")
    return chain(arm_dh(side), ARM_JOINT_SIGN[side] * q_arm)


def fk_arm(q_arm: FloatArray, side: Side = "right") -> FloatArray:
    """T_armbase_tool (4, 4): tool frame in the arm's base (upright chest) frame.

    q_arm: (7,) [rad], joints J0..J6.
    """
    return arm_frames(q_arm, side)[-1]


def fk_chest(q_torso: FloatArray) -> FloatArray:
    """T_world_armbase (4, 4): the arms' upright base frame in the world (floor) frame.

    The world frame lies on the floor under the torso base, axes as the base frame's.

    q_torso: (2,) [rad], yaw and pitch; the slave pitch follows the pitch 1:1.
    """
    yaw, pitch = np.asarray(q_torso, dtype=float)
    T = chain(TORSO_DH, np.array([yaw, pitch, pitch, 0.0]))[-1]
    T_floor_base = np.eye(4)
    T_floor_base[2, 3] = BASE_HEIGHT
    return T_floor_base @ T @ T_chest_armbase


def fk_tool_world(q_torso: FloatArray, q_arm: FloatArray, side: Side = "right") -> FloatArray:
    """T_world_tool (4, 4): tool frame in the world (floor) frame, torso and arm together."""
    return fk_chest(q_torso) @ fk_arm(q_arm, side)
