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
