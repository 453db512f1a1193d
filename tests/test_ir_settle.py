"""The objects-unseen table start from the object as it lies (issue 19, round 3)."""

import numpy as np
import pytest

from cograsp.scenarios.ir import IR_PLACEMENT, TOOL_S2, ir_start_pose
from cograsp.sim.world import TABLE_TOP_Z, ObjectPlacement, World, WorldConfig

P_TABLE = np.array([*IR_PLACEMENT, TABLE_TOP_Z])


def _tipped_world(tilt_deg: float):  # type: ignore[no-untyped-def]
    """A world with the catalog can on the table, its pose turned by tilt_deg about x."""
    import mujoco

    w = World(WorldConfig(objects=(ObjectPlacement("can", *IR_PLACEMENT),)))
    a = w._obj_qpos["obj_can"]
    h = np.deg2rad(tilt_deg) / 2
    w.data.qpos[a + 3:a + 7] = (np.cos(h), np.sin(h), 0.0, 0.0)
    mujoco.mj_forward(w.model, w.data)
    return w


def test_monitor_tilt_is_measured_from_the_settled_pose():
    """A can lying at 60 deg from the start has tilt 0 from its up_ref, 60 deg from upright."""
    from cograsp.sim.grasp_check import GraspMonitor
    from cograsp.sim.robot import SimRobot

    w = _tipped_world(60.0)
    robot = SimRobot(w)
    settled = GraspMonitor(robot, "obj_can", up_ref=w.object_up("obj_can"))
    upright = GraspMonitor(robot, "obj_can")
    assert settled.tilt() == pytest.approx(0.0, abs=1e-6)
    assert upright.tilt() == pytest.approx(np.deg2rad(60.0), abs=1e-6)


def test_world_bounds_follow_the_object_as_it_lies():
    """The can (r 3.3 cm, 12 cm tall) tipped 90 deg spans its height along y, not z."""
    from cograsp.scenarios.ir_settle import object_world_bounds

    w = _tipped_world(90.0)
    lo, hi = object_world_bounds(w.model, w.data, w.model.body("obj_can").id)
    ext = hi - lo
    assert ext[1] > ext[2] + 0.03


def test_start_from_bounds_faces_the_near_face_at_half_height():
    """With bounds, sensor 2 is START_DEPTH_M before the box's near face, at half its height."""
    from cograsp.scenarios.ir import START_DEPTH_M

    lo = np.array([0.40, -0.30, TABLE_TOP_Z])
    hi = np.array([0.46, -0.20, TABLE_TOP_Z + 0.12])
    T = ir_start_pose("can", P_TABLE, centred=True, bounds=(lo, hi)).T_world_tool
    s2 = T[:3, :3] @ TOOL_S2 + T[:3, 3]
    np.testing.assert_allclose(s2, (0.43, -0.30 - START_DEPTH_M, TABLE_TOP_Z + 0.06), atol=1e-9)


def test_settle_lets_a_tipping_object_come_to_rest():
    """blob932 (dev) cannot stand: settle_object returns it at rest, tilted over 20 deg."""
    from cograsp.grasping.eval_set import import_eval_object
    from cograsp.scenarios.ir_settle import settle_object
    from cograsp.sim.robot import SimRobot

    import_eval_object("blob932")
    place = ObjectPlacement("blob932", *IR_PLACEMENT)
    w = World(WorldConfig(objects=(place,)))
    s = settle_object(SimRobot(w), place.body_name)
    assert s.at_rest and s.tilt_rad > np.deg2rad(20.0)


def test_settled_object_gets_the_tilted_start_that_sees_it():
    """A can lying tipped 0, 60 or 90 deg gets the tilted start from its settled box (round 6:
    every object standing on the table), and sensor 2's ray meets it inside [l1, l2]."""
    import mujoco

    from cograsp.robot.hand import IR_RANGE_MAX_M, IR_RANGE_MIN_M
    from cograsp.scenarios.ir_settle import object_world_bounds
    from cograsp.sim.world import GEOM_GROUPS

    for tilt in (0.0, 60.0, 90.0):
        w = _tipped_world(tilt)
        lo, hi = object_world_bounds(w.model, w.data, w.model.body("obj_can").id)
        T = ir_start_pose("can", P_TABLE, centred=True, table_clearance=True,
                          bounds=(lo, hi)).T_world_tool
        assert T[2, 1] < -0.5, tilt  # the palm normal looks down at the object
        groups = np.zeros(6, dtype=np.uint8)
        groups[GEOM_GROUPS["object"]] = 1
        dist = mujoco.mj_ray(w.model, w.data, T[:3, :3] @ TOOL_S2 + T[:3, 3],
                             T[:3, 1].copy(), groups, 0, -1, np.zeros(1, dtype=np.int32))
        assert IR_RANGE_MIN_M < dist < IR_RANGE_MAX_M, tilt


def test_aim_at_silhouette_puts_sensor_2_its_depth_from_the_surface():
    """After aim_at_silhouette, sensor 2's ray meets the object START_DEPTH_M away: the can
    tipped 60 deg on the table (tilted start) and a blob held in the air (level start)."""
    import mujoco

    from cograsp.grasping.eval_set import import_eval_object
    from cograsp.scenarios.ir import START_DEPTH_M
    from cograsp.scenarios.ir_settle import aim_at_silhouette, object_world_bounds
    from cograsp.sim.world import GEOM_GROUPS, ObjectPlacement, World, WorldConfig

    def ray_to_object(w, T):  # type: ignore[no-untyped-def]
        groups = np.zeros(6, dtype=np.uint8)
        groups[GEOM_GROUPS["object"]] = 1
        return mujoco.mj_ray(w.model, w.data, T[:3, :3] @ TOOL_S2 + T[:3, 3],
                             T[:3, 1].copy(), groups, 0, -1, np.zeros(1, dtype=np.int32))

    w = _tipped_world(60.0)
    lo, hi = object_world_bounds(w.model, w.data, w.model.body("obj_can").id)
    T0 = ir_start_pose("can", P_TABLE, centred=True, table_clearance=True,
                       bounds=(lo, hi)).T_world_tool
    T = aim_at_silhouette(w, "obj_can", T0)
    assert ray_to_object(w, T) == pytest.approx(START_DEPTH_M, abs=1e-6)
    np.testing.assert_allclose(T[:3, :3], T0[:3, :3])  # the orientation is kept

    name = import_eval_object("blob882").name
    p = P_TABLE + np.array([0.0, 0.0, 0.1])
    place = ObjectPlacement(name, p[0], p[1], z=p[2], held=True)
    w = World(WorldConfig(objects=(place,)))
    T0 = ir_start_pose(name, p, centred=True, table_clearance=True).T_world_tool
    T = aim_at_silhouette(w, place.body_name, T0)
    assert ray_to_object(w, T) == pytest.approx(START_DEPTH_M, abs=1e-6)
