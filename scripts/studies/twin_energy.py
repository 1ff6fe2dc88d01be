"""Twin vs MuJoCo wheel energy on the thesis maps: the figures of docs/trials.md "Energy".

    python scripts/studies/twin_energy.py [thesis-env1 thesis-env2 thesis-env3]   # rewrite the block
    python scripts/studies/twin_energy.py --check [MAP ...]   # fail (exit 1) if the page disagrees

For mpso and epso, plan seed 0, yield avoidance: each robot's ``energy_j`` under the kinematic
twin (drive model) and under MuJoCo, and their ratio, one line per map and planner between the
``twin-energy`` markers of docs/trials.md. Given maps, only their lines are made (and checked or
replaced). About 30 s of CPU per map.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import has_markers, write_or_check_rows  # noqa: E402 (scripts/studies/docblock.py)

from epso.paths import ROOT
from epso.planners import plan
from sim.trial import run_settings, run_trial

DOC = ROOT / "docs" / "trials.md"
BEGIN, END = "<!-- twin-energy: begin -->", "<!-- twin-energy: end -->"
MAPS = ("thesis-env1", "thesis-env2", "thesis-env3")
PLANNERS = ("mpso", "epso")


def line(env: str, planner: str) -> str:
    """One map and planner: both backends' energies per robot (J) and the twin / MuJoCo ratios."""
    p = plan(env, planner, 0)
    twin, physics = (run_trial(env, planner, 0, settings=run_settings(dynamics=d), plan=p)
                     for d in ("kinematic", "mujoco"))
    ratios = [k.energy_j / m.energy_j for k, m in zip(twin.robots, physics.robots, strict=True)]
    return (f"- {env} {planner}: twin {[round(r.energy_j) for r in twin.robots]} J, "
            f"MuJoCo {[round(r.energy_j) for r in physics.robots]} J, ratio {' '.join(f'{x:.2f}' for x in ratios)}")


def main(argv: list[str] | None = None) -> int:
    """Make the lines of the maps asked for, then rewrite or check them on the page."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("maps", nargs="*", help="scenario names (default: the three thesis maps)")
    ap.add_argument("--check", action="store_true", help="fail if docs/trials.md's lines differ")
    a = ap.parse_args(argv)
    if not has_markers(DOC, BEGIN, END):
        return 2
    maps = a.maps or list(MAPS)
    lines = [line(env, planner) for env in maps for planner in PLANNERS]
    return write_or_check_rows(DOC, BEGIN, END, [], lines, a.check, "the twin-energy block",
                               key=lambda r: r.partition(":")[0], complete=tuple(maps) == MAPS)


if __name__ == "__main__":
    sys.exit(main())
