"""Issue 25's closing table from finished MAPF trials: one row per run directory.

    python scripts/studies/mapf_table.py RUN_DIR [RUN_DIR ...] [--check TABLE.md]

Each RUN_DIR holds the ``result.json`` of ``epso-sim trial ... --out RUN_DIR`` and, optionally beside it,
``RUN_DIR.time``: what ``/usr/bin/time -v -o RUN_DIR.time epso-sim trial ...`` wrote (the whole command's
CPU, user + system, and its peak RSS; without it those cells are "-"). Columns: instance, agents, plan,
execution (and delays), the plan's own cost (sum of costs and makespan in steps), the simulated makespan
and sum of costs (s), robots home, robot/shelf contact events, the trial's wall time (result.json: plan,
set-up and loop, numba compiling left out), the command's CPU and peak RSS. ``--check TABLE.md``: exit 1
when a row differs from the same instance/agents/plan/execution row of an earlier table in a cell that is
not measured (wall, CPU and RSS are skipped), e.g. a rerun against the issue's closing note.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path


def gnu_time(path: Path) -> tuple[float | None, float | None]:
    """CPU seconds (user + system) and peak RSS in GB from a ``/usr/bin/time -v`` report, or Nones."""
    if not path.is_file():
        return None, None
    text = path.read_text()

    def field(name: str) -> float | None:
        m = re.search(rf"{re.escape(name)}: ([0-9.]+)", text)
        return float(m.group(1)) if m else None

    user, system, rss = field("User time (seconds)"), field("System time (seconds)"), field(
        "Maximum resident set size (kbytes)")
    cpu = None if user is None or system is None else user + system
    return cpu, None if rss is None else rss / 1024 ** 2


def row(run: Path) -> str:
    """One markdown table row for a run directory."""
    d = json.loads((run / "result.json").read_text())
    ex = d.get("execution") or {}
    robots = d["robots"]
    cpu, rss = gnu_time(run.with_name(run.name + ".time"))

    def num(v: float | None, fmt: str) -> str:
        return "-" if v is None else format(v, fmt)

    run_ex = d["parameters"].get("execution") or {}
    delays = run_ex.get("delays")
    mode = run_ex.get("mode", "-") + (f", delays {delays[0]:g},{delays[1]:g}" if delays and delays[0] > 0 else "")
    cells = [d["scenario"], str(len(robots)), d["planner"], mode,
             f"{ex.get('plan_cost_steps', '-')} / {ex.get('plan_makespan_steps', '-')}",
             num(ex.get("makespan_s"), ".1f"), num(ex.get("sum_of_costs_s"), ".0f"),
             f"{ex.get('goals_reached', '-')}/{len(robots)}",
             f"{sum(r['robot_contacts'] for r in robots)}/{sum(r['shelf_contacts'] for r in robots)}",
             d["status"], num(d.get("wall_time_s"), ".0f"), num(cpu, ".0f"), num(rss, ".2f")]
    return "| " + " | ".join(cells) + " |"


HEADER = ("| instance | agents | plan | execution | plan cost / makespan (steps) | makespan (s) "
          "| sum of costs (s) | home | contacts robot/shelf | status | wall (s) | CPU (s) | peak RSS (GB) |\n"
          "| --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: |")


MEASURED = 3
"""The last cells of a row (wall, CPU, peak RSS) differ from run to run: --check skips them."""


def cells(line: str) -> list[str]:
    """The cells of a markdown table row."""
    return [c.strip() for c in line.strip().strip("|").split("|")]


def check(rows: list[str], table: Path) -> int:
    """0 when each row's unmeasured cells equal those of the earlier table's row with the same key; else 1."""
    if not table.is_file():
        print(f"error: {table}: --check: no such file", file=sys.stderr)
        return 2
    earlier = {tuple(c[:4]): c for c in map(cells, table.read_text().splitlines()) if len(c) == len(cells(rows[0]))}
    bad = 0
    for r in map(cells, rows):
        old = earlier.get(tuple(r[:4]))
        if old is None or old[:-MEASURED] != r[:-MEASURED]:
            print(f"differs: {' | '.join(r[:4])}: {old and ' | '.join(old[4:-MEASURED])} -> "
                  f"{' | '.join(r[4:-MEASURED])}", file=sys.stderr)
            bad = 1
    return bad


def main(argv: list[str] | None = None) -> int:
    """Print the table of the given run directories (or check it against an earlier one)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="directories holding result.json")
    ap.add_argument("--check", type=Path, metavar="TABLE.md",
                    help="compare with an earlier table (not its measured cells)")
    args = ap.parse_args(argv)
    missing = [r for r in args.runs if not (r / "result.json").is_file()]
    if missing:
        print(f"error: {missing[0]}: result.json: missing", file=sys.stderr)
        return 2
    rows = [row(r) for r in args.runs]
    if args.check is not None:
        return check(rows, args.check)
    print(HEADER)
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
