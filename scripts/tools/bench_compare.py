"""`epso-sim bench` of an earlier commit and of this tree, back to back on the same machine, side by side.

    python scripts/tools/bench_compare.py BEFORE_REV [--rounds 2] [--quick] [--json FILE]

Checks BEFORE_REV out into a temporary git worktree and runs `python -m sim.cli bench --json`
there and here, alternating for ``--rounds`` rounds so that background load hits both alike;
each figure is the median over the rounds. The table shows every figure's value and ratio to
its own in-run baseline before and after, the goal, and whether it is met after. The
worktree is removed again. (Issue 12 asks for the bench before and after in one call.)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SECTIONS = ("planning", "physics", "trial", "recording", "speed")


def run_bench(tree: Path, quick: bool) -> dict:
    """One `bench --json` in ``tree`` (its own code on PYTHONPATH)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    cmd = [sys.executable, "-m", "sim.cli", "bench", "--json", *(["--quick"] if quick else [])]
    out = subprocess.run(cmd, cwd=tree, env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def figures(report: dict) -> dict[tuple[str, str], dict]:
    """{(section, figure name): figure} of one report."""
    return {(s, f["name"]): f for s in SECTIONS if s in report for f in report[s]["figures"]}


def median_figures(reports: list[dict]) -> dict[tuple[str, str], dict]:
    """Per figure, the median value and ratio over the rounds (goal and unit from the first)."""
    per = [figures(r) for r in reports]
    out = {}
    for key, first in per[0].items():
        rows = [p[key] for p in per if key in p]
        out[key] = {**first, "value": statistics.median(r["value"] for r in rows),
                    "ratio": statistics.median(r["ratio"] for r in rows)}
    return out


def met(f: dict) -> str:
    """'met' / 'NOT MET' / '' from the figure's goal text (">= x" or "<= x")."""
    goal = f.get("goal") or ""
    if not goal:
        return ""
    op, x = goal.split()
    ok = f["ratio"] >= float(x) if op == ">=" else f["ratio"] <= float(x)
    return "met" if ok else "NOT MET"


def table(before: dict, after: dict) -> str:
    """The side-by-side table, one line per figure in the after-report's order."""
    lines = [f"{'figure':34} {'before':>12} {'ratio':>7}   {'after':>12} {'ratio':>7}  {'goal':>7}  met (after)"]
    section = ""
    for (sec, name), f in after.items():
        if sec != section:
            section = sec
            lines.append(sec)
        b = before.get((sec, name))
        bv = f"{b['value']:12.4g} {b['ratio']:7.3f}" if b else f"{'-':>12} {'-':>7}"
        lines.append(f"  {name:32} {bv}   {f['value']:12.4g} {f['ratio']:7.3f}  {f.get('goal') or '':>7}  {met(f)}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", help="git revision to compare against (e.g. a commit before the change)")
    ap.add_argument("--rounds", type=int, default=2, help="alternating rounds of both benches (default 2)")
    ap.add_argument("--quick", action="store_true", help="bench --quick (about 15 s each)")
    ap.add_argument("--json", type=Path, help="also write both sets of reports here")
    args = ap.parse_args(argv)
    known = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", "-q", f"{args.before}^{{commit}}"],
                           capture_output=True, text=True)
    if known.returncode != 0:
        print(f"error: {args.before}: before: not a commit of this repository", file=sys.stderr)
        return 2
    if args.rounds < 1:
        print(f"error: --rounds: must be at least 1 (got {args.rounds})", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="bench-before-") as tmp:
        tree = Path(tmp) / "tree"
        git = ["git", "-C", str(ROOT), "worktree"]
        subprocess.run([*git, "add", "--detach", "-q", str(tree), args.before], check=True)
        try:
            before, after = [], []
            for i in range(args.rounds):
                print(f"round {i + 1}/{args.rounds}: before ({args.before}) ...", file=sys.stderr, flush=True)
                before.append(run_bench(tree, args.quick))
                print(f"round {i + 1}/{args.rounds}: after (this tree) ...", file=sys.stderr, flush=True)
                after.append(run_bench(ROOT, args.quick))
        finally:
            subprocess.run([*git, "remove", "--force", str(tree)], check=False)
    if args.json:
        args.json.write_text(json.dumps({"before": before, "after": after}, indent=1))
    print(f"bench before = {args.before}, after = this tree; medians of {args.rounds} alternating rounds")
    print(table(median_figures(before), median_figures(after)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
