"""Regenerate the result-JSON goldens in tests/golden/results/ (tests/contracts/test_result_goldens.py).

    python scripts/make_result_goldens.py [--only SUBSTRING] [--check]

The goldens are the regression net of the trial loop: any change to a result JSON (other
than wall_time_s / planning_time_s) fails the test. Regenerating them is legitimate ONLY for a
documented behaviour change (a planner, controller, avoidance or metric change that the docs
describe, or a new result field), and only in a commit whose message says so and why, e.g.
"Regenerate result goldens: result.json gains per-robot status". A refactor must not need it.

``--check`` writes nothing and exits 1 if any golden fails golden_results.compare (what the test
does, for all seeds; ``--exact`` demands byte identity, as ``pytest --exact-goldens``).
``--drift`` writes nothing and says how far each differing case moved: whether every status is
the same, and the largest absolute difference of any number in the result (with its key), so a
numerics change (a compiled kernel, a reordered sum) can be judged before regenerating.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "helpers"))

from golden_results import GOLDEN_DIR, all_cases, compare, run_case  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="only cases whose name contains this")
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    ap.add_argument("--drift", action="store_true", help="compare numerically instead of writing")
    ap.add_argument("--exact", action="store_true", help="with --check: byte identity, not the tolerances")
    args = ap.parse_args(argv)
    GOLDEN_DIR.mkdir(parents=True, exist_ok=True)
    differ = failing = 0
    cases = [c for c in all_cases() if args.only in c.name]
    for i, case in enumerate(cases, 1):
        text = run_case(case)
        old = case.path.read_text() if case.path.is_file() else None
        same = old == text
        problems = [] if old is None else compare(case, old, text, exact=args.exact)
        differ += not same
        failing += bool(problems)
        state = "same" if same else "new" if old is None else "FAILS" if problems else "within tolerance"
        note = "" if same or old is None or not args.drift else " " + drift(json.loads(old), json.loads(text))
        if problems and (args.check or args.drift):
            note += f" [{problems[0]}{f' +{len(problems) - 1}' if len(problems) > 1 else ''}]"
        print(f"[{i}/{len(cases)}] {case.name}: {state}{note}", flush=True)
        if not (args.check or args.drift) and not same:
            case.path.write_text(text)
    print(f"{differ} of {len(cases)} differ{'ed' if not (args.check or args.drift) else ''} byte-wise; "
          f"{failing} fail the comparison")
    return 1 if (args.check or args.drift) and failing else 0


def _leaves(x: Any, key: str = "") -> dict[str, Any]:
    """Flatten nested dicts and lists into {dotted.key: leaf}."""
    if isinstance(x, dict):
        return {k2: v for k, val in x.items() for k2, v in _leaves(val, f"{key}.{k}" if key else k).items()}
    if isinstance(x, list):
        return {k2: v for i, val in enumerate(x) for k2, v in _leaves(val, f"{key}[{i}]").items()}
    return {key: x}


def drift(old: dict, new: dict) -> str:
    """One line: statuses same or not, the largest numeric difference and its key, other changed keys."""
    a, b = _leaves(old), _leaves(new)
    worst, where, other = 0.0, "", []
    for k in sorted(set(a) | set(b)):
        x, y = a.get(k), b.get(k)
        if x == y:
            continue
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and not isinstance(x, bool):
            if abs(x - y) > worst:
                worst, where = abs(x - y), k
        else:
            other.append(k)
    same_status = all(a.get(k) == b.get(k) for k in set(a) | set(b) if k.endswith("status"))
    return (f"statuses {'same' if same_status else 'CHANGED'}; max |diff| {worst:.3g} at {where or '-'}"
            + (f"; changed: {', '.join(other[:5])}{' ...' if len(other) > 5 else ''}" if other else ""))


if __name__ == "__main__":
    raise SystemExit(main())
