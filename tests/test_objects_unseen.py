"""Experiment objects-unseen: paired assistances on the evaluation set's splits (issue 19)."""

import pytest

from cograsp.errors import ConfigError
from cograsp.experiments.objects_unseen import _plan, _summarise
from cograsp.experiments.registry import EXPERIMENTS, PlanOverrides


def test_plan_pairs_both_assistances_per_trial():
    """Every object, placement and repeat is planned once with each assistance."""
    plan = _plan(quick=False)
    keys = {(t["object"], t["placement"], t["repeat"]) for t in plan}
    assert len(plan) == 2 * len(keys)


def test_plan_uses_the_holdout3_split_by_default():
    """The default plan runs holdout3's 26 objects, none of the four splits round 6 tuned on."""
    from cograsp.grasping.eval_set import eval_objects

    tuned = {o.name for s in ("dev", "test", "holdout", "holdout2") for o in eval_objects(s)}
    planned = {t["object"] for t in _plan(quick=False)}
    assert len(planned) == 26 and not tuned & planned


def test_sweep_refuses_an_unknown_split():
    """--set split=train is refused with the valid splits named."""
    exp = EXPERIMENTS.get("objects-unseen")
    with pytest.raises(ConfigError, match="dev, test, holdout, holdout2, holdout3, holdout4, all"):
        exp.sweep(False, PlanOverrides((("split", ("train",)),)))  # type: ignore[misc]


def test_summary_counts_held_trials_per_assistance():
    """The summary's rate is held over trials of that assistance."""
    trials = [{"params": {"assistance": a, "placement": "handover"}, "success": ok,
               "failure_reason": None if ok else "missed", "closed_at_s": 1.0}
              for a, ok in (("holds", True), ("holds", False), ("thesis", False))]
    m = _summarise(trials)["by_condition"]
    assert m["holds"]["rate"] == 0.5 and m["thesis"]["rate"] == 0.0


def test_sweep_plans_the_holdout_split():
    """--set split=holdout plans the holdout objects only, 13 of them."""
    from cograsp.grasping.eval_set import eval_objects

    exp = EXPERIMENTS.get("objects-unseen")
    plan = exp.sweep(False, PlanOverrides((("split", ("holdout",)),)))  # type: ignore[misc]
    names = {t["object"] for t in plan}
    assert names == {o.name for o in eval_objects("holdout")} and len(names) == 13


def test_sweep_plans_the_holdout2_split():
    """--set split=holdout2 plans the round-4 holdout objects only, 13, none of holdout's."""
    from cograsp.grasping.eval_set import eval_objects

    exp = EXPERIMENTS.get("objects-unseen")
    plan = exp.sweep(False, PlanOverrides((("split", ("holdout2",)),)))  # type: ignore[misc]
    names = {t["object"] for t in plan}
    assert names == {o.name for o in eval_objects("holdout2")} and len(names) == 13
    assert names.isdisjoint(o.name for o in eval_objects("holdout"))


def test_sweep_plans_the_holdout3_split():
    """--set split=holdout3 plans the round-6 holdout objects only, 26, none seen before."""
    from cograsp.grasping.eval_set import eval_objects

    exp = EXPERIMENTS.get("objects-unseen")
    plan = exp.sweep(False, PlanOverrides((("split", ("holdout3",)),)))  # type: ignore[misc]
    names = {t["object"] for t in plan}
    assert names == {o.name for o in eval_objects("holdout3")} and len(names) == 26
    seen = {o.name for s in ("dev", "test", "holdout", "holdout2") for o in eval_objects(s)}
    assert names.isdisjoint(seen)
