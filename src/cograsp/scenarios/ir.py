"""IR-assisted grasping of an unknown object (thesis 2.3, 3.4): geometry, the autonomous mode.

Every trial here uses the thesis' side approach (Fig. 3.15-3.21: the sensors face "the
surface facing the IR sensors", a vertical face of an object standing on the table): palm
normal +y_tool horizontal toward the object, x_tool down (thumb on top), z_tool forward. The
sensors then look horizontally; sensor 1 sits 4.5 cm above sensor 2 and finds the object's
top edge, sensor 3 4.5 cm ahead and finds its far edge; the hand holds the object between the
opposed thumb and the fingers curled around that far edge. A rotation of the object about the
vertical tilts its face about x_tool: the assistance's roll (eq. 2.36, 2.38). Two ways to run
the assistance of :mod:`cograsp.stations.ir_arbiter`, through the same robot station, arbiter
and grasp check:

- :func:`cograsp.scenarios.ir_session.run_ir` / ``run_ir_session`` (the registered scenario,
  thesis 3.4.1-3.4.2): a simulated operator teleoperates the arm and the assistance blends in
  on detection; see :mod:`cograsp.scenarios.ir_session`.
- :func:`run_ir_autonomous` (this module): the thesis' entirely autonomous mode (3.4.3-3.4.6,
  r = 0), one condition an :class:`IRAutonomousConfig`: the hand is put at once at the start
  pose of :func:`ir_start_pose` (sensor 2 :data:`START_DEPTH_M` from the near face, sensors 1
  and 3 :data:`START_EDGE_INSET_M` inside
  the top and far edges, or sensor 2 facing the middle of the object with ``centred``),
  built for the object at its nominal place and yaw; the object may then be offset, turned or
  moved (``dx``, ``dy``, ``yaw``, ``motion``) with the sensors fixed, and the assistance alone
  moves the hand. ``close_needs_edges`` chooses between the default closing rule (sensors 1 and
  3 must have found their edges) and the literal 3.4.2 rule (slim objects). The trial reports
  :class:`IRAutonomousDetails`; :func:`autonomous_trial_json` is what the experiments keep.
  A ``top`` approach (palm down over the top face) is kept for comparison; no experiment
  uses it.

The whole loop runs at the stations' 30 Hz with 2 ms physics, the grasp monitor watching, as
:mod:`cograsp.scenarios.teleop`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError, IKInfeasible
from cograsp.grasping.catalog import get_object
from cograsp.grasping.ir_assist import IRAssistConfig
from cograsp.robot.hand import IR_SPACING
from cograsp.robot.interface import HandCommand
from cograsp.scenarios.common import (
    TrajectoryLog,
    TrialResult,
    UnreachableDetails,
    as_floats,
    finish_with_grasp,
    grasp_json,
    solve_tool_pose,
)
from cograsp.scenarios.ir_table import (
    HAND_BELOW_TOOL_M,
    START_DEPTH_M,
    TABLE_CLEARANCE_M,
    tilted_start_pose,
)
from cograsp.sim.grasp_check import GraspMonitor, GraspResult, close_and_lift
from cograsp.sim.person.operator import FRAME_RATE_HZ
from cograsp.sim.proximity import SimProximitySensors, sensor_origins_tool
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import TABLE_TOP_Z, ObjectMotion, ObjectPlacement, World, WorldConfig
from cograsp.stations.ir_arbiter import IRArbiter
from cograsp.stations.messages import OperatorCommand
from cograsp.stations.robot_station import Mode, RobotStation, RobotStationConfig
from cograsp.validation import check_range

__all__ = [
    "AUTONOMOUS_TIMEOUT_S",
    "IR_PLACEMENT",
    "IRAutonomousConfig",
    "IRAutonomousDetails",
    "IRAutonomousResult",
    "IRStart",
    "approach_rotation",
    "assist_config",
    "autonomous_trial_json",
    "footprint_half_extents",
    "ir_start_pose",
    "place_robot",
    "run_ir_autonomous",
    "sensor_positions_world",
]

FloatArray = NDArray[np.float64]
Approach = Literal["side", "top"]
HandOpening = Literal["preshape", "open"]
Assistance = Literal["thesis", "holds"]
ASSISTANCES = ("thesis", "holds")

IR_PLACEMENT = (0.42, -0.25)
"""Object footprint centre [m, world] of the IR trials: in front of the right arm (as teleop)."""

AUTONOMOUS_TIMEOUT_S = 8.0
"""The autonomous assistance gets this long [s] to auto-close (design choice: the assistance
reaches its pre-grasp in ~1-3 s from a detection, see IRAssistConfig)."""


HANDOVER_HEIGHT_M = 0.10
"""A handed-over object (thesis 3.4.4, Fig. A.3: "a person hands over an object to the robot in
the range of IR sensors but out of range of a direct grasp") is held with its foot this high
[m] above the table, clear of it, in front of the hand (design choice)."""

START_EDGE_INSET_M = 0.01
"""Autonomous start: sensors 1 and 3 this far [m] inside the edges they are to find, so that
the assistance has to find them (design choice)."""

_TOOL_SENSORS = sensor_origins_tool()
"""Optical origins of sensors 1-3 in the tool frame [m] (rows; cograsp.sim.proximity's mount)."""
TOOL_S2 = _TOOL_SENSORS[1]
"""Sensor 2's optical origin (3,) [m, tool frame]."""


@dataclass(frozen=True)
class IRStart:
    """A start pose of the autonomous mode: T_world_tool (4, 4) and the approach name."""

    T_world_tool: FloatArray
    approach: str


def approach_rotation(approach: Approach) -> FloatArray:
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
    yaw: float = 0.0,
    table_clearance: bool = False,
    bounds: tuple[FloatArray, FloatArray] | None = None,
) -> IRStart:
    """Where the autonomous trials place the hand for an object at its nominal position.

    Sensor 2's optical origin ``depth_m`` from the object's face, sensors 1 and 3 ``inset_m``
    inside the edges they must find (the top and far edges for ``side``, the left and far
    edges of the top face for ``top``); ``centred``: sensor 2 over the middle of the face
    instead (slim objects, which only one sensor sees). p_world_object: (3,) footprint
    centre [m] of the object at the position the map is centred on; yaw [rad]: the object's
    yaw about the vertical that the pose is built for (the sensors stay there when an
    experiment then turns the object). table_clearance: raise the side approach's start, if
    needed, so that the hand's lowest point (:data:`HAND_BELOW_TOOL_M` below sensor 2's
    height) stays :data:`TABLE_CLEARANCE_M` above the table (objects-unseen: a short object
    centred on sensor 2 would put the palm into the table); an object standing on the table
    gets the tilted start of :func:`cograsp.scenarios.ir_table.tilted_start_pose` (round 6:
    until then only one the raised sensors would look over). Off by default: the thesis'
    experiments keep their start. bounds: the world box (lo (3,), hi (3,)) [m] of the object
    as it lies (:func:`cograsp.scenarios.ir_settle.settle_object`); the pose is then built
    for it (footprint centre, near face, height) instead of p_world_object and yaw.
    """
    obj = get_object(object_name)
    R = approach_rotation(approach)
    p = np.asarray(p_world_object, dtype=float)
    half = footprint_half_extents(object_name, yaw)
    height = obj.height
    if bounds is not None:
        lo, hi = bounds
        p = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, p[2]])
        half, height = (hi[:2] - lo[:2]) / 2, float(hi[2] - p[2])
    half_y = half[1]
    top = p[2] + height
    if centred:
        half = np.array([IR_SPACING, IR_SPACING]) + inset_m
    if approach == "side":
        # Face at y = p_y - half_y (toward -y); sensor 1 (4.5 cm above sensor 2) inside the top
        # edge, sensor 3 (4.5 cm ahead) inside the far edge.
        s2 = np.array([
            p[0] + half[0] - inset_m - IR_SPACING,
            p[1] - half_y - depth_m,
            p[2] + height / 2 if centred else top - inset_m - IR_SPACING,
        ])
    else:
        s2 = np.array([
            p[0] + half[0] - inset_m - IR_SPACING,
            p[1] + half[1] - inset_m - IR_SPACING,
            top + depth_m,
        ])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = s2 - R @ TOOL_S2
    if table_clearance and approach == "side":
        floor = TABLE_TOP_Z + TABLE_CLEARANCE_M + HAND_BELOW_TOOL_M
        if p[2] <= TABLE_TOP_Z + 1e-6:
            return IRStart(tilted_start_pose(p, p[1] - half_y, height, depth_m), "side")
        # x_tool is -z_world: the hand's lowest point is HAND_BELOW_TOOL_M below the tool origin.
        T[2, 3] = max(T[2, 3], floor)
    return IRStart(T, approach)


def footprint_half_extents(object_name: str, yaw: float = 0.0) -> FloatArray:
    """Half-extents (2,) [m] of the object's footprint along world +x and -y (the near face
    of the side approach) for the object at ``yaw`` [rad] about the vertical."""
    from cograsp.grasping.grasp_db import footprint_radius

    obj = get_object(object_name)
    c, s = math.cos(yaw), math.sin(yaw)
    # World directions +x and -y, expressed in the object's frame (rotated by -yaw).
    return np.array([
        footprint_radius(obj, np.array([c, -s, 0.0])),
        footprint_radius(obj, np.array([-s, -c, 0.0])),
    ])


def place_robot(robot: SimRobot, T_world_tool: FloatArray) -> None:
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


def assist_config(ratio: float, orientation: bool, **overrides: Any) -> IRAssistConfig:
    """The assistance's parameters with ratio r, the orientation adjustment on or off and
    ``overrides`` (fields of :class:`IRAssistConfig`)."""
    return replace(IRAssistConfig(), ratio=ratio, orientation=orientation, **overrides)


def _yaw_deg(quat_wxyz: FloatArray) -> float:
    """Yaw [deg] about the vertical of an upright object's orientation quaternion."""
    return float(np.rad2deg(2.0 * math.atan2(quat_wxyz[3], quat_wxyz[0])))


def _hand_yaw_deg(T_world_tool: FloatArray, approach: str) -> float:
    """Yaw [deg] of the palm normal about the vertical (0 when it is +y_world for ``side``)."""
    y = T_world_tool[:3, 1]
    if approach == "side":
        return float(np.rad2deg(math.atan2(-y[0], y[1])))
    z = T_world_tool[:3, 2]
    return float(np.rad2deg(math.atan2(z[1], z[0])))


@dataclass(frozen=True)
class IRAutonomousConfig:
    """One condition of the autonomous IR assistance (thesis 3.4.3-3.4.6).

    The hand starts at :func:`ir_start_pose` for the object at ``base`` [m, world] (fixed
    sensors); the object is placed at base + (dx, dy) [m] with ``yaw`` [rad]. ``motion``
    moves the object kinematically (the tracking experiment) for ``duration_s`` [s] (default
    :data:`AUTONOMOUS_TIMEOUT_S`) and no grasp is made. approach: see :func:`ir_start_pose`;
    orientation: run the roll/yaw adjustment (eq. 2.36-2.38); ratio: r (0: autonomous).
    lift: run the grasp check after the auto-close; record: keep per-cycle traces (see
    :class:`IRAutonomousResult`). hand: "preshape" (thumb opposed, the grasp) or "open";
    centred: see :func:`ir_start_pose`; auto_close: the 3.4.2 rule; close_needs_edges: see
    :class:`IRAssistConfig` (False: the literal rule, for objects that only one sensor sees);
    start_yaw [rad]: the object yaw the start pose is built for (the hand stays there when
    ``yaw`` turns the object away from it); handover: a person holds the object still
    :data:`HANDOVER_HEIGHT_M` above the table and lets go once the hand has closed (thesis
    3.4.4, Fig. A.3). assistance: "thesis" (the closing rule above) or "holds" (close from
    the extent seen, power or pinch, check the hold and retry: :mod:`cograsp.scenarios.ir_hold`);
    table_clearance: see :func:`ir_start_pose` (objects-unseen); settle: an object on the
    table is first left to come to rest, the start is built for it as it lies and "knocked
    over" is judged from that tilt, and the start, on the table or handed over, is aimed at
    the middle of the object's silhouette (:mod:`cograsp.scenarios.ir_settle`;
    objects-unseen).
    """

    object_name: str = "can"
    dx: float = 0.0
    dy: float = 0.0
    yaw: float = 0.0
    approach: Approach = "side"
    orientation: bool = False
    ratio: float = 0.0
    base: tuple[float, float] = IR_PLACEMENT
    motion: ObjectMotion | None = None
    duration_s: float | None = None
    lift: bool = True
    record: bool = False
    hand: HandOpening = "preshape"
    centred: bool = False
    auto_close: bool = True
    close_needs_edges: bool = True
    start_yaw: float = 0.0
    handover: bool = False
    assistance: Assistance = "thesis"
    table_clearance: bool = False
    settle: bool = False

    def __post_init__(self) -> None:
        if self.assistance not in ASSISTANCES:
            raise ConfigError(f"assistance must be one of {ASSISTANCES}, got {self.assistance!r}")
        if self.approach not in ("side", "top"):
            raise ConfigError(f"approach must be 'side' or 'top', got {self.approach!r}")
        if self.hand not in ("preshape", "open"):
            raise ConfigError(f"hand must be 'preshape' or 'open', got {self.hand!r}")
        check_range("IRAutonomousConfig", "ratio", self.ratio, 0.0, allow_inf=True)
        if self.duration_s is not None:
            check_range("IRAutonomousConfig", "duration_s", self.duration_s, 0.0, lo_open=True,
                        unit="s")


@dataclass(frozen=True)
class IRAutonomousDetails:
    """What an autonomous trial reports (:attr:`TrialResult.details` of ``ir_autonomous``).

    Times [s] from the start of the assistance: first_detection_s and closed_at_s (None if
    never), events (time, :class:`AssistEvent` value). readings_at_end: sensors 1-3 [m];
    hand_yaw_deg, object_yaw_deg: yaw about the vertical [deg] at the end; tool_at_close,
    object_at_close: (3,) [m, world]; placement: the object's (x [m], y [m], yaw [rad]).
    message: why the assistance did not close (only then); grasp: the grasp check, if it ran.
    """

    detected: bool
    first_detection_s: float | None
    events: tuple[tuple[float, str], ...]
    readings_at_end: tuple[float, ...]
    hand_yaw_deg: float
    object_yaw_deg: float
    tool_at_close: tuple[float, ...]
    object_at_close: tuple[float, ...]
    approach: str
    placement: tuple[float, float, float]
    auto_closed: bool
    closed_at_s: float | None
    wall_time_s: float
    message: str | None = None
    grasp: GraspResult | None = None
    hold: dict[str, Any] | None = None
    """With ``assistance="holds"``: attempts, grasp, extent and the last hold check."""

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "detected": self.detected,
            "first_detection_s": self.first_detection_s,
            "events": list(self.events),
            "readings_at_end": list(self.readings_at_end),
            "hand_yaw_deg": self.hand_yaw_deg,
            "object_yaw_deg": self.object_yaw_deg,
            "tool_at_close": list(self.tool_at_close),
            "object_at_close": list(self.object_at_close),
            "approach": self.approach,
            "placement": list(self.placement),
            "auto_closed": self.auto_closed,
            "closed_at_s": self.closed_at_s,
        }
        if self.message is not None:
            out["message"] = self.message
        if self.hold is not None:
            out["hold"] = self.hold
        out.update(grasp_json(self.grasp))
        out["wall_time_s"] = self.wall_time_s
        return out


@dataclass(frozen=True)
class IRAutonomousResult:
    """What :func:`run_ir_autonomous` returns besides the trial result: the arbiter (trace,
    events), the world, and (with ``record``) per-cycle samples: times t [s], sensor 3's and
    the object's positions (3,) [m, world], the palm normal's and the object's yaw about the
    vertical [deg]."""

    result: TrialResult[IRAutonomousDetails | UnreachableDetails]
    world: World
    log: TrajectoryLog
    arbiter: IRArbiter
    t: list[float] = field(default_factory=list)
    p_sensor3: list[list[float]] = field(default_factory=list)
    p_object: list[list[float]] = field(default_factory=list)
    yaw_hand_deg: list[float] = field(default_factory=list)
    yaw_object_deg: list[float] = field(default_factory=list)


@dataclass
class _Traces:
    """The per-cycle samples of :class:`IRAutonomousResult`, filled while the trial runs."""

    t: list[float] = field(default_factory=list)
    p_sensor3: list[list[float]] = field(default_factory=list)
    p_object: list[list[float]] = field(default_factory=list)
    yaw_hand_deg: list[float] = field(default_factory=list)
    yaw_object_deg: list[float] = field(default_factory=list)

    def sample(self, world: World, body: str, approach: str) -> None:
        T = world.tool_pose("right")
        p_o, q_o = world.object_pose(body)
        self.t.append(world.time)
        self.p_sensor3.append(sensor_positions_world(T)[2].tolist())
        self.p_object.append(p_o.tolist())
        self.yaw_hand_deg.append(_hand_yaw_deg(T, approach))
        self.yaw_object_deg.append(_yaw_deg(q_o))


@dataclass(frozen=True)
class _Rig:
    """An autonomous trial's set-up: the world with its object, the robot, and the
    ``ir_assist`` arbiter's arguments."""

    place: ObjectPlacement
    world: World
    robot: SimRobot
    sensors: SimProximitySensors
    start: IRStart
    station_config: RobotStationConfig
    up_ref: FloatArray | None = None
    """With ``settle``: the world vertical in the object's frame as it came to rest."""


def _build_rig(config: IRAutonomousConfig, rng: np.random.Generator) -> _Rig:
    c = config
    z = TABLE_TOP_Z + HANDOVER_HEIGHT_M if c.handover else TABLE_TOP_Z
    place = ObjectPlacement(c.object_name, c.base[0] + c.dx, c.base[1] + c.dy, c.yaw, z=z,
                            held=c.handover)
    world = World(WorldConfig(objects=(place,)))
    robot = SimRobot(world)
    robot.command_hand("right", HandCommand.PRESHAPE if c.hand == "preshape" else HandCommand.OPEN)
    p_nominal = np.array([c.base[0], c.base[1], z])
    settled = None
    if c.settle and not c.handover:
        from cograsp.scenarios.ir_settle import settle_object

        settled = settle_object(robot, place.body_name)
    start = ir_start_pose(c.object_name, p_nominal, c.approach, centred=c.centred,
                          yaw=c.start_yaw, table_clearance=c.table_clearance,
                          bounds=None if settled is None else (settled.lo, settled.hi))
    if c.settle:
        from cograsp.scenarios.ir_settle import aim_at_silhouette

        start = replace(start, T_world_tool=aim_at_silhouette(world, place.body_name,
                                                              start.T_world_tool))
    sensors = SimProximitySensors(world, np.random.default_rng(rng.integers(2**32)))
    assist = assist_config(c.ratio, c.orientation,
                           auto_close=c.auto_close and c.assistance == "thesis",
                            close_needs_edges=c.close_needs_edges)
    station_config = RobotStationConfig(arbiter="ir_assist", arbiter_args={
        "sensors": sensors, "config": assist, "autonomous": True, "record": c.record,
    })
    return _Rig(place, world, robot, sensors, start, station_config,
                None if settled is None else settled.up)


def _run_assistance(rig: _Rig, config: IRAutonomousConfig, station: RobotStation,
                    monitor: GraspMonitor, log: TrajectoryLog, traces: _Traces) -> float:
    """Run the 30 Hz cycle with no operator (empty commands) until the hand closes or the
    time is up; returns the start time t0 [s]."""
    world, robot = rig.world, rig.robot

    def observe_every_10(k: int) -> None:
        if (k + 1) % 10 == 0:
            monitor.observe()

    dt_frame = 1.0 / FRAME_RATE_HZ
    t0 = world.time
    limit = AUTONOMOUS_TIMEOUT_S if config.duration_s is None else config.duration_s
    frame = 0
    log.event(world.time, "assist")
    while world.time - t0 < limit - 1e-9 and station.mode is Mode.TELEOP:
        station.receive(OperatorCommand(world.time, frame), world.time)
        station.tick(world.time)
        frame += 1
        robot.run_until(t0 + frame * dt_frame, observe_every_10 if config.motion is None else None)
        log.sample(robot)
        if config.record:
            traces.sample(world, rig.place.body_name, config.approach)
    return t0


def _autonomous_details(rig: _Rig, arbiter: IRArbiter, closed: bool, t0: float,
                        approach: str, wall: float) -> IRAutonomousDetails:
    """The details at the end of the assistance (before any grasp check)."""
    world, place = rig.world, rig.place
    T_tool = world.tool_pose("right")
    p_obj, q_obj = world.object_pose(place.body_name)
    first = arbiter.first_detection_s
    readings = arbiter.trace[-1].readings if arbiter.trace else rig.sensors.last_readings
    return IRAutonomousDetails(
        detected=first is not None,
        first_detection_s=None if first is None else first - t0,
        events=tuple((t - t0, e) for t, e in arbiter.events),
        readings_at_end=tuple(float(v) for v in readings),
        hand_yaw_deg=_hand_yaw_deg(T_tool, approach),
        object_yaw_deg=_yaw_deg(q_obj),
        tool_at_close=as_floats(T_tool[:3, 3]),
        object_at_close=as_floats(p_obj),
        approach=approach,
        placement=(place.x, place.y, place.yaw),
        auto_closed=closed,
        closed_at_s=world.time - t0 if closed else None,
        wall_time_s=time.perf_counter() - wall,
    )


def run_ir_autonomous(config: IRAutonomousConfig, seed: int = 0) -> IRAutonomousResult:
    """One trial of the autonomous IR assistance (thesis 3.4.3-3.4.6) under ``config``.

    The seed drives the sensor noise and timing only. The trial is ``unreachable`` (details
    :class:`UnreachableDetails`) when no arm pose reaches the start pose.
    """
    wall = time.perf_counter()
    c = config
    rig = _build_rig(c, np.random.default_rng(seed))
    world, robot, place = rig.world, rig.robot, rig.place
    log = TrajectoryLog()
    try:
        place_robot(robot, rig.start.T_world_tool)
    except IKInfeasible as exc:
        station = RobotStation(robot, rig.station_config)
        res = TrialResult("ir_autonomous", c.object_name, False, 0.0, "unreachable", seed,
                          UnreachableDetails(str(exc)))
        return IRAutonomousResult(res, world, log, station.arbiter)  # type: ignore[arg-type]
    if c.motion is not None:
        world.set_object_motion(place.body_name, c.motion)
    robot.run(0.1)  # settle the object and the controllers
    station = RobotStation(robot, rig.station_config)
    arbiter = station.arbiter
    assert isinstance(arbiter, IRArbiter)
    monitor = GraspMonitor(robot, place.body_name, up_ref=rig.up_ref)
    traces = _Traces()
    if c.assistance == "holds":
        from cograsp.scenarios.ir_hold import run_holding

        log.event(world.time, "assist")
        outcome, t0 = run_holding(robot, station, place.body_name, monitor)
        closed = outcome.closed
        details = replace(
            _autonomous_details(rig, arbiter, closed, t0, c.approach, wall),
            closed_at_s=outcome.closed_at_s if closed else None,
            hold={"attempts": outcome.attempts, "grasp": outcome.grasp, "extent": outcome.extent,
                  "max_travel_m": outcome.max_travel_m, "ran_away": outcome.ran_away,
                  "check": None if outcome.check is None else {
                      "holds": outcome.check.holds, "why": outcome.check.why,
                      "contact_bodies": outcome.check.contact_bodies,
                      "force_n": outcome.check.force_n,
                      "finger_travel": outcome.check.finger_travel,
                      "thumb": outcome.check.thumb,
                      "finger_bodies": outcome.check.finger_bodies,
                      "palm": outcome.check.palm}})
    else:
        t0 = _run_assistance(rig, c, station, monitor, log, traces)
        closed = station.mode is Mode.GRASPING
        details = _autonomous_details(rig, arbiter, closed, t0, c.approach, wall)

    def done(success: bool, reason: str | None, d: IRAutonomousDetails) -> IRAutonomousResult:
        res = TrialResult("ir_autonomous", c.object_name, success, world.time - t0, reason,
                          seed, d)
        return IRAutonomousResult(res, world, log, arbiter, traces.t, traces.p_sensor3,
                                  traces.p_object, traces.yaw_hand_deg, traces.yaw_object_deg)

    if c.motion is not None or not c.lift:
        return done(closed, None, replace(details, wall_time_s=time.perf_counter() - wall))
    if not closed:
        station.finish(world.time, False, "the assistance did not close the hand")
        reason, evidence = monitor.unclosed_failure()
        why = ("the sensors never detected the object" if not details.detected
               else "the assistance never met the auto-close condition")
        return done(False, reason, replace(details, message=f"{why}; {evidence}",
                                           wall_time_s=time.perf_counter() - wall))
    log.event(world.time, "close")
    grasp = close_and_lift(robot, "right", place.body_name, monitor)
    finish_with_grasp(station, world.time, grasp, log)
    return done(grasp.success, grasp.failure_reason,
                replace(details, grasp=grasp, wall_time_s=time.perf_counter() - wall))


def autonomous_trial_json(res: IRAutonomousResult) -> dict[str, Any]:
    """The JSON an experiment keeps of one autonomous trial (no traces)."""
    r = res.result
    d = r.details
    if not isinstance(d, IRAutonomousDetails):  # unreachable: nothing ran
        assert isinstance(d, UnreachableDetails)
        return {"success": r.success, "failure_reason": r.failure_reason, "message": d.message,
                **dict.fromkeys(("detected", "auto_closed", "closed_at_s", "first_detection_s",
                                 "hand_yaw_deg", "object_yaw_deg", "rise_m",
                                 "readings_at_end"))}
    return {
        "success": r.success,
        "failure_reason": r.failure_reason,
        "message": d.message,
        "detected": d.detected,
        "auto_closed": d.auto_closed,
        "closed_at_s": d.closed_at_s,
        "first_detection_s": d.first_detection_s,
        "hand_yaw_deg": d.hand_yaw_deg,
        "object_yaw_deg": d.object_yaw_deg,
        "rise_m": None if d.grasp is None else d.grasp.rise_m,
        "readings_at_end": list(d.readings_at_end),
    }
