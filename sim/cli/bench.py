"""``epso-sim bench``: speed figures for this machine, each against a baseline from the same run."""

from __future__ import annotations

import argparse
import sys

from sim.cli.args import EXIT_OK


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand."""
    p = sub.add_parser(
        "bench",
        help="speed figures for this machine",
        description="Measure planning, mj_step, trial-loop and recording speed, each against a baseline run in "
        "this process, with the ratio and its goal (about a minute; --quick about 15 s). --part runs some parts "
        "only.",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--quick", action="store_true", help="fewer repeats and shorter trials (about 15 s)")
    p.add_argument("--part", action="append", metavar="PART",
                   help="run only this part (repeatable; planning, physics, trial, recording, speed, startup, envs, "
                   "estimators or mapf; default: all)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the bench with a progress bar on a TTY stderr; print the report or its JSON."""
    import contextlib
    import json

    from epso.registry import unknown_name
    from sim.bench import QUICK, SECTIONS, BenchSettings, format_report, run_bench

    for name in args.part or ():
        if name not in SECTIONS:
            raise unknown_name("--part", name, SECTIONS)
    settings = QUICK if args.quick else BenchSettings()
    parts = tuple(args.part or SECTIONS)
    bar = contextlib.nullcontext(None)
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=settings.ticks(parts), file=sys.stderr, leave=False, unit="run")
    with bar as progress:
        report = run_bench(settings, bar=progress, parts=parts)
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return EXIT_OK
