"""The particle filter's per-tick arithmetic (sim.estimation.amcl), compiled with numba as plain loops.

Three kernels, each following the numpy code of ``PlainAmcl`` operation by operation: the motion
model applied to every particle (the normal draws stay with numpy's Generator, in the same order,
and come in as arrays), the likelihood-field weight of one robot's particles (the bilinear
lookup of epso.maps.occupancy.GridQueries.signed_distance, written out), and the weighted-mean
estimate. Only libm's cos, sin, exp, log and atan2 differ from numpy's, by an ulp at most, the
sums run in order instead of pairwise, and the likelihood takes two shortcuts (its docstring) that
move a log weight by ~1e-13 at most. tests/sim/estimation/test_amcl_ticks.py holds them to
ticks recorded from the numpy filter. Imports numpy and numba only.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def motion(p: np.ndarray, ds: np.ndarray, dth: np.ndarray, z_ds: np.ndarray, z_dth: np.ndarray,
           alpha: np.ndarray) -> None:
    """Particles p (R, N, 3), in place, moved by each robot's increment (ds, dθ) (R,) plus noise:
    standard normals z (R, N) scaled by amcl's alpha1..4 times the increment."""
    for r in range(p.shape[0]):
        sd = alpha[0] * abs(ds[r]) + alpha[1] * abs(dth[r])
        sa = alpha[2] * abs(dth[r]) + alpha[3] * abs(ds[r])
        for n in range(p.shape[1]):
            step = ds[r] + sd * z_ds[r, n]
            turn = dth[r] + sa * z_dth[r, n]
            yaw = p[r, n, 2]
            mid = yaw + 0.5 * turn
            p[r, n, 0] += step * math.cos(mid)
            p[r, n, 1] += step * math.sin(mid)
            a = yaw + turn
            p[r, n, 2] = math.atan2(math.sin(a), math.cos(a))


@numba.njit(cache=True)
def field_distance(dist: np.ndarray, res: float, width: float, height: float, x: float, y: float) -> float:
    """|signed distance| at (x, y): the field's bilinear value inside the world, the distance to it outside."""
    ny, nx = dist.shape
    fx = min(max(x / res - 0.5, 0.0), nx - 1.0)
    fy = min(max(y / res - 0.5, 0.0), ny - 1.0)
    x0 = min(int(fx), nx - 2) if nx > 1 else 0
    y0 = min(int(fy), ny - 2) if ny > 1 else 0
    tx, ty = fx - x0, fy - y0
    x1, y1 = min(x0 + 1, nx - 1), min(y0 + 1, ny - 1)
    val = (dist[y0, x0] * (1 - tx) * (1 - ty) + dist[y0, x1] * tx * (1 - ty)
           + dist[y1, x0] * (1 - tx) * ty + dist[y1, x1] * tx * ty)
    dx = max(max(-x, x - width), 0.0)
    dy = max(max(-y, y - height), 0.0)
    return math.hypot(dx, dy) if dx > 0 or dy > 0 else abs(val)


@numba.njit(cache=True)
def log_likelihood(p: np.ndarray, angles: np.ndarray, reach: np.ndarray, dist: np.ndarray, res: float,
                   width: float, height: float, hit_var: float, z_rand: float, logw: np.ndarray) -> None:
    """Adds to logw (N,) each particle's log likelihood of the hit rays (angles, reach from the centre)
    (K,): a Gaussian of the ray end's distance to the map mixed with the uniform floor ``z_rand``.

    The ray directions come from the particle's and the ray's cos/sin by the angle-sum rule, and the
    rays' likelihoods are multiplied (each is in [z_rand, 1]) and logged once, re-based before the
    product could underflow: one exp per ray instead of exp, log, cos and sin."""
    ca, sa = np.cos(angles), np.sin(angles)
    for n in range(p.shape[0]):
        cy, sy = math.cos(p[n, 2]), math.sin(p[n, 2])
        total, prod = 0.0, 1.0
        for k in range(angles.shape[0]):
            ux, uy = cy * ca[k] - sy * sa[k], sy * ca[k] + cy * sa[k]
            d = field_distance(dist, res, width, height, p[n, 0] + reach[k] * ux, p[n, 1] + reach[k] * uy)
            prod *= (1 - z_rand) * math.exp(-0.5 * d * d / hit_var) + z_rand
            if prod < 1e-200:
                total += math.log(prod)
                prod = 1.0
        logw[n] += total + math.log(prod)


@numba.njit(cache=True)
def normalise(logw: np.ndarray, w: np.ndarray) -> float:
    """Log weights (N,) shifted to a maximum of 0, in place; w (N,) the normalised weights; returns the
    effective particle count 1 / sum(w²)."""
    top = logw[0]
    for n in range(1, logw.shape[0]):
        top = max(top, logw[n])
    total = 0.0
    for n in range(logw.shape[0]):
        logw[n] -= top
        w[n] = math.exp(logw[n])
        total += w[n]
    square = 0.0
    for n in range(logw.shape[0]):
        w[n] /= total
        square += w[n] * w[n]
    return 1.0 / square


@numba.njit(cache=True)
def estimate(p: np.ndarray, logw: np.ndarray, out: np.ndarray) -> None:
    """out (R, 3): each robot's weighted mean position and circular mean heading of its particles."""
    for r in range(p.shape[0]):
        top = logw[r, 0]
        for n in range(1, p.shape[1]):
            top = max(top, logw[r, n])
        total = x = y = s = c = 0.0
        for n in range(p.shape[1]):
            total += math.exp(logw[r, n] - top)
        for n in range(p.shape[1]):
            w = math.exp(logw[r, n] - top) / total
            x += w * p[r, n, 0]
            y += w * p[r, n, 1]
            s += w * math.sin(p[r, n, 2])
            c += w * math.cos(p[r, n, 2])
        yaw = math.atan2(s, c)
        out[r, 0], out[r, 1], out[r, 2] = x, y, math.atan2(math.sin(yaw), math.cos(yaw))
