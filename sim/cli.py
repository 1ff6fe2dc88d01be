"""The ``epso-sim`` command line: parse, call library functions, print, map errors to exit codes.

Exit codes: 0 done, 2 bad input (one ``error: ...`` line on stderr), 1 a trial or internal
failure. Each command is an ``_add_<name>`` (arguments) plus ``_cmd_<name>`` (action) pair;
heavy imports happen inside the actions so ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from epso import __version__
from epso.errors import InputError

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse that raises InputError instead of printing usage and exiting on bad arguments."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")


# --------------------------------------------------------------------------- commands


def _scenario_command(sub: argparse._SubParsersAction, name: str, **kwargs: str) -> argparse.ArgumentParser:
    """A subcommand whose first argument is a scenario (a YAML path or a built-in name)."""
    p = sub.add_parser(name, **kwargs)
    p.add_argument("scenario", help="scenario YAML path or built-in name")
    return p


def _add_scenarios(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scenarios", help="list built-in scenarios", description="List built-in scenarios.")
    p.set_defaults(func=_cmd_scenarios)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from epso.scenario import builtin_scenarios, load_scenario

    print(f"{'name':<22} {'size (m)':<12} {'robots':>6} {'obstacles':>9}  description")
    for name in builtin_scenarios():
        s = load_scenario(name)
        size = f"{s.world.width:g} x {s.world.height:g}"
        print(f"{name:<22} {size:<12} {len(s.robots):>6} {len(s.obstacles):>9}  {s.description or ''}")
    return EXIT_OK


def _add_validate(sub: argparse._SubParsersAction) -> None:
    p = _scenario_command(
        sub,
        "validate",
        help="check a scenario file, exit 0 or 2",
        description="Load and check a scenario (a path or a built-in name); print a summary.",
    )
    p.set_defaults(func=_cmd_validate)


def _cmd_validate(args: argparse.Namespace) -> int:
    from epso.scenario import load_scenario, scenario_summary

    s = load_scenario(args.scenario)
    print(scenario_summary(s))
    print("ok")
    return EXIT_OK


def _add_plan(sub: argparse._SubParsersAction) -> None:
    p = _scenario_command(
        sub,
        "plan",
        help="plan paths with mpso, epso or epso-safe",
        description="Plan every robot's path; print a summary, or the plan JSON with --json.",
    )
    p.add_argument("--planner", required=True, help="mpso, epso or epso-safe")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the plan JSON (DESIGN.md) on stdout")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure: map, waypoints, path, turn points")
    p.add_argument("--record", metavar="PLAN.rrd", help="write a rerun recording of the plan (open: rerun PLAN.rrd)")
    p.add_argument(
        "--param", action="append", default=[], metavar="KEY=VALUE", help="override a planner parameter (repeatable)"
    )
    p.set_defaults(func=_cmd_plan)


def _cmd_plan(args: argparse.Namespace) -> int:
    import yaml

    from epso.planners import plan
    from epso.scenario import load_scenario

    overrides = {}
    for item in args.param:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise InputError(f"--param: expected KEY=VALUE (got {item!r})")
        overrides[key.strip()] = yaml.safe_load(value)
    if args.record:
        from sim.recording import check_recording_path

        check_recording_path(args.record)  # fail before planning, not after
    s = load_scenario(args.scenario)
    result = plan(s, args.planner, args.seed, **overrides)
    if args.plot:
        from epso.plan_figure import plot_plan

        plot_plan(result, s, args.plot)
    if args.record:
        from sim.recording import record_plan

        record_plan(result, s, args.record)
    if args.json:
        print(result.to_json())
        return EXIT_OK
    print(f"{result.scenario} {result.planner} seed {result.seed}: planned in {result.planning_time_s:.2f} s")
    print(f"{'robot':<10} {'reached':>7} {'free':>5} {'length_m':>9} {'turns':>5} {'waypts':>6} {'min_clear_m':>11}")
    for r in result.robots:
        print(
            f"{r.name:<10} {str(r.reached_goal):>7} {str(r.collision_free):>5} {r.length_m:>9.2f} "
            f"{r.turn_points:>5} {len(r.waypoints):>6} {r.min_clearance_m:>11.2f}"
        )
    if args.plot:
        print(f"figure: {args.plot}")
    if args.record:
        print(f"recording: {args.record}")
    return EXIT_OK


def _add_scene(sub: argparse._SubParsersAction) -> None:
    p = _scenario_command(
        sub,
        "scene",
        help="write the scenario's MuJoCo scene as MJCF",
        description="Write MJCF that stock MuJoCo loads (python -m mujoco.viewer --mjcf scene.xml).",
    )
    p.add_argument("-o", "--out", required=True, metavar="SCENE.xml", help="output file ('-' for stdout)")
    p.add_argument("--no-rays", action="store_true", help="leave out the rangefinders")
    p.add_argument("--timestep", type=float, default=None, help="physics step in s (default 0.002, at most 0.005)")
    p.set_defaults(func=_cmd_scene)


def _cmd_scene(args: argparse.Namespace) -> int:
    from pathlib import Path

    from sim.scene import DEFAULT_TIMESTEP, build_scene

    scene = build_scene(args.scenario, with_rays=not args.no_rays, timestep=args.timestep or DEFAULT_TIMESTEP)
    xml = scene.to_xml()
    if args.out == "-":
        sys.stdout.write(xml)
        return EXIT_OK
    out = Path(args.out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(xml, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{out}: cannot write ({exc.strerror})") from None
    m = scene.model
    print(f"wrote {out}: {m.nbody} bodies, {m.ngeom} geoms, {len(scene.index.robot_names)} robots, "
          f"{m.nsensor} rangefinders, timestep {m.opt.timestep:g} s")
    print(f"view it: python -m mujoco.viewer --mjcf {out}")
    return EXIT_OK


def _add_render(sub: argparse._SubParsersAction) -> None:
    p = _scenario_command(
        sub,
        "render",
        help="offscreen PNG snapshot of the scene",
        description="Render the scene offscreen to PNG (headless: MUJOCO_GL=egl unless a display is set). "
        "With --planner the planned paths and goals are drawn into the scene.",
    )
    p.add_argument("-o", "--out", required=True, metavar="SNAP.png", help="output PNG")
    p.add_argument("--camera", choices=("top", "perspective"), default="top",
                   help="top: orthographic, whole world; perspective: from above the south wall (default top)")
    p.add_argument("--width", type=int, default=1280, help="pixels (default 1280)")
    p.add_argument("--height", type=int, default=960, help="pixels (default 960)")
    p.add_argument("--planner", help="overlay this planner's paths (mpso, epso, epso-safe)")
    p.add_argument("--seed", type=int, default=None, help="planner seed (default 0; needs --planner)")
    p.add_argument("--time", type=float, default=None, metavar="T",
                   help="simulate T s with every wheel held still first (no controller: the robots "
                   "stand at their starts); default: render the start poses")
    p.set_defaults(func=_cmd_render)


def _cmd_render(args: argparse.Namespace) -> int:
    from epso.scenario import load_scenario
    from sim.render import render_snapshot

    if args.seed is not None and not args.planner:
        raise InputError("--seed: needs --planner (the seed is the planner's)")
    s = load_scenario(args.scenario)
    paths = None
    if args.planner:
        from epso.planners import plan

        result = plan(s, args.planner, 0 if args.seed is None else args.seed)
        paths = {r.name: r.path for r in result.robots}
    try:
        out = render_snapshot(s, args.out, camera=args.camera, width=args.width, height=args.height,
                              paths=paths, time=args.time)
    except OSError as exc:
        raise InputError(f"{args.out}: cannot write ({exc.strerror})") from None
    what = f", paths of {args.planner} seed {args.seed or 0}" if paths else ""
    print(f"wrote {out}: {args.width}x{args.height}, {args.camera} camera{what}")
    return EXIT_OK


def _add_trial(sub: argparse._SubParsersAction) -> None:
    p = _scenario_command(
        sub,
        "trial",
        help="run planned paths under MuJoCo physics and measure what happened",
        description="Plan, then drive every robot along its path with pure pursuit and rangefinder "
        "avoidance under MuJoCo contact dynamics (or the kinematic twin). Writes DIR/result.json "
        "(DIR/<planner>/result.json for a comma list of planners). Exit 1 if a trial does not succeed.",
    )
    p.add_argument("--planner", required=True, help="mpso, epso, epso-safe, or a comma list of them")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--out", metavar="DIR", help="write DIR/result.json (default: print only)")
    p.add_argument("--dynamics", choices=("mujoco", "kinematic"), default="mujoco",
                   help="mujoco (default) or the ideal unicycle twin")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="sim seconds (default: 3 x the longest path at cruise speed)")
    p.add_argument("--avoidance", choices=("yield", "thesis", "none"), default="yield",
                   help="yield (default): lower priority waits; thesis: random turn (thesis 3.3.2)")
    p.add_argument("--record", metavar="PATH.rrd", help="write a rerun recording (open: rerun PATH.rrd)")
    p.add_argument(
        "--param", action="append", default=[], metavar="KEY=VALUE", help="override a planner parameter (repeatable)"
    )
    p.set_defaults(func=_cmd_trial)


def _cmd_trial(args: argparse.Namespace) -> int:
    from pathlib import Path

    import yaml

    from epso.planners import planner_spec
    from epso.scenario import load_scenario
    from sim.trial import results_table, run_trial, write_result

    planners = [name.strip() for name in args.planner.split(",") if name.strip()]
    if not planners or len(set(planners)) != len(planners):
        raise InputError(f"--planner: expected one or more distinct planner names (got {args.planner!r})")
    for name in planners:
        planner_spec(name)
    overrides = {}
    for item in args.param:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise InputError(f"--param: expected KEY=VALUE (got {item!r})")
        overrides[key.strip()] = yaml.safe_load(value)
    records = _trial_record_paths(args.record, planners)
    if args.out and Path(args.out).exists() and not Path(args.out).is_dir():
        raise InputError(f"--out: {args.out} exists and is not a directory")
    s = load_scenario(args.scenario)
    results = []
    for name in planners:
        observer = None
        if records:
            from sim.recording import TrialRecorder

            observer = TrialRecorder(records[name])
        with _trial_progress(f"{name} seed {args.seed}") as progress:
            result = run_trial(s, name, args.seed, dynamics=args.dynamics, time_limit=args.time_limit,
                               avoidance=args.avoidance, observer=observer, progress=progress, **overrides)
        results.append(result)
        if args.out:
            out = Path(args.out) / name / "result.json" if len(planners) > 1 else Path(args.out) / "result.json"
            try:
                write_result(result, out)
            except OSError as exc:
                raise InputError(f"{out}: cannot write ({exc.strerror})") from None
    print(results_table(results))
    if args.out:
        print(f"results: {args.out}")
    for name, path in (records or {}).items():
        print(f"recording ({name}): {path}")
    failed = [r for r in results if r.status != "success"]
    if failed and len(results) > 1:
        print(f"{len(results) - len(failed)} of {len(results)} trials succeeded", file=sys.stderr)
    for r in failed:
        print(f"trial did not succeed: {r.planner} ended {r.status}: {r.message}", file=sys.stderr)
    return EXIT_FAILURE if failed else EXIT_OK


def _trial_record_paths(record: str | None, planners: list[str]) -> dict[str, str] | None:
    """One .rrd per planner: PATH itself for one planner, PATH with -<planner> before .rrd for several."""
    if not record:
        return None
    try:
        from sim.recording import TrialRecorder, check_recording_path  # noqa: F401
    except ImportError:
        raise InputError("--record: recording is not available in this build (sim.recording missing)") from None
    check_recording_path(record)
    if len(planners) == 1:
        return {planners[0]: record}
    stem = record[: -len(".rrd")]
    return {name: f"{stem}-{name}.rrd" for name in planners}


def _trial_progress(label: str):  # noqa: ANN202
    """A context giving a progress(sim_time, limit) callback: a tqdm bar on a TTY stderr, else None."""
    import contextlib

    if not sys.stderr.isatty():
        return contextlib.nullcontext(None)

    @contextlib.contextmanager
    def bar():  # noqa: ANN202
        from tqdm import tqdm

        holder: list = []

        def progress(sim_time: float, limit: float) -> None:
            if not holder:
                holder.append(tqdm(total=limit, unit="sim-s", desc=label, file=sys.stderr, leave=False,
                                   bar_format="{desc}: {n:.0f}/{total:.0f} sim-s |{bar}| {elapsed}"))
            holder[0].n = min(sim_time, limit)
            holder[0].refresh()

        try:
            yield progress
        finally:
            if holder:
                holder[0].close()

    return bar()


def _add_bench(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="speed figures for this machine",
        description="Measure planning, mj_step, trial-loop and recording speed, each against a baseline run in "
        "this process, with the ratio and its goal (about 30-60 s; --quick about 10 s).",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--quick", action="store_true", help="fewer repeats and shorter trials (about 10 s)")
    p.set_defaults(func=_cmd_bench)


def _cmd_bench(args: argparse.Namespace) -> int:
    import contextlib
    import json

    from sim.bench import QUICK, BenchSettings, format_report, run_bench

    settings = QUICK if args.quick else BenchSettings()
    bar = contextlib.nullcontext(None)
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=settings.ticks(), file=sys.stderr, leave=False, unit="run")
    with bar as progress:
        report = run_bench(settings, bar=progress)
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return EXIT_OK


COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_scenarios,
    _add_validate,
    _add_plan,
    _add_scene,
    _add_render,
    _add_trial,
    _add_bench,
]


# --------------------------------------------------------------------------- entry point


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every registered command."""
    parser = _Parser(
        prog="epso-sim",
        description="MuJoCo testbed for multi-robot path planners (MPSO, EPSO, epso-safe).",
    )
    parser.add_argument("--version", action="version", version=f"epso-sim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for add in COMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns the exit code (the console script passes it to sys.exit)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return EXIT_BAD_INPUT
        return int(args.func(args))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
