"""The verdict rules on planted stores: an identical planner never holds, a planner better by less
than the margin never holds, superiority needs its one-sided bound to clear the margin, the
shared-waypoint length claim is "by construction" and the independent design's is not, and a
claim over every cell gets one intersection-union verdict."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from report_store import relabel, spec, write_store

from epso.planners import plan
from sim.report.write import build_report
from sim.trial.result import planned_result

SEEDS = (0, 1, 2)
SCALES = {0: 0.80, 1: 0.83, 2: 0.78}
"""The planted 'better' planner: mpso's plans shrunk by 17-22 % (mean 19.7 %), a different factor per seed."""
OWN = {"planner.swarm_stream": "own"}


def _plan_rows(params: dict) -> list:
    """Plan-only rows of mpso and epso on thesis-env1, seeds 0-2, with the given planner parameters."""
    rows = []
    for planner in ("mpso", "epso"):
        for seed in SEEDS:
            s = {**spec("thesis-env1", planner, seed, dynamics="plan", params=params)}
            kw = {k.partition(".")[2]: v for k, v in params.items()}
            r = planned_result(plan("thesis-env1", planner, seed, **kw))
            rows.append((s, r["status"], r))
    return rows


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Shared-design and independent-design plans, plus planted 'twin' and 'better' copies of mpso's."""
    rows = _plan_rows({}) + _plan_rows(OWN)
    for s, _, r in list(rows):
        if s["planner"] == "mpso" and not s["params"]:
            for name, res in (("twin", relabel(r, "twin")), ("better", relabel(r, "better", SCALES[s["seed"]]))):
                rows.append(({**s, "planner": name}, res["status"], res))
    return write_store(tmp_path_factory.mktemp("verdicts") / "study", rows)


def _claims(tmp_path: Path, claims: list[dict]) -> Path:
    p = tmp_path / "claims.yaml"
    p.write_text(yaml.safe_dump(claims))
    return p


def _claim(cid: str, candidate: str, relative: float, **extra: object) -> dict:
    return {"id": cid, "candidate": candidate, "baseline": "mpso", "metric": "planned_length_m", "better": "lower",
            "margin": {"relative": relative, "reason": "test"}, **extra}


def _verdicts(d, cid: str, design: str = "shared") -> dict[str, str]:  # noqa: ANN001
    return {t.robot: t.verdict for t in d.claim_tests if t.claim.id == cid and t.design == design}


def test_identical_planner_never_holds(store: Path, tmp_path: Path) -> None:
    d = build_report(store, claims=_claims(tmp_path, [_claim("twin", "twin", 0.01)]))
    assert set(_verdicts(d, "twin").values()) == {"trivial"}  # equal within the margin, shown exactly


def test_better_by_less_than_the_margin_never_holds(store: Path, tmp_path: Path) -> None:
    claims = [_claim("clear", "better", 0.01), _claim("under", "better", 0.25), _claim("edge", "better", 0.18)]
    d = build_report(store, claims=_claims(tmp_path, claims))
    assert set(_verdicts(d, "clear").values()) == {"holds"}
    assert "holds" not in _verdicts(d, "under").values()  # 17-22 % better, 25 % margin
    edge = [t for t in d.claim_tests if t.claim.id == "edge"]
    # the mean improvement (19.7 %) is above the 18 % margin, but the one-sided bound is not: not holds
    assert all(t.comparison.delta > t.margin for t in edge)
    assert "holds" not in {t.verdict for t in edge}


def test_shared_waypoint_length_claim_is_by_construction(store: Path, tmp_path: Path) -> None:
    bc = {"by_construction": {"designs": ["shared"], "reason": "a Bezier curve is never longer than its polygon"}}
    d = build_report(store, claims=_claims(tmp_path, [_claim("shorter", "epso", 0.01, **bc)]))
    shared, independent = _verdicts(d, "shorter"), _verdicts(d, "shorter", "independent")
    # by construction wherever epso's plans are valid as often as mpso's (a corner-cutting curve that
    # collides is not a valid plan: that cell is undefined, which geometry does not excuse)
    assert set(shared.values()) <= {"by construction", "undefined"} and "by construction" in shared.values()
    assert set(independent) == {"robot1", "robot2", "robot3"}
    assert "by construction" not in independent.values()  # its own swarm: an empirical question
    for t in d.claim_tests:  # and under the shared design it really is: epso never longer than mpso
        if t.design == "shared" and t.comparison.n_pairs:
            assert t.comparison.delta >= 0


def test_overall_verdict_is_the_intersection_of_every_cell(store: Path, tmp_path: Path) -> None:
    from sim.report.tables import overall_table

    claims = [_claim("clear", "better", 0.01), _claim("edge", "better", 0.18)]
    d = build_report(store, claims=_claims(tmp_path, claims))
    header, rows = overall_table(d.claim_tests)
    by = {r[0]: r[1:-1] for r in rows}
    assert [v for v in by["clear"] if v != "–"] == ["holds"]
    assert all(v.startswith("not shown") for v in by["edge"] if v != "–")
    assert len(header) == 2 + len({t.analysis for t in d.claim_tests})
