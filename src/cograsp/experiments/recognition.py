"""Experiment ``recognition``: known objects identified and posed on the MuJoCo table Kinect.

Thesis 2.2.1 (eq. 2.16-2.17) and 2.2.2 (eq. 2.18): the robot side segments the table, splits
the points above it into clusters, registers each cluster by 2D ICP (theta, p_x, p_y) against
a database of the catalog's known objects, gives a cluster that matches the object's ID and
pose, and drops one that matches nothing as unknown; poses go to the base frame through the
*calibrated* T_base_camera. The thesis reports no accuracy for this step; the targets are the
issue's ("Known objects": >= 95 % correct IDs, <= 1 cm and <= 5 deg).

Each trial builds a World with 1-3 catalog objects at random placements: footprint centres
uniform in PLACEMENT_X_M x PLACEMENT_Y_M (in the table Kinect's view and the robot's
workspace), each entirely beyond the Kinect's minimum range, random yaw, footprints at least
MIN_GAP_M apart (the thesis' assumption), none touching the robot at its home posture. Objects
may hide one another or sit under the robot's hands: each one's visible fraction (MuJoCo
segmentation, with and without the rest) is recorded, and the accuracy is also given over the
objects in full view (VISIBLE_MIN). The scene is static (objects at their placements, no
physics step). It renders one Kinect frame and runs the robot side's perception
(:class:`cograsp.sim.perception.SimTablePerception`: self-filter, table, clusters, ICP) with
the calibration of :func:`cograsp.scenarios.gesture.session_calibration` (once per process,
as in the gesture scenario; ~8 s).

Scoring, per placed object: the recognised object whose footprint centre is nearest the true
footprint centre, if within MATCH_RADIUS_M, is its detection. A known object is *correct* when
that detection has its name, *wrong* when another, a *miss* when there is none. Position
error: the 3D distance between the recognised object origin (bottom centre, on the table
plane) and the true one, both in the world (= base) frame; the footprint (x, y) error is
reported beside it. Yaw error: modulo the model's symmetry period, for objects whose yaw the
recogniser reports as defined; the tape's is defined (its 12-box ring has a 30 deg period) but
not observable (the ring's facets deviate from a circle by ~2 mm, the Kinect's noise), so it is
reported apart (``yaw_observable: False``) and kept out of the yaw target. An unknown object
is *dropped* when no recognised object lies within MATCH_RADIUS_M of it; whether the camera saw
it at all (an unknown cluster there) is reported too: the transparent glass is not rendered in
the depth image (IR-invisible geom group), as a Kinect's IR pattern passes through glass.

The catalog's known objects (can, bottle, tape, bowl) are all rotationally symmetric or nearly
so, so the catalog series cannot test the 5 deg target. A second series, ``yaw``, adds the two
catalog boxes with a defined yaw (``box_wide``: period 180 deg; ``box``: square, 90 deg) to
the database and places one of them with 0-2 known objects: the yaw target is measured there.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from cograsp.experiments.registry import Experiment, register

__all__ = [
    "KNOWN_OBJECTS",
    "MATCH_RADIUS_M",
    "MIN_GAP_M",
    "PLACEMENT_X_M",
    "PLACEMENT_Y_M",
    "RECOGNITION",
    "TARGETS",
    "UNKNOWN_OBJECTS",
    "YAW_OBJECTS",
]

KNOWN_OBJECTS = ("can", "plastic_bottle", "tape", "bowl")
"""The catalog's known objects (``ObjectSpec.known``): the database of the catalog series."""
UNKNOWN_OBJECTS = ("box", "cutter", "toy_hand", "marker", "cube", "glass")
"""Non-database catalog objects placed among the known ones: the recogniser must drop them."""
YAW_OBJECTS = ("box_wide", "box")
"""Catalog objects with an observable yaw, added to the database in the ``yaw`` series."""
YAW_UNOBSERVABLE = {
    "tape": "12-box ring: 30 deg period, facets ~2 mm off a circle (Kinect noise)",
}
"""Objects whose yaw the recogniser reports but cannot observe: their yaw error is reported
apart and not held to the yaw target."""

PLACEMENT_X_M = (0.30, 0.55)
"""Footprint centres [m, world x]: from just in front of the robot's hands to where the table
top leaves the Kinect's view (its 0.8 m minimum range, at x = 0.63 m); each object is further
held entirely beyond that range (see MIN_RANGE_MARGIN_M), which caps the 20.5 cm bottle at
x = 0.43 m, the tape at 0.54 m."""
MIN_RANGE_MARGIN_M = 0.01
"""A placement keeps the object's nearest point (top rim toward the camera) this much [m]
beyond the Kinect's minimum range: a top nearer than that is cut from the frame (a bottle at
x = 0.49 m loses its top 2 cm and is not recognised), which is not what this experiment
measures."""
PLACEMENT_Y_M = (-0.40, 0.20)
"""Footprint centres [m, world y]: the right arm's table workspace, as the calibration's
error box (cograsp.sim.perception.WORKSPACE_BOX)."""
MIN_GAP_M = 0.03
"""Smallest gap [m] between two objects' footprints (thesis 2.2.1: 'the distance between two
objects is more than 3 cm')."""
VISIBLE_MIN = 0.9
"""An object is *in full view* when at least this fraction of the pixels it would cover alone
(no robot, no other object) are its own in the frame; the rest are occluded by another object
or by the robot's hands, which at the home posture hang over the near end of the table."""
MATCH_RADIUS_M = 0.05
"""A recognised object is the detection of a placed one when its footprint centre lies within
this distance [m] of the true footprint centre (our choice: half a footprint)."""
TARGETS = {"id_accuracy_min": 0.95, "pos_err_max_m": 0.01, "yaw_err_max_deg": 5.0}
"""The issue's targets ('Known objects'): the thesis gives none."""

TRIALS = 120
"""Trials of the catalog series (full run; 1, 2 or 3 objects in turn)."""
YAW_TRIALS = 24
"""Trials of the yaw series (full run)."""
QUICK_TRIALS, QUICK_YAW_TRIALS = 6, 2
PLAN_SEED = 20120
"""Seed of the plan's object choices (the trials' own seeds come from the runner)."""
MAX_DRAWS = 500


def _plan(quick: bool) -> list[dict[str, Any]]:
    """Trial k of a series leads with one object in turn, plus 0-2 others drawn at random."""
    n_cat, n_yaw = (QUICK_TRIALS, QUICK_YAW_TRIALS) if quick else (TRIALS, YAW_TRIALS)
    rng = np.random.default_rng(PLAN_SEED)
    plan: list[dict[str, Any]] = []
    pool = KNOWN_OBJECTS + UNKNOWN_OBJECTS
    weights = np.array([2.0] * len(KNOWN_OBJECTS) + [1.0] * len(UNKNOWN_OBJECTS))
    for k in range(n_cat):
        lead = KNOWN_OBJECTS[k % len(KNOWN_OBJECTS)]
        others = [i for i, n in enumerate(pool) if n != lead]
        p = weights[others] / weights[others].sum()
        extra = rng.choice(others, size=k % 3, replace=False, p=p)
        plan.append({"series": "catalog", "objects": [lead, *(pool[i] for i in extra)],
                     "repeat": k})
    for k in range(n_yaw):
        lead = YAW_OBJECTS[k % len(YAW_OBJECTS)]
        extra = rng.choice(len(KNOWN_OBJECTS), size=k % 3, replace=False)
        plan.append({"series": "yaw", "objects": [lead, *(KNOWN_OBJECTS[i] for i in extra)],
                     "repeat": k})
    return plan


# --------------------------------------------------------------------------- one trial


@cache
def _footprint_radius(name: str) -> float:
    """[m] the largest distance of the object's surface from its vertical axis."""
    from cograsp.grasping.catalog import get_object
    from cograsp.perception.recognition import sample_spec_surface

    points, _ = sample_spec_surface(get_object(name))
    return float(np.max(np.hypot(points[:, 0], points[:, 1])))


@cache
def _database(series: str) -> Any:
    """The perception database of a series (built once per process)."""
    from cograsp.grasping.catalog import get_object
    from cograsp.perception.recognition import ModelDatabase, ObjectModel

    catalog = ModelDatabase.from_catalog()
    if series == "catalog":
        return catalog
    extra = tuple(ObjectModel.from_spec(get_object(n)) for n in YAW_OBJECTS)
    return ModelDatabase(catalog.models + extra)


def _touches_robot(world: Any) -> set[str]:
    """Body names of objects in contact with (or inside) the robot at the current state."""
    import mujoco

    mujoco.mj_forward(world.model, world.data)
    names = {world.model.body(n).id: n for n in world.objects}
    out = set()
    for b1, b2, _ in world.contacts():
        for a, b in ((b1, b2), (b2, b1)):
            if a in names and b in world.robot_body_ids:
                out.add(names[a])
    return out


@cache
def _kinect() -> tuple[Any, Any, float]:
    """(position (3,) [m], optical axis (3,), minimum range [m]) of the table Kinect in the
    scene (the scene's design, used to place objects in view; perception never reads it)."""
    import mujoco

    from cograsp.perception.depth_camera import DepthCameraSpec
    from cograsp.sim.world import World

    world = World()
    mujoco.mj_forward(world.model, world.data)
    cam = world.model.camera("table_kinect").id
    axis = -world.data.cam_xmat[cam].reshape(3, 3)[:, 2]  # MuJoCo cameras look along -z
    return world.data.cam_xpos[cam].copy(), axis, DepthCameraSpec().min_range_m


def _in_range(name: str, x: float, y: float) -> bool:
    """Whether all of the object at (x, y) lies beyond the Kinect's minimum range (+ margin):
    its nearest point is on the top rim, toward the camera (the camera looks down)."""
    from cograsp.grasping.catalog import get_object
    from cograsp.sim.world import TABLE_TOP_Z

    c, axis, min_range = _kinect()
    top = np.array([x, y, TABLE_TOP_Z + get_object(name).height])
    nearest = float((top - c) @ axis) - _footprint_radius(name) * float(np.hypot(*axis[:2]))
    return nearest >= min_range + MIN_RANGE_MARGIN_M


def _place(names: list[str], rng: np.random.Generator) -> tuple[Any, list[Any]]:
    """A World with the objects at random placements: in the Kinect's range, footprints
    MIN_GAP_M apart, clear of the robot (an object touching it is drawn again)."""
    from cograsp.errors import ConfigError
    from cograsp.sim.world import ObjectPlacement, World, WorldConfig

    placed: list[Any] = [None] * len(names)
    todo = list(range(len(names)))
    for _ in range(MAX_DRAWS):
        for i in todo:
            r_i = _footprint_radius(names[i])
            for _ in range(MAX_DRAWS):
                x, y = rng.uniform(*PLACEMENT_X_M), rng.uniform(*PLACEMENT_Y_M)
                if _in_range(names[i], x, y) and all(
                    p is None or j == i
                    or math.hypot(x - p.x, y - p.y) >= r_i + _footprint_radius(p.name) + MIN_GAP_M
                    for j, p in enumerate(placed)
                ):
                    break
            else:
                raise ConfigError(f"no room for {names} {MIN_GAP_M} m apart in the region")
            placed[i] = ObjectPlacement(names[i], x, y, float(rng.uniform(-math.pi, math.pi)))
        world = World(WorldConfig(objects=tuple(placed)))
        bad = _touches_robot(world)
        if not bad:
            return world, placed
        todo = [i for i, p in enumerate(placed) if p.body_name in bad]
        for i in todo:
            placed[i] = None
    raise ConfigError(f"could not place {names} clear of the robot")


PARK_M = (5.0, 0.0, 0.5)
"""Where the other objects wait [m, world] while one is rendered alone (out of view)."""


def _visible_fractions(world: Any) -> dict[str, float | None]:
    """Per object body: its pixels in the Kinect frame over its pixels alone (robot hidden,
    other objects parked out of view), from MuJoCo's segmentation rendering; None when it
    covers no pixel even alone (not rendered: the transparent glass)."""
    import mujoco

    from cograsp.robot.model_builder import GEOM_GROUPS
    from cograsp.sim.render import make_renderer

    m, d = world.model, world.data
    renderer: Any = make_renderer(m)
    renderer.enable_segmentation_rendering()
    bodies = {n: m.body(n).id for n in world.objects}
    adr = {n: int(m.jnt_qposadr[m.joint(f"{n}_joint").id]) for n in world.objects}

    def count(option: mujoco.MjvOption) -> dict[str, int]:
        renderer.update_scene(d, camera="table_kinect", scene_option=option)
        seg = renderer.render()
        geoms = seg[..., 0][seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)]
        owner = m.geom_bodyid[geoms]
        return {n: int(np.count_nonzero(owner == b)) for n, b in bodies.items()}

    qpos = d.qpos.copy()
    try:
        mujoco.mj_forward(m, d)
        full = count(mujoco.MjvOption())
        alone_opt = mujoco.MjvOption()
        alone_opt.geomgroup[GEOM_GROUPS["robot"]] = 0
        out: dict[str, float | None] = {}
        for n in world.objects:
            d.qpos[:] = qpos
            for other in world.objects:
                if other != n:
                    d.qpos[adr[other]:adr[other] + 3] = PARK_M
            mujoco.mj_forward(m, d)
            alone = count(alone_opt)[n]
            out[n] = full[n] / alone if alone else None
    finally:
        d.qpos[:] = qpos
        mujoco.mj_forward(m, d)
        renderer.close()
    return out


def _wrap(angle: float, period: float) -> float:
    """angle [rad] wrapped into [-period/2, period/2)."""
    return (angle + period / 2) % period - period / 2


def _run(params: dict[str, Any], seed: int) -> dict[str, Any]:
    from cograsp.scenarios.gesture import session_calibration
    from cograsp.sim.perception import SimTablePerception

    rng = np.random.default_rng(seed)
    series = params["series"]
    database = _database(series)
    world, placements = _place(list(params["objects"]), rng)
    visible = _visible_fractions(world)
    calib = session_calibration()
    with SimTablePerception(world, calib.T_base_camera, database,
                            rng=int(rng.integers(2**31))) as perceiver:
        found = perceiver.find_objects()
        frame = perceiver.last
    assert frame is not None
    res = frame.result
    # unknown clusters' centroids in the base frame (they are in the table frame)
    T_base_table = calib.T_base_camera @ res.T_camera_table
    unknown_xy = [(T_base_table[:3, :3] @ c.centroid + T_base_table[:3, 3])[:2]
                  for c in res.unknown]
    found_xy = [o.p_base_object[:2] for o in found]
    used: set[int] = set()
    objects = []
    for place in placements:
        p_true, _ = world.object_pose(place.body_name)
        known = place.name in database.names
        row: dict[str, Any] = {"name": place.name, "known": known, "x": place.x, "y": place.y,
                               "yaw_deg": math.degrees(place.yaw),
                               "visible_fraction": visible[place.body_name]}
        d = [float(np.linalg.norm(xy - p_true[:2])) for xy in found_xy]
        k = int(np.argmin(d)) if d else -1
        if k >= 0 and d[k] <= MATCH_RADIUS_M:
            used.add(k)
            o = found[k]
            row.update(found=o.name, correct=o.name == place.name,
                       pos_err_m=float(np.linalg.norm(o.p_base_object - p_true)),
                       footprint_err_m=d[k], icp_error_m=o.error_m, coverage=o.coverage,
                       n_points=o.n_points)
            model = database[o.name]
            if o.name == place.name and model.yaw_defined:
                row["yaw_err_deg"] = abs(math.degrees(_wrap(o.yaw - place.yaw, model.yaw_period)))
        else:
            row.update(found=None, correct=False)
        row["unknown_cluster"] = any(
            float(np.linalg.norm(xy - p_true[:2])) <= MATCH_RADIUS_M for xy in unknown_xy)
        objects.append(row)
    spurious = [found[k].name for k in range(len(found)) if k not in used]
    return {"objects": objects, "spurious": spurious, "n_unknown_clusters": len(res.unknown),
            "perception_s": frame.total_s, "capture_s": frame.capture_s,
            "calibration_workspace_err_m": calib.error_workspace_m}


# --------------------------------------------------------------------------- summary


def _in_full_view(row: dict[str, Any]) -> bool:
    return row["visible_fraction"] is not None and row["visible_fraction"] >= VISIBLE_MIN


def _stats(rows: list[dict[str, Any]], yaw_observable: bool) -> dict[str, Any]:
    """Per-object numbers of one series from its placed-object rows."""
    pos = [r["pos_err_m"] for r in rows if r.get("correct")]
    foot = [r["footprint_err_m"] for r in rows if r.get("correct")]
    yaw = [r["yaw_err_deg"] for r in rows if "yaw_err_deg" in r]
    wrong: dict[str, int] = {}
    for r in rows:
        if r["found"] is not None and not r["correct"]:
            wrong[r["found"]] = wrong.get(r["found"], 0) + 1
    full = [r for r in rows if _in_full_view(r)]
    return {
        "correct": sum(int(r["correct"]) for r in rows),
        "attempts": len(rows),
        "misses": sum(int(r["found"] is None) for r in rows),
        "wrong_ids": wrong,
        "correct_in_full_view": sum(int(r["correct"]) for r in full),
        "attempts_in_full_view": len(full),
        # visible fraction of every object not identified correctly (the diagnosis)
        "failures_visible_fraction": [r["visible_fraction"] for r in rows if not r["correct"]],
        "pos_err_max_m": max(pos, default=None),
        "pos_err_median_m": float(np.median(pos)) if pos else None,
        "footprint_err_max_m": max(foot, default=None),
        "yaw_defined": bool(yaw),
        "yaw_observable": bool(yaw) and yaw_observable,
        "yaw_err_max_deg": max(yaw, default=None),
        "yaw_err_median_deg": float(np.median(yaw)) if yaw else None,
    }


def _series(trials: list[dict[str, Any]], series: str) -> dict[str, Any]:
    rows = [r for t in trials if t["params"]["series"] == series for r in t["objects"]]
    known = [r for r in rows if r["known"]]
    unknown = [r for r in rows if not r["known"]]
    per_object = {
        name: _stats([r for r in known if r["name"] == name], name not in YAW_UNOBSERVABLE)
        for name in dict.fromkeys(r["name"] for r in known)
    }
    per_unknown: dict[str, Any] = {}
    for name in dict.fromkeys(r["name"] for r in unknown):
        rs = [r for r in unknown if r["name"] == name]
        ids: dict[str, int] = {}
        for r in rs:
            if r["found"] is not None:
                ids[r["found"]] = ids.get(r["found"], 0) + 1
        per_unknown[name] = {
            "dropped": sum(int(r["found"] is None) for r in rs),
            "attempts": len(rs),
            "seen_as_unknown_cluster": sum(int(r["unknown_cluster"]) for r in rs),
            "not_rendered": sum(int(r["visible_fraction"] is None) for r in rs),
            "false_ids": ids,
        }
    correct = sum(s["correct"] for s in per_object.values())
    attempts = sum(s["attempts"] for s in per_object.values())
    full_ok = sum(s["correct_in_full_view"] for s in per_object.values())
    full_n = sum(s["attempts_in_full_view"] for s in per_object.values())
    pos = [s["pos_err_max_m"] for s in per_object.values() if s["pos_err_max_m"] is not None]
    yaw = [s["yaw_err_max_deg"] for s in per_object.values()
           if s["yaw_observable"] and s["yaw_err_max_deg"] is not None]
    return {
        "id_accuracy": correct / attempts if attempts else None,
        "correct": correct,
        "attempts": attempts,
        "id_accuracy_in_full_view": full_ok / full_n if full_n else None,
        "pos_err_max_m": max(pos, default=None),
        "yaw_err_max_deg": max(yaw, default=None),
        "per_object": per_object,
        "unknown_dropped": (sum(u["dropped"] for u in per_unknown.values())
                            / max(1, sum(u["attempts"] for u in per_unknown.values()))
                            if per_unknown else None),
        "per_unknown_object": per_unknown,
        "spurious": sum(len(t["spurious"]) for t in trials if t["params"]["series"] == series),
    }


def _summarise(trials: list[dict[str, Any]]) -> dict[str, Any]:
    cat, yaw = _series(trials, "catalog"), _series(trials, "yaw")
    t = TARGETS
    acc = cat["id_accuracy"]
    yaw_probe = {n: yaw["per_object"][n] for n in YAW_OBJECTS if n in yaw["per_object"]}
    yaw_max = max((s["yaw_err_max_deg"] for s in yaw_probe.values()
                   if s["yaw_err_max_deg"] is not None), default=None)
    meets = {
        "id_accuracy": acc is not None and acc >= t["id_accuracy_min"],
        "pos_err": cat["pos_err_max_m"] is not None and cat["pos_err_max_m"] <= t["pos_err_max_m"],
        "yaw_err": yaw_max is not None and yaw_max <= t["yaw_err_max_deg"],
        "unknown_dropped": cat["unknown_dropped"] == 1.0,
    }
    return {
        "id_accuracy": cat["id_accuracy"],
        "id_accuracy_in_full_view": cat["id_accuracy_in_full_view"],
        "in_full_view": f"at least {VISIBLE_MIN:.0%} of the pixels the object covers alone",
        "pos_err_max_m": cat["pos_err_max_m"],
        "yaw_err_max_deg": yaw_max,
        "position_error": "3D distance of the object origin (bottom centre), world = base frame",
        "per_object": cat["per_object"],
        "unknown_dropped": cat["unknown_dropped"],
        "per_unknown_object": cat["per_unknown_object"],
        "spurious": cat["spurious"],
        "yaw_series": {"database": "catalog known objects + " + ", ".join(YAW_OBJECTS),
                       "per_object": yaw["per_object"], "id_accuracy": yaw["id_accuracy"],
                       "id_accuracy_in_full_view": yaw["id_accuracy_in_full_view"],
                       "spurious": yaw["spurious"]},
        "targets": TARGETS,
        "meets_targets": meets,
        "perception_s_median": float(np.median([t["perception_s"] for t in trials])),
    }


# --------------------------------------------------------------------------- figure


def _figure(doc: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = doc["measured"]
    per = dict(m["per_object"])
    for n in YAW_OBJECTS:
        if n in m["yaw_series"]["per_object"]:
            per[f"{n}*"] = m["yaw_series"]["per_object"][n]
    names = list(per)
    xs = np.arange(len(names))
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2), width_ratios=[1.2, 1.2, 1.2, 1.0])
    ax = axes[0]
    acc = [per[n]["correct"] / per[n]["attempts"] for n in names]
    ax.bar(xs, acc, color="tab:blue")
    for x, n in zip(xs, names, strict=True):
        ax.text(x, acc[x] + 0.02, f"{per[n]['correct']}/{per[n]['attempts']}", ha="center",
                fontsize=7)
    ax.axhline(TARGETS["id_accuracy_min"], color="tab:red", ls="--", lw=1, label="target 95 %")
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("correct ID rate")
    ax.set_title("Known objects: ID accuracy", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    ax = axes[1]
    pmax = [1e3 * (per[n]["pos_err_max_m"] or 0.0) for n in names]
    pmed = [1e3 * (per[n]["pos_err_median_m"] or 0.0) for n in names]
    ax.bar(xs - 0.2, pmed, 0.4, color="tab:gray", label="median")
    ax.bar(xs + 0.2, pmax, 0.4, color="tab:blue", label="max")
    ax.axhline(1e3 * TARGETS["pos_err_max_m"], color="tab:red", ls="--", lw=1, label="target 1 cm")
    ax.set_ylim(0, 1e3 * TARGETS["pos_err_max_m"] * 1.25)
    ax.set_ylabel("position error [mm] (3D, object origin)")
    ax.set_title("Position error of correct IDs", fontsize=10)
    ax.legend(fontsize=7)
    ax = axes[2]
    top = max([TARGETS["yaw_err_max_deg"]] + [s["yaw_err_max_deg"] or 0.0 for s in per.values()])
    for x, n in zip(xs, names, strict=True):
        s = per[n]
        if s["yaw_err_max_deg"] is None:
            ax.text(x, 0.02 * top, "no yaw\n(round)", ha="center", fontsize=6, va="bottom")
            continue
        hatch = None if s["yaw_observable"] else "//"
        ax.bar(x - 0.2, s["yaw_err_median_deg"], 0.4, color="tab:gray", hatch=hatch)
        ax.bar(x + 0.2, s["yaw_err_max_deg"], 0.4, color="tab:blue", hatch=hatch)
        if not s["yaw_observable"]:
            ax.text(x, s["yaw_err_max_deg"] + 0.02 * top, "not\nobservable", ha="center",
                    fontsize=6, va="bottom")
    ax.axhline(TARGETS["yaw_err_max_deg"], color="tab:red", ls="--", lw=1, label="target 5 deg")
    ax.set_ylim(0, 1.25 * top)
    ax.set_ylabel("yaw error [deg] (modulo symmetry)")
    ax.set_title("Yaw error (median grey, max blue)", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    for ax in axes[:3]:
        ax.set_xticks(xs, names, rotation=30, ha="right", fontsize=8)
    ax = axes[3]
    un = m["per_unknown_object"]
    un_names = list(un)
    ux = np.arange(len(un_names))
    drop = [un[n]["dropped"] / un[n]["attempts"] for n in un_names]
    ax.bar(ux, drop, color="tab:green")
    for x, n in zip(ux, un_names, strict=True):
        note = "\nnot in\nthe frame" if un[n]["not_rendered"] == un[n]["attempts"] else ""
        ax.text(x, drop[x] + 0.02, f"{un[n]['dropped']}/{un[n]['attempts']}{note}",
                ha="center", fontsize=7, va="bottom")
    ax.set_ylim(0, 1.4)
    ax.set_yticks([0, 0.25, 0.5, 0.75, 1.0])
    ax.set_ylabel("dropped as unknown")
    ax.set_title("Non-database objects: dropped", fontsize=10)
    ax.set_xticks(ux, un_names, rotation=30, ha="right", fontsize=8)
    fig.suptitle("2D ICP recognition on the simulated table Kinect, calibrated T_base_camera "
                 "(* = yaw series: the two boxes added to the database)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


RECOGNITION = register(
    Experiment(
        id="recognition",
        title="Known-object recognition (2D ICP) on the simulated table Kinect",
        thesis_section="2.2.1-2.2.2, eq. 2.16-2.18",
        thesis={
            "note": "The thesis describes the recognition (2D ICP against a database of meshes; "
            "a matching cluster gets an ID and a pose, others are dropped as unknown) but "
            "reports no ID accuracy or pose error; the targets are the issue's ('Known "
            "objects').",
            "id_accuracy": None,
            "pos_err_max_m": None,
            "yaw_err_max_deg": None,
            "per_object": {name: None for name in KNOWN_OBJECTS},
            "unknown_dropped": None,
            "targets": TARGETS,
        },
        plan=_plan,
        run_trial=_run,
        summarise=_summarise,
        figure=_figure,
    )
)
