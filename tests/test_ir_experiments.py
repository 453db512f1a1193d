"""The autonomous IR experiments (thesis 3.4.3-3.4.6): plans, one trial's JSON, the glass."""

from __future__ import annotations

import numpy as np

from cograsp.experiments.registry import get_experiment
from cograsp.scenarios.ir import IROperatorSource, ir_operator_goal

IR_EXPERIMENTS = ("objects", "table-3.5", "fig-3.15", "fig-3.18", "fig-3.20")


def _with_params(plan_item: dict, out: dict) -> dict:
    return {"params": plan_item, **out}


def test_objects_plan_covers_the_five_thesis_objects() -> None:
    """objects --quick: one trial each of cutter, tape, toy hand, marker and the glass."""
    plan = get_experiment("objects").plan(True)
    assert sorted(p["object"] for p in plan) == ["cutter", "glass", "marker", "tape", "toy_hand"]


def test_table_3_5_plan_samples_angles_within_0_to_180() -> None:
    """table-3.5 --quick: one trial per angle, angles of Table 3.5's 15 deg grid."""
    plan = get_experiment("table-3.5").plan(True)
    angles = [p["angle_deg"] for p in plan]
    assert len(angles) == len(set(angles)) >= 3
    assert all(a % 15 == 0 and 0 <= a <= 180 for a in angles)
    full = get_experiment("table-3.5").plan(False)
    assert len(full) == 13 * 5


def test_fig_3_15_plan_is_a_grid_over_box_6cm_and_the_can() -> None:
    """fig-3.15 --quick: the same x-y grid for box_6cm and the can."""
    plan = get_experiment("fig-3.15").plan(True)
    grids = {o: {(p["x"], p["y"]) for p in plan if p["object"] == o} for o in ("box_6cm", "can")}
    assert grids["box_6cm"] == grids["can"]
    assert len(plan) == 2 * len(grids["can"])
    assert len({x for x, _ in grids["can"]}) > 2 and len({y for _, y in grids["can"]}) > 2


def test_fig_3_18_plan_has_yaw_samples_and_table_angles() -> None:
    """fig-3.18 --quick: yaw samples within +-45 deg and Table 3.5's failing angles."""
    plan = get_experiment("fig-3.18").plan(True)
    yaws = [p["angle_deg"] for p in plan if p["kind"] == "yaw"]
    table = [p["angle_deg"] for p in plan if p["kind"] == "table"]
    assert min(yaws) == -45.0 and max(yaws) == 45.0
    assert set(table) == {105, 120, 135}
    full = get_experiment("fig-3.18").plan(False)
    assert len([p for p in full if p["kind"] == "yaw"]) == 7


def test_fig_3_20_plan_is_one_tracking_trial() -> None:
    """fig-3.20: a single tracking trial of one object."""
    plan = get_experiment("fig-3.20").plan(True)
    assert len(plan) == 1 and "object" in plan[0]


def test_table_3_5_trial_gives_success_per_angle() -> None:
    """One table-3.5 trial summarises to measured.success[angle_deg] and attempts[angle_deg]."""
    exp = get_experiment("table-3.5")
    params = {"angle_deg": 0, "repeat": 0}
    out = exp.run_trial(params, 0)
    assert isinstance(out["success"], bool) and out["detected"]
    m = exp.summarise([_with_params(params, out)])
    assert m["attempts"] == {"0": 1}
    assert m["success"]["0"] in (0, 1)
    assert set(m["success"]) <= set(exp.thesis["success"])


def test_fig_3_15_summary_has_x_and_y_extent_per_object() -> None:
    """fig-3.15 summarises to measured.extent_cm[object] = {"x", "y"} (from trial JSON)."""
    exp = get_experiment("fig-3.15")
    plan = exp.plan(True)
    trials = [_with_params(p, {"success": p["x"] == 0.01 and p["y"] in (-0.06, -0.03),
                                "detected": True, "failure_reason": "missed"}) for p in plan]
    m = exp.summarise(trials)
    for o in ("box_6cm", "can"):
        assert set(m["extent_cm"][o]) == {"x", "y"}
    assert m["extent_cm"]["can"]["x"] == 3.0  # one grid column of the 3 cm quick step
    assert m["extent_cm"]["can"]["y"] == 6.0


def test_glass_is_never_detected_in_objects() -> None:
    """objects: the transparent glass is not seen by the IR sensors, so it is not grasped."""
    exp = get_experiment("objects")
    params = {"object": "glass", "repeat": 0}
    out = exp.run_trial(params, 0)
    assert not out["detected"] and not out["success"]
    m = exp.summarise([_with_params(params, out)])
    assert m["detected"]["glass"] == 0 and m["grasped"]["glass"] is False


def test_ir_operator_reaches_the_via_point_beside_before_the_grasp_pose() -> None:
    """IROperatorSource: arriving at a via point sets the next goal instead of closing."""
    goal = ir_operator_goal("can", np.array([0.42, -0.25, 0.7]))
    beside = goal + np.array([0.0, -0.07, 0.0])
    src = IROperatorSource("default", seed=0, goal_world=beside + (0.0, 0.0, 0.08),
                           goals=(beside, goal), instructed=True)
    with src:
        src.read()
        src.operator.closed, src.operator.closed_at_s = True, 0.0  # "arrived" at the first
        src.read()
        np.testing.assert_allclose(src.operator.goal_world, beside)
        assert not src.closed
        src.operator.closed, src.operator.closed_at_s = True, 0.1
        src.read()
        np.testing.assert_allclose(src.operator.goal_world, goal)
        assert not src.closed
