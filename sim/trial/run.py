"""``run_trial``: plan, build the scene and the stages, run the loop, assemble the TrialResult."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from epso.metrics import path_length
from epso.planners.result import Plan
from epso.scenario.model import Scenario, load_scenario
from sim.avoidance import AvoidanceParams, RayGeometry, make_avoidance
from sim.backends import ROBOT, STATIC, StaticField, make_backend
from sim.control.pursuit import PursuitParams, pack_paths
from sim.control.tracker import Tracker
from sim.execution import EXECUTIONS, Delays, ExecutionContext, FinishedSleep, skip_rangefinders
from sim.realism.config import realism_config
from sim.realism.runtime import RealismConfig, Reality
from sim.realism.variation import apply_variation
from sim.scene.cache import trial_scene
from sim.trial.coordination import (
    check_coordination,
    coordinate_tracks,
    coordination_failure,
    execution_mode,
    hold_at_start,
    make_executor,
    timed_time_limit,
)
from sim.trial.feed import ObserverFeed
from sim.trial.jit_clock import JitClock
from sim.trial.loop import Avoider, ControlHook, LoopEnd, Progress, run_loop
from sim.trial.metrics import decimate, robot_metrics
from sim.trial.monitor import Monitor
from sim.trial.observer import TrialObserver
from sim.trial.outcome import robot_outcomes, trial_outcome
from sim.trial.realism_metrics import actor_tracks, realism_navigation
from sim.trial.result import RobotResult, TrialResult
from sim.trial.settings import MAX_TIME_LIMIT_S, RunSettings, TrialSettings, check_settings
from sim.trial.standard_metrics import standard_metrics
from sim.trial.tracks import Tracks, plan_tracks


def run_trial(
    scenario: Scenario | str | Path,
    planner: str,
    seed: int,
    *,
    settings: RunSettings | None = None,
    observer: TrialObserver | None = None,
    plan: Plan | Sequence[np.ndarray] | None = None,
    control_hook: ControlHook | None = None,
    progress: Progress | None = None,
) -> TrialResult:
    """Plan ``scenario`` with ``planner`` and ``seed`` and run it with ``settings``
    (sim.trial.settings.RunSettings, e.g. ``run_settings(dynamics="kinematic", time_limit_s=30)``).

    ``plan`` is a given epso.planners.Plan, or explicit paths (one (N, 2) array per robot,
    scenario order; ``planner`` is then only a label); None plans with ``settings.planner``
    overrides. ``observer`` (sim.trial.observer.TrialObserver) hears about the run;
    ``control_hook`` may edit the wheel commands each tick (tests inject NaN with it);
    ``progress(sim_time, limit)`` is called about once per simulated second. What the settings
    choose: coordination (``priority`` times the plan in space-time first, sim.trial.coordination),
    the executor of a timed plan and its delays (sim.execution), the realism of the robot
    (sim.realism), and whether a robot whose plan does not reach its goal is driven
    (``trial.drive_anyway``; otherwise status ``plan_failed``).
    """
    scenario = load_scenario(scenario)
    run = settings or RunSettings()
    trial = check_settings(**asdict(run.trial))
    check_coordination(run.coordination, run.priority)
    ctx = _execution(run.execution, run.delays, seed, scenario)
    real_cfg = realism_config(scenario, run.realism, run.localisation, run.realism_params)
    result: TrialResult | None = None
    try:
        with JitClock() as jit:  # numba compile/load time is the install's, not the trial's: left out
            t_wall = time.perf_counter()
            tracks = coordinate_tracks(scenario, _tracks(scenario, planner, seed, plan, run.planner),
                                       run.coordination, run.priority)
            setup = _setup(scenario, seed, trial, tracks, run.pursuit, run.avoidance_params, observer, ctx, real_cfg)
            end = run_loop(setup.backend, setup.track, setup.avoid, setup.monitor, setup.feed, control_hook,
                           progress, float(setup.settings.time_limit_s), setup.real, setup.rest)
            wall = time.perf_counter() - t_wall - jit.seconds
        result = _result(scenario, planner, seed, setup, tracks, end, wall)
        if setup.feed is not None:
            setup.feed.event(f"status: {result.status} ({result.message})",
                             "INFO" if result.status == "success" else "WARN")
        return result
    finally:
        if observer is not None:
            observer.on_finish(result)


def _tracks(scenario: Scenario, planner: str, seed: int, plan: Plan | Sequence[np.ndarray] | None,
            overrides: Mapping[str, Any]) -> Tracks:
    """The tracks of a given Plan, of explicit paths, or of a plan made now with ``overrides``."""
    if plan is None or isinstance(plan, Plan):
        return plan_tracks(scenario, planner, seed, plan, None, overrides)
    return plan_tracks(scenario, planner, seed, None, plan, overrides)


def _execution(execution: str, delays: Delays | None, seed: int, scenario: Scenario) -> ExecutionContext:
    """The checked executor choice of a timed plan (sim.execution)."""
    if execution != "auto":
        EXECUTIONS.check(execution)
    return ExecutionContext(execution, delays or Delays(), int(seed), scenario.robot.radius)


@dataclass(frozen=True, eq=False)
class _Setup:
    """The stages of one trial, built and wired."""

    settings: TrialSettings
    parameters: dict[str, Any]
    field: StaticField
    backend: Any
    track: Tracker
    avoid: Avoider
    monitor: Monitor
    feed: ObserverFeed | None
    real: Reality | None = None
    rest: FinishedSleep | None = None


def _completed(settings: TrialSettings, tracks: Tracks, cruise: float) -> TrialSettings:
    """The settings completed from the plan: a time limit (3x the longest path at cruise, at least 10 s,
    or what a timed plan needs) unless given, and the planner's goal tolerance."""
    limit = settings.time_limit_s
    if limit is None:
        limit = max(10.0, 3.0 * max(path_length(p) for p in tracks.paths) / cruise)
        limit = min(MAX_TIME_LIMIT_S, timed_time_limit(tracks, limit))
    return replace(settings, time_limit_s=float(limit), goal_tolerance_m=float(
        tracks.planner_parameters.get("goal_tolerance_m", settings.goal_tolerance_m)))


def _setup(  # noqa: PLR0913
    scenario: Scenario, seed: int, settings: TrialSettings, tracks: Tracks, pursuit: PursuitParams | None,
    avoidance_params: AvoidanceParams | None, obs: Any, ctx: ExecutionContext,
    real_cfg: RealismConfig | None = None,
) -> _Setup:
    """Scene, settings completed from the plan, parameters for the result, the stages; tells the observer."""
    robot_cfg = scenario.robot
    real_cfg = real_cfg if real_cfg is not None and real_cfg.needed(scenario) else None
    scene = trial_scene(scenario, timestep=settings.timestep_s, gyro=bool(real_cfg and real_cfg.settings.imu.gyro),
                        lidar_rays=real_cfg.settings.lidar.lidar_rays if real_cfg else 0)
    adg_only = real_cfg is None and settings.avoidance == "none" and execution_mode(tracks, ctx) == "adg"
    if adg_only and obs is None:
        skip_rangefinders(scene.model)  # nothing reads the rays: at 500 robots they are 98% of a step
    drawn = {} if real_cfg is None or not real_cfg.settings.variation.active else apply_variation(
        scene.model, scene.index, real_cfg.settings.variation, np.random.default_rng([int(seed), 24, 9]),
        scenario.world)
    ix = scene.index
    cruise = robot_cfg.cruise_speed
    failure = coordination_failure(tracks)
    if failure:
        tracks = hold_at_start(scenario, tracks)
    settings = _completed(settings, tracks, cruise)
    pp = pursuit or PursuitParams(cruise_speed=cruise, max_speed=robot_cfg.max_speed)
    ap = replace(avoidance_params or AvoidanceParams(), mode=settings.avoidance, robot_radius=robot_cfg.radius)
    substeps = max(1, int(round(1.0 / (settings.control_rate_hz * scene.model.opt.timestep))))
    dt = substeps * scene.model.opt.timestep
    parameters = {
        "planner": tracks.planner_parameters,
        "trial": asdict(replace(settings, control_rate_hz=1.0 / dt)),
        "controller": asdict(pp),
        "avoidance": asdict(ap),
        "robot": asdict(robot_cfg),
    }
    field = StaticField(scenario)
    backend = make_backend(settings.dynamics, scene, field, substeps)
    real = None if real_cfg is None else Reality(real_cfg, scene, backend.data, field, seed, dt, drawn)
    if real is not None:
        parameters["realism"] = real.parameters(drawn)
    if obs is not None:
        obs.on_start(scenario, tracks.plan, parameters)
        obs.on_attach(backend)
    rays = RayGeometry(ix.ray_angle, ix.ray_sector, ix.geometry.radius)
    mode = make_avoidance(ap, rays, np.random.default_rng([int(seed), 5]))
    mode.attach(field.boxes, field.circles, cruise)
    track, timing_params = make_executor(pp, tracks, dt, ctx)
    if real is not None:
        real.follow(pack_paths(tracks.paths), pp)  # tracking error on the true pose (sim.trial.loop.on_truth)
    parameters.update(timing_params)
    feed = None if obs is None else ObserverFeed(obs, backend, field)
    monitor = Monitor(ix.robot_names, np.array([r.goal for r in scenario.robots], dtype=float), tracks.plan_failed,
                      settings, int(math.ceil(settings.time_limit_s / dt)) + 2, None if feed is None else feed.event,
                      ap.mode)
    monitor.plan_failed_msg = failure
    rest = FinishedSleep(scene.model, ix.body) if adg_only and settings.dynamics == "mujoco" else None
    return _Setup(settings, parameters, field, backend, track,
                  Avoider(mode, ix.n_robots, ix.geometry, dt), monitor, feed, real, rest)


def _result(  # noqa: PLR0913
    scenario: Scenario, planner: str, seed: int, setup: _Setup, tracks: Tracks, end: LoopEnd, wall_s: float
) -> TrialResult:
    """The TrialResult from what the monitor and backend measured."""
    monitor, backend = setup.monitor, setup.backend
    monitor.buffers.trim()  # before any view of them: the result keeps the rows (0.29 GB at 500 robots), no copy
    ends = np.array([p[-1] for p in tracks.paths], dtype=float).reshape(-1, 2)
    outcomes = robot_outcomes(monitor, end.pose, ends, setup.settings.drive_anyway)
    status, message = trial_outcome(monitor, outcomes)
    metrics = robot_metrics(monitor.buffers, setup.field)
    standard = standard_metrics(scenario, monitor.buffers, float(backend.dt), float(scenario.robot.radius),
                                float(scenario.robot.max_speed), np.array([o[0] == "success" for o in outcomes]),
                                monitor.time_to_goal, metrics.executed_length_m)
    traj = monitor.buffers.trajectory()
    energy = backend.energy()
    cap = float(max(scenario.world.width, scenario.world.height))
    events = monitor.touches.events
    extras = None if setup.real is None else realism_navigation(setup.real)
    robots = []
    for i, spec in enumerate(scenario.robots):
        ttg = monitor.time_to_goal[i]
        robots.append(RobotResult(
            name=spec.name,
            reached=bool(monitor.reached[i]),
            time_to_goal_s=None if not math.isfinite(ttg) else round(float(ttg), 6),
            planned_length_m=float(tracks.planned_length[i]),
            smoothed_length_m=None if tracks.smoothed_length[i] is None else float(tracks.smoothed_length[i]),
            executed_length_m=float(metrics.executed_length_m[i]),
            turn_points_planned=int(tracks.turn_points_planned[i]),
            turn_points_executed=int(metrics.turn_points_executed[i]),
            tracking_error_rms_m=float(metrics.tracking_error_rms_m[i]),
            tracking_error_max_m=float(metrics.tracking_error_max_m[i]),
            min_clearance_m=float(min(metrics.min_clearance_m[i], cap)),
            min_robot_separation_m=float(min(metrics.min_robot_separation_m[i], cap)),
            shelf_contacts=int(events[i, STATIC]),
            robot_contacts=int(events[i, ROBOT]),
            energy_j=float(energy[i]),
            **standard.robot(i),
            final_position=(float(end.pose[i, 0]), float(end.pose[i, 1])),
            status=outcomes[i][0],
            reason=outcomes[i][1],
            trajectory=tuple(decimate(traj[:, i])),
            events=tuple(monitor.events[i]),
            plan=None if tracks.plan_dicts is None else tracks.plan_dicts[i],
            navigation=None if extras is None else extras[i],
        ))
    return TrialResult(
        scenario=scenario.name, planner=planner, seed=int(seed), dynamics=setup.settings.dynamics,
        status=status, planning_time_s=tracks.planning_time_s, wall_time_s=wall_s,
        sim_time_s=round(backend.sim_time, 9), sim_steps=backend.steps, robots=tuple(robots),
        parameters=setup.parameters, message=message, trajectory=_frozen(monitor.buffers.trajectory()),
        loop_wall_s=end.wall_s, loop_cpu_s=end.cpu_s, setup_time_s=tracks.setup_time_s,
        execution=_execution_numbers(setup.track, tracks, [r.time_to_goal_s for r in robots]),
        actors=None if setup.real is None else actor_tracks(setup.real),
    )


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only view: the result's arrays are values (the monitor records nothing after the trial)."""
    v = a.view()
    v.flags.writeable = False
    return v


def _execution_numbers(track: Any, tracks: Tracks, times_to_goal: list[float | None]) -> dict[str, Any] | None:
    """sim.execution.timed's MAPF numbers for a timed plan's trial; the others never import it (nor epso.mapf)."""
    if getattr(track, "waiting_s", None) is None:
        return None
    from sim.execution.timed import execution_summary

    return execution_summary(track, tracks, times_to_goal)


def trial_stages(
    scenario: Scenario, planner: str, seed: int, *, settings: RunSettings | None = None,
    plan: Plan | Sequence[np.ndarray] | None = None,
) -> tuple[Tracks, _Setup]:
    """The tracks and the built, wired stages of one trial without running its loop: what
    sim.envs drives tick by tick (the same stages run_trial runs, not a second simulator). The
    arguments are run_trial's (``setup.real`` is None for the perfect robot); a timed plan gets the
    settings' executor and delays (sim.execution), coordination is not used here."""
    run = settings or RunSettings()
    trial = check_settings(**asdict(run.trial))
    real_cfg = realism_config(scenario, run.realism, run.localisation, run.realism_params)
    tracks = _tracks(scenario, planner, seed, plan, run.planner)
    return tracks, _setup(scenario, seed, trial, tracks, run.pursuit, run.avoidance_params, None,
                          _execution(run.execution, run.delays, seed, scenario), real_cfg)


__all__ = ["run_trial", "trial_stages"]
