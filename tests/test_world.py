"""The simulated world: scripted object motion and MuJoCo's island sleeping."""

from __future__ import annotations

import numpy as np

from cograsp.sim.world import ObjectPlacement, World, WorldConfig


def test_a_scripted_object_stays_awake_and_falls_when_released() -> None:
    """An object held still in the air by a scripted motion never sleeps; released, it falls."""
    w = World(WorldConfig(objects=(ObjectPlacement("can", 0.42, -0.25),)))
    body = "obj_can"
    p, q = w.object_pose(body)
    held = p + np.array([0.0, 0.0, 0.1])
    w.set_object_motion(body, lambda t: (held, q))
    w.step(1500)  # 3 s held still: long enough for an unscripted body to fall asleep
    assert w.data.body_awake[w._obj_body[body]] == 1
    np.testing.assert_allclose(w.object_pose(body)[0], held, atol=1e-6)
    w.set_object_motion(body, None)
    w.step(100)  # 0.2 s
    assert w.object_pose(body)[0][2] < held[2] - 0.04  # falling


def test_a_handed_over_object_is_held_until_the_person_lets_go() -> None:
    """A held placement hangs in the air within millimetres; released, it falls; reset re-holds."""
    from cograsp.sim.world import TABLE_TOP_Z

    place = ObjectPlacement("marker", 0.40, -0.30, 0.3, z=TABLE_TOP_Z + 0.1, held=True)
    w = World(WorldConfig(objects=(place,)))
    body = place.body_name
    p0 = w.object_pose(body)[0]
    w.step(1000)  # 2 s
    assert w.object_held(body)
    assert np.linalg.norm(w.object_pose(body)[0] - p0) < 0.003
    w.release_object(body)
    assert not w.object_held(body)
    w.step(100)  # 0.2 s
    assert w.object_pose(body)[0][2] < p0[2] - 0.05  # falling (onto the table 10 cm below)
    w.reset()
    assert w.object_held(body)
    np.testing.assert_allclose(w.object_pose(body)[0], p0, atol=1e-9)


def test_a_held_tall_light_object_does_not_creep_over() -> None:
    """The person holds the 18 cm, 70 g cutter still: after 3 s with nothing touching it, under
    half a degree of tilt and 2 mm of sag (gripped at its base it crept 21 deg)."""
    from cograsp.sim.robot import SimRobot
    from cograsp.sim.world import TABLE_TOP_Z

    place = ObjectPlacement("cutter", 0.75, 0.0, 0.3, z=TABLE_TOP_Z + 0.1, held=True)
    w = World(WorldConfig(objects=(place,)))
    robot = SimRobot(w)  # the arms hold their home pose, away from the object
    p0 = w.object_pose(place.body_name)[0]
    robot.run(3.0)
    assert np.rad2deg(w.object_tilt(place.body_name)) < 0.5
    assert np.linalg.norm(w.object_pose(place.body_name)[0] - p0) < 0.002


def test_a_free_object_is_not_held_and_release_is_a_no_op() -> None:
    """Objects on the table have no grip; releasing one changes nothing; names are checked."""
    import pytest

    from cograsp.errors import UnknownName

    w = World(WorldConfig(objects=(ObjectPlacement("can", 0.42, -0.25),)))
    assert not w.object_held("obj_can")
    w.release_object("obj_can")
    with pytest.raises(UnknownName):
        w.release_object("obj_mug")


def test_an_object_let_go_of_while_asleep_falls() -> None:
    """A held object that MuJoCo has put to sleep falls when the person lets go of it."""
    from cograsp.sim.world import TABLE_TOP_Z

    place = ObjectPlacement("can", 0.40, -0.30, 0.3, z=TABLE_TOP_Z + 0.1, held=True)
    w = World(WorldConfig(objects=(place,)))
    body = place.body_name
    tree = w.model.body_treeid[w.model.body(body).id]
    for _ in range(5000):  # up to 10 s: the held can settles and falls asleep
        w.step(1)
        if w.data.tree_asleep[tree] >= 0:
            break
    assert w.data.tree_asleep[tree] >= 0, "the held can never fell asleep: no test"
    z_held = w.object_pose(body)[0][2]
    w.release_object(body)
    w.step(100)  # 0.2 s
    assert w.object_pose(body)[0][2] < z_held - 0.05
