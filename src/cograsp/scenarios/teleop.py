"""Scenario ``teleop``: full teleoperation (thesis 2.1, 3.2, Table 3.3's first row).

A simulated operator (:mod:`cograsp.operator.human`) watches the robot through the head camera
and drives the right arm by moving their own; the skeleton goes through the operator station
(retargeting eq. 2.2-2.11, One Euro or mean-5 filter, hand state eq. 2.1 from the operator's
hand cloud), crosses the link as JSON, and the robot station sends J0..J3 to the arm with the
wrist J4..J6 held (the thesis teleoperates four joints). When the operator closes the hand the
robot closes its own; the grasp check then lifts and judges (one definition for every mode).

The operator aims the robot hand where a grasp from above needs it (the grasp database's
``top`` pose): with the wrist held, the palm faces down when the forearm is level, so full
teleoperation can only grasp from above (issue: known objects).

The operator is read through the skeleton-source interface (``open_source("simulated")``),
as a live tracker or a recording would be; the hand state is classified every frame from the
operator's hand cloud (see :mod:`cograsp.operator.simulated_source`).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cograsp.grasping.catalog import get_object
from cograsp.grasping.grasp_db import plan_grasp
from cograsp.operator.hand_state import classify_hand
from cograsp.operator.human import FRAME_RATE_HZ, OperatorObservation
from cograsp.operator.recording import RecordingWriter
from cograsp.operator.simulated_source import SimulatedOperatorSource
from cograsp.robot.interface import HandCommand
from cograsp.scenarios import register_scenario
from cograsp.scenarios.common import TrajectoryLog, TrialResult, shoulder_position
from cograsp.sim.grasp_check import GraspMonitor, close_and_lift
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import TABLE_TOP_Z, ObjectPlacement, World, WorldConfig
from cograsp.stations.operator_station import OperatorStation
from cograsp.stations.robot_station import Mode, RobotStation, RobotStationConfig

__all__ = ["TELEOP_PLACEMENT", "run_teleop", "teleop_goal"]

TELEOP_PLACEMENT = (0.42, -0.25)
"""Object footprint centre [m, world] for teleoperation trials: in front of the right arm."""

TELEOP_TIMEOUT_S = 40.0  # the operator gives up after this long (thesis trials took ~30 s)

APPROACH_ABOVE_M = 0.08
"""The operator first brings the hand this far above the grasp point, then lowers it: the
approach phase of a reach-to-grasp, the final transport along the grasp's approach axis
(Jeannerod 1984; Paulignan et al. 1991). Design choice within a hand length."""


def teleop_goal(
    object_name: str, p_world_object: np.ndarray, yaw: float, q_torso: np.ndarray
) -> np.ndarray:
    """Where the operator wants the robot's tool point: the grasp-from-above pose (3,) [m]."""
    top = replace(get_object(object_name), grasp_class="top")
    plan = plan_grasp(top, p_world_object, yaw, shoulder_position(q_torso), TABLE_TOP_Z)
    return plan.T_world_grasp[:3, 3].copy()


@register_scenario("teleop", "full teleoperation by a simulated operator", records=True)
def run_teleop(
    object_name: str = "can",
    seed: int = 0,
    subject: str = "default",
    filter_name: str = "one_euro",
    recording: Path | None = None,
    x: float | None = None,
    y: float | None = None,
) -> tuple[TrialResult, World, TrajectoryLog]:
    """One full-teleoperation trial; optionally records the session to an MCAP file."""
    wall = time.perf_counter()
    rng = np.random.default_rng(seed)
    x0 = TELEOP_PLACEMENT[0] if x is None else x
    y0 = TELEOP_PLACEMENT[1] if y is None else y
    jitter = rng.uniform(-0.02, 0.02, 2)
    yaw = float(rng.uniform(-0.3, 0.3))
    place = ObjectPlacement(object_name, x0 + jitter[0], y0 + jitter[1], yaw)
    world = World(WorldConfig(objects=(place,)))
    robot = SimRobot(world)
    robot.command_hand("right", HandCommand.PRESHAPE)
    station = RobotStation(robot, RobotStationConfig(side="right", on_close="close_hand"))
    ops = OperatorStation(filter_name=filter_name)
    q_home = robot.state().q_arm["right"]
    ops.reset_arm(q_home[:4], robot.state().q_arm["left"][:4])
    p_obj, _ = world.object_pose(place.body_name)
    goal = teleop_goal(object_name, p_obj, yaw, robot.state().q_torso)
    above = goal + (0.0, 0.0, APPROACH_ABOVE_M)
    source = SimulatedOperatorSource(
        subject, seed=int(rng.integers(2**32)), goal_world=above, q_arm=q_home[:4]
    )
    source.connect()
    operator = source.operator
    operator.set_goal(above, 0.0, close_on_arrival=False)
    monitor = GraspMonitor(robot, place.body_name)
    log = TrajectoryLog()
    log.event(0.0, "teleoperation")
    writer = RecordingWriter(recording) if recording is not None else None
    cam = world.model.camera("head_camera").id
    dt_frame = 1.0 / FRAME_RATE_HZ
    steps = 0
    frame_no = 0
    try:
        while world.time < TELEOP_TIMEOUT_S and station.mode is Mode.TELEOP:
            frame_no += 1
            if operator.arrived and not operator.close_on_arrival:  # over the object: lower
                operator.set_goal(goal, world.time, close_on_arrival=True)
                log.event(world.time, "lower")
            T_cam = np.eye(4)
            T_cam[:3, 3] = world.data.cam_xpos[cam]
            T_cam[:3, :3] = world.data.cam_xmat[cam].reshape(3, 3)
            source.observe(OperatorObservation(world.tool_pose("right")[:3, 3], T_cam))
            frame = source.read()
            cloud = source.hand_cloud()
            hand = classify_hand(cloud.cloud, cloud.p_hand_joint).state
            cmd = ops.step(frame, hand_right=hand)
            station.receive(cmd.to_json(), world.time)
            station.tick(world.time)
            if writer is not None:
                writer.write_frame(frame)
                writer.write_hand_state(
                    frame.timestamp_s, "right", hand.value, operator_closed=source.closed
                )
                q4 = cmd.q_arm.get("right")
                if q4 is not None:
                    writer.write_command(frame.timestamp_s, "right", list(q4))
            # physics until the next tracker frame
            t_next = frame_no * dt_frame
            while world.time < t_next - 1e-9:
                robot.tick()
                world.step(1)
                steps += 1
                if steps % 10 == 0:
                    monitor.observe()
            log.sample(robot)
    finally:
        source.close()
        if writer is not None:
            writer.close()
    if station.mode is not Mode.GRASPING:
        station.finish(world.time, False, "operator never closed the hand")
        result = TrialResult(
            "teleop",
            object_name,
            False,
            world.time,
            "missed",
            seed,
            {"message": "the operator did not close the hand in time", "subject": subject},
        )
        return result, world, log
    log.event(world.time, "close")
    grasp = close_and_lift(robot, "right", place.body_name, monitor)
    station.finish(world.time, grasp.success, grasp.failure_reason or "lifted")
    log.event(world.time, "done")
    p_tool = world.tool_pose("right")[:3, 3]
    details = {
        **grasp.details,
        "rise_m": grasp.rise_m,
        "subject": subject,
        "filter": filter_name,
        "closed_at_s": operator.closed_at_s,
        "goal_world": goal.tolist(),
        "corrections": operator.n_corrections,
        "rejected_messages": len(station.rejected),
        "tool_at_end": p_tool.tolist(),
        "placement": [place.x, place.y, place.yaw],
        "wall_time_s": time.perf_counter() - wall,
    }
    return (
        TrialResult(
            "teleop", object_name, grasp.success, world.time, grasp.failure_reason, seed, details
        ),
        world,
        log,
    )
