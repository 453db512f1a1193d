"""What every scenario returns, and the motions they share."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cograsp.robot import kinematics as kin
from cograsp.robot.ik import WholeBodyIKSolution, solve_arm, solve_with_torso
from cograsp.sim.grasp_check import GraspMonitor
from cograsp.sim.robot import SimRobot

__all__ = [
    "hold_wrist",
    "TrialResult",
    "TrajectoryLog",
    "move_arm",
    "shoulder_position",
    "solve_tool_pose",
]

FloatArray = NDArray[np.float64]


@dataclass
class TrajectoryLog:
    """Tool-frame positions over time (world frame), sampled by the scenario."""

    t: list[float] = field(default_factory=list)
    p_world_tool: list[list[float]] = field(default_factory=list)
    events: list[tuple[float, str]] = field(default_factory=list)

    def sample(self, robot: SimRobot, side: kin.Side = "right") -> None:
        self.t.append(robot.world.time)
        self.p_world_tool.append(robot.world.tool_pose(side)[:3, 3].tolist())

    def event(self, t: float, name: str) -> None:
        self.events.append((t, name))


@dataclass(frozen=True)
class TrialResult:
    """One trial of a scenario: the keys of DIR/summary.json and of experiment trials."""

    scenario: str
    object: str
    success: bool
    duration_s: float
    failure_reason: str | None
    seed: int
    details: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def shoulder_position(q_torso: FloatArray, side: kin.Side = "right") -> FloatArray:
    """World position (3,) of the shoulder (the J0/J1 axes' crossing)."""
    T = kin.fk_chest(q_torso) @ kin.arm_frames(np.zeros(7), side)[0]
    return T[:3, 3].copy()


def solve_tool_pose(
    T_world_tool: FloatArray,
    robot: SimRobot,
    side: kin.Side = "right",
    q_arm_seed: FloatArray | None = None,
    use_torso: bool = True,
) -> WholeBodyIKSolution:
    """Torso and arm angles reaching a world tool pose (thesis 2.2.2: the analytic IK with J2
    free, the torso bending and turning only when the arm alone cannot reach).

    Raises IKInfeasible when nothing within the robot's limit profile reaches the pose.
    """
    st = robot.state()
    q_arm = st.q_arm[side] if q_arm_seed is None else q_arm_seed
    if use_torso:
        return solve_with_torso(T_world_tool, st.q_torso, q_arm, robot.limits, side=side)
    T_armbase = np.linalg.solve(kin.fk_chest(st.q_torso), T_world_tool)
    arm = solve_arm(T_armbase, q_arm, robot.limits, side)
    return WholeBodyIKSolution(st.q_torso.copy(), arm.q, arm, 0.0)


def move_arm(
    robot: SimRobot,
    side: kin.Side,
    q_goal: FloatArray,
    timeout_s: float,
    monitor: GraspMonitor | None = None,
    log: TrajectoryLog | None = None,
    q_torso: FloatArray | None = None,
) -> bool:
    """:meth:`SimRobot.move_arm` with a grasp monitor and a tool log observing every 20 ms."""

    def observe() -> None:
        if monitor is not None:
            monitor.observe()
        if log is not None:
            log.sample(robot, side)

    return robot.move_arm(side, q_goal, timeout_s, observe, q_torso=q_torso)


def hold_wrist(robot: SimRobot, wrist_rad: FloatArray, side: kin.Side = "right") -> None:
    """Start an arm's wrist J4..J6 at the posture [rad] that teleoperation holds (the rest of
    the arm at home), and make the robot hold it."""
    import mujoco

    w = robot.world
    w.data.qpos[w.arms[side].qpos[4:]] = wrist_rad
    w.data.qvel[:] = 0.0
    mujoco.mj_forward(w.model, w.data)
    robot.hold_current()
