"""Object recognition by 2D ICP of each cluster against a database of models (eq. 2.16-2.17).

Thesis 2.2.1: the objects stand upright, so of the six pose parameters only the rotation
theta about the table normal and the translation (p_x, p_y) on the table are unknown; ICP
registers a cluster to each model under the 2D Euclidean transform ``T_2D(a)``,
``a = [theta, p_x, p_y]`` (eq. 2.16), minimising the mean cluster -> model closest-point
distance ``e = 1/N_c sum_i ||match_m(x_i) - T_2D(a) x_i||`` (eq. 2.17). A cluster whose best
match is good enough gets that model's name and pose; one that matches nothing is unknown.

What is matched. A model is a dense sample of its surface (with normals) in the object frame:
origin at the bottom centre, z up, built from the catalog's parts. Correspondences are 3D
closest points, while the transform stays the thesis' 2D one (z is untouched): heights then
help telling objects apart, which a flat footprint cannot. The error runs from cluster to
model only, as eq. 2.17 does, so the unseen back of the object costs nothing; instead of a
full two-sided error, a *coverage* check asks that most of the model surface the camera should
see at the found pose (normals facing the camera, above the height cut) has cluster points
near it. This rejects a small unknown object that fits inside a large model. The size gate
before ICP compares a cluster's footprint widths with those a depth camera at the table
Kinect's viewpoints sees of each model (:func:`seen_extents`), not the model's full
footprint: an open object (a bowl) loses the grazing flanks of its thin wall and is seen
narrower than its rim (0.5-0.9 cm for the catalog bowl; ~3 cm for the inward-leaning wall the
catalog built before Dec 17 2026). A thin wall also fits its cluster inside out (shifted
by the wall's thickness, the points on samples facing away from the camera); such a fit is
redone against the samples facing the camera only.

Search. Per model, ICP starts from several yaws (one per ``yaw_step`` within the model's
symmetry period), each placed so that the model's expected visible centroid lands on the
cluster's centroid. All (cluster, model, start) hypotheses of a frame iterate together
(:func:`recognise_all`): the coarse point-to-point phase with closest points from a
precomputed nearest-sample voxel grid, then, for each (cluster, model) pair's best start,
Gauss-Newton on the distance to the surface (point to plane over a face, point to line along
an edge, point to point beyond) with exact closest points, each hypothesis until it stops
moving, and the exact eq. 2.17 error.
Exact closest points come mostly from the grid as well: its guess's nearest neighbours hold
the exact closest sample whenever a distance bound says so (:meth:`_PackedModels.closest`),
and only the few other points (far off the surface) go to a k-d tree. On the table plane,
points are complex numbers ``x + i y``, so that the rotation of T_2D is ``exp(i theta)``.

Symmetry. A model's yaw period is found from its surface samples: rotationally symmetric
objects (cans, bottles) have an undefined yaw, reported as 0 with ``yaw_period == 0``;
a rectangular box has period pi, a square one pi/2, a ring of 12 boxes pi/6; yaws are
reported in ``[-period/2, period/2)``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.spatial import cKDTree

from cograsp.errors import CograspError, ConfigError, UnknownName
from cograsp.perception.clusters import Cluster
from cograsp.perception.depth_camera import DepthCameraSpec, deproject, incidence_cosine

__all__ = [
    "Match",
    "ModelDatabase",
    "ObjectModel",
    "ObjectSpecLike",
    "PartLike",
    "RecognitionConfig",
    "SeenViews",
    "recognise",
    "recognise_all",
    "footprint_extent",
    "sample_spec_surface",
    "seen_extents",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]  # planar points x + i y

DEFAULT_SPACING_M = 0.004  # model surface sample spacing; below the Kinect's ~2 mm pixel at 1 m x2
GRID_CELL_M = 0.004  # nearest-sample lookup grid (coarse phase; the guess of exact lookups)
GRID_MARGIN_M = 0.06  # grid reaches this far beyond the model (coarse starts are off by ~r)
# Coarse (grid) error this many times the acceptance threshold rejects a model early; the grid
# overestimates distances by at most a cell diagonal (7 mm), so this never drops a true match.
COARSE_REJECT_FACTOR = 3.0
CREASE_COS = math.cos(math.radians(30.0))  # normals this far apart make an edge
# Cluster extents ignore 1 % of the points at each end: noise along the viewing rays (and, on
# a real Kinect, flying pixels at depth edges) would otherwise widen them by centimetres.
EXTENT_TRIM = 0.01
SYMMETRY_ORDERS = (12, 8, 6, 5, 4, 3, 2)  # n-fold yaw symmetries looked for (a 12-box ring: 12)
EXTENT_DIRECTIONS = 16  # footprint widths are measured every 180/16 deg
COVERAGE_SAMPLES = 1000  # model samples tested for coverage (about half face the camera)
# Cluster points (an even subsample of at most this many, :func:`_evenly`) coverage looks for
# near them: still ~3.5 mm apart on a Kinect cluster, well inside the 1 cm coverage tolerance.
COVERAGE_CLUSTER_POINTS = 1000
# Nearest samples kept per model sample (itself included) as the closest-point candidates of
# a grid guess: on a face's square lattice all within 2.2 spacings (9 mm), enough to certify
# the exact closest sample for points within ~2 mm of the surface (_PackedModels.closest).
NEIGHBOURS = 17
# Models sit this far apart [m] in the all-models k-d tree, so that one query serves points of
# hypotheses against different models (a cluster point is never that far from its model).
MODEL_SEPARATION_M = 100.0
# A fit whose matched samples face away from the camera for more than this fraction of the
# points is inside out (a right fit has a few %, at the silhouette; a bowl's inside-out ~75 %).
INSIDE_OUT_FRACTION = 0.5
PART_KINDS = ("box", "cylinder", "sphere", "capsule", "ellipsoid")


class PartLike(Protocol):
    """One primitive of an object, MuJoCo geom semantics (``cograsp.grasping.catalog.Part``)."""

    @property
    def kind(self) -> str: ...  # 'box' | 'cylinder' | 'sphere' | 'capsule' | 'ellipsoid'
    @property
    def size(self) -> Sequence[float]: ...  # box half-sizes; cylinder (radius, half-height) ...
    @property
    def pos(self) -> Sequence[float]: ...  # (3,) [m] in the object frame
    @property
    def quat_wxyz(self) -> Sequence[float]: ...  # (4,) in the object frame


class ObjectSpecLike(Protocol):
    """An object of the catalog (``cograsp.grasping.catalog.ObjectSpec``).

    Object frame: origin at the bottom centre of the object resting on the table, z up.
    """

    @property
    def name(self) -> str: ...
    @property
    def height(self) -> float: ...
    @property
    def parts(self) -> Sequence[PartLike]: ...


# --- surface sampling --------------------------------------------------------------------


def _quat_wxyz_to_matrix(q: Sequence[float]) -> FloatArray:
    w, x, y, z = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _fibonacci_sphere(n: int) -> FloatArray:
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.column_stack((r * np.cos(phi), r * np.sin(phi), z))


def _disk(radius: float, s: float) -> FloatArray:
    n_rings = max(1, math.ceil(radius / s))
    pts = [np.zeros((1, 2))]
    for r in np.linspace(radius / n_rings, radius, n_rings):
        th = np.linspace(0, 2 * math.pi, max(6, math.ceil(2 * math.pi * r / s)), endpoint=False)
        pts.append(np.column_stack((r * np.cos(th), r * np.sin(th))))
    return np.concatenate(pts)


def _tube(radius: float, half_height: float, s: float) -> tuple[FloatArray, FloatArray]:
    th = np.linspace(0, 2 * math.pi, max(8, math.ceil(2 * math.pi * radius / s)), endpoint=False)
    z = np.linspace(-half_height, half_height, max(2, math.ceil(2 * half_height / s) + 1))
    T, Z = np.meshgrid(th, z)
    n = np.column_stack((np.cos(T).ravel(), np.sin(T).ravel(), np.zeros(T.size)))
    p = n * radius
    p[:, 2] = Z.ravel()
    return p, n


def _sample_part_local(kind: str, size: Sequence[float], s: float) -> tuple[FloatArray, FloatArray]:
    """Surface points and outward normals of one primitive in its own frame."""
    if kind == "box":
        h = np.asarray(size[:3], dtype=np.float64)
        pts, nrm = [], []
        for k in range(3):
            i, j = [a for a in range(3) if a != k]
            u = np.linspace(-h[i], h[i], max(2, math.ceil(2 * h[i] / s) + 1))
            v = np.linspace(-h[j], h[j], max(2, math.ceil(2 * h[j] / s) + 1))
            U, V = np.meshgrid(u, v)
            for sign in (-1.0, 1.0):
                p = np.zeros((U.size, 3))
                p[:, i], p[:, j], p[:, k] = U.ravel(), V.ravel(), sign * h[k]
                n = np.zeros_like(p)
                n[:, k] = sign
                pts.append(p)
                nrm.append(n)
        return np.concatenate(pts), np.concatenate(nrm)
    if kind == "cylinder":
        r, hh = float(size[0]), float(size[1])
        p_side, n_side = _tube(r, hh, s)
        d = _disk(r, s)
        caps = [np.column_stack((d, np.full(len(d), sg * hh))) for sg in (-1.0, 1.0)]
        cap_n = [np.tile([0.0, 0.0, sg], (len(d), 1)) for sg in (-1.0, 1.0)]
        return np.concatenate([p_side, *caps]), np.concatenate([n_side, *cap_n])
    if kind == "sphere":
        r = float(size[0])
        u = _fibonacci_sphere(max(20, math.ceil(4 * math.pi * r * r / (s * s))))
        return u * r, u
    if kind == "capsule":
        r, hh = float(size[0]), float(size[1])
        p_side, n_side = _tube(r, hh, s)
        u = _fibonacci_sphere(max(20, math.ceil(4 * math.pi * r * r / (s * s))))
        top, bottom = u[u[:, 2] > 0], u[u[:, 2] <= 0]
        p = np.concatenate([p_side, top * r + [0, 0, hh], bottom * r - [0, 0, hh]])
        return p, np.concatenate([n_side, top, bottom])
    if kind == "ellipsoid":
        abc = np.asarray(size[:3], dtype=np.float64)
        u = _fibonacci_sphere(max(20, math.ceil(4 * math.pi * abc.max() ** 2 / (s * s))))
        n = u / abc
        return u * abc, n / np.linalg.norm(n, axis=1, keepdims=True)
    raise UnknownName("part kind", kind, PART_KINDS)


def _inside_part_local(
    kind: str, size: Sequence[float], p: FloatArray, tol: float
) -> NDArray[np.bool_]:
    """Points strictly inside a primitive (by more than ``tol``), in its own frame."""
    if kind == "box":
        return np.all(np.abs(p) < np.asarray(size[:3]) - tol, axis=1)
    if kind == "cylinder":
        r, hh = size[0], size[1]
        return (p[:, 0] ** 2 + p[:, 1] ** 2 < (r - tol) ** 2) & (np.abs(p[:, 2]) < hh - tol)
    if kind == "sphere":
        return np.linalg.norm(p, axis=1) < size[0] - tol
    if kind == "capsule":
        r, hh = size[0], size[1]
        axis_point = np.zeros_like(p)  # closest point of the capsule's segment
        axis_point[:, 2] = np.clip(p[:, 2], -hh, hh)
        return np.linalg.norm(p - axis_point, axis=1) < r - tol
    if kind == "ellipsoid":
        return np.sum((p / (np.asarray(size[:3]) - tol)) ** 2, axis=1) < 1.0
    raise UnknownName("part kind", kind, PART_KINDS)


def sample_spec_surface(
    spec: ObjectSpecLike, spacing_m: float = DEFAULT_SPACING_M
) -> tuple[FloatArray, FloatArray]:
    """Surface samples of an object, parts' interiors removed.

    Returns ``(p_object_points, normals)``: (M, 3) [m] and (M, 3) unit outward normals, in the
    object frame (origin bottom centre, z up), about ``spacing_m`` apart.
    """
    if spacing_m <= 0:
        raise ConfigError(f"spacing_m must be > 0, got {spacing_m}")
    if not spec.parts:
        raise ConfigError(f"object {spec.name!r} has no parts")
    frames = [
        (_quat_wxyz_to_matrix(p.quat_wxyz), np.asarray(p.pos, dtype=np.float64)) for p in spec.parts
    ]
    pts, nrm = [], []
    for part, (R, t) in zip(spec.parts, frames, strict=True):
        p, n = _sample_part_local(part.kind, part.size, spacing_m)
        pts.append(p @ R.T + t)
        nrm.append(n @ R.T)
    points, normals = np.concatenate(pts), np.concatenate(nrm)
    owner = np.concatenate([np.full(len(p), i) for i, p in enumerate(pts)])
    keep = np.ones(len(points), dtype=bool)
    for i, (part, (R, t)) in enumerate(zip(spec.parts, frames, strict=True)):
        others = owner != i
        local = (points[others] - t) @ R
        keep[
            np.flatnonzero(others)[
                _inside_part_local(part.kind, part.size, local, 0.25 * spacing_m)
            ]
        ] = False
    return points[keep], normals[keep]


# --- models ------------------------------------------------------------------------------


def _rotz(theta: FloatArray | float) -> FloatArray:
    """(..., 2, 2) planar rotations."""
    theta = np.asarray(theta, dtype=np.float64)
    c, s = np.cos(theta), np.sin(theta)
    R = np.empty((*theta.shape, 2, 2))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, -s, s, c
    return R


def _crease_directions(
    points: FloatArray, normals: FloatArray, tree: cKDTree, spacing: float
) -> FloatArray:
    """(M, 3) unit direction of the edge through each sample on an edge, 0 elsewhere.

    A sample is on an edge when a neighbour within 1.6 spacings has a normal more than 30 deg
    off its own; the edge runs along the cross product of the two normals.
    """
    dist, nbr = tree.query(points, k=9, distance_upper_bound=1.6 * spacing)
    nbr = np.where(np.isfinite(dist), nbr, np.arange(len(points))[:, None])
    cos = np.einsum("mj,mkj->mk", normals, normals[nbr])
    other = normals[nbr[np.arange(len(points)), np.argmin(cos, axis=1)]]
    direction = np.cross(normals, other)
    norm = np.linalg.norm(direction, axis=1)
    on_edge = (cos.min(axis=1) < CREASE_COS) & (norm > 1e-6)
    direction[on_edge] /= norm[on_edge, None]
    direction[~on_edge] = 0.0
    return direction


def footprint_extent(xy: FloatArray, trim: float = 0.0) -> FloatArray:
    """(2,) [m] largest and smallest width of a 2D point set over EXTENT_DIRECTIONS directions.

    xy: (N, 2) [m]. trim: fraction of the points ignored at each end of each direction (a
    robust width for noisy clusters). Invariant to rotation and translation, to within the
    direction step (widths are under-estimated by at most 1 - cos(pi / 32) = 0.5 %), also for
    square and round footprints, whose principal axes are undefined. For a closed upright object
    seen from above its cluster's widths are about its footprint's (the top and the visible
    sides project inside the footprint and span it), but not for an open one (a bowl shows the
    inside of its far wall): the gate before ICP compares a cluster with what the camera sees
    of each model (:func:`seen_extents`).
    """
    angles = np.arange(EXTENT_DIRECTIONS) * (np.pi / EXTENT_DIRECTIONS)
    xy = np.asarray(xy, dtype=np.float64)
    proj = np.column_stack((np.cos(angles), np.sin(angles))) @ xy.T  # (directions, N)
    if trim <= 0.0:
        widths = proj.max(axis=1) - proj.min(axis=1)
    else:  # the trim and 1 - trim quantiles (numpy's default, linear interpolation)
        ranked = np.sort(proj, axis=1)  # faster than np.quantile's multi-rank partition
        last = ranked.shape[1] - 1

        def quantile(a: float) -> FloatArray:
            r = math.floor(a * last)
            lo, hi = ranked[:, r], ranked[:, min(r + 1, last)]
            return lo + (a * last - r) * (hi - lo)

        widths = (quantile(1.0 - trim) - quantile(trim)) / (1.0 - 2.0 * trim)  # unbiased, uniform
    return np.array([widths.max(), widths.min()])


@dataclass(frozen=True)
class SeenViews:
    """The viewpoints from which a model's *seen* footprint is measured (:func:`seen_extents`).

    A cluster holds what the table Kinect sees of an object, not its whole surface: the top,
    the near side and, into an open object, the inside of the far wall; thin features such as
    a bowl's 6 mm rim are lost, because the depth steps around them make the returns grazing
    (:func:`cograsp.perception.depth_camera.add_kinect_noise`). For a closed upright object
    (can, bottle, tape, box) the seen widths are the footprint's, to a few mm; a bowl, whose
    wall leans out and whose rim is thin, is seen ~3 cm narrower than its rim.

    distance_m: camera to the object's mid-height [m]. elevations_deg: camera elevations above
    the table [deg]. azimuths: camera directions per yaw symmetry period (one for a
    rotationally symmetric object). spacing_m: surface sample spacing of the rendering [m],
    below a pixel's footprint at ``distance_m``. min_height_m: the table cut [m]
    (:attr:`RecognitionConfig.min_height_m`). camera: intrinsics and incidence cut.
    """

    # the table Kinect, 0.95 m from the workspace centre and 0.55 m above the table
    # (models/meka/scene_tabletop.xml), sees objects at 0.6-1.0 m from 29-42 deg up; the
    # tests' cameras look from 35-53 deg
    distance_m: float = 0.95
    elevations_deg: tuple[float, ...] = (30.0, 40.0, 50.0)
    azimuths: int = 4
    spacing_m: float = 0.001
    min_height_m: float = 0.015
    camera: DepthCameraSpec = field(default_factory=DepthCameraSpec)

    def __post_init__(self) -> None:
        if self.distance_m <= 0 or self.spacing_m <= 0 or self.azimuths < 1:
            raise ConfigError("distance_m and spacing_m must be > 0 and azimuths >= 1")
        if not self.elevations_deg or not all(0 < e < 90 for e in self.elevations_deg):
            raise ConfigError(f"elevations_deg must be in (0, 90), got {self.elevations_deg}")


def _render_seen(
    points: FloatArray,
    normals: FloatArray,
    eye: FloatArray,
    target: FloatArray,
    camera: DepthCameraSpec,
) -> FloatArray:
    """The points (P, 3) [m] a depth camera at ``eye`` looking at ``target`` returns of a
    surface sampled by ``points``, ``normals`` (M, 3), all in one frame (z up).

    A z-buffer of the samples, each splatted to its pixel with the depth of its tangent plane
    at the pixel's ray (exact for faces, so the depth gradients are clean), then the camera's
    incidence cut on those gradients (:func:`incidence_cosine`: it drops grazing surfaces and
    the pixels at depth steps, as on the real frames), deprojected back into the frame.
    """
    z_axis = (target - eye) / np.linalg.norm(target - eye)
    x_axis = np.cross(z_axis, [0.0, 0.0, 1.0])
    x_axis /= np.linalg.norm(x_axis)
    R = np.column_stack((x_axis, np.cross(z_axis, x_axis), z_axis))  # optical camera -> frame
    p, n = (points - eye) @ R, normals @ R
    front = (p[:, 2] > 1e-3) & (np.einsum("ij,ij->i", p, n) < 0.0)  # facing the camera
    p, n = p[front], n[front]
    u = np.rint(camera.fx * p[:, 0] / p[:, 2] + camera.cx).astype(np.intp)
    v = np.rint(camera.fy * p[:, 1] / p[:, 2] + camera.cy).astype(np.intp)
    inside = (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)
    p, n, u, v = p[inside], n[inside], u[inside], v[inside]
    ray = np.column_stack(
        ((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones(len(u)))
    )
    ray_n = np.einsum("ij,ij->i", ray, n)
    plane = np.abs(ray_n) > 0.05 * np.linalg.norm(ray, axis=1)  # else: the sample's own depth
    depth_at_ray = np.where(
        plane, np.einsum("ij,ij->i", p, n) / np.where(plane, ray_n, 1.0), p[:, 2]
    )
    depth = np.full(camera.height * camera.width, np.inf)
    np.minimum.at(depth, v * camera.width + u, depth_at_ray)
    depth = np.where(np.isfinite(depth), depth, 0.0).reshape(camera.height, camera.width)
    cos_min = math.cos(math.radians(camera.max_incidence_deg))
    seen = np.where(incidence_cosine(depth, camera) >= cos_min, depth, 0.0)
    return deproject(seen, camera) @ R.T + eye


def seen_extents(
    spec: ObjectSpecLike, yaw_period: float = 2 * math.pi, views: SeenViews | None = None
) -> FloatArray:
    """(V, 2) [m] the largest and smallest footprint width of what a depth camera sees of an
    object (above the table cut) from each of V viewpoints (:class:`SeenViews`): the widths
    a cluster of it has (:func:`footprint_extent`, with the clusters' trim).

    yaw_period: [rad] the object's yaw symmetry (0: rotationally symmetric, one azimuth).
    """
    views = views or SeenViews()
    points, normals = sample_spec_surface(spec, views.spacing_m)
    target = np.array([0.0, 0.0, spec.height / 2])
    n_az = 1 if yaw_period <= 0.0 else views.azimuths
    period = yaw_period if yaw_period > 0.0 else 2 * math.pi
    extents = []
    for elevation in np.radians(views.elevations_deg):
        for azimuth in np.arange(n_az) * (period / n_az):
            direction = np.array(
                [
                    math.cos(elevation) * math.cos(azimuth),
                    math.cos(elevation) * math.sin(azimuth),
                    math.sin(elevation),
                ]
            )
            seen = _render_seen(
                points, normals, target + views.distance_m * direction, target, views.camera
            )
            seen = seen[seen[:, 2] > views.min_height_m]
            if len(seen) < 3:
                raise ConfigError(
                    f"object {spec.name!r} shows fewer than 3 points above the table cut "
                    f"{views.min_height_m} m from {math.degrees(elevation):.0f} deg: too flat"
                )
            extents.append(footprint_extent(seen[:, :2], trim=EXTENT_TRIM))
    return np.array(extents)


def _yaw_period(points: FloatArray, tol: float) -> float:
    """Smallest yaw symmetry of a point set: 0 if rotationally symmetric, else 2 pi / n for the
    largest n in SYMMETRY_ORDERS that maps it onto itself (within ``tol``), else 2 pi."""
    tree = cKDTree(points)

    def invariant(angle: float) -> bool:
        q = points.copy()
        q[:, :2] = points[:, :2] @ _rotz(angle).T
        return bool(tree.query(q, distance_upper_bound=tol)[0].max() < tol)

    if invariant(2 * math.pi / 7) and invariant(1.0):
        return 0.0
    for n in SYMMETRY_ORDERS:  # largest first: the smallest period
        if invariant(2 * math.pi / n):
            return 2 * math.pi / n
    return 2 * math.pi


@dataclass(frozen=True, eq=False)
class ObjectModel:
    """One database entry: a surface sample of a known object in its object frame.

    points, normals: (M, 3) [m], unit. height: [m] top above the table. yaw_period: [rad], 0 for
    a rotationally symmetric object (yaw undefined). radius: [m] largest xy distance from the
    object's z axis. spacing_m: [m] distance between neighbouring samples. seen_extent: (V, 2)
    [m] the largest and smallest footprint width (:func:`footprint_extent`) of what the table
    camera sees of it from V viewpoints (:func:`seen_extents`): what a cluster's widths are
    compared with.
    """

    name: str
    height: float
    points: FloatArray
    normals: FloatArray
    yaw_period: float
    radius: float
    spacing_m: float
    seen_extent: FloatArray
    _tree: cKDTree = field(repr=False)
    _edge_dir: FloatArray = field(repr=False)
    _neighbours: NDArray[np.int32] = field(repr=False)
    _neighbour_reach: FloatArray = field(repr=False)
    _grid_origin: FloatArray = field(repr=False)
    _grid_index: NDArray[np.int32] = field(repr=False)
    _grid_max: NDArray[np.intp] = field(init=False, repr=False)
    _grid_strides: NDArray[np.intp] = field(init=False, repr=False)
    _normals_t: FloatArray = field(init=False, repr=False)  # (3, M) contiguous, for _starts

    def __post_init__(self) -> None:
        shape = np.array(self._grid_index.shape, dtype=np.intp)
        object.__setattr__(self, "_grid_max", shape - 1)
        object.__setattr__(self, "_grid_strides", np.array([shape[1] * shape[2], shape[2], 1]))
        object.__setattr__(self, "_normals_t", np.ascontiguousarray(self.normals.T))

    @classmethod
    def from_spec(
        cls,
        spec: ObjectSpecLike,
        spacing_m: float = DEFAULT_SPACING_M,
        views: SeenViews | None = None,
    ) -> ObjectModel:
        """Sample the spec's surface, precompute the closest-point structures, and measure
        its seen footprint from the table camera's ``views`` (:func:`seen_extents`)."""
        points, normals = sample_spec_surface(spec, spacing_m)
        origin = points.min(axis=0) - GRID_MARGIN_M
        shape = np.ceil((points.max(axis=0) + GRID_MARGIN_M - origin) / GRID_CELL_M).astype(int) + 1
        cell = np.floor((points - origin) / GRID_CELL_M).astype(int)
        # each occupied cell keeps the sample nearest its centre (written last), so the grid's
        # answer is off by at most about half a cell, in no preferred direction
        off_centre = np.linalg.norm(points - (origin + (cell + 0.5) * GRID_CELL_M), axis=1)
        order = np.argsort(-off_centre)
        owner = np.full(tuple(shape), -1, dtype=np.int64)
        owner[cell[order, 0], cell[order, 1], cell[order, 2]] = order
        empty = owner < 0
        nearest_cell = ndimage.distance_transform_edt(
            empty, return_distances=False, return_indices=True
        )
        grid_index = owner[tuple(nearest_cell)].astype(np.int32)
        tree = cKDTree(points)
        k = min(NEIGHBOURS, len(points))
        reach, neighbours = (a.reshape(len(points), k) for a in tree.query(points, k=k))
        reach = reach[:, -1]  # every sample nearer than this is a neighbour (column 0: itself)
        if k < NEIGHBOURS:  # a tiny model: all samples are neighbours, pad with the first
            neighbours = np.concatenate(
                (neighbours, np.repeat(neighbours[:, :1], NEIGHBOURS - k, axis=1)), axis=1
            )
            reach = np.full(len(points), np.inf)
        yaw_period = _yaw_period(points, tol=spacing_m)
        return cls(
            name=spec.name,
            height=float(spec.height),
            points=points,
            normals=normals,
            yaw_period=yaw_period,
            radius=float(np.linalg.norm(points[:, :2], axis=1).max()),
            spacing_m=spacing_m,
            seen_extent=seen_extents(spec, yaw_period, views),
            _tree=tree,
            _edge_dir=_crease_directions(points, normals, tree, spacing_m),
            _neighbours=neighbours.astype(np.int32),
            _neighbour_reach=reach,
            _grid_origin=origin,
            _grid_index=grid_index,
        )

    @property
    def yaw_defined(self) -> bool:
        """False for rotationally symmetric objects."""
        return self.yaw_period > 0.0

    def nearest_index(self, q: FloatArray) -> NDArray[np.int32]:
        """(P,) index of an approximately closest model point to each ``q`` (P, 3), object
        frame: the sample nearest to q's grid cell (off by at most a cell diagonal)."""
        g = self._grid_index
        i = ((q - self._grid_origin) * (1.0 / GRID_CELL_M)).astype(np.intp)
        np.clip(i, 0, self._grid_max, out=i)
        return g.ravel()[i @ self._grid_strides]

    def nearest(self, q: FloatArray) -> FloatArray:
        """Exact closest model points (P, 3) to ``q`` (P, 3), object frame."""
        return self.points[self._tree.query(q)[1]]


@dataclass(frozen=True, eq=False)
class _Lookup:
    """Grid constants of a batch of K hypotheses, each against one model, shaped to broadcast
    against (K, N) point arrays: origin (3, K, 1) [m], top (3, K, 1) last cell index, strides
    (3, K, 1), offset (K, 1) of the model's grid in the packed grid; spacing2 (K, 1) [m^2]."""

    model: NDArray[np.intp]
    origin: FloatArray
    top: NDArray[np.intp]
    strides: NDArray[np.intp]
    offset: NDArray[np.intp]
    spacing2: FloatArray


@dataclass(frozen=True, eq=False)
class _PackedModels:
    """Every model's closest-point structures concatenated, for lookups batched over models.

    A batch of ICP hypotheses mixes models (and clusters); one vectorised lookup serves them all
    when samples carry global indices: model ``j``'s samples are entries
    ``point_offset[j] : point_offset[j + 1]`` of the per-sample arrays, and its raveled
    nearest-sample grid starts at ``grid_offset[j]`` of grid. Planar quantities are complex,
    ``x + i y`` (a rotation by theta is a product with ``exp(i theta)``).

    x, y, z: (S,) [m] samples; xy: (S,) complex the same. normal_xy (S,) complex, normal_z
    (S,): unit normals. edge_xy, edge_z: unit edge directions, 0 off edges; on_edge: (S,).
    neighbours: (S, NEIGHBOURS) global indices of each sample's nearest samples, itself first;
    reach: (S,) [m] distance to the last of them; neighbours_t: (NEIGHBOURS, S) neighbours
    transposed (contiguous, for :meth:`closest`). grid: (G,) global sample indices (int32,
    as neighbours: half the memory of intp, and the lookups are cache-bound).
    grid_offset, point_offset: (n,). grid_origin: (n, 3) [m]. grid_top, grid_strides: (n, 3)
    last cell index and raveling stride per axis. spacing, height: (n,) [m]. seen_lo, seen_hi:
    (n, 2) [m] the smallest and largest seen footprint widths over the views. radius: (n,)
    [m] largest distance from the z axis. yaw_period: (n,) [rad], 0 for a rotationally
    symmetric model. tree: a k-d tree of all samples, model j's shifted by j
    MODEL_SEPARATION_M along x.
    coverage_samples: per model, the global indices of a fixed subsample of about
    COVERAGE_SAMPLES samples (every k-th) on which coverage is measured.
    """

    x: FloatArray
    y: FloatArray
    z: FloatArray
    xy: NDArray[np.complex128]
    normal_xy: NDArray[np.complex128]
    normal_z: FloatArray
    edge_xy: NDArray[np.complex128]
    edge_z: FloatArray
    on_edge: NDArray[np.bool_]
    neighbours: NDArray[np.int32]
    neighbours_t: NDArray[np.int32]
    reach: FloatArray
    grid: NDArray[np.int32]
    grid_offset: NDArray[np.intp]
    point_offset: NDArray[np.intp]
    grid_origin: FloatArray
    grid_top: NDArray[np.intp]
    grid_strides: NDArray[np.intp]
    spacing: FloatArray
    height: FloatArray
    seen_lo: FloatArray
    seen_hi: FloatArray
    radius: FloatArray
    yaw_period: FloatArray
    tree: cKDTree
    coverage_samples: tuple[NDArray[np.intp], ...]

    @classmethod
    def of(cls, models: Sequence[ObjectModel]) -> _PackedModels:
        """Pack the models (built once, with the database)."""
        sizes = [len(m.points) for m in models]
        point_offset = np.cumsum([0, *sizes])[:-1].astype(np.intp)
        grid_offset = np.cumsum([0] + [m._grid_index.size for m in models])[:-1].astype(np.intp)

        def cat(arrays: Iterable[NDArray], width: int = 3) -> NDArray:
            arrays = list(arrays)
            return np.concatenate(arrays) if arrays else np.zeros((0, width))

        p = cat(m.points for m in models)
        n = cat(m.normals for m in models)
        e = cat(m._edge_dir for m in models)
        neighbours = cat(
            (m._neighbours + off for m, off in zip(models, point_offset, strict=True)), NEIGHBOURS
        ).astype(np.int32)
        return cls(
            x=p[:, 0].copy(),
            y=p[:, 1].copy(),
            z=p[:, 2].copy(),
            xy=p[:, 0] + 1j * p[:, 1],
            normal_xy=n[:, 0] + 1j * n[:, 1],
            normal_z=n[:, 2].copy(),
            edge_xy=e[:, 0] + 1j * e[:, 1],
            edge_z=e[:, 2].copy(),
            on_edge=np.any(e != 0.0, axis=1),
            neighbours=neighbours,
            neighbours_t=np.ascontiguousarray(neighbours.T),
            reach=cat((m._neighbour_reach for m in models), 0).ravel(),
            grid=cat(
                (m._grid_index.ravel() + off for m, off in zip(models, point_offset, strict=True)),
                0,
            )
            .ravel()
            .astype(np.int32),
            grid_offset=grid_offset,
            point_offset=point_offset,
            grid_origin=np.array([m._grid_origin for m in models]).reshape(-1, 3),
            grid_top=np.array([m._grid_max for m in models], dtype=np.intp).reshape(-1, 3),
            grid_strides=np.array([m._grid_strides for m in models], dtype=np.intp).reshape(-1, 3),
            spacing=np.array([m.spacing_m for m in models]),
            height=np.array([m.height for m in models]),
            seen_lo=np.array([m.seen_extent.min(axis=0) for m in models]).reshape(-1, 2),
            seen_hi=np.array([m.seen_extent.max(axis=0) for m in models]).reshape(-1, 2),
            radius=np.array([m.radius for m in models]),
            yaw_period=np.array([m.yaw_period for m in models]),
            tree=cKDTree(
                p + np.repeat(np.arange(len(models)), sizes)[:, None] * [MODEL_SEPARATION_M, 0, 0]
            ),
            coverage_samples=tuple(
                off + np.arange(0, size, max(1, size // COVERAGE_SAMPLES))
                for off, size in zip(point_offset, sizes, strict=True)
            ),
        )

    def lookup(self, model: NDArray[np.intp]) -> _Lookup:
        """The grid constants of hypotheses against ``model`` (K,) (model indices)."""
        return _Lookup(
            model=model,
            origin=self.grid_origin[model].T[:, :, None],
            top=self.grid_top[model].T[:, :, None],
            strides=self.grid_strides[model].T[:, :, None],
            offset=self.grid_offset[model, None],
            spacing2=self.spacing[model, None] ** 2,
        )

    def grid_guess(self, qxy: ComplexArray, qz: FloatArray, lk: _Lookup) -> NDArray[np.int32]:
        """(K, N) global index of the sample nearest to the grid cell of each point
        (``qxy`` (K, N) complex, ``qz`` (K, N) [m], object frames): off the exact closest
        sample by at most a cell diagonal (7 mm)."""
        i = ((np.stack((qxy.real, qxy.imag, qz)) - lk.origin) * (1.0 / GRID_CELL_M)).astype(np.intp)
        np.maximum(i, 0, out=i)  # np.clip(i, 0, lk.top), without its Python overhead
        np.minimum(i, lk.top, out=i)
        i *= lk.strides
        return np.take(self.grid, i.sum(axis=0) + lk.offset)

    def closest(
        self,
        qxy: ComplexArray,
        qz: FloatArray,
        lk: _Lookup,
        bound: float = np.inf,
        guess: NDArray[np.int32] | None = None,
    ) -> tuple[NDArray[np.int32], FloatArray]:
        """Exact closest sample to each point (as :meth:`grid_guess`) that has one within
        ``bound`` [m]: (K, N) global indices and (K, N) distances [m]; a point with none gets
        distance inf (and an approximate closest sample).

        Mostly without the k-d tree: the best s of the NEIGHBOURS of the grid's guess g is
        the exact closest sample whenever ``|q - s| + |q - g| < reach(g)``: the exact one lies
        within |q - s| of q, so within that sum of g, so among g's neighbours. That certifies
        ~98 % of the points of a fitted cluster; the rest (far off the surface, whose searches
        ``bound`` keeps short) are looked up in the k-d tree. ``guess`` (K, N) replaces the
        grid's: the closest samples of a nearby pose, as in the next Gauss-Newton step, are
        better guesses.
        """
        shape = qz.shape
        guess = (self.grid_guess(qxy, qz, lk) if guess is None else guess).ravel()
        x, y, z = qxy.real.ravel(), qxy.imag.ravel(), qz.ravel()
        # (NEIGHBOURS, P), the guesses first: the arithmetic runs along rows of all P points
        candidates = np.take(self.neighbours_t, guess, axis=1)
        dx = np.take(self.x, candidates)
        dx -= x
        dy = np.take(self.y, candidates)
        dy -= y
        dz = np.take(self.z, candidates)
        dz -= z
        dist2 = np.multiply(dx, dx, out=dx)  # dx^2 + dy^2 + dz^2, in place
        dist2 += np.multiply(dy, dy, out=dy)
        dist2 += np.multiply(dz, dz, out=dz)
        best = np.argmin(dist2, axis=0) * len(guess) + np.arange(len(guess))
        idx, d = np.take(candidates, best), np.sqrt(np.take(dist2, best))
        unsure = np.flatnonzero(d + np.sqrt(dist2[0]) >= np.take(self.reach, guess))
        if len(unsure):  # one query of the all-models tree, each point shifted to its model
            shift = lk.model[unsure // shape[1]] * MODEL_SEPARATION_M
            q = np.column_stack((x[unsure] + shift, y[unsure], z[unsure]))
            d_tree, i_tree = self.tree.query(q, distance_upper_bound=bound)
            found = np.isfinite(d_tree)
            idx[unsure[found]] = i_tree[found]
            d[unsure] = d_tree
        return idx.reshape(shape), d.reshape(shape)


_CATALOG_DATABASES: dict[tuple[Any, ...], ModelDatabase] = {}
"""ModelDatabase.from_catalog's per-process cache, keyed by spacing and catalog content."""


@dataclass(frozen=True, eq=False)
class ModelDatabase:
    """The known objects, by name."""

    models: tuple[ObjectModel, ...]
    _packed: _PackedModels = field(init=False, repr=False)

    def __post_init__(self) -> None:
        names = [m.name for m in self.models]
        if len(set(names)) != len(names):
            raise ConfigError(f"model names must be unique, got {names}")
        object.__setattr__(self, "_packed", _PackedModels.of(self.models))

    @classmethod
    def from_specs(
        cls,
        specs: Iterable[ObjectSpecLike] | Mapping[str, ObjectSpecLike],
        spacing_m: float = DEFAULT_SPACING_M,
        views: SeenViews | None = None,
    ) -> ModelDatabase:
        """Models of catalog specs (an iterable of specs, or a ``{name: spec}`` mapping);
        ``views``: where the table camera sees them from (:class:`SeenViews`)."""
        values = specs.values() if isinstance(specs, Mapping) else specs
        return cls(tuple(ObjectModel.from_spec(s, spacing_m, views) for s in values))

    @classmethod
    def from_catalog(cls, spacing_m: float = DEFAULT_SPACING_M) -> ModelDatabase:
        """Models of the known objects of ``cograsp.grasping.catalog.CATALOG``.

        Known objects are the thesis' (2.2.1: a cluster that matches a model of the database
        gets its ID; 3.3: can, bottle, tape, ...), marked ``ObjectSpec.known``; the objects of
        the IR experiments (3.4) are unknown objects, and a cluster of one is dropped. Built
        once per process for each spacing and catalog content (~1 s: every trial's table
        perception asked for it anew); the specs are frozen, so a changed catalog is a new key
        and never gets a stale database. The database is read-only.
        """
        try:
            from cograsp.grasping.catalog import CATALOG
        except ImportError as exc:  # the catalog is another module's; say what is missing
            raise CograspError(f"no object catalog: cograsp.grasping.catalog ({exc})") from exc
        known = [spec for spec in CATALOG.values() if spec.known]
        key = (float(spacing_m), tuple(CATALOG.items()))
        try:
            cached = _CATALOG_DATABASES.get(key)
        except TypeError:  # an unhashable spec: build without caching
            return cls.from_specs(known, spacing_m)
        if cached is None:
            cached = _CATALOG_DATABASES[key] = cls.from_specs(known, spacing_m)
        return cached

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.models)

    def __getitem__(self, name: str) -> ObjectModel:
        for m in self.models:
            if m.name == name:
                return m
        raise UnknownName("object", name, self.names)

    def __iter__(self) -> Iterator[ObjectModel]:
        return iter(self.models)

    def __len__(self) -> int:
        return len(self.models)


# --- matching ----------------------------------------------------------------------------


@dataclass(frozen=True)
class RecognitionConfig:
    """Parameters of :func:`recognise`.

    max_error_m: accept a match whose eq. 2.17 error is below this [m].
    min_coverage: fraction of the expected-visible model surface that must have cluster points
        within ``coverage_tol_m``.
    height_tol_m: |cluster top - model height| allowed [m] (noise, quantisation, occlusion).
    extent_tol_m: |cluster - model| largest and smallest footprint width allowed [m], the
        model's as seen by the camera (:attr:`ObjectModel.seen_extent`).
    min_height_m: points below this height were cut with the table; so are model points.
    yaw_step_deg: spacing of the ICP starting yaws within a model's symmetry period.
    coarse_iterations / fine_iterations: point-to-point iterations (grid) for all starts /
        at most this many Gauss-Newton distance iterations for the best start of each model.
    converged_m: a Gauss-Newton hypothesis stops once a step moves its points by less than
        this [m] (a long box's yaw takes several steps to settle, a can's pose two or three).
    max_points / coarse_points: cluster points used by the fine / coarse ICP phases (even
        subsamples of at most this many).
    trim_coarse_m / trim_fine_m: correspondences farther than this are ignored in the fit.
    max_incidence_deg: model surface seen more obliquely than this counts as not visible
        (the depth camera drops such returns).
    """

    max_error_m: float = 0.007
    min_coverage: float = 0.6
    coverage_tol_m: float = 0.01
    # cluster tops (a noisy maximum) lie 1-8 mm above the model's on the test frames: 15 mm
    # keeps a margin and still tells the 137 mm box from the 122 mm can before any ICP
    height_tol_m: float = 0.015
    extent_tol_m: float = 0.025
    min_height_m: float = 0.015
    yaw_step_deg: float = 45.0
    coarse_iterations: int = 8
    fine_iterations: int = 8
    converged_m: float = 0.0003
    max_points: int = 250
    coarse_points: int = 80
    trim_coarse_m: float = 0.05
    trim_fine_m: float = 0.03
    max_incidence_deg: float = 75.0

    def __post_init__(self) -> None:
        if self.max_error_m <= 0 or self.coverage_tol_m <= 0 or self.height_tol_m <= 0:
            raise ConfigError("max_error_m, coverage_tol_m and height_tol_m must be > 0")
        if not 0.0 <= self.min_coverage <= 1.0:
            raise ConfigError(f"min_coverage must be in [0, 1], got {self.min_coverage}")
        if self.yaw_step_deg <= 0 or self.max_points < 3:
            raise ConfigError("yaw_step_deg must be > 0 and max_points >= 3")
        if self.coarse_iterations < 1 or self.fine_iterations < 0 or self.converged_m < 0:
            raise ConfigError(
                "coarse_iterations >= 1, fine_iterations >= 0 and converged_m >= 0 required"
            )


@dataclass(frozen=True)
class Match:
    """A recognised cluster: the object's name and pose on the table.

    p_table_object: (3,) [m] object frame origin (bottom centre), table frame, z = 0.
    yaw: [rad] about the table normal, in ``[-yaw_period/2, yaw_period/2)``; 0 when
        ``yaw_period == 0`` (rotationally symmetric: yaw undefined).
    error_m: eq. 2.17 mean closest-point distance [m]. coverage: see RecognitionConfig.
    """

    name: str
    p_table_object: FloatArray
    yaw: float
    yaw_period: float
    error_m: float
    coverage: float

    @property
    def yaw_defined(self) -> bool:
        return self.yaw_period > 0.0

    @property
    def T_table_object(self) -> FloatArray:
        """(4, 4) object frame -> table frame."""
        T = np.eye(4)
        T[:2, :2] = _rotz(self.yaw)
        T[:3, 3] = self.p_table_object
        return T


def _wrap(yaw: float, period: float) -> float:
    if period <= 0.0:
        return 0.0
    return float((yaw + period / 2) % period - period / 2)


def _object_points(c_xy: ComplexArray, yaw: FloatArray, o: ComplexArray) -> ComplexArray:
    """Table-frame cluster points c_xy (K, N) (complex ``x + i y``) -> the K hypothesised
    object frames: ``q = exp(-i yaw) (c - o)``, the thesis' T_2D (eq. 2.16) inverted; heights
    are unchanged. yaw: (K,) [rad]; o: (K,) complex [m], the object origin on the table."""
    return (c_xy - o[:, None]) * np.exp(-1j * yaw)[:, None]


def _pose_after(
    yaw: FloatArray, o: ComplexArray, theta: FloatArray, shift: ComplexArray
) -> tuple[FloatArray, ComplexArray]:
    """The pose whose object points are ``exp(i theta) q + shift`` for the object points q of
    pose (yaw, o): yaw - theta (K,) [rad] and ``o - exp(i (yaw - theta)) shift`` (K,)."""
    yaw_new = yaw - theta
    return yaw_new, o - np.exp(1j * yaw_new) * shift


def _procrustes_2d(
    q: ComplexArray, m: ComplexArray, w: FloatArray
) -> tuple[FloatArray, ComplexArray, ComplexArray]:
    """Batched weighted 2D rigid fit ``m ~ exp(i dtheta) q + t`` (point to point, closed form).

    q, m: (K, N) complex [m]; w: (K, N) weights. With the weighted centroids qb, mb,
    ``dtheta = arg sum w conj(q - qb) (m - mb)`` maximises ``sum w (m - mb) . R (q - qb)``.
    Returns dtheta (K,) [rad], ``exp(i dtheta)`` (K,) and t (K,) complex [m].
    """
    W = np.maximum(w.sum(axis=1), 1e-12)
    wq = w * q
    qb, mb = wq.sum(axis=1) / W, (w * m).sum(axis=1) / W
    dtheta = np.angle((wq.conj() * m).sum(axis=1) - W * qb.conj() * mb)
    rot = np.exp(1j * dtheta)
    return dtheta, rot, mb - rot * qb


def _trimmed_weights(dist: FloatArray, w0: FloatArray, trim: float) -> FloatArray:
    """(K, N) weights: ``w0`` (1 for real points, 0 for padding) where dist < trim; all of
    ``w0`` for a hypothesis that keeps fewer than 3 points (nothing to fit otherwise)."""
    w = np.where(dist < trim, w0, 0.0)
    few = w.sum(axis=1) < 3
    if few.any():
        w[few] = w0[few]
    return w


def _point_to_point_step(
    packed: _PackedModels,
    lk: _Lookup,
    qxy: ComplexArray,
    qz: FloatArray,
    w0: FloatArray,
    trim: float,
) -> tuple[FloatArray, ComplexArray, ComplexArray, FloatArray]:
    """One ICP iteration (grid closest points, eq. 2.16-2.17) for K hypotheses.

    qxy (K, N) complex, qz (K, N): cluster points in each hypothesis' object frame [m]; w0:
    (K, N) 1 for real points, 0 for padding. Returns the increment (dtheta, exp(i dtheta), t)
    of :func:`_procrustes_2d` and the closest-point distances (K, N) [m] before it.
    """
    idx = packed.grid_guess(qxy, qz, lk)
    d_xy = np.take(packed.xy, idx) - qxy
    d_z = np.take(packed.z, idx) - qz
    dist = np.sqrt((d_xy * d_xy.conj()).real + d_z * d_z)
    dtheta, rot, t = _procrustes_2d(qxy, qxy + d_xy, _trimmed_weights(dist, w0, trim))
    return dtheta, rot, t, dist


def _distance_gauss_newton_step(
    packed: _PackedModels,
    lk: _Lookup,
    qxy: ComplexArray,
    qz: FloatArray,
    w0: FloatArray,
    trim: float,
    guess: NDArray[np.int32] | None = None,
) -> tuple[FloatArray, ComplexArray, ComplexArray, NDArray[np.int32]]:
    """One Gauss-Newton step on the distance to the model surface, for K hypotheses at once
    (arguments as :func:`_point_to_point_step`, ``guess`` as :meth:`_PackedModels.closest`);
    returns the increment (dtheta, exp(i dtheta), t) to apply as ``q' = exp(i dtheta) q + t``
    and the closest samples (K, N) it used.

    With the exact closest sample m_i (:meth:`_PackedModels.closest`), residual
    ``r_i = u_i . (q_i - m_i)`` where u_i is the sample's normal when m_i lies inside a face
    (point to plane: sub-millimetre although the samples are ``spacing_m`` apart), the
    direction to the edge line when m_i lies on an edge (point to line: what stops a box
    sliding along its one visible face, without the cogging of point-to-point matches along the
    edge), and the direction to m_i when q_i is far off m_i's face. Linearised in
    (dtheta, t_x, t_y); damped for the directions a symmetric object leaves free. Points with
    no sample within ``trim`` are left out of the fit, so their closest samples are not looked
    up exactly (they are only used by a hopeless hypothesis keeping fewer than 3 points).
    """
    idx, dist = packed.closest(qxy, qz, lk, bound=trim, guess=guess)
    r_xy, r_z = qxy - np.take(packed.xy, idx), qz - np.take(packed.z, idx)
    n_xy, n_z = np.take(packed.normal_xy, idx), np.take(packed.normal_z, idx)
    along = (n_xy.conj() * r_xy).real + n_z * r_z
    off_face = dist * dist - along * along > lk.spacing2  # |r - (n . r) n| > spacing
    e_xy, e_z = np.take(packed.edge_xy, idx), np.take(packed.edge_z, idx)
    r_e = (e_xy.conj() * r_xy).real + e_z * r_z
    # off an edge (e = 0) this is r itself: point to point; on one, point to line
    to_point = off_face | np.take(packed.on_edge, idx)
    u_xy = np.where(to_point, r_xy - r_e * e_xy, n_xy)
    u_z = np.where(to_point, r_z - r_e * e_z, n_z)
    norm = np.sqrt((u_xy * u_xy.conj()).real + u_z * u_z)
    degenerate = norm < 1e-9
    if degenerate.any():
        u_xy[degenerate], u_z[degenerate] = n_xy[degenerate], n_z[degenerate]
        norm[degenerate] = 1.0
    u_xy, u_z = u_xy / norm, u_z / norm
    w = _trimmed_weights(dist, w0, trim)
    # residual u . (q - m) and its derivatives at 0 in (dtheta, t_x, t_y), q' = e^(i dtheta) q + t
    u_q = u_xy.conj() * qxy
    A = np.stack((-u_q.imag, u_xy.real, u_xy.imag), axis=1)  # (K, 3, N)
    b = -((u_xy.conj() * r_xy).real + u_z * r_z)
    Aw = A * w[:, None, :]
    H = Aw @ A.transpose(0, 2, 1) + (1e-6 * w.sum(axis=1))[:, None, None] * np.eye(3)
    x = np.linalg.solve(H, Aw @ b[:, :, None])[:, :, 0]
    return x[:, 0], np.exp(1j * x[:, 0]), x[:, 1] + 1j * x[:, 2], idx


def _starts(
    model: ObjectModel, centroid: FloatArray, camera: FloatArray, config: RecognitionConfig
) -> tuple[FloatArray, ComplexArray]:
    """ICP starting poses of a model for a cluster: yaw (S,) [rad], o (S,) complex [m].

    One start per ``yaw_step_deg`` within the model's symmetry period (one for a rotationally
    symmetric model: more would be the same start), each placed where the model's expected
    visible centroid falls on the cluster's centroid (2,) [m]; the camera direction per start
    is taken with the object origin at the cluster centroid (orthographic: one viewing
    direction per start).
    """
    period = model.yaw_period if model.yaw_defined else 2 * math.pi
    n_starts = 1
    if model.yaw_defined:
        n_starts = max(1, round(period / math.radians(config.yaw_step_deg)))
    yaw = np.arange(n_starts) * (period / n_starts)
    view = np.empty((n_starts, 3))
    view[:, :2] = np.einsum("kij,j->ki", _rotz(-yaw), camera[:2] - centroid)
    view[:, 2] = camera[2] - model.height / 2
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    # model._normals_t is normals.T made contiguous: the same product, several times faster
    vis = (view @ model._normals_t > math.cos(math.radians(config.max_incidence_deg))) & (
        model.points[:, 2] > config.min_height_m
    )  # (S, M)
    v = (vis @ model.points[:, :2]) / np.maximum(vis.sum(axis=1), 1)[:, None]  # (S, 2)
    return yaw, (centroid[0] + 1j * centroid[1]) - np.exp(1j * yaw) * (v[:, 0] + 1j * v[:, 1])


def _coverage_samples(
    packed: _PackedModels,
    model: NDArray[np.intp],
    yaw: FloatArray,
    o: ComplexArray,
    camera: FloatArray,
    config: RecognitionConfig,
) -> tuple[FloatArray, NDArray[np.intp]]:
    """The samples the camera should see of K posed models: normal facing it, not more oblique
    than ``max_incidence_deg``, above the height cut (of a fixed subsample of each model's).

    model: (K,) model indices; yaw (K,) [rad], o (K,) complex [m]: poses on the table;
    camera: (3,) [m] table frame. Returns the samples (V, 3) [m] (table frame) and (V,) the
    pose k each belongs to.
    """
    idx = [packed.coverage_samples[j] for j in model]
    owner = np.repeat(np.arange(len(model)), [len(i) for i in idx])
    idx = np.concatenate(idx)
    rot = np.exp(1j * yaw)[owner]
    p_xy = np.take(packed.xy, idx) * rot + o[owner]
    p_z = np.take(packed.z, idx)
    n_xy = np.take(packed.normal_xy, idx) * rot
    ray_xy, ray_z = (camera[0] + 1j * camera[1]) - p_xy, camera[2] - p_z
    facing = (n_xy.conj() * ray_xy).real + np.take(packed.normal_z, idx) * ray_z
    ray = np.sqrt((ray_xy * ray_xy.conj()).real + ray_z * ray_z)
    seen = (facing > math.cos(math.radians(config.max_incidence_deg)) * ray) & (
        p_z > config.min_height_m + 0.005
    )
    # np.compress per column: the rows of column_stack(...)[seen], several times faster
    seen_xyz = (np.compress(seen, c) for c in (p_xy.real, p_xy.imag, p_z))
    return np.column_stack(tuple(seen_xyz)), owner[seen]


def _cube_keys(p: FloatArray, side: float, group: NDArray[np.intp]) -> NDArray[np.int64]:
    """(N,) int64 key of the cube of the given side [m] holding each point p (N, 3) [m], within
    its group (N,) (points of different groups are never near): the group and the three cube
    indices, offset by 2^15 to be >= 0 (within 2^15 cubes of the origin, 190 m for 6 mm
    cubes), packed in 15 and 16 bits each, so that a neighbouring cube's key is the key plus a
    constant (:data:`_NEIGHBOUR_CUBES`)."""
    ijk = np.floor(p * (1.0 / side)).astype(np.int64) + (1 << 15)
    return (group.astype(np.int64) << 48) | (ijk[:, 0] << 32) | (ijk[:, 1] << 16) | ijk[:, 2]


_NEIGHBOUR_CUBES = np.array(
    [(i << 32) + (j << 16) + k for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)],
    dtype=np.int64,
)  # key offsets of a cube's 27 neighbours (itself included)


class _Proximity:
    """Which query points have a point of their own group closer than ``tol`` [m] (exact).

    Two points in one cube of side ``tol / sqrt(3)`` are closer than tol, so a query point whose
    cube holds a point is near without a search (~85 % of the visible samples of a matched
    model). For the others, every point closer than tol lies in the 27 cubes of side tol
    around the query's, which are looked up in the points sorted by cube. points: (N, 3) [m];
    group: (N,) e.g. the cluster of each point.
    """

    def __init__(self, points: FloatArray, group: NDArray[np.intp], tol: float) -> None:
        self.tol = tol
        self.small = tol / math.sqrt(3.0)
        self.small_keys = np.sort(_cube_keys(points, self.small, group))
        keys = _cube_keys(points, tol, group)
        order = np.argsort(keys)
        self.keys, self.points = keys[order], np.take(points, order, axis=0)

    def within(self, q: FloatArray, group: NDArray[np.intp]) -> NDArray[np.bool_]:
        """(Q,) whether each point q (Q, 3) [m] of group (Q,) has a point closer than tol."""
        keys = _cube_keys(q, self.small, group)
        at = np.minimum(np.searchsorted(self.small_keys, keys), len(self.small_keys) - 1)
        near = self.small_keys[at] == keys
        rest = np.flatnonzero(~near)
        if len(rest) == 0:
            return near
        q_rest = np.take(q, rest, axis=0)
        cubes = (_cube_keys(q_rest, self.tol, group[rest])[:, None] + _NEIGHBOUR_CUBES).ravel()
        start = np.searchsorted(self.keys, cubes, "left")
        count = np.searchsorted(self.keys, cubes, "right") - start
        # the points of each cube: concatenated ranges start .. start + count
        cube = np.repeat(np.arange(len(cubes)), count)
        idx = np.repeat(start - np.cumsum(count) + count, count) + np.arange(len(cube))
        d = np.take(self.points, idx, axis=0) - np.take(q_rest, cube // 27, axis=0)
        close = np.einsum("ij,ij->i", d, d) < self.tol * self.tol
        near[rest] = np.bincount(cube[close] // 27, minlength=len(rest)) > 0
        return near


def _evenly(points: FloatArray, n: int) -> FloatArray:
    """At most ``n`` rows of ``points`` (N, 3), evenly spaced in their order: a cluster's points
    come in image order, so these spread over what the camera sees of the object. Exactly n
    rows (not a stride's n to 2n) keep every hypothesis of a batch the same length."""
    if len(points) <= n:
        return points
    return np.take(points, (np.arange(n) * len(points)) // n, axis=0)  # faster than points[...]


def _padded(arrays: Sequence[FloatArray]) -> tuple[ComplexArray, FloatArray, FloatArray]:
    """(N_i, 3) point arrays stacked into (len, max N_i) arrays, each padded with its first
    point: planar positions (complex), heights, and weights (1 for real points, 0 padding)."""
    n = max(len(a) for a in arrays)
    xy = np.empty((len(arrays), n), dtype=np.complex128)
    z = np.empty((len(arrays), n))
    w = np.zeros((len(arrays), n))
    for k, a in enumerate(arrays):
        xy[k, : len(a)], z[k, : len(a)], w[k, : len(a)] = a[:, 0] + 1j * a[:, 1], a[:, 2], 1.0
        xy[k, len(a) :], z[k, len(a) :] = xy[k, 0], z[k, 0]
    return xy, z, w


def _back_facing_fraction(
    packed: _PackedModels,
    idx: NDArray[np.int32],
    dist: FloatArray,
    w0: FloatArray,
    yaw: FloatArray,
    o: ComplexArray,
    camera: FloatArray,
) -> FloatArray:
    """(K,) fraction of each hypothesis' matched points (closest sample ``idx`` (K, N) within
    the trim, ``dist`` finite) whose sample faces away from the camera (3,) [m, table frame]:
    a depth camera returns only surfaces facing it, so a right pose has few (those at the
    silhouette, a few %)."""
    cam_xy = ((camera[0] + 1j * camera[1]) - o) * np.exp(-1j * yaw)  # (K,) object frames
    to_cam_xy = cam_xy[:, None] - np.take(packed.xy, idx)
    to_cam_z = camera[2] - np.take(packed.z, idx)
    facing = (np.take(packed.normal_xy, idx).conj() * to_cam_xy).real
    facing += np.take(packed.normal_z, idx) * to_cam_z
    matched = (w0 > 0) & np.isfinite(dist)
    return ((facing < 0.0) & matched).sum(axis=1) / np.maximum(matched.sum(axis=1), 1)


def _refit_facing_side(
    packed: _PackedModels,
    lk: _Lookup,
    idx: NDArray[np.int32],
    qxy: ComplexArray,
    qz: FloatArray,
    w0: FloatArray,
    cam_xy: ComplexArray,
    cam_z: float,
    config: RecognitionConfig,
) -> tuple[FloatArray, ComplexArray, NDArray[np.int32]]:
    """Gauss-Newton point to plane of K hypotheses' points (qxy (K, N) complex, qz (K, N)
    [m], object frames; w0 (K, N) weights) against the model samples facing the camera only
    (at ``cam_xy`` (K,) complex, ``cam_z`` [m], object frames): the fit of a thin wall's seen
    side, which the fit against all samples can miss by the wall's thickness. Each point's
    sample is the nearest facing one among the NEIGHBOURS of its exact closest sample
    (:meth:`_PackedModels.closest`, ``lk`` its grid constants and ``idx`` (K, N) the first
    guesses): they hold the other side of a wall up to ~2 spacings thick. Returns the
    increment (theta (K,), shift (K,) complex), ``q' = exp(i theta) q + shift``, of the points,
    and their last closest samples (K, N)."""
    theta, shift = np.zeros(len(qxy)), np.zeros(len(qxy), dtype=np.complex128)
    qxy, cam_xy = qxy.copy(), cam_xy.copy()
    for _ in range(config.fine_iterations):
        idx = packed.closest(qxy, qz, lk, bound=config.trim_fine_m, guess=idx)[0]
        cand = np.take(packed.neighbours, idx, axis=0)  # (K, N, NEIGHBOURS)
        s_xy, s_z = np.take(packed.xy, cand), np.take(packed.z, cand)
        n_xy, n_z = np.take(packed.normal_xy, cand), np.take(packed.normal_z, cand)
        facing = (n_xy.conj() * (cam_xy[:, None, None] - s_xy)).real + n_z * (cam_z - s_z) > 0
        d_xy, d_z = qxy[..., None] - s_xy, qz[..., None] - s_z
        d2 = np.where(facing, (d_xy * d_xy.conj()).real + d_z * d_z, np.inf)
        best = np.argmin(d2, axis=2)[..., None]
        u_xy = np.take_along_axis(n_xy, best, axis=2)[..., 0]
        u_z = np.take_along_axis(n_z, best, axis=2)[..., 0]
        r = (u_xy.conj() * np.take_along_axis(d_xy, best, axis=2)[..., 0]).real
        r += u_z * np.take_along_axis(d_z, best, axis=2)[..., 0]  # signed distance to the plane
        near = np.take_along_axis(d2, best, axis=2)[..., 0] < config.trim_fine_m**2
        w = np.where(near, w0, 0.0)
        A = np.stack((-(u_xy.conj() * qxy).imag, u_xy.real, u_xy.imag), axis=1)  # (K, 3, N)
        Aw = A * w[:, None, :]
        H = Aw @ A.transpose(0, 2, 1)
        H += (1e-6 * np.maximum(w.sum(axis=1), 1.0))[:, None, None] * np.eye(3)
        x = np.linalg.solve(H, -(Aw @ r[:, :, None]))[:, :, 0]
        rot, t = np.exp(1j * x[:, 0]), x[:, 1] + 1j * x[:, 2]
        qxy = rot[:, None] * qxy + t[:, None]
        cam_xy = rot * cam_xy + t
        theta, shift = theta + x[:, 0], rot * shift + t
        if np.all(np.abs(t) < config.converged_m):
            break
    return theta, shift, idx


def recognise_all(
    clusters: Sequence[Cluster],
    database: ModelDatabase,
    p_table_camera: FloatArray,
    config: RecognitionConfig | None = None,
) -> tuple[Match | None, ...]:
    """Identify each cluster by 2D ICP against every plausible model (eq. 2.16-2.17).

    clusters: points in the table frame (z = height above the table, > ``config.min_height_m``).
    p_table_camera: (3,) [m] the camera's position in the table frame (for what it can see).
    Returns, per cluster, the best accepted match, or None for an unknown object.

    All (cluster, model, start) hypotheses of the frame iterate together, so a frame costs a
    fixed number of vectorised steps however many objects and models it holds:

    1. gates: a model is tried only if its height and footprint widths are within
       ``height_tol_m`` / ``extent_tol_m`` of the cluster's (a known object's size bounds what
       can match); the widths are those the camera sees of the model
       (:attr:`ObjectModel.seen_extent`, from any of its views), not its full footprint's,
       which an open object's cluster never spans (a bowl's: 3 cm less);
    2. coarse: ``coarse_iterations`` point-to-point iterations from every start, on
       ``coarse_points`` cluster points, grid closest points; per (cluster, model) the best
       start goes on, unless its error is beyond COARSE_REJECT_FACTOR times the acceptance;
    3. fine: Gauss-Newton steps on ``max_points`` cluster points, exact closest points, each
       hypothesis until its step moves it less than ``converged_m`` (at most
       ``fine_iterations``);
    4. accept: a fit with most points on samples facing away from the camera (a thin wall
       inside out) is redone against the facing samples (:func:`_refit_facing_side`); the
       eq. 2.17 error (exact closest points) must be below ``max_error_m``; of those, the
       lowest-error model whose coverage passes wins.
    """
    config = config or RecognitionConfig()
    camera = np.asarray(p_table_camera, dtype=np.float64)
    packed = database._packed
    models = database.models
    results: list[Match | None] = [None] * len(clusters)
    if not clusters or not models:
        return tuple(results)

    # 1. subsamples, gates and starting poses
    fine_pts, coarse_pts = [], []
    pair_cluster, pair_model, hyp_pair, hyp_yaw, hyp_o = [], [], [], [], []
    for i, cluster in enumerate(clusters):
        pts = cluster.points
        c = _evenly(pts, config.max_points)
        fine_pts.append(c)
        coarse_pts.append(_evenly(c, config.coarse_points))
        extent = footprint_extent(pts[:, :2], trim=EXTENT_TRIM)
        plausible = (
            (np.abs(cluster.height - packed.height) <= config.height_tol_m)
            & np.all(extent >= packed.seen_lo - config.extent_tol_m, axis=1)
            & np.all(extent <= packed.seen_hi + config.extent_tol_m, axis=1)
        )
        centroid = c[:, :2].mean(axis=0)
        for j in np.flatnonzero(plausible):
            yaw, o = _starts(models[j], centroid, camera, config)
            hyp_pair.append(np.full(len(yaw), len(pair_cluster)))
            pair_cluster.append(i)
            pair_model.append(int(j))
            hyp_yaw.append(yaw)
            hyp_o.append(o)
    if not pair_cluster:
        return tuple(results)
    pair_c = np.array(pair_cluster)
    pair_m = np.array(pair_model, dtype=np.intp)

    # 2. coarse ICP of every start
    hp = np.concatenate(hyp_pair)
    yaw, o = np.concatenate(hyp_yaw), np.concatenate(hyp_o)
    c_xy, c_z, c_w = _padded(coarse_pts)
    qz, w0, lk = c_z[pair_c[hp]], c_w[pair_c[hp]], packed.lookup(pair_m[hp])
    qxy = _object_points(c_xy[pair_c[hp]], yaw, o)
    theta, shift = np.zeros(len(yaw)), np.zeros(len(yaw), dtype=np.complex128)
    dist = np.zeros(w0.shape)
    for _ in range(config.coarse_iterations):
        dtheta, rot, t, dist = _point_to_point_step(packed, lk, qxy, qz, w0, config.trim_coarse_m)
        qxy = rot[:, None] * qxy + t[:, None]
        theta, shift = theta + dtheta, rot * shift + t
    yaw, o = _pose_after(yaw, o, theta, shift)
    coarse_error = (dist * w0).sum(axis=1) / w0.sum(axis=1)
    order = np.lexsort((coarse_error, hp))  # by pair, then by error: each pair's best first
    first = order[np.flatnonzero(np.diff(hp[order], prepend=-1))]
    survive = first[coarse_error[first] <= COARSE_REJECT_FACTOR * config.max_error_m]
    if len(survive) == 0:
        return tuple(results)

    # 3. Gauss-Newton polish of each surviving pair's best start
    pairs = hp[survive]
    yaw, o = yaw[survive], o[survive]
    c_xy, c_z, c_w = _padded(fine_pts)
    qz, w0, lk = c_z[pair_c[pairs]], c_w[pair_c[pairs]], packed.lookup(pair_m[pairs])
    qxy = _object_points(c_xy[pair_c[pairs]], yaw, o)
    theta, shift = np.zeros(len(yaw)), np.zeros(len(yaw), dtype=np.complex128)
    idx = packed.grid_guess(qxy, qz, lk)  # each step's closest samples are the next's guesses
    # a hypothesis stops once a step moves none of its points by more than converged_m: its
    # translation plus the rotation's sweep at the model's radius (none for a model whose yaw
    # is free, which a rotation does not move off its surface)
    sweep = np.where(packed.yaw_period[pair_m[pairs]] > 0.0, packed.radius[pair_m[pairs]], 0.0)
    active = np.arange(len(pairs))
    for _ in range(config.fine_iterations):
        dtheta, rot, t, idx[active] = _distance_gauss_newton_step(
            packed,
            packed.lookup(pair_m[pairs[active]]),
            qxy[active],
            qz[active],
            w0[active],
            config.trim_fine_m,
            idx[active],
        )
        qxy[active] = rot[:, None] * qxy[active] + t[:, None]
        theta[active], shift[active] = theta[active] + dtheta, rot * shift[active] + t
        active = active[np.abs(t) + np.abs(dtheta) * sweep[active] > config.converged_m]
        if len(active) == 0:
            break
    yaw, o = _pose_after(yaw, o, theta, shift)

    # 4. eq. 2.17 error, then coverage of the best candidates, per cluster. Points farther than
    # the fine trim count as that far: a lower bound on the error, exact when it may pass.
    idx, dist = packed.closest(qxy, qz, lk, bound=config.trim_fine_m, guess=idx)
    # A thin wall (a bowl's) also fits inside out, shifted by its thickness (the near wall's
    # outside onto the model's inside, the far wall's inside onto its outside), at about the
    # same error: most points then match samples facing away from the camera, which it cannot
    # have seen. Such a fit is redone against the samples facing the camera only.
    back = _back_facing_fraction(packed, idx, dist, w0, yaw, o, camera)
    inside_out = np.flatnonzero(back > INSIDE_OUT_FRACTION)
    if len(inside_out):
        io_lk = packed.lookup(lk.model[inside_out])
        cam_xy = ((camera[0] + 1j * camera[1]) - o[inside_out]) * np.exp(-1j * yaw[inside_out])
        dtheta, dshift, io_idx = _refit_facing_side(
            packed,
            io_lk,
            idx[inside_out],
            qxy[inside_out],
            qz[inside_out],
            w0[inside_out],
            cam_xy,
            camera[2],
            config,
        )
        qxy[inside_out] = np.exp(1j * dtheta)[:, None] * qxy[inside_out] + dshift[:, None]
        yaw[inside_out], o[inside_out] = _pose_after(yaw[inside_out], o[inside_out], dtheta, dshift)
        dist[inside_out] = packed.closest(
            qxy[inside_out], qz[inside_out], io_lk, bound=config.trim_fine_m, guess=io_idx
        )[1]
    far = np.isinf(dist) & (w0 > 0)
    error = (np.where(far, config.trim_fine_m, dist) * w0).sum(axis=1) / w0.sum(axis=1)
    redo = np.flatnonzero(far.any(axis=1) & (error <= config.max_error_m))
    if len(redo):
        dist = packed.closest(qxy[redo], qz[redo], packed.lookup(lk.model[redo]))[1]
        error[redo] = (dist * w0[redo]).sum(axis=1) / w0[redo].sum(axis=1)
    ranked = {}  # per cluster, its candidates passing the error, lowest error first
    for i in range(len(clusters)):
        candidates = np.flatnonzero((pair_c[pairs] == i) & (error <= config.max_error_m))
        if len(candidates):
            ranked[i] = list(candidates[np.argsort(error[candidates], kind="stable")])
    if not ranked:
        return tuple(results)
    # coverage: every cluster's next candidate at once, against all clusters' points together
    subsamples = [_evenly(clusters[i].points, COVERAGE_CLUSTER_POINTS) for i in ranked]
    near = _Proximity(
        np.concatenate(subsamples),
        np.repeat(list(ranked), [len(p) for p in subsamples]),
        config.coverage_tol_m,
    )
    while ranked:
        tried = [(i, ks.pop(0)) for i, ks in ranked.items()]
        ks = np.array([k for _, k in tried])
        samples, owner = _coverage_samples(
            packed, pair_m[pairs[ks]], yaw[ks], o[ks], camera, config
        )
        hits = near.within(samples, np.array([i for i, _ in tried])[owner])
        seen = np.bincount(owner, minlength=len(tried))
        covered = np.bincount(owner, weights=hits, minlength=len(tried))
        for (i, k), n_seen, n_hit in zip(tried, seen, covered, strict=True):
            coverage = float(n_hit / n_seen) if n_seen else 0.0
            if coverage < config.min_coverage:
                if not ranked[i]:
                    del ranked[i]
                continue
            del ranked[i]
            model = models[pair_m[pairs[k]]]
            results[i] = Match(
                name=model.name,
                p_table_object=np.array([o[k].real, o[k].imag, 0.0]),
                yaw=_wrap(float(yaw[k]), model.yaw_period),
                yaw_period=model.yaw_period,
                error_m=float(error[k]),
                coverage=coverage,
            )
    return tuple(results)


def recognise(
    cluster: Cluster,
    database: ModelDatabase,
    p_table_camera: FloatArray,
    config: RecognitionConfig | None = None,
) -> Match | None:
    """Identify one cluster by 2D ICP against every plausible model (eq. 2.16-2.17).

    cluster: points in the table frame (z = height above the table, > ``config.min_height_m``).
    p_table_camera: (3,) [m] the camera's position in the table frame (for what it can see).
    Returns the best accepted match, or None for an unknown object. See :func:`recognise_all`,
    which does a whole frame's clusters at once.
    """
    return recognise_all((cluster,), database, p_table_camera, config)[0]
