"""Damped least squares of the tool pose, arm alone and with the torso (cograsp.robot.cartesian)."""

from __future__ import annotations

import numpy as np
import pytest

from arm_poses import Q_SIDE, pose_beyond_reach
from cograsp.errors import IKInfeasible
from cograsp.robot.cartesian import move_tool_with_torso
from cograsp.robot.ik import pose_error, solve_arm
from cograsp.robot.kinematics import fk_arm, fk_chest
from cograsp.robot.limits import arm_limits, torso_limits


def test_whole_body_dls_reaches_what_the_arm_alone_cannot() -> None:
    """A pose 3 cm past the arm's reach: no arm solution, the torso-and-arm DLS reaches it."""
    T_ab = pose_beyond_reach(Q_SIDE, 0.03)
    with pytest.raises(IKInfeasible):
        solve_arm(T_ab, Q_SIDE, arm_limits(), "right")
    T_w = fk_chest(np.zeros(2)) @ T_ab
    q, qt = move_tool_with_torso(Q_SIDE, np.zeros(2), T_w, arm_limits(), torso_limits())
    pos, rot = pose_error(fk_chest(qt) @ fk_arm(q), T_w)
    assert pos < 1e-3 and rot < np.deg2rad(0.5)
    assert arm_limits().contains(q) and torso_limits().contains(qt)
    assert np.max(np.abs(qt)) > np.deg2rad(1.0)


def test_whole_body_jacobian_matches_finite_differences() -> None:
    """Every column of the torso-and-arm Jacobian (world frame) against central differences."""
    from cograsp.robot.cartesian import _world_jacobian, orientation_error

    qt = np.deg2rad([12.0, 8.0])
    T, J = _world_jacobian(Q_SIDE, qt, "right")
    h = 1e-5
    for i in range(9):
        x = np.concatenate([qt, Q_SIDE])
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        Tp = fk_chest(xp[:2]) @ fk_arm(xp[2:])
        Tm = fk_chest(xm[:2]) @ fk_arm(xm[2:])
        col = np.concatenate([(Tp[:3, 3] - Tm[:3, 3]) / (2 * h),
                              orientation_error(Tm[:3, :3], Tp[:3, :3]) / (2 * h)])
        assert np.allclose(J[:, i], col, atol=1e-6), i


def test_torso_cost_leaves_the_motion_to_the_arm_where_it_can() -> None:
    """Within reach, a high torso cost moves the torso less than a low one."""
    T_ab = fk_arm(Q_SIDE).copy()
    T_ab[:3, 3] += np.array([0.0, 0.0, 0.02])
    T_w = fk_chest(np.zeros(2)) @ T_ab
    _, qt_cheap = move_tool_with_torso(Q_SIDE, np.zeros(2), T_w, arm_limits(), torso_limits(),
                                       torso_cost=0.1)
    _, qt_dear = move_tool_with_torso(Q_SIDE, np.zeros(2), T_w, arm_limits(), torso_limits(),
                                      torso_cost=9.0)
    assert np.linalg.norm(qt_dear) < np.linalg.norm(qt_cheap)
