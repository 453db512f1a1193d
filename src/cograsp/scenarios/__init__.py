"""Scenarios: whole trials of the system, each a function
``run(object_name, seed) -> (TrialResult, World, TrajectoryLog)``, in one registry.

``scripted`` is the robot alone (foundation); later scenarios add the operator
(``teleop``), gesture-activated autonomy (``gesture``) and IR assistance (``ir``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cograsp.errors import UnknownName
from cograsp.scenarios.common import TrajectoryLog, TrialResult
from cograsp.scenarios.scripted import run_scripted
from cograsp.sim.world import World

__all__ = ["SCENARIOS", "TrialResult", "run_demo"]

Scenario = Callable[..., tuple[TrialResult, World, TrajectoryLog]]

SCENARIOS: dict[str, Scenario] = {"scripted": run_scripted}


def _story(result: TrialResult, log: TrajectoryLog) -> list[str]:
    lines = [f"{t:6.2f} s  {name}" for t, name in log.events]
    d = result.details
    if "rise_m" in d:
        lines.append(f"object rose {100 * d['rise_m']:.1f} cm (success needs >= 8 cm, held 3 s)")
    return lines


def run_demo(scenario: str, object_name: str, out: Path, seed: int = 0) -> dict[str, Any]:
    """Run a scenario, write out/summary.json and PNGs from the head camera and a side view."""
    if scenario not in SCENARIOS:
        raise UnknownName("scenario", scenario, list(SCENARIOS))
    result, world, log = SCENARIOS[scenario](object_name, seed=seed)
    out.mkdir(parents=True, exist_ok=True)
    images = _render_views(world, out)
    summary: dict[str, Any] = {
        **result.to_json(),
        "story": _story(result, log),
        "events": log.events,
        "images": [str(p) for p in images],
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary


def _render_views(world: World, out: Path) -> list[Path]:
    import mujoco
    from PIL import Image

    from cograsp.sim.render import make_renderer

    renderer = make_renderer(world.model, 480, 640)
    paths = []
    try:
        renderer.update_scene(world.data, camera="head_camera")  # type: ignore[attr-defined]
        p = out / "head_camera.png"
        Image.fromarray(renderer.render()).save(p)  # type: ignore[attr-defined]
        paths.append(p)
        cam = mujoco.MjvCamera()
        cam.lookat[:] = (0.35, -0.1, 0.85)
        cam.distance, cam.azimuth, cam.elevation = 1.5, -140.0, -20.0
        renderer.update_scene(world.data, camera=cam)  # type: ignore[attr-defined]
        p = out / "scene.png"
        Image.fromarray(renderer.render()).save(p)  # type: ignore[attr-defined]
        paths.append(p)
    finally:
        renderer.close()  # type: ignore[attr-defined]
    return paths
