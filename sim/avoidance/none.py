"""``none``: the tracker's command unchanged (tests, diagnostics)."""

from __future__ import annotations

import numpy as np

from sim.avoidance.common import AvoidanceMode, AvoidanceState
from sim.avoidance.registry import register_avoidance


@register_avoidance("none")
class NoAvoidance(AvoidanceMode):
    """Pass the tracker's (v, ω) through."""

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        return v, omega, state
