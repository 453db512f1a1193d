"""Tests of cograsp.perception.self_filter: points inside posed, inflated primitives."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.errors import ConfigError
from cograsp.perception.self_filter import (
    Primitive,
    inside_primitive,
    self_filter,
    transform_primitives,
)


def _pose(rpy: tuple[float, float, float], p: tuple[float, float, float]) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    T[:3, 3] = p
    return T


T0 = _pose((0.3, -0.5, 1.1), (0.2, -0.1, 0.9))


def _local(points: np.ndarray) -> np.ndarray:
    """Points given in T0's frame, expressed in the outer frame."""
    return points @ T0[:3, :3].T + T0[:3, 3]


@pytest.mark.parametrize(
    ("kind", "size", "inside", "outside"),
    [
        ("sphere", (0.05,), [(0.0, 0.069, 0.0)], [(0.0, 0.071, 0.0)]),
        (
            "capsule",
            (0.02, 0.1),
            [(0.0, 0.039, 0.1), (0.0, 0.0, 0.139)],
            [(0.041, 0, 0.05), (0, 0, 0.141)],
        ),
        ("cylinder", (0.03, 0.05), [(0.049, 0.0, 0.069)], [(0.051, 0.0, 0.0), (0.0, 0.0, 0.071)]),
        (
            "box",
            (0.01, 0.02, 0.03),
            [(0.029, 0.039, 0.049)],
            [(0.031, 0.0, 0.0), (0.0, 0.0, 0.051)],
        ),
    ],
)
def test_inflated_primitive_has_the_analytic_boundary(kind, size, inside, outside) -> None:
    """A 2 cm margin moves each shape's surface out by exactly 2 cm, in any pose."""
    prim = Primitive(kind, T0, size)
    assert inside_primitive(_local(np.array(inside, float)), prim, 0.02).all()
    assert not inside_primitive(_local(np.array(outside, float)), prim, 0.02).any()


def _random_primitives(rng: np.random.Generator, n: int) -> list[Primitive]:
    kinds = ("sphere", "capsule", "cylinder", "box")
    out = []
    for k in range(n):
        T = _pose(tuple(rng.uniform(-np.pi, np.pi, 3)), tuple(rng.uniform(-0.5, 0.5, 3)))
        size = tuple(rng.uniform(0.01, 0.12, 3))
        out.append(Primitive(kinds[k % 4], T, size))
    return out


def test_self_filter_equals_brute_force() -> None:
    """The grid-accelerated filter removes exactly the points inside any inflated shape."""
    rng = np.random.default_rng(1)
    prims = _random_primitives(rng, 24)
    points = rng.uniform(-0.8, 0.8, (60_000, 3))
    result = self_filter(points, prims, 0.015)
    brute = np.zeros(len(points), bool)
    for p in prims:
        brute |= inside_primitive(points, p, 0.015)
    assert np.array_equal(~result.keep, brute)
    assert result.removed == brute.sum() > 0
    assert len(result.apply(points)) == len(points) - result.removed


def test_self_filter_is_frame_independent() -> None:
    """Filtering in another frame (points and shapes moved alike) removes the same points."""
    rng = np.random.default_rng(2)
    prims = _random_primitives(rng, 12)
    points = rng.uniform(-0.6, 0.6, (20_000, 3))
    T = _pose((0.4, 1.0, -2.0), (1.0, -2.0, 0.5))
    moved = points @ T[:3, :3].T + T[:3, 3]
    a = self_filter(points, prims, 0.01).keep
    b = self_filter(moved, transform_primitives(T, prims), 0.01).keep
    assert np.array_equal(a, b)


def test_nothing_near_the_robot_keeps_everything() -> None:
    """Points far from every shape, an empty cloud and no shapes all keep every point."""
    prims = [Primitive("sphere", np.eye(4), (0.1,))]
    far = np.full((10, 3), 5.0)
    assert self_filter(far, prims).keep.all()
    assert self_filter(np.zeros((0, 3)), prims).removed == 0
    assert self_filter(far, []).keep.all()


def test_invalid_primitives_and_margins_raise() -> None:
    """Unknown kinds, missing sizes, bad poses and negative margins name the problem."""
    with pytest.raises(ConfigError, match="ellipse"):
        Primitive("ellipse", np.eye(4), (0.1,))
    with pytest.raises(ConfigError, match="needs 3"):
        Primitive("box", np.eye(4), (0.1, 0.1))
    with pytest.raises(ConfigError, match="4, 4"):
        Primitive("sphere", np.eye(3), (0.1,))
    with pytest.raises(ConfigError, match="margin"):
        self_filter(np.zeros((1, 3)), [], margin_m=-0.01)
