"""Hypothesis tests and verdicts: Welch and paired t-tests (sim.report.stats), margins, Holm, verdicts.

``compare`` estimates "candidate better than baseline" on two samples keyed by replicate (paired
on the keys they share when there are at least two, Welch otherwise; both are reported).
``margin_tests`` tests the improvement Δ against the claim's margin δ: superiority by the
margin (H0: Δ ≤ δ), equivalence within it (TOST: H0 Δ ≤ -δ or Δ ≥ δ) and inferiority beyond it
(H0: Δ ≥ -δ). ``holm`` adjusts a family's p-values and ``adjust`` does so for each kind of test.
``verdict`` turns them and the reach rates into holds / trivial / does not hold / inconclusive
/ undefined (docs/report.md "Verdicts"); ``by construction`` is given by the caller where geometry
decides the outcome.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from sim.report.stats import FLAT_TOL, TTest, paired, t_cdf, t_sf, welch

ALPHA = 0.05
BY_CONSTRUCTION = "by construction"
VERDICTS = ("holds", "trivial", "inconclusive", "does not hold", "undefined", BY_CONSTRUCTION)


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
    se: float = math.nan
    """Standard error of ``delta`` (0 for ``exact``), for the tests against a margin."""
    df: float = math.nan
    """Degrees of freedom of the t statistic behind ``delta``."""


def _one_sided(res: TTest, sign: float) -> tuple[float, float]:
    """One-sided p-values (better, worse) from a t-test on candidate - baseline."""
    if not math.isfinite(res.statistic):
        return math.nan, math.nan
    t_imp = sign * res.statistic  # t of the improvement
    return t_sf(t_imp, res.df), t_cdf(t_imp, res.df)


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
    test, ci, pb, pw, se, df = "none", (nan, nan), nan, nan, nan, nan
    if c.size >= 2 and b.size >= 2:
        if _flat(c) and _flat(b):
            delta, pb, pw = _exact(delta, max(abs(mc), abs(mb)))
            test, ci, se, df = "exact", (delta, delta), 0.0, math.inf
        else:
            res = welch(c, b)
            pb, pw = _one_sided(res, sign)
            test, ci, p_welch = "welch", _signed(*res.interval(), sign), pb
            se, df = float(np.sqrt(c.var(ddof=1) / c.size + b.var(ddof=1) / b.size)), res.df
    if len(shared) >= 2:
        d = np.array([candidate[k] - baseline[k] for k in shared])
        dm = sign * float(d.mean())
        if _flat(d, scale=max(abs(mc), abs(mb))):
            delta, pb, pw = _exact(dm, max(abs(mc), abs(mb)))
            test, ci, se, df = "exact", (delta, delta), 0.0, math.inf
        else:
            res = paired(d)
            pb, pw = _one_sided(res, sign)
            test, ci, p_paired, delta = "paired", _signed(*res.interval(), sign), pb, dm
            se, df = float(d.std(ddof=1) / np.sqrt(len(d))), float(len(d) - 1)
    return Comparison(c.size, b.size, len(shared), mc, mb, delta, ci, test, p_welch, p_paired, pb, pw, se, df)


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


@dataclass(frozen=True)
class MarginTests:
    """One-sided p-values of the improvement Δ against the margin δ (module docstring)."""

    superior: float
    """H0: Δ ≤ δ (rejected: better by more than the margin)."""
    equivalent: float
    """TOST, the larger of H0: Δ ≤ -δ and H0: Δ ≥ δ (rejected: within the margin)."""
    inferior: float
    """H0: Δ ≥ -δ (rejected: worse by more than the margin)."""


def margin_tests(comp: Comparison, margin: float) -> MarginTests:
    """Comparison ``comp`` tested against ``margin``; a difference without spread decides exactly."""
    nan = math.nan
    if comp.test == "none" or math.isnan(comp.se):
        return MarginTests(nan, nan, nan)
    d = comp.delta
    if comp.se == 0:
        flag = lambda ok: 0.0 if ok else 1.0  # noqa: E731
        return MarginTests(flag(d > margin), flag(abs(d) < margin), flag(d < -margin))
    t_hi, t_lo = (d - margin) / comp.se, (d + margin) / comp.se
    upper = t_sf(t_hi, comp.df)  # H0: Δ ≤ δ
    lower = t_sf(t_lo, comp.df)  # H0: Δ ≤ -δ
    return MarginTests(upper, max(lower, 1.0 - upper), 1.0 - lower)


def adjust(tests: Sequence[MarginTests]) -> list[MarginTests]:
    """Holm-adjusted copies of a family's margin tests, each kind of test adjusted across the family."""
    cols = [holm([getattr(t, k) for t in tests]) for k in ("superior", "equivalent", "inferior")]
    return [MarginTests(*row) for row in zip(*cols, strict=True)]


def verdict(comp: Comparison, adj: MarginTests, reach_candidate: float, reach_baseline: float) -> str:
    """The verdict from family-adjusted margin tests, first rule that applies: undefined (candidate
    reaches the goal less often); inconclusive (no test possible); holds (better by more than the
    margin); trivial (equivalent within the margin); does not hold (worse by more than the margin);
    inconclusive (none of these shown, e.g. better but not surely by the margin)."""
    if reach_candidate < reach_baseline:
        return "undefined"
    if comp.test == "none" or math.isnan(adj.superior):
        return "inconclusive"
    if adj.superior < ALPHA:
        return "holds"
    if adj.equivalent < ALPHA:
        return "trivial"
    if adj.inferior < ALPHA:
        return "does not hold"
    return "inconclusive"


def overall(verdicts: Sequence[str], raw_superior: Sequence[float]) -> str:
    """The intersection-union verdict of a claim stated over every cell: it holds only if every cell's
    unadjusted superiority test rejects at ALPHA (the IUT needs no multiplicity adjustment); by
    construction when every cell is; ``does not hold`` when some cell does not; otherwise ``not shown``, each
    with how many cells hold."""
    if verdicts and all(v == BY_CONSTRUCTION for v in verdicts):
        return BY_CONSTRUCTION
    if verdicts and all(not math.isnan(p) and p < ALPHA for p in raw_superior) and "undefined" not in verdicts:
        return "holds"
    counts = f"({sum(v == 'holds' for v in verdicts)}/{len(verdicts)} cells hold)"
    return f"does not hold {counts}" if "does not hold" in verdicts else f"not shown {counts}"
