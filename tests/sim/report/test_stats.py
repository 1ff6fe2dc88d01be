"""The report's t-tests, t distribution, least-squares slope and Wilson interval give scipy.stats'
numbers to the bit (sim.report.stats writes them out in scipy's operation order, without its
per-call overhead): on random samples of the sizes a report tests, constant and integer samples,
NaNs and perfect fits."""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy import stats as sps

from sim.report.stats import ols_slope, paired, t_cdf, t_ppf, t_sf, welch, wilson


def _same(a: float, b: float) -> bool:
    """Equal bits (NaN equals NaN)."""
    return (math.isnan(a) and math.isnan(b)) or float(a) == float(b)


def _samples() -> list[tuple[np.ndarray, np.ndarray]]:
    """Pairs of samples: 2-12 values at scales 1e-3..1e3, ties, constants, integers, a NaN."""
    rng = np.random.default_rng(7)
    out = []
    for _ in range(300):
        n1, n2 = int(rng.integers(2, 13)), int(rng.integers(2, 13))
        scale, loc = 10.0 ** rng.uniform(-3, 3), rng.uniform(-100, 100)
        out.append((loc + scale * rng.standard_normal(n1), loc + scale * rng.standard_normal(n2)))
    out += [(np.full(5, 80.0), np.array([80.0, 80.1, 80.2, 79.9, 80.0])),
            (np.array([3.0, 4.0, 3.0, 5.0]), np.array([2.0, 2.0, 3.0, 2.0])),
            (np.array([1.0, 2.0, math.nan]), np.array([1.0, 2.0, 3.0])),
            (np.array([90.61, 90.61, 90.61, 90.62, 90.61]), np.array([103.8, 104.9, 102.7, 104.1, 103.6]))]
    return out


def test_welch_and_paired_equal_scipy_to_the_bit() -> None:
    for a, b in _samples():
        _check_t_tests(a, b)


def _check_t_tests(a: np.ndarray, b: np.ndarray) -> None:
    """Welch on (a, b) and the paired test on their first common values, against scipy."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ref = sps.ttest_ind(a, b, equal_var=False)
        mine = welch(a, b)
        assert _same(mine.statistic, ref.statistic) and _same(mine.df, ref.df)
        for x, y in zip(mine.interval(), ref.confidence_interval(0.95), strict=True):
            assert _same(x, y)
        n = min(len(a), len(b))
        ref = sps.ttest_rel(a[:n], b[:n])
        mine = paired(a[:n] - b[:n])
        assert _same(mine.statistic, ref.statistic) and _same(mine.df, ref.df)
        for x, y in zip(mine.interval(), ref.confidence_interval(0.95), strict=True):
            assert _same(x, y)


def test_t_distribution_equals_scipy_to_the_bit() -> None:
    rng = np.random.default_rng(3)
    ts = [*rng.standard_normal(200) * 5, 0.0, -0.0, 40.0, -40.0, math.inf, -math.inf, math.nan]
    dfs = [1.0, 2.0, 4.0, 7.3, 30.0, 1e4, math.inf]
    for t in ts:
        for df in dfs:
            assert _same(t_sf(t, df), sps.t.sf(t, df)) and _same(t_cdf(t, df), sps.t.cdf(t, df))
    for q in (0.5 + 0.95 / 2, 0.975, 0.05, 0.5):
        for df in dfs:
            assert _same(t_ppf(q, df), sps.t.ppf(q, df))


def test_ols_slope_equals_linregress_to_the_bit() -> None:
    rng = np.random.default_rng(5)
    x = np.repeat([20.0, 50.0, 75.0, 100.0, 200.0], 5)
    cases = [(x, 80 + 0.01 * x + rng.standard_normal(x.size)), (x, 3.0 * x + 1.0), (x, -2.0 * x),
             (x, np.full(x.size, 4.0)), (x[:2 * 5 + 1], rng.integers(0, 9, 11).astype(float)),
             (np.array([1.0, 2.0]), np.array([5.0, 7.0]))]
    for xs, ys in cases:
        ref = sps.linregress(xs, ys)
        slope, stderr = ols_slope(xs, ys)
        assert _same(slope, ref.slope) and _same(stderr, ref.stderr)


def test_wilson_equals_binomtest_to_the_bit() -> None:
    for n in range(1, 61):
        for k in range(n + 1):
            ci = sps.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
            r = wilson(k, n)
            assert _same(r.lo, ci.low) and _same(r.hi, ci.high), (k, n)
