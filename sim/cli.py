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
    p = sub.add_parser(
        "validate",
        help="check a scenario file, exit 0 or 2",
        description="Load and check a scenario (a path or a built-in name); print a summary.",
    )
    p.add_argument("scenario", help="scenario YAML path or built-in name")
    p.set_defaults(func=_cmd_validate)


def _cmd_validate(args: argparse.Namespace) -> int:
    from epso.scenario import load_scenario, scenario_summary

    s = load_scenario(args.scenario)
    print(scenario_summary(s))
    print("ok")
    return EXIT_OK


def _add_plan(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plan",
        help="plan paths with mpso, epso or epso-safe",
        description="Plan every robot's path; print a summary, or the plan JSON with --json.",
    )
    p.add_argument("scenario", help="scenario YAML path or built-in name")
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


COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_scenarios,
    _add_validate,
    _add_plan,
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
