"""Tests of cograsp.sim.perception: camera calibration by the robot, self-filtered perception."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.sim.perception import SimTablePerception, robot_primitives
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import ObjectPlacement, World, WorldConfig


@pytest.fixture(scope="module")
def calibration():
    from cograsp.scenarios.gesture import session_calibration

    return session_calibration()


def test_calibration_residual_is_small_and_close_to_the_truth(calibration) -> None:
    """Eq. 2.18 / least squares from 8 held-can points: mm residual, mm error vs ground truth."""
    assert calibration.residual_m < 0.003
    assert calibration.error_workspace_m < 0.005
    assert calibration.error_rotation_rad < np.deg2rad(0.5)
    assert calibration.four_point_error_workspace_m < 0.02
    assert calibration.four_point.residual_m < 1e-9  # four points: exact by construction


def test_robot_primitives_cover_every_visible_robot_geom() -> None:
    """Every rendered robot geom becomes a primitive that contains its own centre."""
    world = World(WorldConfig())
    prims = robot_primitives(world)
    m = world.model
    n = sum(
        1
        for g in range(m.ngeom)
        if m.geom_bodyid[g] in world.robot_body_ids and m.geom_group[g] <= 2
    )
    assert len(prims) == n > 30
    from cograsp.perception.self_filter import inside_primitive

    for p in prims:
        assert inside_primitive(p.T_frame_primitive[None, :3, 3], p)


def _hand_beside_can(world: World) -> None:
    from cograsp.robot.ik import solve_with_torso

    robot = SimRobot(world)
    T = np.eye(4)  # palm down, fingers forward, the hand 6 cm right of the can
    T[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]).T
    T[:3, 3] = (0.36, -0.24, 0.84)
    st = robot.state()
    sol = solve_with_torso(T, st.q_torso, st.q_arm["right"], robot.limits)
    robot.move_arm("right", sol.q_arm, 8.0, q_torso=sol.q_torso)


def test_can_is_recognised_with_the_hand_right_next_to_it(calibration) -> None:
    """With the self-filter the can beside the hand is found within 1 cm; without, it is not."""
    world = World(WorldConfig(objects=(ObjectPlacement("can", 0.42, -0.16),)))
    _hand_beside_can(world)
    p_true, _ = world.object_pose("obj_can")
    hand = world.tool_pose("right")[:3, 3]
    assert np.linalg.norm((hand - p_true)[:2]) < 0.12  # the hand is right there
    with SimTablePerception(world, calibration.T_base_camera, rng=0) as perceiver:
        objects = perceiver.find_objects()
        assert [o.name for o in objects] == ["can"]
        assert np.linalg.norm((objects[0].p_base_object - p_true)[:2]) < 0.01
        assert perceiver.last is not None and perceiver.last.n_removed > 1000
        perceiver.self_filter_enabled = False
        assert "can" not in [o.name for o in perceiver.find_objects()]


@pytest.mark.parametrize(("x", "y", "yaw"), [(0.45, -0.16, 0.0), (0.40, 0.15, 1.0)])
def test_bowl_is_recognised_with_its_pose(calibration, x: float, y: float, yaw: float) -> None:
    """A bowl, seen 2-3 cm narrower than its rim, is found within 5 mm (not its thin wall's
    inside-out fit, 6-7 mm toward the camera)."""
    world = World(WorldConfig(objects=(ObjectPlacement("bowl", x, y, yaw),)))
    p_true, _ = world.object_pose("obj_bowl")
    with SimTablePerception(world, calibration.T_base_camera, rng=0) as perceiver:
        objects = perceiver.find_objects()
    assert [o.name for o in objects] == ["bowl"]
    assert np.linalg.norm((objects[0].p_base_object - p_true)[:2]) < 0.005
    assert not objects[0].yaw_defined  # a round bowl has no yaw
