"""Table 4.2 from the code: epso's turn points (thesis counting) on thesis-env1 per Bezier point count.

    python scripts/studies/table_4_2.py            # rewrite the table in docs/planners.md
    python scripts/studies/table_4_2.py --check    # fail (exit 1) if the page disagrees with the code

Seeds 0-2 (the thesis ran 3), under the in-sample ``inverse-clearance`` reading and the default
reading, beside the thesis' averages. About 20 s on one core.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import has_markers, write_or_check  # noqa: E402 (scripts/studies/docblock.py)

from epso.paths import ROOT, THESIS_RESULTS
from epso.planners import plan
from epso.planners.readings import reading_params

DOC = ROOT / "docs" / "planners.md"
BEGIN, END = "<!-- table-4-2: begin -->", "<!-- table-4-2: end -->"
POINTS = (20, 50, 75, 100, 200)
SEEDS = (0, 1, 2)
READINGS = ("inverse-clearance", "default")


def turns(reading: str, points: int) -> list[list[int]]:
    """Per seed, the three robots' turn points."""
    params = {} if reading == "default" else reading_params(reading)
    return [[r.turn_points for r in plan("thesis-env1", "epso", s, bezier_points=points, **params).robots]
            for s in SEEDS]


def table() -> list[str]:
    """The page's rows: per point count, the thesis' averages, then each reading's seed 0 and mean of seeds 0-2."""
    ref = {row["points"]: row["turns"] for row in yaml.safe_load(THESIS_RESULTS.read_text())["bezier_points_study"]}
    out = ["| Bezier points | thesis (mean of 3) | " + " | ".join(
        f"{r}: seed 0 | {r}: mean seeds 0-2" for r in READINGS) + " |",
        "| ---: | --- | " + " | ".join("--- | ---" for _ in READINGS) + " |"]
    for n in POINTS:
        cells = [str(n), "/".join(map(str, ref[n]))]
        for r in READINGS:
            t = np.array(turns(r, n))
            cells += ["/".join(map(str, t[0])), "/".join(f"{x:.1f}" for x in t.mean(axis=0))]
        out.append("| " + " | ".join(cells) + " |")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="fail if docs/planners.md's table differs")
    a = ap.parse_args(argv)
    if not has_markers(DOC, BEGIN, END):
        return 2
    return write_or_check(DOC, BEGIN, END, table(), a.check, "the Table 4.2 block")


if __name__ == "__main__":
    sys.exit(main())
