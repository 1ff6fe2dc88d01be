"""``epso-sim scenarios``: list the built-in scenarios with their size and counts."""

from __future__ import annotations

import argparse

from sim.cli.args import EXIT_OK


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``scenarios`` subcommand."""
    p = sub.add_parser("scenarios", help="list built-in scenarios", description="List built-in scenarios.")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print one line per built-in scenario."""
    from epso.scenario import builtin_scenarios, load_scenario

    print(f"{'name':<22} {'size (m)':<12} {'robots':>6} {'obstacles':>9}  description")
    for name in builtin_scenarios():
        s = load_scenario(name)
        size = f"{s.world.width:g} x {s.world.height:g}"
        print(f"{name:<22} {size:<12} {len(s.robots):>6} {len(s.obstacles):>9}  {s.description or ''}")
    return EXIT_OK
