"""Hypothesis tests and verdicts: Welch and paired t-tests, Holm correction, equivalence margin.

``compare`` tests "candidate better than baseline" on two samples keyed by replicate (paired
on the keys they share when there are at least two, Welch otherwise; both are reported).
``holm`` adjusts a family's one-sided p-values. ``verdict`` turns a comparison, its adjusted
p-values, the margin and the reach rates into holds / trivial / inconclusive / does not hold /
undefined, in that order of precedence described on ``verdict``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from sim.report.stats import FLAT_TOL

ALPHA = 0.05
VERDICTS = ("holds", "trivial", "inconclusive", "does not hold", "undefined")


@dataclass(frozen=True)
class Comparison:
    """Candidate vs baseline on one metric; ``delta`` > 0 means the candidate is better."""

    n_candidate: int
    n_baseline: int
    n_pairs: int
    mean_candidate: float
    mean_baseline: float
    delta: float
    ci: tuple[float, float]
    test: str
    """``paired``, ``welch``, ``exact`` (no spread: the difference is the same every time) or ``none``."""
    p_welch: float
    p_paired: float
    p_better: float
    p_worse: float


def _one_sided(res, sign: float) -> tuple[float, float]:  # noqa: ANN001
    """One-sided p-values (better, worse) from a two-sided t-test result on candidate - baseline."""
    t, df = float(res.statistic), float(res.df)
    if not math.isfinite(t):
        return math.nan, math.nan
    t_imp = sign * t  # t of the improvement
    return float(stats.t.sf(t_imp, df)), float(stats.t.cdf(t_imp, df))


def _exact(delta: float, scale: float) -> tuple[float, float, float]:
    """A difference without spread: (delta, p better, p worse); certain in its direction, and
    zero (no direction) when it is within 1e-6 of the values' scale, like the spread test."""
    if abs(delta) <= FLAT_TOL * max(1.0, scale):
        return 0.0, 1.0, 1.0
    return delta, (0.0 if delta > 0 else 1.0), (0.0 if delta < 0 else 1.0)


def compare(
    candidate: Mapping[Hashable, float], baseline: Mapping[Hashable, float], better: str
) -> Comparison:
    """Test whether the candidate's values are better (``lower`` or ``higher``) than the baseline's."""
    sign = -1.0 if better == "lower" else 1.0
    c, b = np.array(list(candidate.values()), float), np.array(list(baseline.values()), float)
    shared = [k for k in candidate if k in baseline]
    nan = math.nan
    if c.size == 0 or b.size == 0:
        return Comparison(c.size, b.size, len(shared), nan, nan, nan, (nan, nan), "none", nan, nan, nan, nan)
    mc, mb = float(c.mean()), float(b.mean())
    delta = sign * (mc - mb)
    p_welch = p_paired = nan
    test, ci, pb, pw = "none", (nan, nan), nan, nan
    if c.size >= 2 and b.size >= 2:
        if _flat(c) and _flat(b):
            delta, pb, pw = _exact(delta, max(abs(mc), abs(mb)))
            test, ci = "exact", (delta, delta)
        else:
            with warnings.catch_warnings():  # a constant group warns of cancellation; its variance is 0
                warnings.simplefilter("ignore", RuntimeWarning)
                res = stats.ttest_ind(c, b, equal_var=False)
            pb, pw = _one_sided(res, sign)
            lo, hi = res.confidence_interval(0.95)
            test, ci, p_welch = "welch", _signed(lo, hi, sign), pb
    if len(shared) >= 2:
        d = np.array([candidate[k] - baseline[k] for k in shared])
        dm = sign * float(d.mean())
        if _flat(d, scale=max(abs(mc), abs(mb))):
            delta, pb, pw = _exact(dm, max(abs(mc), abs(mb)))
            test, ci = "exact", (delta, delta)
        else:
            res = stats.ttest_rel([candidate[k] for k in shared], [baseline[k] for k in shared])
            pb, pw = _one_sided(res, sign)
            lo, hi = res.confidence_interval(0.95)
            test, ci, p_paired, delta = "paired", _signed(lo, hi, sign), pb, dm
    return Comparison(c.size, b.size, len(shared), mc, mb, delta, ci, test, p_welch, p_paired, pb, pw)


def _flat(x: np.ndarray, scale: float | None = None) -> bool:
    """No spread worth testing: every value equal to within 1e-6 of the values' scale (stored paths are rounded)."""
    ref = max(1.0, float(np.abs(x).max()) if scale is None else scale)
    return float(np.ptp(x)) <= FLAT_TOL * ref


def _signed(lo: float, hi: float, sign: float) -> tuple[float, float]:
    """A candidate - baseline interval as an interval of the improvement."""
    a, b = sign * float(lo), sign * float(hi)
    return (min(a, b), max(a, b))


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values; NaNs stay NaN and do not count in the family size."""
    idx = [i for i, p in enumerate(pvalues) if not math.isnan(p)]
    m = len(idx)
    out = [math.nan] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(sorted(idx, key=lambda j: pvalues[j])):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        out[i] = running
    return out


def verdict(
    comp: Comparison, p_better_adj: float, p_worse_adj: float, margin: float,
    reach_candidate: float, reach_baseline: float,
) -> str:
    """The verdict, first rule that applies: undefined (candidate reaches the goal less often);
    inconclusive (no test possible); holds / trivial (significantly better, beyond / within the
    margin); trivial (the whole 95% interval inside ±margin); does not hold / trivial
    (significantly worse, beyond / within the margin); inconclusive."""
    if reach_candidate < reach_baseline:
        return "undefined"
    if comp.test == "none" or math.isnan(p_better_adj):
        return "inconclusive"
    if p_better_adj < ALPHA:
        return "holds" if comp.delta > margin else "trivial"
    if -margin <= comp.ci[0] and comp.ci[1] <= margin:
        return "trivial"
    if p_worse_adj < ALPHA:
        return "does not hold" if -comp.delta > margin else "trivial"
    return "inconclusive"
