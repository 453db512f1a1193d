"""Tests of cograsp.robot.trajectory (minimum jerk, thesis eq. 2.19)."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.errors import ConfigError
from cograsp.robot.trajectory import (
    MIN_JERK_PEAK_SPEED_FACTOR,
    MinJerkTrajectory,
    min_jerk,
    min_jerk_duration,
)

Q0 = np.array([0.1, -0.5, 1.2])
Q1 = np.array([0.9, 0.3, -0.4])
T = 1.7


def test_starts_and_ends_at_the_given_positions() -> None:
    """q(0) = q_start and q(T) = q_end."""
    np.testing.assert_allclose(min_jerk(Q0, Q1, T, 0.0).q, Q0)
    np.testing.assert_allclose(min_jerk(Q0, Q1, T, T).q, Q1)


def test_zero_velocity_and_acceleration_at_both_ends() -> None:
    """qd and qdd vanish at t = 0 and t = T."""
    for t in (0.0, T):
        s = min_jerk(Q0, Q1, T, t)
        np.testing.assert_allclose(s.qd, 0.0, atol=1e-12)
        np.testing.assert_allclose(s.qdd, 0.0, atol=1e-12)


def test_midpoint_is_halfway() -> None:
    """Eq. 2.19 at t = T/2 gives the mean of start and end (10/8 - 15/16 + 6/32 = 1/2)."""
    np.testing.assert_allclose(min_jerk(Q0, Q1, T, T / 2).q, 0.5 * (Q0 + Q1))


def test_derivatives_match_finite_differences() -> None:
    """qd and qdd equal central differences of q and qd."""
    t = np.linspace(0.05, T - 0.05, 23)
    h = 1e-6
    s = min_jerk(Q0, Q1, T, t)
    fd_qd = (min_jerk(Q0, Q1, T, t + h).q - min_jerk(Q0, Q1, T, t - h).q) / (2 * h)
    fd_qdd = (min_jerk(Q0, Q1, T, t + h).qd - min_jerk(Q0, Q1, T, t - h).qd) / (2 * h)
    np.testing.assert_allclose(s.qd, fd_qd, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(s.qdd, fd_qdd, rtol=1e-6, atol=1e-6)


def test_vectorised_over_time_gives_time_by_joint_arrays() -> None:
    """A (m,) time array and (n,) joints give (m, n) outputs."""
    s = min_jerk(Q0, Q1, T, np.linspace(0, T, 5))
    assert s.q.shape == s.qd.shape == s.qdd.shape == (5, 3)


def test_holds_the_end_poses_outside_the_interval() -> None:
    """Before 0 it holds q_start, after T it holds q_end, with zero derivatives."""
    before, after = min_jerk(Q0, Q1, T, -1.0), min_jerk(Q0, Q1, T, T + 2.0)
    np.testing.assert_allclose(before.q, Q0)
    np.testing.assert_allclose(after.q, Q1)
    np.testing.assert_allclose(after.qd, 0.0, atol=1e-12)


def test_speed_limited_duration_reaches_the_limit_exactly() -> None:
    """min_jerk_duration makes the peak speed (at T/2) equal to the limit."""
    v_max = np.deg2rad(30.0)
    dur = min_jerk_duration(Q0, Q1, v_max)
    peak = np.max(np.abs(min_jerk(Q0, Q1, dur, dur / 2).qd))
    assert peak == pytest.approx(v_max)
    assert MIN_JERK_PEAK_SPEED_FACTOR == pytest.approx(30.0 / 16.0)


def test_trajectory_class_samples_from_its_start_time() -> None:
    """MinJerkTrajectory(t0) at t0 + t equals min_jerk at t, and done() after the end."""
    traj = MinJerkTrajectory(Q0, Q1, T, t0=10.0)
    np.testing.assert_allclose(traj(10.0 + 0.3).q, min_jerk(Q0, Q1, T, 0.3).q)
    assert not traj.done(10.0 + T - 1e-6) and traj.done(10.0 + T)


def test_rejects_non_positive_duration() -> None:
    """T <= 0 raises ConfigError."""
    with pytest.raises(ConfigError):
        min_jerk(Q0, Q1, 0.0, 0.1)
    with pytest.raises(ConfigError):
        MinJerkTrajectory(Q0, Q1, -1.0)
