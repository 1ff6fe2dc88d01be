"""Regenerate the result-JSON goldens in tests/golden/results/ (tests/test_result_goldens.py).

    python scripts/make_result_goldens.py [--only SUBSTRING] [--check]

The goldens are the regression net of the trial loop: any change to a result JSON (other
than wall_time_s / planning_time_s) fails the test. Regenerating them is legitimate ONLY for a
documented behaviour change (a planner, controller, avoidance or metric change that the docs
describe, or a new result field), and only in a commit whose message says so and why, e.g.
"Regenerate result goldens: result.json gains per-robot status". A refactor must not need it.

``--check`` writes nothing and exits 1 if any golden differs (what the test does, for all seeds).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from golden_results import GOLDEN_DIR, all_cases, run_case  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="only cases whose name contains this")
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args(argv)
    GOLDEN_DIR.mkdir(parents=True, exist_ok=True)
    differ = 0
    cases = [c for c in all_cases() if args.only in c.name]
    for i, case in enumerate(cases, 1):
        text = run_case(case)
        old = case.path.read_text() if case.path.is_file() else None
        same = old == text
        differ += not same
        print(f"[{i}/{len(cases)}] {case.name}: {'same' if same else 'DIFFERS' if old else 'new'}", flush=True)
        if not args.check and not same:
            case.path.write_text(text)
    print(f"{differ} of {len(cases)} differ{'ed' if not args.check else ''}")
    return 1 if args.check and differ else 0


if __name__ == "__main__":
    raise SystemExit(main())
