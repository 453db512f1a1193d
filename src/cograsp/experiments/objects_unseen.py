"""Experiment ``objects-unseen``: the holding assistance and the literal rule on unseen objects.

Issue 19: per object of one split of the evaluation set (:mod:`cograsp.grasping.eval_set`;
by default ``holdout3``, :data:`DEFAULT_SPLIT`), handed over (a person holds it still in front
of the hand, thesis 3.4.4, Fig. A.3) and standing on the table, the autonomous IR trial of
:func:`cograsp.scenarios.ir.run_ir_autonomous` runs with the thesis' literal auto-close
(3.4.2, ``assistance="thesis"``, ``close_needs_edges=False``) and with the holding assistance
(``assistance="holds"``, :mod:`cograsp.grasping.hold_assist`) on the same seeds (paired by
object, placement and repeat). Reported: success, failure reason and time to grasp (the last
close's start). Target (issue): >= 70 % of test-set trials held. ``--set split=S`` runs another
split: ``dev`` (tuned on in every round), ``test`` (the test split of rounds 1-3), ``holdout``
and ``holdout2`` (drawn in rounds 3 and 4 before their tuning and run once each); round 6
tuned on all four, and ``holdout3`` (26 objects, drawn before round 6's tuning) is run once
with the settings frozen; ``holdout4`` (26 more, drawn after the freeze) once more with them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cograsp.experiments.registry import Experiment, register

__all__ = ["OBJECTS_UNSEEN"]

TRIALS = 3
"""Repeats per object, placement and assistance (full run)."""
QUICK_OBJECTS = 2
"""Objects of the quick plan (a smoke run)."""
DEFAULT_SPLIT = "holdout3"
"""The split the plan runs without ``--set split``: round 6's, drawn before its tuning and not
tuned on (the four earlier splits, all seen by then, are round 6's development pool; rounds 1-5
ran ``test`` by default)."""
ASSISTANCES = ("thesis", "holds")
PLACEMENTS = ("handover", "table")


def _plan(quick: bool, split: str = DEFAULT_SPLIT) -> list[dict[str, Any]]:
    from cograsp.grasping.eval_set import eval_objects

    names = [o.name for o in eval_objects(split)]  # type: ignore[arg-type]
    if quick:
        names = names[:QUICK_OBJECTS]
    n = 1 if quick else TRIALS
    places = ("handover",) if quick else PLACEMENTS
    return [{"split": split, "object": o, "placement": p, "assistance": a, "repeat": k}
            for o in names for p in places for k in range(n) for a in ASSISTANCES]


def _sweep(quick: bool, overrides: Any) -> list[dict[str, Any]]:
    """``--set split=dev`` (or test, holdout, holdout2, holdout3, holdout4, all): the plan on
    another split of the evaluation set."""
    from cograsp.errors import ConfigError
    from cograsp.grasping.eval_set import SPLITS

    splits = overrides.get("split") or (DEFAULT_SPLIT,)
    for s in splits:
        if s not in SPLITS:
            raise ConfigError(f"objects-unseen: split must be one of {', '.join(SPLITS)}, "
                              f"got {s!r}")
    return [t for s in splits for t in _plan(quick, s)]


def _run(params: dict[str, Any], seed: int) -> dict[str, Any]:
    from cograsp.grasping.eval_set import import_eval_object
    from cograsp.scenarios.ir import IRAutonomousConfig, autonomous_trial_json, run_ir_autonomous

    import_eval_object(params["object"])
    res = run_ir_autonomous(IRAutonomousConfig(
        params["object"], approach="side", centred=True, orientation=False, ratio=0.0,
        close_needs_edges=False, handover=params["placement"] == "handover",
        assistance=params["assistance"], table_clearance=True, settle=True), seed=seed)
    out = autonomous_trial_json(res)
    hold = getattr(res.result.details, "hold", None)
    if hold is not None:
        out["hold"] = hold
    return out


def _summarise(trials: list[dict[str, Any]]) -> dict[str, Any]:
    table: dict[str, dict[str, Any]] = {}
    for t in trials:
        p = t["params"]
        key = f"{p['assistance']}/{p['placement']}"
        row = table.setdefault(key, {"trials": 0, "held": 0, "reasons": {}, "time_to_grasp_s": []})
        row["trials"] += 1
        row["held"] += int(t["success"])
        if not t["success"]:
            r = t["failure_reason"] or "none"
            row["reasons"][r] = row["reasons"].get(r, 0) + 1
        elif t.get("closed_at_s") is not None:
            row["time_to_grasp_s"].append(t["closed_at_s"])
    for a in ASSISTANCES:
        rows = [v for k, v in table.items() if k.startswith(a + "/")]
        n = sum(r["trials"] for r in rows)
        table[a] = {"trials": n, "held": sum(r["held"] for r in rows),
                    "rate": None if n == 0 else sum(r["held"] for r in rows) / n}
    return {"by_condition": table, "target_rate": 0.70}


def _figure(doc: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cograsp.experiments.stats import wilson_interval

    m = doc["measured"]["by_condition"]
    keys = [k for k in m if "/" in k]
    rates = [m[k]["held"] / max(1, m[k]["trials"]) for k in keys]
    ci = [wilson_interval(m[k]["held"], m[k]["trials"]) for k in keys]
    err = [[r - c.low for r, c in zip(rates, ci, strict=True)],
           [c.high - r for r, c in zip(rates, ci, strict=True)]]
    splits = sorted({t["params"]["split"] for t in doc.get("trials", [])})
    objects = {t["params"]["object"] for t in doc.get("trials", [])}
    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.bar(keys, rates, yerr=err, capsize=4)
    ax.axhline(0.7, color="k", ls="--", lw=0.8, label="target 70 %")
    ax.set_ylabel("fraction held (Wilson 95 %)")
    ax.set_ylim(0, 1)
    ax.set_title(f"split {', '.join(splits)}: {len(objects)} objects", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


OBJECTS_UNSEEN = register(
    Experiment(
        id="objects-unseen",
        title="Unseen objects: the holding IR assistance vs the literal auto-close rule",
        thesis_section="3.4.2, 3.4.4 (issue 19)",
        thesis={"target_rate": 0.70, "by_condition": None,
                "note": "The thesis has no unseen-object set; the target (issue 19) is >= 70 % "
                        "of test-set trials held."},
        plan=_plan,
        run_trial=_run,
        summarise=_summarise,
        figure=_figure,
        paired_by=("split", "object", "placement", "repeat"),
        sweep=_sweep,
    )
)
