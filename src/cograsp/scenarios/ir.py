"""Scenario ``ir``: IR-assisted grasping of an unknown object (thesis 2.3, 3.4).

Two ways to run the assistance of :mod:`cograsp.stations.ir_arbiter`, both through the same
robot station, arbiter and grasp check:

- :func:`run_ir` (the registered scenario): a simulated operator
  (:mod:`cograsp.operator.human`) roughly drives the right hand toward the object, aiming at a
  pre-grasp region above it (the palm ``OPERATOR_ABOVE_TOP_M`` over the object's top, inside
  the sensors' 4-12 cm range); with the wrist held the palm faces down, so the sensors look
  down at the object's top. Once a sensor detects it, the assistance blends in (ratio r) and
  finds the edges; the hand closes automatically (or when the operator raises the left hand),
  and the grasp check lifts and judges. The operator does not close the hand themselves: in
  the thesis' assisted trials the closing is the auto-close or the left-hand override (3.4.2).
- :func:`run_ir_autonomous`: the thesis' entirely autonomous mode (3.4.3-3.4.6, r = 0): the
  hand is placed at a start pose near the object and the assistance alone moves it. The
  start pose is built by :func:`ir_start_pose` from an approach:

  * ``side`` (the thesis' experiments, Fig. 3.15-3.21: the sensors face a vertical surface of
    the object, "the surface facing the IR sensors"): palm normal +y_world toward the object,
    x_tool down (thumb on top), z_tool forward (+x_world). Sensor 1 is then 4.5 cm above
    sensor 2 and finds the object's top edge, sensor 3 4.5 cm ahead and finds its far edge;
    the fingers reach past the far edge and wrap it. A rotation of the object about the
    vertical tilts its face about x_tool: the assistance's roll (eq. 2.36, 2.38).
  * ``top`` (teleoperation's geometry): palm down, z_tool forward; sensor 1 finds the left
    edge of the top face, sensor 3 its far edge.

The whole loop runs at the stations' 30 Hz with 2 ms physics, the grasp monitor watching, as
:mod:`cograsp.scenarios.teleop`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

import cograsp.stations.ir_arbiter  # noqa: F401  (registers the "ir_assist" arbiter)
from cograsp.errors import ConfigError, IKInfeasible
from cograsp.grasping.catalog import get_object
from cograsp.grasping.ir_assist import IRAssistConfig
from cograsp.operator.human import FRAME_RATE_HZ, OperatorObservation, SimulatedOperator
from cograsp.operator.recording import RecordingWriter
from cograsp.robot.interface import HandCommand
from cograsp.robot.model_builder import IR_SPACING
from cograsp.scenarios import register_scenario
from cograsp.scenarios.common import TrajectoryLog, TrialResult, solve_tool_pose
from cograsp.sim.grasp_check import GraspMonitor, close_and_lift
from cograsp.sim.proximity import SimProximitySensors, sensor_origins_tool
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import TABLE_TOP_Z, ObjectMotion, ObjectPlacement, World, WorldConfig
from cograsp.stations.ir_arbiter import IRArbiter
from cograsp.stations.messages import OperatorCommand
from cograsp.stations.operator_station import OperatorStation
from cograsp.stations.robot_station import Mode, RobotStation, RobotStationConfig

__all__ = [
    "AUTONOMOUS_TIMEOUT_S",
    "IR_PLACEMENT",
    "IRAutonomousResult",
    "IRStart",
    "ir_start_pose",
    "run_ir",
    "run_ir_autonomous",
    "sensor_positions_world",
]

FloatArray = NDArray[np.float64]
Approach = Literal["side", "top"]

IR_PLACEMENT = (0.42, -0.25)
"""Object footprint centre [m, world] of the IR trials: in front of the right arm (as teleop)."""

AUTONOMOUS_TIMEOUT_S = 8.0
"""The autonomous assistance gets this long [s] to auto-close (design choice: the assistance
reaches its pre-grasp in ~1-3 s from a detection, see IRAssistConfig)."""

OPERATOR_TIMEOUT_S = 40.0
"""The operator gives up after this long [s] (as the teleop scenario)."""

OPERATOR_ABOVE_TOP_M = 0.09
"""The operator aims the palm surface this far [m] above the object's top (the brief: a rough
pre-grasp region 8-10 cm above, inside the sensors' 4-12 cm range)."""

OPERATOR_HOLD_S = 6.0
"""After reaching its goal region the operator holds still this long [s] before giving up
waiting for the auto-close and raising the left hand (the manual override, thesis 3.4.2)."""

START_DEPTH_M = 0.075
"""Autonomous start: sensor 2's optical origin this far [m] from the face it looks at
(inside [l1, l2] = [4, 12] cm, thesis 2.3.1)."""

START_EDGE_INSET_M = 0.01
"""Autonomous start: sensors 1 and 3 this far [m] inside the edges they are to find, so that
the assistance has to find them (design choice)."""

_TOOL_SENSORS = sensor_origins_tool()
"""Optical origins of sensors 1-3 in the tool frame [m] (rows; cograsp.sim.proximity's mount)."""
_TOOL_S2 = _TOOL_SENSORS[1]


@dataclass(frozen=True)
class IRStart:
    """A start pose of the autonomous mode: T_world_tool (4, 4) and the approach name."""

    T_world_tool: FloatArray
    approach: str


def _rotation(approach: Approach) -> FloatArray:
    """R_world_tool (3, 3) of an approach (columns x_tool, y_tool, z_tool in world)."""
    if approach == "side":
        x, y, z = (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)
    elif approach == "top":
        x, y, z = (0.0, -1.0, 0.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0)
    else:
        raise ConfigError(f"approach must be 'side' or 'top', got {approach!r}")
    return np.column_stack([x, y, z])


def sensor_positions_world(T_world_tool: FloatArray) -> FloatArray:
    """(3, 3) world positions [m] of the sensors' optical origins 1, 2, 3 (rows) for a tool pose."""
    return _TOOL_SENSORS @ T_world_tool[:3, :3].T + T_world_tool[:3, 3]


def ir_start_pose(
    object_name: str,
    p_world_object: FloatArray,
    approach: Approach = "side",
    depth_m: float = START_DEPTH_M,
    inset_m: float = START_EDGE_INSET_M,
    centred: bool = False,
) -> IRStart:
    """Where the autonomous trials place the hand for an object at its nominal position.

    Sensor 2's optical origin ``depth_m`` from the object's face, sensors 1 and 3 ``inset_m``
    inside the edges they must find (the top and far edges for ``side``, the left and far
    edges of the top face for ``top``); ``centred``: sensor 2 over the middle of the face
    instead (slim objects, which only one sensor sees). p_world_object: (3,) footprint
    centre [m] of the object at the position the map is centred on.
    """
    obj = get_object(object_name)
    R = _rotation(approach)
    p = np.asarray(p_world_object, dtype=float)
    half = _half_extents(object_name)
    top = p[2] + obj.height
    if centred:
        half = np.array([IR_SPACING, IR_SPACING]) + inset_m
    if approach == "side":
        # Face at y = p_y - half_y (toward -y); sensor 1 (4.5 cm above sensor 2) inside the top
        # edge, sensor 3 (4.5 cm ahead) inside the far edge.
        s2 = np.array([
            p[0] + half[0] - inset_m - IR_SPACING,
            p[1] - _half_extents(object_name)[1] - depth_m,
            top - inset_m - IR_SPACING,
        ])
    else:
        s2 = np.array([
            p[0] + half[0] - inset_m - IR_SPACING,
            p[1] + half[1] - inset_m - IR_SPACING,
            top + depth_m,
        ])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = s2 - R @ _TOOL_S2
    return IRStart(T, approach)


def _half_extents(object_name: str) -> FloatArray:
    """Half-extents (2,) [m] of the object's footprint along world x and y at yaw 0."""
    from cograsp.grasping.grasp_db import _footprint_radius

    obj = get_object(object_name)
    return np.array([
        _footprint_radius(obj, np.array([1.0, 0.0, 0.0])),
        _footprint_radius(obj, np.array([0.0, 1.0, 0.0])),
    ])


def _place_robot(robot: SimRobot, T_world_tool: FloatArray) -> None:
    """Put the right arm (and torso, if needed) at a tool pose at once, and hold it there."""
    sol = solve_tool_pose(T_world_tool, robot, "right")
    w = robot.world
    d = w.data
    d.qpos[w.torso_qpos[:2]] = sol.q_torso
    d.qpos[w.torso_qpos[2]] = sol.q_torso[1]  # the slave pitch follows the pitch
    d.qpos[w.arms["right"].qpos] = sol.q_arm
    d.qvel[:] = 0.0
    mujoco.mj_forward(w.model, d)
    robot.hold_current()


def _assist_config(ratio: float, orientation: bool, **overrides: Any) -> IRAssistConfig:
    return replace(IRAssistConfig(), ratio=ratio, orientation=orientation, **overrides)


def _hand_yaw_deg(T_world_tool: FloatArray, approach: str) -> float:
    """Yaw [deg] of the palm normal about the vertical (0 when it is +y_world for ``side``)."""
    y = T_world_tool[:3, 1]
    if approach == "side":
        return float(np.rad2deg(math.atan2(-y[0], y[1])))
    z = T_world_tool[:3, 2]
    return float(np.rad2deg(math.atan2(z[1], z[0])))


@dataclass
class IRAutonomousResult:
    """What :func:`run_ir_autonomous` returns besides the trial result: the arbiter (trace,
    events), the world, and per-cycle samples of sensor 3's and the object's positions."""

    result: TrialResult
    world: World
    log: TrajectoryLog
    arbiter: IRArbiter
    t: list[float] = field(default_factory=list)
    p_sensor3: list[list[float]] = field(default_factory=list)
    p_object: list[list[float]] = field(default_factory=list)


def run_ir_autonomous(
    object_name: str = "can",
    seed: int = 0,
    dx: float = 0.0,
    dy: float = 0.0,
    yaw: float = 0.0,
    approach: Approach = "side",
    orientation: bool = False,
    ratio: float = 0.0,
    base: tuple[float, float] = IR_PLACEMENT,
    motion: ObjectMotion | None = None,
    duration_s: float | None = None,
    lift: bool = True,
    record: bool = False,
    hand: str = "preshape",
    centred: bool = False,
    auto_close: bool = True,
) -> IRAutonomousResult:
    """One trial of the autonomous IR assistance (thesis 3.4.3-3.4.6).

    The hand starts at :func:`ir_start_pose` for the object at ``base`` (fixed sensors); the
    object is placed at base + (dx, dy) [m] with ``yaw`` [rad]. With ``motion`` the object is
    moved kinematically (the tracking experiment) for ``duration_s`` and no grasp is made.
    The seed drives the sensor noise and timing only. hand: "preshape" (thumb opposed, the
    grasp) or "open"; centred: see :func:`ir_start_pose`; auto_close: the 3.4.2 rule.
    """
    wall = time.perf_counter()
    rng = np.random.default_rng(seed)
    place = ObjectPlacement(object_name, base[0] + dx, base[1] + dy, yaw)
    world = World(WorldConfig(objects=(place,)))
    robot = SimRobot(world)
    robot.command_hand("right", HandCommand.PRESHAPE if hand == "preshape" else HandCommand.OPEN)
    p_nominal = np.array([base[0], base[1], TABLE_TOP_Z])
    start = ir_start_pose(object_name, p_nominal, approach, centred=centred)
    log = TrajectoryLog()
    sensors = SimProximitySensors(world, np.random.default_rng(rng.integers(2**32)))
    arbiter_args: dict[str, Any] = {
        "sensors": sensors,
        "config": _assist_config(ratio, orientation, auto_close=auto_close),
        "autonomous": True,
        "record": record,
    }
    try:
        _place_robot(robot, start.T_world_tool)
    except IKInfeasible as exc:
        station = RobotStation(robot, RobotStationConfig(arbiter="ir_assist",
                                                         arbiter_args=arbiter_args))
        res = TrialResult("ir_autonomous", object_name, False, 0.0, "unreachable", seed,
                          {"message": str(exc)})
        return IRAutonomousResult(res, world, log, station.arbiter)  # type: ignore[arg-type]
    if motion is not None:
        world.set_object_motion(place.body_name, motion)
    robot.run(0.1)  # settle the object and the controllers
    station = RobotStation(robot, RobotStationConfig(arbiter="ir_assist",
                                                     arbiter_args=arbiter_args))
    arbiter = station.arbiter
    assert isinstance(arbiter, IRArbiter)
    monitor = GraspMonitor(robot, place.body_name)
    out = IRAutonomousResult(TrialResult("ir_autonomous", object_name, False, 0.0, None, seed),
                             world, log, arbiter)
    dt_frame = 1.0 / FRAME_RATE_HZ
    t0 = world.time
    limit = AUTONOMOUS_TIMEOUT_S if duration_s is None else duration_s
    frame = 0
    log.event(world.time, "assist")
    while world.time - t0 < limit - 1e-9 and station.mode is Mode.TELEOP:
        cmd = OperatorCommand(world.time, frame)
        station.receive(cmd, world.time)
        station.tick(world.time)
        frame += 1
        t_next = t0 + frame * dt_frame
        k = 0
        while world.time < t_next - 1e-9:
            robot.tick()
            world.step(1)
            k += 1
            if k % 10 == 0 and motion is None:
                monitor.observe()
        log.sample(robot)
        if record:
            out.t.append(world.time)
            out.p_sensor3.append(sensor_positions_world(world.tool_pose("right"))[2].tolist())
            out.p_object.append(world.object_pose(place.body_name)[0].tolist())
    T_tool = world.tool_pose("right")
    p_obj, q_obj = world.object_pose(place.body_name)
    obj_yaw = float(np.rad2deg(2.0 * math.atan2(q_obj[3], q_obj[0])))
    details: dict[str, Any] = {
        "detected": arbiter.first_detection_s is not None,
        "first_detection_s": None if arbiter.first_detection_s is None
        else arbiter.first_detection_s - t0,
        "events": [(t - t0, e) for t, e in arbiter.events],
        "readings_at_end": [float(v) for v in (arbiter.trace[-1].readings if arbiter.trace else
                                               sensors.sensor._held)],
        "hand_yaw_deg": _hand_yaw_deg(T_tool, approach),
        "object_yaw_deg": obj_yaw,
        "tool_at_close": T_tool[:3, 3].tolist(),
        "object_at_close": p_obj.tolist(),
        "approach": approach,
        "placement": [place.x, place.y, place.yaw],
    }
    closed = station.mode is Mode.GRASPING
    details["auto_closed"] = closed
    details["closed_at_s"] = world.time - t0 if closed else None
    if motion is not None or not lift:
        out.result = TrialResult("ir_autonomous", object_name, closed, world.time - t0, None, seed,
                                 {**details, "wall_time_s": time.perf_counter() - wall})
        return out
    if not closed:
        station.finish(world.time, False, "the assistance did not close the hand")
        reason = monitor.approach_failure() or "missed"
        why = ("the sensors never detected the object" if not details["detected"]
               else "the assistance never met the auto-close condition")
        out.result = TrialResult("ir_autonomous", object_name, False, world.time - t0, reason, seed,
                                 {**details, "message": why,
                                  "wall_time_s": time.perf_counter() - wall})
        return out
    log.event(world.time, "close")
    grasp = close_and_lift(robot, "right", place.body_name, monitor)
    station.finish(world.time, grasp.success, grasp.failure_reason or "lifted")
    log.event(world.time, "done")
    details.update(grasp.details)
    details["rise_m"] = grasp.rise_m
    details["wall_time_s"] = time.perf_counter() - wall
    out.result = TrialResult("ir_autonomous", object_name, grasp.success, world.time - t0,
                             grasp.failure_reason, seed, details)
    return out


# --------------------------------------------------------------------------- with an operator


def operator_goal(object_name: str, p_world_object: FloatArray) -> FloatArray:
    """The operator's rough pre-grasp goal (3,) [m, world] for the tool origin: over the
    object's top, the palm surface OPERATOR_ABOVE_TOP_M above it."""
    from cograsp.robot.model_builder import PALM_HALF

    obj = get_object(object_name)
    goal = np.asarray(p_world_object, dtype=float).copy()
    goal[2] = p_world_object[2] + obj.height + OPERATOR_ABOVE_TOP_M + PALM_HALF[1]
    return goal


@register_scenario("ir", "IR-assisted grasping of an unknown object", records=True)
def run_ir(
    object_name: str = "can",
    seed: int = 0,
    subject: str = "default",
    ratio: float = 1.0,
    orientation: bool = True,
    recording: Path | None = None,
    x: float | None = None,
    y: float | None = None,
    filter_name: str = "one_euro",
) -> tuple[TrialResult, World, TrajectoryLog]:
    """One IR-assisted teleoperation trial (thesis 3.4.1-3.4.2); see the module docstring.

    ratio: r = lambda_tel / lambda_IR (0 full assistance, inf full teleoperation);
    orientation: run the roll/yaw adjustment. The operator's own "closed hand" is read as
    "I am at the goal": they then wait OPERATOR_HOLD_S for the auto-close and otherwise raise
    the left hand (the manual override, thesis 3.4.2).
    """
    wall = time.perf_counter()
    rng = np.random.default_rng(seed)
    x0 = IR_PLACEMENT[0] if x is None else x
    y0 = IR_PLACEMENT[1] if y is None else y
    jitter = rng.uniform(-0.02, 0.02, 2)
    yaw = float(rng.uniform(-0.3, 0.3))
    place = ObjectPlacement(object_name, x0 + jitter[0], y0 + jitter[1], yaw)
    world = World(WorldConfig(objects=(place,)))
    robot = SimRobot(world)
    robot.command_hand("right", HandCommand.PRESHAPE)
    sensors = SimProximitySensors(world, np.random.default_rng(rng.integers(2**32)))
    station = RobotStation(robot, RobotStationConfig(
        side="right", arbiter="ir_assist", on_close="close_hand",
        arbiter_args={"sensors": sensors, "config": _assist_config(ratio, orientation),
                      "record": True},
    ))
    arbiter = station.arbiter
    assert isinstance(arbiter, IRArbiter)
    ops = OperatorStation(filter_name=filter_name)
    q_home = robot.state().q_arm["right"]
    ops.reset_arm(q_home[:4], robot.state().q_arm["left"][:4])
    operator = SimulatedOperator(subject, np.random.default_rng(rng.integers(2**32)))
    p_obj, _ = world.object_pose(place.body_name)
    goal = operator_goal(object_name, p_obj)
    operator.reset(goal, 0.0, q_arm=q_home[:4])
    monitor = GraspMonitor(robot, place.body_name)
    log = TrajectoryLog()
    log.event(0.0, "teleoperation")
    writer = RecordingWriter(recording) if recording is not None else None
    cam = world.model.camera("head_camera").id
    dt_frame = 1.0 / FRAME_RATE_HZ
    steps = 0
    frame_no = 0
    at_goal_since: float | None = None
    raise_left = False
    try:
        while world.time < OPERATOR_TIMEOUT_S and station.mode is Mode.TELEOP:
            t = frame_no * dt_frame
            frame_no += 1
            T_cam = np.eye(4)
            T_cam[:3, 3] = world.data.cam_xpos[cam]
            T_cam[:3, :3] = world.data.cam_xmat[cam].reshape(3, 3)
            obs = OperatorObservation(world.tool_pose("right")[:3, 3], T_cam)
            frame, there = operator.step(t, obs)
            if there:
                at_goal_since = t if at_goal_since is None else at_goal_since
                raise_left = raise_left or t - at_goal_since > OPERATOR_HOLD_S
            # The right hand's state is not used: closing is the assistance's (or the override).
            cmd = ops.step(frame)
            cmd = replace(cmd, left_hand_raised=cmd.left_hand_raised or raise_left)
            station.receive(cmd.to_json(), world.time)
            station.tick(world.time)
            if writer is not None:
                writer.write_frame(frame)
                q4 = cmd.q_arm.get("right")
                if q4 is not None:
                    writer.write_command(t, "right", list(q4))
            t_next = frame_no * dt_frame
            while world.time < t_next - 1e-9:
                robot.tick()
                world.step(1)
                steps += 1
                if steps % 10 == 0:
                    monitor.observe()
            log.sample(robot)
    finally:
        if writer is not None:
            writer.close()
    if arbiter.first_detection_s is not None:
        log.event(arbiter.first_detection_s, "object detected (beep)")
    base_details: dict[str, Any] = {
        "subject": subject,
        "ratio": ratio,
        "orientation": orientation,
        "first_detection_s": arbiter.first_detection_s,
        "events": arbiter.events,
        "goal_world": goal.tolist(),
        "placement": [place.x, place.y, place.yaw],
        "manual_override": raise_left,
    }
    if station.mode is not Mode.GRASPING:
        station.finish(world.time, False, "the hand never closed")
        reason = monitor.approach_failure() or "missed"
        info = {**base_details, "message": "the hand did not close in time",
                "wall_time_s": time.perf_counter() - wall}
        result = TrialResult("ir", object_name, False, world.time, reason, seed, info)
        return result, world, log
    log.event(world.time, "close")
    grasp = close_and_lift(robot, "right", place.body_name, monitor)
    station.finish(world.time, grasp.success, grasp.failure_reason or "lifted")
    log.event(world.time, "done")
    details = {**base_details, **grasp.details, "rise_m": grasp.rise_m,
               "tool_at_end": world.tool_pose("right")[:3, 3].tolist(),
               "wall_time_s": time.perf_counter() - wall}
    return (TrialResult("ir", object_name, grasp.success, world.time, grasp.failure_reason, seed,
                        details), world, log)


def autonomous_trial_json(res: IRAutonomousResult) -> dict[str, Any]:
    """The JSON an experiment keeps of one autonomous trial (no traces)."""
    r = res.result
    d = r.details
    return {
        "success": r.success,
        "failure_reason": r.failure_reason,
        "message": d.get("message"),
        "detected": d.get("detected"),
        "auto_closed": d.get("auto_closed"),
        "closed_at_s": d.get("closed_at_s"),
        "first_detection_s": d.get("first_detection_s"),
        "hand_yaw_deg": d.get("hand_yaw_deg"),
        "object_yaw_deg": d.get("object_yaw_deg"),
        "rise_m": d.get("rise_m"),
        "readings_at_end": d.get("readings_at_end"),
    }
