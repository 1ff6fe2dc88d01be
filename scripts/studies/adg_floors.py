"""Our own priority plans executed by the ADG on the generated 8-robot warehouse floors (issue 25).

    python scripts/studies/adg_floors.py [--floors 0 1 ...] [--dynamics mujoco] [--workers 2]
    python scripts/studies/adg_floors.py --write        # rewrite the table in docs/mapf.md
    python scripts/studies/adg_floors.py --check        # exit 1 if a robot touched another, or the page differs

Each floor is ``generate("warehouse", floor, robots=8)`` planned by ``epso-safe`` with
``--coordination priority`` and no reactive avoidance, executed with ``--execution adg``: robots
wait for the robots scheduled before them, not for a clock. One row per floor: status, robot and
shelf contact events, makespan (measured: ``--check`` compares every cell but it). The suite
runs the same 15 floors (tests/sim/trial/test_coordination_trials.py) and checks them against the
page; about 6 s of CPU a floor under MuJoCo.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docblock import add_doc_flags, cells, has_markers, same_but, write_or_check_rows  # noqa: E402 (scripts/studies/docblock.py)

DOC = Path(__file__).resolve().parents[2] / "docs" / "mapf.md"
BEGIN, END = "<!-- adg-floors: begin -->", "<!-- adg-floors: end -->"
HEADER = ["| floor | status | robot contacts | shelf contacts | makespan (s) |", "| --- | --- | --- | --- | --- |"]
FLOORS = tuple(range(15))


@dataclass(frozen=True)
class Floor:
    """One floor's trial, as the table shows it."""

    floor: int
    status: str
    robot_contacts: int
    shelf_contacts: int
    makespan_s: float | None
    mode: str


def run_floor(floor: int, dynamics: str = "mujoco") -> Floor:
    """Plan one generated floor with priority coordination and execute it with the ADG."""
    from epso.generate import generate
    from sim.trial import run_settings, run_trial

    r = run_trial(generate("warehouse", floor, robots=8), "epso-safe", 0,
                  settings=run_settings(dynamics=dynamics, avoidance="none", coordination="priority",
                                        execution="adg"))
    return Floor(floor, r.status, sum(x.robot_contacts for x in r.robots), sum(x.shelf_contacts for x in r.robots),
                 r.makespan_s, r.parameters["execution"]["mode"])


def row(f: Floor) -> str:
    """The floor's markdown row."""
    span = "-" if f.makespan_s is None else f"{f.makespan_s:.1f}"
    return f"| {f.floor} | {f.status} | {f.robot_contacts} | {f.shelf_contacts} | {span} |"


def head(dynamics: str) -> list[str]:
    """The table's first lines: what was run."""
    return [f"planner epso-safe, coordination priority, execution adg, dynamics {dynamics}, seed 0", "", *HEADER]


def write_or_check_page(floors: list[Floor], check: bool = True) -> int:
    """Check (or rewrite) docs/mapf.md's MuJoCo rows for ``floors``: every cell but the makespan; 0 when they agree."""
    return write_or_check_rows(DOC, BEGIN, END, head("mujoco"), [row(f) for f in floors], check,
                               "the ADG floor table", key=lambda r: cells(r)[0], same=same_but((4,)),
                               complete={f.floor for f in floors} == set(FLOORS))


def main(argv: list[str] | None = None) -> int:
    """Run the floors on a process pool, print (or write, or check) the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--floors", type=int, nargs="+", default=list(FLOORS))
    ap.add_argument("--dynamics", default="mujoco", choices=["mujoco", "kinematic"])
    ap.add_argument("--workers", type=int, default=2)
    add_doc_flags(ap, "docs/mapf.md", " or a robot touched another")
    a = ap.parse_args(argv)
    if (a.write or a.check) and not has_markers(DOC, BEGIN, END):
        return 2
    if (a.write or a.check) and a.dynamics != "mujoco":
        print("error: --dynamics: the page's table is MuJoCo's; --write and --check need mujoco", file=sys.stderr)
        return 2
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        floors = list(pool.map(run_floor, a.floors, [a.dynamics] * len(a.floors)))
    made = [row(f) for f in floors]
    touched = [f.floor for f in floors if f.robot_contacts or f.mode != "adg"]
    if touched:
        print(f"error: floors {touched}: robot contacts under the ADG", file=sys.stderr)
    if a.write or a.check:
        code = write_or_check_page(floors, check=a.check)
        return code or (1 if touched and a.check else 0)
    print("\n".join(head(a.dynamics) + made))
    return 1 if touched else 0


if __name__ == "__main__":
    raise SystemExit(main())
