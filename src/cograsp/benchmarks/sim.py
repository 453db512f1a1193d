"""Simulation speed."""

from __future__ import annotations

from typing import Any

import numpy as np

from cograsp.benchmarks import median_time, register


@register(
    "sim_realtime_factor",
    "simulated seconds per wall second: tabletop scene, 2 ms step, controllers on",
)
def sim_realtime_factor(quick: bool) -> dict[str, Any]:
    """Full tabletop scene with three objects, controllers running, dt = 2 ms, one core."""
    import mujoco

    from cograsp.sim.robot import SimRobot
    from cograsp.sim.world import ObjectPlacement, World, WorldConfig

    objects = (
        ObjectPlacement("can", 0.42, -0.20),
        ObjectPlacement("plastic_bottle", 0.50, 0.0),
        ObjectPlacement("box", 0.45, 0.20, yaw=0.3),
    )
    world = World(WorldConfig(objects=objects, timestep=0.002))
    robot = SimRobot(world)
    robot.set_arm_target("right", np.deg2rad([40.0, 20.0, 0.0, 90.0, 0.0, 0.0, 0.0]))
    robot.run(0.2)
    sim_s = 0.5 if quick else 2.0
    repeats = 3 if quick else 7
    n = int(round(sim_s / world.model.opt.timestep))

    def controlled() -> None:
        robot.run(sim_s)

    def physics_only() -> None:
        # The same state with the last torques held: MuJoCo's own cost, without cograsp's.
        snapshot = world.data.qpos.copy(), world.data.qvel.copy(), world.data.ctrl.copy()
        for _ in range(n):
            mujoco.mj_step(world.model, world.data)
        world.data.qpos[:], world.data.qvel[:], world.data.ctrl[:] = snapshot
        mujoco.mj_forward(world.model, world.data)

    t_ctrl, _ = median_time(controlled, repeats)
    t_phys, _ = median_time(physics_only, repeats)
    return {
        "value": sim_s / t_ctrl,
        "unit": "x realtime",
        "target": ">= 20",
        "timestep_s": world.model.opt.timestep,
        "sim_seconds_per_repeat": sim_s,
        "repeats": repeats,
        "peer": {
            "name": "mj_step alone on the same scene (no cograsp control)",
            "value": sim_s / t_phys,
            "unit": "x realtime",
        },
        "control_overhead_fraction": 1.0 - t_phys / t_ctrl,
    }
