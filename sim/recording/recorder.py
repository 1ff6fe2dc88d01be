"""``TrialRecorder``: a ``sim.trial.observer.TrialObserver`` that writes a trial to a .rrd file.

Per-step data goes through ``sim.recording.buffers`` (sent in blocks of ``flush_every``
steps); only events are logged one call at a time. The file is written by ``RrdWriter``
(``PATH.partial``, renamed when finalised: at the end, or when the trial raises). The
viewer layout is sent last, when the trial's time span and metric extents are known.
"""

from __future__ import annotations

import re
import sys
import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

import sim.recording.style as style
from epso.errors import ParameterError
from epso.scenario.model import Scenario, load_scenario
from sim.recording.blueprint import DEFAULT_TRAIL_SECONDS, metric_range, trial_blueprint
from sim.recording.buffers import RayBuffer, StepBuffer, send_rays, send_steps
from sim.recording.names import check_recording_path, entity_name, partial_path, trial_recording_id
from sim.recording.plan import log_plan, plan_convergence
from sim.recording.scene import log_legend, log_robot_bodies, log_scene
from sim.recording.values import named, property_values, result_dict
from sim.recording.writer import RrdWriter
from sim.trial.observer import TrialObserver

DEFAULT_FLUSH_EVERY = 8192
"""Steps buffered before a send: ~1 MB for 3 robots, and few enough sends to stay cheap."""
MAX_FLUSH_EVERY = 262_144
MAX_BUFFERED_RAYS = 100_000
"""Rays buffered before a send (~5.6 MB), whatever the number of robots and rays per robot."""
METRICS = ("speed", "tracking_error", "clearance", "wheel_speed_left", "wheel_speed_right")
"""Metric names shown in the default blueprint (others are recorded too)."""
FIRST_FLUSH_S = 10.0
"""Bound on the flush that puts the first poses in the file ahead of the robots' bodies and
markers (rerun's flush waits for ever once its writer thread died of a full disk)."""
_LEVELS = {"TRACE", "DEBUG", "INFO", "WARN", "ERROR", "CRITICAL"}
EVENT_WIDTH = 100
"""Longest event row: the viewer cuts a row at its panel's width (a 16-robot status line is
~2,000 characters), so an event is one row per robot clause, wrapped to this width."""


def event_rows(text: str, width: int = EVENT_WIDTH) -> list[str]:
    """An event's rows: split at each top-level "; " (a trial message's clauses, one per robot),
    each wrapped to ``width`` with indented continuation rows ("status: S (message)" opens up).
    A text that fits is its own one row, unchanged."""
    if len(text) <= width:
        return [text]
    whole = re.fullmatch(r"(status: \S+) \((.*)\)", text, flags=re.S)
    if whole:
        text = f"{whole[1]}: {whole[2]}"
    clauses, depth, start = [], 0, 0
    for k, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0 and text.startswith("; ", k):
            clauses.append(text[start:k])
            start = k + 2
    clauses.append(text[start:])
    rows = []
    for clause in clauses:
        rows += textwrap.wrap(clause, width, subsequent_indent="    ", break_on_hyphens=False) or [""]
    return rows


class TrialRecorder(TrialObserver):
    """Records one trial to a .rrd file; a ``TrialObserver`` and a context manager.

    ``keep_every`` keeps every n-th step (and rays of every n-th control tick); the last step
    is always kept, so the last recorded pose is the trial's final pose. ``flush_every``
    bounds the number of buffered steps (memory stays flat on long trials).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        recording_id: str | None = None,
        keep_every: int = 1,
        flush_every: int = DEFAULT_FLUSH_EVERY,
        trail_seconds: float = DEFAULT_TRAIL_SECONDS,
    ) -> None:
        self.path = check_recording_path(path)
        if int(keep_every) != keep_every or keep_every < 1:
            raise ParameterError(f"recording keep_every must be an integer >= 1, got {keep_every!r}")
        if int(flush_every) != flush_every or not 1 <= flush_every <= MAX_FLUSH_EVERY:
            raise ParameterError(
                f"recording flush_every must be an integer in [1, {MAX_FLUSH_EVERY}], got {flush_every!r}"
            )
        if not trail_seconds > 0:
            raise ParameterError(f"recording trail_seconds must be > 0, got {trail_seconds!r}")
        self.recording_id = recording_id
        self.keep_every = int(keep_every)
        self.flush_every = int(flush_every)
        self.trail_seconds = float(trail_seconds)
        self.partial_path = partial_path(self.path)
        self.steps_recorded = 0
        self.ray_ticks_recorded = 0
        self.status: str | None = None
        self._writer: RrdWriter | None = None
        self._scenario: Scenario | None = None
        self._convergence: list[str] = []
        self._robots: list[str] = []
        self._steps: StepBuffer | None = None
        self._rays: RayBuffer | None = None
        self._step_calls = 0
        self._ray_calls = 0
        self._pending: tuple[int, float, np.ndarray, np.ndarray, dict[str, np.ndarray]] | None = None
        self._metric_names: list[str] = []
        self._extent: dict[str, tuple[float, float]] = {}
        self._first_time: float | None = None
        self._last_flushed: tuple[int, float] = (0, 0.0)
        self._status_logged = False
        self._bodies_logged = False
        self._closed = False

    # ------------------------------------------------------------------ stream

    def _stream(self) -> rr.RecordingStream:
        """The open stream; opened on first use (``on_start`` names it after the trial)."""
        if self._writer is None:
            self._writer = RrdWriter(self.path, self.recording_id or "epso-sim-trial")
        return self._writer.stream

    @property
    def stream(self) -> rr.RecordingStream | None:
        """The underlying rerun stream (None before ``on_start``), for extra logging."""
        return self._writer.stream if self._writer is not None else None

    # ------------------------------------------------------------------ TrialObserver

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        """Open the recording; log scene, planned paths, convergence and trial parameters."""
        scenario = load_scenario(scenario)
        self._scenario = scenario
        self._robots = [entity_name(r.name) for r in scenario.robots]
        params = dict(parameters or {})
        planner = getattr(plans, "planner", None) or named(params, "planner", str) or "unknown"
        seed = getattr(plans, "seed", None)
        seed = int(seed) if seed is not None else named(params, "seed", int) or 0
        self.recording_id = self.recording_id or trial_recording_id(scenario.name, str(planner), seed)
        rec = self._stream()
        rec.send_recording_name(f"{scenario.name} {planner} seed {seed}")
        rec.send_property("trial", rr.AnyValues(**property_values(_trial_property(scenario, planner, seed, params,
                                                                                   self.keep_every))))  # fmt: skip
        rec.send_property("result", rr.AnyValues(status="running"))
        log_scene(rec, scenario)
        log_legend(rec, scenario)
        log_plan(rec, plans, scenario)
        self._convergence = list(plan_convergence(plans))
        for metric in METRICS:
            self._style_metric(metric)

    def on_step(
        self, step: int, sim_time: float, positions: np.ndarray, quaternions: np.ndarray, metrics: dict[str, np.ndarray]
    ) -> None:
        """Buffer one step (every ``keep_every``-th; a skipped one is held as the possible last)."""
        calls = self._step_calls
        self._step_calls = calls + 1
        if calls % self.keep_every:
            self._pending = (step, sim_time, np.array(positions, dtype=float), np.array(quaternions, dtype=float),
                             {k: np.array(v, dtype=float) for k, v in metrics.items()})  # fmt: skip
            return
        self._pending = None
        self._add_step(step, sim_time, positions, quaternions, metrics)

    def _add_step(self, step: int, sim_time: float, positions: Any, quaternions: Any, metrics: Mapping) -> None:
        buf = self._steps
        if buf is None:
            buf = self._steps = StepBuffer(self.flush_every, len(positions))
        if self._first_time is None:
            self._first_time = float(sim_time)
        buf.add(step, sim_time, positions, quaternions, metrics)
        if buf.full:
            self._flush_steps()

    def on_rays(
        self, step: int, sim_time: float, origins: np.ndarray, directions: np.ndarray, distances: np.ndarray
    ) -> None:
        """Buffer one control tick of rays; only hits (distance >= 0) are sent."""
        calls = self._ray_calls
        self._ray_calls = calls + 1
        if calls % self.keep_every:
            return
        buf = self._rays
        shape = np.shape(distances)
        if buf is not None and buf.shape != shape:
            self._flush_rays()
            buf = None
        if buf is None:
            ticks = min(self.flush_every // 4, MAX_BUFFERED_RAYS // max(1, shape[0] * shape[1]))
            buf = self._rays = RayBuffer(max(1, ticks), *shape)
        buf.add(step, sim_time, origins, directions, distances)
        if buf.full:
            self._flush_rays()

    def on_realism(self, step: int, sim_time: float, estimate: np.ndarray, actor_pos: np.ndarray,
                   actor_yaw: np.ndarray) -> None:
        """A realism trial's tick: the estimated poses as ghosts, the actors (every ``keep_every``-th tick)."""
        from sim.recording.realism import log_actors, log_estimate

        if (self._ray_calls - 1) % self.keep_every or self._scenario is None:
            return
        rec = self._stream()
        rec.set_time("step", sequence=int(step))
        rec.set_time("sim_time", duration=float(sim_time))
        log_estimate(rec, self._robots, self._scenario.robot.radius, estimate)
        if len(actor_pos):
            log_actors(rec, self._scenario.actors, actor_pos, actor_yaw)

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        """Log an event at once on /events (events are rare; steps are not)."""
        if str(text).startswith("status:"):
            self._status_logged = True
        self._log_event(step, sim_time, text, level)

    def on_finish(self, result: Any) -> None:
        """Flush, store the final status as a property and event, and finalise the file."""
        if self._closed:
            return
        self._check_room()
        info = result_dict(result)
        if getattr(result, "message", None) and "message" not in info:
            info["message"] = result.message
        if result is None:
            exc = sys.exc_info()[1]  # the trial calls on_finish in a ``finally``: the exception in flight
            message = f"{type(exc).__name__}: {exc}" if exc is not None else "the trial returned no result"
            info = {"status": "error", "message": message}
        self._finish(info)

    # ------------------------------------------------------------------ context manager

    def __enter__(self) -> TrialRecorder:
        return self

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> None:
        if exc is not None and not self._closed:
            self._finish({"status": "error", "message": f"{exc_type.__name__}: {exc}"})
        self.close()

    def close(self) -> None:
        """Flush what is buffered, send the layout and finalise the file (idempotent)."""
        if self._closed:
            return
        rec = self._stream()
        self._flush_all()
        if self._scenario is not None:
            rec.send_blueprint(self._blueprint(), make_active=True, make_default=True)
        self._closed = True
        self._writer.close()

    # ------------------------------------------------------------------ internals

    def _blueprint(self) -> Any:
        """The layout, with the plots' axes over this trial's time span and metric extents."""
        scenario = self._scenario
        robot = scenario.robot
        ranges = {m: metric_range(m, *self._extent.get(m, (0.0, 0.0)), robot) for m in METRICS}
        t0 = self._first_time or 0.0
        t1 = max(self._last_time()[1], t0 + 1.0)
        return trial_blueprint(scenario, ranges, (t0, t1), self._convergence, self.trail_seconds)

    def _finish(self, info: Mapping[str, Any]) -> None:
        rec = self._stream()
        if self._pending is not None:
            self._add_step(*self._pending)
            self._pending = None
        last_step, last_time = self._last_time()
        self._flush_all()
        status = str(info.get("status", "unknown"))
        self.status = status
        summary = {k: info[k] for k in ("status", "message", "sim_time_s", "sim_steps", "wall_time_s") if k in info}
        summary["steps_recorded"] = self.steps_recorded
        summary["ray_ticks_recorded"] = self.ray_ticks_recorded
        if info.get("robots"):
            summary["robots"] = info["robots"]
        rec.send_property("result", rr.AnyValues(**property_values(summary)))
        if not self._status_logged or status == "error":
            level = "INFO" if status == "success" else ("ERROR" if status == "error" else "WARN")
            text = f"status: {status}" + (f" ({info['message']})" if info.get("message") else "")
            self._log_event(last_step, last_time, text, level)
        self.close()

    def _last_time(self) -> tuple[int, float]:
        buf = self._steps
        return buf.last() if buf is not None and buf.n else self._last_flushed

    def _log_event(self, step: int, sim_time: float, text: str, level: str) -> None:
        rec = self._stream()
        level = str(level).upper()
        rec.set_time("step", sequence=int(step))
        rec.set_time("sim_time", duration=float(sim_time))
        for row in event_rows(str(text)):
            rec.log("/events", rr.TextLog(row, level=level if level in _LEVELS else "INFO"))

    def _style_metric(self, metric: str) -> None:
        """Each robot's series of ``metric`` in its colour, named after it."""
        self._metric_names.append(metric)
        rec = self._stream()
        for i, robot in enumerate(self._robots):
            rec.log(f"/metrics/{entity_name(metric)}/{robot}",
                    rr.SeriesLines(colors=[style.robot_color(i)], names=[robot]), static=True)  # fmt: skip

    def _flush_all(self) -> None:
        self._flush_steps()
        self._flush_rays()

    def _check_room(self) -> None:
        """Stop (ENOSPC, partial file dropped, recorder closed) before a block would fill the disk."""
        try:
            self._writer.check_room()
        except OSError:
            self._closed = True
            raise

    def _flush_steps(self) -> None:
        """Send the buffered steps as columns and start a fresh buffer."""
        buf = self._steps
        if buf is None or buf.n == 0 or self._writer is None or self._closed:
            return
        self._check_room()
        if not self._robots:
            self._robots = [f"robot{i + 1}" for i in range(buf.n_robots)]
        for metric in buf.metrics:
            if metric not in self._metric_names:
                self._style_metric(metric)
        for metric, (lo, hi) in send_steps(self._writer.stream, buf, self._robots).items():
            old = self._extent.get(metric, (lo, hi))
            self._extent[metric] = (min(old[0], lo), max(old[1], hi))
        if not self._bodies_logged and self._scenario is not None:
            self._log_bodies()
        self.steps_recorded += buf.n
        self._last_flushed = buf.last()
        self._steps = None

    def _log_bodies(self) -> None:
        """The robots' bodies and labelled markers, once the first poses are in the file: a
        marker the viewer loaded before its robot's pose stood at the world origin."""
        rec = self._writer.stream
        try:
            rec.flush(timeout_sec=FIRST_FLUSH_S)
        except (RuntimeError, TimeoutError):  # rerun's writer thread died: a full disk is ENOSPC, as elsewhere
            self._check_room()
            raise
        log_robot_bodies(rec, self._scenario)
        self._bodies_logged = True

    def _flush_rays(self) -> None:
        buf = self._rays
        if buf is None or buf.n == 0 or self._writer is None or self._closed:
            return
        self._check_room()
        send_rays(self._writer.stream, buf, self._robots)
        self.ray_ticks_recorded += buf.n
        self._rays = None


def _trial_property(scenario: Scenario, planner: Any, seed: int, params: dict[str, Any], keep_every: int) -> dict:
    """The ``trial`` recording property: scenario, planner, seed, dynamics and every parameter."""
    trial: dict[str, Any] = {"scenario": scenario.name, "planner": planner, "seed": seed}
    dynamics = named(params, "dynamics", str) or named(params.get("trial") or {}, "dynamics", str)
    if dynamics:
        trial["dynamics"] = dynamics
    trial["keep_every"] = keep_every
    for key, value in params.items():
        trial.setdefault(key if key not in trial else f"{key}_parameters", value)
    trial["parameters"] = params
    return trial
