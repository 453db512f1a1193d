"""What every scenario returns, and the motions they share."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import IKInfeasible
from cograsp.robot import kinematics as kin
from cograsp.robot.cartesian import move_tool
from cograsp.sim.grasp_check import GraspMonitor
from cograsp.sim.robot import SimRobot

__all__ = ["TrialResult", "TrajectoryLog", "move_arm", "shoulder_position", "solve_tool_pose"]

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
    q_torso: FloatArray,
    seeds: list[FloatArray],
    robot: SimRobot,
    side: kin.Side = "right",
    pos_tol: float = 2e-3,
    rot_tol: float = np.deg2rad(2.0),
) -> FloatArray:
    """Arm angles (7,) reaching a world tool pose with the torso at q_torso, or IKInfeasible."""
    T_armbase = np.linalg.solve(kin.fk_chest(q_torso), T_world_tool)
    best, best_err = None, np.inf
    from cograsp.robot.cartesian import orientation_error

    for seed in seeds:
        q = move_tool(seed, T_armbase, robot.limits, side, iterations=200)
        T = kin.fk_arm(q, side)
        e_p = float(np.linalg.norm(T[:3, 3] - T_armbase[:3, 3]))
        e_r = float(np.linalg.norm(orientation_error(T[:3, :3], T_armbase[:3, :3])))
        if e_p < pos_tol and e_r < rot_tol:
            return q
        if e_p + 0.1 * e_r < best_err:
            best, best_err = q, e_p + 0.1 * e_r
    raise IKInfeasible(
        f"no arm configuration within the {robot.profile!r} limits reaches the tool pose "
        f"{np.round(T_world_tool[:3, 3], 3).tolist()} (best error {best_err:.3f}); move the "
        "object closer or let the torso help"
    )


def move_arm(
    robot: SimRobot,
    side: kin.Side,
    q_goal: FloatArray,
    timeout_s: float,
    monitor: GraspMonitor | None = None,
    log: TrajectoryLog | None = None,
) -> bool:
    """:meth:`SimRobot.move_arm` with a grasp monitor and a tool log observing every 20 ms."""

    def observe() -> None:
        if monitor is not None:
            monitor.observe()
        if log is not None:
            log.sample(robot, side)

    return robot.move_arm(side, q_goal, timeout_s, observe)
