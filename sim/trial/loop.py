"""The trial loop: each tick observe -> track -> avoid -> monitor -> observer -> advance.

As dm_control's ``Environment.step``, one screen says what a tick does; the stages are
objects with one call each. The monitor judges the state the tick observed and ends the
loop before the backend advances past the end, so the last observed state is the final one.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from sim.avoidance import AvoidanceMode, AvoidanceState
from sim.backends import Backend, Observation
from sim.control.pursuit import Command
from sim.control.tracker import Tracker
from sim.scene.diffdrive import wheel_speeds
from sim.scene.robot import RobotGeometry
from sim.trial.feed import ObserverFeed
from sim.trial.monitor import Monitor

ControlHook = Callable[[float, np.ndarray], None]
"""Called each tick with (sim_time, wheel commands (R, 2)); may edit the commands in place."""
Progress = Callable[[float, float], None]
Rest = Callable[[np.ndarray], None]
"""Told each tick which robots have finished (R,) bool, so the backend may let them sleep."""


class Avoider:
    """Stage 3: the avoidance mode adjusts the tracker's twist; the result as wheel speeds (eq. 3.9 inverted)."""

    def __init__(self, mode: AvoidanceMode, n_robots: int, geometry: RobotGeometry, dt: float) -> None:
        self.mode, self.dt = mode, dt
        self.state: AvoidanceState = mode.initial_state(n_robots)
        self.wheel = (geometry.wheel_radius, geometry.track, geometry.max_wheel_speed)

    def __call__(self, rays: np.ndarray, pose: np.ndarray, cmd: Command, done: np.ndarray) -> np.ndarray:
        self.mode.see_command(cmd.target, cmd.remaining)
        v, w, self.state = self.mode.step(self.state, rays, pose, cmd.v, cmd.omega, self.dt, done)
        return wheel_speeds(v, w, *self.wheel)


@dataclass(frozen=True)
class LoopEnd:
    """How the loop ended: the final pose and arrival flags, and the loop's own timing."""

    pose: np.ndarray
    arrived: np.ndarray
    wall_s: float
    cpu_s: float


def sense(real: Any, o: Observation, backend: Backend) -> Observation:
    """What the stages act on this tick: ``o`` itself for the perfect robot (``real`` None), else what
    the real robot (sim.realism.runtime.Reality) senses: measured rays, the estimated pose and speed."""
    return o if real is None else real.sense(o, backend)


def decide(track: Tracker, avoid: Avoider, monitor: Monitor, seen: Observation) -> tuple[Command, np.ndarray]:
    """Stages 2 and 3 on the sensed state: track the path (reacquired after avoidance squeezed the robot
    back along it), avoid; the monitor holds the wheels of robots it stopped. Returns (command, wheels)."""
    if np.count_nonzero(avoid.state.giving_way):
        track.reacquire(seen.pose, avoid.state.giving_way)  # avoidance drove it back along its path
    cmd = track(seen.pose, seen.speed, avoid.state.offset)
    wheels = avoid(seen.rays, seen.pose, cmd, track.state.arrived)
    monitor.hold(wheels)
    return cmd, wheels


def on_truth(real: Any, o: Observation, cmd: Command, track: Tracker) -> Command:
    """The tick's command as the metrics and observers report it: for a real robot its cross-track is
    the true pose's against the path (the tracker acted on the estimate); unchanged for the perfect robot."""
    if real is None:
        return cmd
    return replace(cmd, cross_track=real.tracking_error(o.pose, track.state.progress, cmd.cross_track))


def actuate(real: Any, wheels: np.ndarray, backend: Backend) -> None:
    """The real robot's motors (latency, acceleration and torque-speed limits) on the wheel commands, in
    place; nothing for the perfect robot."""
    if real is not None:
        real.actuate(wheels, backend, wheels)


def run_loop(  # noqa: PLR0913
    backend: Backend, track: Tracker, avoid: Avoider, monitor: Monitor, feed: ObserverFeed | None,
    hook: ControlHook | None, progress: Progress | None, limit: float, real: Any = None, rest: Rest | None = None,
    fused: bool = True,
) -> LoopEnd:
    """Step until the monitor says the trial is over. ``real`` (sim.realism.runtime.Reality, or None
    for today's perfect robot) gives the tracker and the avoidance what a real robot senses and
    limits the motors; the monitor keeps judging the true state. ``rest`` (sim.execution.FinishedSleep)
    hears each tick which robots are done. Where every stage has a compiled step (sim.trial.fused)
    the same ticks run in numba, many per call (one per tick with a ``hook``), unless ``fused`` is
    False or robots go to sleep (``rest``)."""
    from sim.trial.fused import fused_tick  # noqa: PLC0415 (it imports the stages' kernels)

    compiled = fused_tick(backend, track, avoid, monitor, feed, real) if fused and rest is None else None
    if compiled is not None:
        return LoopEnd(*compiled.run(monitor, hook, progress, limit))
    t0, c0 = time.perf_counter(), time.process_time()
    next_report = 0.0
    while True:
        o = backend.observe()  # 1. observe: poses, speeds, rays
        if monitor.unstable(o, backend):
            break
        seen = sense(real, o, backend)  # what the robot believes it sees
        cmd, wheels = decide(track, avoid, monitor, seen)  # 2. track the path, 3. avoid, as wheel speeds
        cmd = on_truth(real, o, cmd, track)  # the tracking error on the true pose
        if rest is not None:
            rest(track.state.arrived)  # finished robots leave the dynamics
        if hook is not None:
            hook(backend.sim_time, wheels)
        monitor.update(backend.sim_time, o.pose, cmd.cross_track, track.state, avoid.state, o.speed,
                       track.excused())  # 5. goals, progress, stuck
        clearance = None if feed is None else feed.tick(o if real is None else o._replace(rays=seen.rays), cmd,
                                                        wheels)  # the observer (rays as the robot measured them)
        if feed is not None and real is not None:
            feed.realism(seen.pose, real)
        if progress is not None and backend.sim_time >= next_report:
            progress(backend.sim_time, limit)
            next_report += 1.0
        if monitor.finished(backend.sim_time):
            break
        actuate(real, wheels, backend)
        refused = backend.check_commands(wheels)
        if refused:
            monitor.fail(refused)
            break
        began = backend.advance(wheels, monitor.touch, clearance)  # 4. advance: substeps, contacts, energy
        if began is not None:
            monitor.contacts(began, backend.sim_time, o.pose)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if progress is not None:
        progress(backend.sim_time, limit)
    return LoopEnd(o.pose, track.state.arrived, wall, cpu)
