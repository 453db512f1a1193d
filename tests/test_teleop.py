"""Tests of the full-teleoperation scenario (cograsp.scenarios.teleop)."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.scenarios.common import TrialResult
from cograsp.scenarios.teleop import (
    TELEOP_WRIST_DEG,
    VIA_STANDOFF_M,
    run_teleop,
    teleop_path,
)

DETAIL_KEYS = {
    "subject",
    "filter",
    "wrist_deg",
    "approach",
    "goal_world",
    "via_world",
    "via_reached",
    "closed_at_s",
    "tool_at_close",
    "object_at_close",
    "corrections",
    "rejected_messages",
    "placement",
    "wall_time_s",
}


@pytest.fixture(scope="module")
def trial() -> tuple[TrialResult, list[tuple[float, str]]]:
    result, _world, log = run_teleop("can", seed=1, x=0.42, y=-0.14)
    return result, log.events


def test_trial_runs_end_to_end(trial: tuple[TrialResult, list[tuple[float, str]]]) -> None:
    """One teleop trial returns a TrialResult with the documented details."""
    result, _ = trial
    assert isinstance(result, TrialResult)
    assert result.scenario == "teleop" and result.object == "can"
    assert DETAIL_KEYS <= set(result.details)
    assert result.success or result.failure_reason in (
        "missed",
        "slipped",
        "collided",
        "knocked_over",
        "unreachable",
    )
    assert np.asarray(result.details["tool_at_close"]).shape == (4, 4)


def test_via_point_before_grasp(trial: tuple[TrialResult, list[tuple[float, str]]]) -> None:
    """The operator reaches the via point beside the object before the grasp pose."""
    result, events = trial
    d = result.details
    assert len(d["via_reached"]) == 1
    t_via, p_tool = d["via_reached"][0]
    via, goal = np.asarray(d["via_world"][0]), np.asarray(d["goal_world"])
    # at the via point the hand is nearer the via point than the grasp pose
    assert np.linalg.norm(np.asarray(p_tool) - via) < np.linalg.norm(np.asarray(p_tool) - goal)
    names = [e for _, e in events]
    if d["closed_at_s"] is not None:
        assert names.index("via point") < names.index("close")
        assert t_via < d["closed_at_s"]


def test_side_path_geometry() -> None:
    """The side via point lies VIA_STANDOFF_M from the grasp pose, horizontally."""
    path = teleop_path("can", np.array([0.42, -0.14, 0.75]), 0.0, np.zeros(2), "side")
    dv = path.grasp - path.via[0]
    assert np.linalg.norm(dv) == pytest.approx(VIA_STANDOFF_M)
    assert abs(dv[2]) < 1e-9


def test_held_wrist_turns_the_palm_sideways() -> None:
    """With the held wrist and the forearm level and forward, the palm faces sideways (+y)."""
    from cograsp.robot.kinematics import fk_arm
    from cograsp.robot.limits import arm_limits

    q = np.deg2rad([90.0, 0.0, 0.0, 0.0, *TELEOP_WRIST_DEG])  # upper arm forward, straight
    palm_normal = fk_arm(q)[:3, 1]
    assert abs(palm_normal[1]) > 0.99  # +-y: facing sideways
    assert arm_limits().contains(q)
