"""Test a claim family against the store's observations, one test per claim × layer × group.

A group is what the claim's ``per`` keeps apart (scenario, robot) within one context
(avoidance, coordination, parameters, block). Replicates pair on (scenario, floor seed, seed,
robot), so paired tests run wherever the two planners share seeds. One analysis is one
parameter context and block (one reading of the thesis, one design); within it every claim,
layer and group is one family for Holm's correction, since the kinematic and physics layers
drive the planned layer's plans (docs/report.md "Verdicts"). Under a design a claim declares
``by_construction`` for, its verdict is ``by construction`` whatever the test says.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from sim.report.claims import Claim
from sim.report.kinds import FLAT_VERDICTS, safety_groups, setting_groups, trend_groups
from sim.report.observations import UNCHECKED, RobotObservation
from sim.report.stats import Rate, wilson
from sim.report.verdicts import BY_CONSTRUCTION, Comparison, MarginTests, adjust, compare, margin_tests, verdict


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
    """Holm-adjusted p of superiority by the margin (H0: Δ ≤ δ)."""
    p_worse_adj: float
    """Holm-adjusted p of inferiority beyond the margin (H0: Δ ≥ -δ)."""
    verdict: str
    note: str = ""
    """What a reader must know about the data behind the verdict (unverified plans)."""
    p_equivalent_adj: float = float("nan")
    """Holm-adjusted TOST p (within ±δ)."""
    p_superior_raw: float = float("nan")
    """Unadjusted superiority p, for the intersection-union verdict over cells."""
    design: str = "shared"
    analysis: str = "defaults"
    """The parameter context and block the family was formed in (``params / block``)."""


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


def design_of(params_label: str) -> str:
    """``independent`` when the planners drew their own swarm streams (planner.swarm_stream=own)."""
    return "independent" if 'planner.swarm_stream="own"' in params_label else "shared"


def _pending(claim: Claim, observations: Sequence[RobotObservation]) -> list[tuple]:
    """(group, comparison, reach candidate, reach baseline, fixed verdict or '') of every cell of the claim."""
    if claim.kind == "compare":
        out = []
        for g in _groups(claim, observations):
            comp = compare(_values(g.candidate, claim.metric), _values(g.baseline, claim.metric), claim.better)
            out.append((g, comp, _rate(g.candidate), _rate(g.baseline), ""))
        return out
    nan = float("nan")
    none = Comparison(0, 0, 0, nan, nan, nan, (nan, nan), "none", nan, nan, nan, nan)

    def group(key: tuple) -> _Group:
        return _Group(claim, key[0], key[1], key[2], key[3], (), ())

    if claim.kind == "trend":
        return [(group(k), comp, rate, rate, "") for k, comp, rate in trend_groups(claim, observations)]
    if claim.kind == "setting":
        return [(group(k), comp, rc, rb, "") for k, comp, rc, rb in setting_groups(claim, observations)]
    return [(group(k), replace(none, n_candidate=r.n, mean_candidate=r.p), r, r, v)
            for k, r, v in safety_groups(claim, observations)]


def evaluate(claims: Sequence[Claim], observations: Sequence[RobotObservation]) -> list[ClaimTest]:
    """Every claim × layer × group test; Holm-adjusted margin tests per analysis family; the verdicts."""
    pending = []
    for claim in claims:
        for g, comp, rc, rb, fixed in _pending(claim, observations):
            margin = claim.margin_of(comp.mean_baseline) if claim.kind != "safety" else 0.0
            pending.append((g, comp, margin, margin_tests(comp, margin), rc, rb, fixed))
    adj: dict[int, MarginTests] = {}
    for fam in {_analysis(g) for g, *_ in pending}:
        idx = [i for i, (g, *_, fixed) in enumerate(pending) if _analysis(g) == fam and not fixed]
        adj.update(zip(idx, adjust([pending[i][3] for i in idx]), strict=True))
    out = []
    for i, (g, comp, margin, raw, rc, rb, fixed) in enumerate(pending):
        a = adj.get(i, raw)
        design = design_of(g.context)
        v = fixed or verdict(comp, a, rc.p, rb.p)
        if g.claim.kind == "trend" and g.claim.expect == "flat" and not fixed:
            v = FLAT_VERDICTS.get(v, v)
        bc = g.claim.by_construction
        if bc is not None and design in bc.designs and v != "undefined":  # fewer valid plans is not geometry
            v = BY_CONSTRUCTION
        raw_sup = raw.superior if g.claim.kind != "safety" else (0.0 if v == "holds" else 1.0)
        if g.claim.expect == "flat":
            raw_sup = raw.equivalent
        out.append(ClaimTest(g.claim, g.layer, g.scenario, g.robot, g.context, rc, rb, comp, margin, a.superior,
                             a.inferior, v, _note(g.candidate + g.baseline), a.equivalent, raw_sup, design,
                             _analysis(g)))
    return out


def _analysis(g: _Group) -> str:
    """The group's analysis: its parameter context and block, without the layer-specific avoidance."""
    return "/".join(g.context.split("/")[2:])
