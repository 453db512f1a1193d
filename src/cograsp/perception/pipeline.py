"""Tabletop perception, end to end: cloud -> table -> clusters -> recognised objects (2.2.1).

Thesis 2.2.1 and Fig. 2.19: segment the table (the dominant plane, RANSAC eq. 2.14-2.15),
keep the points above it and over it, split them into objects (Euclidean clusters), identify
each by 2D ICP against the model database (eq. 2.16-2.17); 2.2.2: convert the poses from the
camera frame into the robot base frame with the calibrated ``T_base_camera`` (eq. 2.18).

The table frame used inside has z along the table normal and x along the base's x axis
projected on the table, so a yaw on the table is (for a level table) a yaw in the base.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError
from cograsp.perception.clusters import Cluster, ClusterConfig, euclidean_clusters
from cograsp.perception.plane import (
    PlaneFit,
    RansacConfig,
    TableBounds,
    fit_plane_ransac,
    height_band,
    table_frame,
    to_table,
)
from cograsp.perception.recognition import ModelDatabase, RecognitionConfig, recognise_all

__all__ = [
    "PerceptionConfig",
    "PerceptionResult",
    "RecognisedObject",
    "StageTimings",
    "perceive",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PerceptionConfig:
    """Parameters of :func:`perceive`, composed of each stage's.

    min_height_m / max_height_m: candidate object points lie this far above the table [m];
        the lower cut must clear the table's depth noise (and equals recognition's).
    bounds_margin_m: shrink the table hull by this much before keeping points over it [m].
    max_points: clouds larger than this are decimated (strided) before the plane fit.
    """

    ransac: RansacConfig = field(default_factory=RansacConfig)
    clusters: ClusterConfig = field(default_factory=ClusterConfig)
    recognition: RecognitionConfig = field(default_factory=RecognitionConfig)
    max_height_m: float = 0.5
    bounds_margin_m: float = 0.0
    max_points: int = 50_000

    @property
    def min_height_m(self) -> float:
        return self.recognition.min_height_m

    def __post_init__(self) -> None:
        if not self.min_height_m < self.max_height_m:
            raise ConfigError(
                f"need min_height_m < max_height_m, got {self.min_height_m}, {self.max_height_m}"
            )
        if self.max_points < 3:
            raise ConfigError(f"max_points must be >= 3, got {self.max_points}")


@dataclass(frozen=True, eq=False)
class RecognisedObject:
    """A known object found on the table, in the robot base frame.

    name: the model's (catalog) name, the thesis' ID. T_base_object: (4, 4) object frame
    (bottom centre, z up) -> base. p_base_object: (3,) [m] its origin. yaw: [rad] about the
    table normal relative to the base x axis; 0 when ``yaw_defined`` is False (rotationally
    symmetric object). p_base_centroid: (3,) [m] the cluster's centroid (the thesis' position).
    error_m: ICP error (eq. 2.17). coverage: fraction of the expected visible surface seen.
    """

    name: str
    T_base_object: FloatArray
    p_base_object: FloatArray
    yaw: float
    yaw_defined: bool
    p_base_centroid: FloatArray
    error_m: float
    coverage: float
    n_points: int


@dataclass(frozen=True)
class StageTimings:
    """Wall-clock time of each stage [s]."""

    plane_s: float
    above_s: float
    clusters_s: float
    recognition_s: float

    @property
    def total_s(self) -> float:
        return self.plane_s + self.above_s + self.clusters_s + self.recognition_s


@dataclass(frozen=True, eq=False)
class PerceptionResult:
    """What :func:`perceive` found.

    objects: recognised objects, nearest the camera first. unknown: clusters that matched no
    model (table frame). table: the plane fit (camera frame, over the possibly decimated
    points). T_camera_table: (4, 4) the table frame. timings: per stage.
    """

    objects: tuple[RecognisedObject, ...]
    unknown: tuple[Cluster, ...]
    table: PlaneFit
    T_camera_table: FloatArray
    timings: StageTimings


def perceive(
    points_camera: FloatArray,
    T_base_camera: FloatArray,
    database: ModelDatabase,
    config: PerceptionConfig | None = None,
    rng: np.random.Generator | int | None = 0,
    keep: Callable[[FloatArray], NDArray[np.bool_]] | None = None,
) -> PerceptionResult:
    """Find the known objects on the table in one depth frame.

    points_camera: (N, 3) [m] ``p_camera_points`` in the optical camera frame (x right, y down,
        z forward; :func:`cograsp.perception.depth_camera.deproject`).
    T_base_camera: (4, 4) camera -> robot base (from :mod:`cograsp.perception.calibration`).
    database: the known objects. rng: seed or Generator for RANSAC (deterministic by default).
    keep: an optional filter of the candidate object points (camera frame, (M, 3) -> (M,)
        bool): the robot self-filter goes here, so that it tests only the points above the
        table instead of the whole frame.
    Raises ObjectNotFound when no table plane is found; no recognised object is not an error.
    """
    config = config or PerceptionConfig()
    T_base_camera = np.asarray(T_base_camera, dtype=np.float64)
    if T_base_camera.shape != (4, 4):
        raise ConfigError(f"T_base_camera must be (4, 4), got {T_base_camera.shape}")
    points = np.asarray(points_camera, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ConfigError(f"points_camera must be (N, 3), got {points.shape}")
    if len(points) > config.max_points:
        points = points[:: -(-len(points) // config.max_points)]

    t0 = time.perf_counter()
    # one copy into row-major order: every later full-cloud pass (plane scoring and checks,
    # heights, gathers) runs several times faster than on a strided view such as a decimation
    points = np.ascontiguousarray(points)
    points_t = np.ascontiguousarray(points.T)  # (3, N): for the passes over all the points
    plane = fit_plane_ransac(points, rng=rng, config=config.ransac, points_t=points_t)
    x_hint = T_base_camera[:3, :3].T @ np.array([1.0, 0.0, 0.0])  # base x in the camera frame
    T_camera_table = table_frame(
        plane,
        origin_hint=np.take(points, np.flatnonzero(plane.inliers)[::97], axis=0).mean(axis=0),
        x_hint=x_hint,
    )
    t1 = time.perf_counter()

    bounds = TableBounds.from_plane(points, plane, T_camera_table)
    candidates = height_band(points, plane, config.min_height_m, config.max_height_m, points_t)
    # np.take / np.compress: the same rows as fancy indexing, several times faster on (N, 3)
    above = np.take(points, candidates, axis=0)
    if keep is not None:
        above = np.compress(keep(above), above, axis=0)
    p_table = to_table(above, T_camera_table)
    p_table = np.compress(bounds.contains(p_table[:, :2], config.bounds_margin_m), p_table, axis=0)
    t2 = time.perf_counter()

    clusters = euclidean_clusters(p_table, config.clusters)
    t3 = time.perf_counter()

    p_table_camera = to_table(np.zeros((1, 3)), T_camera_table)[0]
    T_base_table = T_base_camera @ T_camera_table
    objects: list[tuple[float, RecognisedObject]] = []
    unknown: list[Cluster] = []
    matches = recognise_all(clusters, database, p_table_camera, config.recognition)
    for cluster, match in zip(clusters, matches, strict=True):
        if match is None:
            unknown.append(cluster)
            continue
        T_base_object = T_base_table @ match.T_table_object
        x_axis = T_base_object[:3, 0]
        yaw = 0.0
        if match.yaw_defined:  # wrapped into the model's symmetry period, like Match.yaw
            period = match.yaw_period
            yaw = float((np.arctan2(x_axis[1], x_axis[0]) + period / 2) % period - period / 2)
        distance = float(np.linalg.norm(cluster.centroid - p_table_camera))
        objects.append(
            (
                distance,
                RecognisedObject(
                    name=match.name,
                    T_base_object=T_base_object,
                    p_base_object=T_base_object[:3, 3].copy(),
                    yaw=yaw,
                    yaw_defined=match.yaw_defined,
                    p_base_centroid=T_base_table[:3, :3] @ cluster.centroid + T_base_table[:3, 3],
                    error_m=match.error_m,
                    coverage=match.coverage,
                    n_points=len(cluster.indices),
                ),
            )
        )
    t4 = time.perf_counter()
    objects.sort(key=lambda item: item[0])
    return PerceptionResult(
        objects=tuple(o for _, o in objects),
        unknown=tuple(unknown),
        table=plane,
        T_camera_table=T_camera_table,
        timings=StageTimings(t1 - t0, t2 - t1, t3 - t2, t4 - t3),
    )
