"""``epso-sim export FORMAT SOURCE -o FILE``: a saved trial (or store) in another ecosystem's format."""

from __future__ import annotations

import argparse

from sim.cli.args import EXIT_OK, check_output_file

FORMATS = {"mcap": ".mcap"}
"""Formats of a saved trial directory and the suffix their file must have (sim.export.EXPORTERS has the code)."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export`` subcommand."""
    p = sub.add_parser(
        "export",
        help="export a saved trial (mcap for Foxglove, PlotJuggler, rerun)",
        description="Write a saved trial directory (trial --out DIR) in another format. mcap: the trial "
        "driven again from its stored paths and settings (deterministic; the final positions are "
        "compared with result.json) and written with Foxglove schemas (docs/mcap.md).",
    )
    p.add_argument("format", choices=sorted(FORMATS), help="mcap")
    p.add_argument("source", metavar="RESULT_DIR", help="a trial's --out directory (or its result.json)")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="the file to write (.mcap)")
    p.add_argument("--scenario", metavar="SCENARIO",
                   help="the trial's scenario file when result.json names one that is not built in")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check the output, then run the registered exporter."""
    from sim.export import EXPORTERS
    from sim.export.mcap_trial import read_result_dir

    out = check_output_file(args.output, "--output", (FORMATS[args.format],))
    read_result_dir(args.source)
    print(EXPORTERS.get(args.format)(args.source, out, scenario=args.scenario))
    return EXIT_OK
