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
* Fitness eq. 3.6-3.7 per robot plus the reading of its unstated term (epso.fitness); an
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

from epso.fitness import PENALTY_COLLISION, DistanceFn, Fitness, euclidean_distance
from epso.occupancy import GridQueries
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
    """Reading of the ~32.2 the thesis' fitness totals hold beyond eq. 3.6 (epso.fitness)."""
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
