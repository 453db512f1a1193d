"""Shared fixtures. Rendering is headless: MUJOCO_GL defaults to egl (cograsp sets it)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def tabletop_world_factory():
    """Build worlds with given objects (fresh each call)."""
    from cograsp.sim.world import World, WorldConfig

    def make(*objects):
        return World(WorldConfig(objects=tuple(objects)))

    return make
