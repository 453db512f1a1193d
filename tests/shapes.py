"""Small object specs for perception tests: the shape of cograsp.grasping.catalog's ObjectSpec
(name, height, parts) without its physical fields, so recognition is tested on shapes of the
test's own choosing."""

from __future__ import annotations

from dataclasses import dataclass

from cograsp.grasping.catalog import Part

__all__ = ["ObjectSpec", "Part", "box", "cylinder"]


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    height: float
    parts: tuple[Part, ...]


def cylinder(name: str, radius: float, height: float) -> ObjectSpec:
    """An upright cylinder standing on its footprint centre."""
    return ObjectSpec(name, height, (Part("cylinder", (radius, height / 2), (0, 0, height / 2)),))


def box(name: str, hx: float, hy: float, height: float) -> ObjectSpec:
    """A box of half-sizes hx, hy standing on its footprint centre."""
    return ObjectSpec(name, height, (Part("box", (hx, hy, height / 2), (0, 0, height / 2)),))
