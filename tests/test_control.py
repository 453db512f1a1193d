"""Joint control with gravity compensation (eq. 3.2), the hand (eq. 3.3) and the limiter."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.robot.control import GRASP_TORQUE, HandController, HandMode, JointPID, PIDGains
from cograsp.robot.interface import HandCommand
from cograsp.robot.limits import CommandLimiter, arm_limits
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import World, WorldConfig

POSES_DEG = {
    "home": None,
    "reach_forward": (60.0, 15.0, 0.0, 60.0, 0.0, 0.0, 0.0),
    "raised_side": (10.0, 70.0, 30.0, 90.0, 40.0, 20.0, -20.0),
    "over_table": (45.0, 30.0, -40.0, 100.0, -60.0, -30.0, 30.0),
}


@pytest.mark.parametrize("pose", sorted(POSES_DEG))
def test_gravity_compensation_holds_pose(pose: str) -> None:
    """Holding a pose for 3 s drifts under 1 deg on every arm joint (gravity compensated)."""
    world = World(WorldConfig())
    if POSES_DEG[pose] is not None:
        q = np.deg2rad(POSES_DEG[pose])
        for side in ("right", "left"):
            world.data.qpos[world.arms[side].qpos] = q
        import mujoco

        mujoco.mj_forward(world.model, world.data)
    robot = SimRobot(world)
    start = {s: world.data.qpos[world.arms[s].qpos].copy() for s in ("right", "left")}
    robot.run(3.0)
    for side in ("right", "left"):
        drift = np.abs(world.data.qpos[world.arms[side].qpos] - start[side])
        assert np.rad2deg(drift).max() < 1.0


def test_without_gravity_term_the_arm_sags() -> None:
    """The same PD without G sags by more than 1 deg: the gravity test can fail."""
    world = World(WorldConfig())
    robot = SimRobot(world)
    q0 = world.data.qpos[world.arms["right"].qpos].copy()
    # Zero the integral and gravity terms: a plain PD.
    g = robot.pid.gains
    robot.pid = JointPID(PIDGains(K=g.K, D=g.D, I=(0.0,) * len(g.K)))
    robot_tick = robot.tick

    def tick_without_gravity() -> None:
        saved = world.data.qfrc_bias.copy()
        world.data.qfrc_bias[:] = 0.0
        robot_tick()
        world.data.qfrc_bias[:] = saved

    for _ in range(1500):
        tick_without_gravity()
        world.step(1)
    assert np.rad2deg(np.abs(world.data.qpos[world.arms["right"].qpos] - q0)).max() > 1.0


def test_slew_rate_limits_commanded_speed() -> None:
    """A step command moves the held target by at most 30 deg/s (Table 3.1)."""
    lim = CommandLimiter(arm_limits(), rate=np.deg2rad(30.0))
    lim.reset(np.zeros(7))
    out = lim.step(np.full(7, 3.0), dt=0.1)
    assert np.allclose(
        np.abs(out), np.minimum(np.deg2rad(3.0), np.abs(arm_limits().clip(np.full(7, 3.0))))
    )


def test_limiter_never_exceeds_limits_whatever_the_input() -> None:
    """Huge, NaN and infinite commands never take the target outside the profile."""
    lims = arm_limits()
    lim = CommandLimiter(lims, rate=np.deg2rad(30.0))
    rng = np.random.default_rng(0)
    for _ in range(2000):
        cmd = rng.normal(0, 50, 7)
        cmd[rng.random(7) < 0.2] = np.nan
        cmd[rng.random(7) < 0.1] = np.inf
        out = lim.step(cmd, dt=0.033)
        assert np.all(np.isfinite(out)) and lims.contains(out)


def test_nan_command_holds_previous_goal() -> None:
    """A NaN joint in an arm command keeps that joint's previous goal."""
    world = World(WorldConfig())
    robot = SimRobot(world)
    before = robot.goal_of("right")
    robot.set_arm_target("right", np.array([np.nan, 0.3, np.nan, 1.0, 0.0, 0.0, 0.0]))
    after = robot.goal_of("right")
    assert after[0] == before[0] and after[2] == before[2] and after[1] == 0.3


def test_hand_torque_mode_applies_grasp_torque_and_holds_thumb() -> None:
    """Closing drives J1-J4 at 120 mNm (+G) and keeps J0 at its preshape angle."""
    hand = HandController()
    hand.preshape(np.array([1.2, 0, 0, 0, 0]))
    hand.close(np.array([1.2, 0, 0, 0, 0]))
    tau = hand.torque(np.array([1.1, 2, 2, 2, 2]), np.zeros(5), np.zeros(5))
    assert hand.mode is HandMode.TORQUE
    assert np.allclose(tau[1:], GRASP_TORQUE) and tau[0] > 0


def test_hand_closes_and_opens_in_simulation() -> None:
    """In free air the fingers curl under torque control and return to 0 when opened."""
    world = World(WorldConfig())
    robot = SimRobot(world)
    robot.command_hand("right", HandCommand.CLOSE)
    robot.run(1.0)
    closed, _ = world.hand_actuator_state("right")
    robot.command_hand("right", HandCommand.OPEN)
    robot.run(1.5)
    opened, _ = world.hand_actuator_state("right")
    assert np.all(closed[2:] > 2.0)  # tendon travel [rad of the motor shaft]
    assert np.all(np.abs(opened[1:]) < 0.3)
