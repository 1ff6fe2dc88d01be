"""Test a claim family against the store's observations, one test per claim × layer × group.

A group is what the claim's ``per`` keeps apart (scenario, robot) within one context
(avoidance, coordination, parameters, block). Replicates pair on (scenario, floor seed, seed,
robot), so paired tests run wherever the two planners share seeds. Holm's correction runs
across the whole claim family within each layer (planned, kinematic, physics).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from sim.report.claims import Claim
from sim.report.observations import UNCHECKED, RobotObservation
from sim.report.stats import Rate, wilson
from sim.report.verdicts import Comparison, compare, holm, verdict


@dataclass(frozen=True)
class ClaimTest:
    """One tested group of one claim in one layer, with its verdict."""

    claim: Claim
    layer: str
    scenario: str
    robot: str
    context: str
    reach_candidate: Rate
    reach_baseline: Rate
    comparison: Comparison
    margin: float
    p_better_adj: float
    p_worse_adj: float
    verdict: str
    note: str = ""
    """What a reader must know about the data behind the verdict (unverified plans)."""


@dataclass(frozen=True)
class _Group:
    """Observations of both planners in one group before testing."""

    claim: Claim
    layer: str
    scenario: str
    robot: str
    context: str
    candidate: tuple[RobotObservation, ...]
    baseline: tuple[RobotObservation, ...]


def _groups(claim: Claim, observations: Sequence[RobotObservation]) -> list[_Group]:
    """Split the claim's two planners' observations into its test groups."""
    buckets: dict[tuple, dict[str, list[RobotObservation]]] = defaultdict(lambda: {"c": [], "b": []})
    for o in observations:
        cell = o.cell
        if cell.layer not in claim.in_layers() or cell.planner not in (claim.candidate, claim.baseline):
            continue
        if (claim.scenarios and cell.scenario not in claim.scenarios) or (claim.block and cell.block != claim.block):
            continue
        scen = cell.scenario if "scenario" in claim.per else "*"
        robot = o.robot if "robot" in claim.per else "*"
        ctx = f"{cell.avoidance}/{cell.coordination}/{cell.params_label()}/{cell.block or '-'}"
        key = (cell.layer, scen, robot, ctx)
        buckets[key]["c" if cell.planner == claim.candidate else "b"].append(o)
    return [
        _Group(claim, k[0], k[1], k[2], k[3], tuple(v["c"]), tuple(v["b"]))
        for k, v in sorted(buckets.items()) if v["c"] and v["b"]
    ]


def _values(obs: Iterable[RobotObservation], metric: str) -> dict[tuple, float]:
    """Metric values keyed by replicate (scenario, unit, robot) for pairing."""
    return {(o.cell.scenario, o.unit, o.robot): o.values[metric] for o in obs if metric in o.values}


def _rate(obs: Sequence[RobotObservation]) -> Rate:
    """Share of observations that count as successes in their layer."""
    return wilson(sum(o.ok for o in obs), len(obs))


def _note(obs: Sequence[RobotObservation]) -> str:
    """A warning when some plans of the group could not be checked (results without plan records)."""
    k = sum(o.flag == UNCHECKED for o in obs)
    return f"{k} of {len(obs)} plans unverified ({UNCHECKED}): colliding plans may be counted" if k else ""


def evaluate(claims: Sequence[Claim], observations: Sequence[RobotObservation]) -> list[ClaimTest]:
    """Every claim × layer × group test with Holm-adjusted p-values (per layer) and its verdict."""
    pending = []
    for claim in claims:
        for g in _groups(claim, observations):
            comp = compare(_values(g.candidate, claim.metric), _values(g.baseline, claim.metric), claim.better)
            pending.append((g, comp, _rate(g.candidate), _rate(g.baseline)))
    adj: dict[int, tuple[float, float]] = {}
    for layer in {g.layer for g, *_ in pending}:
        idx = [i for i, (g, *_) in enumerate(pending) if g.layer == layer]
        better = holm([pending[i][1].p_better for i in idx])
        worse = holm([pending[i][1].p_worse for i in idx])
        adj.update({i: (b, w) for i, b, w in zip(idx, better, worse, strict=True)})
    out = []
    for i, (g, comp, rc, rb) in enumerate(pending):
        margin = g.claim.margin_of(comp.mean_baseline)
        pb, pw = adj[i]
        v = verdict(comp, pb, pw, margin, rc.p, rb.p)
        out.append(ClaimTest(g.claim, g.layer, g.scenario, g.robot, g.context, rc, rb, comp, margin, pb, pw, v,
                             _note(g.candidate + g.baseline)))
    return out
