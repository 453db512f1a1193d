"""Tests of cograsp.operator.filters (thesis eq. 2.12-2.13; One Euro, Casiez et al. 2012)."""

from __future__ import annotations

import numpy as np
import pytest

from cograsp.errors import ConfigError, UnknownName
from cograsp.operator.filters import (
    MEAN_WINDOW,
    TRACKER_RATE_HZ,
    JointFilter,
    MeanFilter,
    OneEuroFilter,
    make_filter,
)

DT_S = 1.0 / TRACKER_RATE_HZ
N = 8  # both arms, J0..J3
SPEED_RAD_S = 0.5  # 29 deg/s: about the robot's slew limit (thesis Table 3.1, 30 deg/s)
NOISE_RAD = np.deg2rad(1.0)  # joint-angle noise from ~1 cm Kinect jitter on a 0.3 m segment


def run(f: JointFilter, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.array([f(xi, ti) for xi, ti in zip(x, t, strict=True)])


def stream() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """10 s rest, 2 s ramp at SPEED_RAD_S, 10 s rest, at 30 Hz; clean and noisy, 8 joints."""
    t = np.arange(0.0, 22.0, DT_S)
    clean = np.clip(t - 10.0, 0.0, 2.0) * SPEED_RAD_S
    clean = np.tile(clean[:, None], (1, N))
    noisy = clean + np.random.default_rng(7).normal(0.0, NOISE_RAD, clean.shape)
    moving = (t > 10.5) & (t < 11.9)  # steady ramp, past the start transient
    rest = ((t > 1.0) & (t < 10.0)) | (t > 13.0)  # still, past the transients
    return t, clean, noisy, moving, rest


def test_mean_filter_delay_on_ramp_is_two_samples() -> None:
    """At 30 Hz the 5-sample mean lags a ramp by exactly 2 samples (0.067 s group delay)."""
    t = np.arange(40) * DT_S
    x = np.tile((SPEED_RAD_S * t)[:, None], (1, N))
    y = run(MeanFilter(N), x, t)
    lag_s = (x[MEAN_WINDOW:] - y[MEAN_WINDOW:]) / SPEED_RAD_S
    np.testing.assert_allclose(lag_s, 2 * DT_S, atol=1e-12)
    assert MeanFilter(N).delay_s == pytest.approx(2 / 30)


def test_mean_filter_window_span_is_the_thesis_0133_s() -> None:
    """The 5-sample window spans 4 intervals, 0.133 s: the figure thesis section 3.2 quotes."""
    assert MeanFilter(N).window_span_s == pytest.approx(0.1333, abs=1e-4)


def test_mean_filter_averages_what_it_has_at_the_start() -> None:
    """Before the window is full the output is the mean of the samples so far."""
    f = MeanFilter(2)
    f(np.array([1.0, 2.0]), 0.0)
    np.testing.assert_allclose(f(np.array([3.0, 6.0]), DT_S), [2.0, 4.0])


def test_one_euro_has_less_delay_than_mean_at_no_more_jitter() -> None:
    """On one noisy stream One Euro lags less in motion and jitters no more at rest than mean5."""
    t, clean, noisy, moving, rest = stream()
    result = {}
    for name, make in (("mean5", lambda: MeanFilter(N)), ("one_euro", lambda: OneEuroFilter(N))):
        lag_s = float(np.mean(clean[moving] - run(make(), clean, t)[moving])) / SPEED_RAD_S
        jitter = float(np.std(run(make(), noisy, t)[rest] - run(make(), clean, t)[rest]))
        result[name] = (lag_s, jitter)
    assert result["one_euro"][0] < 0.040 < result["mean5"][0]
    assert result["one_euro"][1] <= result["mean5"][1]


def test_one_euro_first_sample_passes_and_constant_is_fixed() -> None:
    """The first sample passes through and a constant input stays constant."""
    f = OneEuroFilter(3)
    x = np.array([0.1, -0.2, 0.3])
    np.testing.assert_array_equal(f(x, 0.0), x)
    np.testing.assert_allclose(f(x, DT_S), x, atol=1e-15)


def test_one_euro_is_vectorised_over_joints() -> None:
    """Filtering 8 joints at once equals filtering each joint on its own."""
    t, _, noisy, _, _ = stream()
    together = run(OneEuroFilter(N), noisy[:200], t[:200])
    for j in range(N):
        alone = run(OneEuroFilter(1), noisy[:200, j : j + 1], t[:200])
        np.testing.assert_allclose(together[:, j], alone[:, 0], atol=1e-14)


def test_one_euro_survives_repeated_timestamp() -> None:
    """A timestamp that does not advance uses the nominal period, not a division by zero."""
    f = OneEuroFilter(1)
    f(np.array([0.0]), 1.0)
    assert np.isfinite(f(np.array([1.0]), 1.0)).all()


def test_reset_forgets_the_past() -> None:
    """After reset the next sample passes through, for both filters."""
    for f in (MeanFilter(1), OneEuroFilter(1)):
        f(np.array([5.0]), 0.0)
        f.reset()
        np.testing.assert_allclose(f(np.array([1.0]), 1.0), [1.0])


def test_filters_satisfy_the_protocol() -> None:
    """Both filters are JointFilters."""
    assert isinstance(MeanFilter(1), JointFilter) and isinstance(OneEuroFilter(1), JointFilter)


def test_make_filter_unknown_name_lists_choices() -> None:
    """An unknown filter name raises UnknownName listing mean5 and one_euro."""
    with pytest.raises(UnknownName, match="mean5, one_euro"):
        make_filter("kalman", 8)


def test_constructors_validate_parameters() -> None:
    """Bad window, cutoff or beta raise ConfigError."""
    with pytest.raises(ConfigError):
        MeanFilter(8, window=0)
    with pytest.raises(ConfigError):
        OneEuroFilter(8, min_cutoff_hz=0.0)
    with pytest.raises(ConfigError):
        OneEuroFilter(8, beta=-1.0)
