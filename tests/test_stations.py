"""Operator commands on the wire, and the robot station's safety behaviour."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cograsp.errors import InvalidMessage
from cograsp.robot.interface import HandCommand
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import World, WorldConfig
from cograsp.stations.messages import OperatorCommand
from cograsp.stations.robot_station import Mode, RobotStation, RobotStationConfig


def _cmd(
    seq: int, q=(0.5, 0.2, 0.0, 1.2), closed: bool | None = False, t: float | None = None
) -> OperatorCommand:
    return OperatorCommand(seq / 30 if t is None else t, seq, {"right": q}, {"right": closed})


def test_command_json_round_trip() -> None:
    """A command survives to_json / from_json unchanged."""
    c = OperatorCommand(
        1.5, 7, {"right": (0.1, 0.2, 0.3, 0.4), "left": None}, {"right": True}, True, "stop"
    )
    assert OperatorCommand.from_json(c.to_json()) == c


@pytest.mark.parametrize(
    ("payload", "field"),
    [
        ("{not json", "not JSON"),
        ("[1, 2]", "JSON object"),
        ('{"t": "now", "seq": 1}', "'t'"),
        ('{"t": 1.0, "seq": -1}', "'seq'"),
        ('{"t": 1.0, "seq": 1, "q_arm": {"right": [1, 2, 3]}}', "q_arm.right"),
        ('{"t": 1.0, "seq": 1, "q_arm": {"right": [1, 2, 3, NaN]}}', "q_arm.right[3]"),
        ('{"t": 1.0, "seq": 1, "q_arm": {"middle": [1, 2, 3, 4]}}', "unknown side"),
        ('{"t": 1.0, "seq": 1, "hand_closed": {"right": "yes"}}', "hand_closed.right"),
        ('{"t": 1.0, "seq": 1, "gesture": "wave"}', "'gesture'"),
        ("x" * 5000, "exceeds"),
    ],
)
def test_malformed_command_names_the_field(payload: str, field: str) -> None:
    """Each malformed message raises InvalidMessage naming what was wrong."""
    with pytest.raises(InvalidMessage, match=field.replace("[", r"\[").replace("]", r"\]")):
        OperatorCommand.from_json(payload)


@pytest.fixture()
def station() -> tuple[RobotStation, SimRobot, World]:
    world = World(WorldConfig())
    robot = SimRobot(world)
    return RobotStation(robot, RobotStationConfig()), robot, world


def test_malformed_messages_are_dropped_and_robot_unharmed(station) -> None:
    """Garbage on the link is dropped with a logged reason; the arm stays within its limits."""
    st, robot, world = station
    rng = np.random.default_rng(0)
    for _ in range(200):
        junk = rng.bytes(int(rng.integers(1, 300)))
        assert not st.receive(junk, world.time)
        st.tick(world.time)
        robot.run(1 / 30)
    assert len(st.rejected) == 200
    q = world.data.qpos[world.arms["right"].qpos]
    assert robot.limits.contains(q, tol=np.deg2rad(0.5))
    assert st.mode is Mode.TELEOP


def test_station_forwards_angles_and_holds_the_wrist(station) -> None:
    """Teleoperation sets J0..J3 from the command and the configured wrist for J4..J6."""
    st, robot, world = station
    st.receive(_cmd(1).to_json(), world.time)
    st.tick(world.time)
    goal = robot.goal_of("right")
    assert np.allclose(goal[:4], (0.5, 0.2, 0.0, 1.2))
    assert np.allclose(goal[4:], np.deg2rad(st.config.wrist_deg))


def test_stale_and_repeated_commands_are_ignored(station) -> None:
    """A command whose seq is not newer than the last one is dropped."""
    st, robot, world = station
    assert st.receive(_cmd(5), 0.0)
    assert not st.receive(_cmd(5, q=(1.0, 1.0, 1.0, 1.0)), 0.0)
    assert not st.receive(_cmd(3), 0.0)
    assert st.last_command is not None and st.last_command.seq == 5


def test_watchdog_holds_when_the_link_goes_quiet(station) -> None:
    """After command_timeout_s without commands the arm goal is no longer updated."""
    st, robot, world = station
    st.receive(_cmd(1, q=(0.3, 0.2, 0.0, 1.2)), 0.0)
    st.tick(0.0)
    robot.set_arm_target("right", np.array([0.3, 0.2, 0.0, 1.2, 0.0, 0.0, 0.0]))
    st.tick(1.0)  # 1 s later, no new command: hold
    assert st.watchdog_tripped
    st.receive(_cmd(2, q=(0.6, 0.2, 0.0, 1.2)), 1.1)
    st.tick(1.1)
    assert not st.watchdog_tripped and np.isclose(robot.goal_of("right")[0], 0.6)


def test_closing_is_debounced_then_closes_the_robot_hand(station) -> None:
    """Two 'closed' frames do nothing; the third closes the robot hand and leaves teleop."""
    st, robot, world = station
    for seq in (1, 2):
        st.receive(_cmd(seq, closed=True), seq / 30)
        st.tick(seq / 30)
    assert st.mode is Mode.TELEOP
    st.receive(_cmd(3, closed=True), 0.1)
    st.tick(0.1)
    assert st.mode is Mode.GRASPING and robot.hand_command["right"] is HandCommand.CLOSE
    assert st.transitions[-1].reason == "operator closed the hand"


def test_untracked_arm_holds_its_goal(station) -> None:
    """A command whose arm is not tracked (null) leaves the arm goal as it was."""
    st, robot, world = station
    before = robot.goal_of("right")
    st.receive(OperatorCommand(0.0, 1, {"right": None}, {}), 0.0)
    st.tick(0.0)
    assert np.allclose(robot.goal_of("right"), before)


def test_teleop_demo_writes_a_replayable_recording(tmp_path) -> None:
    """`cograsp demo --scenario teleop` writes summary.json and a session MCAP that replays."""
    from cograsp.cli import main
    from cograsp.operator.recording import ReplaySource
    from cograsp.operator.skeleton import SkeletonFrame

    code = main(["demo", "--scenario", "teleop", "--object", "tape", "--out", str(tmp_path)])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scenario"] == "teleop" and code in (0, 1)
    assert summary["success"] == (code == 0)
    frames = 0
    with ReplaySource(tmp_path / "session.mcap") as src:
        while (item := src.read()) is not None:
            frames += isinstance(item, SkeletonFrame)
    assert frames > 30


def test_glove_closed_gesture_closes_the_hand(station) -> None:
    """Three frames with the glove's 'closed' gesture close the robot hand like the cloud does."""
    st, robot, world = station
    for seq in (1, 2, 3):
        cmd = OperatorCommand(seq / 30, seq, {"right": (0.5, 0.2, 0.0, 1.2)}, {}, False, "closed")
        st.receive(cmd, seq / 30)
        st.tick(seq / 30)
    assert st.mode is Mode.GRASPING and robot.hand_command["right"] is HandCommand.CLOSE
