"""The ``cograsp`` command: demo, reproduce, report, bench."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from cograsp import __version__
from cograsp.errors import CograspError

if TYPE_CHECKING:
    from cograsp.experiments.registry import PlanOverrides

__all__ = ["main"]


def _in_range(kind: type, lo: float | None = None, hi: float | None = None,
              lo_open: bool = False, allow_inf: bool = False, unit: str = ""
              ) -> Callable[[str], float]:
    """An argparse ``type``: parse as ``kind`` and check the range; argparse then says
    "argument --NAME: got VALUE; allowed: RANGE" and exits with status 2."""
    from cograsp.errors import ConfigError
    from cograsp.validation import check_int_range, check_range

    def parse(text: str) -> float | int:
        try:
            value = int(text) if kind is int else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"got {text!r}, not {'an integer' if kind is int else 'a number'}") from None
        try:
            if kind is int:
                return check_int_range("", "", value, None if lo is None else int(lo),
                                       None if hi is None else int(hi))
            return check_range("", "", value, lo, hi, lo_open=lo_open, unit=unit,
                               allow_inf=allow_inf)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(f"got {text}; allowed:"
                                             f"{str(exc).split('allowed:', 1)[1]}") from None

    parse.__name__ = kind.__name__  # argparse names the type in its own messages
    return parse


_SECONDS = _in_range(float, 0.0, lo_open=True, unit="s")
_RATIO = _in_range(float, 0.0, allow_inf=True)  # r = lambda_tel / lambda_IR, eq. 2.35
_SEED = _in_range(int, 0)  # numpy's default_rng takes seeds >= 0
_COUNT = _in_range(int, 1)
_LINK_PORT = _in_range(int, 1, 65535)
_CONSOLE_PORT = _in_range(int, 0, 65535)  # 0: any free port


def _cmd_demo(args: argparse.Namespace) -> int:
    from cograsp.scenarios import SCENARIOS, run_demo

    SCENARIOS.get(args.scenario)  # fail early, listing the valid scenarios
    out = Path(args.out)
    name = _object_name(args)
    extra = {} if args.placement == "table" else {"placement": args.placement}
    if extra and args.scenario != "ir":
        raise CograspError(f"--placement {args.placement} needs --scenario ir (the hand-over "
                           "of thesis 3.4.4); the other scenarios put the object on the table")
    summary = run_demo(args.scenario, name, out, seed=args.seed, **extra)
    status = "SUCCESS" if summary["success"] else f"FAILED ({summary['failure_reason']})"
    print(f"cograsp demo: scenario={summary['scenario']} object={summary['object']}")
    for line in summary.get("story", []):
        print(f"  {line}")
    print(f"  result: {status} after {summary['duration_s']:.2f} s of simulated time")
    written = [str(out / "summary.json"), *summary["images"]]
    if "recording" in summary:
        written.append(summary["recording"])
    print(f"  wrote {', '.join(written)}")
    return 0 if summary["success"] else 1


def _object_name(args: argparse.Namespace) -> str:
    """The catalog name of ``--object``: a catalog name, or a mesh/model file imported with
    ``--object-scale``/``--object-mass`` (cograsp.grasping.meshes)."""
    from cograsp.grasping.meshes import MESH_SUFFIXES, MODEL_SUFFIXES, import_object

    obj = str(args.object)
    is_file = Path(obj).suffix.lower() in MESH_SUFFIXES + MODEL_SUFFIXES or Path(obj).is_file()
    if not is_file:
        if args.object_scale != 1.0 or args.object_mass is not None:
            raise CograspError("--object-scale and --object-mass apply to an object file "
                               f"(.obj .stl .glb .xml .urdf), not to the catalog's {obj!r}")
        return obj
    spec = import_object(obj, scale=args.object_scale, mass=args.object_mass)
    print(f"cograsp: imported {obj} as {spec.name!r} ({spec.mass * 1000:.0f} g, "
          f"{spec.height * 100:.1f} cm tall, {len(spec.parts[-1].mesh.hulls)} convex pieces)"
          if spec.parts[-1].mesh is not None else f"cograsp: imported {obj} as {spec.name!r}")
    return spec.name


def _add_object_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--object-scale", type=float, default=1.0,
                   help="scale of an --object file (default 1: its units are metres)")
    p.add_argument("--object-mass", type=float, default=None,
                   help="mass [kg] of an --object file (default: the file's, else 500 kg/m^3)")


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from cograsp.experiments.registry import EXPERIMENTS
    from cograsp.experiments.runner import reusable_trials, run_experiment, trial_specs

    console = Console()
    if args.list:
        table = Table(title="cograsp experiments")
        table.add_column("id")
        table.add_column("thesis")
        table.add_column("what")
        for exp in EXPERIMENTS.load_all().values():
            table.add_row(exp.id, exp.thesis_section, exp.title)
        console.print(table)
        return 0
    ids = list(EXPERIMENTS.names()) if args.all else args.ids
    if not ids:
        console.print("name experiments to run (see --list), or --all")
        return 2
    overrides = _overrides(args)
    for exp_id in ids:  # fail early on a typo or a bad sweep, listing the valid choices
        trial_specs(EXPERIMENTS.get(exp_id), args.quick, args.seed, args.repeats, overrides)
    out = Path(args.out)
    for exp_id in ids:
        done_before = len(reusable_trials(exp_id, out, args.quick, args.seed, args.repeats,
                                          overrides)) if not args.fresh else 0
        doc = run_experiment(exp_id, out, quick=args.quick, workers=args.workers, seed=args.seed,
                             repeats=args.repeats, overrides=overrides, fresh=args.fresh,
                             cluster=args.cluster)
        resumed = f" ({done_before} from an earlier run)" if done_before else ""
        console.print(
            f"[bold]{exp_id}[/bold]: {len(doc['trials'])} trials{resumed} in "
            f"{doc['wall_s']:.1f} s"
        )
        console.print(
            f"  thesis:   {json.dumps(doc['thesis'].get('success', doc['thesis']))[:300]}"
        )
        console.print(
            f"  measured: {json.dumps(doc['measured'].get('success', doc['measured']))[:300]}"
        )
        console.print(f"  wrote {out / (exp_id + '.json')}, {out / (exp_id + '.png')} and "
                      f"{out / (exp_id + '.trials.jsonl')}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from cograsp.experiments.compare import compare_runs, comparisons_json, format_comparisons

    rows = compare_runs(Path(args.a), Path(args.b), args.ids or None)
    if args.json:
        print(json.dumps(comparisons_json(rows), indent=1))
    else:
        print(format_comparisons(rows, args.label_a or "A", args.label_b or "B"))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from cograsp.experiments.report import write_report

    files = write_report(Path(args.dir))
    print(f"cograsp report: wrote {files.html} and {files.md}")
    if args.readme or args.archive:
        from cograsp.experiments.report import archive_results, load_results, update_readme

        docs = load_results(Path(args.dir))
        if args.readme:
            update_readme(Path(args.readme), docs)
            print(f"cograsp report: the results table of {args.readme} is this report's")
        if args.archive:
            paths = archive_results(docs, Path(args.archive))
            print(f"cograsp report: archived {len(paths)} experiments in {args.archive}")
    return 0


def _overrides(args: argparse.Namespace) -> PlanOverrides:
    """``--set KEY=V1,V2 ...``, ``--trials``, ``--subjects`` as PlanOverrides."""
    from cograsp.errors import ConfigError
    from cograsp.experiments.registry import PlanOverrides

    values = []
    for item in args.set or []:
        key, eq, vals = item.partition("=")
        if not eq or not key.strip():
            raise ConfigError(f"--set takes KEY=V1,V2,...; got {item!r}")
        values.append((key.strip(), tuple(v.strip() for v in vals.split(",") if v.strip())))
    for key, given in (("object", args.object), ("object-scale", args.object_scale),
                       ("object-mass", args.object_mass)):
        if given is not None:
            values.append((key, tuple(str(v) for v in given) if isinstance(given, list)
                           else (repr(given),)))
    return PlanOverrides(tuple(values), trials=args.trials, subjects=args.subjects)


def _session_config(args: argparse.Namespace, source: str, realtime: bool) -> object:
    from cograsp.live import SessionConfig

    return SessionConfig(
        source=source, mode=args.mode, ratio=args.ratio, object_name=args.object,
        duration_s=args.duration, realtime=realtime, seed=args.seed,
        record=Path(args.record) if getattr(args, "record", None) else None,
        hand_cameras=getattr(args, "hand_cameras", False),
        arbiter=getattr(args, "arbiter", "ir_assist"),
    )


def _print_session(summary: object, out: Path) -> int:
    s = summary.to_json()  # type: ignore[attr-defined]
    lat = s["latency_ms"]
    if s["sim_time_s"] > 0:
        print(f"cograsp {s['mode']} from {s['source']}: {s['sim_time_s']:.1f} s simulated, "
              f"real-time factor {s['realtime_factor']:.2f}")
    else:
        print(f"cograsp operator station ({s['mode']}, {s['source']}): {s['wall_time_s']:.1f} s, "
              f"{s['camera_frames']} camera frames received")
    print(f"  frames: {s['frames_in']} in, {s['frames_used']} used, {s['frames_dropped']} dropped; "
          f"tracked {100 * s['tracked_fraction']:.0f} %"
          + (f"; pose {s['pose_fps']:.1f} fps" if s["pose_fps"] else ""))
    if lat.get("n"):
        print(f"  latency capture -> command applied: p50 {lat['p50']:.1f} ms, "
              f"p95 {lat['p95']:.1f} ms")
    for t, src, dst, why in s["mode_log"]:
        print(f"  {t:6.2f} s  {src} -> {dst}  ({why})")
    for t, what in s["holds"]:
        print(f"  {t:6.2f} s  {what}")
    if s["attempted"]:
        print("  grasp: " + ("SUCCESS" if s["success"] else f"FAILED ({s['failure_reason']})"))
    if s["error"]:
        print(f"  error: {s['error']}")
    print(f"  wrote {out / 'summary.json'} and {out / 'frames'}/")
    return 0 if s["error"] is None else 1


def _inputs(args: argparse.Namespace) -> object:
    """The operator's gesture inbox, fed by the keyboard with --keys."""
    from cograsp.live.operator_side import GestureInbox, KeyboardThread

    inbox = GestureInbox()
    if getattr(args, "keys", False):
        print("cograsp: keys s start, x stop, c closed, o open, m mode switch", flush=True)
        KeyboardThread(inbox).start()
    return inbox


def _cmd_live(args: argparse.Namespace) -> int:
    from cograsp.live import run_session

    cfg = _session_config(args, args.source, realtime=True)
    out = Path(args.out)
    inbox = _inputs(args)
    if args.console:
        from cograsp.console.session import run_live_console

        cfg = dataclasses.replace(cfg, hand_cameras=True)  # type: ignore[type-var]
        summary = run_live_console(cfg, out, port=args.console_port,  # type: ignore[arg-type]
                                   inputs=inbox)  # type: ignore[arg-type]
        return _print_session(summary, out)
    return _print_session(run_session(cfg, out, gestures=inbox), out)  # type: ignore[arg-type]


def _cmd_replay(args: argparse.Namespace) -> int:
    from cograsp.live import run_session

    cfg = _session_config(args, f"replay:{args.file}", realtime=args.realtime)
    out = Path(args.out)
    return _print_session(run_session(cfg, out), out)  # type: ignore[arg-type]


def _endpoint(args: argparse.Namespace) -> object:
    from cograsp.live.stations import LinkEndpoint

    return LinkEndpoint(port=args.port, host=args.host, allow_remote=args.allow_remote)


def _cmd_keygen(args: argparse.Namespace) -> int:
    from cograsp.link import make_key_file

    make_key_file(Path(args.file), overwrite=args.force)
    print(f"cograsp: wrote a new link key to {args.file} (mode 0600); copy it to both stations")
    return 0


def _cmd_robot_station(args: argparse.Namespace) -> int:
    from cograsp.link import load_key
    from cograsp.live.stations import run_robot_station

    cfg = _session_config(args, "simulated", realtime=True)
    out = Path(args.out)
    print(f"cograsp robot station: {args.mode} mode, {args.object}, listening on "
          f"tcp/{args.host}:{args.port}", flush=True)
    key = load_key(Path(args.key))
    summary = run_robot_station(cfg, key, _endpoint(args), out)  # type: ignore[arg-type]
    return _print_session(summary, out)


def _cmd_operator_station(args: argparse.Namespace) -> int:
    from cograsp.link import load_key
    from cograsp.live.stations import run_operator_station

    cfg = _session_config(args, args.source, realtime=True)
    out = Path(args.out)
    key = load_key(Path(args.key))
    inbox = _inputs(args)
    if args.console:
        from cograsp.console.session import run_operator_console

        summary = run_operator_console(cfg, key, _endpoint(args), out,  # type: ignore[arg-type]
                                       port=args.console_port, inputs=inbox)  # type: ignore[arg-type]
    else:
        summary = run_operator_station(cfg, key, _endpoint(args), out,  # type: ignore[arg-type]
                                       gestures=inbox)  # type: ignore[arg-type]
    return _print_session(summary, out)


def _add_link_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--key", required=True, help="the shared link key file (cograsp keygen FILE)")
    p.add_argument("--port", type=_LINK_PORT, default=7447,
                   help="link TCP port, 1-65535 (default: 7447)")
    p.add_argument("--host", default="127.0.0.1", help="link address (default: loopback)")
    p.add_argument("--allow-remote", action="store_true",
                   help="allow a --host other than loopback (two machines)")


def _add_session_args(p: argparse.ArgumentParser, duration: float, out: str = "out/live") -> None:
    p.add_argument("--mode", default="teleop", help="teleop | gesture | ir (default: teleop)")
    p.add_argument("--ratio", type=_RATIO, default=1.0,
                   help="ir mode: the blend ratio r, 0 .. inf (default: 1, thesis' best)")
    p.add_argument("--object", default="can", help="catalog object on the table (default: can)")
    p.add_argument("--arbiter", default="ir_assist", choices=("ir_assist", "adaptive"),
                   help="ir mode: the thesis' fixed r (ir_assist) or the confidence-driven blend")
    p.add_argument("--duration", type=_SECONDS, default=duration,
                   help=f"simulated seconds at most, > 0 (default: {duration:g})")
    p.add_argument("--seed", type=_SEED, default=0, help="random seed >= 0 (default: 0)")
    p.add_argument("--hand-cameras", action="store_true", help="also render the hand cameras")
    p.add_argument("--keys", action="store_true",
                   help="glove gestures from the keyboard: s start, x stop, c closed, o open, "
                        "m mode switch")
    p.add_argument("--out", default=out, help=f"output directory (default: {out})")


def _cmd_bench(args: argparse.Namespace) -> int:
    from cograsp.benchmarks import BENCHMARKS, run_benchmarks

    if args.list:
        for name, b in BENCHMARKS.load_all().items():
            print(f"{name}: {b.description}")
        return 0
    only = [s for s in args.only.split(",") if s] if args.only else None
    results = run_benchmarks(only, quick=args.quick, pin=not args.no_pin)
    text = json.dumps(results, indent=2)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text + "\n")
        print(f"wrote {args.out}")
    print(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="cograsp",
        description="Human-robot cooperative grasping (Chen Nutan, 2012) on a simulated Meka.",
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="run one scenario headless and write a summary and images")
    d.add_argument(
        "--scenario", default="gesture", help="gesture | teleop | scripted | ... (default: gesture)"
    )
    d.add_argument("--object", default="can",
                   help="catalog object, or an OBJ/STL/GLB mesh or MJCF/URDF file (default: can)")
    _add_object_options(d)
    d.add_argument("--placement", choices=("table", "handover"), default="table",
                   help="ir scenario: on the table, or held out by a person (thesis 3.4.4)")
    d.add_argument("--out", default="out/demo", help="output directory (default: out/demo)")
    d.add_argument("--seed", type=_SEED, default=0, help="random seed >= 0 (default: 0)")
    d.set_defaults(func=_cmd_demo)

    r = sub.add_parser("reproduce", help="reproduce thesis results beside the thesis' numbers")
    r.add_argument("ids", nargs="*", help="experiment ids (see --list)")
    r.add_argument("--list", action="store_true", help="list the experiments")
    r.add_argument("--all", action="store_true", help="run every experiment")
    r.add_argument("--out", default="out/reproduce", help="output directory")
    r.add_argument("--quick", action="store_true", help="few trials: a smoke run")
    r.add_argument("--workers", type=_COUNT, default=1, help="worker processes, >= 1")
    r.add_argument("--seed", type=_SEED, default=0, help="random seed >= 0 (default: 0)")
    r.add_argument("--repeats", type=_COUNT, default=None, metavar="N",
                   help="at most N repeats per condition (a subset of the full run, same seeds)")
    r.add_argument("--fresh", action="store_true",
                   help="run every trial again (default: reuse the trials DIR/ID.trials.jsonl "
                        "holds from an earlier, maybe killed, run of the same code)")
    r.add_argument("--cluster", metavar="ADDRESS",
                   help="run the trials on this Dask scheduler (tcp://HOST:8786; the cluster "
                        "extra)")
    r.add_argument("--set", action="append", metavar="KEY=V1,V2,...",
                   help="sweep a plan key beyond the thesis (table-3.4: r=0,0.25,0.5,1,inf; "
                        "subject=subject1,subject3; kind=grasp; objects, table-3.5, fig-3.15, "
                        "fig-3.18: assistance=holds; objects-unseen: split=dev,holdout3)")
    r.add_argument("--object", action="append", metavar="NAME|FILE",
                   help="objects instead of the thesis' (objects): a catalog name or an "
                        "OBJ/STL/GLB/PLY mesh or MJCF/URDF file, imported in every worker; "
                        "repeat for more (same as --set object=...)")
    r.add_argument("--object-scale", type=float, metavar="S",
                   help="scale of the --object files (default 1: metres)")
    r.add_argument("--object-mass", type=float, metavar="KG",
                   help="mass [kg] of the --object files (default: the file's)")
    r.add_argument("--trials", type=int, metavar="N",
                   help="trials per condition instead of the thesis' count (table-3.4, "
                        "objects)")
    r.add_argument("--subjects", type=int, metavar="N",
                   help="the first N subjects instead of all (table-3.4)")
    r.set_defaults(func=_cmd_reproduce)

    cmp_ = sub.add_parser("compare", help="two runs of the same experiments, trial by trial "
                          "(paired by parameters and seed; McNemar)")
    cmp_.add_argument("a", help="a cograsp reproduce --out directory")
    cmp_.add_argument("b", help="another, run under other settings")
    cmp_.add_argument("ids", nargs="*", help="experiment ids (default: all both hold)")
    cmp_.add_argument("--label-a", help="name of run A in the table (default: A)")
    cmp_.add_argument("--label-b", help="name of run B in the table (default: B)")
    cmp_.add_argument("--json", action="store_true", help="print JSON instead of a table")
    cmp_.set_defaults(func=_cmd_compare)
    rep = sub.add_parser("report", help="DIR/report.html and report.md: the experiments' JSON "
                         "in DIR beside the thesis, with intervals and claim verdicts")
    rep.add_argument("dir", help="a cograsp reproduce --out directory")
    rep.add_argument("--readme", help="also write the results table into this README")
    rep.add_argument("--archive", help="also copy the experiments' JSON here, without the "
                     "trials the table does not need")
    rep.set_defaults(func=_cmd_report)

    lv = sub.add_parser("live", help="a person (camera, video, recording, simulated) drives the "
                        "simulated robot in real time")
    lv.add_argument("--source", default="simulated",
                    help="camera:INDEX | video:FILE | images:DIR | replay:FILE.mcap | simulated")
    lv.add_argument("--record", help="record the operator session to this MCAP file")
    lv.add_argument("--console", action="store_true",
                    help="serve the operator's console in a browser (127.0.0.1)")
    lv.add_argument("--console-port", type=_CONSOLE_PORT, default=8080,
                    help="console port, 0 (any free) - 65535 (default: 8080)")
    _add_session_args(lv, 60.0)
    lv.set_defaults(func=_cmd_live)

    kg = sub.add_parser("keygen", help="write a new shared key for the link between the stations")
    kg.add_argument("file")
    kg.add_argument("--force", action="store_true", help="overwrite an existing key file")
    kg.set_defaults(func=_cmd_keygen)

    rs = sub.add_parser("robot-station", help="the simulated robot as a station on the link")
    _add_link_args(rs)
    rs.add_argument("--record", help="record the robot's session (Foxglove schemas) to this MCAP")
    _add_session_args(rs, 600.0, "out/robot-station")
    rs.add_argument("--no-hand-cameras", dest="hand_cameras", action="store_false",
                    help="stream only the head camera (the hand cameras are on by default)")
    rs.set_defaults(func=_cmd_robot_station, hand_cameras=True)

    os_ = sub.add_parser("operator-station", help="a skeleton source driving a robot station "
                         "over the link")
    os_.add_argument("--source", default="simulated",
                     help="camera:INDEX | video:FILE | images:DIR | replay:FILE.mcap | simulated")
    os_.add_argument("--console", action="store_true",
                     help="serve the operator's console in a browser (127.0.0.1)")
    os_.add_argument("--console-port", type=_CONSOLE_PORT, default=8080,
                     help="console port, 0 (any free) - 65535 (default: 8080)")
    _add_link_args(os_)
    _add_session_args(os_, 600.0, "out/operator-station")
    os_.set_defaults(func=_cmd_operator_station)

    rp = sub.add_parser("replay", help="drive the robot from a recorded operator session")
    rp.add_argument("file", help="an MCAP recording (cograsp live --record, or a demo's)")
    rp.add_argument("--realtime", action="store_true",
                    help="pace to the wall clock (default: as fast as the simulation runs)")
    _add_session_args(rp, 120.0, "out/replay")
    rp.set_defaults(func=_cmd_replay)

    b = sub.add_parser("bench", help="run benchmarks and write JSON")
    b.add_argument("--out", help="JSON output file")
    b.add_argument("--only", help="comma-separated benchmark names")
    b.add_argument("--list", action="store_true", help="list the benchmarks")
    b.add_argument("--quick", action="store_true", help="fewer repeats (for tests)")
    b.add_argument("--no-pin", action="store_true",
                   help="let the process move between CPUs (default: pinned to one)")
    b.set_defaults(func=_cmd_bench)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except CograspError as exc:
        print(f"cograsp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
