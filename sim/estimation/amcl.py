"""Adaptive Monte Carlo localisation, as ROS amcl: a particle filter per robot whose motion model is
the wheel odometry and whose sensor model is the likelihood field of the scenario's static map,
matched against the localisation scanner (sim.realism LidarSettings) or, without one, the avoidance fan.

Particles (R, N, 3) start around the known initial pose; each tick they move by the believed
odometry increment plus noise growing with it (amcl's alpha1..4); once a robot has moved
``UPDATE_MIN_D`` or turned ``UPDATE_MIN_A`` since its last correction, every hit ray's end point
is looked up in the map's distance field (epso's occupancy raster), weighted by a Gaussian of
that distance mixed with a uniform floor (people and other robots are not in the map), and the
particles are resampled (low variance) when the effective count falls below half. The estimate
is the weighted mean (circular for yaw).

``Amcl`` (registered as ``amcl``) runs the motion model, the likelihood field and the estimate in
compiled kernels (sim.estimation.amcl_kernel); ``PlainAmcl`` is the same filter in numpy, the
reference the kernels are held to (recorded ticks) and the baseline of ``epso-sim bench``'s
estimators part. Both draw the same random numbers in the same order. A map too big for one
distance raster (epso.maps.tiled) is looked up through the grid's own queries instead.
"""

from __future__ import annotations

import numpy as np

import sim.estimation.amcl_kernel as kernel
from sim.estimation.base import EstimatorContext, Measurements, body_increments, move, wrap

PARTICLES = 200
ALPHA = (0.05, 0.02, 0.08, 0.02)
"""amcl's odom_alpha1..4: σ of travel from travel and from turn, σ of turn from turn and from travel."""
SIGMA_HIT = 0.1
"""Likelihood-field σ (m)."""
Z_RAND = 0.05
"""Weight of the uniform part of the beam model (unmapped obstacles, spurious returns)."""
UPDATE_MIN_D, UPDATE_MIN_A = 0.05, 0.05
INIT_SIGMA = (0.02, 0.01)
"""Spread of the initial particles around the known start (m, rad)."""


class Amcl:
    """Particle filters of every robot, batched over robots; the per-particle loops compiled."""

    def __init__(self, ctx: EstimatorContext) -> None:
        from epso.planners.mapcache import map_cache

        self.ctx, self.rng = ctx, ctx.rng
        self.grid = map_cache(ctx.scenario, 0.1).grid
        R = len(ctx.start)
        self.p = np.repeat(np.asarray(ctx.start, dtype=float)[:, None, :], PARTICLES, axis=1)
        self.p[..., :2] += INIT_SIGMA[0] * self.rng.standard_normal((R, PARTICLES, 2))
        self.p[..., 2] += INIT_SIGMA[1] * self.rng.standard_normal((R, PARTICLES))
        self.logw = np.zeros((R, PARTICLES))
        self.since = np.zeros((R, 2))
        self.hit_var = max(SIGMA_HIT, ctx.noise.get("range", 0.0)) ** 2
        field = getattr(self.grid, "distance", None)
        self.field = None if field is None else np.ascontiguousarray(field, dtype=float)
        self.alpha = np.array(ALPHA, dtype=float)

    def update(self, m: Measurements) -> np.ndarray:
        """Move every particle by the odometry; correct and resample the robots that moved enough."""
        ds, dth = body_increments(self.ctx, m.wheel_delta)
        self._motion(ds, dth)
        self.since += np.column_stack([np.abs(ds), np.abs(dth)])
        due = (self.since[:, 0] >= UPDATE_MIN_D) | (self.since[:, 1] >= UPDATE_MIN_A)
        scan = m.rays if m.scan is None else m.scan
        for r in np.flatnonzero(due):
            self._sense(int(r), scan[r])
            self.since[r] = 0.0
        return self.estimate()

    def _motion(self, ds: np.ndarray, dth: np.ndarray) -> None:
        """amcl's odometry motion model: each particle moved by the increment plus noise growing with it."""
        shape = self.p.shape[:2]
        z_ds, z_dth = self.rng.standard_normal(shape), self.rng.standard_normal(shape)
        kernel.motion(self.p, ds, dth, z_ds, z_dth, self.alpha)

    def _sense(self, r: int, rays: np.ndarray) -> None:
        """Weigh robot r's particles by the likelihood field at its hit rays' end points; resample when degenerate."""
        ctx = self.ctx
        angles, far = (ctx.ray_angle, ctx.ray_range) if ctx.scan_angle is None else (ctx.scan_angle, ctx.scan_range)
        use = (rays >= 0) & (rays < far - 1e-6)
        if not np.count_nonzero(use):
            return
        self._likelihood(r, angles[use], ctx.robot_radius + rays[use])
        w, ess = self._normalise(r)
        if ess < 0.5 * PARTICLES:
            self.p[r] = self.p[r, _low_variance(w, self.rng)]
            self.logw[r] = 0.0

    def _likelihood(self, r: int, angles: np.ndarray, reach: np.ndarray) -> None:
        """Adds to robot r's log weights the likelihood field of its hit rays (angles, reach from the centre)."""
        if self.field is None:
            PlainAmcl._likelihood(self, r, angles, reach)  # type: ignore[arg-type]
            return
        g = self.grid
        kernel.log_likelihood(self.p[r], angles, reach, self.field, float(g.resolution), float(g.width),
                              float(g.height), self.hit_var, Z_RAND, self.logw[r])

    def _normalise(self, r: int) -> tuple[np.ndarray, float]:
        """Robot r's log weights shifted to a maximum of 0; its normalised weights and effective count."""
        w = np.empty(PARTICLES)
        return w, kernel.normalise(self.logw[r], w)

    def estimate(self) -> np.ndarray:
        """Weighted mean pose (R, 3) of every robot's particles."""
        out = np.empty((self.p.shape[0], 3))
        kernel.estimate(self.p, self.logw, out)
        return out


class PlainAmcl(Amcl):
    """The same filter in numpy: the reference of the compiled kernels and the bench's baseline."""

    def _motion(self, ds: np.ndarray, dth: np.ndarray) -> None:
        """amcl's odometry motion model: each particle moved by the increment plus noise growing with it."""
        a1, a2, a3, a4 = ALPHA
        shape = self.p.shape[:2]
        sd = (a1 * np.abs(ds) + a2 * np.abs(dth))[:, None]
        sa = (a3 * np.abs(dth) + a4 * np.abs(ds))[:, None]
        n_ds = ds[:, None] + sd * self.rng.standard_normal(shape)
        n_dth = dth[:, None] + sa * self.rng.standard_normal(shape)
        self.p = move(self.p, n_ds, n_dth)

    def _likelihood(self, r: int, angles: np.ndarray, reach: np.ndarray) -> None:
        """Adds to robot r's log weights the likelihood field of its hit rays (angles, reach from the centre)."""
        ang = self.p[r, :, 2:3] + angles[None, :]
        ends = self.p[r, :, None, :2] + reach[None, :, None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        dist = np.abs(self.grid.signed_distance(ends.reshape(-1, 2))).reshape(ends.shape[:2])
        like = (1 - Z_RAND) * np.exp(-0.5 * dist * dist / self.hit_var) + Z_RAND
        self.logw[r] += np.log(like).sum(axis=1)

    def _normalise(self, r: int) -> tuple[np.ndarray, float]:
        """Robot r's log weights shifted to a maximum of 0; its normalised weights and effective count."""
        self.logw[r] -= self.logw[r].max()
        w = np.exp(self.logw[r])
        w /= w.sum()
        return w, 1.0 / float((w * w).sum())

    def estimate(self) -> np.ndarray:
        """Weighted mean pose (R, 3) of every robot's particles."""
        w = np.exp(self.logw - self.logw.max(axis=1, keepdims=True))
        w /= w.sum(axis=1, keepdims=True)
        xy = np.einsum("rn,rnk->rk", w, self.p[..., :2])
        yaw = np.arctan2((w * np.sin(self.p[..., 2])).sum(1), (w * np.cos(self.p[..., 2])).sum(1))
        return np.column_stack([xy, wrap(yaw)])


def _low_variance(w: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices of a low-variance (systematic) resample of normalised weights ``w``."""
    n = len(w)
    positions = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(w), positions), n - 1)
