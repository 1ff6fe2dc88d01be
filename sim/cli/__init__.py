"""The ``epso-sim`` command line: parse, call library functions, print, map errors to exit codes.

Owns argument parsing and exit codes only; the work lives in ``epso`` and ``sim``. May import
anything, but command modules import heavy packages (mujoco, scipy, ray, matplotlib) inside
``run`` so ``--help``, ``validate`` and ``scenarios`` start fast.

Exit codes: 0 done, 1 a trial that did not succeed (or a plan that does not reach its goal),
2 bad input (one ``error: ...`` line on stderr), 130 interrupted (SIGINT), 143 terminated (SIGTERM).

Adding a command = one module with ``register(sub)`` and ``run(args)`` plus one entry in ``COMMANDS``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from epso import __version__
from epso.errors import InputError
from sim.cli import (
    bench,
    generate,
    plan,
    render,
    report,
    reproduce,
    results,
    scenarios,
    scene,
    sweep,
    trial,
    validate,
)
from sim.cli.args import EXIT_BAD_INPUT, EXIT_INTERRUPTED, InputParser

COMMANDS = [scenarios, validate, plan, scene, render, trial, generate, sweep, results, reproduce, report, bench]


def build_parser() -> InputParser:
    """The top-level parser with every registered command."""
    parser = InputParser(
        prog="epso-sim",
        description="MuJoCo testbed for multi-robot path planners (MPSO, EPSO, epso-safe).",
    )
    parser.add_argument("--version", action="version", version=f"epso-sim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=InputParser)
    for command in COMMANDS:
        command.register(sub)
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
        return EXIT_INTERRUPTED
