"""Tests of cograsp.perception.pipeline on ray-cast Kinect frames of a table with objects."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cograsp.errors import ObjectNotFound
from cograsp.perception import (
    DepthCameraSpec,
    ModelDatabase,
    add_kinect_noise,
    calibrate_least_squares,
    deproject,
    perceive,
)
from shapes import ObjectSpec, Part, cylinder

CAN = cylinder("can", 0.033, 0.122)
TAPE = cylinder("tape", 0.058, 0.048)
BOTTLE = ObjectSpec(
    "plastic_bottle",
    0.21,
    (
        Part("cylinder", (0.036, 0.075), (0, 0, 0.075)),
        Part("cylinder", (0.014, 0.03), (0, 0, 0.18)),
    ),
)
CRACKER = ObjectSpec("cracker_box", 0.21, (Part("box", (0.08, 0.03, 0.105), (0, 0, 0.105)),))
SUGAR = ObjectSpec("sugar_box", 0.176, (Part("box", (0.045, 0.019, 0.088), (0, 0, 0.088)),))
KNOWN = (CAN, TAPE, BOTTLE, CRACKER, SUGAR)
BIG_CAN = cylinder("big_can", 0.05, 0.122)  # not in the database

# --- the scene: a table, the floor, objects; camera ~1.1 m from the table, 45 deg down ------

TABLE_Z = 0.0
TABLE_X, TABLE_Y = (0.3, 1.3), (-0.6, 0.6)
FLOOR_Z = -0.75
SPEC = DepthCameraSpec()


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """T_base_camera of an optical camera (x right, y down, z forward) at eye looking at target."""
    z = target - eye
    z = z / np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, eye
    return T


T_BASE_CAMERA = look_at(np.array([1.55, 0.0, 0.75]), np.array([0.75, 0.0, TABLE_Z]))


def pose(x: float, y: float, yaw: float) -> np.ndarray:
    T = np.eye(4)
    T[:2, :2] = [[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]]
    T[:3, 3] = (x, y, TABLE_Z)
    return T


def _hit(part: Part, T_camera_part: np.ndarray, rays: np.ndarray) -> np.ndarray:
    """Ray parameter t (= optical depth, rays have unit z) of the first hit, inf for none."""
    R, t = T_camera_part[:3, :3], T_camera_part[:3, 3]
    o, d = -R.T @ t, rays @ R  # camera origin and rays in the part frame
    with np.errstate(divide="ignore", invalid="ignore"):
        if part.kind == "box":
            h = np.asarray(part.size)
            t1, t2 = (-h - o) / d, (h - o) / d
            near = np.nanmax(np.minimum(t1, t2), axis=-1)
            far = np.nanmin(np.maximum(t1, t2), axis=-1)
            return np.where((near <= far) & (near > 0), near, np.inf)
        r, hh = part.size
        a = d[..., 0] ** 2 + d[..., 1] ** 2
        b = 2 * (o[0] * d[..., 0] + o[1] * d[..., 1])
        disc = b * b - 4 * a * (o[0] ** 2 + o[1] ** 2 - r * r)
        ts = (-b - np.sqrt(disc)) / (2 * a)
        best = np.where((disc >= 0) & (ts > 0) & (np.abs(o[2] + ts * d[..., 2]) <= hh), ts, np.inf)
        tc = (hh - o[2]) / d[..., 2]  # the top cap (the bottom one is never seen from above)
        pc = o[:2] + tc[..., None] * d[..., :2]
        cap = np.where((tc > 0) & (np.sum(pc**2, axis=-1) <= r * r), tc, np.inf)
        return np.nan_to_num(np.minimum(best, cap), nan=np.inf)


def render(objects: list[tuple[ObjectSpec, np.ndarray]]) -> np.ndarray:
    """Clean optical-axis depth (H, W) [m] of the scene; 0 where nothing is hit."""
    u = (np.arange(SPEC.width) - SPEC.cx) / SPEC.fx
    v = (np.arange(SPEC.height) - SPEC.cy) / SPEC.fy
    rays = np.stack(np.broadcast_arrays(u[None, :], v[:, None], 1.0), axis=-1)  # (H, W, 3)
    R, o = T_BASE_CAMERA[:3, :3], T_BASE_CAMERA[:3, 3]
    d_base = rays @ R.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t_table = (TABLE_Z - o[2]) / d_base[..., 2]
        p = o + t_table[..., None] * d_base
        on_table = (
            (t_table > 0)
            & (p[..., 0] >= TABLE_X[0])
            & (p[..., 0] <= TABLE_X[1])
            & (p[..., 1] >= TABLE_Y[0])
            & (p[..., 1] <= TABLE_Y[1])
        )
        depth = np.where(on_table, t_table, np.inf)
        t_floor = (FLOOR_Z - o[2]) / d_base[..., 2]
        depth = np.minimum(depth, np.where(t_floor > 0, t_floor, np.inf))
    T_camera_base = np.linalg.inv(T_BASE_CAMERA)
    for spec, T_base_object in objects:
        for part in spec.parts:
            T_object_part = np.eye(4)  # the stand-in parts are not rotated
            T_object_part[:3, 3] = part.pos
            T_camera_part = T_camera_base @ T_base_object @ T_object_part
            # only the pixels inside the part's projected bounding box
            if part.kind == "box":
                h = np.asarray(part.size)
            else:
                h = np.array([part.size[0], part.size[0], part.size[1]])
            corners = np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T * h
            c = corners @ T_camera_part[:3, :3].T + T_camera_part[:3, 3]
            us, vs = SPEC.fx * c[:, 0] / c[:, 2] + SPEC.cx, SPEC.fy * c[:, 1] / c[:, 2] + SPEC.cy
            u0, u1 = np.clip([math.floor(us.min()), math.ceil(us.max()) + 1], 0, SPEC.width)
            v0, v1 = np.clip([math.floor(vs.min()), math.ceil(vs.max()) + 1], 0, SPEC.height)
            window = depth[v0:v1, u0:u1]
            np.minimum(window, _hit(part, T_camera_part, rays[v0:v1, u0:u1]), out=window)
    return np.where(np.isfinite(depth), depth, 0.0)


def footprint_radius(spec: ObjectSpec) -> float:
    return max(
        float(np.hypot(*p.pos[:2]))
        + (float(np.hypot(*p.size[:2])) if p.kind == "box" else p.size[0])
        for p in spec.parts
    )


def random_scene(
    rng: np.random.Generator, specs: tuple[ObjectSpec, ...], n: int, gap: float = 0.03
) -> list[tuple[ObjectSpec, np.ndarray]]:
    """n objects at random poses on the table's visible part, bounding circles >= gap apart."""
    placed: list[tuple[ObjectSpec, float, float, float]] = []
    while len(placed) < n:
        spec = specs[rng.integers(len(specs))]
        r = footprint_radius(spec)
        x, y = rng.uniform(0.5, 0.92), rng.uniform(-0.3, 0.3)
        if all(math.hypot(x - px, y - py) > r + pr + gap for _, px, py, pr in placed):
            placed.append((spec, x, y, r))
    return [(s, pose(x, y, rng.uniform(-math.pi, math.pi))) for s, x, y, _ in placed]


def frame(objects: list[tuple[ObjectSpec, np.ndarray]], rng: np.random.Generator) -> np.ndarray:
    return deproject(add_kinect_noise(render(objects), rng, SPEC), SPEC)


@pytest.fixture(scope="module")
def database() -> ModelDatabase:
    return ModelDatabase.from_specs(KNOWN)


def _score(objects, result):  # noqa: ANN001, ANN202
    """(correct IDs, position errors [m], yaw errors [rad] of non-symmetric objects)."""
    correct, pos, yaw = 0, [], []
    for spec, T in objects:
        near = [o for o in result.objects if np.linalg.norm(o.p_base_object[:2] - T[:2, 3]) < 0.05]
        if not near or near[0].name != spec.name:
            continue
        correct += 1
        pos.append(float(np.linalg.norm(near[0].p_base_object - T[:3, 3])))
        if near[0].yaw_defined:
            true = math.atan2(T[1, 0], T[0, 0])
            yaw.append(abs((near[0].yaw - true + math.pi / 2) % math.pi - math.pi / 2))
    return correct, pos, yaw


def test_random_scenes_are_recognised(database: ModelDatabase) -> None:
    """>= 95 % correct IDs over random scenes; pose error <= 1 cm and <= 5 deg."""
    rng = np.random.default_rng(4)
    total, correct, pos, yaw = 0, 0, [], []
    for _ in range(8):
        objects = random_scene(rng, KNOWN, 4)
        c, p, y = _score(objects, perceive(frame(objects, rng), T_BASE_CAMERA, database))
        total, correct, pos, yaw = total + len(objects), correct + c, pos + p, yaw + y
    print(
        f"\nIDs {correct}/{total}, position error max {max(pos) * 1e3:.1f} mm, "
        f"yaw error max {math.degrees(max(yaw)):.2f} deg"
    )
    assert correct >= 0.95 * total
    assert max(pos) <= 0.01
    assert max(yaw) <= math.radians(5.0)


def test_unknown_object_is_dropped(database: ModelDatabase) -> None:
    """A cylinder of a can's height but 5 cm radius matches nothing and is reported unknown."""
    rng = np.random.default_rng(5)
    objects = [(CAN, pose(0.7, -0.15, 0.0)), (BIG_CAN, pose(0.7, 0.12, 0.0))]
    result = perceive(frame(objects, rng), T_BASE_CAMERA, database)
    assert [o.name for o in result.objects] == ["can"]
    assert len(result.unknown) == 1
    assert np.linalg.norm(result.objects[0].p_base_object - [0.7, -0.15, TABLE_Z]) < 0.01


def test_calibrated_transform_is_enough(database: ModelDatabase) -> None:
    """With T_base_camera from a noisy least-squares calibration, objects land within 1 cm."""
    rng = np.random.default_rng(6)
    p_base = rng.uniform([0.5, -0.3, 0.0], [0.95, 0.3, 0.25], size=(10, 3))
    T_camera_base = np.linalg.inv(T_BASE_CAMERA)
    p_camera = p_base @ T_camera_base[:3, :3].T + T_camera_base[:3, 3]
    calibration = calibrate_least_squares(p_camera + rng.normal(0, 0.001, p_camera.shape), p_base)
    objects = [(SUGAR, pose(0.65, 0.1, 0.4)), (TAPE, pose(0.8, -0.15, 0.0))]
    result = perceive(frame(objects, rng), calibration.T_base_camera, database)
    assert sorted(o.name for o in result.objects) == ["sugar_box", "tape"]
    for spec, T in objects:
        found = next(o for o in result.objects if o.name == spec.name)
        assert np.linalg.norm(found.p_base_object - T[:3, 3]) < 0.01


def test_objects_sorted_nearest_camera_first_with_timings(database: ModelDatabase) -> None:
    """Objects come nearest the camera first, and every stage reports its time."""
    rng = np.random.default_rng(7)
    objects = [(CAN, pose(0.6, 0.0, 0.0)), (SUGAR, pose(0.85, 0.05, 1.0))]
    result = perceive(frame(objects, rng), T_BASE_CAMERA, database)
    assert [o.name for o in result.objects] == ["sugar_box", "can"]
    t = result.timings
    assert min(t.plane_s, t.above_s, t.clusters_s, t.recognition_s) > 0
    assert t.total_s == pytest.approx(t.plane_s + t.above_s + t.clusters_s + t.recognition_s)


def test_same_seed_same_result(database: ModelDatabase) -> None:
    """perceive is deterministic for a given rng seed."""
    points = frame([(CRACKER, pose(0.7, 0.0, 0.3))], np.random.default_rng(8))
    a = perceive(points, T_BASE_CAMERA, database, rng=3)
    b = perceive(points, T_BASE_CAMERA, database, rng=3)
    np.testing.assert_array_equal(a.objects[0].T_base_object, b.objects[0].T_base_object)


def test_table_bounds_are_the_hull_of_all_inliers() -> None:
    """The table hull, found by qhull from the few inliers that can be hull vertices, is the
    hull of all of them (same vertices and faces), and keeps the same points over the table."""
    from scipy.spatial import ConvexHull

    from cograsp.perception.plane import TableBounds, fit_plane_ransac, table_frame, to_table

    rng = np.random.default_rng(10)
    points = frame([(CAN, pose(0.7, 0.0, 0.0))], rng)
    plane = fit_plane_ransac(points, rng=0)
    T = table_frame(plane, points[plane.inliers].mean(axis=0))
    bounds = TableBounds.from_plane(points, plane, T)
    chosen = np.flatnonzero(plane.inliers)
    xy = to_table(points[chosen[:: max(1, len(chosen) // 3000)]], T)[:, :2]
    full = ConvexHull(xy)
    np.testing.assert_array_equal(
        np.unique(bounds.hull_xy, axis=0), np.unique(xy[full.vertices], axis=0)
    )
    probe = to_table(points[::7], T)[:, :2]
    inside = np.all(probe @ full.equations[:, :2].T + full.equations[:, 2] <= 0.0, axis=1)
    np.testing.assert_array_equal(bounds.contains(probe), inside)


def test_no_table_raises(database: ModelDatabase) -> None:
    """Fewer than three points: no table, ObjectNotFound."""
    with pytest.raises(ObjectNotFound):
        perceive(np.zeros((2, 3)), T_BASE_CAMERA, database)
