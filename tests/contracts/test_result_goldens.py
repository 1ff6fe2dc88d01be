"""Result JSON matches its golden: every golden case of tests/helpers/golden_results.py, re-run.

The default run covers seed 0 of every (map, planner) in one avoidance mode per dynamics (a
Latin square: every map and planner meets every mode in both dynamics) plus the hidden-style
cases (about 30 s on 2 cores); the rest, every seed and mode, is marked slow.
The comparison is golden_results.compare: statuses, reasons, event kinds and counts exactly,
numbers within what physics allows across dependency versions; ``--exact-goldens`` (or
EPSO_EXACT_GOLDENS=1) demands byte identity, for refactors that promise it.
A difference means a behaviour change: fix it, or regenerate with scripts/fixtures/make_result_goldens.py
in a commit that says which documented change it is.
"""

from __future__ import annotations

import json

import pytest
from golden_results import all_cases, compare, is_chaotic, run_case

CASES = all_cases()


def _param(case):
    return pytest.param(case, id=case.name, marks=[pytest.mark.slow] if case.slow else [])


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_result_json_matches_its_golden(case, exact_goldens: bool):
    assert case.path.is_file(), f"missing golden {case.path.name}: run scripts/fixtures/make_result_goldens.py"
    problems = compare(case, case.path.read_text(), run_case(case), exact=exact_goldens)
    if problems:
        more = f" (and {len(problems) - 5} more)" if len(problems) > 5 else ""
        pytest.fail(f"{case.name}: result differs from its golden: {'; '.join(problems[:5])}{more}")


def test_the_golden_set_covers_every_combination():
    names = {c.name for c in CASES}
    assert len([n for n in names if n.startswith("thesis-")]) == 3 * 3 * 3 * 2 * 3
    fast = [c for c in CASES if not c.slow and isinstance(c.scenario, str)]
    assert len(fast) == 9 + 9
    assert {dict(c.kwargs)["avoidance"] for c in fast} == {"yield", "thesis", "none"}
    chaotic = [c.name for c in CASES if is_chaotic(json.loads(c.path.read_text()))]
    assert "case-head-on-swap-none" in chaotic and not any("kinematic" in n for n in chaotic)
    assert len(chaotic) <= len(CASES) // 4, chaotic  # loose comparison stays the exception
    for c in CASES:
        assert c.path.is_file(), c.name


def _planted(case, mutate) -> str:
    d = json.loads(case.path.read_text())
    mutate(d)
    return json.dumps(d, separators=(",", ":")) + "\n"


@pytest.mark.parametrize("name", ["thesis-env1-mpso-s0-mujoco-yield", "thesis-env1-epso-s0-kinematic-yield"])
def test_a_tiny_numeric_change_passes_by_default_and_fails_exact(name):
    case = next(c for c in CASES if c.name == name)
    golden = case.path.read_text()

    def nudge(d):
        d["robots"][0]["executed_length_m"] *= 1 + 1e-12

    planted = _planted(case, nudge)
    assert planted != golden
    assert compare(case, golden, planted) == []
    assert compare(case, golden, planted, exact=True)


@pytest.mark.parametrize("name", ["thesis-env1-mpso-s0-mujoco-yield", "thesis-env1-epso-s0-kinematic-yield"])
def test_a_status_change_or_a_real_numeric_change_fails_both_modes(name):
    case = next(c for c in CASES if c.name == name)
    golden = case.path.read_text()

    def fail_robot(d):
        d["robots"][0]["status"] = "collision"

    def lengthen(d):
        d["robots"][0]["executed_length_m"] *= 1 + 1e-4

    for mutate in (fail_robot, lengthen):
        planted = _planted(case, mutate)
        assert compare(case, golden, planted), mutate.__name__
        assert compare(case, golden, planted, exact=True), mutate.__name__


def test_a_chaotic_case_still_fails_on_its_status_and_first_contact():
    case = next(c for c in CASES if is_chaotic(json.loads(c.path.read_text())))
    golden = case.path.read_text()

    def later_first_contact(d):
        robot = next(r for r in d["robots"] if any(e["kind"] == "contact" for e in r["events"]))
        next(e for e in robot["events"] if e["kind"] == "contact")["t"] += 0.04

    def status(d):
        d["status"] = "success" if d["status"] != "success" else "collision"

    for mutate in (later_first_contact, status):
        assert compare(case, golden, _planted(case, mutate)), mutate.__name__
