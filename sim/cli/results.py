"""``epso-sim results``: export a results store as one flat row per robot per trial."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from epso.errors import InputError
from sim.cli.args import EXIT_OK, check_output_file

FORMATS = ("csv", "parquet", "jsonl")
DATABASES = {"ompl-db": ".db"}
"""Formats that are not flat rows: the registered exporter (sim.export.EXPORTERS) and the default suffix."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``results`` subcommand."""
    p = sub.add_parser(
        "results",
        help="export a results store (csv, parquet, jsonl, ompl-db)",
        description="Export DIR/results.sqlite as one flat row per robot per trial: the trial's spec and "
                    "status, then the robot's metrics (docs/sweeps.md). Parquet goes through pyarrow. "
                    "ompl-db: the SQLite database OMPL's Planner Arena reads (docs/planner-arena.md).",
    )
    p.add_argument("dir", metavar="DIR", help="a sweep's --out directory")
    p.add_argument("--format", choices=(*FORMATS, *DATABASES), default="csv",
                   help="csv (default), parquet, jsonl or ompl-db (Planner Arena's benchmark.db)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="output file (default DIR/trials.<format>, DIR/benchmark.db for ompl-db; '-' for stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check the store and the output path, then export."""
    from sim.sweep.export import export
    from sim.sweep.store import store_path

    store = store_path(args.dir)
    if not store.is_file():
        raise InputError(f"{args.dir}: no results store (results.sqlite); run `epso-sim sweep FILE --out {args.dir}`")
    if args.format in DATABASES:
        return _export_database(args)
    suffix = Path(args.output or "").suffix.lstrip(".").lower()
    if args.output not in (None, "-") and suffix in FORMATS and suffix != args.format:
        raise InputError(f"--output: {args.output} names a .{suffix} file but --format is {args.format} "
                         f"(add --format {suffix}, or name the file .{args.format})")
    if args.output == "-":
        return _export_to_stdout(args.dir, args.format, export)
    out = check_output_file(args.output or Path(args.dir) / f"trials.{args.format}", "--output")
    n = export(args.dir, args.format, out)
    print(f"wrote {n} rows to {out}")
    return EXIT_OK


def _export_database(args: argparse.Namespace) -> int:
    """``--format ompl-db``: a file, never stdout (SQLite needs a seekable file)."""
    from sim.export import EXPORTERS

    if args.output == "-":
        raise InputError(f"--output: {args.format} is an SQLite file; name one (e.g. -o benchmark.db)")
    out = check_output_file(args.output or Path(args.dir) / "benchmark.db", "--output", (".db", ".sqlite"))
    print(EXPORTERS.get(args.format)(args.dir, out))
    return EXIT_OK


def _export_to_stdout(store_dir: str, fmt: str, export: Callable[[str, str, Path], int]) -> int:
    """``-o -``: export to a scratch file, then copy its bytes to stdout (the count goes to stderr)."""
    import shutil
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"trials.{fmt}"
        n = export(store_dir, fmt, out)
        with out.open("rb") as f:
            shutil.copyfileobj(f, sys.stdout.buffer)
    sys.stdout.flush()
    print(f"wrote {n} rows to stdout", file=sys.stderr)
    return EXIT_OK
