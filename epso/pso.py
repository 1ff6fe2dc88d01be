"""The thesis' waypoint-by-waypoint particle swarm (MPSO, sections 3.2-3.3.2 and 4.3), vectorised.

Outer loop: one waypoint per step, at most ``max_waypoints`` steps, until every robot is
within ``goal_tolerance_m`` of its goal. Inner loop: a short PSO run (eq. 3.1-3.2) whose
particles start uniformly in a disc of ``search_radius_m`` around the robot's current
waypoint and stay in it; the best particle becomes the next waypoint.

Choices where the thesis is unclear (and why):

* Robots are searched per robot, all robots' swarms in one array (R, P, 2). Eq. 3.6's
  fitness is a sum of independent per-robot terms (no robot-robot term: the thesis leaves
  robot encounters to the reactive avoidance at run time), so minimising each robot's term
  in its own swarm minimises the sum; a joint particle would only couple unrelated robots'
  random draws. The recorded convergence is per robot; its sum over robots is the thesis'
  "total global best fitness" (Figures 4.12/4.18).
* The schedules of eq. 3.3-3.5 run over the inner iterations of each waypoint's PSO run:
  each run is a complete PSO search (explore, then exploit). Running them over the outer
  loop would make late waypoints search with w = 0.4 however many are still needed.
  ``constant_coefficients`` uses w_start, c1_start, c2_start throughout (Table 4.3).
* Fitness F = lambda_goal * distance-to-goal (eq. 3.6-3.7) + an obstacle term from the
  clearance of the straight segment from the current waypoint to the particle:
  ``lambda_obstacle * max(0, radius + margin + obstacle_influence_m - clearance)`` (a soft
  push away from shelves), plus ``lambda_margin`` (10) per metre the segment falls short of
  the clearance margin, and 1e6 if the inflated robot would touch an obstacle. Cutting
  closer to a shelf saves at most one metre of distance per metre of shortfall, so with
  a weight of 10 the margin is kept wherever space allows, yet a passage narrower than
  the margin (but wide enough for the robot) is still taken.
* A repulsion from the robot's own earlier waypoints, ``lambda_revisit * sum(max(0, 1 -
  d / revisit_radius_m))``, is our addition: with eq. 3.6 alone a greedy swarm parks in any
  pocket facing the goal (thesis-env2's shelf 5 holds robot 1 forever), while the thesis'
  MPSO detoured there (Table 4.9: 124 m). It lets a robot climb out of shallow pockets but
  not out of a deep trap within ``max_waypoints`` (tests/test_planners.py's U-shelf).
  It is not part of the recorded convergence.
* The best particle is accepted as the next waypoint only if its segment is free for the
  inflated robot (with the margin where some particle achieved it); otherwise the robot
  stays where it is for that step (and the step still counts towards ``max_waypoints``).
* When a robot gets within the goal tolerance and ``snap_goal`` is on, the goal itself is
  appended if the segment to it is free: the path then ends at the goal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from epso.occupancy import OccupancyGrid
from epso.params import param

PENALTY_COLLISION = 1.0e6
"""Fitness added when the inflated robot would touch an obstacle along the segment."""


@dataclass(frozen=True)
class SwarmParams:
    """The swarm's part of a PSO planner's config, with the thesis' defaults (Table 4.4) where it gives one."""

    swarm_size: int = param(80, 1, 10_000)
    max_waypoints: int = param(30, 1, 10_000)
    inner_iterations: int = param(10, 1, 1_000)
    w_start: float = param(0.95, 0.0, 2.0)
    w_end: float = param(0.4, 0.0, 2.0)
    c1_start: float = param(2.0, 0.0, 4.0)
    c1_end: float = param(0.5, 0.0, 4.0)
    c2_start: float = param(0.5, 0.0, 4.0)
    c2_end: float = param(2.0, 0.0, 4.0)
    constant_coefficients: bool = param(False)
    search_radius_m: float = param(5.0, 0.1, 100.0)
    velocity_limit: float = param(0.5, 0.01, 10.0)
    """Largest particle speed per iteration, as a fraction of the search radius."""
    lambda_goal: float = param(1.0, 0.0, 1e6)
    lambda_obstacle: float = param(2.0, 0.0, 1e6)
    obstacle_influence_m: float = param(1.0, 0.0, 100.0)
    lambda_revisit: float = param(1.0, 0.0, 1e6)
    """Repulsion from the robot's own earlier waypoints (our addition; 0 gives pure eq. 3.6-3.7)."""
    revisit_radius_m: float = param(2.5, 0.01, 100.0)
    clearance_margin_m: float = param(0.2, 0.0, 10.0)
    """Extra clearance beyond the robot radius a waypoint segment must keep where space allows."""
    lambda_margin: float = param(10.0, 0.0, 1e6)
    """Fitness per metre a segment falls short of the clearance margin."""
    snap_goal: bool = param(True)
    geodesic: bool = param(False)
    """Fitness distance: geodesic around inflated obstacles (epso-safe) instead of Euclidean."""
    resolution_m: float = param(0.1, 0.01, 5.0)
    """Occupancy raster cell size the swarm's clearance lookups use."""
    geodesic_resolution_m: float = param(0.25, 0.02, 10.0)


def coefficient_schedule(p: SwarmParams) -> np.ndarray:
    """(inner_iterations, 3) array of w, c1, c2 per inner iteration k = 1..K (eq. 3.3-3.5)."""
    k = np.arange(1, p.inner_iterations + 1) / p.inner_iterations
    if p.constant_coefficients:
        k = np.zeros_like(k)
    start = np.array([p.w_start, p.c1_start, p.c2_start])
    end = np.array([p.w_end, p.c1_end, p.c2_end])
    return start[None] - (start - end)[None] * k[:, None]


# --------------------------------------------------------------------------- fitness

DistanceFn = Callable[[np.ndarray], np.ndarray]
"""Distance-to-goal of candidate points (R, P, 2) -> (R, P), one goal per robot row."""


def euclidean_distance(goals: np.ndarray) -> DistanceFn:
    """Eq. 3.6's straight-line distance from candidates to each robot's goal."""
    g = np.asarray(goals, dtype=float)

    def distance(points: np.ndarray) -> np.ndarray:
        return np.linalg.norm(points - g[:, None, :], axis=-1)

    return distance


def segment_clearance(grid: OccupancyGrid, origins: np.ndarray, points: np.ndarray, max_len: float) -> np.ndarray:
    """A lower bound (R, P) on the clearance along segments origins[r] -> points[r, p].

    Samples every segment at ≤ one cell (the sample count is fixed by ``max_len``, as
    candidates stay in the search disc, so the whole swarm is one array operation) and
    reads the cell value of the distance field. Since a distance field changes by at most
    1 m per metre, the true minimum is at least the sampled one minus half a sample step
    minus half a cell diagonal; that is subtracted, so a segment judged free is free.
    """
    res = grid.resolution
    n = max(int(np.ceil(max_len / res)), 1) + 1
    t = np.linspace(0.0, 1.0, n)
    ny, nx = grid.distance.shape
    ox = origins[:, 0][:, None, None]
    oy = origins[:, 1][:, None, None]
    sx = ox + t * (points[..., 0:1] - ox)
    sy = oy + t * (points[..., 1:2] - oy)
    col = np.clip((sx * (1.0 / res)).astype(np.intp), 0, nx - 1)
    row = np.clip((sy * (1.0 / res)).astype(np.intp), 0, ny - 1)
    d = grid.distance.ravel()[row * nx + col].min(axis=-1)
    step = max_len / (n - 1)
    return d - 0.5 * step - 0.5 * res * np.sqrt(2.0)


@dataclass(frozen=True)
class Fitness:
    """F of the module docstring for one outer step: robots at ``origins`` choosing their next waypoint."""

    grid: OccupancyGrid
    distance: DistanceFn
    origins: np.ndarray
    radius: float
    params: SwarmParams
    visited: np.ndarray | None = None
    """(R, K, 2) earlier waypoints per robot (padded far away), for the revisit repulsion."""

    def components(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(fitness without penalties, segment clearance), both (R, P)."""
        p = self.params
        clear = segment_clearance(self.grid, self.origins, points, p.search_radius_m)
        wanted = self.radius + p.clearance_margin_m + p.obstacle_influence_m
        base = p.lambda_goal * self.distance(points) + p.lambda_obstacle * np.maximum(wanted - clear, 0.0)
        return base, clear

    def revisit(self, points: np.ndarray) -> np.ndarray:
        """Repulsion (R, P) from earlier waypoints (0 without any or with lambda_revisit 0)."""
        p = self.params
        if self.visited is None or p.lambda_revisit == 0 or self.visited.shape[1] == 0:
            return np.zeros(points.shape[:2])
        d = np.linalg.norm(points[:, :, None, :] - self.visited[:, None, :, :], axis=-1)
        return p.lambda_revisit * np.maximum(1.0 - d / p.revisit_radius_m, 0.0).sum(axis=-1)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        base, clear = self.components(points)
        base = base + self.revisit(points)
        shortfall = np.maximum(self.radius + self.params.clearance_margin_m - clear, 0.0)
        penalty = self.params.lambda_margin * shortfall
        penalty = np.where(clear > self.radius, penalty, PENALTY_COLLISION)
        return base + penalty


# --------------------------------------------------------------------------- swarm


@dataclass(frozen=True)
class SwarmResult:
    """Best position and fitness per robot from one inner PSO run, and the work done."""

    best: np.ndarray
    best_fitness: np.ndarray
    evaluations: int


def swarm_search(
    rng: np.random.Generator,
    centers: np.ndarray,
    fitness: Callable[[np.ndarray], np.ndarray],
    params: SwarmParams,
    bounds: tuple[float, float],
    seeds: np.ndarray | None = None,
) -> SwarmResult:
    """One inner PSO run for all robots at once: particles (R, P, 2) in discs around ``centers``.

    ``seeds`` (R, 2), when given, replaces particle 0 of each swarm (epso-safe puts the
    geodesic path's farthest visible point there, so the run can only do better than it).
    """
    c = np.asarray(centers, dtype=float)
    n_r, n_p, radius = len(c), params.swarm_size, params.search_radius_m
    ang = rng.uniform(0.0, 2 * np.pi, (n_r, n_p))
    rad = radius * np.sqrt(rng.uniform(0.0, 1.0, (n_r, n_p)))
    x = c[:, None, :] + rad[..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    if seeds is not None:
        x[:, 0, :] = seeds
    x = project_into_disc(x, c, radius, bounds)
    v = np.zeros_like(x)
    f = fitness(x)
    pbest, pbest_f = x.copy(), f.copy()
    g = np.argmin(pbest_f, axis=1)
    rows = np.arange(n_r)
    vmax = params.velocity_limit * radius
    for w, c1, c2 in coefficient_schedule(params):
        r1 = rng.random(x.shape)
        r2 = rng.random(x.shape)
        gbest = pbest[rows, g][:, None, :]
        v = w * v + c1 * r1 * (pbest - x) + c2 * r2 * (gbest - x)
        speed = np.linalg.norm(v, axis=-1, keepdims=True)
        v = np.where(speed > vmax, v * (vmax / np.maximum(speed, 1e-12)), v)
        x = project_into_disc(x + v, c, radius, bounds)
        f = fitness(x)
        better = f < pbest_f
        pbest[better] = x[better]
        pbest_f[better] = f[better]
        g = np.argmin(pbest_f, axis=1)
    evaluations = n_r * n_p * (params.inner_iterations + 1)
    return SwarmResult(pbest[rows, g].copy(), pbest_f[rows, g].copy(), evaluations)


def project_into_disc(x: np.ndarray, centers: np.ndarray, radius: float, bounds: tuple[float, float]) -> np.ndarray:
    """Pull particles (R, P, 2) back into their robot's search disc and the world rectangle."""
    d = x - centers[:, None, :]
    r = np.linalg.norm(d, axis=-1, keepdims=True)
    x = np.where(r > radius, centers[:, None, :] + d * (radius / np.maximum(r, 1e-12)), x)
    return np.clip(x, 0.0, np.asarray(bounds))


# --------------------------------------------------------------------------- outer loop


@dataclass(frozen=True)
class WaypointPlan:
    """The swarm's output: waypoints per robot (start first), per-step best fitness, reach flags."""

    waypoints: tuple[np.ndarray, ...]
    convergence: np.ndarray
    """(steps, R): each robot's best fitness after each outer step."""
    reached: np.ndarray
    evaluations: int


SeedFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""Given current positions (R, 2) and the active mask (R,), seed particles (R, 2) for the swarm."""


def plan_waypoints(
    rng: np.random.Generator,
    grid: OccupancyGrid,
    starts: np.ndarray,
    goals: np.ndarray,
    radius: float,
    params: SwarmParams,
    tolerance: float,
    distance: DistanceFn | None = None,
    seed_fn: SeedFn | None = None,
) -> WaypointPlan:
    """The MPSO outer loop (module docstring) for all robots; ``distance`` defaults to Euclidean.

    A robot is done once within ``tolerance`` metres of its goal (the metrics' goal tolerance).
    """
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    goals = np.asarray(goals, dtype=float).reshape(-1, 2)
    dist_fn = distance or euclidean_distance(goals)
    bounds = (grid.width, grid.height)
    pos = starts.copy()
    paths: list[list[np.ndarray]] = [[s.copy()] for s in starts]
    reached = np.linalg.norm(pos - goals, axis=1) <= tolerance
    history: list[np.ndarray] = []
    evaluations = 0
    for _ in range(params.max_waypoints):
        if reached.all():
            break
        active = np.flatnonzero(~reached)
        visited = _padded([paths[r] for r in active])
        fit = Fitness(grid, _subset(dist_fn, active, len(goals)), pos[active], radius, params, visited)
        seeds = seed_fn(pos, ~reached)[active] if seed_fn is not None else None
        result = swarm_search(rng, pos[active], fit, params, bounds, seeds)
        evaluations += result.evaluations
        _, clear = fit.components(result.best[:, None, :])
        for k, r in enumerate(active):
            if clear[k, 0] > radius and result.best_fitness[k] < PENALTY_COLLISION:
                pos[r] = result.best[k]
                paths[r].append(pos[r].copy())
        newly = (np.linalg.norm(pos - goals, axis=1) <= tolerance) & ~reached
        for r in np.flatnonzero(newly):
            if params.snap_goal and not np.allclose(pos[r], goals[r]):
                if grid.segment_free(pos[r], goals[r], radius)[0]:
                    pos[r] = goals[r].copy()
                    paths[r].append(pos[r].copy())
        reached |= newly
        history.append(_step_fitness(grid, dist_fn, pos, radius, params))
    conv = np.array(history).reshape(-1, len(starts))
    return WaypointPlan(tuple(np.array(p) for p in paths), conv, reached, evaluations)


def _padded(paths: list[list[np.ndarray]]) -> np.ndarray:
    """Earlier waypoints (R, K, 2), shorter lists padded with points far outside any map."""
    k = max(len(p) for p in paths)
    out = np.full((len(paths), k, 2), 1.0e9)
    for r, p in enumerate(paths):
        out[r, : len(p)] = p
    return out


def _subset(dist_fn: DistanceFn, active: np.ndarray, n_robots: int) -> DistanceFn:
    """The distance function restricted to the active robots' rows."""
    if len(active) == n_robots:
        return dist_fn

    def distance(points: np.ndarray) -> np.ndarray:
        full = np.zeros((n_robots, *points.shape[1:]))
        full[active] = points
        return dist_fn(full)[active]

    return distance


def _step_fitness(
    grid: OccupancyGrid, dist_fn: DistanceFn, pos: np.ndarray, radius: float, params: SwarmParams
) -> np.ndarray:
    """Each robot's fitness (without penalties) at its current waypoint: what the figures plot."""
    d = dist_fn(pos[:, None, :])[:, 0]
    clear = grid.signed_distance(pos)
    wanted = radius + params.clearance_margin_m + params.obstacle_influence_m
    return params.lambda_goal * d + params.lambda_obstacle * np.maximum(wanted - clear, 0.0)
