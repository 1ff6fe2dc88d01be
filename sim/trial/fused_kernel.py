"""The fused tick's compiled half: one numba call per control tick that advances the backend by the
last tick's wheel commands, observes, tracks (pure pursuit), avoids (``yield`` or ``none``), turns
the twist into wheel rates, holds stopped robots and does the monitor's per-tick bookkeeping.

Each stage is the very kernel its plain stage calls (sim.control.pursuit_kernel.tick and rewind,
sim.avoidance.yielding.nothing_near / yield_tick, sim.scene.diffdrive._wheel_rates,
sim.trial.monitor.bookkeep, sim.backends.mujoco_kernel's substeps and observe, the twin's
sim.backends.kinematic_kernel.twin_advance), called in the plain loop's order on state arrays
kept in place, so the arithmetic is the plain loop's; sim.trial.fused is the Python around it.
Argument groups: ``P`` the paths and pursuit vector, ``T`` the tracker state, ``A`` the yield
constants, fan and map, ``S`` the avoidance state, ``B`` the monitor's arrays, ``O`` the observation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim.avoidance.yielding import nothing_near, yield_tick
from sim.backends.kinematic_kernel import finite, twin_advance
from sim.backends.mujoco_kernel import observe_state, substeps_far, substeps_near
from sim.control.pursuit_kernel import rewind, tick
from sim.scene.diffdrive import _wheel_rates
from sim.scene.robot import ray_distances
from sim.trial.monitor import bookkeep

MODE_NONE, MODE_YIELD = 0, 1
"""Avoidance modes with a compiled step (others take the plain path)."""
UNSTABLE, REFUSED = 1 << 8, 1 << 9
"""Flags above bookkeep's (sim.trial.monitor): NaN or a physics warning observed (nothing decided),
the twin refused NaN wheel commands (nothing advanced)."""


@njit(cache=True)
def decide(P, T, A, S, B, O, mode, wheels, t, row):  # noqa: ANN001, PLR0913
    """sim.trial.loop.decide, Avoider and Monitor.update's compiled part on the observation ``O`` =
    (pose, speed, rays): the new tracker state into ``T``, avoidance state into ``S``, the wheel rates
    into ``wheels``, the buffers' ``row``; returns bookkeep's flags."""
    points, tangents, arc, length, last, ds, prm, dt = P
    progress, rotating, arrived, v_cmd, out, target, tflags = T
    yielding, partner, hold, side, offset, phase, stopped, squeeze = S
    pose, speed, rays = O
    R = pose.shape[0]
    for i in range(R):
        if squeeze[i] != 0:  # avoidance drove it back along its path: find its progress again
            mask = squeeze > 0
            rewind(points, arc, last, pose, mask, progress)
            break
    tick(points, tangents, arc, length, last, ds, prm, dt, pose, speed, offset, progress, rotating, arrived, v_cmd,
         out, target, tflags)
    for i in range(R):
        progress[i], rotating[i], arrived[i], v_cmd[i] = out[5, i], tflags[0, i], tflags[1, i], out[0, i]
    v, omega = out[0], out[1]
    K, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel = A
    if mode == MODE_YIELD and not nothing_near(yielding, offset, stopped, rays, pose, K.slow_gap + K.radius,
                                               K.reach):
        v, omega, y2, p2, h2, s2, o2, st2, q2 = yield_tick(
            K, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, yielding, partner, hold, side, offset,
            stopped, squeeze, rays, pose, v, omega, dt, arrived)
        yielding[:] = y2
        partner[:] = p2
        hold[:] = h2
        side[:] = s2
        offset[:] = o2
        stopped[:] = st2
        squeeze[:] = q2
    wheels[:] = _wheel_rates(v, omega, wheel[0], wheel[1], wheel[2])
    reached, stuck, best, last_t, active, active_now, idle, excused, any_stuck, eps, stuck_time = B[:11]
    positions, cross_track, yaw, speeds = B[11:]
    if any_stuck:
        for i in range(R):
            if stuck[i]:
                wheels[i, 0], wheels[i, 1] = 0.0, 0.0
    return bookkeep(t, pose, out[2], progress, arrived, yielding, phase, stopped, squeeze, speed, excused,
                    positions[row], cross_track[row], yaw[row], speeds[row], reached, stuck, best, last_t, active,
                    active_now, idle, eps, stuck_time)


@njit(cache=True)
def observed_badly(pose: np.ndarray, warn_number: np.ndarray, warn_ids: np.ndarray) -> bool:
    """NaN or inf in the poses, or one of the physics warnings counted (Monitor.unstable's test)."""
    for i in range(pose.shape[0]):
        for j in range(3):
            if not math.isfinite(pose[i, j]):
                return True
    for k in range(warn_ids.shape[0]):
        if warn_number[warn_ids[k]] != 0:
            return True
    return False


@njit(cache=True)
def mujoco_tick(go, near, M, P, T, A, S, B, O, mode, wheels, t, row):  # noqa: ANN001, PLR0913
    """If ``go``: the MuJoCo backend's advance by ``wheels`` (contacts read when ``near``); then observe
    into ``O`` and, unless the observation is unstable (returns UNSTABLE), ``decide``. ``M`` is the
    backend's views: model, data, flags view, flags on/off, force, velocity, power, first power row,
    substeps, ncon, contacts, geom column, geom robot/static, touching, touched, ctrl, actuators,
    qpos, qvel, qpos/qvel addresses, sensordata, ray rows, ray range, warning counts and ids."""
    (m, d, dflags, on, off, force, velocity, power, row0, n, ncon, contacts, geom_col, geom_robot, geom_static,
     touching, touched, ctrl, act, qpos, qvel, qpos_adr, qvel_adr, sensordata, ray_rows, ray_range, warn_number,
     warn_ids) = M
    pose, speed, rays = O[0], O[1], O[2]
    q = O[3]
    if go:
        for i in range(act.shape[0]):
            ctrl[act[i, 0]], ctrl[act[i, 1]] = wheels[i, 0], wheels[i, 1]
        if near:
            substeps_near(m, d, dflags, on, off, force, velocity, power, row0, n, ncon, contacts, geom_col,
                          geom_robot, geom_static, touching, touched)
        else:
            substeps_far(m, d, dflags, on, off, force, velocity, power, row0, n)
    p2, s2, q2, r2 = observe_state(qpos, qvel, qpos_adr, qvel_adr, sensordata, ray_rows, ray_range)
    pose[:] = p2
    speed[:] = s2
    q[:] = q2
    rays[:] = r2
    if observed_badly(pose, warn_number, warn_ids):
        return UNSTABLE
    return decide(P, T, A, S, B, (pose, speed, rays), mode, wheels, t, row)


@njit(cache=True)
def twin_tick(go, W, P, T, A, S, B, O, mode, wheels, t, row):  # noqa: ANN001, PLR0913
    """If ``go``: the twin's check and advance by ``wheels`` (REFUSED for NaN: nothing moves); then its
    observation (poses, twist speed, rays from MuJoCo) and ``decide``. ``W`` is the twin's arrays:
    last wheels, twist v and ω, z of the free joints, energy, drive inertia, (damping, rolling, max
    torque), wheel radius, track, dt, model, data, qpos, qpos addresses, sensordata, ray rows, range."""
    (last_wheels, v, w, z0, energy, inertia, drive, radius, track, dt, m, d, qpos, qpos_adr, sensordata, ray_rows,
     ray_range) = W
    pose, rays, q = O[0], O[2], O[3]
    if go:
        if not finite(wheels):
            return REFUSED
        twin_advance(wheels, last_wheels, pose, v, w, q, z0, energy, inertia, drive, radius, track, dt, m, d, qpos,
                     qpos_adr)
    rays[:] = ray_distances(sensordata, ray_rows, ray_range)
    for i in range(pose.shape[0]):
        for j in range(3):
            if not math.isfinite(pose[i, j]):
                return UNSTABLE
    return decide(P, T, A, S, B, (pose, v, rays), mode, wheels, t, row)
