"""Result JSON stays byte-identical: every golden case of tests/golden_results.py, re-run.

The default run covers seed 0 of every (map, planner) in one avoidance mode per dynamics (a
Latin square: every map and planner meets every mode in both dynamics) plus the hidden-style
cases (about 30 s on 2 cores); the rest, every seed and mode, is marked slow.
A difference means a behaviour change: fix it, or regenerate with scripts/make_result_goldens.py
in a commit that says which documented change it is.
"""

from __future__ import annotations

import pytest
from golden_results import all_cases, run_case

CASES = all_cases()


def _param(case):
    return pytest.param(case, id=case.name, marks=[pytest.mark.slow] if case.slow else [])


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_result_json_matches_its_golden(case):
    assert case.path.is_file(), f"missing golden {case.path.name}: run scripts/make_result_goldens.py"
    expected = case.path.read_text()
    got = run_case(case)
    if got != expected:
        import json

        old, new = json.loads(expected), json.loads(got)
        diffs = [k for k in old if old.get(k) != new.get(k)] + [k for k in new if k not in old]
        pytest.fail(f"{case.name}: result JSON differs from its golden in {diffs}")


def test_the_golden_set_covers_every_combination():
    names = {c.name for c in CASES}
    assert len([n for n in names if n.startswith("thesis-")]) == 3 * 3 * 3 * 2 * 3
    fast = [c for c in CASES if not c.slow and isinstance(c.scenario, str)]
    assert len(fast) == 9 + 9
    assert {dict(c.kwargs)["avoidance"] for c in fast} == {"yield", "thesis", "none"}
    for c in CASES:
        assert c.path.is_file(), c.name
