"""``epso-sim reproduce``: the whole study - models/sweeps/thesis.yaml, then the report."""

from __future__ import annotations

import argparse
import sys
import threading
from pathlib import Path

from sim.cli.args import EXIT_OK, check_output_dir
from sim.cli.sweep import add_run_options, print_dry_run, run_study


def run_count(text: str) -> int:
    """An argparse type: 1 .. 1000 runs."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of runs, got {text!r}") from None
    if not 1 <= n <= 1000:
        raise argparse.ArgumentTypeError(f"must be between 1 and 1000, got {text}")
    return n


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` subcommand."""
    p = sub.add_parser(
        "reproduce",
        help="run the thesis study (models/sweeps/thesis.yaml) and write the report",
        description="Run the thesis' comparison (env1-3 x planners x kinematic and MuJoCo) under every reading of "
                    "its unstated fitness term and both designs (shared and independent swarms), and the parameter "
                    "studies (Tables 4.1-4.3, planned only) into DIR/results.sqlite, then write DIR/report.md.",
    )
    add_run_options(p)
    p.add_argument("--runs", type=run_count, default=5, help="seeds per setting (default 5, as in the thesis)")
    p.add_argument("--with-generated", action="store_true",
                   help="add the generated-floor block (models/sweeps/generalisation.yaml)")
    p.add_argument("--readings", choices=("all", "default"), default="all",
                   help="all (default): the comparison under every reading of the thesis' unstated fitness term "
                        "and both designs; default: the default reading's two designs only (docs/report.md)")
    p.add_argument("--no-report", action="store_true", help="run the sweep only")
    p.add_argument("--dry-run", action="store_true", help="print the trial count and the first trials, run nothing")
    p.set_defaults(func=run)


def warn_if_off_lock(lock: Path | None = None) -> None:
    """Say on stderr when the installed result dependencies differ from requirements.lock (numbers move)."""
    from epso.versions import LOCK_FILE, lock_differences

    lock = LOCK_FILE if lock is None else lock
    differ = lock_differences(lock)
    if differ:
        print(f"reproduce: note: installed versions differ from {lock.name}: {', '.join(differ)}; results "
              f"may differ from the goldens by ulps (pip install -c {lock.name} -e . for the tested set)",
              file=sys.stderr)


def warm_report() -> threading.Thread:
    """Import the report's modules (matplotlib, scipy.special, the figure code) in a thread while the sweep
    runs: the driver mostly waits on its workers then, and the report starts warm after the sweep's tail."""

    def load() -> None:
        import matplotlib.figure  # noqa: F401

        import sim.report.figures  # noqa: F401
        import sim.report.overlay  # noqa: F401
        import sim.report.write  # noqa: F401

    t = threading.Thread(target=load, name="warm-report", daemon=True)
    t.start()
    return t


def run(args: argparse.Namespace) -> int:
    """Sweep, then report when the sweep is complete."""
    import time

    from sim.report import write_report
    from sim.sweep.expand import expand
    from sim.sweep.reproduce import thesis_sweep

    started = time.perf_counter()
    if args.executor == "local" and not args.dry_run:
        from sim.sweep.forkserver import start_forkserver_soon

        start_forkserver_soon()  # the workers' warm-up beside the driver's imports and expansion (main thread)
    sweep = thesis_sweep(args.runs, args.with_generated, readings=args.readings == "all")
    trials = expand(sweep)
    check_output_dir(args.out, "--out")  # a dry run says now that the real run's --out is unusable
    if args.dry_run:
        print_dry_run(sweep, trials)
        return EXIT_OK
    command = ["reproduce", "--runs", str(args.runs), *(["--with-generated"] if args.with_generated else []),
               *(["--readings", "default"] if args.readings == "default" else [])]
    warn_if_off_lock()
    warm = None if args.no_report else warm_report()
    code, summary = run_study(sweep, trials, args, command)
    if code != EXIT_OK or args.no_report:
        return code
    warm.join()  # type: ignore[union-attr]
    print(f"report: {write_report(args.out)}")
    print(f"reproduce: {time.perf_counter() - started:.1f} s in all (sweep {summary.wall_s:.1f} s)")
    return EXIT_OK
