"""``epso-sim validate``: load and check a scenario, print its summary, exit 0 or 2."""

from __future__ import annotations

import argparse

from sim.cli.args import EXIT_OK, add_scenario


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``validate`` subcommand."""
    p = sub.add_parser(
        "validate",
        help="check a scenario file, exit 0 or 2",
        description="Load and check a scenario (a path or a built-in name); print a summary.",
    )
    add_scenario(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load (which checks) and summarise the scenario."""
    from epso.planners import validate_planner_block
    from epso.scenario import load_scenario, scenario_summary

    s = load_scenario(args.scenario)
    validate_planner_block(s)  # the loader checks geometry; the planners check their block
    print(scenario_summary(s))
    print("ok")
    return EXIT_OK
