"""Scenario ``teleop``: full teleoperation (thesis 2.1, 3.2, Table 3.3's first row).

A simulated operator (:mod:`cograsp.operator.human`) watches the robot through the head camera
and drives the right arm by moving their own; the skeleton goes through the operator station
(retargeting eq. 2.2-2.11, One Euro or mean-5 filter, hand state eq. 2.1 from the operator's
hand cloud), crosses the link as JSON, and the robot station sends J0..J3 to the arm with the
wrist J4..J6 held (the thesis teleoperates four joints). When the operator closes the hand the
robot closes its own; the grasp check then lifts and judges (one definition for every mode).

The held wrist, :data:`cograsp.stations.robot_station.TELEOP_WRIST_DEG`, is every
teleoperation's (one robot, one set-up): the forearm roll J4 = 90 deg turns the palm to face
sideways (+y_world, toward the body's midline) with the thumb up. The palm normal is then the
elbow's hinge axis, so it stays horizontal however far the forearm pitches: the hand grasps
from the side and cannot grasp from above. Measured with a perfect and the default operator
(5 trials each, table-3.3's placement), this side grasp lifts the can and the bottle at times
(default operator 1-2 and 3-4 of 5), while the wrist at 0 with a grasp from above lifts
neither (0 of 5: a top grasp of a can or bottle slips or misses in this hand). The tape (4.8
cm tall) cannot be side-grasped by the 8.4 cm palm held upright (0 of 5): this contradicts
Table 3.3 (tape 9/10, and the thesis' "can only grasp the object from above"), which points to
a palm-down wrist in the thesis' Table 3.3 trials (``wrist_deg=(0, 15, 0), approach="top"``
lifts the tape 3 of 4 times with a perfect operator). Open question, see the issues.

The operator's approach (:func:`teleop_path`) is a person's reach to grasp: the hand is first
transported to an approach point and then moves along the grasp's approach axis (Jeannerod
1984; Paulignan et al. 1991), here the palm normal: a via point :data:`VIA_STANDOFF_M` beside
the grasp pose, away from the object, then in to the grasp pose, where the operator closes
their hand. The grasp pose is the grasp database's ``side`` pose, raised where needed so that
the tilted hand clears the table (:data:`TABLE_CLEARANCE_M`).

The operator is read through the skeleton-source interface (``open_source("simulated")``),
as a live tracker or a recording would be; the hand state is classified every frame from the
operator's hand cloud (see :mod:`cograsp.operator.simulated_source`).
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
from cograsp.operator.hand_state import classify_hand
from cograsp.operator.recording import RecordingWriter
from cograsp.operator.simulated_source import SimulatedOperatorSource
from cograsp.operator.subjects import Subject
from cograsp.robot.interface import HandCommand
from cograsp.robot.model_builder import (
    FINGER_BASE_Z,
    FINGER_RADIUS,
    FINGER_SPREAD,
    PALM_CENTER_Z,
    PALM_HALF,
    PHALANX_LENGTH,
)
from cograsp.scenarios import register_scenario
from cograsp.scenarios.common import (
    OperatorCycle,
    TrajectoryLog,
    TrialResult,
    hold_wrist,
    jittered_placement,
    shoulder_position,
)
from cograsp.sim.grasp_check import GraspMonitor, close_and_lift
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
    "TELEOP_PLACEMENT",
    "TELEOP_WRIST_DEG",
    "VIA_STANDOFF_M",
    "TeleopPath",
    "run_teleop",
    "teleop_goal",
    "teleop_path",
]

FloatArray = NDArray[np.float64]
Approach = Literal["side", "top"]

TELEOP_PLACEMENT = (0.42, -0.25)
"""Object footprint centre [m, world] for teleoperation trials: in front of the right arm."""

TELEOP_TIMEOUT_S = 40.0  # the operator gives up after this long (thesis trials took ~30 s)


VIA_STANDOFF_M = 0.07
"""Side approach: the via point lies this far [m] beside the grasp pose, away from the object
along the palm normal; the preshaped hand (about 5 cm deep from the palm surface to the
thumb's tip) is then clear of the object, and the last movement is a short move in along the
palm normal, the grasp's approach axis (Jeannerod 1984). As ir.py's VIA_STANDOFF_M."""

APPROACH_ABOVE_M = 0.08
"""Top approach (wrist at 0, kept for comparison): the via point this far [m] above the grasp
point, then the hand is lowered (the same reach-to-grasp structure along the palm normal)."""


HAND_PITCH_DEG = 15.0
"""How far [deg] the robot's forearm, and with the held wrist the hand, points down when the
tool point is at a side grasp on the table: the shoulder is 0.41 m above the table top, and a
tool point 0.06-0.09 m above the table and 0.36 m ahead of the shoulder cannot be reached
with a level forearm (law of cosines with the upper arm 0.279 m and forearm + tool 0.322 m:
at least 13 deg); 10-19 deg measured at closing in the side-grasp trials. The operator sees
this tilt on the head camera during the familiarisation trials (thesis 3.4.2)."""

TABLE_CLEARANCE_M = 0.015
"""The operator keeps the lowest point of the preshaped robot hand this far [m] above the
table: people reaching to grasp keep a safety margin from an obstacle under or beside the
hand's path (Tresilian 1998, Exp. Brain Res.; Mon-Williams et al. 2001, Exp. Brain Res.),
here the table under the tilted fingers. Design choice within 1-2 cm."""


def _side_hand_drop() -> float:
    """How far [m] the lowest point of the preshaped hand lies below the tool point in a side
    grasp (x_tool down, the hand pitched HAND_PITCH_DEG down): the lower palm corner or the
    ring finger's tip, fingers taken straight (an upper bound for the preshape)."""
    th = np.deg2rad(HAND_PITCH_DEG)
    palm = (PALM_HALF[0], PALM_CENTER_Z + PALM_HALF[2])
    ring_tip = (FINGER_SPREAD[2] + FINGER_RADIUS, FINGER_BASE_Z + sum(PHALANX_LENGTH))
    return max(x * np.cos(th) + z * np.sin(th) for x, z in (palm, ring_tip))


@dataclass(frozen=True)
class TeleopPath:
    """Where the operator takes the robot's tool point: ``via`` (k, 3) [m, world] in turn,
    each reached without closing the hand, then ``grasp`` (3,) [m, world], where they close
    it. approach: the grasp database class whose pose ``grasp`` is."""

    via: FloatArray
    grasp: FloatArray
    approach: str


def teleop_goal(
    object_name: str,
    p_world_object: FloatArray,
    yaw: float,
    q_torso: FloatArray,
    approach: Approach = "side",
) -> FloatArray:
    """Where the operator wants the robot's tool point at closing: the grasp database's pose
    of class ``approach`` (3,) [m, world] (only its position: the held wrist sets the hand's
    orientation)."""
    if approach not in ("side", "top"):
        raise ConfigError(f"approach must be 'side' or 'top', got {approach!r}")
    spec = replace(get_object(object_name), grasp_class=approach)
    plan = plan_grasp(spec, p_world_object, yaw, shoulder_position(q_torso), TABLE_TOP_Z)
    return plan.T_world_grasp[:3, 3].copy()


def teleop_path(
    object_name: str,
    p_world_object: FloatArray,
    yaw: float,
    q_torso: FloatArray,
    approach: Approach = "side",
) -> TeleopPath:
    """The operator's reach to grasp: a via point, then the grasp pose.

    ``side`` (the held wrist of :data:`TELEOP_WRIST_DEG`): the via point
    :data:`VIA_STANDOFF_M` from the grasp pose along minus the palm normal (the grasp
    database's y_tool, horizontal), at the grasp's height. A person with a hand that faces
    sideways grasps every object with a side power grasp, the palm against the object's
    side and the fingers wrapped round it, as people grasp cylinders (Cutkosky 1989,
    IEEE T-RA 5(3), the "power / prismatic" branch; Feix et al. 2016, IEEE T-HMS 46(1), the
    "large diameter" and "medium wrap" types, the commonest power grasps); a low wide object
    such as a tape is held by its rim in the same posture (Feix et al.'s "lateral" and
    "power disk" types would need the palm down, which this wrist cannot give).
    ``top`` (wrist at 0): the via point :data:`APPROACH_ABOVE_M` above the top grasp pose.
    """
    spec = replace(get_object(object_name), grasp_class=approach)
    plan = plan_grasp(spec, p_world_object, yaw, shoulder_position(q_torso), TABLE_TOP_Z)
    grasp = plan.T_world_grasp[:3, 3].copy()
    if approach == "side":
        y_tool = plan.T_world_grasp[:3, 1]
        grasp[2] = max(grasp[2], TABLE_TOP_Z + _side_hand_drop() + TABLE_CLEARANCE_M)
        via = grasp - VIA_STANDOFF_M * y_tool
    else:
        via = grasp + np.array([0.0, 0.0, APPROACH_ABOVE_M])
    return TeleopPath(via[None, :], grasp, approach)


@register_scenario("teleop", "full teleoperation by a simulated operator", records=True)
def run_teleop(
    object_name: str = "can",
    seed: int = 0,
    subject: str | Subject = "default",
    filter_name: str = "one_euro",
    recording: Path | None = None,
    x: float | None = None,
    y: float | None = None,
    wrist_deg: tuple[float, float, float] = TELEOP_WRIST_DEG,
    approach: Approach = "side",
) -> tuple[TrialResult, World, TrajectoryLog]:
    """One full-teleoperation trial; optionally records the session to an MCAP file.

    The object at TELEOP_PLACEMENT (or x, y [m]) jittered by up to 2 cm and yawed up to
    0.3 rad from the seed. wrist_deg: the held J4..J6 [deg]; approach: the grasp the operator
    aims at (``side`` for the default wrist, ``top`` for a wrist at 0; see
    :func:`teleop_path`). subject: a name or a :class:`Subject`.

    details of the result: ``subject``, ``filter``, ``wrist_deg``, ``approach``,
    ``goal_world`` (the grasp pose), ``via_world`` (the via points), ``via_reached`` (for each
    via point reached: time [s] and the robot tool point [m]), ``closed_at_s`` (when the
    operator closed the hand, or None), ``tool_at_close`` (4x4 tool pose when the robot hand
    began to close), ``object_at_close`` (object position [m]), ``corrections``,
    ``rejected_messages``, ``placement`` (x, y, yaw), ``wall_time_s``, and after a closing
    the grasp check's ``rise_m``, ``rise_at_close_m``, ``max_rise_m``, ``max_table_force_n``,
    ``max_push_m``, ``max_tilt_deg``, ``tool_at_end``.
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
    path = teleop_path(object_name, p_obj, yaw, robot.state().q_torso, approach)
    goals = [*path.via, path.grasp]
    source = SimulatedOperatorSource(
        subject, seed=int(rng.integers(2**32)), goal_world=goals[0], q_arm=q_home[:4]
    )
    source.connect()
    operator = source.operator
    operator.set_goal(goals[0], 0.0, close_on_arrival=len(goals) == 1)
    next_goal = 1
    via_reached: list[tuple[float, list[float]]] = []
    monitor = GraspMonitor(robot, place.body_name)
    log = TrajectoryLog()
    log.event(0.0, "teleoperation")
    writer = RecordingWriter(recording) if recording is not None else None
    cycle = OperatorCycle(robot, station, ops, monitor, writer)
    try:
        while world.time < TELEOP_TIMEOUT_S and station.mode is Mode.TELEOP:
            if operator.arrived and next_goal < len(goals):  # a via point reached: on to the next
                via_reached.append((world.time, world.tool_pose("right")[:3, 3].tolist()))
                log.event(world.time, "via point")
                operator.set_goal(
                    goals[next_goal], world.time, close_on_arrival=next_goal == len(goals) - 1
                )
                next_goal += 1
            source.observe(cycle.observation())
            frame = source.read()
            cloud = source.hand_cloud()
            hand = classify_hand(cloud.cloud, cloud.p_hand_joint).state
            cycle.send(frame, hand, operator_closed=source.closed)
            cycle.advance()
            log.sample(robot)
    finally:
        source.close()
        if writer is not None:
            writer.close()
    details: dict[str, Any] = {
        "subject": subject if isinstance(subject, str) else subject.name,
        "filter": filter_name,
        "wrist_deg": list(wrist_deg),
        "approach": path.approach,
        "goal_world": path.grasp.tolist(),
        "via_world": path.via.tolist(),
        "via_reached": via_reached,
        "closed_at_s": operator.closed_at_s,
        "tool_at_close": world.tool_pose("right").tolist(),
        "object_at_close": world.object_pose(place.body_name)[0].tolist(),
        "corrections": operator.n_corrections,
        "rejected_messages": len(station.rejected),
        "placement": [place.x, place.y, place.yaw],
    }
    if station.mode is not Mode.GRASPING:
        station.finish(world.time, False, "operator never closed the hand")
        reason = monitor.approach_failure() or "missed"
        details["message"] = "the operator did not close the hand in time"
        details["wall_time_s"] = time.perf_counter() - wall
        return (
            TrialResult("teleop", object_name, False, world.time, reason, seed, details),
            world,
            log,
        )
    log.event(world.time, "close")
    grasp = close_and_lift(robot, "right", place.body_name, monitor)
    station.finish(world.time, grasp.success, grasp.failure_reason or "lifted")
    log.event(world.time, "done")
    details.update(grasp.details)
    details["rise_m"] = grasp.rise_m
    details["tool_at_end"] = world.tool_pose("right")[:3, 3].tolist()
    details["wall_time_s"] = time.perf_counter() - wall
    return (
        TrialResult(
            "teleop", object_name, grasp.success, world.time, grasp.failure_reason, seed, details
        ),
        world,
        log,
    )
