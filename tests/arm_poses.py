"""Arm poses shared by the tests of the DLS follower (test_cartesian, test_ir_arbiter)."""

from __future__ import annotations

import numpy as np

from cograsp.robot.kinematics import arm_frames, fk_arm

Q_SIDE = np.deg2rad([29.7, 2.9, 43.6, 27.7, 50.3, -22.1, -39.3])
"""The right arm at the start of the autonomous IR side approach (fig-3.18)."""


def pose_beyond_reach(q: np.ndarray, extra_m: float) -> np.ndarray:
    """fk_arm(q) (right arm) moved extra_m [m] further from the shoulder along the
    shoulder-wrist line."""
    frames = arm_frames(q, "right")
    s, w = frames[1][:3, 3], frames[5][:3, 3]
    T = fk_arm(q).copy()
    T[:3, 3] += extra_m * (w - s) / np.linalg.norm(w - s)
    return T
