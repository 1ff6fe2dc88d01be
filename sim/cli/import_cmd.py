"""``epso-sim import movingai``: a MovingAI MAPF benchmark map (and its tasks) as scenario YAML."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from epso.errors import InputError
from sim.cli.args import EXIT_OK, check_output_file, positive_float

SOURCES = ("movingai",)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``import`` subcommand."""
    p = sub.add_parser(
        "import",
        help="import a MovingAI MAPF benchmark map and scenario as scenario YAML",
        description="Read a MovingAI .map (and the first N tasks of a .scen) and write ordinary scenario YAML: "
        "blocked cells merged into few boxes, one robot per task at its cell centre, the robot scaled to the "
        "cell, the cell size kept as planner.grid_cell_m (docs/mapf.md).",
    )
    p.add_argument("source", choices=SOURCES, help="the benchmark format: movingai")
    p.add_argument("map", metavar="MAP.map", help="the MovingAI map file")
    p.add_argument("--scen", metavar="FILE.scen", help="the MovingAI scenario file (the robots' tasks; required)")
    p.add_argument("--agents", type=int, default=None, metavar="N", help="the first N tasks (default: all)")
    p.add_argument("--cell-size", type=positive_float, default=1.0, metavar="M", help="cell size in metres (default 1)")
    p.add_argument("--name", default=None, help="scenario name (default: from the map file)")
    p.add_argument("-o", "--out", required=True, metavar="FLOOR.yaml", help="output scenario file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check the output, import, write atomically (temp file, fsync, rename), summarise."""
    from epso.mapf.movingai import movingai_scenario
    from epso.scenario import dump_scenario, scenario_summary

    out = check_output_file(args.out, "-o", (".yaml", ".yml"))
    scen = Path(args.scen) if args.scen else None
    scenario = movingai_scenario(Path(args.map), scen, args.agents, args.cell_size, args.name)
    cmd = f"epso-sim import movingai {Path(args.map).name}" + (f" --scen {scen.name}" if scen else "") + (
        f" --agents {args.agents}" if args.agents else "") + f" --cell-size {args.cell_size:g}"
    header = (f"imported by: {cmd}\nMap from the MovingAI MAPF benchmark (Sturtevant, 'Benchmarks for Grid-Based "
              f"Pathfinding', 2012; movingai.com/benchmarks/mapf, ODC-By: keep this attribution)")
    text = dump_scenario(scenario, header)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, out)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(f"-o: {out}: cannot write ({exc.strerror})") from None
    print(scenario_summary(scenario))
    print(f"wrote {out} ({len(scenario.obstacles)} boxes)")
    return EXIT_OK
