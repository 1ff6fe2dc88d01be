"""The particle-swarm planners: the thesis' MPSO/EPSO and our tuned variants, and their parts.

Owns: ``config`` (SwarmParams, the tuned overrides, the coefficient schedules), ``fitness``
(eq. 3.6-3.7 and the segment-clearance lookup), ``swarm`` (the vectorised waypoint-by-waypoint
swarm), ``smoothing`` (global Bezier, corner rounding, shortcut), ``reference`` (a per-particle
loop of the same update, the bench's and tests' baseline) and ``planners`` (the registered
``mpso``, ``epso``, ``mpso-tuned``, ``epso-safe``). May import epso.maps, epso.scenario,
epso.params, epso.metrics, epso.geometry and epso.planners' registry, result and mapcache.
"""

from epso.planners.pso.config import TUNED, UNSTATED_TERMS, SwarmParams, coefficient_schedule
from epso.planners.pso.fitness import PENALTY_COLLISION, Fitness, euclidean_distance, segment_clearance
from epso.planners.pso.planners import Epso, EpsoSafe, Mpso, MpsoTuned, PsoConfig, PsoPlanner
from epso.planners.pso.smoothing import SMOOTHERS, SmootherParams, global_bezier, round_corners, shortcut
from epso.planners.pso.swarm import SwarmResult, WaypointPlan, plan_waypoints, swarm_search

__all__ = [
    "PENALTY_COLLISION", "SMOOTHERS", "TUNED", "UNSTATED_TERMS", "Epso", "EpsoSafe", "Fitness", "Mpso", "MpsoTuned",
    "PsoConfig", "PsoPlanner", "SmootherParams", "SwarmParams", "SwarmResult", "WaypointPlan", "coefficient_schedule",
    "euclidean_distance", "global_bezier", "plan_waypoints", "round_corners", "segment_clearance", "shortcut",
    "swarm_search",
]  # fmt: skip
