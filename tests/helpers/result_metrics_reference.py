"""The result metrics' numpy forms that issue 25 replaced, kept only as the references their tests compare
against (exact equality): the robot-robot metrics before sim.trial.pair_kernel (chunked all-pairs arrays,
a k-d tree per tick beyond 64 robots), and integrated jerk, executed lengths and tracking errors on the whole
(T, R) array."""

from __future__ import annotations

import numpy as np

import sim.trial.nav_metrics as nm
from sim.trial.metrics import CHUNK_ELEMENTS
from sim.trial.standard_metrics import PROXIMITY_GAP_M

PAIR_CHUNK = 1_000_000
"""Robot pairs x ticks per chunk of the pairwise metrics (as the replaced code)."""


def min_separations_reference(traj: np.ndarray) -> np.ndarray:
    """The replaced sim.trial.metrics.min_separations: chunked norms, or a k-d tree per tick beyond 64 robots."""
    T, R, _ = traj.shape
    if R < 2 or T == 0:
        return np.full(R, np.inf)
    if R > 64:
        from scipy.spatial import cKDTree

        out = np.full(R, np.inf)
        for pts in traj:
            d, _ = cKDTree(pts).query(pts, k=2)
            out = np.minimum(out, d[:, 1])
        return out
    out = np.full(R, np.inf)
    step = max(1, CHUNK_ELEMENTS // (R * R))
    for a in range(0, T, step):
        c = traj[a:a + step]
        d = np.linalg.norm(c[:, :, None, :] - c[:, None, :, :], axis=3)
        d[:, np.arange(R), np.arange(R)] = np.inf
        out = np.minimum(out, d.min(axis=(0, 2)))
    return out


def pairwise_reference(pos: np.ndarray, radius: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The replaced sim.trial.standard_metrics._pairwise (least TTC, time near), velocities included."""
    vel = nm.velocities(pos, dt) if len(pos) else pos
    n, R = pos.shape[0], pos.shape[1]
    ttc = nm.min_ttc(pos[:0], vel[:0], pos[:0], vel[:0], np.full(R, 2 * radius), same=True)
    near = np.zeros(R)
    step = max(1, PAIR_CHUNK // max(R * R, 1))
    for a in range(0, n, step):
        p, v = pos[a:a + step], vel[a:a + step]
        ttc = np.minimum(ttc, nm.min_ttc(p, v, p, v, np.full(R, 2 * radius), same=True))
        if R > 1:
            gaps = np.linalg.norm(p[:, :, None, :] - p[:, None, :, :], axis=3) - 2 * radius
            gaps[:, np.arange(R), np.arange(R)] = np.inf
            near += nm.time_near(gaps, 1.0, PROXIMITY_GAP_M)
    return ttc, near * dt


def integrated_jerk_reference(speed: np.ndarray, yaw: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The replaced whole-array sim.trial.nav_metrics.integrated_jerk."""
    if len(speed) < 4:
        return np.zeros(speed.shape[1]), np.zeros(speed.shape[1])
    omega = np.diff(np.unwrap(yaw, axis=0), axis=0) / dt
    lin = np.abs(np.diff(speed, n=2, axis=0)).sum(axis=0) / dt
    ang = np.abs(np.diff(omega, n=2, axis=0)).sum(axis=0) / dt
    return lin, ang


def executed_lengths_reference(traj: np.ndarray) -> np.ndarray:
    """The replaced whole-array sim.trial.metrics.executed_lengths."""
    if len(traj) < 2:
        return np.zeros(traj.shape[1])
    return np.linalg.norm(np.diff(traj, axis=0), axis=2).sum(axis=0)


def tracking_errors_reference(cross_track: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The replaced whole-array sim.trial.metrics.tracking_errors."""
    if len(cross_track) == 0:
        return np.zeros(cross_track.shape[1]), np.zeros(cross_track.shape[1])
    return np.sqrt(np.mean(cross_track**2, axis=0)), cross_track.max(axis=0)

