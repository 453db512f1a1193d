"""The registry of reproducible experiments (thesis chapter 3).

An :class:`Experiment` says which trials to run (:meth:`Experiment.plan`), how to run one trial
in a worker process (a module-level function, so that it pickles), how to reduce the trials to
a ``measured`` object of the same shape as the thesis' ``thesis`` object, and how to draw its
figure. :mod:`cograsp.experiments.runner` runs them; each experiment module registers itself
with :func:`register`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cograsp.errors import ConfigError, UnknownName

__all__ = ["EXPERIMENTS", "Experiment", "TrialSpec", "get_experiment", "register"]

JSON = dict[str, Any]


@dataclass(frozen=True)
class TrialSpec:
    """One trial: its index in the plan, its parameters, and its own seed."""

    index: int
    params: JSON
    seed: int


@dataclass(frozen=True)
class Experiment:
    """A thesis result that cograsp reproduces.

    plan(quick) -> list of trial parameter dicts (seeds are added by the runner);
    run_trial(params, seed) -> JSON-able dict (runs in a worker process);
    summarise(trials) -> the ``measured`` object, same shape as ``thesis``;
    figure(result, path) -> writes a PNG;
    paired_by: plan keys whose values make a pair: trials that agree on all of them share a
    seed (common random numbers: the conditions that differ in the other keys then meet the
    same placements, people and noise, so their differences come from the condition). Empty:
    every trial its own seed.
    """

    id: str
    title: str
    thesis_section: str
    thesis: JSON
    plan: Callable[[bool], Sequence[JSON]]
    run_trial: Callable[[JSON, int], JSON]
    summarise: Callable[[list[JSON]], JSON]
    figure: Callable[[JSON, Path], None]
    paired_by: tuple[str, ...] = ()


EXPERIMENTS: dict[str, Experiment] = {}


def register(exp: Experiment) -> Experiment:
    """Add an experiment to the registry (ids are unique)."""
    if exp.id in EXPERIMENTS:
        raise ConfigError(f"experiment id {exp.id!r} is registered twice")
    EXPERIMENTS[exp.id] = exp
    return exp


_loaded = False


def _load_all() -> None:
    """Import every experiment module of the package once (importing registers them)."""
    global _loaded
    if _loaded:
        return
    import importlib
    import pkgutil

    import cograsp.experiments as pkg

    for mod in pkgutil.iter_modules(pkg.__path__):
        if mod.name not in ("registry", "runner"):
            importlib.import_module(f"cograsp.experiments.{mod.name}")
    _loaded = True


def get_experiment(exp_id: str) -> Experiment:
    """The registered experiment ``exp_id``; UnknownName lists the valid ids."""
    _load_all()
    if exp_id not in EXPERIMENTS:
        raise UnknownName("experiment", exp_id, list(EXPERIMENTS))
    return EXPERIMENTS[exp_id]


def all_experiments() -> list[Experiment]:
    """Every registered experiment, in registration order."""
    _load_all()
    return list(EXPERIMENTS.values())
