"""The fused tick's compiled half: ticks of the trial loop in one numba call, each advancing the
backend by the last tick's wheel commands, observing, tracking (pure pursuit), avoiding (``yield``
or ``none``), turning the twist into wheel rates, holding stopped robots and doing the monitor's
per-tick bookkeeping, until Python is needed (``must_stop`` and the stop conditions of the runs).

Each stage is the very kernel its plain stage calls (sim.control.pursuit_kernel.tick and rewind,
sim.avoidance.yielding.nothing_near / yield_tick, sim.scene.diffdrive.wheel_rates,
sim.trial.monitor.bookkeep, sim.backends.mujoco_kernel's substeps and observe, the twin's
sim.backends.kinematic_kernel.twin_advance, sim.backends.proximity's gate), called in the plain
loop's order on state arrays kept in place, so the arithmetic is the plain loop's;
sim.trial.fused is the Python around it. The runs take flat argument lists: numba unboxes arrays
and scalars fast, tuples slowly (≈ 30 µs a call for the grouped version against a few µs).
Inside, ``decide`` takes groups: ``P`` the paths and pursuit vector, ``T`` the tracker state,
``A`` the yield constants, fan, map and wheel constants, ``S`` the avoidance state, ``B`` the
monitor's arrays, ``O`` the observation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim.avoidance.yield_pairs import YieldConstants
from sim.avoidance.yielding import nothing_near, yield_tick
from sim.backends.kinematic_kernel import finite, twin_advance
from sim.backends.mujoco_kernel import observe_state, substeps_far, substeps_near
from sim.backends.proximity import gate_near, overlap_flags
from sim.control.pursuit_kernel import rewind, tick
from sim.scene.diffdrive import wheel_rates
from sim.scene.robot import ray_distances
from sim.trial.monitor import ALL_DONE, ARRIVED, AVOIDANCE_CHANGED, IDLE, bookkeep

MODE_NONE, MODE_YIELD = 0, 1
"""Avoidance modes with a compiled step (others take the plain path)."""
UNSTABLE, REFUSED, TOUCHED = 1 << 8, 1 << 9, 1 << 10
"""Flags above bookkeep's (sim.trial.monitor): NaN or a physics warning observed (nothing decided),
the twin refused NaN wheel commands (nothing advanced), the last advance has touch flags to feed."""


@njit(cache=True)
def copy1(dst: np.ndarray, src: np.ndarray) -> None:
    """``dst[:] = src`` for 1-d arrays of one shape: numba's slice assignment compiles its shape-mismatch
    message (str, join: about 4 s of a clean cache's compile) into every kernel that uses it."""
    for i in range(dst.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def copy2(dst: np.ndarray, src: np.ndarray) -> None:
    """``dst[:] = src`` for 2-d arrays of one shape (see copy1)."""
    for i in range(dst.shape[0]):
        for j in range(dst.shape[1]):
            dst[i, j] = src[i, j]


@njit(cache=True)
def decide(P, T, A, S, B, O, mode, wheels, t, row):  # noqa: ANN001, PLR0913
    """sim.trial.loop.decide, Avoider and Monitor.update's compiled part on the observation ``O`` =
    (pose, speed, rays): the new tracker state into ``T``, avoidance state into ``S``, the wheel rates
    into ``wheels``, the buffers' ``row``; returns bookkeep's flags. (``inline="always"`` would skip its own
    compile, a few s of a clean cache, but lets LLVM optimise it across the tick: not taken untested.)"""
    points, tangents, arc, length, last, ds, prm, dt = P
    progress, rotating, arrived, v_cmd, out, target, tflags = T
    yielding, partner, hold, side, offset, phase, stopped, squeeze, av_active, giving_way = S
    pose, speed, rays = O
    R = pose.shape[0]
    for i in range(R):
        if giving_way[i]:  # avoidance drove it back along its path: find its progress again
            rewind(points, arc, last, pose, giving_way, progress)
            break
    tick(points, tangents, arc, length, last, ds, prm, dt, pose, speed, offset, progress, rotating, arrived, v_cmd,
         out, target, tflags)
    for i in range(R):
        progress[i], rotating[i], arrived[i], v_cmd[i] = out[5, i], tflags[0, i], tflags[1, i], out[0, i]
    v, omega = out[0], out[1]
    K, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel = A
    if mode == MODE_YIELD and not nothing_near(yielding, offset, stopped, rays, pose, K.slow_gap + K.radius,
                                               K.reach):
        v, omega, y2, p2, h2, s2, o2, st2, q2, a2, g2 = yield_tick(
            K, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, yielding, partner, hold, side, offset,
            stopped, squeeze, rays, pose, v, omega, dt, arrived)
        copy1(yielding, y2)
        copy1(partner, p2)
        copy1(hold, h2)
        copy1(side, s2)
        copy1(offset, o2)
        copy1(stopped, st2)
        copy1(squeeze, q2)
        copy1(av_active, a2)
        copy1(giving_way, g2)
    copy2(wheels, wheel_rates(v, omega, wheel[0], wheel[1], wheel[2]))
    reached, stuck, best, last_t, active, active_now, idle, excused, any_stuck, eps, stuck_time = B[:11]
    positions, cross_track, yaw, speeds = B[11:]
    if any_stuck:
        for i in range(R):
            if stuck[i]:
                wheels[i, 0], wheels[i, 1] = 0.0, 0.0
    return bookkeep(t, pose, out[2], progress, arrived, av_active, giving_way, speed, excused, positions[row],
                    cross_track[row], yaw[row], speeds[row], reached, stuck, best, last_t, active, active_now, idle,
                    eps, stuck_time)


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
def constants(k: np.ndarray) -> YieldConstants:
    """The yield constants from their vector (``YieldConstants`` field order): arrays unbox fast, tuples do not."""
    return YieldConstants(k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8], k[9], k[10], k[11], k[12], k[13],
                          k[14], k[15])


@njit(cache=True)
def groups(  # noqa: PLR0913
    points, tangents, arc, length, last, ds, prm, dt, progress, rotating, arrived, v_cmd, out, target, tflags,  # noqa: ANN001
    kvec, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel, yielding, partner, hold, side, offset,  # noqa: ANN001
    phase, stopped, squeeze, av_active, giving_way, reached, stuck, best, last_t, active, active_now, idle,  # noqa: ANN001
    excused, any_stuck, eps, stuck_time, positions, cross_track, yaw, speeds,  # noqa: ANN001
):
    """``decide``'s groups P, T, A, S, B from a run's flat arguments, in the order ``decide`` unpacks them:
    the one place both runs pack them (made once a run: every member is an array or a scalar the run
    does not rebind)."""
    P = (points, tangents, arc, length, last, ds, prm, dt)
    T = (progress, rotating, arrived, v_cmd, out, target, tflags)
    A = (constants(kvec), cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel)
    S = (yielding, partner, hold, side, offset, phase, stopped, squeeze, av_active, giving_way)
    B = (reached, stuck, best, last_t, active, active_now, idle, excused, any_stuck, eps, stuck_time,
         positions, cross_track, yaw, speeds)
    return P, T, A, S, B


@njit(cache=True)
def must_stop(flags: int, arrived: np.ndarray, stuck: np.ndarray, idle: np.ndarray) -> bool:
    """After ``decide``: whether Python has events to handle (avoidance on/off, an arrival, a robot
    about to be given up as stuck) or the trial is over because every robot is done."""
    if flags & (AVOIDANCE_CHANGED | ARRIVED | ALL_DONE):
        return True
    if flags & IDLE:
        for i in range(idle.shape[0]):
            if idle[i] and not arrived[i] and not stuck[i]:
                return True
    return False


@njit(cache=True)
def mujoco_run(  # noqa: PLR0913
    go, one, steps, power_tick, count, nrows, grow, stop_t, any_stuck, active, positions, cross_track, yaw,  # noqa: ANN001
    speeds,  # noqa: ANN001
    m, d, dflags, on, off, force, velocity, power, n, batch, timestep, ncon, contacts, geom_col, geom_robot,  # noqa: ANN001
    geom_static, touching, touched, ctrl, act, qpos, qvel, qpos_adr, qvel_adr, sensordata, ray_rows, ray_range,  # noqa: ANN001
    warn_number, warn_ids, gaps, travel, margin, bound, f_centre, f_half, f_circles, prev_pose,  # noqa: ANN001
    points, tangents, arc, length, last, ds, prm, dt, progress, rotating, arrived, v_cmd, out, target,  # noqa: ANN001
    tflags, kvec, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel, yielding, partner,  # noqa: ANN001
    hold, side, offset, phase, stopped, squeeze, av_active, giving_way, reached, stuck, best, last_t,  # noqa: ANN001
    active_now, idle, excused,  # noqa: ANN001
    eps, stuck_time, pose, speed, rays, q, mode, wheels,  # noqa: ANN001
):
    """Ticks of the MuJoCo backend until Python is needed: each (if ``go``; always after the first)
    the contact gate, the advance by ``wheels`` (MujocoBackend.advance's kernels), then observe and
    ``decide`` into the buffers' next row. Stops after one tick if ``one`` (a control hook), else on
    an event, a touch, the end, sim time ``stop_t`` (progress, time limit), a full energy batch or
    full buffers. Returns (flags, steps, power_tick, count, row); flags has TOUCHED when the last
    advance fed touch flags, UNSTABLE when its observation is (nothing decided then)."""
    P, T, A, S, B = groups(
        points, tangents, arc, length, last, ds, prm, dt, progress, rotating, arrived, v_cmd, out, target, tflags,
        kvec, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel, yielding, partner, hold, side, offset,
        phase, stopped, squeeze, av_active, giving_way, reached, stuck, best, last_t, active, active_now, idle,
        excused, any_stuck, eps, stuck_time, positions, cross_track, yaw, speeds)
    while True:
        touch = False
        if go:
            copy2(prev_pose, pose)
            for i in range(act.shape[0]):
                ctrl[act[i, 0]], ctrl[act[i, 1]] = wheels[i, 0], wheels[i, 1]
            row0 = power_tick * n
            if gate_near(gaps, pose, travel, margin, bound, f_centre, f_half, f_circles):
                substeps_near(m, d, dflags, on, off, force, velocity, power, row0, n, ncon, contacts, geom_col,
                              geom_robot, geom_static, touching, touched)
                for k in range(n):
                    touch = touch or touched[k]
            else:
                substeps_far(m, d, dflags, on, off, force, velocity, power, row0, n)
            power_tick += 1
            steps += n
        go = True
        t = steps * timestep
        p2, s2, q2, r2 = observe_state(qpos, qvel, qpos_adr, qvel_adr, sensordata, ray_rows, ray_range)
        copy2(pose, p2)
        copy1(speed, s2)
        copy2(q, q2)
        copy2(rays, r2)
        if observed_badly(pose, warn_number, warn_ids):
            return UNSTABLE | (TOUCHED if touch else 0), steps, power_tick, count, count
        row = min(count, nrows - 1)
        flags = decide(P, T, A, S, B, (pose, speed, rays), mode, wheels, t, row)
        count = row + 1
        if (one or touch or must_stop(flags, arrived, stuck, idle) or t >= stop_t or power_tick == batch
                or (grow and count == nrows)):
            return flags | (TOUCHED if touch else 0), steps, power_tick, count, row


@njit(cache=True)
def twin_run(  # noqa: PLR0913
    go, one, steps, count, nrows, grow, stop_t, any_stuck, active, positions, cross_track, yaw, speeds,  # noqa: ANN001
    last_wheels, v, w, z0, energy, inertia, drive, radius, track, tick_s, m, d, qpos, qpos_adr, sensordata,  # noqa: ANN001
    ray_rows, ray_range, gaps, travel, margin, bound, f_centre, f_half, f_circles, prev_pose, touching,  # noqa: ANN001
    points, tangents, arc, length, last, ds, prm, dt, progress, rotating, arrived, v_cmd, out, target,  # noqa: ANN001
    tflags, kvec, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel, yielding, partner,  # noqa: ANN001
    hold, side, offset, phase, stopped, squeeze, av_active, giving_way, reached, stuck, best, last_t,  # noqa: ANN001
    active_now, idle, excused,  # noqa: ANN001
    eps, stuck_time, pose, speed, rays, q, mode, wheels,  # noqa: ANN001
):
    """mujoco_run for the twin: each tick (if ``go``) the check (REFUSED for NaN: nothing moves) and
    advance by ``wheels`` (drive = damping, rolling, max torque), the contact gate and the overlap
    flags into ``touching`` (R, 2) (TOUCHED if any), then its observation (poses, the twist's v as
    the speed, rays from MuJoCo) and ``decide``. Returns (flags, steps, count, row)."""
    P, T, A, S, B = groups(
        points, tangents, arc, length, last, ds, prm, dt, progress, rotating, arrived, v_cmd, out, target, tflags,
        kvec, cos_k, sin_k, ahead, lat, centre, half, circles, has_map, wheel, yielding, partner, hold, side, offset,
        phase, stopped, squeeze, av_active, giving_way, reached, stuck, best, last_t, active, active_now, idle,
        excused, any_stuck, eps, stuck_time, positions, cross_track, yaw, speeds)
    while True:
        touch = False
        if go:
            if not finite(wheels):
                return REFUSED, steps, count, count
            copy2(prev_pose, pose)
            twin_advance(wheels, last_wheels, pose, v, w, q, z0, energy, inertia, drive, radius, track, tick_s, m,
                         d, qpos, qpos_adr)
            steps += 1
            if gate_near(gaps, pose, travel, margin, bound, f_centre, f_half, f_circles):
                touch = overlap_flags(pose, bound, f_centre, f_half, f_circles, touching)
        go = True
        t = steps * tick_s
        copy2(rays, ray_distances(sensordata, ray_rows, ray_range))
        for i in range(pose.shape[0]):
            for j in range(3):
                if not math.isfinite(pose[i, j]):
                    return UNSTABLE | (TOUCHED if touch else 0), steps, count, count
        row = min(count, nrows - 1)
        flags = decide(P, T, A, S, B, (pose, v, rays), mode, wheels, t, row)
        count = row + 1
        if one or touch or must_stop(flags, arrived, stuck, idle) or t >= stop_t or (grow and count == nrows):
            return flags | (TOUCHED if touch else 0), steps, count, row
