"""The planner registry (mpso, epso, epso-safe) and ``plan()``, which returns the plan of DESIGN.md.

* ``mpso``: the thesis' baseline: swarm waypoints (epso.pso) joined by straight lines.
* ``epso``: the thesis' method: the same waypoints smoothed by one global Bezier curve
  (Appendix A), kept faithful: it may cut corners or collide, and the metrics say so.
* ``epso-safe``: ours: geodesic distance-to-goal in the fitness (no U-shaped traps), a
  0.3 m clearance margin for a tracking robot, a geodesic seed particle per step (so each
  step is at least as good as following the shortest free path), then line-of-sight
  pruning and G1 corner rounding checked against the inflated map.

Occupancy grids and geodesic fields are cached per scenario geometry within the process
(sweeps call ``plan`` many times); the cache holds only deterministic data, so a plan
depends only on scenario, planner, parameters and seed.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from epso import metrics
from epso.errors import ParameterError, ScenarioError
from epso.geodesic import FreeSpaceGraph, GeodesicField, free_space, geodesic_field
from epso.occupancy import OccupancyGrid, build_grid
from epso.pso import PsoParams, WaypointPlan, plan_waypoints, segment_clearance, validate_overrides
from epso.scenario import Scenario, load_scenario
from epso.smoothing import global_bezier, round_corners, shortcut

SCHEMA = 1


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner: its name, one line on what it is, and its parameter defaults."""

    name: str
    description: str
    defaults: Mapping[str, Any] = field(default_factory=dict)


PLANNERS: dict[str, PlannerSpec] = {
    "mpso": PlannerSpec("mpso", "thesis baseline: swarm waypoints joined by straight lines"),
    "epso": PlannerSpec(
        "epso", "thesis method: mpso waypoints smoothed by one global Bezier curve", {"smoothing": "global-bezier"}
    ),
    "epso-safe": PlannerSpec(
        "epso-safe",
        "ours: geodesic fitness, clearance margin, free-space G1 corner smoothing",
        {
            "geodesic": True,
            "smoothing": "corners",
            "clearance_margin_m": 0.3,
            "max_waypoints": 100,
            "lambda_revisit": 0.0,
        },
    ),
}


# --------------------------------------------------------------------------- plan values


@dataclass(frozen=True, eq=False)
class RobotPlan:
    """One robot's plan and its metrics (the ``robots[]`` entry of the plan JSON)."""

    name: str
    reached_goal: bool
    collision_free: bool
    waypoints: np.ndarray
    path: np.ndarray
    length_m: float
    turn_points: int
    min_clearance_m: float
    max_curvature_1pm: float
    aol_rad_per_m: float
    convergence: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict in the contract's key order."""
        return {
            "name": self.name,
            "reached_goal": bool(self.reached_goal),
            "collision_free": bool(self.collision_free),
            "waypoints": np.round(self.waypoints, 6).tolist(),
            "path": np.round(self.path, 6).tolist(),
            "length_m": float(self.length_m),
            "turn_points": int(self.turn_points),
            "min_clearance_m": float(self.min_clearance_m),
            "max_curvature_1pm": float(self.max_curvature_1pm),
            "aol_rad_per_m": float(self.aol_rad_per_m),
            "convergence": [float(c) for c in self.convergence],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RobotPlan:
        """Inverse of ``to_dict`` (arrays come back as float arrays)."""
        return cls(
            name=str(d["name"]),
            reached_goal=bool(d["reached_goal"]),
            collision_free=bool(d["collision_free"]),
            waypoints=np.asarray(d["waypoints"], dtype=float).reshape(-1, 2),
            path=np.asarray(d["path"], dtype=float).reshape(-1, 2),
            length_m=float(d["length_m"]),
            turn_points=int(d["turn_points"]),
            min_clearance_m=float(d["min_clearance_m"]),
            max_curvature_1pm=float(d["max_curvature_1pm"]),
            aol_rad_per_m=float(d["aol_rad_per_m"]),
            convergence=tuple(float(c) for c in d["convergence"]),
        )


@dataclass(frozen=True, eq=False)
class Plan:
    """A planner's answer for a scenario and seed: what ``epso-sim plan --json`` prints."""

    scenario: str
    planner: str
    seed: int
    planning_time_s: float
    parameters: dict[str, Any]
    robots: tuple[RobotPlan, ...]
    evaluations: int = 0
    """Fitness evaluations the swarm made (not in the JSON; for benchmarks)."""

    @property
    def convergence_total(self) -> np.ndarray:
        """Sum over robots of the best fitness per waypoint step (the thesis' Figures 4.12/4.18)."""
        if not self.robots:
            return np.zeros(0)
        return np.sum([r.convergence for r in self.robots], axis=0)

    @property
    def all_reached(self) -> bool:
        return all(r.reached_goal for r in self.robots)

    @property
    def all_collision_free(self) -> bool:
        return all(r.collision_free for r in self.robots)

    def robot(self, name: str) -> RobotPlan:
        """The plan of the robot called ``name``."""
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """The plan JSON of DESIGN.md as a dict."""
        return {
            "schema": SCHEMA,
            "scenario": self.scenario,
            "planner": self.planner,
            "seed": int(self.seed),
            "planning_time_s": float(self.planning_time_s),
            "parameters": dict(self.parameters),
            "robots": [r.to_dict() for r in self.robots],
        }

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Plan:
        """Read a plan back from its JSON dict (e.g. a saved ``plan --json``)."""
        if d.get("schema") != SCHEMA:
            raise ParameterError(f"plan.schema: expected {SCHEMA} (got {d.get('schema')!r})")
        return cls(
            scenario=str(d["scenario"]),
            planner=str(d["planner"]),
            seed=int(d["seed"]),
            planning_time_s=float(d["planning_time_s"]),
            parameters=dict(d["parameters"]),
            robots=tuple(RobotPlan.from_dict(r) for r in d["robots"]),
        )


# --------------------------------------------------------------------------- parameters


def planner_spec(name: str) -> PlannerSpec:
    """The registered planner called ``name``; ParameterError listing the known ones otherwise."""
    if name not in PLANNERS:
        raise ParameterError(f"planner: unknown planner {name!r} (known: {', '.join(PLANNERS)})")
    return PLANNERS[name]


def resolve_params(scenario: Scenario, planner: str, overrides: Mapping[str, Any] | None = None) -> PsoParams:
    """Parameters in force: PsoParams defaults < planner defaults < scenario ``planner:`` < overrides."""
    spec = planner_spec(planner)
    params = PsoParams().with_overrides(spec.defaults)
    params = params.with_overrides(scenario.planner, prefix="planner.")
    return params.with_overrides(overrides or {})


def validate_planner_block(block: Mapping[str, Any], where: str) -> None:
    """Scenario-load hook: every key of a scenario's ``planner:`` block must be a valid parameter."""
    try:
        validate_overrides(block, prefix="planner.")
    except ParameterError as exc:
        raise ScenarioError(f"{where}: {exc}") from None


# --------------------------------------------------------------------------- map cache


@dataclass
class _MapCache:
    """Per-geometry data shared by every plan on the same map (built lazily, then reused)."""

    grid: OccupancyGrid
    spaces: dict[tuple[float, float], FreeSpaceGraph] = field(default_factory=dict)
    fields: dict[tuple[float, float, float, float], GeodesicField] = field(default_factory=dict)

    def space(self, clearance: float, resolution: float) -> FreeSpaceGraph:
        key = (round(clearance, 6), round(resolution, 6))
        if key not in self.spaces:
            self.spaces[key] = free_space(self.grid, clearance, resolution)
        return self.spaces[key]

    def field(self, clearance: float, resolution: float, goal: tuple[float, float]) -> GeodesicField:
        key = (round(clearance, 6), round(resolution, 6), float(goal[0]), float(goal[1]))
        if key not in self.fields:
            self.fields[key] = geodesic_field(self.space(clearance, resolution), goal)
        return self.fields[key]


def map_cache(scenario: Scenario, resolution: float) -> _MapCache:
    """The cached grid (and geodesic fields) of this scenario's geometry at ``resolution``."""
    return _map_cache(scenario.world, scenario.obstacles, float(resolution), scenario.name)


@lru_cache(maxsize=8)
def _map_cache(world: Any, obstacles: tuple, resolution: float, name: str) -> _MapCache:
    from epso.scenario import Scenario as _S

    stub = _S(name=name, world=world, obstacles=obstacles, robots=())
    return _MapCache(build_grid(stub, resolution))


# --------------------------------------------------------------------------- planning


def plan(scenario: Scenario | str | Path, planner: str, seed: int, **params: Any) -> Plan:
    """Plan every robot of ``scenario`` with ``planner`` ('mpso', 'epso', 'epso-safe') and ``seed``.

    ``params`` override planner parameters (PsoParams fields); unknown names or bad values
    raise ParameterError naming the parameter.
    """
    t0 = time.perf_counter()
    s = load_scenario(scenario)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed: must be a non-negative integer (got {seed!r})")
    p = resolve_params(s, planner, params)
    cache = map_cache(s, p.resolution_m)
    radius = s.robot.radius + 0.5 * p.resolution_m  # the field is accurate to about half a cell
    starts = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    rng = np.random.default_rng(int(seed))
    distance = seed_fn = None
    if p.geodesic:
        fields_ = [_robot_field(cache, radius, p, tuple(r.start), tuple(r.goal)) for r in s.robots]
        distance = _stacked_distance(fields_)
        seed_fn = _geodesic_seeds(fields_, cache.grid, radius, p)
    wp = plan_waypoints(rng, cache.grid, starts, goals, radius, p, distance, seed_fn)
    robots = tuple(
        _robot_plan(s, i, wp, _smooth(wp.waypoints[i], cache.grid, radius, p), p) for i in range(len(s.robots))
    )
    return Plan(s.name, planner, int(seed), time.perf_counter() - t0, p.to_dict(), robots, wp.evaluations)


def _robot_field(cache: _MapCache, radius: float, p: PsoParams, start: tuple, goal: tuple) -> GeodesicField:
    """Geodesic field with the clearance margin; without it where the margin closes the way."""
    with_margin = cache.field(radius + p.clearance_margin_m, p.geodesic_resolution_m, goal)
    if with_margin.reachable(np.asarray(start)) and with_margin.space.free.ravel()[
        with_margin.space.cell_of(np.asarray(goal))[0]
    ]:
        return with_margin
    return cache.field(radius, p.geodesic_resolution_m, goal)


def _stacked_distance(fields_: list[GeodesicField]):
    """One DistanceFn over all robots' geodesic fields: (R, P, 2) -> (R, P)."""

    def distance(points: np.ndarray) -> np.ndarray:
        return np.stack([f(points[r]) for r, f in enumerate(fields_)])

    return distance


def _geodesic_seeds(fields_: list[GeodesicField], grid: OccupancyGrid, radius: float, p: PsoParams):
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


def _smooth(waypoints: np.ndarray, grid: OccupancyGrid, radius: float, p: PsoParams) -> np.ndarray:
    """The path the controller tracks: waypoints (mpso), global Bezier (epso), free G1 corners (epso-safe)."""
    if p.smoothing == "global-bezier":
        return global_bezier(waypoints, p.bezier_points)
    if p.smoothing == "corners":
        need = radius + p.clearance_margin_m
        poly = waypoints
        if p.shortcut:
            poly = shortcut(waypoints, lambda a, b: grid.segment_free(a, b, need))
        return round_corners(poly, lambda c: grid.path_free(c, need), p.corner_cut_m, step=p.path_step_m)
    return waypoints.copy()


def _robot_plan(s: Scenario, i: int, wp: WaypointPlan, path: np.ndarray, p: PsoParams) -> RobotPlan:
    """Metrics of robot i's path against the exact geometry (not the raster)."""
    r = s.robots[i]
    m = metrics.evaluate_path(
        path, s, s.robot.radius, r.goal, p.goal_tolerance_m, p.turn_threshold_deg, p.cusp_threshold_deg
    )
    cap = float(max(s.world.width, s.world.height))  # no obstacle at all: keep JSON finite
    return RobotPlan(
        name=r.name,
        reached_goal=m.reached_goal,
        collision_free=m.collision_free,
        waypoints=wp.waypoints[i],
        path=path,
        length_m=m.length_m,
        turn_points=m.turn_points,
        min_clearance_m=min(m.min_clearance_m, cap),
        max_curvature_1pm=m.max_curvature_1pm,
        aol_rad_per_m=m.aol_rad_per_m,
        convergence=tuple(float(c) for c in wp.convergence[:, i]),
    )
