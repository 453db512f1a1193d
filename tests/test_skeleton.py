"""Tests of cograsp.operator.skeleton (thesis 2.1.1)."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.errors import InvalidMessage
from cograsp.operator.skeleton import (
    JOINT_NAMES,
    N_JOINTS,
    Joint,
    SkeletonFrame,
    TPoseCalibrator,
    UserEventKind,
    UserPresence,
    is_t_pose,
)


def pose(t_pose: bool, t_s: float = 0.0, user_id: int = 1) -> SkeletonFrame:
    """A standing operator 2 m from the camera, arms in a T (or hanging down)."""
    p = np.zeros((N_JOINTS, 3))
    p[:, 2] = 2.0
    p[Joint.HEAD, 1], p[Joint.NECK, 1], p[Joint.TORSO, 1] = 1.65, 1.45, 1.2
    for sign, (s, e, h) in ((1.0, (Joint.RIGHT_SHOULDER, Joint.RIGHT_ELBOW, Joint.RIGHT_HAND)),
                            (-1.0, (Joint.LEFT_SHOULDER, Joint.LEFT_ELBOW, Joint.LEFT_HAND))):
        p[s] = (sign * 0.2, 1.45, 2.0)
        d = np.array([sign, 0.0, 0.0]) if t_pose else np.array([0.0, -1.0, 0.0])
        p[e] = p[s] + 0.30 * d
        p[h] = p[e] + 0.25 * d
    return SkeletonFrame(t_s, user_id, p, np.ones(N_JOINTS))


def test_fifteen_joints_in_thesis_order() -> None:
    """There are 15 joints, listed as thesis 2.1.1 lists them."""
    assert N_JOINTS == 15
    assert JOINT_NAMES[:3] == ("head", "neck", "torso") and JOINT_NAMES[-1] == "right_foot"


def test_frame_rejects_wrong_shape_naming_the_field() -> None:
    """A (14, 3) position array raises InvalidMessage naming p_tracker_joints."""
    with pytest.raises(InvalidMessage, match="p_tracker_joints"):
        SkeletonFrame(0.0, 1, np.zeros((14, 3)), np.ones(N_JOINTS))


def test_frame_rejects_confidence_out_of_range() -> None:
    """A confidence of 2 raises InvalidMessage."""
    conf = np.ones(N_JOINTS)
    conf[0] = 2.0
    with pytest.raises(InvalidMessage, match="confidence"):
        SkeletonFrame(0.0, 1, np.zeros((N_JOINTS, 3)), conf)


def test_frame_rejects_nan_position_of_a_tracked_joint() -> None:
    """A NaN position needs confidence 0; otherwise InvalidMessage names the joint."""
    p = np.zeros((N_JOINTS, 3))
    p[Joint.RIGHT_HAND] = np.nan
    with pytest.raises(InvalidMessage, match="right_hand"):
        SkeletonFrame(0.0, 1, p, np.ones(N_JOINTS))


def test_frame_arrays_are_read_only_copies() -> None:
    """The frame copies its arrays and makes them read-only (a frozen value)."""
    p = np.zeros((N_JOINTS, 3))
    frame = SkeletonFrame(0.0, 1, p, np.ones(N_JOINTS))
    p[0, 0] = 9.0
    assert frame.p_tracker_joints[0, 0] == 0.0
    with pytest.raises(ValueError):
        frame.p_tracker_joints[0, 0] = 1.0


def test_t_pose_is_detected_and_arms_down_is_not() -> None:
    """Arms straight out sideways is a T-pose; arms hanging down is not."""
    assert is_t_pose(pose(True)) and not is_t_pose(pose(False))


def test_calibrator_returns_lengths_after_the_hold() -> None:
    """A T-pose held for hold_s gives the arm segment lengths; before that, nothing."""
    cal = TPoseCalibrator(hold_s=1.0)
    results = [cal.update(pose(True, t_s=i / 30)) for i in range(31)]
    assert all(r is None for r in results[:30])
    result = results[30]
    assert result is not None and result.user_id == 1
    assert result.upper_arm_m["right"] == pytest.approx(0.30)
    assert result.forearm_m["left"] == pytest.approx(0.25)
    assert result.shoulder_width_m == pytest.approx(0.40)


def test_calibrator_restarts_when_the_pose_is_left() -> None:
    """Dropping the arms restarts the hold."""
    cal = TPoseCalibrator(hold_s=0.5)
    for i in range(10):
        cal.update(pose(True, t_s=i / 30))
    cal.update(pose(False, t_s=10 / 30))
    assert cal.pose_held_s == 0.0


def test_presence_reports_new_user_and_user_lost() -> None:
    """Frames start a NEW_USER event; a gap longer than the timeout gives USER_LOST."""
    presence = UserPresence(timeout_s=0.5)
    first = presence.update(pose(False), 0.0)
    assert first is not None and first.kind is UserEventKind.NEW_USER
    assert presence.update(None, 0.4) is None
    lost = presence.update(None, 0.6)
    assert lost is not None and lost.kind is UserEventKind.USER_LOST and lost.user_id == 1
