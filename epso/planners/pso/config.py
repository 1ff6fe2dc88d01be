"""The swarm's parameters (Table 4.4 and the tuned variant) and the coefficient schedules of eq. 3.3-3.5.

A module of its own so the fitness (which reads the margins and radius) and the swarm (which
runs the updates) both depend on it and not on each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epso.params import param

UNSTATED_TERMS = ("none", "constant", "inverse-clearance", "hinge")


@dataclass(frozen=True)
class SwarmParams:
    """The swarm's part of a PSO planner's config; defaults are the faithful thesis swarm (Table 4.4)."""

    swarm_size: int = param(80, 1, 10_000)
    max_waypoints: int = param(30, 1, 10_000)
    """The outer iterations K (Table 4.4: 30); at most one waypoint each."""
    inner_iterations: int = param(1, 1, 1_000)
    w_start: float = param(0.95, 0.0, 2.0)
    w_end: float = param(0.4, 0.0, 2.0)
    c1_start: float = param(2.0, 0.0, 4.0)
    c1_end: float = param(0.5, 0.0, 4.0)
    c2_start: float = param(0.5, 0.0, 4.0)
    c2_end: float = param(2.0, 0.0, 4.0)
    constant_coefficients: bool = param(False)
    search_radius_m: float = param(5.0, 0.1, 100.0)
    velocity_limit: float = param(0.0, 0.0, 10.0)
    """Largest particle speed per update, as a fraction of the search radius (0: no limit)."""
    lambda_goal: float = param(1.0, 0.0, 1e6)
    lambda_obstacle: float = param(0.0, 0.0, 1e6)
    obstacle_influence_m: float = param(0.0, 0.0, 100.0)
    lambda_revisit: float = param(0.0, 0.0, 1e6)
    """Repulsion from the robot's own earlier waypoints (tuned variants only; 0 is the thesis)."""
    revisit_radius_m: float = param(2.5, 0.01, 100.0)
    clearance_margin_m: float = param(0.0, 0.0, 10.0)
    """Extra clearance beyond the robot radius a waypoint segment must keep where space allows."""
    lambda_margin: float = param(0.0, 0.0, 1e6)
    """Fitness per metre a segment falls short of the clearance margin."""
    snap_goal: bool = param(True)
    geodesic: bool = param(False)
    """Fitness distance: geodesic around inflated obstacles (epso-safe) instead of Euclidean."""
    resolution_m: float = param(0.1, 0.01, 5.0)
    """Occupancy raster cell size the swarm's clearance lookups use."""
    geodesic_resolution_m: float = param(0.25, 0.02, 10.0)
    schedule: str = param("outer", choices=("outer", "inner"))
    """Eq. 3.3-3.5 run over the outer iterations (thesis) or restart in each waypoint's inner run (tuned)."""
    initial_speed: float = param(0.5, 0.0, 10.0)
    """Random initial particle speed, up to this fraction of the search radius (0: particles at rest)."""
    confine_to_disc: bool = param(False)
    """Pull particles back into their search disc after each update (tuned)."""
    unstated_term: str = param("inverse-clearance", choices=UNSTATED_TERMS)
    """Reading of the ~32.2 the thesis' fitness totals hold beyond eq. 3.6 (epso.planners.pso.fitness)."""
    joint_particles: bool = param(False)
    """One particle holds every robot's candidate and is ranked by the sum of their fitness (eq. 3.6's sum)."""
    unstated_weight: float = param(1.0, 0.0, 1e6)
    """Its weight: fitness x metres for ``inverse-clearance`` and ``hinge``, per robot for ``constant``. The default 1
    is the ``weak-clearance`` reading the rule of docs/planners.md picked (100 gives the thesis' totals of Figures
    4.12-4.48 and fails on unseen floors; ``constant`` at 10.74 adds the same 32.2 to a 3-robot total)."""
    hinge_range_m: float = param(1.0, 0.01, 100.0)
    """``hinge``: the clearance beyond which the obstacle term is zero (a short sensing range)."""
    swarm_stream: str = param("shared", choices=("shared", "own"))
    """Which random stream of the plan seed the swarm draws: ``shared`` the seed's own, so epso smooths mpso's
    waypoints of the same seed (the ``shared`` design); ``own`` a stream keyed by the planner's name, so mpso and
    epso run separate swarms as the thesis' separate runs did (the ``independent`` design)."""


TUNED = {
    "inner_iterations": 10, "velocity_limit": 0.5, "lambda_obstacle": 2.0, "obstacle_influence_m": 1.0,
    "lambda_revisit": 1.0, "clearance_margin_m": 0.2, "lambda_margin": 10.0,
    "schedule": "inner", "initial_speed": 0.0, "confine_to_disc": True, "unstated_term": "none",
}  # fmt: skip
"""The tuned swarm (mpso-tuned, epso-safe): what mpso ran before the faithful reading."""


def coefficient_schedule(p: SwarmParams, outer_k: int | None = None) -> np.ndarray:
    """(inner_iterations, 3) array of w, c1, c2 for each PSO update of one waypoint's search (eq. 3.3-3.5).

    ``schedule: outer``: every update of outer iteration ``outer_k`` (1..K) uses the value at
    k / K; ``inner``: update i = 1..n uses the value at i / n. ``constant_coefficients``:
    the start values throughout.
    """
    if p.schedule == "outer":
        k = np.full(p.inner_iterations, (outer_k or 1) / p.max_waypoints)
    else:
        k = np.arange(1, p.inner_iterations + 1) / p.inner_iterations
    if p.constant_coefficients:
        k = np.zeros_like(k)
    start = np.array([p.w_start, p.c1_start, p.c2_start])
    end = np.array([p.w_end, p.c1_end, p.c2_end])
    return start[None] - (start - end)[None] * k[:, None]
