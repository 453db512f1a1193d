"""Tests of the ``lag`` experiment (thesis Fig. 3.3): delays and jitter at 30 Hz."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from cograsp.experiments.lag import FILTER_NAMES, LAG, RaiseLower, estimate_lag

KEYS = ("filter_delay_s", "robot_delay_s", "jitter_deg")


@pytest.fixture(scope="module")
def trial() -> dict[str, Any]:
    """One short trial (both filters on one noisy stream, MuJoCo robot at 2 ms)."""
    return LAG.run_trial({"repeat": 0, "short": True}, 3)


def test_estimate_lag_recovers_a_known_shift() -> None:
    """A smooth motion delayed by 50 ms is found to lag by 50 ms (to 1 ms)."""
    motion = RaiseLower.at_speed(np.zeros(4), np.deg2rad([60.0, 20.0, 20.0, 60.0]), 0.45,
                                 hold_first_s=1.0, hold_top_s=1.0, hold_last_s=1.0)
    t = np.arange(0.0, motion.duration_s, 1.0 / 30.0)
    x = motion.q(t)[:, 0]
    y = motion.q(t - 0.05)[:, 0]
    assert estimate_lag(t, x, y, motion.moving(t)) == pytest.approx(0.05, abs=1e-3)


def test_trial_measures_every_filter(trial: dict[str, Any]) -> None:
    """The trial holds a finite delay and jitter per filter, and a trace for the figure."""
    for key in KEYS:
        assert set(trial[key]) == set(FILTER_NAMES)
        assert all(np.isfinite(v) for v in trial[key].values())
    assert len(trial["trace"]["t_s"]) == len(trial["trace"]["mean5"]["robot_deg"])


def test_noise_free_stream_retargets_to_the_motion(trial: dict[str, Any]) -> None:
    """The clean tracker frames retarget exactly to the motion (the delays' reference)."""
    assert trial["retarget_check_max_err_deg"] < 1e-6


def test_mean5_delay_is_plausible(trial: dict[str, Any]) -> None:
    """The 5-sample mean lags the motion by about 2 frames (within 0.04-0.2 s)."""
    assert 0.04 < trial["filter_delay_s"]["mean5"] < 0.2


def test_robot_follows_the_command(trial: dict[str, Any]) -> None:
    """The simulated robot follows each filter's command with a delay in (0, 0.5) s."""
    for name in FILTER_NAMES:
        assert 0.0 < trial["robot_delay_s"][name] < 0.5


def test_summary_has_the_thesis_shape(trial: dict[str, Any]) -> None:
    """measured has the thesis' three keys, each keyed by the same filters."""
    measured = LAG.summarise([{"params": {"repeat": 0}, **trial}])
    for key in KEYS:
        assert set(measured[key]) == set(LAG.thesis[key]) == set(FILTER_NAMES)
