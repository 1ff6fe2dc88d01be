"""Reactive avoidance from the rangefinders, applied on top of the path tracker each tick.

Owns the avoidance modes and their registry: ``common`` (parameters, ray fan, state, ray
geometry, the ``AvoidanceMode`` base class), ``registry`` (``register_avoidance``,
``avoidance_names``, ``make_avoidance``) and one module per mode: ``yielding`` (``yield``,
the default; its pair stages in ``yield_pairs``, the map's room and shelf guard in ``room``),
``thesis`` (thesis 3.3.2), ``none``, ``orca`` (ORCA, the math in sim.avoidance.orca_solver).
May import numpy, numba, epso.errors, epso.params, epso.registry, epso.geometry only (no MuJoCo, nothing of
sim.trial). The per-tick work of ``yield`` and the ray geometry are plain per-robot loops compiled
with ``numba.njit(cache=True)``; the cache directory is keyed by the kernel sources
(sim.jit.cache: a module a kernel compiles in belongs in its KERNEL_SOURCES).
Adding a mode = one module with a class decorated ``@register_avoidance("name")`` (and an
import line below, or an import anywhere before the trial runs).
"""

from __future__ import annotations

import numpy as np

from sim.avoidance.common import (
    ESCAPE,
    SQ_ASIDE,
    SQ_REVERSE,
    SQ_WAIT,
    TRACK,
    TURN,
    AvoidanceMode,
    AvoidanceParams,
    AvoidanceState,
    RayGeometry,
    classify_hits,
    corridor_gap,
    hit_points,
    initial_avoidance,
)
from sim.avoidance.registry import MODES, avoidance_names, check_avoidance, make_avoidance, register_avoidance

# registration order is the order avoidance_names() lists
# isort: off
from sim.avoidance import yielding as _yielding  # noqa: F401  (registers "yield", the default)
from sim.avoidance import thesis as _thesis  # noqa: F401  (registers "thesis")
from sim.avoidance import none as _none  # noqa: F401  (registers "none")
from sim.avoidance import orca as _orca  # noqa: F401  (registers "orca")
# isort: on


def avoid_step(
    params: AvoidanceParams,
    state: AvoidanceState,
    rays: RayGeometry,
    distances: np.ndarray,
    poses: np.ndarray,
    v: np.ndarray,
    omega: np.ndarray,
    dt: float,
    rng: np.random.Generator,
    done: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
    """One tick of mode ``params.mode`` as a function (tests); the trial builds the mode once instead."""
    done = np.zeros(len(v), bool) if done is None else done
    return make_avoidance(params, rays, rng).step(state, distances, poses, v, omega, dt, done)


__all__ = [
    "ESCAPE", "MODES", "SQ_ASIDE", "SQ_REVERSE", "SQ_WAIT",
    "TRACK", "TURN", "AvoidanceMode", "AvoidanceParams", "AvoidanceState", "RayGeometry",
    "avoid_step", "avoidance_names", "check_avoidance", "classify_hits", "corridor_gap", "hit_points",
    "initial_avoidance", "make_avoidance", "register_avoidance",
]
