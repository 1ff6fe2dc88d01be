"""A real robot in the trial loop: what the stages see (noisy rays, the estimated pose) and what the
motors get (delayed, limited commands), plus the actors; built only when something is not perfect.

``Reality.sense(o, backend)`` turns the exact Observation into the one the tracker and the
avoidance act on and records truth and estimate; ``Reality.actuate(wheels, backend)`` edits the
wheel commands in place; sim.trial.realism_metrics turns what it recorded into each robot's
``navigation`` block of the result. The monitor and the
metrics keep reading the truth. Every draw comes from generators seeded by the trial seed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from sim.actors.runtime import Actors
from sim.backends.base import Observation
from sim.control.pursuit import PathSet, PursuitParams, track_progress
from sim.estimation import ESTIMATORS, EstimatorContext, Measurements
from sim.realism.actuation import Actuator
from sim.realism.sensors import Encoders, Gyro, noisy_rays
from sim.realism.settings import Realism
from sim.realism.variation import FloorPatches
from sim.scene.robot import ray_distances
from sim.scene.sensors import lidar_angles

TRUTH_WINDOW_M = 2.0
"""The true pose's nearest path point is searched this far (arc length) either side of the tracker's
progress, plus the tick's largest localisation error (rounded up to a metre): the tracker's window
follows the estimate, which may lead or trail the truth by that much."""


@dataclass(frozen=True)
class RealismConfig:
    """What a trial was asked for: the settings, the estimator and the preset they came from."""

    settings: Realism
    localisation: str = "truth"
    preset: str = "none"

    def needed(self, scenario: Any) -> bool:
        """False when the trial is today's perfect one (no Reality object is built at all)."""
        return not (self.settings.perfect and self.localisation == "truth" and not scenario.actors)


class Reality:
    """The per-trial realism state (R robots)."""

    def __init__(self, cfg: RealismConfig, scene: Any, data: Any, field: Any, seed: int, dt: float,
                 drawn: dict[str, Any] | None = None) -> None:
        s, ix, geo = cfg.settings, scene.index, scene.index.geometry
        R = ix.n_robots
        self.cfg, self.s, self.ix, self.dt, self.data = cfg, s, ix, dt, data
        rng = [np.random.default_rng([int(seed), 24, k]) for k in range(5)]
        self.ray_rng = rng[0]
        self.encoders = Encoders(s.odometry, R, rng[1])
        self.gyro = Gyro(s.imu, R, rng[2]) if s.imu.gyro else None
        self.gyro_rows = getattr(ix, "gyro_rows", None)
        self.actuator = Actuator(s.actuation, geo, R, dt)
        start = np.array([[r.start[0], r.start[1], r.heading] for r in scene.scenario.robots], dtype=float)
        ctx = EstimatorContext(
            start=start, wheel_radius=geo.wheel_radius * self.encoders.scale,
            track=geo.track * self.encoders.track_scale, robot_radius=geo.radius, ray_angle=ix.ray_angle,
            ray_range=ix.ray_range, scenario=scene.scenario, rng=rng[3],
            noise={"range": s.rangefinder.range_sigma_m, "encoder": s.odometry.encoder_sigma_rad,
                   "calibration": max(s.odometry.radius_error, s.odometry.track_error),
                   "gyro": s.imu.gyro_noise, "gyro_bias": s.imu.gyro_bias_sigma},
            scan_angle=lidar_angles(s.lidar.lidar_rays) if s.lidar.lidar_rays else None,
            scan_range=s.lidar.lidar_range_m)
        self.estimator = ESTIMATORS.get(cfg.localisation)(ctx)
        self.actors = (Actors(scene.scenario.actors, scene.model, data, geo.radius, field.boxes, field.circles, R)
                       if scene.scenario.actors else None)
        self.patches = FloorPatches(scene.model, ix, drawn) if drawn and drawn.get("patches") else None
        self.wheel_angle = np.zeros((R, 2))
        self.last_yaw: np.ndarray | None = None
        self.truth: list[np.ndarray] = []
        self.estimate: list[np.ndarray] = []
        self.speed: list[np.ndarray] = []
        self.estimate_cross: list[np.ndarray] = []
        """Per tick, the tracker's cross-track (R,), taken on the estimate."""
        self.paths: tuple[PathSet, PursuitParams] | None = None
        self.rays: tuple[np.ndarray, np.ndarray] | None = None
        """(exact, measured) readings of the last tick (for observers and the noise test)."""

    def sense(self, o: Observation, backend: Any) -> Observation:
        """The observation the stages act on: estimated pose and speed, measured rays; steps the actors."""
        rays = o.rays
        if self.patches is not None and backend.name == "mujoco":
            self.patches.update(backend.data)
        if self.s.rangefinder.active:
            rays = noisy_rays(o.rays, self.s.rangefinder, self.ix.ray_range, self.ray_rng)
        self.rays = (o.rays, rays)
        delta = self.encoders.increments(self._wheel_angles(backend))
        gyro = None if self.gyro is None else self.gyro.read(self._yaw_rate(o, backend))
        pose = self.estimator.update(Measurements(self.dt, delta, gyro, rays, o.pose, self._scan(backend)))
        ds = 0.5 * (delta * self.encoders.scale * self.ix.geometry.wheel_radius).sum(axis=1)
        speed = o.speed if self.cfg.localisation == "truth" else ds / self.dt
        self.truth.append(o.pose.copy())
        self.estimate.append(np.array(pose, dtype=float))
        self.speed.append(o.speed.copy())
        if self.actors is not None:
            vel = np.column_stack([o.speed * np.cos(o.pose[:, 2]), o.speed * np.sin(o.pose[:, 2])])
            self.actors.step(o.pose[:, :2], vel, self.dt)
        return Observation(np.asarray(pose, dtype=float), speed, o.qpos, rays)

    def follow(self, paths: PathSet, params: PursuitParams) -> None:
        """The paths the tracker follows (the whole paths, arc length as its progress) and its
        parameters, so that the tracking error can be taken on the truth."""
        self.paths = (paths, params)
        self._windows: dict[int, PursuitParams] = {}

    def tracking_error(self, pose: np.ndarray, progress: np.ndarray, estimated: np.ndarray) -> np.ndarray:
        """The true pose's cross-track (R,): its distance to the path near the tracker's ``progress``.
        Records ``estimated``, the tracker's cross-track on the estimate; with the truth as the
        estimate (or no paths given) that is returned as it is."""
        self.estimate_cross.append(np.array(estimated, dtype=float))
        if self.cfg.localisation == "truth" or self.paths is None:
            return estimated
        paths, params = self.paths
        off = np.hypot(*(pose[:, :2] - self.estimate[-1][:, :2]).T)
        reach = int(np.ceil(TRUTH_WINDOW_M + float(off.max(initial=0.0))))
        if reach not in self._windows:
            self._windows[reach] = replace(params, window_back=max(params.window_back, reach),
                                           window_ahead=max(params.window_ahead, reach))
        return track_progress(paths, pose[:, :2], progress, self._windows[reach], 0.0)[1]

    def actuate(self, wheels: np.ndarray, backend: Any, commanded: np.ndarray) -> None:
        """Latency, acceleration and torque-speed limits on the wheel commands (R, 2), in place."""
        if self.s.actuation != type(self.s.actuation)():
            self.actuator(wheels, backend.measured_wheel_rates(commanded))

    def _scan(self, backend: Any) -> np.ndarray | None:
        """The localisation scanner's measured readings (R, L), or None without one."""
        rows = self.ix.lidar_rows
        if rows is None:
            return None
        exact = ray_distances(backend.data.sensordata, rows, self.s.lidar.lidar_range_m)
        return noisy_rays(exact, self.s.rangefinder, self.s.lidar.lidar_range_m, self.ray_rng)

    def _wheel_angles(self, backend: Any) -> np.ndarray:
        """True wheel joint angles (R, 2): MuJoCo's joints, or the twin's rates integrated."""
        if backend.name == "mujoco":
            return backend.data.qpos[self.ix.wheel_qpos_adr]
        self.wheel_angle = self.wheel_angle + backend.measured_wheel_rates(np.zeros_like(self.wheel_angle)) * self.dt
        return self.wheel_angle

    def _yaw_rate(self, o: Observation, backend: Any) -> np.ndarray:
        """True yaw rate (R,): the MuJoCo gyro sensor's z, or the twin's yaw difference."""
        if backend.name == "mujoco" and self.gyro_rows is not None:
            return backend.data.sensordata[self.gyro_rows]
        last, self.last_yaw = self.last_yaw, o.pose[:, 2].copy()
        return np.zeros(len(o.pose)) if last is None else np.angle(np.exp(1j * (o.pose[:, 2] - last))) / self.dt

    def parameters(self, drawn: dict[str, Any]) -> dict[str, Any]:
        """What the result's parameters record about realism."""
        return {"preset": self.cfg.preset, "localisation": self.cfg.localisation, **self.s.to_dict(),
                "drawn": drawn, "actors": [a.name for a in self.ix_actors()]}

    def ix_actors(self) -> tuple:
        """The scenario's actor specs of this trial (none without actors)."""
        return () if self.actors is None else self.actors.specs
