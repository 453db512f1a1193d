"""Tests of cograsp.stations.autonomy: the gesture-activated grasp's mode machine."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.errors import ConfigError
from cograsp.perception.pipeline import RecognisedObject
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import ObjectPlacement, World, WorldConfig
from cograsp.stations.autonomy import (
    AutonomousGrasp,
    Phase,
    StaticPerceiver,
    nearest_to_wrist,
)
from cograsp.stations.messages import OperatorCommand
from cograsp.stations.robot_station import Mode, RobotStation, RobotStationConfig

TICK = 1.0 / 30.0


def _known(name: str, p: np.ndarray, height: float = 0.122) -> RecognisedObject:
    T = np.eye(4)
    T[:3, 3] = p
    centroid = p + np.array([0.0, 0.0, height / 2])
    return RecognisedObject(name, T, p.copy(), 0.0, False, centroid, 0.001, 0.5, 500)


def _setup(objects, lift_m: float = 0.10, placements=()):
    world = World(WorldConfig(objects=tuple(placements)))
    robot = SimRobot(world)
    perceiver = StaticPerceiver(objects)
    station = RobotStation(
        robot,
        RobotStationConfig(
            on_close="autonomous", close_args={"perceiver": perceiver, "lift_m": lift_m}
        ),
    )
    return world, robot, station


def _run(world, robot, station, seconds, gesture_at=None, until=None):
    """Drive the station at 30 Hz with a closed operator hand (and a glove gesture)."""
    q4 = tuple(float(v) for v in robot.state().q_arm["right"][:4])
    seq = 0
    t_end = world.time + seconds
    while world.time < t_end:
        seq += 1
        gesture = "stop" if gesture_at is not None and world.time >= gesture_at else None
        closed = gesture is None
        cmd = OperatorCommand(world.time, seq, {"right": q4}, {"right": closed}, False, gesture)
        station.receive(cmd.to_json(), world.time)
        station.tick(world.time)
        if until is not None and until(station):
            return
        robot.run(TICK)


def test_closed_hand_runs_perceive_to_done_and_lifts() -> None:
    """Closing the hand starts the machine; it passes every phase in order and lifts the can."""
    place = ObjectPlacement("can", 0.42, -0.14)
    world, robot, station = _setup([], placements=[place])
    p, _ = world.object_pose(place.body_name)
    station.behaviour.perceiver.objects = [_known("can", p)]
    robot.command_hand("right", robot.hand_command["right"])
    _run(world, robot, station, 20.0, until=lambda s: s.mode in (Mode.DONE, Mode.FAILED))
    beh = station.behaviour
    assert isinstance(beh, AutonomousGrasp)
    assert station.mode is Mode.DONE, beh.failure
    phases = [tr.target for tr in beh.transitions]
    assert phases == [
        Phase.PERCEIVE,
        Phase.SELECT,
        Phase.PLAN,
        Phase.PREGRASP,
        Phase.APPROACH,
        Phase.GRASP,
        Phase.LIFT,
        Phase.DONE,
    ]
    times = [tr.t for tr in beh.transitions]
    assert times == sorted(times)
    assert [tr.target for tr in station.transitions] == [Mode.AUTONOMOUS, Mode.DONE]
    assert world.object_pose(place.body_name)[0][2] - p[2] > 0.07


def test_stop_gesture_aborts_to_teleoperation() -> None:
    """The glove's 'stop' during the approach hands the arm back to the operator."""
    world, robot, station = _setup([_known("can", np.array([0.42, -0.14, 0.70]))])
    _run(
        world,
        robot,
        station,
        3.0,
        gesture_at=1.0,
        until=lambda s: s.mode is Mode.TELEOP and len(s.transitions) > 1,
    )
    beh = station.behaviour
    assert station.mode is Mode.TELEOP
    assert beh.phase is Phase.TELEOP
    assert Phase.PREGRASP in [tr.target for tr in beh.transitions]
    assert "stop" in station.transitions[-1].reason


def test_unreachable_object_fails_with_the_ik_reason() -> None:
    """An object out of reach (even with the torso) ends in failed('unreachable: ...')."""
    world, robot, station = _setup([_known("can", np.array([1.4, -0.6, 0.70]))])
    _run(world, robot, station, 2.0, until=lambda s: s.mode is Mode.FAILED)
    assert station.mode is Mode.FAILED
    assert station.behaviour.failure.startswith("unreachable")
    assert station.transitions[-1].reason.startswith("unreachable")


def test_no_known_object_fails() -> None:
    """Nothing recognised: failed with a reason, the arm never moved off."""
    world, robot, station = _setup([])
    _run(world, robot, station, 1.0, until=lambda s: s.mode is Mode.FAILED)
    assert station.behaviour.failure == "no known object on the table"


def test_nearest_to_the_wrist_is_selected() -> None:
    """Selection is by distance to the wrist, not the perception order."""
    a = _known("can", np.array([0.40, 0.10, 0.70]))
    b = _known("tape", np.array([0.42, -0.15, 0.70]), 0.048)
    assert nearest_to_wrist([a, b], np.array([0.36, -0.22, 0.82])) is b
    assert nearest_to_wrist([], np.zeros(3)) is None


def test_autonomous_behaviour_needs_a_perceiver() -> None:
    """Without a perceiver the configuration error says how to give one."""
    with pytest.raises(ConfigError, match="perceiver"):
        AutonomousGrasp()
