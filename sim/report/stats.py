"""The report's statistics: Wilson intervals for rates, mean/std/t-interval summaries per metric,
Student's t distribution, Welch's and the paired t-test and the least-squares slope.

Every interval is 95% two-sided. A summary of fewer than two values has no std or interval
(None), so a reader sees n = 1 instead of a made-up spread.

The tests are scipy.stats' (``binomtest(...).proportion_ci(method="wilson")``, ``ttest_ind(equal_var=
False)``, ``ttest_rel``, ``linregress``, ``t.sf/cdf/ppf``) written out in scipy's own operation order
on numpy and scipy.special, so every number is the same to the bit (tests/sim/report/test_stats.py
compares them): a report makes about 1,550 t-tests on a handful of values each, where scipy.stats'
per-call argument handling cost more than the arithmetic (60% of the numbers' time), and importing
scipy.stats took about 1 s of CPU that scipy.special (the distribution functions) does not.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import special

LEVEL = 0.95
FLAT_TOL = 1e-6
"""Relative tolerance under which values count as identical (stored paths are rounded)."""


@dataclass(frozen=True)
class Rate:
    """k successes of n, with its Wilson 95% interval."""

    k: int
    n: int
    lo: float
    hi: float

    @property
    def p(self) -> float:
        """The observed proportion (NaN for n = 0)."""
        return self.k / self.n if self.n else math.nan


@dataclass(frozen=True)
class Summary:
    """Mean, sample std (ddof=1) and t-based 95% interval of n values."""

    n: int
    mean: float
    std: float | None
    lo: float | None
    hi: float | None

    @property
    def zero_spread(self) -> bool:
        """True when two or more replicates gave the same value (to FLAT_TOL of its size)."""
        return self.n >= 2 and self.std is not None and self.std <= FLAT_TOL * max(1.0, abs(self.mean))

    def contains(self, x: float) -> bool | None:
        """Whether x lies in the 95% interval (None when there is no interval)."""
        if self.lo is None or self.hi is None:
            return None
        return self.lo <= x <= self.hi


@lru_cache(maxsize=4096)
def wilson(k: int, n: int) -> Rate:
    """The Wilson score 95% interval of k successes in n trials, as scipy's ``binomtest(k, n)
    .proportion_ci(method="wilson")`` computes it (Newcombe 1998; remembered per (k, n): a report
    asks for the same few counts about 1,700 times)."""
    if n == 0:
        return Rate(0, 0, math.nan, math.nan)
    p = k / n
    q = 1 - p
    z = special.ndtri(0.5 + 0.5 * LEVEL)
    denom = 2 * (n + z**2)
    center = (2 * n * p + z**2) / denom
    delta = z / denom * math.sqrt(4 * n * p * q + z**2)
    lo = 0.0 if k == 0 else center - delta
    hi = 1.0 if k == n else center + delta
    return Rate(k, n, float(lo), float(hi))


def t_sf(t: float, df: float) -> float:
    """Student's t survival function P(T > t) at ``df`` degrees of freedom (scipy.stats.t.sf)."""
    return float(special.stdtr(df, -t))


def t_cdf(t: float, df: float) -> float:
    """Student's t distribution function P(T <= t) (scipy.stats.t.cdf)."""
    return float(special.stdtr(df, t))


@lru_cache(maxsize=256)
def t_ppf(q: float, df: float) -> float:
    """Student's t quantile (scipy.stats.t.ppf; remembered: a report asks for a few (q, df) often)."""
    return float(special.stdtrit(df, q))


def _t_quantile(dof: int) -> float:
    """Student's t quantile of the two-sided LEVEL interval at ``dof`` degrees of freedom."""
    return t_ppf(0.5 + LEVEL / 2, dof)


@dataclass(frozen=True)
class TTest:
    """A t statistic on ``df`` degrees of freedom, its estimate and standard error (scipy's TtestResult)."""

    statistic: float
    df: float
    se: float
    estimate: float

    def interval(self, level: float = LEVEL) -> tuple[float, float]:
        """The two-sided ``level`` interval of the estimate (TtestResult.confidence_interval)."""
        tail = (1 - np.float64(level)) / 2
        lo, hi = special.stdtrit(self.df, np.array([tail, 1 - tail]))
        return float(lo * self.se + self.estimate), float(hi * self.se + self.estimate)


NO_TEST = TTest(math.nan, math.nan, math.nan, math.nan)
"""What scipy returns for a sample with a NaN or fewer than two values."""


def _var1(x: np.ndarray) -> np.float64:
    """The sample variance (ddof = 1) as scipy.stats computes it: the mean squared deviation times
    n / (n - 1) (numpy's ``var(ddof=1)`` divides the sum by n - 1, which can differ in the last bit)."""
    dev = x - np.mean(x, axis=-1, keepdims=True)
    n = np.asarray(x.shape[-1], dtype=float)
    return np.mean(dev**2, axis=-1) * (n / (n - 1))


def _testable(*samples: np.ndarray) -> bool:
    """Two or more values and no NaN in every sample (else scipy answers NaN throughout)."""
    return all(x.size >= 2 and not np.isnan(x).any() for x in samples)


def welch(a: Sequence[float], b: Sequence[float]) -> TTest:
    """Welch's t-test of mean(a) - mean(b) (scipy.stats.ttest_ind(a, b, equal_var=False))."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not _testable(x, y):
        return NO_TEST
    with np.errstate(divide="ignore", invalid="ignore"):
        vn1, vn2 = _var1(x) / x.size, _var1(y) / y.size
        df = (vn1 + vn2) ** 2 / (vn1**2 / (x.size - 1) + vn2**2 / (y.size - 1))
        se = np.sqrt(vn1 + vn2)
        m1, m2 = np.mean(x, axis=-1), np.mean(y, axis=-1)
        t = (m1 - m2) / se
    return TTest(float(t), 1.0 if math.isnan(df) else float(df), float(se), float(m1 - m2))


def paired(diffs: Sequence[float]) -> TTest:
    """The paired t-test of the mean of the differences a - b (scipy.stats.ttest_rel(a, b))."""
    d = np.asarray(diffs, dtype=float)
    if not _testable(d):
        return NO_TEST
    mean = np.mean(d, axis=-1)
    se = np.sqrt(_var1(d) / d.size)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (mean - 0.0) / se
    return TTest(float(t), float(d.size - 1), float(se), float(mean))


def ols_slope(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """The least-squares slope of y on x and its standard error (scipy.stats.linregress' ``slope``
    and ``stderr``); x must hold two or more distinct values."""
    ssxm, ssxym, _, ssym = np.cov(x, y, bias=1).flat
    if ssxm == 0.0 or ssym == 0.0:
        r = np.asarray(np.nan if ssxym == 0 else 0.0)[()]
    else:
        r = ssxym / np.sqrt(ssxm * ssym)
        if r > 1.0:
            r = 1.0
        elif r < -1.0:
            r = -1.0
    slope = ssxym / ssxm
    if len(x) == 2:
        return float(slope), 0.0
    return float(slope), float(np.sqrt((1 - r**2) * ssym / ssxm / (len(x) - 2)))


def summarize(values: Sequence[float], floor: float | None = None) -> Summary:
    """Mean, std (ddof=1) and the t-based 95% interval of ``values``; ``floor``: the least value the
    quantity can take (0 for counts and distances), where a wide interval of few values is clipped."""
    x = np.asarray(values, dtype=float)
    n = int(x.size)
    if n == 0:
        return Summary(0, math.nan, None, None, None)
    mean = float(x.mean())
    if n == 1:
        return Summary(1, mean, None, None, None)
    std = float(x.std(ddof=1))
    half = _t_quantile(n - 1) * std / math.sqrt(n)
    lo = mean - half if floor is None else max(floor, mean - half)
    return Summary(n, mean, std, lo, mean + half)
