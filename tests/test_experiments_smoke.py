"""Every registered experiment runs one trial of its quick plan, summarises and draws."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cograsp.experiments.registry import all_experiments
from cograsp.experiments.runner import _jsonable, trial_specs

EXPERIMENT_IDS = [e.id for e in all_experiments()]


@pytest.mark.parametrize("exp_id", EXPERIMENT_IDS)
def test_experiment_runs_one_quick_trial(exp_id: str, tmp_path: Path) -> None:
    """One quick trial gives JSON-able results; measured has thesis' keys; a PNG is drawn."""
    exp = next(e for e in all_experiments() if e.id == exp_id)
    specs = trial_specs(exp, quick=True, seed=0)
    assert specs, f"{exp_id} plans no quick trials"
    spec = specs[0]
    out = exp.run_trial(spec.params, spec.seed)
    trial = {"params": spec.params, "seed": spec.seed, **out}
    measured = exp.summarise([trial])
    doc = _jsonable(
        {"id": exp.id, "thesis": exp.thesis, "measured": measured, "trials": [trial], "seed": 0}
    )
    json.dumps(doc)  # serialisable
    shared = set(exp.thesis) & set(measured)
    assert shared, f"{exp_id}: measured shares no key with thesis"
    exp.figure(doc, tmp_path / f"{exp_id}.png")
    assert (tmp_path / f"{exp_id}.png").stat().st_size > 5_000
