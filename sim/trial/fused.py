"""The fused tick: the trial loop's stages as compiled calls, where every configured stage has a kernel.

sim.trial.loop's plain loop is the reference: observe, sense, decide, hook, monitor, advance,
each a Python call on its stage. Where the configured stages all have compiled steps (the MuJoCo
backend or the kinematic twin, pure pursuit, avoidance ``yield`` or ``none``, the perfect robot,
no observer), ``fused_tick`` returns a ``FusedTick`` whose ``run`` does the same ticks in numba
(sim.trial.fused_kernel): each tick the contact gate, the backend's advance by the last tick's
wheel commands, then this tick's observation, tracking, avoidance, wheel rates and bookkeeping.
One call runs ticks back to back until Python is needed: the monitor's events, touches, progress,
the energy batch, the end; with a control hook, every tick. Anything else (realism, an observer,
the timed tracker, thesis and orca avoidance, another backend) returns None: the plain loop runs it.

The state the stages keep between ticks lives in arrays updated in place for the run and is
written back into the stages (tracker and avoidance state, the backend's counters and gate) at
the end, so a trial's result is assembled from the same objects as after the plain loop.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from sim.avoidance.common import AvoidanceState
from sim.avoidance.none import NoAvoidance
from sim.avoidance.room import MapField, probe_offsets
from sim.avoidance.yield_pairs import yield_constants
from sim.avoidance.yielding import AHEAD, YieldAvoidance
from sim.backends import Observation
from sim.backends.kinematic import KinematicBackend
from sim.backends.mujoco import ENERGY_BATCH_TICKS, MujocoBackend
from sim.control.pursuit import ControllerState
from sim.control.tracker import PursuitTracker
from sim.trial.fused_kernel import MODE_NONE, MODE_YIELD, REFUSED, TOUCHED, UNSTABLE, mujoco_run, twin_run
from sim.trial.monitor import IDLE, Monitor

MODES = {YieldAvoidance: MODE_YIELD, NoAvoidance: MODE_NONE}
"""Avoidance mode classes (exactly these, not subclasses) whose step the fused tick compiles."""


def fused_tick(backend: Any, track: Any, avoid: Any, monitor: Monitor, feed: Any, real: Any) -> FusedTick | None:
    """The fused tick for these stages, or None when one of them has no compiled step."""
    if feed is not None or real is not None or type(track) is not PursuitTracker:
        return None
    mode = MODES.get(type(avoid.mode))
    if mode is None or type(backend) not in (MujocoBackend, KinematicBackend):
        return None
    return FusedTick(backend, track, avoid, monitor, mode)


class FusedTick:
    """The compiled tick's arguments, kept for the run (see the module docstring)."""

    def __init__(self, backend: Any, track: PursuitTracker, avoid: Any, monitor: Monitor, mode: int) -> None:
        self.backend, self.track, self.avoid, self.monitor, self.mode = backend, track, avoid, monitor, mode
        R = backend.n_robots
        p, c, m, s = track.paths, track.state, avoid.mode, avoid.state
        self.T = (c.progress.copy(), c.rotating.copy(), c.arrived.copy(), c.v_cmd.copy(), np.empty((6, R)),
                  np.empty((R, 2)), np.empty((2, R), np.bool_))
        self.S = tuple(a.copy() for a in (s.yielding, s.partner, s.hold, s.side, s.offset, s.phase, s.stopped,
                                          s.squeeze, s.active, s.giving_way))
        self.rest = (s.turn_dir, s.escape_left)
        """Thesis fields, which neither compiled mode changes."""
        self.wheels = np.zeros((R, 2))
        self.prev_pose = np.zeros((R, 3))
        """The poses before the last advance (where the touches it fed began, as the plain loop records them)."""
        self.twin = type(backend) is KinematicBackend
        view = backend.view
        ix = view.index
        q0 = backend.q if self.twin else np.zeros((R, 7))
        pose0 = backend.pose if self.twin else np.zeros((R, 3))
        self.O = (pose0.copy(), np.zeros(R), np.zeros((R, ix.ray_rows.shape[1])), q0.copy())
        k = getattr(m, "k", None) or yield_constants(m.params, m.rays.mount_radius)
        f = getattr(m, "field", None) or MapField(np.zeros((0, 4)), np.zeros((0, 3)), present=False)
        st = monitor.settings
        common = (p.points, p.tangents, p.arc, p.length, p.last, float(p.ds), track.params.vector, float(track.dt),
                  *self.T, np.array(k, dtype=float), m.rays.cos, m.rays.sin, AHEAD,
                  getattr(m, "lat", probe_offsets(m.params.yield_offset)), f.centre, f.half, f.circles,
                  bool(f.present), np.array(avoid.wheel, dtype=float), *self.S, monitor.reached, monitor.stuck,
                  monitor.best, monitor.last_progress_t, monitor._active_now, monitor._idle, monitor._no_excuse,
                  float(st.progress_epsilon_m), float(st.stuck_time_s), *self.O, mode, self.wheels)
        self.fixed = (*self._twin_group(backend), *common) if self.twin else (*self._mujoco_group(backend), *common)

    def _twin_group(self, b: KinematicBackend) -> tuple[Any, ...]:
        """twin_tick's backend arguments; the twin's state arrays are the run's copies (written back at the end)."""
        dm, view = b.drive, b.view
        self.W = (b.wheels.copy(), b.v.copy(), b.w.copy(), b.z0, b.energy_j.copy())
        self.touching = np.zeros((b.n_robots, 2), bool)
        return (*self.W, dm.inertia, np.array([dm.damping, dm.rolling, dm.max_torque]), float(b.geometry.wheel_radius),
                float(b.geometry.track), float(b.dt), b.model._address, b.data._address, view.qpos,
                view.index.qpos_adr, view.sensordata, view.index.ray_rows, float(view.index.ray_range),
                *self._gate(b), self.touching)

    def _mujoco_group(self, b: MujocoBackend) -> tuple[Any, ...]:
        """mujoco_run's backend arguments: the backend's own views and buffers (it keeps stepping them)."""
        v, w, ix = b.step_views, b.view, b.view.index
        return (v.model, v.data, v.disableflags, b.flags, b.flags_nosensor, v.force, v.velocity, b.power, b.substeps,
                ENERGY_BATCH_TICKS, float(b.timestep), v.ncon, v.contacts, v.geom_col, b.geom_robot, b.geom_static,
                b.touching, b.touched, w.ctrl, ix.actuator, w.qpos, w.qvel, ix.qpos_adr, ix.qvel_adr, w.sensordata,
                ix.ray_rows, float(ix.ray_range), b.warn_number, b.warn_ids, *self._gate(b))

    def _gate(self, b: Any) -> tuple[Any, ...]:
        """The contact gate's arguments: its two gap bounds as an array (written back at the end), its
        constants and field, and the poses before the last advance."""
        g, f = b.gate, b.gate.field
        self.gaps = np.array([g.gap_static, g.gap_robot], dtype=float)
        return (self.gaps, float(g.travel), float(g.margin), float(g.bound), np.ascontiguousarray(f.center),
                np.ascontiguousarray(f.half), np.ascontiguousarray(f.circles, dtype=float).reshape(-1, 3),
                self.prev_pose)

    def avoidance_state(self) -> AvoidanceState:
        """The avoidance state now, as the plain stage holds it (copies)."""
        y, p, h, side, off, phase, stopped, sq, active, giving_way = (a.copy() for a in self.S)
        return AvoidanceState(y, p, h, side, off, phase, self.rest[0], self.rest[1], stopped, sq, active, giving_way)

    def observation(self) -> Observation:
        """This tick's observation (views of the run's arrays)."""
        pose, speed, rays, q = self.O
        return Observation(pose, self.W[1] if self.twin else speed, q, rays)

    def _call(self, go: bool, one: bool, stop_t: float) -> tuple[int, int]:
        """Compiled ticks (the first advancing if ``go``; one only if ``one``) until Python is needed or
        sim time ``stop_t``; the backend's and buffers' counters brought up to date. (flags, last row)."""
        mon, b = self.monitor, self.backend
        mon.next_row()  # grows the buffers when the next row needs it
        buf = mon.buffers
        n, grow = len(buf.positions), len(buf.positions) < buf.capacity
        tick = (stop_t, bool(mon._any_stuck), mon.active, buf.positions, buf.cross_track, buf.yaw, buf.speed)
        if self.twin:
            flags, b.steps, buf.count, row = twin_run(go, one, b.steps, buf.count, n, grow, *tick, *self.fixed)
            b.sim_time = b.steps * b.dt
        else:
            flags, b.steps, b.power_tick, buf.count, row = mujoco_run(go, one, b.steps, b.power_tick, buf.count, n,
                                                                      grow, *tick, *self.fixed)
            b.sim_time = b.steps * b.timestep
        return flags, row

    def _touches(self, monitor: Monitor) -> None:
        """The last advance's touch flags fed to the monitor (at the plain backend's times) and the
        contact events of the touches that began, at the poses before that advance."""
        b = self.backend
        if self.twin:
            began = monitor.touch(self.touching.copy(), b.sim_time)
        else:
            t = b.sim_time
            b.sim_time = (b.steps - b.substeps) * b.timestep  # the time the plain advance feeds from
            began = b._feed_touches(monitor.touch)
            b.sim_time = t
        monitor.contacts(began, b.sim_time, self.prev_pose)

    def run(self, monitor: Monitor, hook: Callable | None, progress: Callable | None,
            limit: float) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The loop (sim.trial.loop.run_loop's order); returns final pose, arrived, wall and CPU seconds."""
        t0, c0 = time.perf_counter(), time.process_time()
        b, next_report = self.backend, 0.0
        end_t = monitor.settings.time_limit_s - 1e-9  # Monitor.finished's time test
        flags, row = self._call(False, True, end_t)
        while True:
            if flags & TOUCHED:
                self._touches(monitor)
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
            if not self.twin and b.power_tick == ENERGY_BATCH_TICKS:
                b._sum_energy()
            flags, row = self._call(True, hook is not None, min(end_t, next_report if progress is not None else np.inf))
            if flags & REFUSED:
                monitor.fail(b.check_commands(self.wheels) or "the backend refused the wheel commands")
                break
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
        b.gate.gap_static, b.gate.gap_robot = float(self.gaps[0]), float(self.gaps[1])


__all__ = ["FusedTick", "fused_tick"]
