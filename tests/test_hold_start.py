"""The objects-unseen start clear of the table, and the holding assistance's moves (issue 19)."""

import numpy as np
import pytest

from cograsp.scenarios.ir import IR_PLACEMENT, approach_rotation, ir_start_pose
from cograsp.scenarios.ir_table import (
    HAND_BELOW_TOOL_M,
    PLACE_CLEARANCE_M,
    SIDE_ROTATION,
    TABLE_CLEARANCE_M,
)
from cograsp.sim.world import TABLE_TOP_Z

P_TABLE = np.array([*IR_PLACEMENT, TABLE_TOP_Z])


def _hand_corners(world) -> np.ndarray:  # type: ignore[no-untyped-def]
    """(n, 3) [m, world] corners of the AABBs of the right hand's colliding geoms."""
    m, d = world.model, world.data
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
    pts = [(corners * m.geom_aabb[g, 3:] + m.geom_aabb[g, :3]) @ d.geom_xmat[g].reshape(3, 3).T
           + d.geom_xpos[g] for g in range(m.ngeom)
           if m.geom_bodyid[g] in world.arms["right"].hand_body_ids
           and (m.geom_contype[g] != 0 or m.geom_conaffinity[g] != 0)]
    return np.vstack(pts)


def _hand_extent_below_tool(world) -> float:  # type: ignore[no-untyped-def]
    """The largest +x_tool reach [m] of the right hand's colliding geoms (AABB corners)."""
    T = world.tool_pose("right")
    return float(((_hand_corners(world) - T[:3, 3]) @ T[:3, 0]).max())


def _hand_low_z(world) -> float:  # type: ignore[no-untyped-def]
    """The lowest world z [m] of the right hand's colliding geoms (AABB corners)."""
    return float(_hand_corners(world)[:, 2].min())


def test_hand_drop_matches_the_model_level_and_tilted():
    """hand_drop_below_tool is how far the MuJoCo hand's geoms reach below the tool, in the
    level side approach and on the tilted table start."""
    from cograsp.scenarios.ir import place_robot
    from cograsp.scenarios.ir_table import hand_drop_below_tool
    from cograsp.sim.robot import SimRobot
    from cograsp.sim.world import World

    for T in (ir_start_pose("can", P_TABLE + np.array([0.0, 0.0, 0.1]), centred=True),
              ir_start_pose("can", P_TABLE, centred=True, table_clearance=True)):
        world = World()
        place_robot(SimRobot(world), T.T_world_tool)
        Tm = world.tool_pose("right")
        assert Tm[2, 3] - _hand_low_z(world) == pytest.approx(
            hand_drop_below_tool(Tm[:3, :3]), abs=2e-3)


def test_hand_reach_below_tool_matches_the_model():
    """HAND_BELOW_TOOL_M is how far the MuJoCo hand's geoms reach along +x_tool."""
    from cograsp.sim.world import World

    assert _hand_extent_below_tool(World()) == pytest.approx(HAND_BELOW_TOOL_M, abs=2e-3)


def test_table_module_side_rotation_is_the_side_approach():
    """ir_table's level side rotation is the side approach's."""
    assert np.allclose(SIDE_ROTATION, approach_rotation("side"))


def test_clearance_raises_the_start_over_a_mid_height_object():
    """The 6 cm cube held 1 cm over the table: its centred start (palm edge in the table) is
    raised to clear it."""
    p = P_TABLE + np.array([0.0, 0.0, 0.01])
    plain = ir_start_pose("cube", p, centred=True)
    start = ir_start_pose("cube", p, centred=True, table_clearance=True)
    assert plain.T_world_tool[2, 3] - HAND_BELOW_TOOL_M < TABLE_TOP_Z
    low = start.T_world_tool[2, 3] - HAND_BELOW_TOOL_M
    assert low == pytest.approx(TABLE_TOP_Z + TABLE_CLEARANCE_M)


def test_default_start_is_unchanged():
    """Without table_clearance the thesis' experiments keep their start pose."""
    a = ir_start_pose("can", P_TABLE, centred=True)
    b = ir_start_pose("can", P_TABLE, centred=True, table_clearance=False)
    assert np.allclose(a.T_world_tool, b.T_world_tool)
    assert np.allclose(a.T_world_tool[:3, :3], approach_rotation("side"))


def test_objects_on_the_table_get_the_tilted_start():
    """Every object standing on the table, short (the 4.8 cm tape) or tall (the 12 cm can), is
    approached with the palm tilted down (round 6; only short ones before)."""
    for name in ("tape", "can"):
        start = ir_start_pose(name, P_TABLE, centred=True, table_clearance=True)
        palm_normal = start.T_world_tool[:3, 1]
        assert palm_normal[2] < -0.5, name  # looking down toward the table


def test_handover_start_is_not_tilted():
    """A handed-over (raised) short object keeps the level side approach."""
    p = P_TABLE + np.array([0.0, 0.0, 0.10])
    start = ir_start_pose("tape", p, centred=True, table_clearance=True)
    assert np.allclose(start.T_world_tool[:3, :3], approach_rotation("side"))


def test_placing_move_never_lowers_the_hand_into_the_table():
    """A placing shift toward the table (on the tilted start) stops with the hand's lowest
    point PLACE_CLEARANCE_M above the table."""
    from cograsp.scenarios.ir import place_robot
    from cograsp.scenarios.ir_hold import _move_tool
    from cograsp.sim.grasp_check import GraspMonitor
    from cograsp.sim.robot import SimRobot
    from cograsp.sim.world import ObjectPlacement, World, WorldConfig

    place = ObjectPlacement("can", 0.55, -0.05)
    world = World(WorldConfig(objects=(place,)))
    robot = SimRobot(world)
    place_robot(robot, ir_start_pose("can", P_TABLE, centred=True, table_clearance=True)
                .T_world_tool)
    _move_tool(robot, np.array([0.15, 0.0, 0.0]), 0.05, GraspMonitor(robot, place.body_name))
    assert _hand_low_z(world) >= TABLE_TOP_Z + PLACE_CLEARANCE_M - 1e-3
