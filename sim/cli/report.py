"""``epso-sim report DIR``: DIR/report.md and DIR/figures/*.png from the results store DIR/results.sqlite."""

from __future__ import annotations

import argparse
import shlex

from sim.cli.args import EXIT_OK, check_output_dir


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``report`` subcommand."""
    p = sub.add_parser(
        "report",
        help="DIR/report.md + figures: rates, CIs, claim verdicts, the thesis side by side",
        description="Write DIR/report.md and PNG figures (DIR/figures/) from the sweep store DIR/results.sqlite: "
        "outcome rates with Wilson intervals, per-robot metric summaries, the claims' verdicts (Welch and "
        "paired t-tests, Holm, equivalence margins) per planned/kinematic/physics layer, our means beside "
        "the thesis' tables and the same tests on its own per-run tables. Details: docs/report.md.",
    )
    p.add_argument("dir", metavar="DIR", help="a sweep's output folder (holds results.sqlite)")
    p.add_argument("--claims", metavar="FILE", default=None,
                   help="claim file to test (default: models/claims/thesis.yaml)")
    p.add_argument("--no-figures", action="store_true", help="write report.md only (faster)")
    p.add_argument("--out", metavar="OUT", default=None,
                   help="write OUT/report.md and OUT/figures (default: DIR; for a store on read-only media)")
    p.set_defaults(func=run)


def command_line(args: argparse.Namespace) -> str:
    """The command as the report quotes it (what produced every number in it)."""
    parts = ["epso-sim", "report", args.dir]
    if args.claims:
        parts += ["--claims", args.claims]
    if args.no_figures:
        parts.append("--no-figures")
    if args.out:
        parts += ["--out", args.out]
    return shlex.join(parts)


def run(args: argparse.Namespace) -> int:
    """Check the folder, compute and write the report, print where it is and the verdict counts."""
    from sim.report.load import store_path
    from sim.report.write import write_report

    if args.claims:  # a bad claim file is said before the store is read
        from sim.report.claims import load_claims

        load_claims(args.claims)
    store_path(args.dir)
    check_output_dir(args.out or args.dir, "--out" if args.out else "DIR")
    path = write_report(args.dir, claims=args.claims, figures=not args.no_figures, command=command_line(args),
                        out_dir=args.out)
    print(f"wrote {path}")
    lines = path.read_text(encoding="utf-8").splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.startswith("| claim | layer |")), None)
    if start is not None:  # the verdict counts table, as in the report
        end = next((i for i in range(start, len(lines)) if not lines[i].startswith("|")), len(lines))
        print("\n".join(lines[start:end]))
    return EXIT_OK
