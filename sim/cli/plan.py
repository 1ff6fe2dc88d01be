"""``epso-sim plan``: plan every robot's path; print a table or the plan JSON, optionally plot/record."""

from __future__ import annotations

import argparse

from sim.cli.args import EXIT_OK, add_params, add_scenario, add_seed, parse_params


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``plan`` subcommand."""
    p = sub.add_parser(
        "plan",
        help="plan paths with mpso, epso or epso-safe",
        description="Plan every robot's path; print a summary, or the plan JSON with --json.",
    )
    add_scenario(p)
    p.add_argument("--planner", required=True, help="mpso, epso or epso-safe")
    add_seed(p)
    p.add_argument("--json", action="store_true", help="print the plan JSON (docs/design.md) on stdout")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure: map, waypoints, path, turn points")
    p.add_argument("--record", metavar="PLAN.rrd", help="write a rerun recording of the plan (open: rerun PLAN.rrd)")
    add_params(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan, then write the requested outputs and print the summary (or JSON)."""
    from epso.planners import plan
    from epso.scenario import load_scenario

    overrides = parse_params(args.param)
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
    _print_summary(result)
    if args.plot:
        print(f"figure: {args.plot}")
    if args.record:
        print(f"recording: {args.record}")
    return EXIT_OK


def _print_summary(result) -> None:  # noqa: ANN001
    """One line per robot: reached, collision-free, smoothed length, turns, waypoints, clearance."""
    print(f"{result.scenario} {result.planner} seed {result.seed}: planned in {result.planning_time_s:.2f} s")
    print(f"{'robot':<10} {'reached':>7} {'free':>5} {'length_m':>9} {'turns':>5} {'waypts':>6} {'min_clear_m':>11}")
    for r in result.robots:
        print(
            f"{r.name:<10} {str(r.reached_goal):>7} {str(r.collision_free):>5} {r.length_m:>9.2f} "
            f"{r.turn_points:>5} {len(r.waypoints):>6} {r.min_clearance_m:>11.2f}"
        )
