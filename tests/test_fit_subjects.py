"""The calibration fit of the simulated operators (experiment ``fit-subjects``)."""

from __future__ import annotations

import numpy as np

from cograsp.experiments.fit_subjects import (
    SIGMA_GRID_M,
    TARGETS,
    _plan,
    _summarise,
    fit_logistic,
    sigma_for_rate,
)


def test_logistic_fit_recovers_a_known_curve() -> None:
    """Outcomes drawn from p = 1/(1+exp(-(2 - 100 x))) give back a and b within sampling error."""
    rng = np.random.default_rng(0)
    x = rng.uniform(0.0, 0.05, 4000)
    y = (rng.random(4000) < 1.0 / (1.0 + np.exp(-(2.0 - 100.0 * x)))).astype(float)
    a, b = fit_logistic(x, y)
    assert abs(a - 2.0) < 0.25 and abs(b + 100.0) < 12.0


def test_sigma_for_rate_inverts_the_curve_and_clips_to_the_grid() -> None:
    """The fitted sigma meets the target rate; rates out of reach clip to the grid's ends."""
    a, b = 2.0, -100.0
    s = sigma_for_rate(a, b, 0.5, 0.0, 0.045)
    assert abs(s - 0.02) < 1e-9
    assert sigma_for_rate(a, b, 0.99, 0.0, 0.045) == 0.0
    assert sigma_for_rate(a, b, 0.01, 0.0, 0.045) == 0.045
    assert sigma_for_rate(0.0, 5.0, 0.9, 0.0, 0.045) == 0.045  # never reaches 0.9


def test_plan_uses_full_teleoperation_targets_only() -> None:
    """Every planned trial is a full-teleoperation task with a thesis target; all grid points."""
    plan = _plan(False)
    assert {(p["subject"], p["task"]) for p in plan} == {
        (s, t) for s, tasks in TARGETS.items() for t in tasks}
    assert {p["sigma_m"] for p in plan} == set(SIGMA_GRID_M)
    assert all(t in ("can_side", "can", "tape") for _, tasks in TARGETS.items() for t in tasks)


def test_summary_fits_a_falling_success_curve() -> None:
    """Synthetic trials whose success falls with sigma give a sigma between the grid's ends."""
    trials = []
    for s in SIGMA_GRID_M:
        for k in range(10):
            ok = k < round(10 * (1.0 - s / 0.05))
            trials.append({"params": {"subject": "subject2", "task": "can_side", "sigma_m": s,
                                      "k": k}, "success": ok})
    m = _summarise(trials)
    fit = m["depth_bias_sigma_m"]["subject2"]
    assert 0.025 < fit < 0.045  # the thesis' 3/10 lies near 3.5 cm on this synthetic curve
    assert m["success_by_sigma_mm"]["subject2"]["can_side"]["0"] == "10/10"
