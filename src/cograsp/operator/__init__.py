"""cograsp.operator: the human side (thesis 2.1): skeleton input, sources, recording, retarget
and filters. Modules append their names to ``__all__`` below."""

from cograsp.operator.filters import (
    FILTERS,
    JointFilter,
    MeanFilter,
    OneEuroFilter,
    make_filter,
)
from cograsp.operator.recording import (
    RecordedMessage,
    RecordingWriter,
    ReplaySource,
    iter_records,
)
from cograsp.operator.retarget import (
    R_CHEST_TRACKER,
    ArmRetargeter,
    RetargetConfig,
    Retargeter,
    RetargetResult,
    TeleopFilter,
    arm_angles_from_directions,
    retarget_filter_frame,
)
from cograsp.operator.skeleton import (
    JOINT_NAMES,
    Joint,
    SkeletonFrame,
    TPoseCalibrator,
    UserCalibration,
    UserEvent,
    UserEventKind,
    UserPresence,
    is_t_pose,
)
from cograsp.operator.sources import (
    SOURCES,
    FrameListSource,
    SkeletonSource,
    SourceBase,
    iter_source,
    open_source,
    register_source,
)

__all__ = [
    # skeleton
    "JOINT_NAMES",
    "Joint",
    "SkeletonFrame",
    "TPoseCalibrator",
    "UserCalibration",
    "UserEvent",
    "UserEventKind",
    "UserPresence",
    "is_t_pose",
    # sources
    "SOURCES",
    "FrameListSource",
    "SkeletonSource",
    "SourceBase",
    "iter_source",
    "open_source",
    "register_source",
    # recording
    "RecordedMessage",
    "RecordingWriter",
    "ReplaySource",
    "iter_records",
    # retarget
    "R_CHEST_TRACKER",
    "ArmRetargeter",
    "RetargetConfig",
    "RetargetResult",
    "Retargeter",
    "TeleopFilter",
    "arm_angles_from_directions",
    "retarget_filter_frame",
    # filters
    "FILTERS",
    "JointFilter",
    "MeanFilter",
    "OneEuroFilter",
    "make_filter",
]
