"""Experiment ``fig-3.20``: the hand tracks an object moved around a 15 x 15 cm square.

Thesis 3.4.6, Fig. 3.20-3.21: a box is translated by hand along the edge of a 15 cm x 15 cm
rectangle in the x-y plane while the autonomous assistance keeps the hand at its pre-grasp;
the paths of sensor 3 and of a point A on the object are plotted; sensor 3 follows A with an
offset that changes with which sensors see the object. The thesis gives no error numbers.

Here: the can, ``side`` approach (map axes as fig-3.15: world x across the face, world y the
depth along the sensors' axis), moved kinematically (:meth:`World.set_object_motion`) after
``HOLD_S`` at ``SPEED_M_S`` along the square's four sides, +x, +y (away from the hand), -x,
-y; autonomous mode (r = 0), auto-close off (the hand must not grasp a moving object).
Tracking error: the change of the sensor-3-to-object offset in the x-y plane from its value
when the motion starts (RMS and maximum), and the mean offset.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cograsp.experiments.registry import Experiment, register

__all__ = ["FIG_3_20", "SIDE_M", "square_motion"]

SIDE_M = 0.15
"""Thesis 3.4.6: a 15 cm x 15 cm rectangle."""

SPEED_M_S = 0.02
"""Object speed [m/s] along the square (design choice: a slow hand-guided push; the thesis does
not give its speed)."""

HOLD_S = 2.0
"""The object rests this long [s] first, so that the hand reaches its pre-grasp."""

FloatArray = NDArray[np.float64]


def square_motion(p0: FloatArray, t0: float, side: float = SIDE_M, speed: float = SPEED_M_S,
                  hold: float = HOLD_S) -> Any:
    """ObjectMotion: rest at p0 until t0 + hold, then the square +x, +y, -x, -y at ``speed``."""
    legs = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    leg_s = side / speed
    quat = np.array([1.0, 0.0, 0.0, 0.0])

    def motion(t: float) -> tuple[FloatArray, FloatArray]:
        s = min(max(t - t0 - hold, 0.0), 4 * leg_s)
        p = np.asarray(p0, dtype=float).copy()
        for k in range(4):
            ds = min(max(s - k * leg_s, 0.0), leg_s)
            p += legs[k] * ds * speed
        return p, quat

    return motion


def total_time_s() -> float:
    """Length [s] of one tracking trial."""
    return HOLD_S + 4 * SIDE_M / SPEED_M_S + 1.0


def _plan(quick: bool) -> list[dict[str, Any]]:
    return [{"object": "can"}]


def _run(params: dict[str, Any], seed: int) -> dict[str, Any]:
    from cograsp.scenarios.ir import IR_PLACEMENT, run_ir_autonomous
    from cograsp.sim.world import TABLE_TOP_Z

    p0 = np.array([IR_PLACEMENT[0], IR_PLACEMENT[1], TABLE_TOP_Z + 0.0005])
    res = run_ir_autonomous(params["object"], seed=seed, approach="side", ratio=0.0,
                            motion=square_motion(p0, 0.0), duration_s=total_time_s(),
                            record=True, auto_close=False)
    t = np.array(res.t)
    s3 = np.array(res.p_sensor3)[:, :2]
    obj = np.array(res.p_object)[:, :2]
    moving = t >= HOLD_S
    offset = s3 - obj
    err = np.linalg.norm(offset - offset[moving][0], axis=1)[moving]
    return {
        "t": t.tolist(), "sensor3_xy": s3.tolist(), "object_xy": obj.tolist(),
        "rms_error_m": float(np.sqrt(np.mean(err**2))), "max_error_m": float(err.max()),
        "mean_offset_m": offset[moving].mean(axis=0).tolist(),
        "detected_to_end": bool(res.arbiter.trace and res.arbiter.trace[-1].phase != "teleop"),
        "success": True,
    }


def _summarise(trials: list[dict[str, Any]]) -> dict[str, Any]:
    t = trials[0]
    return {"rms_error_cm": round(100 * t["rms_error_m"], 2),
            "max_error_cm": round(100 * t["max_error_m"], 2),
            "mean_offset_cm": [round(100 * v, 2) for v in t["mean_offset_m"]],
            "tracked_to_end": t["detected_to_end"]}


def _figure(doc: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr = doc["trials"][0]
    t = np.array(tr["t"])
    s3 = 100 * np.array(tr["sensor3_xy"])
    ob = 100 * np.array(tr["object_xy"])
    fig = plt.figure(figsize=(11, 4.2))
    ax = fig.add_subplot(1, 2, 1)
    ax.plot(ob[:, 0], ob[:, 1], "b-", label="object (centre)")
    ax.plot(s3[::5, 0], s3[::5, 1], "g*", ms=4, label="sensor 3")
    ax.set_xlabel("x [cm] (world)")
    ax.set_ylabel("y [cm] (world)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7)
    m = doc["measured"]
    ax.set_title(f"Tracking a moving {tr['params']['object']} (Fig. 3.20), simulation: RMS "
                 f"{m['rms_error_cm']} cm, max {m['max_error_cm']} cm, tracked to the end: "
                 f"{m['tracked_to_end']}\n(thesis: sensor 3 follows the object with an offset; "
                 "no error numbers)", fontsize=8)
    for k, name in enumerate("xy"):
        a = fig.add_subplot(2, 2, 2 + 2 * k)
        a.plot(t, ob[:, k], "b-", label="object")
        a.plot(t, s3[:, k], "g-", label="sensor 3")
        a.set_ylabel(f"{name} [cm]")
        if k == 1:
            a.set_xlabel("t [s]")
        a.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


FIG_3_20 = register(
    Experiment(
        id="fig-3.20",
        title="Tracking an object moved around a 15 x 15 cm square",
        thesis_section="3.4.6, Fig. 3.20-3.21",
        thesis={"rms_error_cm": None, "max_error_cm": None, "mean_offset_cm": None,
                "tracked_to_end": True,
                "note": "The thesis shows the paths (sensor 3 follows point A with an offset "
                "that grows when sensor 1 also sees the object); no error numbers."},
        plan=_plan,
        run_trial=_run,
        summarise=_summarise,
        figure=_figure,
    )
)
