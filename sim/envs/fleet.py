"""The trial's own stages driven one control tick at a time, with the learning robots' wheels set from outside.

``Fleet.reset`` builds an episode exactly as ``run_trial`` builds a trial (sim.trial.trial_stages:
the scene, the physics backend, the tracker, the avoidance and the monitor); ``Fleet.step`` runs one
tick of the loop (sim.trial.loop) and then replaces the learners' wheel commands with the actions.
The robots that do not learn follow their planned paths with the chosen avoidance (a robot whose
plan does not reach its goal stands at its start, as a trial holds it). Learners track nothing:
their "path" is the straight line to their goal, which only the monitor's bookkeeping sees.
With realism (EnvConfig ``realism``/``localisation``) a tick is the loop's: the stages act on the sensed
state (``seen``: measured rays, estimated pose), the motors limit every robot's wheels, the monitor
and the rewards judge the truth (``obs``).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from epso.errors import ParameterError
from epso.scenario import Scenario, load_scenario
from sim.backends import Observation
from sim.envs.config import EnvConfig
from sim.realism.config import realism_config
from sim.scene import ray_layout, robot_geometry, wheel_speeds
from sim.trial.loop import actuate, decide, on_truth, sense
from sim.trial.run import trial_stages
from sim.trial.settings import run_settings

GOAL_BOUND_M = 1000.0
"""Bound of the robot-frame goal in the observation space (one space for every floor size)."""
PLAN_CACHE_SIZE = 64
"""Plans kept per process (keyed by floor, planner and plan seed): a reset with a seen seed does not replan."""


@dataclass(frozen=True)
class Limits:
    """The learners' action limits and observation bounds, from the robot model."""

    max_wheel: float
    max_speed: float
    max_omega: float
    ray_range: float
    n_rays: int
    goal_bound: float
    wheel_radius: float
    track: float


def limits_for(scenario: Scenario) -> Limits:
    """The learners' limits for the scenario's robot block (sim.scene.robot: the model is built from it)."""
    geo, w = robot_geometry(scenario.robot), scenario.robot.max_speed / scenario.robot.wheel_radius
    return Limits(float(w), float(geo.max_speed), float(2.0 * geo.wheel_radius * w / geo.track),
                  float(geo.ray_range), int(ray_layout(scenario.robot).n_rays), GOAL_BOUND_M,
                  float(geo.wheel_radius), float(geo.track))


class Fleet:
    """One episode's stages; ``learners`` are robot indices whose wheels the caller sets."""

    def __init__(self, cfg: EnvConfig) -> None:
        self.cfg = cfg
        self._plans: OrderedDict[tuple[Any, ...], list[np.ndarray]] = OrderedDict()
        self._base = self._generate(cfg.family, cfg.floor_seed, {}) if cfg.family else load_scenario(cfg.scenario)
        self.scenario: Scenario = self._base
        self.limits = limits_for(self._base)
        self.estimates = realism_config(self._base, cfg.realism or None, cfg.localisation or None, None).needed(
            self._base)
        """Realism gives the observation a ``pose_estimate`` (the same for every floor of the env)."""

    def floor(self, seed: int, options: Mapping[str, Any] | None) -> Scenario:
        """The episode's floor: ``options`` family (+ floor_seed, family_params) or scenario, else the config's."""
        opts = dict(options or {})  # other keys are ignored, as PettingZoo's API test expects
        if "family" in opts or "floor_seed" in opts:
            family = str(opts.get("family", self.cfg.family))
            if not family:
                raise ParameterError("options.floor_seed: needs a family (options or the env's family=)")
            return self._generate(family, int(opts.get("floor_seed", seed)), dict(opts.get("family_params") or {}))
        if "scenario" in opts:
            return load_scenario(opts["scenario"])
        return self._base

    def _generate(self, family: str, floor_seed: int, params: Mapping[str, Any]) -> Scenario:
        """A generated floor with the env's family_params under ``params``."""
        from epso.generate import generate

        return generate(family, floor_seed, **{**self.cfg.family_params, **params})

    def reset(self, seed: int, options: Mapping[str, Any] | None, learners: Sequence[int] | None,
              scenario: Scenario | None = None) -> Observation:
        """Build the episode on its floor (``scenario``, else the one ``options`` pick; ``learners`` None:
        every robot learns); returns the first observation."""
        scenario = self.scenario = scenario or self.floor(seed, options)
        R = len(scenario.robots)
        self.learners = np.arange(R) if learners is None else np.asarray(learners, dtype=int)
        plan_seed = int((options or {}).get("plan_seed", seed))
        paths = self.paths = self._paths(scenario, plan_seed)
        limit = self.cfg.time_limit_s or None
        settings = run_settings(dynamics=self.cfg.dynamics, avoidance=self.cfg.avoidance, time_limit_s=limit,
                                realism=self.cfg.realism or None, localisation=self.cfg.localisation or None)
        _, self.stages = trial_stages(scenario, self.cfg.planner, seed, settings=settings, plan=paths)
        st = self.stages
        self.backend, self.time_limit = st.backend, float(st.settings.time_limit_s)
        self.goals = np.array([r.goal for r in scenario.robots], dtype=float)
        self.tolerance = float(st.settings.goal_tolerance_m)
        self.obs = st.backend.observe()
        self.seen = sense(st.real, self.obs, st.backend)
        if limits_for(scenario) != self.limits or (st.real is not None) != self.estimates:
            raise ParameterError(f"options: floor {scenario.name}'s robot model or realism differs from the env's "
                                 f"({self.cfg.scenario}); the spaces would change")
        self.yaw_prev = self.obs.pose[:, 2].copy()
        self.omega = np.zeros(R)
        self.distance = np.hypot(*(self.obs.pose[:, :2] - self.goals).T)
        self.reached = np.zeros(R, bool)
        self.collided = np.zeros(R, bool)
        self.failure: str | None = None
        return self.obs

    def _paths(self, scenario: Scenario, plan_seed: int) -> list[np.ndarray]:
        """Followers: their planned paths (their start alone when the plan does not reach the goal);
        learners: the straight line to the goal. Plans are cached per floor, planner and seed."""
        straight = [np.array([r.start, r.goal], dtype=float) for r in scenario.robots]
        followers = sorted(set(range(len(scenario.robots))) - set(self.learners.tolist()))
        if not followers:
            return straight
        key = (scenario.name, repr(scenario.world), len(scenario.robots), self.cfg.planner, plan_seed)
        if key not in self._plans:
            from epso.planners import plan

            p = plan(scenario, self.cfg.planner, plan_seed)
            self._plans[key] = [np.asarray(r.path, dtype=float) if r.reached_goal else np.array([spec.start], float)
                                for r, spec in zip(p.robots, scenario.robots, strict=True)]
            while len(self._plans) > PLAN_CACHE_SIZE:
                self._plans.popitem(last=False)
        planned = self._plans[key]
        return [straight[i] if i in set(self.learners.tolist()) else planned[i] for i in range(len(straight))]

    def wheels(self, actions: np.ndarray, form: str) -> np.ndarray:
        """Wheel speeds (L, 2) for the learners' actions (``wheels`` or ``twist``), clipped to the limits."""
        lim = self.limits
        a = np.asarray(actions, dtype=float).reshape(-1, 2)
        if form == "wheels":
            return np.clip(a, -lim.max_wheel, lim.max_wheel)
        v = np.clip(a[:, 0], -lim.max_speed, lim.max_speed)
        w = np.clip(a[:, 1], -lim.max_omega, lim.max_omega)
        return wheel_speeds(v, w, lim.wheel_radius, lim.track, lim.max_wheel)

    def step(self, learner_wheels: np.ndarray, stopped: np.ndarray | None = None) -> None:
        """One control tick: the loop's stages for every robot, then the learners' wheels (``stopped``
        learners stand still); records who reached, who touched, and a physics failure."""
        st, o, b = self.stages, self.obs, self.backend
        track, avoid, monitor = st.track, st.avoid, st.monitor
        cmd, wheels = decide(track, avoid, monitor, self.seen)  # the stages act on what the robots sense
        wheels[self.learners] = learner_wheels
        if stopped is not None:
            wheels[self.learners[stopped]] = 0.0
        cmd = on_truth(st.real, o, cmd, track)  # tracking error on the true pose
        monitor.update(b.sim_time, o.pose, cmd.cross_track, track.state, avoid.state, o.speed, track.excused())
        actuate(st.real, wheels, b)  # the motors of a real robot, the learners' too
        refused = b.check_commands(wheels)
        if refused:
            self.failure = refused
            return
        began = b.advance(wheels, monitor.touch, None)
        self.collided = np.zeros(len(wheels), bool) if began is None else began.any(axis=1)
        if began is not None:
            monitor.contacts(began, b.sim_time, o.pose)
        self._observe()

    def _observe(self) -> None:
        """The new observation, yaw rates from the heading change, distances and arrivals."""
        o = self.obs = self.backend.observe()
        if self.stages.monitor.unstable(o, self.backend):
            self.failure = self.stages.monitor.failure
        self.seen = o if self.failure is not None else sense(self.stages.real, o, self.backend)
        yaw = o.pose[:, 2]
        self.omega = np.angle(np.exp(1j * (yaw - self.yaw_prev))) / self.backend.dt
        self.yaw_prev = yaw.copy()
        self.distance = np.hypot(*(o.pose[:, :2] - self.goals).T)
        self.reached = self.distance <= self.tolerance

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the reset."""
        return float(self.backend.sim_time)

    @property
    def timed_out(self) -> bool:
        """The episode's time limit has passed."""
        return self.sim_time >= self.time_limit - 1e-9
