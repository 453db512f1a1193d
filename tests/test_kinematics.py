"""DH forward kinematics against the MuJoCo model built from it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cograsp.robot import kinematics as kin
from cograsp.robot.limits import arm_limits, torso_limits
from cograsp.sim.world import World, WorldConfig


@pytest.fixture(scope="module")
def world() -> World:
    return World(WorldConfig())


def _angle_between(R1: np.ndarray, R2: np.ndarray) -> float:
    c = (np.trace(R1.T @ R2) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


@pytest.mark.parametrize("side", ["right", "left"])
def test_dh_fk_matches_mujoco_tool_frame(world: World, side: str) -> None:
    """DH FK equals MuJoCo's tool site within 1 mm and 0.5 deg over random configurations."""
    rng = np.random.default_rng(1)
    al, tl = arm_limits(), torso_limits()
    m, d = world.model, world.data
    idx = world.arms[side]
    worst_p, worst_r = 0.0, 0.0
    for _ in range(200):
        q = rng.uniform(al.lower, al.upper)
        qt = rng.uniform(tl.lower, tl.upper)
        d.qpos[:] = m.qpos0
        d.qpos[idx.qpos] = q
        d.qpos[world.torso_qpos] = (qt[0], qt[1], qt[1])
        mujoco.mj_kinematics(m, d)
        T_dh = kin.fk_tool_world(qt, q, side)  # type: ignore[arg-type]
        T_mj = world.tool_pose(side)  # type: ignore[arg-type]
        worst_p = max(worst_p, float(np.linalg.norm(T_dh[:3, 3] - T_mj[:3, 3])))
        worst_r = max(worst_r, _angle_between(T_dh[:3, :3], T_mj[:3, :3]))
    assert worst_p < 1e-3 and worst_r < 0.5


def test_left_arm_mirrors_right() -> None:
    """Equal joint angles give mirror-image tool positions (y -> -y) on the two arms."""
    rng = np.random.default_rng(2)
    M = np.diag([1.0, -1.0, 1.0])
    for _ in range(50):
        q = rng.uniform(-1.5, 1.5, 7)
        p_r = kin.fk_tool_world(np.zeros(2), q, "right")[:3, 3]
        p_l = kin.fk_tool_world(np.zeros(2), q, "left")[:3, 3]
        assert np.allclose(M @ p_r, p_l, atol=1e-12)


def test_zero_pose_hangs_down() -> None:
    """At q = 0 the tool lies straight below the shoulder by the arm's length."""
    T = kin.fk_arm(np.zeros(7))
    shoulder = kin.arm_frames(np.zeros(7))[0][:3, 3]
    length = 0.27857 + 0.27747 + 0.04414
    assert np.allclose(T[:3, 3] - shoulder, [0.00502, -0.03175, -length], atol=1e-3)


def test_positive_j0_swings_forward() -> None:
    """J0 > 0 moves the hand forward (+x): the convention the retargeting relies on."""
    x0 = kin.fk_arm(np.zeros(7))[0, 3]
    x1 = kin.fk_arm(np.deg2rad([30, 0, 0, 0, 0, 0, 0]))[0, 3]
    assert x1 > x0 + 0.2


def test_bad_shape_raises() -> None:
    """A joint vector of the wrong length is a ConfigError, not an IndexError."""
    from cograsp.errors import ConfigError

    with pytest.raises(ConfigError, match="shape"):
        kin.fk_arm(np.zeros(6))
