"""Descriptive statistics: Wilson intervals for rates, mean/std/t-interval summaries per metric.

Every interval is 95% two-sided. A summary of fewer than two values has no std or interval
(None), so a reader sees n = 1 instead of a made-up spread.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import stats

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
    """The Wilson score 95% interval of k successes in n trials (scipy's binomtest; remembered per (k, n):
    a report asks for the same few counts about 1,700 times, 2-4 s of CPU without it)."""
    if n == 0:
        return Rate(0, 0, math.nan, math.nan)
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=LEVEL, method="wilson")
    return Rate(k, n, float(ci.low), float(ci.high))


@lru_cache(maxsize=256)
def _t_quantile(dof: int) -> float:
    """Student's t quantile of the two-sided LEVEL interval at ``dof`` degrees of freedom (remembered)."""
    return float(stats.t.ppf(0.5 + LEVEL / 2, dof))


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
