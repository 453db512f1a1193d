"""The ``recognition`` experiment: known objects identified and posed on the table Kinect."""

from __future__ import annotations

import pytest

from cograsp.experiments.recognition import (
    KNOWN_OBJECTS,
    MATCH_RADIUS_M,
    RECOGNITION,
    TARGETS,
    _in_range,
)
from cograsp.experiments.runner import trial_specs


@pytest.fixture(scope="module")
def quick_trials() -> list[dict]:
    """The quick plan's trials, run as `cograsp reproduce recognition --quick` runs them."""
    specs = trial_specs(RECOGNITION, quick=True, seed=0)
    return [{"params": s.params, "seed": s.seed, **RECOGNITION.run_trial(s.params, s.seed)}
            for s in specs]


def test_quick_run_identifies_every_known_object_within_1_cm(quick_trials: list[dict]) -> None:
    """Every known object of the quick plan gets its ID, within 1 cm (3D) of its true origin."""
    measured = RECOGNITION.summarise(quick_trials)
    per = measured["per_object"]
    assert set(KNOWN_OBJECTS) <= set(per)  # each known object leads a quick trial
    for name in KNOWN_OBJECTS:
        assert per[name]["correct"] == per[name]["attempts"], (name, per[name])
        assert per[name]["pos_err_max_m"] <= TARGETS["pos_err_max_m"], (name, per[name])
    assert measured["unknown_dropped"] == 1.0


def test_quick_run_measures_a_defined_yaw_within_5_deg(quick_trials: list[dict]) -> None:
    """The yaw series' boxes (yaw defined and observable) come out within 5 deg."""
    measured = RECOGNITION.summarise(quick_trials)
    assert measured["yaw_err_max_deg"] is not None
    assert measured["yaw_err_max_deg"] <= TARGETS["yaw_err_max_deg"]


def test_detections_lie_within_the_match_radius(quick_trials: list[dict]) -> None:
    """A detection is never credited farther than MATCH_RADIUS_M from the true footprint."""
    rows = [r for t in quick_trials for r in t["objects"] if r["found"] is not None]
    assert rows
    assert all(r["footprint_err_m"] <= MATCH_RADIUS_M for r in rows)


def test_tall_objects_near_the_kinect_are_out_of_range() -> None:
    """The bottle's top is inside the Kinect's 0.8 m minimum range at x = 0.49 m, not 0.40 m."""
    assert _in_range("plastic_bottle", 0.40, -0.1)
    assert not _in_range("plastic_bottle", 0.49, -0.1)
    assert _in_range("tape", 0.49, -0.1)  # a 4.8 cm roll stays in view there
