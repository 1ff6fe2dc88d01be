"""The thesis' waypoint-by-waypoint particle swarm (MPSO, sections 3.2-3.3.2 and 4.3), vectorised.

Outer loop: iterations k = 1..K (``max_waypoints``, the thesis' 30 iterations of Table
4.4); each iteration's global best becomes the robot's next waypoint, until every robot is
within the goal tolerance. Each iteration runs ``inner_iterations`` PSO updates (eq.
3.1-3.2) of a swarm started uniformly, with random velocities, in a disc of
``search_radius_m`` around the robot's current waypoint. Every robot's swarm is one
(R, P, 2) array.

The faithful reading (mpso, epso; docs/planners.md "Reading of the thesis" has the evidence):

* One PSO update per waypoint (``inner_iterations`` 1) and the schedules of eq. 3.3-3.5
  over the outer K: ``w = w_start - (w_start - w_end) k / K`` with k the outer iteration
  (``schedule: outer``). ``constant_coefficients`` keeps w_start, c1_start, c2_start
  (Table 4.3).
* Random initial velocities (``initial_speed`` x search radius, uniform in a disc), no
  velocity clamp and no pull back into the disc: the thesis states neither, and with one
  update per waypoint both ω (through ω v0) and c2 (through the pull to the best particle)
  shape where the particles land.
* Fitness eq. 3.6-3.7 per robot plus the reading of its unstated term (epso.planners.pso.fitness); an
  infeasible particle (the inflated robot would touch an obstacle on the segment from
  the current waypoint) is penalised, never chosen while a free one exists; the best is
  taken as the next waypoint only if its segment is free, else the robot stays put for
  that iteration. No revisit term, no margin. Once inside the goal tolerance the goal is
  appended (``snap_goal``), as the thesis' robots "reach their respective destinations"
  and a tracked path must end there (its robot 3 lengths just below the 80 m straight
  line, e.g. 79.63 m in Table 4.9, suggest it stopped a little short).

The tuned reading (mpso-tuned, epso-safe: ours, kept as a named variant): a 10-update PSO
per waypoint with the schedules restarting each waypoint (``schedule: inner``), particles
at rest, speed-clamped (``velocity_limit``) and kept in the disc, soft obstacle and margin
terms, the revisit repulsion (without it a greedy swarm parks in thesis-env2's shelf-5
pocket).

Robots are searched per robot: eq. 3.6's fitness is a sum of independent per-robot terms
(robot encounters are left to the reactive avoidance at run time, as in the thesis), so
minimising each robot's term in its own swarm minimises the sum. The recorded convergence
is per robot; its sum over robots is the thesis' "total global best fitness" (Figures
4.12/4.18).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from epso.maps.occupancy import GridQueries
from epso.planners.pso.config import SwarmParams, coefficient_schedule
from epso.planners.pso.fitness import PENALTY_COLLISION, DistanceFn, Fitness, euclidean_distance

# --------------------------------------------------------------------------- swarm


@dataclass(frozen=True)
class SwarmResult:
    """Best position and fitness per robot from one waypoint's PSO run, and the work done."""

    best: np.ndarray
    best_fitness: np.ndarray
    evaluations: int


def initial_swarm(
    rng: np.random.Generator, centers: np.ndarray, params: SwarmParams
) -> tuple[np.ndarray, np.ndarray]:
    """Positions (R, P, 2) uniform in each search disc and velocities (zero, or uniform in a disc of
    ``initial_speed`` x radius). Draw order: angle, radius, then velocity angle and radius."""
    n_r, n_p, radius = len(centers), params.swarm_size, params.search_radius_m
    ang = rng.uniform(0.0, 2 * np.pi, (n_r, n_p))
    rad = radius * np.sqrt(rng.uniform(0.0, 1.0, (n_r, n_p)))
    x = centers[:, None, :] + rad[..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    if params.initial_speed <= 0:
        return x, np.zeros_like(x)
    v_ang = rng.uniform(0.0, 2 * np.pi, (n_r, n_p))
    v_rad = params.initial_speed * radius * np.sqrt(rng.uniform(0.0, 1.0, (n_r, n_p)))
    return x, v_rad[..., None] * np.stack([np.cos(v_ang), np.sin(v_ang)], axis=-1)


def swarm_search(
    rng: np.random.Generator,
    centers: np.ndarray,
    fitness: Callable[[np.ndarray], np.ndarray],
    params: SwarmParams,
    bounds: tuple[float, float],
    seeds: np.ndarray | None = None,
    coefficients: np.ndarray | None = None,
) -> SwarmResult:
    """One waypoint's PSO run for all robots at once: particles (R, P, 2) in discs around ``centers``.

    ``coefficients`` (n, 3) are w, c1, c2 per update (default: ``coefficient_schedule(params)``).
    ``seeds`` (R, 2), when given, replaces particle 0 of each swarm (epso-safe puts the
    geodesic path's farthest visible point there, so the run can only do better than it).
    """
    c = np.asarray(centers, dtype=float)
    coefficients = coefficient_schedule(params) if coefficients is None else coefficients
    x, v = initial_swarm(rng, c, params)
    if seeds is not None:
        x[:, 0, :] = seeds
    x = keep_in(x, c, params, bounds)
    f = _ranked(fitness(x), params)
    pbest, pbest_f = x.copy(), f.copy()
    g = np.argmin(pbest_f, axis=1)
    rows = np.arange(len(c))
    for w, c1, c2 in coefficients:
        r1 = rng.random(x.shape)
        r2 = rng.random(x.shape)
        gbest = pbest[rows, g][:, None, :]
        v = w * v + c1 * r1 * (pbest - x) + c2 * r2 * (gbest - x)
        v = clamp_speed(v, params)
        x = keep_in(x + v, c, params, bounds)
        f = _ranked(fitness(x), params)
        better = f < pbest_f
        pbest[better] = x[better]
        pbest_f[better] = f[better]
        g = np.argmin(pbest_f, axis=1)
    evaluations = x.shape[0] * x.shape[1] * (len(coefficients) + 1)
    return SwarmResult(pbest[rows, g].copy(), pbest_f[rows, g].copy(), evaluations)


def _ranked(f: np.ndarray, params: SwarmParams) -> np.ndarray:
    """Fitness (R, P) as the swarm ranks it: per robot, or every robot's row the joint sum (``joint_particles``)."""
    if not params.joint_particles:
        return f
    return np.broadcast_to(f.sum(axis=0), f.shape).copy()


def clamp_speed(v: np.ndarray, params: SwarmParams) -> np.ndarray:
    """Velocities (..., 2) scaled down to ``velocity_limit`` x search radius (unchanged when the limit is 0)."""
    if params.velocity_limit <= 0:
        return v
    vmax = params.velocity_limit * params.search_radius_m
    speed = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(speed > vmax, v * (vmax / np.maximum(speed, 1e-12)), v)


def keep_in(x: np.ndarray, centers: np.ndarray, params: SwarmParams, bounds: tuple[float, float]) -> np.ndarray:
    """Particles (R, P, 2) inside the world rectangle, and inside their search disc when ``confine_to_disc``."""
    if params.confine_to_disc:
        return project_into_disc(x, centers, params.search_radius_m, bounds)
    return np.clip(x, 0.0, np.asarray(bounds))


def project_into_disc(x: np.ndarray, centers: np.ndarray, radius: float, bounds: tuple[float, float]) -> np.ndarray:
    """Pull particles (R, P, 2) back into their robot's search disc and the world rectangle."""
    d = x - centers[:, None, :]
    r = np.linalg.norm(d, axis=-1, keepdims=True)
    x = np.where(r > radius, centers[:, None, :] + d * (radius / np.maximum(r, 1e-12)), x)
    return np.clip(x, 0.0, np.asarray(bounds))


# --------------------------------------------------------------------------- outer loop


@dataclass(frozen=True)
class WaypointPlan:
    """The swarm's output: waypoints per robot (start first), per-iteration best fitness, reach flags."""

    waypoints: tuple[np.ndarray, ...]
    convergence: np.ndarray
    """(iterations, R): each robot's fitness at its waypoint after each outer iteration."""
    reached: np.ndarray
    evaluations: int


SeedFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""Given current positions (R, 2) and the active mask (R,), seed particles (R, 2) for the swarm."""


def plan_waypoints(
    rng: np.random.Generator,
    grid: GridQueries,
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
    for k in range(1, params.max_waypoints + 1):
        if reached.all():
            break
        active = np.flatnonzero(~reached)
        visited = _padded([paths[r] for r in active]) if params.lambda_revisit else None
        fit = Fitness(grid, _subset(dist_fn, active, len(goals)), pos[active], radius, params, visited)
        seeds = seed_fn(pos, ~reached)[active] if seed_fn is not None else None
        result = swarm_search(rng, pos[active], fit, params, bounds, seeds, coefficient_schedule(params, k))
        evaluations += result.evaluations
        _, clear = fit.components(result.best[:, None, :])
        for j, r in enumerate(active):
            if clear[j, 0] > radius and result.best_fitness[j] < PENALTY_COLLISION:
                pos[r] = result.best[j]
                paths[r].append(pos[r].copy())
        newly = (np.linalg.norm(pos - goals, axis=1) <= tolerance) & ~reached
        for r in np.flatnonzero(newly):
            if params.snap_goal and not np.allclose(pos[r], goals[r]):
                if grid.segment_free(pos[r], goals[r], radius)[0]:
                    pos[r] = goals[r].copy()
                    paths[r].append(pos[r].copy())
        reached |= newly
        history.append(Fitness(grid, dist_fn, pos, radius, params).at_waypoints(pos))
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
