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

from cograsp.sim.robot import SimRobot

__all__ = [
    "SETTLE_MAX_S",
    "SETTLE_SPEED_M_S",
    "SETTLE_STILL_S",
    "Settled",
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
