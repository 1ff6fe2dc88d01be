"""Summarise the unseen-floor benchmark (models/sweeps/generalisation.yaml) from its results store.

Prints, per block and planner, the table of docs/generate.md: success rate with a 95 % Wilson
interval, the spread of planned length across floors against across planner seeds (the issue's
test that generated floors are real replicates), and the other statuses. Planned length per
trial is the mean over its robots.

    python scripts/studies/generalisation_summary.py runs/generalisation            # print
    python scripts/studies/generalisation_summary.py runs/generalisation --write    # rewrite the page's table
    python scripts/studies/generalisation_summary.py runs/generalisation --check    # fail if it disagrees

``--write`` and ``--check`` work on the block between the ``generalisation-table`` markers of
docs/generate.md, rows matched by block and planner: the check says whether the page is the
summary of that store under this code (the store itself is not in the repository).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections import Counter, defaultdict
from pathlib import Path

from sim.report.stats import wilson
from sim.sweep.store import StoredTrial, read_trials

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import add_doc_flags, cells, has_markers, write_or_check_rows  # noqa: E402 (scripts/studies/docblock.py)

DOC = Path(__file__).resolve().parents[2] / "docs" / "generate.md"
BEGIN, END = "<!-- generalisation-table: begin -->", "<!-- generalisation-table: end -->"
HEADER = ["| block | planner | success | 95 % CI | sd across floors | sd across seeds | other statuses |",
          "| --- | --- | --- | --- | --- | --- | --- |"]


def trial_length(result: dict) -> float | None:
    """Mean planned length over the trial's robots (None without a result)."""
    robots = (result or {}).get("robots") or []
    # the path each robot tracks: epso's smoothed curve where there is one, not mpso's shared polyline
    lengths = [r["smoothed_length_m"] if r.get("smoothed_length_m") is not None else r["planned_length_m"]
               for r in robots if r.get("planned_length_m") is not None]
    return statistics.fmean(lengths) if lengths else None


def row(block: str, planner: str, ts: list[StoredTrial]) -> str:
    """One table row: success and its interval, length spread across floors and seeds, other statuses."""
    ok = sum(t.status == "success" for t in ts)
    ci = wilson(ok, len(ts))  # the report's Wilson interval (scipy's binomtest, to the bit)
    by_floor: dict[int, dict[int, float]] = defaultdict(dict)
    for t in ts:
        length = trial_length(t.result)
        if length is not None:
            by_floor[t.spec["floor_seed"]][t.spec["seed"]] = length
    seed0 = [v[0] for v in by_floor.values() if 0 in v]
    across_floors = statistics.stdev(seed0) if len(seed0) > 1 else float("nan")
    pairs = [statistics.stdev(v.values()) for v in by_floor.values() if len(v) > 1]
    across_seeds = statistics.fmean(pairs) if pairs else float("nan")
    others = Counter(t.status for t in ts if t.status != "success")
    other = ", ".join(f"{k} {v}" for k, v in sorted(others.items(), key=lambda kv: (-kv[1], kv[0]))) or "-"
    return (f"| {block} | {planner} | {ok / len(ts):.2f} | [{ci.lo:.2f}, {ci.hi:.2f}] | "
            f"{across_floors:.2f} m | {across_seeds:.2f} m | {other} |")


def main(argv: list[str] | None = None) -> int:
    """Read the store; print the table, or rewrite or check the page's."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", help="sweep output directory (DIR/results.sqlite)")
    add_doc_flags(parser, "docs/generate.md")
    args = parser.parse_args(argv)
    if (args.write or args.check) and not has_markers(DOC, BEGIN, END):
        return 2
    trials = read_trials(args.dir)
    cells_of: dict[tuple[str, str], list[StoredTrial]] = defaultdict(list)
    for t in trials:  # rows in the store's order of first appearance
        cells_of[(t.spec["block"], t.spec["planner"])].append(t)
    wall = max(t.finished_at for t in trials) - min(t.started_at for t in trials)
    print(f"{len(trials)} trials, first start to last finish {wall / 60:.1f} min", file=sys.stderr)
    made = [row(block, planner, ts) for (block, planner), ts in cells_of.items()]
    if args.write or args.check:
        return write_or_check_rows(DOC, BEGIN, END, HEADER, made, args.check, "the generalisation table",
                                   key=lambda r: " | ".join(cells(r)[:2]))
    print("\n".join(HEADER + made))
    return 0


if __name__ == "__main__":
    sys.exit(main())
