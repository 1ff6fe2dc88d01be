"""``trial --mcap FILE``: a TrialObserver that writes the trial as MCAP for Foxglove, PlotJuggler and rerun.

Channels (docs/mcap.md): ``/scene`` foxglove.SceneUpdate once (map, robot bodies locked to their
frames, planned and smoothed paths, goals); per control tick ``/tf`` foxglove.FrameTransforms
(world -> each robot), ``/robots/poses`` foxglove.PosesInFrame, ``/robots/<name>/scan``
foxglove.LaserScan and ``/metrics`` JSON (per robot speed, tracking error, clearance, wheel
speeds); realism trials add ``/robots/estimates`` foxglove.PosesInFrame (the estimated poses) and
``/actors`` foxglove.SceneUpdate per tick; ``/events`` foxglove.Log when something happens; ``/result``
JSON once at the end (the result JSON without trajectories). Log and publish times are sim time in
ns. Written like the .rrd: to ``FILE.partial``, zstd chunks, footer, fsync, then renamed to FILE; a
killed process leaves only the partial file.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_protobuf.schema import register_schema

import sim.export.mcap_messages as msg
from epso.errors import ParameterError
from epso.palette import rgba01
from epso.scenario import load_scenario
from sim.trial.observer import TrialObserver

PROFILE = ""
"""MCAP profile: none (the messages are protobuf and JSON, not ROS 1/2)."""
PARTIAL_SUFFIX = ".partial"


def check_mcap_path(path: str | Path, flag: str = "--mcap") -> Path:
    """The .mcap path as a Path; anything else is an InputError naming the flag and the value."""
    p = Path(path)
    if p.suffix != ".mcap":
        raise ParameterError(f"{flag}: path must end in .mcap, got {str(path)!r}")
    if p.is_dir():
        raise ParameterError(f"{flag}: {str(path)!r} is a directory, expected a .mcap file path")
    return p


class McapFile:
    """An MCAP writer on ``PATH.partial`` with protobuf and JSON channels registered on first use."""

    def __init__(self, path: str | Path) -> None:
        self.path = check_mcap_path(path)
        self.partial = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = self.partial.open("wb")
        self.writer = McapWriter(self._f, compression=CompressionType.ZSTD)
        self.writer.start(profile=PROFILE, library="epso-sim")
        self._channels: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self.closed = False

    def _channel(self, topic: str, proto: Any = None, schema: dict[str, Any] | None = None) -> int:
        if topic not in self._channels:
            if proto is not None:
                sid, enc = register_schema(self.writer, type(proto)), MessageEncoding.Protobuf
            else:
                sid = self.writer.register_schema(name=str(schema["title"]), encoding=SchemaEncoding.JSONSchema,
                                                  data=json.dumps(schema).encode())
                enc = MessageEncoding.JSON
            self._channels[topic] = self.writer.register_channel(topic=topic, message_encoding=enc, schema_id=sid)
        return self._channels[topic]

    def proto(self, topic: str, message: Any, t_ns: int) -> None:
        """Write a protobuf message at sim time ``t_ns``."""
        self._write(self._channel(topic, proto=message), topic, message.SerializeToString(), t_ns)

    def json(self, topic: str, schema: dict[str, Any], value: Any, t_ns: int) -> None:
        """Write a JSON message (its channel's JSON schema is ``schema``)."""
        self._write(self._channel(topic, schema=schema), topic, json.dumps(value).encode(), t_ns)

    def _write(self, channel: int, topic: str, data: bytes, t_ns: int) -> None:
        seq = self.counts.get(topic, 0)
        self.writer.add_message(channel_id=channel, log_time=t_ns, publish_time=t_ns, data=data, sequence=seq)
        self.counts[topic] = seq + 1

    def close(self) -> Path:
        """Footer, fsync, rename PATH.partial -> PATH (idempotent)."""
        if not self.closed:
            self.closed = True
            self.writer.finish()
            self._f.flush()
            os.fsync(self._f.fileno())
            self._f.close()
            self.partial.replace(self.path)
        return self.path

    def abort(self) -> None:
        """Drop the partial file."""
        if not self.closed:
            self.closed = True
            self._f.close()
            self.partial.unlink(missing_ok=True)


class McapRecorder(TrialObserver):
    """The TrialObserver of ``--mcap``: streams every control tick into an McapFile, finalises on finish."""

    def __init__(self, path: str | Path, plans: list[dict[str, Any]] | None = None) -> None:
        """``plans``: the robots' plan dicts to draw when the trial runs on explicit paths (the exporter's re-run)."""
        self.file = McapFile(path)
        self.path = self.file.path
        self._plans = plans
        self._names: list[str] = []
        self._t = 0

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        """The static scene at t = 0 and the trial's parameters as MCAP metadata."""
        scenario = load_scenario(scenario)
        self._names = [r.name for r in scenario.robots]
        self._actors = tuple(getattr(scenario, "actors", None) or ())
        self._fan = msg.scan_geometry(scenario)
        dicts = self._plans if plans is None else [r.to_dict() for r in plans.robots]
        self.file.proto("/scene", msg.scene_update(scenario, dicts), 0)
        self.file.writer.add_metadata("epso-sim", {"scenario": scenario.name,
                                                   "parameters": json.dumps(parameters, default=str)})

    def on_step(self, step: int, sim_time: float, positions: np.ndarray, quaternions: np.ndarray,
                metrics: dict[str, np.ndarray]) -> None:
        """Frames, poses and the per-robot metrics of one tick."""
        t = self._t = msg.ns(sim_time)
        self.file.proto("/tf", msg.transforms(self._names, positions, quaternions, t), t)
        self.file.proto("/robots/poses", msg.poses(positions, quaternions, t), t)
        values = {n: {k: float(v[i]) for k, v in metrics.items()} for i, n in enumerate(self._names)}
        self.file.json("/metrics", msg.METRICS_SCHEMA, values, t)

    def on_rays(self, step: int, sim_time: float, origins: np.ndarray, directions: np.ndarray,
                distances: np.ndarray) -> None:
        """Each robot's rangefinder fan as a LaserScan in its frame."""
        t = msg.ns(sim_time)
        for i, n in enumerate(self._names):
            self.file.proto(f"/robots/{n}/scan", msg.scan(n, self._fan, distances[i], t), t)

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        """An event line on /events."""
        t = msg.ns(sim_time)
        self.file.proto("/events", msg.log(text, level, t), t)

    def on_realism(self, step: int, sim_time: float, estimate: np.ndarray, actor_pos: np.ndarray,
                   actor_yaw: np.ndarray) -> None:
        """A realism trial's tick: the estimated poses on /robots/estimates, the actors on /actors."""
        t = msg.ns(sim_time)
        self.file.proto("/robots/estimates", msg.yaw_poses(estimate, t), t)
        if len(actor_pos):
            from sim.actors.scene import actor_rgb

            rgbs = [rgba01(actor_rgb(a)) for a in self._actors]
            self.file.proto("/actors", msg.actors_update(self._actors, actor_pos, actor_yaw, rgbs, t), t)

    def on_finish(self, result: Any) -> None:
        """The result (or the error in flight) on /result at the last tick's time; then the file is finalised."""
        if self.file.closed:
            return
        if result is None:
            exc = sys.exc_info()[1]
            info: dict[str, Any] = {"status": "error", "message": f"{type(exc).__name__}: {exc}" if exc else ""}
        else:
            info = result.to_dict()
            for r in info["robots"]:
                r.pop("trajectory", None)
        self.file.json("/result", msg.RESULT_SCHEMA, info, self._t)
        self.file.close()
