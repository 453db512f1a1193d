"""Tabletop perception speed: one table-Kinect frame to recognised objects (thesis 2.2.1).

``perception_frame_ms``: a rendered 640x480 frame of the table with four catalog objects (three
known, one unknown) and the robot's hand beside one of them -> self-filter -> RANSAC table
(eq. 2.14-2.15) -> points above the table -> Euclidean clusters -> 2D ICP recognition
(eq. 2.16-2.17), median wall time over repeats of the same frame, one core, rendering excluded
(the Kinect delivers the frame).
Target: <= 33 ms, the Kinect's frame period. The peer, when ``open3d`` imports (it is not a
dependency: ``pip install open3d``), is Open3D's pipeline on the same frame: segment_plane,
cluster_dbscan on the points above the plane, registration_icp of each cluster against the
database's models (the catalog's known objects, as ours).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from cograsp.benchmarks import median_time, register

OBJECTS = (
    ("can", 0.42, -0.14),
    ("tape", 0.46, 0.02),
    ("plastic_bottle", 0.38, 0.15),
    ("box", 0.30, -0.02),
)
"""The benchmark's table: four catalog objects [m, world] (our choice), all beyond the Kinect's
0.8 m minimum range (the table's far half, x > ~0.55 m, is nearer than that to the camera). The
box (thesis Table 3.5, an IR experiment's object) is not a known object: its cluster must be
dropped as unknown."""


def _frame(seed: int = 0) -> tuple[Any, Any, Any]:
    from cograsp.robot.ik import solve_with_torso
    from cograsp.sim.cameras import DepthCamera
    from cograsp.sim.robot import SimRobot
    from cograsp.sim.world import ObjectPlacement, World, WorldConfig

    world = World(WorldConfig(objects=tuple(ObjectPlacement(n, x, y) for n, x, y in OBJECTS)))
    robot = SimRobot(world)
    # the hand 6 cm beside the can, palm down, as when the operator closes the hand
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]).T
    T[:3, 3] = (0.36, -0.24, 0.86)
    st = robot.state()
    sol = solve_with_torso(T, st.q_torso, st.q_arm["right"], robot.limits)
    robot.move_arm("right", sol.q_arm, 8.0, q_torso=sol.q_torso)
    with DepthCamera(world) as cam:
        cap = cam.capture(np.random.default_rng(seed))
    return world, robot, cap


def _open3d_peer(points: np.ndarray, T_base_camera: np.ndarray, repeats: int) -> dict[str, Any]:
    try:
        import open3d as o3d  # type: ignore[import-not-found]
    except ImportError:
        return {"available": False, "install": "pip install open3d"}
    from cograsp.perception.recognition import ModelDatabase

    db = ModelDatabase.from_catalog()
    models = {m.name: o3d.geometry.PointCloud(o3d.utility.Vector3dVector(m.points)) for m in db}

    def run() -> int:
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        plane, inliers = pc.segment_plane(0.01, 3, 200)
        n = np.asarray(plane[:3])
        h = points @ n + plane[3]
        if np.median(h) > 0:
            h = -h
        above = pc.select_by_index(np.flatnonzero((h < -0.01) & (h > -0.5)).tolist())
        labels = np.asarray(above.cluster_dbscan(eps=0.0106, min_points=5))
        found = 0
        for k in range(labels.max(initial=-1) + 1):
            cl = above.select_by_index(np.flatnonzero(labels == k).tolist())
            if len(cl.points) < 30:
                continue
            c = np.asarray(cl.points).mean(axis=0)
            best = np.inf
            for model in models.values():
                init = np.eye(4)
                init[:3, 3] = c
                reg = o3d.pipelines.registration.registration_icp(cl, model, 0.02, init)
                best = min(best, reg.inlier_rmse)
            found += best < 0.01
        return found

    t, _ = median_time(run, repeats)
    return {
        "available": True,
        "name": "Open3D segment_plane + cluster_dbscan + registration_icp",
        "value": 1e3 * t,
        "unit": "ms",
    }


@register(
    "perception_frame_ms",
    "one 640x480 table-Kinect frame -> self-filter -> table -> "
    "clusters -> recognised objects (median, one core)",
)
def perception_frame_ms(quick: bool) -> dict[str, Any]:
    from cograsp.grasping.catalog import get_object
    from cograsp.scenarios.gesture import session_calibration
    from cograsp.sim.perception import SimTablePerception

    repeats = 3 if quick else 15
    world, robot, cap = _frame()
    calib = session_calibration()
    perceiver = SimTablePerception(world, calib.T_base_camera, rng=0)
    frames = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        frames.append(perceiver.perceive_points(cap.points_camera))
        frames[-1] = (time.perf_counter() - t0, frames[-1])
    wall = np.array([w for w, _ in frames])
    last = frames[-1][1]
    r = last.result
    stages = {
        "self_filter_ms_of_above_table": 1e3
        * float(np.median([f.self_filter_s for _, f in frames])),
        "plane_ms": 1e3 * float(np.median([f.result.timings.plane_s for _, f in frames])),
        "above_table_ms": 1e3 * float(np.median([f.result.timings.above_s for _, f in frames])),
        "clusters_ms": 1e3 * float(np.median([f.result.timings.clusters_s for _, f in frames])),
        "recognition_ms": 1e3
        * float(np.median([f.result.timings.recognition_s for _, f in frames])),
    }
    truth = {f"obj_{n}": world.object_pose(f"obj_{n}")[0] for n, _, _ in OBJECTS}
    errors = {}
    for o in r.objects:
        p = truth.get(f"obj_{o.name}")
        if p is not None:
            errors[o.name] = float(np.linalg.norm((o.p_base_object - p)[:2]))
    peer = _open3d_peer(cap.points_camera, calib.T_base_camera, repeats)
    if peer.get("available"):
        peer["ratio_cograsp_over_peer"] = 1e3 * float(np.median(wall)) / peer["value"]
    return {
        "value": 1e3 * float(np.median(wall)),
        "unit": "ms",
        "target": "<= 33",
        "repeats": repeats,
        "cloud_points": int(len(cap.points_camera)),
        "self_filtered_points": last.n_removed,
        "stages": stages,
        "recognised": [o.name for o in r.objects],
        "expected": [n for n, _, _ in OBJECTS if get_object(n).known],
        "unknown_clusters": len(r.unknown),
        "expected_unknown": [n for n, _, _ in OBJECTS if not get_object(n).known],
        "position_error_m": errors,
        "calibrated": True,
        "peer": peer,
    }
