"""The objects-unseen table start from the object as it lies (issue 19, round 3).

Some irregular meshes cannot stand on the end they are set down on: set on the table they tip
by 22-90 deg within 0.5 s, alone (docs/holding-assistance.md). With
``IRAutonomousConfig(settle=True)`` the trial lets the object come to rest first
(:func:`settle_object`: the robot at its home pose, away from it), builds the start pose from
where and how it then lies (:func:`object_world_bounds`: the world box of what the sensors
see), and judges "knocked over" relative to that settled tilt
(:class:`cograsp.sim.grasp_check.GraspMonitor`'s ``up_ref``). This is the experiment's set-up
and applies to both assistances; the thesis' experiments keep their start (off by default).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from cograsp.scenarios.ir_table import START_DEPTH_M, TABLE_CLEARANCE_M, hand_drop_below_tool
from cograsp.sim.proximity import sensor_origins_tool
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import GEOM_GROUPS, TABLE_TOP_Z, World

__all__ = [
    "AIM_AT_SILHOUETTE",
    "SETTLE_MAX_S",
    "SETTLE_SPEED_M_S",
    "SETTLE_STILL_S",
    "Settled",
    "aim_at_silhouette",
    "object_world_bounds",
    "settle_object",
]

FloatArray = NDArray[np.float64]

SETTLE_MAX_S = 3.0
"""Longest the object is left to come to rest [s] (design choice: the tipping objects of the
dev split fall within 0.5 s; 3 s leaves a rolling one time to stop)."""
SETTLE_SPEED_M_S = 0.005
"""At rest: every point of the object slower than this [m/s] (its linear speed plus its angular
speed times 5 cm, the size of a hand-sized object; design choice) ..."""
SETTLE_STILL_S = 0.2
"""... for this long [s] (design choice: a rocking object passes through zero speed)."""
AIM_AT_SILHOUETTE = True
"""Aim the objects-unseen start at the middle of the object's silhouette as sensor 2 looks at
it (:func:`aim_at_silhouette`), level or tilted, handed over or on the table (round 6; rounds
3-5 aimed the level table start only, and the tilted start looked at the middle of the box's
near face, past which an irregular object's surface may lie: blob882's sensor 2 met it 13.9 cm
away, beyond l2 = 12 cm, and it was never detected)."""
SILHOUETTE_STEP_M = 0.005
"""Spacing [m] of the rays that find the silhouette (design choice, not tuned: a ninth of the
sensors' 4.5 cm spread; anchoring the grid differently, a shift under 5 mm, changed dev by one
object either way: docs/holding-assistance.md, round 3)."""
_LEVER_M = 0.05
"""The lever arm [m] that turns the angular speed into a point speed (SETTLE_SPEED_M_S)."""


@dataclass(frozen=True)
class Settled:
    """The object at rest: pose (position (3,) [m], quat_wxyz (4,)), the world vertical in its
    frame (``up`` (3,), the reference of "knocked over"), the world box (lo, hi) (3,) [m] of
    its meshes, its tilt [rad] from upright, the settling time [s], and whether it came to
    rest within SETTLE_MAX_S."""

    pos: FloatArray
    quat_wxyz: FloatArray
    up: FloatArray
    lo: FloatArray
    hi: FloatArray
    tilt_rad: float
    time_s: float
    at_rest: bool


def object_world_bounds(model: mujoco.MjModel, data: mujoco.MjData,
                        body_id: int) -> tuple[FloatArray, FloatArray]:
    """The axis-aligned world box (lo (3,), hi (3,)) [m] of a body's mesh geoms' vertices as
    it lies now (the visual mesh and the convex pieces; for a primitive geom, its AABB's
    corners)."""
    pts: list[FloatArray] = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body_id:
            continue
        R = data.geom_xmat[g].reshape(3, 3)
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            m = model.geom_dataid[g]
            a, n = model.mesh_vertadr[m], model.mesh_vertnum[m]
            local = model.mesh_vert[a:a + n]
        else:
            c, h = model.geom_aabb[g][:3], model.geom_aabb[g][3:]
            signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            local = c + signs * h
        pts.append(local @ R.T + data.geom_xpos[g])
    allp = np.vstack(pts)
    return allp.min(axis=0), allp.max(axis=0)


def settle_object(robot: SimRobot, body: str) -> Settled:
    """Run the world (robot holding its pose) until the object has been at rest for
    SETTLE_STILL_S or SETTLE_MAX_S has passed; where and how it then lies."""
    w = robot.world
    m, d = w.model, w.data
    b = m.body(body).id
    dof = int(m.jnt_dofadr[m.body_jntadr[b]])
    t0 = w.time
    still = 0.0
    step_s = 0.02
    while w.time - t0 < SETTLE_MAX_S and still < SETTLE_STILL_S:
        robot.run(step_s)
        v = d.qvel[dof:dof + 6]
        speed = float(np.linalg.norm(v[:3]) + np.linalg.norm(v[3:]) * _LEVER_M)
        still = still + step_s if speed < SETTLE_SPEED_M_S else 0.0
    pos, quat = w.object_pose(body)
    lo, hi = object_world_bounds(m, d, b)
    return Settled(pos, quat, w.object_up(body), lo, hi, w.object_tilt(body), w.time - t0,
                   still >= SETTLE_STILL_S)


def aim_at_silhouette(world: World, body: str, T_world_tool: FloatArray,
                      depth_m: float = START_DEPTH_M) -> FloatArray:
    """T_world_tool (4, 4) moved in the palm's plane (along x_tool and z_tool, the
    orientation kept) so that sensor 2 faces the middle of the object as it lies, ``depth_m``
    [m] from where its ray (+y_tool) meets it: rays along +y_tool on a SILHOUETTE_STEP_M grid
    over the object's world box, seen along that direction, find its silhouette, and sensor 2
    is put on the hit nearest the silhouette's centroid. Hits whose start would take the
    hand's lowest point (:func:`~cograsp.scenarios.ir_table.hand_drop_below_tool`) nearer the
    table than TABLE_CLEARANCE_M are left out. Unchanged with no hit or AIM_AT_SILHOUETTE
    off."""
    if not AIM_AT_SILHOUETTE:
        return T_world_tool
    m, d = world.model, world.data
    b = m.body(body).id
    R = T_world_tool[:3, :3]
    ax, ray, az = R[:, 0].copy(), R[:, 1].copy(), R[:, 2].copy()
    s2_off = R @ sensor_origins_tool()[1]
    s2 = T_world_tool[:3, 3] + s2_off
    lo, hi = object_world_bounds(m, d, b)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])]) - s2
    u, v, w = corners @ ax, corners @ az, corners @ ray
    back = float(w.min()) - depth_m  # the rays start this far before the box
    z_min = TABLE_TOP_Z + TABLE_CLEARANCE_M + hand_drop_below_tool(R)
    groups = np.zeros(6, dtype=np.uint8)
    groups[GEOM_GROUPS["object"]] = 1
    gid = np.zeros(1, dtype=np.int32)
    hits, uv = [], []
    for a in np.arange(u.min(), u.max() + 1e-9, SILHOUETTE_STEP_M):
        for c in np.arange(v.min(), v.max() + 1e-9, SILHOUETTE_STEP_M):
            origin = s2 + a * ax + c * az + back * ray
            dist = mujoco.mj_ray(m, d, origin, ray, groups, 0, -1, gid)
            if dist < 0 or m.geom_bodyid[gid[0]] != b:
                continue
            hit = origin + ray * dist
            if (hit - ray * depth_m - s2_off)[2] < z_min:
                continue  # this start would put the hand into the table
            hits.append(hit)
            uv.append((a, c))
    if not hits:
        return T_world_tool
    ab: FloatArray = np.array(uv, dtype=float)
    k = int(np.argmin(np.linalg.norm(ab - ab.mean(axis=0), axis=1)))
    T = T_world_tool.copy()
    T[:3, 3] = hits[k] - ray * depth_m - s2_off
    return T
