"""``epso-sim validate``: load and check a scenario (and that its goals are reachable), print its summary."""

from __future__ import annotations

import argparse
import sys

from epso.errors import InputError
from sim.cli.args import EXIT_BAD_INPUT, EXIT_OK, add_scenario


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``validate`` subcommand."""
    p = sub.add_parser(
        "validate",
        help="check a scenario file, exit 0 or 2",
        description="Load and check a scenario (a path or a built-in name): the file's fields, robots that "
        "overlap, and that every goal can be reached from its start by the robot inflated by its radius; "
        "print a summary.",
    )
    add_scenario(p)
    p.add_argument("--allow-unreachable", action="store_true",
                   help="report unreachable goals instead of failing (for deliberate trap scenarios)")
    p.add_argument("--all-errors", action="store_true",
                   help="list every problem of the file, one per line (default: the first, and a count)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load (which checks) and summarise the scenario."""
    from epso.maps.reachability import check_reachable, unreachable_robots
    from epso.scenario.model import load_scenario, scenario_summary

    if args.all_errors:
        from epso.scenario import scenario_problems

        problems = scenario_problems(args.scenario)
        for line in problems:
            print(f"error: {line}", file=sys.stderr)
        if problems:
            return EXIT_BAD_INPUT
    s = load_scenario(args.scenario)
    if s.planner:  # the loader checks geometry; the planners check their block (none: no planner to import)
        from epso.planners import validate_planner_block

        validate_planner_block(s)
    if s.realism:  # the realism block is sim.realism's to check (as the planner block is the planners')
        from epso.errors import ScenarioError
        from sim.realism.config import realism_config

        try:
            realism_config(s, None, None, None)
        except InputError as exc:
            text = str(exc)
            where = text if text.startswith("realism") else f"realism.{text}"
            raise ScenarioError(f"{args.scenario}: {where}") from None
    if not args.allow_unreachable:
        check_reachable(s, str(args.scenario))  # not in the loader: it costs a raster, and traps must load
    print(scenario_summary(s))
    if args.allow_unreachable:
        for name in unreachable_robots(s):
            print(f"  {name}: goal unreachable (allowed by --allow-unreachable)")
    print("ok")
    return EXIT_OK
