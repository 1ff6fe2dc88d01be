"""``epso-sim scenarios``: list the built-in scenarios with their size and counts."""

from __future__ import annotations

import argparse

from sim.cli.args import EXIT_OK


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``scenarios`` subcommand."""
    p = sub.add_parser("scenarios", help="list built-in scenarios and scenario families",
                       description="List built-in scenarios, then the scenario families and their parameters.")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print one line per built-in scenario."""
    from epso.scenario.model import builtin_scenarios, load_scenario

    print(f"{'name':<22} {'size (m)':<12} {'robots':>6} {'obstacles':>9}  description")
    for name in builtin_scenarios():
        s = load_scenario(name)
        size = f"{s.world.width:g} x {s.world.height:g}"
        print(f"{name:<22} {size:<12} {len(s.robots):>6} {len(s.obstacles):>9}  {s.description or ''}")
    print_families()
    return EXIT_OK


def print_families() -> None:
    """The generated-scenario families, each with its parameters, defaults, bounds and meaning."""
    from epso.generate import family_names, get_family
    from epso.params import describe_param

    print("\nfamilies (epso-sim generate FAMILY --seed N [--param KEY=VALUE ...] -o floor.yaml):")
    for name in family_names():
        fam = get_family(name)
        print(f"{name:<22} {fam.description}")
        defaults = fam.default_config()
        for f in fam.params():
            bounds = describe_param(f)
            print(f"  {f.name + '=' + str(getattr(defaults, f.name)):<26} {bounds:<22} {f.metadata.get('help', '')}")
