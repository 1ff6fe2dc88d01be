"""``epso-sim sweep``: expand a sweep file and run its missing trials into DIR/results.sqlite."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from pathlib import Path
from typing import Any

from epso.errors import InputError
from sim.cli.args import (
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    check_output_dir,
    warn_first_run,
)

DRY_RUN_SHOWN = 8


def default_workers() -> int:
    """The cores this process may use (the ``--workers`` default)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def worker_count(text: str) -> int:
    """An argparse type: 1 .. 1024 workers."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of workers, got {text!r}") from None
    if not 1 <= n <= 1024:
        raise argparse.ArgumentTypeError(f"must be between 1 and 1024, got {text}")
    return n


def add_run_options(p: argparse.ArgumentParser) -> None:
    """The options ``sweep`` and ``reproduce`` share: --out, --workers, --executor, --address, --resume."""
    p.add_argument("--out", required=True, metavar="DIR", help="results directory (DIR/results.sqlite)")
    p.add_argument("--workers", type=worker_count, default=None,
                   help="worker processes (default: the core count; ray with --address: the cluster's CPUs)")
    p.add_argument("--executor", default="local", help="local (process pool, default) or ray")
    p.add_argument("--address", metavar="ADDR", help="Ray cluster address (ray executor; default: start a local Ray)")
    p.add_argument("--resume", action="store_true", help="run only the trials missing from DIR's store")
    p.add_argument("--retry-errors", action="store_true",
                   help="with --resume: also rerun the trials stored as error (their rows are replaced)")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand."""
    p = sub.add_parser(
        "sweep",
        help="run a sweep file's trials into a results store",
        description="Expand a sweep file (models/sweeps/*.yaml) into trials and run the ones missing from "
                    "DIR/results.sqlite on a local process pool or Ray. Ctrl-C or SIGTERM stops after the "
                    "trials in flight (twice: at once); --resume continues. Format: docs/sweeps.md.",
    )
    p.add_argument("file", metavar="FILE", help="sweep file (YAML)")
    add_run_options(p)
    p.add_argument("--dry-run", action="store_true", help="print the trial count and the first trials, run nothing")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load, expand, then dry-run or run."""
    if args.executor == "local" and not args.dry_run:
        from sim.sweep.forkserver import start_forkserver_soon

        start_forkserver_soon()  # the workers' warm-up beside the driver's imports and expansion (main thread)
    from sim.sweep.expand import expand
    from sim.sweep.schema import load_sweep

    sweep = load_sweep(args.file)
    trials = expand(sweep)
    check_output_dir(args.out, "--out")  # a dry run says now that the real run's --out is unusable
    if args.dry_run:
        print_dry_run(sweep, trials)
        return EXIT_OK
    command = ["sweep", args.file]
    code, _ = run_study(sweep, trials, args, command)
    return code


def print_dry_run(sweep: Any, trials: list[Any]) -> None:
    """Trial count per block and the first few trials."""
    print(f"sweep {sweep.name}: {len(trials)} trials in {len(sweep.blocks)} block(s) ({sweep.source})")
    for b in sweep.blocks:
        n = sum(1 for t in trials if t.spec["block"] == b.name)
        print(f"  {b.name:<20} {n:>7} trials  planners {', '.join(b.planners)}; dynamics {', '.join(b.dynamics)}")
    if sweep.skipped_planners:
        print(f"  skipped (not registered here): {', '.join(sweep.skipped_planners)}")
    print(f"first {min(DRY_RUN_SHOWN, len(trials))}:")
    for t in trials[:DRY_RUN_SHOWN]:
        print(f"  {t.key[:12]}  {t.label()}")


def check_out(args: argparse.Namespace, sweep_name: str) -> Path:
    """--out is usable; a store there needs --resume and must belong to the same sweep."""
    from sim.sweep.store import open_store, read_meta, store_path

    out = check_output_dir(args.out, "--out")
    file = store_path(out)
    if file.exists():
        if not args.resume:
            raise InputError(f"--out: {out}: already holds a results store; add --resume to run the missing "
                             "trials, or choose another --out")
        conn = open_store(out)
        try:
            stored = read_meta(conn).get("sweep")
        finally:
            conn.close()
        if stored not in (None, sweep_name):
            raise InputError(f"--out: {out}: holds sweep {stored!r}, not {sweep_name!r}")
    return out


def run_study(sweep: Any, trials: list[Any], args: argparse.Namespace, command: list[str]) -> tuple[int, Any]:
    """Run the trials into --out, print the summary (and the --resume command when stopped). DIR is
    locked first (DIR/results.sqlite.lock, as ``trial`` locks its outputs): a second sweep exits 2."""
    from sim.cli.locks import locked_outputs
    from sim.sweep.executor import EXECUTORS
    from sim.sweep.store import store_path

    EXECUTORS.check(args.executor)

    if args.retry_errors and not args.resume:
        raise InputError("--retry-errors: only with --resume")
    if args.address and args.executor != "ray":
        raise InputError("--address: only with --executor ray")
    out = check_output_dir(args.out, "--out")
    with locked_outputs([("--out", store_path(out))]):  # a second sweep into DIR is refused, not merged
        return _locked_study(sweep, trials, args, command)


def _locked_study(sweep: Any, trials: list[Any], args: argparse.Namespace, command: list[str]) -> tuple[int, Any]:
    """run_study's body, with DIR's lock held."""
    import time

    from sim.sweep.executor import ExecutorOptions
    from sim.sweep.runner import run_sweep

    out = check_out(args, sweep.name)
    warn_first_run()
    workers = args.workers or (None if args.address else default_workers())
    if args.workers and not args.address and args.workers > default_workers():
        from sim.sweep.expand import group_trials

        print(f"warning: --workers {args.workers} is more than the {default_workers()} cores here: trials share "
              f"cores (slower, results unchanged); one per plan group, at most {len(group_trials(trials))} start",
              file=sys.stderr)
    options = ExecutorOptions(workers=workers, address=args.address, record_dir=str(out / "recordings"))
    again = resume_command(command, args)
    meta = {"sweep_file": sweep.text, "command": shlex.join(["epso-sim", *command]), "resume_command": again,
            "last_run_at": f"{time.time():.3f}"}
    summary = run_sweep(trials, out, sweep_name=sweep.name, executor=args.executor, options=options, meta=meta,
                        retry_errors=args.retry_errors)
    print(f"sweep {sweep.name}: {summary.total} trials, {summary.stored} run now, {summary.already} already stored; "
          f"{summary.failures} not successful, {summary.errors} errors; {summary.wall_s:.1f} s wall, "
          f"{summary.cpu_s:.1f} s worker CPU -> {out}/results.sqlite")
    if summary.stopped_by is None:
        return EXIT_OK, summary
    done = summary.already + summary.stored
    why = "a worker died" if summary.stopped_by == "worker" else f"stopped by {summary.stopped_by}"
    print(f"{why}: {done} of {summary.total} trials stored; resume with: {again}", file=sys.stderr)
    codes = {"SIGINT": EXIT_INTERRUPTED, "SIGTERM": EXIT_TERMINATED}
    return codes.get(summary.stopped_by, EXIT_FAILURE), summary


def resume_command(command: list[str], args: argparse.Namespace) -> str:
    """The command line that resumes this run."""
    parts = ["epso-sim", *command, "--out", str(args.out)]
    if args.workers:
        parts += ["--workers", str(args.workers)]
    if args.executor != "local":
        parts += ["--executor", args.executor]
    if args.address:
        parts += ["--address", args.address]
    return shlex.join([*parts, "--resume"])



