"""Scenario ``teleop``: full teleoperation (thesis 2.1, 3.2, Table 3.3's first row).

A simulated operator (:mod:`cograsp.sim.person.operator`) watches the robot through the head camera
and drives the right arm by moving their own; the skeleton goes through the operator station
(retargeting eq. 2.2-2.11, One Euro or mean-5 filter, hand state eq. 2.1 from the operator's
hand cloud), crosses the link as JSON, and the robot station sends J0..J3 to the arm with the
wrist J4..J6 held. When the operator closes the hand the robot closes its own; the grasp check
then lifts and judges (one definition for every mode).

The held wrist (thesis 3.3.2): "only four robot joints can be controlled. Therefore, the robot
can only grasp the object from above instead of from the side. In particular, a natural pose
for grasping a tape is from above, while a natural pose for grasping a long cylinder is from
the side." Full teleoperation therefore holds the wrist where the robot starts,
:data:`FULL_TELEOP_WRIST_DEG` (the home keyframe's J4..J6 = 0: hand in line with the forearm),
and the palm faces down whenever the forearm points forward: the hand can only come down on
an object from above, as the thesis says. (The IR scenarios and the gesture scenario's
teleoperation phase hold :data:`cograsp.stations.robot_station.TELEOP_WRIST_DEG`, palm sideways,
for their side approaches; ``wrist_deg=TELEOP_WRIST_DEG, approach="side"`` runs that set-up
here for comparison.)

The operator's reach to grasp (:func:`teleop_path`) is a person's: the hand is transported to
an approach point and then moves along the grasp's approach axis, the palm normal (Jeannerod
1984; Paulignan et al. 1991). From above: a via point :data:`APPROACH_ABOVE_M` above the grasp
pose, then down onto the object, where the operator closes their hand. The grasp pose is the
grasp database's grasp from above (its tool position relative to the object, thesis 2.2.2)
with two corrections a person makes who sees the robot hand on the monitor: the pose is taken
in the hand's own orientation (the held wrist and the arm, not the database, set it: see
:func:`held_wrist_frame`), and the object is centred sideways on the thumb's opposition
(:data:`TOP_GRASP_CENTRE_X_M`), not on the middle finger.

Where a grasp from above works in this hand model: the H2 model's thumb stands at the index
finger's side of the palm (x_tool = -3 cm), so a can centred on the middle finger (x = 0, the
grasp database's top pose) meets the closing thumb only at its flank and slips; centred
between the thumb and the index and middle fingers it is held, the thumb pressing the near
side and the curled fingers the far side below the rim, and the tape (110 mm ring) the same
way, the hand round its outside. A noise-free operator (tests/test_teleop.py's) lifts the can
and the tape 3 of 3 times each, and knocks the plastic bottle over 3 of 3 times before
closing: coming down from above, the preshaped thumb, which points out of the palm, meets the
205 mm bottle's neck and shoulder. The bottle is therefore left out of the 'default'
subject's calibration (:mod:`cograsp.experiments.fit_subjects`). The kinematic probes behind
the aims: docs/hand-model.md.

The operator is read through the skeleton-source interface (``open_source("simulated")``),
as a live tracker or a recording would be; the hand state is classified every frame from the
operator's hand cloud (see :mod:`cograsp.sim.person.source`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError
from cograsp.grasping.catalog import get_object
from cograsp.grasping.grasp_db import plan_grasp
from cograsp.operator.recording import RecordingWriter
from cograsp.robot.hand import FINGER_SPREAD, THUMB_BASE
from cograsp.robot.interface import HandCommand
from cograsp.robot.kinematics import fk_tool_world
from cograsp.robot.limits import arm_limits
from cograsp.robot.model_builder import HOME_ARM_DEG
from cograsp.scenarios import register_scenario
from cograsp.scenarios.common import (
    OperatorCycle,
    TrajectoryLog,
    TrialResult,
    as_floats,
    finish_with_grasp,
    grasp_json,
    hold_wrist,
    jittered_placement,
    shoulder_position,
)
from cograsp.scenarios.ir_table import SIDE_ROTATION, hand_drop_below_tool
from cograsp.sim.grasp_check import GraspMonitor, GraspResult, close_and_lift
from cograsp.sim.person.source import SimulatedOperatorSource
from cograsp.sim.person.subjects import Subject
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import TABLE_TOP_Z, World, WorldConfig
from cograsp.stations.operator_station import OperatorStation
from cograsp.stations.robot_station import (
    TELEOP_WRIST_DEG,
    Mode,
    RobotStation,
    RobotStationConfig,
)

__all__ = [
    "APPROACH_ABOVE_M",
    "FULL_TELEOP_WRIST_DEG",
    "TELEOP_PLACEMENT",
    "TELEOP_WRIST_DEG",
    "TOP_GRASP_CENTRE_X_M",
    "VIA_STANDOFF_M",
    "TeleopDetails",
    "TeleopPath",
    "held_wrist_frame",
    "run_teleop",
    "teleop_goal",
    "teleop_path",
]

FloatArray = NDArray[np.float64]
Approach = Literal["side", "top"]

TELEOP_PLACEMENT = (0.42, -0.25)
"""Object footprint centre [m, world] for teleoperation trials: in front of the right arm."""

TELEOP_TIMEOUT_S = 40.0  # the operator gives up after this long (thesis trials took ~30 s)

FULL_TELEOP_WRIST_DEG: tuple[float, float, float] = (
    float(HOME_ARM_DEG[4]),
    float(HOME_ARM_DEG[5]),
    float(HOME_ARM_DEG[6]),
)
"""Right wrist J4..J6 [deg] held in full teleoperation: where the robot starts (the home
keyframe, :data:`cograsp.robot.model_builder.HOME_ARM_DEG`, J4..J6 = 0), since only J0..J3
are teleoperated (thesis 3.3.2: "only four robot joints can be controlled"). The hand is then
in line with the forearm and its palm faces down when the forearm points forward: "the robot
can only grasp the object from above" (3.3.2)."""

APPROACH_ABOVE_M = 0.08
"""Top approach: the via point this far [m] above the grasp pose, then the hand is lowered
onto the object along the palm normal (the reach-to-grasp structure of Jeannerod 1984). The
preshaped thumb reaches 6 cm below the palm surface: 8 cm keeps it about 3 cm above the
object's top on the way to the via point."""

TOP_GRASP_CENTRE_X_M = float(np.mean([THUMB_BASE[0], FINGER_SPREAD[0], FINGER_SPREAD[1]]))
"""Where across the hand [m, tool x] the operator puts the object's axis in a grasp from above:
between the thumb and the two fingers that oppose it, index and middle (the mean of their
x_tool, -1.9 cm for the right hand). People grasp with the object on the opposition axis
between the thumb and the fingers (the "virtual fingers" of Arbib, Iberall & Lyons 1985;
MacKenzie & Iberall 1994, "The Grasping Hand"), and the H2 model's thumb sits on the index
side of the palm (x_tool = -3 cm): centred on the middle finger instead (the grasp database's
x_tool = 0), a can meets the closing thumb only at its flank and slips (see the module
docstring)."""

HELD_WRIST_IK_ITERATIONS = 30
HELD_WRIST_IK_DAMPING = 0.05
"""Damped least squares [m] for :func:`held_wrist_frame` (from the home posture to the table
grasps it converges to 1e-5 m in 5-10 iterations; the damping keeps steps small near the
straight arm). The orientation it predicts is within 1-3.5 deg of the one the perfect operator's
reach ends with (can and tape, table-3.3's placement)."""

AIM_ITERATIONS = 3
"""How often the top grasp pose is re-taken in the hand's predicted orientation (the
orientation changes a few degrees with the pose; three rounds settle it within 0.1 mm)."""


VIA_STANDOFF_M = 0.07
"""Side approach: the via point lies this far [m] beside the grasp pose, away from the object
along the palm normal; the preshaped hand (about 5 cm deep from the palm surface to the
thumb's tip) is then clear of the object, and the last movement is a short move in along the
palm normal, the grasp's approach axis (Jeannerod 1984). As ir.py's VIA_STANDOFF_M."""

HAND_PITCH_DEG = 15.0
"""Side approach: how far [deg] the robot's forearm, and with the held wrist the hand, points
down when the tool point is at a side grasp on the table: the shoulder is 0.41 m above the
table top, and a tool point 0.06-0.09 m above the table and 0.36 m ahead of the shoulder
cannot be reached with a level forearm (law of cosines with the upper arm 0.279 m and forearm
+ tool 0.322 m: at least 13 deg); 10-19 deg measured at closing in the side-grasp trials. The
operator sees this tilt on the head camera during the familiarisation trials (thesis 3.4.2)."""

TABLE_CLEARANCE_M = 0.015
"""Side approach: the operator keeps the lowest point of the preshaped robot hand this far [m]
above the table: people reaching to grasp keep a safety margin from an obstacle under or
beside the hand's path (Tresilian 1998, Exp. Brain Res.; Mon-Williams et al. 2001, Exp. Brain
Res.), here the table under the tilted fingers. Design choice within 1-2 cm."""


def _side_hand_drop() -> float:
    """How far [m] the lowest point of the preshaped hand lies below the tool point in a side
    grasp (x_tool down, the forearm and hand pitched HAND_PITCH_DEG down about the palm
    normal): the lower palm corner or the ring finger's tip, fingers taken straight (an upper
    bound for the preshape; :func:`~cograsp.scenarios.ir_table.hand_drop_below_tool`)."""
    c, s = np.cos(np.deg2rad(HAND_PITCH_DEG)), np.sin(np.deg2rad(HAND_PITCH_DEG))
    pitch = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # about y_tool
    return hand_drop_below_tool(SIDE_ROTATION @ pitch)


@dataclass(frozen=True)
class TeleopPath:
    """Where the operator takes the robot's tool point: ``via`` (k, 3) [m, world] in turn,
    each reached without closing the hand, then ``grasp`` (3,) [m, world], where they close
    it. approach: the grasp database class whose pose ``grasp`` is."""

    via: FloatArray
    grasp: FloatArray
    approach: str


def held_wrist_frame(
    p_world_tool: FloatArray,
    q_torso: FloatArray,
    wrist_rad: FloatArray,
    q_start: FloatArray | None = None,
) -> FloatArray:
    """R_world_tool (3, 3) of the hand when teleoperation puts the tool point at
    ``p_world_tool`` (3,) [m] with the wrist held at ``wrist_rad`` (3,) [rad].

    The operator moves J0..J3 only, so the hand's orientation follows from the arm posture:
    damped least squares on J0..J3 from ``q_start`` (4,) [rad] (default: home), which, like
    the operator's own plan, changes the posture as little as the reach needs. What the
    operator has learned in the familiarisation trials (thesis 3.4.2): how the hand looks
    when it is there.
    """
    wrist = np.asarray(wrist_rad, dtype=float)
    q_home = np.deg2rad(np.asarray(HOME_ARM_DEG[:4], dtype=float))
    q = q_home if q_start is None else np.asarray(q_start, dtype=float).copy()
    lim = arm_limits()
    lo, hi = lim.lower[:4], lim.upper[:4]
    goal = np.asarray(p_world_tool, dtype=float)
    lam2 = HELD_WRIST_IK_DAMPING**2
    h = 1e-6

    def tool(q4: FloatArray) -> FloatArray:
        return fk_tool_world(q_torso, np.concatenate([q4, wrist]))

    for _ in range(HELD_WRIST_IK_ITERATIONS):
        p = tool(q)[:3, 3]
        err = goal - p
        if float(np.linalg.norm(err)) < 1e-5:
            break
        J = np.empty((3, 4))
        for k in range(4):
            dq = np.zeros(4)
            dq[k] = h
            J[:, k] = (tool(q + dq)[:3, 3] - p) / h
        q = np.clip(q + J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(3), err), lo, hi)
    return tool(q)[:3, :3].copy()


def _top_grasp(
    object_name: str,
    p_world_object: FloatArray,
    yaw: float,
    q_torso: FloatArray,
    wrist_rad: FloatArray,
    q_start: FloatArray | None,
) -> FloatArray:
    """The operator's grasp from above, tool point (3,) [m, world]: the grasp database's top
    pose (how far along the hand the object's centre lies, how far the palm stays above its
    top) taken in the hand's own orientation, the object centred on the thumb's opposition
    (:data:`TOP_GRASP_CENTRE_X_M`)."""
    spec = replace(get_object(object_name), grasp_class="top")
    plan = plan_grasp(spec, p_world_object, yaw, shoulder_position(q_torso), TABLE_TOP_Z)
    T_db = plan.T_world_grasp
    p_top = np.asarray(p_world_object, dtype=float).copy()
    p_top[2] = TABLE_TOP_Z + spec.height
    # the object's top centre in the database's tool frame: (0, palm-to-top, along)
    c_tool = T_db[:3, :3].T @ (p_top - T_db[:3, 3])
    c_tool[0] = TOP_GRASP_CENTRE_X_M
    R = T_db[:3, :3]
    for _ in range(AIM_ITERATIONS):
        R = held_wrist_frame(p_top - R @ c_tool, q_torso, wrist_rad, q_start)
    return p_top - R @ c_tool


def teleop_goal(
    object_name: str,
    p_world_object: FloatArray,
    yaw: float,
    q_torso: FloatArray,
    approach: Approach = "top",
    wrist_deg: tuple[float, float, float] = FULL_TELEOP_WRIST_DEG,
    q_start: FloatArray | None = None,
) -> FloatArray:
    """Where the operator wants the robot's tool point at closing (3,) [m, world]: the grasp
    pose of :func:`teleop_path` (only its position: the held wrist and the arm set the hand's
    orientation)."""
    return teleop_path(
        object_name, p_world_object, yaw, q_torso, approach, wrist_deg, q_start
    ).grasp


def teleop_path(
    object_name: str,
    p_world_object: FloatArray,
    yaw: float,
    q_torso: FloatArray,
    approach: Approach = "top",
    wrist_deg: tuple[float, float, float] = FULL_TELEOP_WRIST_DEG,
    q_start: FloatArray | None = None,
) -> TeleopPath:
    """The operator's reach to grasp: a via point, then the grasp pose.

    ``top`` (the held wrist of :data:`FULL_TELEOP_WRIST_DEG`, palm down): the via point
    :data:`APPROACH_ABOVE_M` above the grasp pose of :func:`_top_grasp`; the hand comes down
    onto the object, thumb and fingers close round its top (Feix et al. 2016, IEEE T-HMS
    46(1): the "power disk" and "precision disk" grasps, palm over the object).
    ``side`` (the held wrist of :data:`TELEOP_WRIST_DEG`, palm sideways, for comparison):
    the via point :data:`VIA_STANDOFF_M` from the grasp database's side pose along minus the
    palm normal (y_tool, horizontal), at the grasp's height, raised where needed so that the
    tilted hand clears the table (:data:`TABLE_CLEARANCE_M`): a side power grasp (Cutkosky
    1989, IEEE T-RA 5(3); Feix et al. 2016's "large diameter" and "medium wrap" types).
    wrist_deg: the held J4..J6 [deg]; q_start: the arm's J0..J3 [rad] at the start (home).
    """
    if approach not in ("side", "top"):
        raise ConfigError(f"approach must be 'side' or 'top', got {approach!r}")
    if approach == "top":
        wrist = np.deg2rad(np.asarray(wrist_deg, dtype=float))
        grasp = _top_grasp(object_name, p_world_object, yaw, q_torso, wrist, q_start)
        via = grasp + np.array([0.0, 0.0, APPROACH_ABOVE_M])
        return TeleopPath(via[None, :], grasp, approach)
    spec = replace(get_object(object_name), grasp_class="side")
    plan = plan_grasp(spec, p_world_object, yaw, shoulder_position(q_torso), TABLE_TOP_Z)
    grasp = plan.T_world_grasp[:3, 3].copy()
    y_tool = plan.T_world_grasp[:3, 1]
    grasp[2] = max(grasp[2], TABLE_TOP_Z + _side_hand_drop() + TABLE_CLEARANCE_M)
    via = grasp - VIA_STANDOFF_M * y_tool
    return TeleopPath(via[None, :], grasp, approach)


@dataclass(frozen=True)
class TeleopDetails:
    """What a teleoperation trial reports (:attr:`TrialResult.details` of ``teleop``).

    subject, filter_name (JSON ``filter``), wrist_deg: the held J4..J6 [deg]; approach;
    goal_world: the grasp pose (3,) [m, world]; via_world: the via points (n, 3) [m];
    via_reached: for each via point reached, the time [s] and the robot tool point (3,) [m];
    closed_at_s: when the operator closed the hand (None if never); tool_at_close: the 4x4
    tool pose when the robot hand began to close; object_at_close (3,) [m]; corrections: the
    operator's; rejected_messages: at the robot station; placement: (x [m], y [m], yaw [rad]).
    message: why the hand did not close (only when no grasp check ran); grasp: the grasp
    check (then tool_at_end (3,) [m] too).
    """

    subject: str
    filter_name: str
    wrist_deg: tuple[float, ...]
    approach: str
    goal_world: tuple[float, ...]
    via_world: tuple[tuple[float, ...], ...]
    via_reached: tuple[tuple[float, tuple[float, ...]], ...]
    closed_at_s: float | None
    tool_at_close: tuple[tuple[float, ...], ...]
    object_at_close: tuple[float, ...]
    corrections: int
    rejected_messages: int
    placement: tuple[float, float, float]
    wall_time_s: float
    message: str | None = None
    grasp: GraspResult | None = None
    tool_at_end: tuple[float, ...] | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "subject": self.subject,
            "filter": self.filter_name,
            "wrist_deg": list(self.wrist_deg),
            "approach": self.approach,
            "goal_world": list(self.goal_world),
            "via_world": [list(p) for p in self.via_world],
            "via_reached": [(t, list(p)) for t, p in self.via_reached],
            "closed_at_s": self.closed_at_s,
            "tool_at_close": [list(r) for r in self.tool_at_close],
            "object_at_close": list(self.object_at_close),
            "corrections": self.corrections,
            "rejected_messages": self.rejected_messages,
            "placement": list(self.placement),
        }
        if self.grasp is None:
            out["message"] = self.message
        else:
            out.update(grasp_json(self.grasp))
            out["tool_at_end"] = None if self.tool_at_end is None else list(self.tool_at_end)
        out["wall_time_s"] = self.wall_time_s
        return out


ViaReached = list[tuple[float, tuple[float, ...]]]


def _teleoperate(source: SimulatedOperatorSource, cycle: OperatorCycle,
                 goals: list[FloatArray], log: TrajectoryLog) -> ViaReached:
    """The 30 Hz loop: the operator reaches the goals in turn (closing the hand at the last)
    until the robot hand closes or the operator gives up; returns, for each via point
    reached, the time [s] and the robot tool point (3,) [m, world]."""
    world, station, robot = cycle.world, cycle.station, cycle.robot
    operator = source.operator
    operator.set_goal(goals[0], 0.0, close_on_arrival=len(goals) == 1)
    next_goal = 1
    via_reached: ViaReached = []
    while world.time < TELEOP_TIMEOUT_S and station.mode is Mode.TELEOP:
        if operator.arrived and next_goal < len(goals):  # a via point reached: on to the next
            via_reached.append((world.time, as_floats(world.tool_pose("right")[:3, 3])))
            log.event(world.time, "via point")
            operator.set_goal(
                goals[next_goal], world.time, close_on_arrival=next_goal == len(goals) - 1
            )
            next_goal += 1
        source.observe(cycle.observation())
        frame = source.read()
        hand = source.hand_state()
        cycle.send(frame, hand, operator_closed=source.closed)
        cycle.advance()
        log.sample(robot)
    return via_reached


@register_scenario("teleop", "full teleoperation by a simulated operator", records=True)
def run_teleop(
    object_name: str = "can",
    seed: int = 0,
    subject: str | Subject = "default",
    filter_name: str = "one_euro",
    recording: Path | None = None,
    x: float | None = None,
    y: float | None = None,
    wrist_deg: tuple[float, float, float] = FULL_TELEOP_WRIST_DEG,
    approach: Approach = "top",
) -> tuple[TrialResult[TeleopDetails], World, TrajectoryLog]:
    """One full-teleoperation trial; optionally records the session to an MCAP file.

    The object at TELEOP_PLACEMENT (or x, y [m]) jittered by up to 2 cm and yawed up to
    0.3 rad from the seed. wrist_deg: the held J4..J6 [deg]; approach: the grasp the operator
    aims at (``top`` for the default wrist :data:`FULL_TELEOP_WRIST_DEG`, ``side`` for
    :data:`TELEOP_WRIST_DEG`; see :func:`teleop_path`). subject: a name or a
    :class:`Subject`. The returned log samples the tool at 30 Hz during teleoperation and
    every 20 ms while the grasp check closes, lifts and holds. The result's details:
    :class:`TeleopDetails`.
    """
    wall = time.perf_counter()
    rng = np.random.default_rng(seed)
    place = jittered_placement(object_name, rng, TELEOP_PLACEMENT, x, y)
    yaw = place.yaw
    world = World(WorldConfig(objects=(place,)))
    robot = SimRobot(world)
    robot.command_hand("right", HandCommand.PRESHAPE)
    hold_wrist(robot, np.deg2rad(np.asarray(wrist_deg, dtype=float)))
    station = RobotStation(
        robot, RobotStationConfig(side="right", on_close="close_hand", wrist_deg=wrist_deg)
    )
    ops = OperatorStation(filter_name=filter_name)
    q_home = robot.state().q_arm["right"]
    ops.reset_arm(q_home[:4], robot.state().q_arm["left"][:4])
    p_obj, _ = world.object_pose(place.body_name)
    path = teleop_path(
        object_name, p_obj, yaw, robot.state().q_torso, approach, wrist_deg, q_home[:4]
    )
    goals = [*path.via, path.grasp]
    source = SimulatedOperatorSource(
        subject, seed=int(rng.integers(2**32)), goal_world=goals[0], q_arm=q_home[:4]
    )
    source.connect()
    operator = source.operator
    monitor = GraspMonitor(robot, place.body_name)
    log = TrajectoryLog()
    log.event(0.0, "teleoperation")
    writer = RecordingWriter(recording) if recording is not None else None
    cycle = OperatorCycle(robot, station, ops, monitor, writer)
    try:
        via_reached = _teleoperate(source, cycle, goals, log)
    finally:
        source.close()
        if writer is not None:
            writer.close()
    details = TeleopDetails(
        subject=subject if isinstance(subject, str) else subject.name,
        filter_name=filter_name,
        wrist_deg=tuple(wrist_deg),
        approach=path.approach,
        goal_world=as_floats(path.grasp),
        via_world=tuple(as_floats(p) for p in path.via),
        via_reached=tuple(via_reached),
        closed_at_s=operator.closed_at_s,
        tool_at_close=tuple(as_floats(r) for r in world.tool_pose("right")),
        object_at_close=as_floats(world.object_pose(place.body_name)[0]),
        corrections=operator.n_corrections,
        rejected_messages=len(station.rejected),
        placement=(place.x, place.y, place.yaw),
        wall_time_s=0.0,
    )
    if station.mode is not Mode.GRASPING:
        station.finish(world.time, False, "operator never closed the hand")
        reason = monitor.approach_failure() or "missed"
        details = replace(details, message="the operator did not close the hand in time",
                          wall_time_s=time.perf_counter() - wall)
        return (
            TrialResult("teleop", object_name, False, world.time, reason, seed, details),
            world,
            log,
        )
    log.event(world.time, "close")
    grasp = close_and_lift(
        robot, "right", place.body_name, monitor, observe=lambda: log.sample(robot)
    )
    finish_with_grasp(station, world.time, grasp, log)
    details = replace(details, grasp=grasp, tool_at_end=as_floats(world.tool_pose("right")[:3, 3]),
                      wall_time_s=time.perf_counter() - wall)
    return (
        TrialResult(
            "teleop", object_name, grasp.success, world.time, grasp.failure_reason, seed, details
        ),
        world,
        log,
    )
