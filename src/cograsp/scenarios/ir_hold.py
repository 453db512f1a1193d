"""The autonomous IR trial with the holding assistance (issue 19, ``assistance="holds"``).

:func:`run_holding` replaces the literal auto-close of :func:`cograsp.scenarios.ir.
_run_assistance`: the assistance of :mod:`cograsp.stations.ir_arbiter` moves the hand (its
own auto-close off), an :class:`~cograsp.grasping.hold_assist.ExtentTracker` decides when the
hand is placed, the hand takes the preshape of the grasp the extent asks for, is shifted onto
the thumb's opposition line (``HoldConfig.shifts``) and closes, and
:func:`~cograsp.grasping.hold_assist.check_hold` judges it before the person lets go; a hand
that will not hold re-opens and closes again where it is with the other grasp and the next
shift (``HoldConfig.retry_from="here"``); with ``"backoff"`` or ``"start"`` it backs off and
the assistance goes on (from where the hand now is: :meth:`IRArbiter.resync`); at most
``HoldConfig.max_retries`` times. The lift and the grasp check are the caller's, as before.

The placing moves (the shift, the back-off) follow the straight line (:func:`_move_tool`,
round 4), and an attempt whose hand the assistance drives farther than MAX_ATTEMPT_TRAVEL_M
from its start ends there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cograsp.grasping.hold_assist import (
    GRASPS,
    ExtentTracker,
    GraspKind,
    HoldCheck,
    HoldConfig,
    check_hold,
    grasp_for_extent,
    other_grasp,
)
from cograsp.robot.interface import HandCommand
from cograsp.scenarios.ir_table import PLACE_CLEARANCE_M, hand_drop_below_tool
from cograsp.sim.grasp_check import GraspMonitor
from cograsp.sim.person.operator import FRAME_RATE_HZ
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import TABLE_TOP_Z
from cograsp.stations.ir_arbiter import IRArbiter
from cograsp.stations.messages import OperatorCommand
from cograsp.stations.robot_station import RobotStation

__all__ = ["HoldOutcome", "run_holding"]

FloatArray = NDArray[np.float64]

PLACE_SPEED_FRACTION = 0.3
"""The placing moves' peak joint speeds, as a fraction of the slew rates (design choice: a
slow move, as the assistance's own, so that a touch stops it in time)."""
CART_STEP_M = 0.005
"""A placing move (the shift before the close, the back-off) is solved as IK poses this far
apart [m] along its straight line (round 4; before, one IK solve of the end pose, whose
joint-space path left the line: the 2 cm shift and the 4 cm back-off asked 20-68 deg of
J2-J4 where the arm alone could not reach and the torso's solution was on another branch,
and on the table the hand swept through the object or never made the shift). Dev split,
78 trials, holding assistance: one solve 49 (30/19), 2.5 mm 54, **5 mm 57 (30/27)**, 1 cm
57 ..."""
MAX_STEP_JOINT_RAD = math.radians(5.0)
"""... each within this much of the previous pose in every arm and torso joint: a bigger step
is the IK jumping to another branch, and the move ends before it (a 5 mm step of the tool
needs about 1 deg at the arm's 0.3-0.6 m lever). Dev split, 78 trials: 2.5 deg 57, **5 deg
57**, 10 deg 53."""
REACH_TOL_M = 0.001
"""... and reached within this [m] (the damped least squares returns its best try; design
choice, not tuned)."""
MAX_ATTEMPT_TRAVEL_M = 0.15
"""An attempt ends (not closed) when the assistance has driven the tool farther than this [m]
from where the attempt began: twice the start's 7.5 cm depth (START_DEPTH_M). Round 3 saw
30-45 cm runaways after a back-off (the sensors looking past the object at the table, or
past a thin object); on the dev split the held trials' tool went at most 6.3 cm, a runaway
56 cm (blob998 on the table, before the straight-line moves). Dev, 78 trials: 10 cm, 15 cm,
20 cm and none all 57 (a guard against sweeping the table, not a tuned setting)."""
TRAVEL_SLACK_M = 0.01
"""A placing move stops when the tool is farther than this [m] from its straight line (a
guard: for the 2-4 cm moves the joint path between the chain's ends stays within a few mm of
it; tests/test_hold_moves.py)."""


@dataclass(frozen=True)
class HoldOutcome:
    """What the holding assistance did: closed (and the check passed on the last attempt or
    the retries ran out with the hand closed), attempts, the grasp of the last attempt, the
    extent seen, the last check, and the time [s] the last close began (from t0)."""

    closed: bool
    attempts: int
    grasp: GraspKind | None
    extent: str
    check: HoldCheck | None
    closed_at_s: float | None
    max_travel_m: float = 0.0
    """The farthest [m] the tool went from an attempt's start while the assistance drove it."""
    ran_away: bool = False
    """An attempt ended because the tool went farther than MAX_ATTEMPT_TRAVEL_M."""


def _hand_check(robot: SimRobot, body: str, config: HoldConfig) -> HoldCheck:
    w = robot.world
    pos, _ = w.hand_actuator_state("right")
    return check_hold(w.hand_contact_bodies("right", body), w.hand_object_force("right", body),
                      float(np.mean(pos[2:5])), config)


def _chain_goal(robot: SimRobot, T0: FloatArray, T: FloatArray
                ) -> tuple[FloatArray, FloatArray, float] | None:
    """Joint goal (q_arm (7,), q_torso (2,) [rad]) for the straight tool move T0 -> T (4, 4,
    world), orientation kept, and the length [m] of it that can be followed: IK poses every
    CART_STEP_M along the line, each from the previous one, as the IR arbiter's ``_follow``
    does it (the analytic IK's nearest solution with the torso held, thesis 2.2.2; damped
    least squares on the arm's branch where that one jumps; where the arm alone cannot
    reach, the whole-body DLS with the torso, TORSO_COST). The move is cut at the first pose
    not reached within REACH_TOL_M or needing more than MAX_STEP_JOINT_RAD of any joint.
    None if not even the first step can be followed."""
    from cograsp.errors import IKInfeasible
    from cograsp.robot.cartesian import move_tool, move_tool_with_torso
    from cograsp.robot.ik import pose_error, solve_arm
    from cograsp.robot.kinematics import fk_arm, fk_chest
    from cograsp.robot.limits import torso_limits
    from cograsp.stations.ir_arbiter import TORSO_COST

    st = robot.state()
    q_arm = np.asarray(st.q_arm["right"], dtype=float).copy()
    q_torso = np.asarray(st.q_torso, dtype=float).copy()
    dist = float(np.linalg.norm(T[:3, 3] - T0[:3, 3]))
    n = max(1, math.ceil(dist / CART_STEP_M))
    reached: tuple[FloatArray, FloatArray, float] | None = None

    def ok(qa: FloatArray, qt: FloatArray, Ti: FloatArray) -> bool:
        pos_err, _ = pose_error(fk_chest(qt) @ fk_arm(qa, "right"), Ti)
        jump = max(float(np.max(np.abs(qa - q_arm))), float(np.max(np.abs(qt - q_torso))))
        return pos_err <= REACH_TOL_M and jump <= MAX_STEP_JOINT_RAD

    for i in range(1, n + 1):
        Ti = T.copy()
        Ti[:3, 3] = T0[:3, 3] + (T[:3, 3] - T0[:3, 3]) * (i / n)
        Ta = np.asarray(np.linalg.solve(fk_chest(q_torso), Ti), dtype=np.float64)
        qt = q_torso
        try:
            qa = np.asarray(solve_arm(Ta, q_arm, robot.limits, "right").q, dtype=float)
            analytic = ok(qa, qt, Ti)
        except IKInfeasible:
            analytic = False
        if not analytic:
            qa = move_tool(q_arm, Ta, robot.limits, "right")
        if not ok(qa, qt, Ti):
            qa, qt = move_tool_with_torso(q_arm, q_torso, Ti, robot.limits, torso_limits(),
                                          "right", torso_cost=TORSO_COST)
        if not ok(qa, qt, Ti):
            break
        q_arm, q_torso = qa, qt
        reached = (q_arm, q_torso, dist * i / n)
    return reached


def _move_time(robot: SimRobot, q_arm: FloatArray, q_torso: FloatArray, length: float,
               speed_m_s: float) -> float:
    """Time budget [s] of a placing move of ``length`` [m] to ``q_arm`` (7,), ``q_torso`` (2,):
    the longest of length / speed_m_s and the slew-limited minimum-jerk moves' own durations
    at PLACE_SPEED_FRACTION, plus 1 s to settle (round 3's budget, length / speed + 1 s, cut
    the 4 cm back-off at 2.9 cm: that move takes 2.9 s)."""
    from cograsp.robot.limits import TORSO_SLEW_RATE_DEG_S
    from cograsp.robot.trajectory import MinJerkTrajectory

    arm = MinJerkTrajectory.with_speed_limit(robot.goal_of("right"), q_arm,
                                             PLACE_SPEED_FRACTION * robot.slew_rate)
    torso = MinJerkTrajectory.with_speed_limit(
        robot.goal_of("torso"), q_torso,
        PLACE_SPEED_FRACTION * math.radians(TORSO_SLEW_RATE_DEG_S))
    return max(length / speed_m_s, arm.duration_s, torso.duration_s) + 1.0


def _move_tool(robot: SimRobot, offset_tool: FloatArray, speed_m_s: float,
               monitor: GraspMonitor, stop: Callable[[], bool] | None = None) -> bool:
    """Move the tool by ``offset_tool`` (3,) [m, tool frame], orientation kept, along the
    straight line (:func:`_chain_goal`: as far as the IK can follow it without a jump) on
    the minimum-jerk path of :meth:`SimRobot.move_arm` at about ``speed_m_s``; the move stops
    if the tool strays more than TRAVEL_SLACK_M from the line. The hand's lowest point
    (:func:`~cograsp.scenarios.ir_table.hand_drop_below_tool`, at the hand's orientation) is
    never lowered nearer the table than PLACE_CLEARANCE_M (a shift along x_tool is cut
    short). False if nothing of it can be followed (nothing moves), if it was cut short, or
    ``stop``."""
    T0 = robot.world.tool_pose("right")
    T = T0.copy()
    T[:3, 3] = T0[:3, 3] + T0[:3, :3] @ offset_tool
    low = TABLE_TOP_Z + PLACE_CLEARANCE_M + hand_drop_below_tool(T0[:3, :3])
    if T[2, 3] < low:
        T[2, 3] = min(T0[2, 3], low)
    dist = float(np.linalg.norm(T[:3, 3] - T0[:3, 3]))
    if dist < 1e-4:
        return True
    goal = _chain_goal(robot, T0, T)
    if goal is None:
        return False
    q_arm, q_torso, length = goal
    p0 = T0[:3, 3].copy()
    torso_moves = bool(np.any(np.abs(q_torso - robot.state().q_torso) > 1e-9))

    p1 = p0 + (T[:3, 3] - p0) * (length / dist)

    def strayed() -> bool:
        p = robot.world.tool_pose("right")[:3, 3]
        u = float(np.clip((p - p0) @ (p1 - p0) / max(length, 1e-9) ** 2, 0.0, 1.0))
        off = float(np.linalg.norm(p - (p0 + u * (p1 - p0))))
        return off > TRAVEL_SLACK_M or (stop is not None and stop())

    done = robot.move_arm("right", q_arm, _move_time(robot, q_arm, q_torso, length, speed_m_s),
                          monitor.observe, q_torso=q_torso if torso_moves else None,
                          speed_fraction=PLACE_SPEED_FRACTION, stop=strayed)
    return done and length >= dist - 1e-9


def _place_hand(robot: SimRobot, body: str, shift: tuple[float, float], config: HoldConfig,
                monitor: GraspMonitor) -> None:
    """Before a close: shift the hand by ``shift`` = (along x_tool, along z_tool) [m], then
    move it in along the palm normal (+y_tool) until the object presses on it (``touch_n``)
    or ``move_in_m``."""
    c = config
    _move_tool(robot, np.array([shift[0], 0.0, shift[1]]), c.move_in_speed_m_s, monitor)
    if c.move_in_m > 0.0:
        w = robot.world
        _move_tool(robot, np.array([0.0, c.move_in_m, 0.0]), c.move_in_speed_m_s, monitor,
                   stop=lambda: w.hand_object_force("right", body) > c.touch_n)


def _release(robot: SimRobot, config: HoldConfig, next_preshape: FloatArray) -> None:
    """Re-open a hand that will not hold (HoldConfig.release) for ``reopen_s``."""
    if config.release == "open":
        robot.command_hand("right", HandCommand.OPEN)
    else:
        robot.command_hand("right", HandCommand.PRESHAPE,
                           GRASPS["power"] if config.release == "power" else next_preshape)
    robot.run(config.reopen_s)


def run_holding(robot: SimRobot, station: RobotStation, body: str, monitor: GraspMonitor,
                config: HoldConfig | None = None) -> tuple[HoldOutcome, float]:
    """Run the assistance until a grasp holds or the attempts are spent; (outcome, t0 [s])."""
    c = config or HoldConfig()
    arbiter = station.arbiter
    assert isinstance(arbiter, IRArbiter)
    tracker = ExtentTracker(c, arbiter.config.l2_m)
    dt_frame = 1.0 / FRAME_RATE_HZ
    world = robot.world
    t0 = world.time
    frame = 0
    attempts = 0
    kind: GraspKind | None = None
    check: HoldCheck | None = None
    closed_at: float | None = None
    t_attempt = t0
    p_start = world.tool_pose("right")[:3, 3].copy()
    p_attempt = p_start.copy()
    max_travel = 0.0
    regrasp = False

    def observe_every_10(k: int) -> None:
        if (k + 1) % 10 == 0:
            monitor.observe()

    while attempts <= c.max_retries:
        if not regrasp:
            station.receive(OperatorCommand(world.time, frame), world.time)
            station.tick(world.time)
            frame += 1
            robot.run_until(t0 + frame * dt_frame, observe_every_10)
            out = arbiter.last_output
            if out is not None:
                speed = math.sqrt(sum(v * v for v in out.ir_velocity_s))
                touching = world.hand_object_force("right", body) > c.touch_n
                tracker.update(arbiter.sensors.last_readings, speed, dt_frame,  # type: ignore[union-attr]
                               touching)
            travel = float(np.linalg.norm(world.tool_pose("right")[:3, 3] - p_attempt))
            max_travel = max(max_travel, travel)
            if travel > MAX_ATTEMPT_TRAVEL_M:
                # The assistance is driving the hand away from where the object was seen: stop
                # it there (the arm holds its goal) rather than let it sweep the table.
                robot.set_arm_target("right", robot.state().q_arm["right"])
                return HoldOutcome(False, attempts, kind, tracker.extent, check, closed_at,
                                   max_travel, True), t0
            if not tracker.ready:
                if world.time - t_attempt > c.timeout_s:
                    break
                continue
        regrasp = False
        kind = grasp_for_extent(tracker.extent) if kind is None else other_grasp(kind)
        attempts += 1
        robot.command_hand("right", HandCommand.PRESHAPE, GRASPS[kind])
        robot.run(0.3)
        _place_hand(robot, body, c.shifts[min(attempts - 1, len(c.shifts) - 1)], c, monitor)
        closed_at = world.time - t0
        robot.command_hand("right", HandCommand.CLOSE)
        robot.run(c.close_s)
        check = _hand_check(robot, body, c)
        if check.holds or attempts > c.max_retries:
            return HoldOutcome(True, attempts, kind, tracker.extent, check, closed_at,
                               max_travel), t0
        _release(robot, c, GRASPS[other_grasp(kind)])
        if c.retry_from == "here":
            # Close again from where the hand is, with the other grasp and the next shift, at
            # once: the assistance's goal (before the placing moves) is not stepped from.
            regrasp = True
            continue
        # Back off so that the sensors see the object again (nearer than l1 = 4 cm they read
        # nothing), and let the assistance place the hand anew.
        T_now = world.tool_pose("right")
        back = (np.array([0.0, -c.backoff_m, 0.0]) if c.retry_from == "backoff"
                else T_now[:3, :3].T @ (p_start - T_now[:3, 3]))
        _move_tool(robot, back, c.move_in_speed_m_s, monitor)
        robot.command_hand("right", HandCommand.PRESHAPE, GRASPS[other_grasp(kind)])
        arbiter.resync(station)  # the assistance goes on from where the hand now is
        frame = int(round((world.time - t0) / dt_frame))
        tracker.reset()
        t_attempt = world.time
        p_attempt = world.tool_pose("right")[:3, 3].copy()
    return HoldOutcome(False, attempts, kind, tracker.extent, check, closed_at, max_travel), t0
