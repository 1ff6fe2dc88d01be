"""The thesis' planners and ours, as registered classes: ``mpso``, ``epso``, ``mpso-tuned``, ``epso-safe``.

* ``mpso``: the thesis' baseline, faithful (epso.planners.pso.swarm's module docstring): one PSO update
  per waypoint over the outer 30 iterations, waypoints joined by straight lines.
* ``epso``: the thesis' method: the same waypoints smoothed by one global Bezier curve
  (Appendix A), kept faithful: it may cut corners or collide, and the metrics say so.
* ``mpso-tuned``: our tuned swarm (10 updates per waypoint, margin, soft obstacle and
  revisit terms, goal snapping), waypoints joined by straight lines: what mpso was before.
* ``epso-safe``: ours, on the tuned swarm: geodesic distance-to-goal in the fitness (no U-shaped traps), a
  0.3 m clearance margin for a tracking robot, a geodesic seed particle per step (so each
  step is at least as good as following the shortest free path), then line-of-sight
  pruning and G1 corner rounding checked against the inflated map.

Each config has three parts: the swarm (epso.planners.pso.swarm.SwarmParams), the smoother
(epso.planners.pso.smoothing.SmootherParams) and the metrics (epso.metrics.MetricParams).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from epso.maps.geodesic import UNREACHABLE, GeodesicField
from epso.maps.occupancy import GridQueries
from epso.metrics import MetricParams
from epso.params import flat_dict
from epso.planners.mapcache import MapCache, map_cache
from epso.planners.pso.config import TUNED, SwarmParams
from epso.planners.pso.fitness import DistanceFn, segment_clearance
from epso.planners.pso.smoothing import SmootherParams, global_bezier, round_corners, shortcut
from epso.planners.pso.swarm import SeedFn, plan_waypoints
from epso.planners.registry import Planner, PlannerOutput, register_planner
from epso.planners.result import measure_robot
from epso.scenario.model import Scenario

PARAMETER_ORDER = (
    "swarm_size", "max_waypoints", "inner_iterations", "w_start", "w_end", "c1_start", "c1_end", "c2_start",
    "c2_end", "constant_coefficients", "search_radius_m", "velocity_limit", "goal_tolerance_m", "lambda_goal",
    "lambda_obstacle", "obstacle_influence_m", "lambda_revisit", "revisit_radius_m", "clearance_margin_m",
    "lambda_margin", "snap_goal", "geodesic", "smoothing", "bezier_points", "turn_threshold_deg",
    "cusp_threshold_deg", "resolution_m", "geodesic_resolution_m", "corner_cut_m", "path_step_m", "shortcut",
)  # fmt: skip
"""Key order of the plan JSON's ``parameters`` (the order files have always had); new keys follow."""


@dataclass(frozen=True)
class PsoConfig:
    """A PSO planner's config: what the swarm searches, how the path is smoothed, how it is judged."""

    swarm: SwarmParams = field(default_factory=SwarmParams)
    smoother: SmootherParams = field(default_factory=SmootherParams)
    metrics: MetricParams = field(default_factory=MetricParams)


class PsoPlanner(Planner):
    """Waypoints from the vectorised swarm (all robots in one array), then this config's smoother."""

    Config = PsoConfig

    def parameters(self) -> dict[str, Any]:
        d = flat_dict(self.config)
        rank = {k: i for i, k in enumerate(PARAMETER_ORDER)}
        return dict(sorted(d.items(), key=lambda kv: rank.get(kv[0], len(rank))))

    def prepare_map(self, scenario: Scenario) -> None:
        """The map's distance field (and, for a geodesic fitness, each robot's geodesic field)."""
        sw = self.config.swarm
        cache = map_cache(scenario, sw.resolution_m)
        if sw.geodesic:
            radius = scenario.robot.radius + 0.5 * sw.resolution_m
            for r in scenario.robots:
                _robot_field(cache, radius, sw, tuple(r.start), tuple(r.goal))

    def solve(self, scenario: Scenario, seed: int) -> PlannerOutput:
        c: PsoConfig = self.config
        sw = c.swarm
        cache = map_cache(scenario, sw.resolution_m)
        radius = scenario.robot.radius + 0.5 * sw.resolution_m  # the field is accurate to about half a cell
        starts = np.array([r.start for r in scenario.robots], dtype=float)
        goals = np.array([r.goal for r in scenario.robots], dtype=float)
        rng = np.random.default_rng(seed if sw.swarm_stream == "shared" else [seed, zlib.crc32(self.name.encode())])
        distance: DistanceFn | None = None
        seed_fn: SeedFn | None = None
        if sw.geodesic:
            fields_ = [_robot_field(cache, radius, sw, tuple(r.start), tuple(r.goal)) for r in scenario.robots]
            distance = _stacked_distance(fields_)
            seed_fn = _geodesic_seeds(fields_, cache.grid, radius, sw)
            sw = replace(sw, max_waypoints=max(sw.max_waypoints, waypoint_budget(fields_, starts, sw.search_radius_m)))
        wp = plan_waypoints(rng, cache.grid, starts, goals, radius, sw, c.metrics.goal_tolerance_m, distance, seed_fn)
        robots = tuple(
            measure_robot(scenario, i, wp.waypoints[i], smooth(wp.waypoints[i], cache.grid, radius, c), c.metrics,
                          wp.convergence[:, i])
            for i in range(len(scenario.robots))
        )
        return PlannerOutput(tuple(_short_note(r, sw) for r in robots), wp.evaluations)


@register_planner("mpso")
class Mpso(PsoPlanner):
    """The thesis' MPSO: swarm waypoints joined by straight lines."""

    description = "thesis baseline: swarm waypoints joined by straight lines"


@register_planner("epso")
class Epso(PsoPlanner):
    """The thesis' EPSO: mpso's waypoints smoothed by one global Bezier curve (Appendix A)."""

    description = "thesis method: mpso waypoints smoothed by one global Bezier curve"

    @classmethod
    def default_config(cls) -> PsoConfig:
        return PsoConfig(smoother=SmootherParams(smoothing="global-bezier"))


@register_planner("mpso-tuned")
class MpsoTuned(PsoPlanner):
    """Our tuned swarm (the module docstring of epso.planners.pso.swarm), waypoints joined by straight lines."""

    description = "ours: tuned swarm (10 updates per waypoint, margin, revisit term), straight segments"

    @classmethod
    def default_config(cls) -> PsoConfig:
        return PsoConfig(swarm=replace(SwarmParams(), **TUNED))


@register_planner("epso-safe")
class EpsoSafe(PsoPlanner):
    """Ours: geodesic fitness, clearance margin, free-space G1 corner smoothing."""

    description = "ours: geodesic fitness, clearance margin, free-space G1 corner smoothing"

    @classmethod
    def default_config(cls) -> PsoConfig:
        swarm = replace(SwarmParams(), **{**TUNED, "geodesic": True, "clearance_margin_m": 0.3, "max_waypoints": 100,
                                          "lambda_revisit": 0.0})
        return PsoConfig(swarm=swarm, smoother=SmootherParams(smoothing="corners"))


BUDGET_FACTOR = 1.5
"""A geodesic planner's waypoint budget covers this many times the longest start-goal geodesic distance."""


def waypoint_budget(fields_: list[GeodesicField], starts: np.ndarray, search_radius_m: float) -> int:
    """Waypoints enough to cover BUDGET_FACTOR x the longest geodesic start-goal distance in steps of at
    most the search radius: on a 500 m world 100 waypoints of 5 m stopped robots short (issue 23 item 11)."""
    d = [float(f(starts[r : r + 1])[0]) for r, f in enumerate(fields_)]
    longest = max((x for x in d if x < UNREACHABLE), default=0.0)  # an unreachable goal adds nothing
    return int(np.ceil(BUDGET_FACTOR * longest / search_radius_m))


def _short_note(plan: Any, sw: SwarmParams) -> Any:
    """A robot that stopped short says which limit stopped it (never a silent short path)."""
    if plan.reached_goal or plan.note:
        return plan
    return replace(plan, note=f"stopped short of the goal: the waypoint budget ran out (max_waypoints="
                              f"{sw.max_waypoints}, each at most search_radius_m={sw.search_radius_m:g} m away)")


def _robot_field(cache: MapCache, radius: float, p: SwarmParams, start: tuple, goal: tuple) -> GeodesicField:
    """Geodesic field with the clearance margin; without it where the margin closes the way."""
    with_margin = cache.field(radius + p.clearance_margin_m, p.geodesic_resolution_m, goal)
    if with_margin.reachable(np.asarray(start)) and with_margin.space.free.ravel()[
        with_margin.space.cell_of(np.asarray(goal))[0]
    ]:
        return with_margin
    return cache.field(radius, p.geodesic_resolution_m, goal)


def _stacked_distance(fields_: list[GeodesicField]) -> DistanceFn:
    """One DistanceFn over all robots' geodesic fields: (R, P, 2) -> (R, P)."""

    def distance(points: np.ndarray) -> np.ndarray:
        return np.stack([f(points[r]) for r, f in enumerate(fields_)])

    return distance


def _geodesic_seeds(fields_: list[GeodesicField], grid: GridQueries, radius: float, p: SwarmParams) -> SeedFn:
    """SeedFn: for each robot, the farthest point of its geodesic path (within the search disc) in clear view."""

    def seeds(pos: np.ndarray, active: np.ndarray) -> np.ndarray:
        out = pos.copy()
        for r in np.flatnonzero(active):
            chain = fields_[r].path_from(pos[r], p.search_radius_m)
            chain = chain[np.linalg.norm(chain - pos[r], axis=1) <= p.search_radius_m]
            if len(chain) == 0:
                continue
            clear = segment_clearance(grid, pos[r : r + 1], chain[None], p.search_radius_m)[0]
            for need in (radius + p.clearance_margin_m, radius):
                ok = np.flatnonzero(clear > need)
                if len(ok):
                    out[r] = chain[ok.max()]
                    break
        return out

    return seeds


def smooth(waypoints: np.ndarray, grid: GridQueries, radius: float, c: PsoConfig) -> np.ndarray:
    """The path the controller tracks: waypoints (mpso), global Bezier (epso), free G1 corners (epso-safe)."""
    sm = c.smoother
    if sm.smoothing == "global-bezier":
        return global_bezier(waypoints, sm.bezier_points)
    if sm.smoothing == "corners":
        need = radius + c.swarm.clearance_margin_m
        poly = waypoints
        if sm.shortcut:
            poly = shortcut(waypoints, lambda a, b: grid.segment_free(a, b, need))
        return round_corners(poly, lambda curve: grid.path_free(curve, need), sm.corner_cut_m, step=sm.path_step_m)
    return waypoints.copy()
