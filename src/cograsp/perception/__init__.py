"""cograsp.perception: tabletop perception of the thesis' section 2.2.1-2.2.2.

Kinect v1 depth camera model -> table plane (RANSAC, eq. 2.14-2.15) -> Euclidean clusters ->
2D ICP recognition (eq. 2.16-2.17) -> objects in the robot base frame through the camera
calibration (eq. 2.18).
"""

from cograsp.perception.calibration import (
    Calibration,
    DegeneratePoints,
    calibrate_four_points,
    calibrate_least_squares,
)
from cograsp.perception.clusters import (
    MIN_OBJECT_SEPARATION_M,
    Cluster,
    ClusterConfig,
    euclidean_clusters,
)
from cograsp.perception.depth_camera import (
    DepthCameraSpec,
    R_mjcamera_camera,
    T_mjcamera_camera,
    add_kinect_noise,
    deproject,
    incidence_cosine,
)
from cograsp.perception.pipeline import (
    PerceptionConfig,
    PerceptionResult,
    RecognisedObject,
    StageTimings,
    perceive,
)
from cograsp.perception.plane import (
    PlaneFit,
    RansacConfig,
    TableBounds,
    fit_plane_ransac,
    height_band,
    points_above_plane,
    ransac_iterations,
    table_frame,
    to_table,
)
from cograsp.perception.recognition import (
    Match,
    ModelDatabase,
    ObjectModel,
    RecognitionConfig,
    SeenViews,
    recognise,
    recognise_all,
    sample_spec_surface,
    seen_extents,
)

__all__ = [
    "MIN_OBJECT_SEPARATION_M",
    "Calibration",
    "Cluster",
    "ClusterConfig",
    "DegeneratePoints",
    "DepthCameraSpec",
    "Match",
    "ModelDatabase",
    "ObjectModel",
    "PerceptionConfig",
    "PerceptionResult",
    "PlaneFit",
    "R_mjcamera_camera",
    "RansacConfig",
    "RecognisedObject",
    "RecognitionConfig",
    "SeenViews",
    "StageTimings",
    "T_mjcamera_camera",
    "TableBounds",
    "add_kinect_noise",
    "calibrate_four_points",
    "calibrate_least_squares",
    "deproject",
    "euclidean_clusters",
    "fit_plane_ransac",
    "height_band",
    "incidence_cosine",
    "perceive",
    "points_above_plane",
    "ransac_iterations",
    "recognise",
    "recognise_all",
    "sample_spec_surface",
    "seen_extents",
    "table_frame",
    "to_table",
]
