"""Run a subset of the objects-unseen development splits with the experiment's own seeds (issue 19
tuning).

    MUJOCO_GL=egl PYTHONPATH=src python tools/hold_dev.py [--assistance holds] [--repeats 1]
        [--splits dev,test,holdout,holdout2] [--placement table] [--objects blob305,blob998]
        [--workers 2] [--jsonl OUT]

Prints one line per trial (held, failure reason, attempts, grasp, the last check) and the held
counts by placement. Round 6 tunes on the four splits seen by then (``--splits``, default dev);
``holdout3`` and ``holdout4`` are refused: they are for results only.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import time
from collections import Counter

from cograsp.experiments.objects_unseen import OBJECTS_UNSEEN
from cograsp.experiments.registry import PlanOverrides
from cograsp.experiments.runner import trial_specs


def _set_consts(consts: list[str], hold: str = "") -> None:
    """Set constants ``MODULE.NAME=VALUE`` (module of cograsp.scenarios, default ir_table) and
    the assistance's HoldConfig fields (``hold``: ``;``-separated FIELD=VALUE) in this
    process (the workers call it too)."""
    import ast
    import importlib
    from dataclasses import replace

    import cograsp.scenarios.ir_hold as ir_hold
    from cograsp.grasping.hold_assist import HoldConfig

    for item in consts:
        k, v = item.split("=", 1)
        mod, _, name = k.rpartition(".")
        module = importlib.import_module(f"cograsp.scenarios.{mod or 'ir_table'}")
        setattr(module, name, ast.literal_eval(v))
    kw = {}
    for item in filter(None, hold.split(";")):
        k, v = item.split("=", 1)
        kw[k.strip()] = ast.literal_eval(v.strip())
    if kw:
        cfg = replace(HoldConfig(), **kw)
        ir_hold.HoldConfig = lambda *a, _c=cfg, **k: _c  # type: ignore[misc,assignment]


def _run(spec):  # type: ignore[no-untyped-def]
    t = time.perf_counter()
    return OBJECTS_UNSEEN.run_trial(spec.params, spec.seed), time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--assistance", default="holds")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--placement", default=None)
    ap.add_argument("--objects", default=None)
    ap.add_argument("--jsonl", default=None)
    ap.add_argument("--splits", default="dev")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--const", action="append", default=[],
                    help="[MODULE.]NAME=VALUE: set a constant of cograsp.scenarios.MODULE "
                         "(default ir_table; a tuning probe)")
    ap.add_argument("--hold", default="", help="FIELD=VALUE;...: HoldConfig fields")
    ap.add_argument("--quiet", action="store_true", help="only the counts")
    a = ap.parse_args()
    _set_consts(a.const, a.hold)
    splits = tuple(a.splits.split(","))
    if {"holdout3", "holdout4", "all"} & set(splits):
        raise SystemExit("hold_dev: holdout3 and holdout4 are evaluation splits, not for tuning")
    dev = PlanOverrides(values=(("split", splits),))
    specs = trial_specs(OBJECTS_UNSEEN, False, 0, None, dev)
    objs = None if a.objects is None else set(a.objects.split(","))
    specs = [s for s in specs if s.params["assistance"] == a.assistance
             and s.params["repeat"] < a.repeats
             and (a.placement is None or s.params["placement"] == a.placement)
             and (objs is None or s.params["object"] in objs)]
    held: dict[str, list[int]] = {}
    why: Counter[str] = Counter()
    out = open(a.jsonl, "w") if a.jsonl else None
    pool = multiprocessing.get_context("spawn").Pool(a.workers, _set_consts, (a.const, a.hold)) \
        if a.workers > 1 else None
    runs = pool.imap(_run, specs) if pool else map(_run, specs)
    for s, (r, dt) in zip(specs, runs, strict=True):
        p = s.params
        h = r.get("hold") or {}
        chk = h.get("check") or {}
        row = held.setdefault(p["placement"], [0, 0])
        row[0] += int(r["success"])
        row[1] += 1
        if not r["success"]:
            why[f"{p['placement'][:4]}:{r['failure_reason']}"] += 1
        if not a.quiet:
            print(f"{p['object']:10s} {p['placement']:8s} r{p['repeat']} "
                  f"{'HELD' if r['success'] else 'fail'} {r['failure_reason']!s:13s} "
                  f"det={r['detected']} close={r['closed_at_s']} att={h.get('attempts')} "
                  f"g={h.get('grasp')} ext={h.get('extent')} "
                  f"b={chk.get('contact_bodies')} f={chk.get('force_n')} "
                  f"tr={chk.get('finger_travel')} msg={(r.get('message') or '')[:90]} "
                  f"[{dt:.1f}s]", flush=True)
        if out:
            out.write(json.dumps({"params": p, "seed": s.seed, **r}) + "\n")
    print({k: f"{v[0]}/{v[1]}" for k, v in held.items()},
          f"all {sum(v[0] for v in held.values())}/{sum(v[1] for v in held.values())}",
          a.hold or "", " ".join(a.const), dict(sorted(why.items())))


if __name__ == "__main__":
    main()
