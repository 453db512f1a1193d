"""Benchmarks of ``cograsp bench``: JSON ``{name: {"value", "unit", ...}}``.

Each benchmark reports a median over repeats, its target where the issues set one, and a
peer's figure measured in the same run where there is a peer (so ratios are side by side on
the same machine state). Benchmarks are measurements, never assertions: the machines are
shared and noisy.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from cograsp.errors import UnknownName

__all__ = ["BENCHMARKS", "Benchmark", "run_benchmarks"]

JSON = dict[str, Any]


@dataclass(frozen=True)
class Benchmark:
    name: str
    description: str
    run: Callable[[bool], JSON]


def _median_time(fn: Callable[[], object], repeats: int) -> tuple[float, list[float]]:
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return float(np.median(samples)), samples


def _sim_realtime_factor(quick: bool) -> JSON:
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

    t_ctrl, _ = _median_time(controlled, repeats)
    t_phys, _ = _median_time(physics_only, repeats)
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


BENCHMARKS: dict[str, Benchmark] = {
    b.name: b
    for b in (
        Benchmark(
            "sim_realtime_factor",
            "simulated seconds per wall second: tabletop scene, 2 ms step, controllers on",
            _sim_realtime_factor,
        ),
    )
}


def run_benchmarks(only: list[str] | None = None, quick: bool = False) -> JSON:
    """Run the named benchmarks (all when None)."""
    names = only or list(BENCHMARKS)
    for name in names:
        if name not in BENCHMARKS:
            raise UnknownName("benchmark", name, list(BENCHMARKS))
    out: JSON = {}
    for name in names:
        out[name] = BENCHMARKS[name].run(quick)
    return out
