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
near it. This rejects a small unknown object that fits inside a large model.

Search. Per model, ICP starts from several yaws (one per ``yaw_step`` within the model's
symmetry period), each placed so that the model's expected visible centroid lands on the
cluster's centroid; all starts iterate together (vectorised), with closest points looked up
in a precomputed nearest-point voxel grid. The best start is then polished by Gauss-Newton on
the distance to the surface with exact k-d tree closest points (point to plane over a face,
point to point beyond its edges).

Symmetry. A model's yaw period is found from its surface samples: rotationally symmetric
objects (cans, bottles) have an undefined yaw, reported as 0 with ``yaw_period == 0``;
a rectangular box has period pi, a square one pi/2, a ring of 12 boxes pi/6; yaws are
reported in ``[-period/2, period/2)``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.spatial import cKDTree

from cograsp.errors import CograspError, ConfigError, UnknownName
from cograsp.perception.clusters import Cluster

__all__ = [
    "Match",
    "ModelDatabase",
    "ObjectModel",
    "ObjectSpecLike",
    "PartLike",
    "RecognitionConfig",
    "recognise",
    "footprint_extent",
    "sample_spec_surface",
]

FloatArray = NDArray[np.float64]

DEFAULT_SPACING_M = 0.004  # model surface sample spacing; below the Kinect's ~2 mm pixel at 1 m x2
GRID_CELL_M = 0.004  # nearest-point lookup grid for the coarse ICP phase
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
    square and round footprints, whose principal axes are undefined. For an upright object seen
    from above its cluster's widths are its footprint's (the top and the visible sides project
    inside the footprint and span it), which makes a cheap gate before ICP.
    """
    angles = np.arange(EXTENT_DIRECTIONS) * (np.pi / EXTENT_DIRECTIONS)
    proj = np.asarray(xy, dtype=np.float64) @ np.stack((np.cos(angles), np.sin(angles)))
    if trim <= 0.0:
        widths = proj.max(axis=0) - proj.min(axis=0)
    else:
        lo, hi = np.quantile(proj, [trim, 1.0 - trim], axis=0)
        widths = (hi - lo) / (1.0 - 2.0 * trim)  # unbiased for a uniform spread
    return np.array([widths.max(), widths.min()])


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
    object's z axis. spacing_m: [m] distance between neighbouring samples. extent: (2,) [m]
    largest and smallest footprint width (:func:`footprint_extent`).
    """

    name: str
    height: float
    points: FloatArray
    normals: FloatArray
    yaw_period: float
    radius: float
    spacing_m: float
    extent: FloatArray
    _tree: cKDTree = field(repr=False)
    _edge_dir: FloatArray = field(repr=False)
    _grid_origin: FloatArray = field(repr=False)
    _grid_index: NDArray[np.int32] = field(repr=False)
    _grid_max: NDArray[np.intp] = field(init=False, repr=False)
    _grid_strides: NDArray[np.intp] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        shape = np.array(self._grid_index.shape, dtype=np.intp)
        object.__setattr__(self, "_grid_max", shape - 1)
        object.__setattr__(self, "_grid_strides", np.array([shape[1] * shape[2], shape[2], 1]))

    @classmethod
    def from_spec(cls, spec: ObjectSpecLike, spacing_m: float = DEFAULT_SPACING_M) -> ObjectModel:
        """Sample the spec's surface and precompute the closest-point structures."""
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
        return cls(
            name=spec.name,
            height=float(spec.height),
            points=points,
            normals=normals,
            yaw_period=_yaw_period(points, tol=spacing_m),
            radius=float(np.linalg.norm(points[:, :2], axis=1).max()),
            spacing_m=spacing_m,
            extent=footprint_extent(points[:, :2]),
            _tree=tree,
            _edge_dir=_crease_directions(points, normals, tree, spacing_m),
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
class ModelDatabase:
    """The known objects, by name."""

    models: tuple[ObjectModel, ...]

    def __post_init__(self) -> None:
        names = [m.name for m in self.models]
        if len(set(names)) != len(names):
            raise ConfigError(f"model names must be unique, got {names}")

    @classmethod
    def from_specs(
        cls,
        specs: Iterable[ObjectSpecLike] | Mapping[str, ObjectSpecLike],
        spacing_m: float = DEFAULT_SPACING_M,
    ) -> ModelDatabase:
        """Models of catalog specs (an iterable of specs, or a ``{name: spec}`` mapping)."""
        values = specs.values() if isinstance(specs, Mapping) else specs
        return cls(tuple(ObjectModel.from_spec(s, spacing_m) for s in values))

    @classmethod
    def from_catalog(cls, spacing_m: float = DEFAULT_SPACING_M) -> ModelDatabase:
        """Models of every object in ``cograsp.grasping.catalog.CATALOG``."""
        try:
            from cograsp.grasping.catalog import CATALOG
        except ImportError as exc:  # the catalog is another module's; say what is missing
            raise CograspError(f"no object catalog: cograsp.grasping.catalog ({exc})") from exc
        return cls.from_specs(CATALOG, spacing_m)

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
    extent_tol_m: |cluster - model| largest and smallest footprint width allowed [m].
    min_height_m: points below this height were cut with the table; so are model points.
    yaw_step_deg: spacing of the ICP starting yaws within a model's symmetry period.
    coarse_iterations / fine_iterations: point-to-point iterations (grid) for all starts /
        Gauss-Newton distance iterations (exact k-d tree) for the best one.
    max_points / coarse_points: cluster points used by the fine / coarse ICP phases (strided
        subsamples).
    trim_coarse_m / trim_fine_m: correspondences farther than this are ignored in the fit.
    max_incidence_deg: model surface seen more obliquely than this counts as not visible
        (the depth camera drops such returns).
    """

    max_error_m: float = 0.007
    min_coverage: float = 0.6
    coverage_tol_m: float = 0.01
    height_tol_m: float = 0.02
    extent_tol_m: float = 0.025
    min_height_m: float = 0.015
    yaw_step_deg: float = 45.0
    coarse_iterations: int = 8
    fine_iterations: int = 3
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
        if self.coarse_iterations < 1 or self.fine_iterations < 0:
            raise ConfigError("coarse_iterations >= 1 and fine_iterations >= 0 required")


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


def _visible(
    points: FloatArray,
    normals: FloatArray,
    camera: FloatArray,
    config: RecognitionConfig,
) -> NDArray[np.bool_]:
    """Model samples the camera should see (normal facing it, not too oblique, above the cut)."""
    ray = camera - points
    cos = np.einsum("ij,ij->i", normals, ray) / np.linalg.norm(ray, axis=1)
    return (cos > math.cos(math.radians(config.max_incidence_deg))) & (
        points[:, 2] > config.min_height_m + 0.005
    )


def _procrustes_2d(q: FloatArray, m: FloatArray, w: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Batched weighted 2D rigid fit ``m ~ R(dtheta) q + t`` (point to point).

    q, m: (K, N, 2); w: (K, N) weights. Returns dtheta (K,) [rad], t (K, 2) [m].
    """
    W = np.maximum(w.sum(axis=1), 1e-12)[:, None]
    qb = np.einsum("kn,kni->ki", w, q) / W
    mb = np.einsum("kn,kni->ki", w, m) / W
    S = np.einsum("kn,kni,knj->kij", w, q - qb[:, None], m - mb[:, None])
    dtheta = np.arctan2(S[:, 0, 1] - S[:, 1, 0], S[:, 0, 0] + S[:, 1, 1])
    t = mb - np.einsum("kij,kj->ki", _rotz(dtheta), qb)
    return dtheta, t


def _to_object(c: FloatArray, yaw: FloatArray, o: FloatArray) -> FloatArray:
    """Cluster points c (N, 3) in the table frame -> (K, N, 3) in K hypothesised object frames:
    ``q = R(-yaw) (c_xy - o)``, z unchanged (the thesis' T_2D, eq. 2.16)."""
    K, N = len(yaw), len(c)
    q = np.empty((K, N, 3))
    q[..., :2] = np.einsum("kij,knj->kni", _rotz(-yaw), c[None, :, :2] - o[:, None, :])
    q[..., 2] = c[None, :, 2]
    return q


def _compose(
    yaw: FloatArray, o: FloatArray, dtheta: FloatArray, t: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Apply an object-frame increment q' = R(dtheta) q + t to the pose (yaw, o)."""
    yaw_new = yaw - dtheta
    return yaw_new, o - np.einsum("kij,kj->ki", _rotz(yaw_new), t)


def _point_to_point_step(
    model: ObjectModel, c: FloatArray, yaw: FloatArray, o: FloatArray, trim: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One ICP iteration (grid closest points) for K poses -> yaw, o, distances (K, N)."""
    q = _to_object(c, yaw, o)
    K, N, _ = q.shape
    m = model.points[model.nearest_index(q.reshape(-1, 3))].reshape(K, N, 3)
    dist = np.linalg.norm(m - q, axis=2)
    w = (dist < trim).astype(np.float64)
    w[w.sum(axis=1) < 3] = 1.0
    dtheta, t = _procrustes_2d(q[..., :2], m[..., :2], w)
    yaw, o = _compose(yaw, o, dtheta, t)
    return yaw, o, dist


def _distance_gauss_newton_step(
    model: ObjectModel, c: FloatArray, yaw: FloatArray, o: FloatArray, trim: float
) -> tuple[FloatArray, FloatArray]:
    """One Gauss-Newton step on the distance to the model surface, for one pose (K = 1).

    With the exact closest sample m_i, residual ``r_i = u_i . (q_i - m_i)`` where u_i is the
    sample's normal when m_i lies inside a face (point to plane: sub-millimetre although the
    samples are ``spacing_m`` apart), the direction to the edge line when m_i lies on an edge
    (point to line: what stops a box sliding along its one visible face, without the cogging
    of point-to-point matches along the edge), and the direction to m_i when q_i is far off
    m_i's face. Linearised in
    (dtheta, t_x, t_y); damped for the directions a symmetric object leaves free.
    """
    q = _to_object(c, yaw, o)[0]
    idx = model._tree.query(q)[1]
    r = q - model.points[idx]
    dist = np.linalg.norm(r, axis=1)
    u = model.normals[idx].copy()
    along = np.einsum("ij,ij->i", u, r)
    off_face = np.linalg.norm(r - along[:, None] * u, axis=1) > model.spacing_m
    u[off_face] = r[off_face]  # far off the face: point to point
    e = model._edge_dir[idx]
    on_edge = np.any(e != 0.0, axis=1)
    r_edge = r[on_edge] - np.einsum("ij,ij->i", r[on_edge], e[on_edge])[:, None] * e[on_edge]
    u[on_edge] = r_edge  # on an edge: point to line, free along the edge
    norm = np.linalg.norm(u, axis=1)
    degenerate = norm < 1e-9
    u[degenerate] = model.normals[idx[degenerate]]
    norm[degenerate] = 1.0
    n = u / norm[:, None]
    w = (dist < trim).astype(np.float64)
    if w.sum() < 3:
        w[:] = 1.0
    A = np.column_stack((n[:, 1] * q[:, 0] - n[:, 0] * q[:, 1], n[:, 0], n[:, 1]))
    b = -np.einsum("ij,ij->i", n, r)
    AtW = A.T * w
    x = np.linalg.solve(AtW @ A + 1e-6 * w.sum() * np.eye(3), AtW @ b)
    return _compose(yaw, o, x[:1], x[None, 1:])


def _fit_model(
    model: ObjectModel, c: FloatArray, camera: FloatArray, config: RecognitionConfig
) -> tuple[float, FloatArray, float]:
    """Best (yaw, o_xy, eq. 2.17 error) of a model to cluster points c (N, 3), table frame."""
    period = model.yaw_period if model.yaw_defined else 2 * math.pi
    n_starts = 1
    if model.yaw_defined:
        n_starts = max(1, round(period / math.radians(config.yaw_step_deg)))
    yaw = np.arange(n_starts) * (period / n_starts)
    centroid = c[:, :2].mean(axis=0)
    # Start where the model's expected visible centroid falls on the cluster's centroid; the
    # camera direction per start is taken with the object origin at the cluster centroid.
    # (orthographic: one viewing direction per start).
    view = np.empty((n_starts, 3))
    view[:, :2] = np.einsum("kij,j->ki", _rotz(-yaw), camera[:2] - centroid)
    view[:, 2] = camera[2] - model.height / 2
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    vis = (model.normals @ view.T > math.cos(math.radians(config.max_incidence_deg))) & (
        model.points[:, 2:3] > config.min_height_m
    )  # (M, K)
    counts = np.maximum(vis.sum(axis=0), 1)[:, None]
    v = (vis.T.astype(np.float64) @ model.points[:, :2]) / counts
    o = centroid - np.einsum("kij,kj->ki", _rotz(yaw), v)
    coarse = c[:: max(1, len(c) // config.coarse_points)]
    dist = np.zeros((n_starts, 1))
    for _ in range(config.coarse_iterations):
        yaw, o, dist = _point_to_point_step(model, coarse, yaw, o, config.trim_coarse_m)
    coarse_error = dist.mean(axis=1)
    best = int(np.argmin(coarse_error))
    if coarse_error[best] > COARSE_REJECT_FACTOR * config.max_error_m:
        return float(yaw[best]), o[best], float(coarse_error[best])  # hopeless: skip the polish
    yaw_b, o_b = yaw[best : best + 1], o[best : best + 1]
    for _ in range(config.fine_iterations):
        yaw_b, o_b = _distance_gauss_newton_step(model, c, yaw_b, o_b, config.trim_fine_m)
    q = _to_object(c, yaw_b, o_b)[0]
    error = float(np.linalg.norm(model.nearest(q) - q, axis=1).mean())  # eq. 2.17, exact
    return float(yaw_b[0]), o_b[0], error


def _coverage(
    model: ObjectModel,
    yaw: float,
    o: FloatArray,
    cluster_tree: cKDTree,
    camera: FloatArray,
    config: RecognitionConfig,
) -> float:
    """Fraction of the model samples the camera should see at (yaw, o) with cluster points
    within ``coverage_tol_m`` (on a fixed subsample of about COVERAGE_SAMPLES samples)."""
    step = max(1, len(model.points) // COVERAGE_SAMPLES)
    R = np.eye(3)
    R[:2, :2] = _rotz(yaw)
    p = model.points[::step] @ R.T + [o[0], o[1], 0.0]
    vis = _visible(p, model.normals[::step] @ R.T, camera, config)
    if not vis.any():
        return 0.0
    d, _ = cluster_tree.query(p[vis], distance_upper_bound=config.coverage_tol_m)
    return float(np.mean(d < config.coverage_tol_m))


def recognise(
    cluster: Cluster,
    database: ModelDatabase,
    p_table_camera: FloatArray,
    config: RecognitionConfig | None = None,
) -> Match | None:
    """Identify one cluster by 2D ICP against every plausible model (eq. 2.16-2.17).

    cluster: points in the table frame (z = height above the table, > ``config.min_height_m``).
    p_table_camera: (3,) [m] the camera's position in the table frame (for what it can see).
    Returns the best accepted match, or None for an unknown object.
    """
    config = config or RecognitionConfig()
    camera = np.asarray(p_table_camera, dtype=np.float64)
    pts = cluster.points
    c = pts[:: max(1, len(pts) // config.max_points)]
    extent = footprint_extent(pts[:, :2], trim=EXTENT_TRIM)
    cluster_tree: cKDTree | None = None
    best: Match | None = None
    for model in database:
        if abs(cluster.height - model.height) > config.height_tol_m:
            continue
        if np.any(np.abs(extent - model.extent) > config.extent_tol_m):
            continue
        yaw, o, error = _fit_model(model, c, camera, config)
        if error > config.max_error_m or (best is not None and error >= best.error_m):
            continue
        if cluster_tree is None:
            cluster_tree = cKDTree(pts[:: max(1, len(pts) // 1000)])
        coverage = _coverage(model, yaw, o, cluster_tree, camera, config)
        if coverage < config.min_coverage:
            continue
        best = Match(
            name=model.name,
            p_table_object=np.array([o[0], o[1], 0.0]),
            yaw=_wrap(yaw, model.yaw_period),
            yaw_period=model.yaw_period,
            error_m=error,
            coverage=coverage,
        )
    return best
