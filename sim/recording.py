"""Rerun recordings (.rrd) of trials and plans, in the entity layout of DESIGN.md.

``TrialRecorder`` is a ``sim.observer.TrialObserver``: the trial loop hands it numpy arrays
it already has; per-step data is buffered in preallocated arrays and sent with
``send_columns`` every ``flush_every`` steps and at the end, so a step costs a few array
copies and memory stays flat. Only events are logged one call at a time. A recording is
written to ``PATH.partial`` and renamed to ``PATH`` once finalised (normal end or
exception), so a killed process leaves a ``.partial`` file (no footer: ``rerun rrd verify``
fails on it) and never a truncated ``PATH``.
"""

from __future__ import annotations

import dataclasses
import json
import re
import sys
import weakref
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from epso.errors import ParameterError
from epso.scenario import Box, Circle, Scenario, load_scenario

APPLICATION_ID = "epso-sim"
DEFAULT_FLUSH_EVERY = 8192
"""Steps buffered before a send: ~1 MB for 3 robots, and few enough sends to stay cheap."""
MAX_FLUSH_EVERY = 262_144
DEFAULT_TRAIL_SECONDS = 10.0
RAY_WINDOW_S = 0.1
"""The 3D view shows rays of the last RAY_WINDOW_S only (one or two control ticks)."""
METRICS = ("speed", "tracking_error", "clearance", "wheel_speed_left", "wheel_speed_right")
"""Metric names shown in the default blueprint (others are recorded too)."""
MAX_BUFFERED_RAYS = 100_000
"""Rays buffered before a send (~5.6 MB), whatever the number of robots and rays per robot."""
PARTIAL_SUFFIX = ".partial"
FLOOR_THICKNESS = 0.05
PATH_Z = 0.05
ROBOT_HEIGHT = 0.3

_PALETTE = np.array(
    [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ],
    dtype=np.uint8,
)
_SHELF_COLOR = (150, 110, 70)
_WALL_COLOR = (90, 90, 90)
_FLOOR_COLOR = (225, 225, 215)
_LEVELS = {"TRACE", "DEBUG", "INFO", "WARN", "ERROR", "CRITICAL"}


# --------------------------------------------------------------------------- naming


def trial_recording_id(scenario: str, planner: str, seed: int) -> str:
    """Recording id of a trial: the same scenario, planner and seed give the same id."""
    return f"{scenario}-{planner}-seed{int(seed)}"


def robot_color(index: int) -> np.ndarray:
    """RGB colour of robot ``index``, shared by its paths, trail, rays and metric series."""
    return _PALETTE[index % len(_PALETTE)]


def _entity_name(name: str) -> str:
    """A name usable as one entity-path part (robot and metric names are already like this)."""
    return re.sub(r"[^A-Za-z0-9_\-]", "_", str(name)) or "_"


# --------------------------------------------------------------------------- static content


def log_scene(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """Static geometry: world frame, floor, walls, shelves (boxes and round shelves), goals."""
    rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    w, h = scenario.world.width, scenario.world.height
    rec.log(
        "/world/floor",
        rr.Boxes3D(
            centers=[[w / 2, h / 2, -FLOOR_THICKNESS / 2]],
            half_sizes=[[w / 2, h / 2, FLOOR_THICKNESS / 2]],
            colors=[_FLOOR_COLOR],
            fill_mode="solid",
        ),
        static=True,
    )
    walls = scenario.walls
    if walls:
        centers, half = _box_arrays(walls)
        rec.log(
            "/world/walls",
            rr.Boxes3D(centers=centers, half_sizes=half, colors=[_WALL_COLOR], fill_mode="solid"),
            static=True,
        )
    boxes = [o for o in scenario.obstacles if isinstance(o, Box)]
    circles = [o for o in scenario.obstacles if isinstance(o, Circle)]
    parts: list[Any] = []
    if boxes:
        centers, half = _box_arrays(boxes)
        parts.append(
            rr.Boxes3D(
                centers=centers,
                half_sizes=half,
                labels=[b.name for b in boxes],
                colors=[_SHELF_COLOR],
                fill_mode="solid",
                show_labels=False,
            )
        )
    if circles:
        parts.append(
            rr.Cylinders3D(
                centers=[[c.center[0], c.center[1], c.height / 2] for c in circles],
                radii=[c.radius for c in circles],
                lengths=[c.height for c in circles],
                labels=[c.name for c in circles],
                colors=[_SHELF_COLOR],
                fill_mode="solid",
                show_labels=False,
            )
        )
    if parts:
        rec.log("/world/shelves", *parts, static=True)
    for i, spec in enumerate(scenario.robots):
        rec.log(
            f"/world/{_entity_name(spec.name)}/goal",
            rr.Points3D(
                [[spec.goal[0], spec.goal[1], PATH_Z]],
                radii=0.4,
                colors=[robot_color(i)],
                labels=[f"{spec.name} goal"],
            ),
            static=True,
        )


def _box_arrays(boxes: Iterable[Box]) -> tuple[np.ndarray, np.ndarray]:
    """Centres and half sizes (N, 3) of boxes standing on the floor."""
    b = np.array([(*o.min, *o.max, o.height) for o in boxes], dtype=float)
    centers = np.column_stack([(b[:, 0] + b[:, 2]) / 2, (b[:, 1] + b[:, 3]) / 2, b[:, 4] / 2])
    half = np.column_stack([(b[:, 2] - b[:, 0]) / 2, (b[:, 3] - b[:, 1]) / 2, b[:, 4] / 2])
    return centers, half


def log_robot_bodies(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """Static robot body and heading arrow under each pose, plus trail/ray styles."""
    r = scenario.robot.radius
    for i, spec in enumerate(scenario.robots):
        base = f"/world/{_entity_name(spec.name)}"
        color = robot_color(i)
        rec.log(f"{base}/pose", rr.TransformAxes3D(axis_length=1.5 * r), static=True)
        rec.log(
            f"{base}/pose/body",
            rr.Cylinders3D(
                centers=[[0.0, 0.0, 0.0]],
                radii=[r],
                lengths=[ROBOT_HEIGHT],
                colors=[color],
                labels=[spec.name],
                fill_mode="solid",
            ),
            static=True,
        )
        rec.log(f"{base}/trail", rr.Points3D.from_fields(radii=0.08, colors=[color]), static=True)
        rec.log(
            f"{base}/rays",
            rr.Arrows3D.from_fields(radii=0.02, colors=[np.minimum(color.astype(int) + 60, 255)]),
            static=True,
        )


def log_plan(rec: rr.RecordingStream, plan: Any, scenario: Scenario) -> None:
    """Per robot: planned waypoint polyline, tracked path, and gbest fitness on ``pso_step``."""
    if plan is None:
        return
    index = {spec.name: i for i, spec in enumerate(scenario.robots)}
    for k, robot in enumerate(plan.robots):
        i = index.get(robot.name, k)
        base = f"/world/{_entity_name(robot.name)}"
        color = robot_color(i)
        waypoints = _lift(robot.waypoints)
        path = _lift(robot.path)
        if len(waypoints):
            rec.log(
                f"{base}/planned",
                rr.LineStrips3D([waypoints], radii=0.06, colors=[color // 2]),
                static=True,
            )
        if len(path):
            rec.log(
                f"{base}/smoothed",
                rr.LineStrips3D([path], radii=0.1, colors=[color]),
                static=True,
            )
        fitness = np.asarray(getattr(robot, "convergence", ()) or (), dtype=float).ravel()
        if len(fitness):
            entity = f"/plan/{_entity_name(robot.name)}/gbest_fitness"
            rec.log(entity, rr.SeriesLines(colors=[color], names=[robot.name]), static=True)
            rec.send_columns(
                entity,
                indexes=[rr.TimeColumn("pso_step", sequence=np.arange(len(fitness)))],
                columns=rr.Scalars.columns(scalars=fitness),
            )


def _lift(xy: Any, z: float = PATH_Z) -> np.ndarray:
    """(N, 2) plan points as (N, 3) just above the floor."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.column_stack([pts, np.full(len(pts), z)])


def default_blueprint(
    scenario: Scenario,
    metric_names: Iterable[str] = METRICS,
    trail_seconds: float = DEFAULT_TRAIL_SECONDS,
    *,
    with_trial: bool = True,
) -> rrb.Blueprint:
    """Top-down 3D view of /world (trail of the last seconds) beside metric plots and events."""
    w, h = scenario.world.width, scenario.world.height
    eye = rrb.EyeControls3D(
        position=[w / 2, h / 2, 1.1 * max(w, h)],
        look_target=[w / 2, h / 2, 0.0],
        eye_up=[0.0, 1.0, 0.0],
    )
    ray_window = rrb.VisibleTimeRanges(
        [
            rrb.VisibleTimeRange(
                "sim_time",
                start=rrb.TimeRangeBoundary.cursor_relative(seconds=-RAY_WINDOW_S),
                end=rrb.TimeRangeBoundary.cursor_relative(),
            )
        ]
    )
    world = rrb.Spatial3DView(
        origin="/world",
        name="world (top-down)",
        eye_controls=eye,
        time_ranges=rrb.VisibleTimeRange(
            "sim_time",
            start=rrb.TimeRangeBoundary.cursor_relative(seconds=-float(trail_seconds)),
            end=rrb.TimeRangeBoundary.cursor_relative(),
        ),
        overrides={f"/world/{_entity_name(r.name)}/rays": ray_window for r in scenario.robots},
    )
    plan_view = rrb.TimeSeriesView(origin="/plan", name="planner gbest fitness (pso_step)")
    if not with_trial:
        return rrb.Blueprint(rrb.Horizontal(world, plan_view, column_shares=[3, 2]))
    metric_views = [rrb.TimeSeriesView(origin=f"/metrics/{_entity_name(m)}", name=m) for m in metric_names]
    side = rrb.Vertical(
        rrb.Tabs(rrb.Vertical(*metric_views), plan_view, name="plots"),
        rrb.TextLogView(origin="/events", name="events"),
        row_shares=[3, 1],
    )
    return rrb.Blueprint(
        rrb.Horizontal(world, side, column_shares=[3, 2]),
        rrb.TimePanel(timeline="sim_time"),
    )


# --------------------------------------------------------------------------- properties


def _jsonable(value: Any) -> Any:
    """Plain JSON-able value (numpy scalars and arrays, tuples, paths, dataclasses)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _jsonable(dataclasses.asdict(value))
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return str(value)


def _property_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """Scalars as they are, everything else as a JSON string (AnyValues needs flat values)."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        v = _jsonable(value)
        if v is None:
            continue
        if isinstance(v, bool | int | float | str):
            out[_entity_name(key)] = v
        else:
            out[_entity_name(key)] = json.dumps(v, sort_keys=True)
    return out


def _named(values: Mapping[str, Any], key: str, kind: type) -> Any:
    """``values[key]`` if it is a ``kind`` (trial parameters nest some names), else None."""
    value = values.get(key)
    return value if isinstance(value, kind) and not isinstance(value, bool) else None


def _result_dict(result: Any) -> dict[str, Any]:
    """The TrialResult as the result-JSON dict, whatever form the trial returns it in."""
    if result is None:
        return {}
    if isinstance(result, Mapping):
        return dict(result)
    for name in ("to_dict", "as_dict", "to_json_dict"):
        method = getattr(result, name, None)
        if callable(method):
            return dict(method())
    if dataclasses.is_dataclass(result):
        return dataclasses.asdict(result)
    return dict(vars(result))


# --------------------------------------------------------------------------- buffers


class _StepBuffer:
    """Preallocated per-step columns: step, sim_time, poses and named per-robot scalars."""

    def __init__(self, capacity: int, n_robots: int) -> None:
        self.capacity = capacity
        self.n_robots = n_robots
        self.steps = np.empty(capacity, dtype=np.int64)
        self.times = np.empty(capacity, dtype=np.float64)
        self.positions = np.empty((capacity, n_robots, 3), dtype=np.float64)
        self.quaternions = np.empty((capacity, n_robots, 4), dtype=np.float64)
        self.metrics: dict[str, np.ndarray] = {}
        self.n = 0

    def add(
        self,
        step: int,
        sim_time: float,
        positions: np.ndarray,
        quaternions: np.ndarray,
        metrics: Mapping[str, Any],
    ) -> None:
        n = self.n
        self.steps[n] = step
        self.times[n] = sim_time
        self.positions[n] = positions
        self.quaternions[n] = quaternions
        columns = self.metrics
        for name, value in metrics.items():
            column = columns.get(name)
            if column is None:
                column = columns[name] = np.full((self.capacity, self.n_robots), np.nan)
            column[n] = value
        if len(columns) != len(metrics):
            for name, column in columns.items():
                if name not in metrics:
                    column[n] = np.nan
        self.n = n + 1


class _RayBuffer:
    """Preallocated per-tick rays (R, K): origins, unit directions and distances (< 0: no hit).

    Same-dtype copies only (a few microseconds a tick); hits and vectors are worked out for
    the whole block at flush time."""

    def __init__(self, capacity: int, n_robots: int, n_rays: int) -> None:
        self.capacity = capacity
        self.shape = (n_robots, n_rays)
        self.steps = np.empty(capacity, dtype=np.int64)
        self.times = np.empty(capacity, dtype=np.float64)
        self.origins = np.empty((capacity, n_robots, n_rays, 3), dtype=np.float64)
        self.directions = np.empty((capacity, n_robots, n_rays, 3), dtype=np.float64)
        self.distances = np.empty((capacity, n_robots, n_rays), dtype=np.float64)
        self.n = 0

    def add(self, step: int, sim_time: float, origins: Any, directions: Any, distances: Any) -> None:
        n = self.n
        self.steps[n] = step
        self.times[n] = sim_time
        self.origins[n] = origins
        self.directions[n] = directions
        self.distances[n] = distances
        self.n = n + 1


# --------------------------------------------------------------------------- recorder


def _close_stream(rec: rr.RecordingStream, partial: Path, final: Path) -> None:
    """Write the footer and move the finished file into place (also run at interpreter exit)."""
    rec.flush()
    rec.disconnect()
    if partial.exists():
        partial.replace(final)


class TrialRecorder:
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
        self.partial_path = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.steps_recorded = 0
        self.ray_ticks_recorded = 0
        self.status: str | None = None
        self._rec: rr.RecordingStream | None = None
        self._finalizer: weakref.finalize | None = None
        self._scenario: Scenario | None = None
        self._robots: list[str] = []
        self._steps: _StepBuffer | None = None
        self._rays: _RayBuffer | None = None
        self._step_calls = 0
        self._ray_calls = 0
        self._pending: tuple[int, float, np.ndarray, np.ndarray, dict[str, np.ndarray]] | None = None
        self._metric_names: list[str] = []
        self._last_flushed: tuple[int, float] = (0, 0.0)
        self._status_logged = False
        self._closed = False

    # ------------------------------------------------------------------ stream

    def _open(self, recording_id: str, scenario: Scenario | None) -> rr.RecordingStream:
        """One stream per trial, saving to the .partial file before anything is logged."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.unlink(missing_ok=True)
        rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=True)
        rec.set_log_tick_enabled(False)
        rec.set_log_time_enabled(False)
        blueprint = default_blueprint(scenario, METRICS, self.trail_seconds) if scenario else None
        rec.save(self.partial_path, default_blueprint=blueprint)
        self._finalizer = weakref.finalize(self, _close_stream, rec, self.partial_path, self.path)
        self._rec = rec
        return rec

    @property
    def stream(self) -> rr.RecordingStream | None:
        """The underlying rerun stream (None before ``on_start``), for extra logging."""
        return self._rec

    # ------------------------------------------------------------------ TrialObserver

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        """Open the recording; log scene, planned paths, convergence and trial parameters."""
        scenario = load_scenario(scenario)
        self._scenario = scenario
        self._robots = [_entity_name(r.name) for r in scenario.robots]
        params = dict(parameters or {})
        planner = getattr(plans, "planner", None) or _named(params, "planner", str) or "unknown"
        seed = getattr(plans, "seed", None)
        seed = int(seed) if seed is not None else _named(params, "seed", int) or 0
        rid = self.recording_id or trial_recording_id(scenario.name, str(planner), seed)
        self.recording_id = rid
        rec = self._rec or self._open(rid, scenario)
        rec.send_recording_name(f"{scenario.name} {planner} seed {seed}")
        trial: dict[str, Any] = {"scenario": scenario.name, "planner": planner, "seed": seed}
        dynamics = _named(params, "dynamics", str) or _named(params.get("trial") or {}, "dynamics", str)
        if dynamics:
            trial["dynamics"] = dynamics
        trial["keep_every"] = self.keep_every
        for key, value in params.items():
            trial.setdefault(key if key not in trial else f"{key}_parameters", value)
        trial["parameters"] = params
        rec.send_property("trial", rr.AnyValues(**_property_values(trial)))
        rec.send_property("result", rr.AnyValues(status="running"))
        log_scene(rec, scenario)
        log_robot_bodies(rec, scenario)
        log_plan(rec, plans, scenario)
        for i, name in enumerate(self._robots):
            for metric in METRICS:
                self._style_series(metric, i, name)
        self._metric_names = list(METRICS)

    def on_step(
        self,
        step: int,
        sim_time: float,
        positions: np.ndarray,
        quaternions: np.ndarray,
        metrics: dict[str, np.ndarray],
    ) -> None:
        """Buffer one step (every ``keep_every``-th; a skipped one is held as the possible last)."""
        calls = self._step_calls
        self._step_calls = calls + 1
        if calls % self.keep_every:
            self._pending = (
                step,
                sim_time,
                np.array(positions, dtype=float),
                np.array(quaternions, dtype=float),
                {k: np.array(v, dtype=float) for k, v in metrics.items()},
            )
            return
        self._pending = None
        self._add_step(step, sim_time, positions, quaternions, metrics)

    def _add_step(
        self,
        step: int,
        sim_time: float,
        positions: np.ndarray,
        quaternions: np.ndarray,
        metrics: Mapping[str, Any],
    ) -> None:
        buf = self._steps
        if buf is None:
            buf = self._steps = _StepBuffer(self.flush_every, len(positions))
        buf.add(step, sim_time, positions, quaternions, metrics)
        if buf.n >= buf.capacity:
            self._flush_steps()

    def on_rays(
        self,
        step: int,
        sim_time: float,
        origins: np.ndarray,
        directions: np.ndarray,
        distances: np.ndarray,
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
            buf = self._rays = _RayBuffer(max(1, ticks), *shape)
        buf.add(step, sim_time, origins, directions, distances)
        if buf.n >= buf.capacity:
            self._flush_rays()

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        """Log an event at once on /events (events are rare; steps are not)."""
        rec = self._rec or self._open(self.recording_id or "epso-sim-trial", None)
        if str(text).startswith("status:"):
            self._status_logged = True
        self._log_event(rec, step, sim_time, text, level)

    def on_finish(self, result: Any) -> None:
        """Flush, store the final status as a property and event, and finalise the file."""
        if self._closed:
            return
        info = _result_dict(result)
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
        """Flush what is buffered and finalise the file (idempotent)."""
        if self._closed:
            return
        if self._rec is None:
            self._open(self.recording_id or "epso-sim-trial", None)
        self._flush_all()
        self._closed = True
        if self._finalizer is not None:
            self._finalizer()

    # ------------------------------------------------------------------ internals

    def _finish(self, info: Mapping[str, Any]) -> None:
        rec = self._rec or self._open(self.recording_id or "epso-sim-trial", None)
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
        robots = info.get("robots")
        if robots:
            summary["robots"] = robots
        rec.send_property("result", rr.AnyValues(**_property_values(summary)))
        if not self._status_logged or status == "error":
            level = "INFO" if status == "success" else ("ERROR" if status == "error" else "WARN")
            text = f"status: {status}" + (f" ({info['message']})" if info.get("message") else "")
            self._log_event(rec, last_step, last_time, text, level)
        self.close()

    def _last_time(self) -> tuple[int, float]:
        buf = self._steps
        if buf is not None and buf.n:
            return int(buf.steps[buf.n - 1]), float(buf.times[buf.n - 1])
        return self._last_flushed

    def _log_event(self, rec: rr.RecordingStream, step: int, sim_time: float, text: str, level: str) -> None:
        level = str(level).upper()
        rec.set_time("step", sequence=int(step))
        rec.set_time("sim_time", duration=float(sim_time))
        rec.log("/events", rr.TextLog(str(text), level=level if level in _LEVELS else "INFO"))

    def _style_series(self, metric: str, index: int, robot: str) -> None:
        assert self._rec is not None
        self._rec.log(
            f"/metrics/{_entity_name(metric)}/{robot}",
            rr.SeriesLines(colors=[robot_color(index)], names=[robot]),
            static=True,
        )

    def _flush_all(self) -> None:
        self._flush_steps()
        self._flush_rays()

    def _flush_steps(self) -> None:
        """Send the buffered steps as columns, one send per entity, and empty the buffer."""
        buf = self._steps
        if buf is None or buf.n == 0 or self._rec is None:
            return
        rec, n = self._rec, buf.n
        if not self._robots:
            self._robots = [f"robot{i + 1}" for i in range(buf.n_robots)]
        for metric in buf.metrics:
            if metric not in self._metric_names:
                self._metric_names.append(metric)
                for i, name in enumerate(self._robots):
                    self._style_series(metric, i, name)
        times = [
            rr.TimeColumn("step", sequence=buf.steps[:n]),
            rr.TimeColumn("sim_time", duration=buf.times[:n]),
        ]
        for i, name in enumerate(self._robots):
            pos = buf.positions[:n, i]
            rec.send_columns(
                f"/world/{name}/pose",
                indexes=times,
                columns=rr.Transform3D.columns(translation=pos, quaternion=buf.quaternions[:n, i][:, [1, 2, 3, 0]]),
            )
            rec.send_columns(f"/world/{name}/trail", indexes=times, columns=rr.Points3D.columns(positions=pos))
            for metric, column in buf.metrics.items():
                rec.send_columns(
                    f"/metrics/{_entity_name(metric)}/{name}",
                    indexes=times,
                    columns=rr.Scalars.columns(scalars=column[:n, i]),
                )
        self.steps_recorded += n
        self._last_flushed = (int(buf.steps[n - 1]), float(buf.times[n - 1]))
        # rerun may still read the sent arrays (zero-copy) after send_columns returns:
        # never overwrite them; the next block gets fresh arrays.
        self._steps = None

    def _flush_rays(self) -> None:
        """Send the buffered ray ticks: per robot one Arrows3D batch (hits only) per tick."""
        buf = self._rays
        if buf is None or buf.n == 0 or self._rec is None:
            return
        rec, n = self._rec, buf.n
        times = [
            rr.TimeColumn("step", sequence=buf.steps[:n]),
            rr.TimeColumn("sim_time", duration=buf.times[:n]),
        ]
        dist = buf.distances[:n]
        hits = dist >= 0.0
        vectors = buf.directions[:n] * dist[..., None]
        for i, name in enumerate(self._robots[: buf.shape[0]]):
            hit = hits[:, i]
            columns = rr.Arrows3D.columns(origins=buf.origins[:n, i][hit], vectors=vectors[:, i][hit]).partition(
                hit.sum(axis=1)
            )
            rec.send_columns(f"/world/{name}/rays", indexes=times, columns=columns)
        self.ray_ticks_recorded += n
        self._rays = None  # fresh arrays next time, as for steps


def check_recording_path(path: str | Path) -> Path:
    """The .rrd path as a Path; anything else is an InputError naming the value."""
    p = Path(path)
    if p.suffix != ".rrd":
        raise ParameterError(f"--record: recording path must end in .rrd, got {str(path)!r}")
    if p.exists() and p.is_dir():
        raise ParameterError(f"--record: {str(path)!r} is a directory, expected a .rrd file path")
    return p


# --------------------------------------------------------------------------- plans


def record_plan(plan: Any, scenario: Any, path: str | Path) -> Path:
    """Write a recording of just a plan (scene, planned and tracked paths, convergence) to ``path``."""
    final = check_recording_path(path)
    scenario = load_scenario(scenario)
    planner = str(getattr(plan, "planner", "unknown"))
    seed = int(getattr(plan, "seed", 0))
    partial = final.with_name(final.name + PARTIAL_SUFFIX)
    final.parent.mkdir(parents=True, exist_ok=True)
    final.unlink(missing_ok=True)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=trial_recording_id(scenario.name, planner, seed) + "-plan")
    rec.set_log_tick_enabled(False)
    rec.set_log_time_enabled(False)
    rec.save(partial, default_blueprint=default_blueprint(scenario, with_trial=False))
    try:
        rec.send_recording_name(f"{scenario.name} {planner} seed {seed} (plan)")
        props: dict[str, Any] = {"scenario": scenario.name, "planner": planner, "seed": seed}
        for key in ("planning_time_s", "parameters"):
            if getattr(plan, key, None) is not None:
                props[key] = getattr(plan, key)
        rec.send_property("plan", rr.AnyValues(**_property_values(props)))
        robots = [
            {
                "name": r.name,
                **{k: getattr(r, k) for k in ("reached_goal", "collision_free", "length_m") if hasattr(r, k)},
            }
            for r in plan.robots
        ]
        rec.send_property("result", rr.AnyValues(**_property_values({"robots": robots})))
        log_scene(rec, scenario)
        log_plan(rec, plan, scenario)
    except BaseException:
        rec.disconnect()
        partial.unlink(missing_ok=True)
        raise
    _close_stream(rec, partial, final)
    return final
