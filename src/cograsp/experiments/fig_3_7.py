"""Experiment ``fig-3.7``: the tool frame's trajectory, full teleoperation vs gesture-based.

Thesis 3.3.2, Fig. 3.7 "The position of the tool frame during grasping": x, y, z of the tool
frame over time, from raising the arm at the start to lifting the object, (a) fully
teleoperated, (b) gesture-based. With the combined method "it turns to autonomous grasping at
5.04s, then picks up the object. The total time is 14.56s, which is almost half of the time
compared with using full teleoperation"; "y has large variation during grasping phase,
because the end-effector is first moved to a safe pre-grasp position".

One run of each mode on the can (same seed, so the same placement and the same operator):
``teleop`` and ``gesture`` scenarios; their tool logs (world frame) are the two panels. The
teleop scenario's log samples the tool at 30 Hz until the hand closes (its grasp check does
not log the lift); the gesture scenario's samples every 20 ms to the end.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cograsp.experiments.registry import Experiment, register

__all__ = ["FIG_3_7", "THESIS_SWITCH_S", "THESIS_TOTAL_S"]

THESIS_SWITCH_S = 5.04
"""Thesis 3.3.2: 'It turns to autonomous grasping at 5.04s'."""
THESIS_TOTAL_S = 14.56
"""Thesis 3.3.2: 'The total time is 14.56s'."""
THESIS_TELEOP_RATIO = 0.5
"""Thesis 3.3.2: the gesture-based total is 'almost half of the time' of full teleoperation."""
MODES = ("teleop", "gesture")


def _plan(quick: bool) -> list[dict[str, Any]]:
    return [{"mode": m, "object": "can"} for m in MODES]


def _run(params: dict[str, Any], seed: int) -> dict[str, Any]:
    from cograsp.experiments.table_3_3 import PLACEMENT

    x, y = PLACEMENT
    if params["mode"] == "teleop":
        from cograsp.scenarios.teleop import run_teleop

        result, _, log = run_teleop(params["object"], seed=seed, x=x, y=y)
    else:
        from cograsp.scenarios.gesture import run_gesture

        result, _, log = run_gesture(params["object"], seed=seed, x=x, y=y)
    return {
        "success": result.success,
        "failure_reason": result.failure_reason,
        "total_s": result.duration_s,
        "switch_s": result.details.get("switch_s"),
        "closed_at_s": result.details.get("closed_at_s"),
        "t": log.t,
        "p_world_tool": log.p_world_tool,
        "events": log.events,
    }


def _summarise(trials: list[dict[str, Any]]) -> dict[str, Any]:
    by = {t["params"]["mode"]: t for t in trials}
    tele, gest = by.get("teleop"), by.get("gesture")
    ratio = None
    if tele and gest and tele["total_s"]:
        ratio = gest["total_s"] / tele["total_s"]
    return {
        "switch_s": None if gest is None else gest["switch_s"],
        "total_s": None if gest is None else gest["total_s"],
        "teleop_total_s": None if tele is None else tele["total_s"],
        "gesture_over_teleop": ratio,
        "success": {m: by[m]["success"] for m in by},
    }


def _figure(doc: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    by = {t["params"]["mode"]: t for t in doc["trials"]}
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.2), sharex=True)
    titles = {"teleop": "(a) Full teleoperation", "gesture": "(b) Gesture-based"}
    for ax, mode in zip(axes, MODES, strict=True):
        tr = by.get(mode)
        if tr is None or not tr["t"]:
            ax.set_title(f"{titles[mode]}: no data")
            continue
        t = np.asarray(tr["t"])
        p = np.asarray(tr["p_world_tool"])
        for k, (name, color) in enumerate(
            zip("xyz", ("tab:red", "tab:green", "tab:blue"), strict=True)
        ):
            ax.plot(t, p[:, k], color=color, label=name)
        if tr.get("switch_s") is not None:
            ax.axvline(tr["switch_s"], color="k", ls="--", lw=1)
            ax.text(
                tr["switch_s"],
                ax.get_ylim()[1],
                f" switch {tr['switch_s']:.2f} s",
                va="top",
                fontsize=8,
            )
        elif tr.get("closed_at_s") is not None:
            ax.axvline(tr["closed_at_s"], color="k", ls=":", lw=1)
            ax.text(
                tr["closed_at_s"],
                ax.get_ylim()[1],
                f" hand closed {tr['closed_at_s']:.2f} s",
                va="top",
                fontsize=8,
            )
        status = "success" if tr["success"] else f"failed: {tr['failure_reason']}"
        ax.set_title(f"{titles[mode]}: total {tr['total_s']:.2f} s ({status})", fontsize=10)
        ax.set_ylabel("tool position [m, world]")
        ax.legend(loc="center right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("time [s]")
    fig.suptitle(
        f"Fig. 3.7: tool frame during grasping (thesis: switch {THESIS_SWITCH_S} s, "
        f"total {THESIS_TOTAL_S} s)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


FIG_3_7 = register(
    Experiment(
        id="fig-3.7",
        title="Tool-frame trajectory: full teleoperation vs gesture-based activation",
        thesis_section="3.3.2, Fig. 3.7",
        thesis={
            "switch_s": THESIS_SWITCH_S,
            "total_s": THESIS_TOTAL_S,
            "gesture_over_teleop": THESIS_TELEOP_RATIO,
        },
        plan=_plan,
        run_trial=_run,
        summarise=_summarise,
        figure=_figure,
    )
)
