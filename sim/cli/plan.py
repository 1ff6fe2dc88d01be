"""``epso-sim plan``: plan every robot's path; print a table or the plan JSON, optionally plot/record.

Exits 1 when a robot's plan does not reach its goal (as ``trial`` does for a failed trial).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.cli.args import (
    EXIT_FAILURE,
    EXIT_OK,
    IMAGE_SUFFIXES,
    PLANNERS_HELP,
    add_params,
    add_scenario,
    add_seed,
    check_output_file,
    parse_params,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``plan`` subcommand."""
    p = sub.add_parser(
        "plan",
        help="plan every robot's path with a planner (mpso, epso, OMPL baselines, ...)",
        description="Plan every robot's path; print a summary, or the plan JSON with --json. "
        "Exit 1 if a robot's path does not reach its goal.",
    )
    add_scenario(p)
    p.add_argument("--planner", required=True, help=PLANNERS_HELP)
    add_seed(p)
    p.add_argument("--json", action="store_true", help="print the plan JSON (docs/design.md) on stdout")
    p.add_argument("--plot", metavar="OUT.png", help="write a PNG figure: map, waypoints, path, turn points")
    p.add_argument("--record", metavar="PLAN.rrd", help="write a rerun recording of the plan (open: rerun PLAN.rrd)")
    add_params(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check outputs, plan, then write the requested outputs and print the summary (or JSON)."""
    overrides = parse_params(args.param)
    plot = check_output_file(args.plot, "--plot", IMAGE_SUFFIXES) if args.plot else None
    record = check_output_file(args.record, "--record", (".rrd",)) if args.record else None

    from epso.planners import plan
    from epso.scenario.model import load_scenario
    from sim.cli.locks import locked_outputs

    s = load_scenario(args.scenario)
    with locked_outputs([("--record", record)] if record else []):
        result = plan(s, args.planner, args.seed, **overrides)
        _write_outputs(result, s, plot, record)
    if args.json:
        print(result.to_json())
    else:
        _print_summary(result, plot, record)
    missed = [r.name for r in result.robots if not r.reached_goal]
    if missed:
        print(f"plan does not reach the goal: {', '.join(missed)}", file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK


def _write_outputs(result, scenario, plot: Path | None, record: Path | None) -> None:  # noqa: ANN001
    """The figure and the recording, when asked for."""
    if plot:
        from epso.plan_figure import plot_plan

        plot_plan(result, scenario, plot)
    if record:
        from sim.recording import record_plan

        record_plan(result, scenario, record)


def _print_summary(result, plot: Path | None, record: Path | None) -> None:  # noqa: ANN001
    """One line per robot: reached, collision-free, smoothed length, turns, waypoints, clearance."""
    print(f"{result.scenario} {result.planner} seed {result.seed}: planned in {result.planning_time_s:.2f} s")
    print(f"{'robot':<10} {'reached':>7} {'free':>5} {'length_m':>9} {'turns':>5} {'waypts':>6} {'min_clear_m':>11}")
    for r in result.robots:
        print(
            f"{r.name:<10} {str(r.reached_goal):>7} {str(r.collision_free):>5} {r.length_m:>9.2f} "
            f"{r.turn_points:>5} {len(r.waypoints):>6} {r.min_clearance_m:>11.2f}"
        )
    if plot:
        print(f"figure: {plot}")
    if record:
        print(f"recording: {record}")
