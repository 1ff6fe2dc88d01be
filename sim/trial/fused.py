"""The fused tick: the trial loop's stages as one compiled call per tick, where every stage has a kernel.

sim.trial.loop's plain loop is the reference: observe, sense, decide, hook, monitor, advance,
each a Python call on its stage. Where the configured stages all have compiled steps (the MuJoCo
backend or the kinematic twin, pure pursuit, avoidance ``yield`` or ``none``, the perfect robot,
no observer), ``fused_tick`` returns a ``FusedTick`` whose ``run`` does the same tick as one
numba call (sim.trial.fused_kernel): the backend's advance by the last tick's wheel commands, then
this tick's observation, tracking, avoidance, wheel rates and bookkeeping. Only what is Python
by nature stays here: the control hook, the monitor's rare events, progress, the contact gate,
the touch feed and the energy batches. Anything else (realism, an observer, the timed tracker,
thesis and orca avoidance, another backend) returns None: the plain loop runs it.

The state the stages keep between ticks lives in arrays updated in place for the run and is
written back into the stages (tracker and avoidance state, the backend's counters) at the end,
so a trial's result is assembled from the same objects as after the plain loop.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from sim.avoidance.common import AvoidanceState
from sim.avoidance.none import NoAvoidance
from sim.avoidance.room import probe_offsets
from sim.avoidance.yield_pairs import yield_constants
from sim.avoidance.yielding import AHEAD, YieldAvoidance
from sim.backends import Observation
from sim.backends.kinematic import KinematicBackend
from sim.backends.mujoco import ENERGY_BATCH_TICKS, MujocoBackend
from sim.control.pursuit import ControllerState
from sim.control.tracker import PursuitTracker
from sim.trial.fused_kernel import MODE_NONE, MODE_YIELD, REFUSED, UNSTABLE, mujoco_tick, twin_tick
from sim.trial.monitor import IDLE, Monitor

MODES = {YieldAvoidance: MODE_YIELD, NoAvoidance: MODE_NONE}
"""Avoidance mode classes (exactly these, not subclasses) whose step the fused tick compiles."""


def fused_tick(backend: Any, track: Any, avoid: Any, feed: Any, real: Any) -> FusedTick | None:
    """The fused tick for these stages, or None when one of them has no compiled step."""
    if feed is not None or real is not None or type(track) is not PursuitTracker:
        return None
    mode = MODES.get(type(avoid.mode))
    if mode is None or type(backend) not in (MujocoBackend, KinematicBackend):
        return None
    return FusedTick(backend, track, avoid, mode)


class FusedTick:
    """The compiled tick's arguments, kept for the run (see the module docstring)."""

    def __init__(self, backend: Any, track: PursuitTracker, avoid: Any, mode: int) -> None:
        self.backend, self.track, self.avoid, self.mode = backend, track, avoid, mode
        R = backend.n_robots
        p, c = track.paths, track.state
        self.P = (p.points, p.tangents, p.arc, p.length, p.last, float(p.ds), track.params.vector, float(track.dt))
        self.T = (c.progress.copy(), c.rotating.copy(), c.arrived.copy(), c.v_cmd.copy(), np.empty((6, R)),
                  np.empty((R, 2)), np.empty((2, R), np.bool_))
        m = avoid.mode
        k = getattr(m, "k", None) or yield_constants(m.params, m.rays.mount_radius)
        f = getattr(m, "field", None)
        none = np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 3)), False
        centre, half, circles, present = none if f is None else (f.centre, f.half, f.circles, f.present)
        lat = getattr(m, "lat", probe_offsets(m.params.yield_offset))
        self.A = (k, m.rays.cos, m.rays.sin, AHEAD, lat, centre, half, circles, bool(present),
                  tuple(float(x) for x in avoid.wheel))
        s = avoid.state
        self.S = tuple(a.copy() for a in (s.yielding, s.partner, s.hold, s.side, s.offset, s.phase, s.stopped,
                                          s.squeeze))
        self.rest = (s.turn_dir, s.escape_left)
        """Thesis fields, which neither compiled mode changes."""
        self.wheels = np.zeros((R, 2))
        view = backend.view
        ix = view.index
        K = ix.ray_rows.shape[1]
        self.O = (np.zeros((R, 3)), np.zeros(R), np.zeros((R, K)), np.zeros((R, 7)))
        self.prev_pose = np.zeros((R, 3))
        self.twin = type(backend) is KinematicBackend
        self.near = False
        """Whether the last advance read contacts (the MuJoCo backend's ContactGate said a touch was possible)."""
        if self.twin:
            b, dm = backend, backend.drive
            self.O = (b.pose.copy(), b.v.copy(), self.O[2], b.q.copy())
            self.W = (b.wheels.copy(), b.v.copy(), b.w.copy(), b.z0, b.energy_j.copy(), dm.inertia,
                      np.array([dm.damping, dm.rolling, dm.max_torque]), float(b.geometry.wheel_radius),
                      float(b.geometry.track), float(b.dt), b.model._address, b.data._address, view.qpos,
                      ix.qpos_adr, view.sensordata, ix.ray_rows, float(ix.ray_range))
        else:
            self.M = self._mujoco_views(backend)

    @staticmethod
    def _mujoco_views(b: MujocoBackend) -> list[Any]:
        """mujoco_tick's backend group (its ``row0`` slot, index 8, is set every tick)."""
        v, w, ix = b.step_views, b.view, b.view.index
        return [v.model, v.data, v.disableflags, b.flags, b.flags_nosensor, v.force, v.velocity, b.power, 0,
                b.substeps, v.ncon, v.contacts, v.geom_col, b.geom_robot, b.geom_static, b.touching, b.touched,
                w.ctrl, ix.actuator, w.qpos, w.qvel, ix.qpos_adr, ix.qvel_adr, w.sensordata, ix.ray_rows,
                float(ix.ray_range), b.warn_number, b.warn_ids]

    def _bookkeeping(self, monitor: Monitor) -> tuple[Any, ...]:
        """decide's monitor group (the buffers may have grown, the stuck flag changed)."""
        b, s = monitor.buffers, monitor.settings
        return (monitor.reached, monitor.stuck, monitor.best, monitor.last_progress_t, monitor.active,
                monitor._active_now, monitor._idle, monitor._no_excuse, bool(monitor._any_stuck),
                float(s.progress_epsilon_m), float(s.stuck_time_s), b.positions, b.cross_track, b.yaw, b.speed)

    def avoidance_state(self) -> AvoidanceState:
        """The avoidance state now, as the plain stage holds it (copies)."""
        y, p, h, side, off, phase, stopped, sq = (a.copy() for a in self.S)
        return AvoidanceState(y, p, h, side, off, phase, self.rest[0], self.rest[1], stopped, sq)

    def observation(self) -> Observation:
        """This tick's observation (views of the run's arrays)."""
        pose, speed, rays, q = self.O
        return Observation(pose, self.W[1] if self.twin else speed, q, rays)

    def _call(self, go: bool, monitor: Monitor, t: float) -> tuple[int, int]:
        """One compiled tick (advance if ``go``, observe, decide at time ``t``); (flags, buffer row)."""
        row = monitor.next_row()
        B = self._bookkeeping(monitor)
        if self.twin:
            return twin_tick(go, self.W, self.P, self.T, self.A, self.S, B, self.O, self.mode, self.wheels, t,
                             row), row
        b = self.backend
        near = self.near = go and b.gate.near(self.O[0])
        self.M[8] = b.power_tick * b.substeps
        return mujoco_tick(go, near, tuple(self.M), self.P, self.T, self.A, self.S, B, self.O, self.mode,
                           self.wheels, t, row), row

    def _advanced(self, monitor: Monitor) -> None:
        """After an advance: the backend's counters and energy batch, touches fed and their events."""
        b, pose = self.backend, self.O[0]
        if self.twin:
            b.steps += 1
            b.sim_time = b.steps * b.dt
            if b.gate.near(pose):
                monitor.contacts(monitor.touch(b.gate.overlaps(pose), b.sim_time), b.sim_time, self.prev_pose)
            return
        began = b._feed_touches(monitor.touch) if self.near else None
        b.power_tick += 1
        if b.power_tick == ENERGY_BATCH_TICKS:
            b._sum_energy()
        b.steps += b.substeps
        b.sim_time = b.steps * b.timestep
        if began is not None:
            monitor.contacts(began, b.sim_time, self.prev_pose)

    def run(self, monitor: Monitor, hook: Callable | None, progress: Callable | None,
            limit: float) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The loop (sim.trial.loop.run_loop's order); returns final pose, arrived, wall and CPU seconds."""
        t0, c0 = time.perf_counter(), time.process_time()
        b, next_report = self.backend, 0.0
        flags, row = self._call(False, monitor, b.sim_time)
        while True:
            if flags & UNSTABLE:
                monitor.unstable(self.observation(), b)
                break
            if hook is not None:
                hook(b.sim_time, self.wheels)
            monitor.handle(flags, row, b.sim_time, self.O[0], self.T[2], self.avoidance_state() if flags & IDLE
                           else None)
            if progress is not None and b.sim_time >= next_report:
                progress(b.sim_time, limit)
                next_report += 1.0
            if monitor.finished(b.sim_time):
                break
            self.prev_pose[:] = self.O[0]
            t_next = (b.steps + (1 if self.twin else b.substeps)) * (b.dt if self.twin else b.timestep)
            flags, row = self._call(True, monitor, t_next)
            if flags & REFUSED:
                monitor.fail(b.check_commands(self.wheels) or "the backend refused the wheel commands")
                break
            self._advanced(monitor)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if progress is not None:
            progress(b.sim_time, limit)
        self._write_back()
        return self.O[0].copy(), self.T[2].copy(), wall, cpu

    def _write_back(self) -> None:
        """The run's state into the stages, as the plain loop leaves them."""
        progress, rotating, arrived, v_cmd = (a.copy() for a in self.T[:4])
        self.track.state = ControllerState(progress, rotating, arrived, v_cmd)
        self.avoid.state = self.avoidance_state()
        b = self.backend
        if self.twin:
            pose, v, q = self.O[0].copy(), self.W[1].copy(), self.O[3].copy()
            b.pose, b.v, b.w, b.q = pose, v, self.W[2].copy(), q
            b.wheels, b.energy_j = self.W[0].copy(), self.W[4].copy()
        else:
            b.pose = self.O[0].copy()


__all__ = ["FusedTick", "fused_tick"]
