"""The claim kinds beyond planner-vs-planner: trends over a swept parameter, two settings of one
planner, and safety (no contact at all), each turned into the same Comparison the verdicts use.

* ``trend``: per group, ordinary least squares of the metric on the parameter's value; the effect
  is the slope times the parameter's range, with its t standard error (n - 2 degrees of freedom).
  Its improvement is the effect for ``increasing``, minus it for ``decreasing``, and the effect
  itself for ``flat`` (which holds when the equivalence test within ± the margin rejects).
* ``setting``: the planner's cells whose parameters include ``candidate_params`` against those
  that include ``baseline_params``, paired on the replicates they share (``compare``).
* ``safety``: the share of robot-runs with a contact of the metric's kind; one contact refutes a
  claim that robots "will not collide", and none holds it only with the Wilson upper bound of the
  contact rate under ``max_rate`` (so a handful of runs cannot prove safety).
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from collections.abc import Sequence

import numpy as np

from sim.report.claims import Claim
from sim.report.observations import Cell, RobotObservation
from sim.report.stats import Rate, ols_slope, t_ppf, t_sf, wilson
from sim.report.verdicts import Comparison, compare

FLAT_VERDICTS = {"trivial": "holds", "holds": "does not hold", "does not hold": "does not hold"}
"""A flat trend's verdict from the margin verdict of its effect (equivalent within ±δ holds)."""


def params_of(cell: Cell) -> dict[str, object]:
    """A cell's non-default parameters as values."""
    return {k: json.loads(v) for k, v in cell.params}


def matches(cell: Cell, want: dict) -> bool:
    """Whether the cell's parameters include every ``want`` key with an equal value."""
    have = params_of(cell)
    return all(k in have and have[k] == v for k, v in want.items())


def selected(claim: Claim, o: RobotObservation) -> bool:
    """The observation is of the claim's planner, layer, scenario and block, and matches ``where``."""
    c = o.cell
    return (c.planner == claim.candidate and c.layer in claim.in_layers()
            and not (claim.scenarios and c.scenario not in claim.scenarios)
            and not (claim.block and c.block != claim.block) and matches(c, claim.where))


def group_key(claim: Claim, o: RobotObservation, drop: set[str]) -> tuple[str, str, str, str]:
    """(layer, scenario, robot, context) with the parameters in ``drop`` left out of the context."""
    c = o.cell
    label = ", ".join(f"{k}={v}" for k, v in c.params if k not in drop) or "defaults"
    ctx = f"{c.avoidance}/{c.coordination}/{label}/{c.block or '-'}"
    return (c.layer, c.scenario if "scenario" in claim.per else "*", o.robot if "robot" in claim.per else "*", ctx)


def trend_comparison(x: np.ndarray, y: np.ndarray, expect: str) -> Comparison:
    """The effect of the parameter over its range as a Comparison (module docstring)."""
    nan = math.nan
    n = len(x)
    if n < 3 or np.ptp(x) == 0:
        return Comparison(n, n, 0, nan, nan, nan, (nan, nan), "none", nan, nan, nan, nan)
    slope, stderr = ols_slope(x, y)
    span = float(np.ptp(x))
    effect, se = slope * span, stderr * span
    sign = {"increasing": 1.0, "decreasing": -1.0, "flat": 1.0}[expect]
    delta, df = sign * effect, float(n - 2)
    if se == 0:
        return Comparison(n, n, 0, float(y.mean()), float(y.mean()), delta, (delta, delta), "exact", nan, nan,
                          0.0 if delta > 0 else 1.0, 0.0 if delta < 0 else 1.0, 0.0, math.inf)
    half = t_ppf(0.975, df) * se
    p_better = t_sf(delta / se, df)
    return Comparison(n, n, 0, float(y.mean()), float(y.mean()), delta, (delta - half, delta + half), "ols trend",
                      nan, nan, p_better, 1.0 - p_better, se, df)


def trend_groups(claim: Claim, observations: Sequence[RobotObservation]) -> list[tuple[tuple, Comparison, Rate]]:
    """Per group: the trend Comparison of the claim's metric over its parameter, and the reach rate."""
    pts: dict[tuple, list[tuple[float, float]]] = defaultdict(list)
    seen: dict[tuple, list[bool]] = defaultdict(list)
    for o in observations:
        if not selected(claim, o):
            continue
        value = params_of(o.cell).get(claim.parameter)
        if not isinstance(value, int | float) or (claim.values and float(value) not in claim.values):
            continue
        key = group_key(claim, o, {claim.parameter})
        seen[key].append(o.ok)
        if claim.metric in o.values:
            pts[key].append((float(value), o.values[claim.metric]))
    out = []
    for key in sorted(seen):
        arr = np.array(pts.get(key, []), dtype=float).reshape(-1, 2)
        out.append((key, trend_comparison(arr[:, 0], arr[:, 1], str(claim.expect)), wilson(sum(seen[key]),
                                                                                            len(seen[key]))))
    return out


def setting_groups(
    claim: Claim, observations: Sequence[RobotObservation]
) -> list[tuple[tuple, Comparison, Rate, Rate]]:
    """Per group: the candidate setting against the baseline setting of the same planner."""
    drop = set(claim.candidate_params or {}) | set(claim.baseline_params or {})
    sides: dict[tuple, dict[str, list[RobotObservation]]] = defaultdict(lambda: {"c": [], "b": []})
    for o in observations:
        if not selected(claim, o):
            continue
        for side, want in (("c", claim.candidate_params or {}), ("b", claim.baseline_params or {})):
            if matches(o.cell, want):
                sides[group_key(claim, o, drop)][side].append(o)
    out = []
    for key, v in sorted(sides.items()):
        if v["c"] and v["b"]:
            vals = [{(o.cell.scenario, o.unit, o.robot): o.values[claim.metric] for o in v[s]
                     if claim.metric in o.values} for s in ("c", "b")]
            rates = [wilson(sum(o.ok for o in v[s]), len(v[s])) for s in ("c", "b")]
            out.append((key, compare(vals[0], vals[1], claim.better), rates[0], rates[1]))
    return out


def safety_groups(claim: Claim, observations: Sequence[RobotObservation]) -> list[tuple[tuple, Rate, str]]:
    """Per group: the contact rate (robot-runs with a contact of the metric's kind) and the verdict."""
    hits: dict[tuple, list[bool]] = defaultdict(list)
    for o in observations:
        if selected(claim, o) and claim.metric in o.values:
            hits[group_key(claim, o, set())].append(o.values[claim.metric] > 0)
    out = []
    for key, v in sorted(hits.items()):
        r = wilson(sum(v), len(v))
        if r.k > 0:
            out.append((key, r, "does not hold"))
        else:
            out.append((key, r, "holds" if r.hi <= claim.max_rate else "inconclusive"))
    return out
