"""One physics trial: plan, build the scene, drive every robot along its path, measure.

``run_trial(scenario, planner, seed)`` plans (or takes a plan or explicit paths), builds the
MuJoCo scene and steps it with the pure-pursuit controller and rangefinder avoidance at
``control_rate_hz`` until every robot is done, the time limit passes, a robot is stuck
(no progress for ``stuck_time_s``) or the physics goes unstable (NaN, MuJoCo warnings).
Those outcomes are statuses of the ``TrialResult``, never exceptions.

With ``dynamics="kinematic"`` the same controller drives the ideal unicycle twin
(sim.kinematic); the MuJoCo scene is still used, but only to cast the rangefinder rays
from the twin's poses (mj_kinematics + mj_sensorPos). The twin has no contact forces, so
its contacts are geometric overlaps (a robot disc inside a shelf or another robot).

Speed: per control tick the loop reads all robots at once by fancy indexing, runs the
vectorised controller, then steps MuJoCo ``substeps`` times. Rangefinders are evaluated
only on the last substep of a tick (mjDSBL_SENSOR on the others: nothing reads them in
between). The contact list is inspected every physics step only in ticks where some robot
is close enough to a shelf, wall or robot to touch it within the tick; the actuator power
|τ·ω| of every physics step goes into a preallocated buffer that is summed into the wheel
energy ∫|τ·ω|dt every ENERGY_BATCH_TICKS ticks. With three robots a numpy call costs about
as much as its work, so the hot loop counts calls: masks are tested with np.count_nonzero,
arrays gathered with ``take``, and per-tick work that cannot change is skipped (docs/trials.md §Speed).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from epso.errors import ParameterError
from epso.metrics import path_length
from epso.scenario import Box, Circle, Scenario, circle_signed_distance, load_scenario
from sim.avoidance import MODES, AvoidanceParams, RayGeometry, avoid_step, initial_avoidance
from sim.controller import PursuitParams, initial_state, pack_paths, pursuit_step, wheel_speeds
from sim.kinematic import quaternion_from_yaw, twist_work, unicycle_step
from sim.scene import GEOM_ROBOT, GEOM_SHELF, GEOM_WALL, build_scene
from sim.trial_metrics import TouchCounter, TrialBuffers, robot_metrics

SCHEMA = 1
STATUSES = ("success", "collision", "timeout", "stuck", "unstable", "plan_failed")
DYNAMICS = ("mujoco", "kinematic")
MAX_TIME_LIMIT_S = 36_000.0
"""Longest trial accepted (10 sim-hours): buffers are preallocated for the whole limit."""
STATIC, ROBOT = 0, 1
"""Columns of the touch flags: shelf or wall, another robot."""
_PHYSICS_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)

ENERGY_BATCH_TICKS = 25
"""Ticks of per-substep actuator power buffered before they are summed into the energy."""

ControlHook = Callable[[float, np.ndarray], None]
"""Called each tick with (sim_time, wheel commands (R, 2)); may edit the commands in place."""


@dataclass(frozen=True)
class TrialSettings:
    """Everything besides the plan that decides a trial (stored in the result's parameters)."""

    dynamics: str = "mujoco"
    avoidance: str = "yield"
    control_rate_hz: float = 25.0
    """Nav2's controller default is 20 Hz; 25 Hz keeps the loop well under the physics cost."""
    timestep_s: float = 0.002
    time_limit_s: float | None = None
    """None: 3 x the longest path at cruise speed (at least 10 s)."""
    stuck_time_s: float = 20.0
    progress_epsilon_m: float = 0.1
    goal_tolerance_m: float = 0.5
    """A robot has reached its goal when it stops within this distance of it."""


@dataclass(frozen=True)
class RobotResult:
    """One robot's entry in the result JSON."""

    name: str
    reached: bool
    time_to_goal_s: float | None
    planned_length_m: float
    smoothed_length_m: float | None
    executed_length_m: float
    turn_points_planned: int
    turn_points_executed: int
    tracking_error_rms_m: float
    tracking_error_max_m: float
    min_clearance_m: float
    min_robot_separation_m: float
    shelf_contacts: int
    robot_contacts: int
    energy_j: float
    final_position: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["final_position"] = [float(self.final_position[0]), float(self.final_position[1])]
        return d


@dataclass(frozen=True, eq=False)
class TrialResult:
    """What happened in one trial; ``to_dict()`` is the result JSON of DESIGN.md."""

    scenario: str
    planner: str
    seed: int
    dynamics: str
    status: str
    planning_time_s: float
    wall_time_s: float
    sim_time_s: float
    sim_steps: int
    robots: tuple[RobotResult, ...]
    parameters: dict[str, Any]
    message: str = ""
    """One line on why the status is what it is (not in the JSON)."""
    trajectory: np.ndarray | None = field(default=None, repr=False)
    """(T, R, 2) positions per control tick (not in the JSON)."""
    loop_wall_s: float = 0.0
    """Wall time of the stepping loop alone, without planning and scene building (not in the JSON)."""
    loop_cpu_s: float = 0.0
    """CPU time of this process in the stepping loop (steadier than wall time on a busy machine)."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA,
            "scenario": self.scenario,
            "planner": self.planner,
            "seed": int(self.seed),
            "dynamics": self.dynamics,
            "status": self.status,
            "planning_time_s": float(self.planning_time_s),
            "wall_time_s": float(self.wall_time_s),
            "sim_time_s": float(self.sim_time_s),
            "sim_steps": int(self.sim_steps),
            "robots": [r.to_dict() for r in self.robots],
            "parameters": self.parameters,
        }

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def robot(self, name: str) -> RobotResult:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)


def write_result(result: TrialResult, path: Path | str) -> Path:
    """Write result.json atomically (temp file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".result-", suffix=".json", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(result.to_json())
            f.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for sharing
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# --------------------------------------------------------------------------- entry point


def run_trial(
    scenario: Scenario | str | Path,
    planner: str,
    seed: int,
    *,
    dynamics: str = "mujoco",
    time_limit: float | None = None,
    avoidance: str = "yield",
    observer: Any = None,
    plan: Any = None,
    paths: Sequence[np.ndarray] | None = None,
    control_rate_hz: float = 25.0,
    stuck_time_s: float = 20.0,
    pursuit: PursuitParams | None = None,
    avoidance_params: AvoidanceParams | None = None,
    control_hook: ControlHook | None = None,
    progress: Callable[[float, float], None] | None = None,
    **params: Any,
) -> TrialResult:
    """Plan ``scenario`` with ``planner`` and ``seed`` (``params`` are planner overrides) and
    run it; or run a given ``plan`` (an epso.planners.Plan) or explicit ``paths`` (one (N, 2)
    array per robot, scenario order; ``planner`` is then only a label).

    ``observer`` (sim.observer.TrialObserver) hears about the run; ``control_hook`` may edit
    the wheel commands each tick (tests inject NaN with it); ``progress(sim_time, limit)``
    is called about once per simulated second.
    """
    scenario = load_scenario(scenario)
    settings = _settings(dynamics, avoidance, time_limit, control_rate_hz, stuck_time_s)
    obs = observer
    result: TrialResult | None = None
    try:
        result = _run(scenario, planner, seed, settings, obs, plan, paths, pursuit, avoidance_params,
                      control_hook, progress, params)
        return result
    finally:
        if obs is not None:
            obs.on_finish(result)


def _settings(
    dynamics: str, avoidance: str, time_limit: float | None, rate: float, stuck: float
) -> TrialSettings:
    if dynamics not in DYNAMICS:
        raise ParameterError(f"dynamics: must be one of {', '.join(DYNAMICS)} (got {dynamics!r})")
    if avoidance not in MODES:
        raise ParameterError(f"avoidance: must be one of {', '.join(MODES)} (got {avoidance!r})")
    if time_limit is not None and not (math.isfinite(time_limit) and 0 < time_limit <= MAX_TIME_LIMIT_S):
        raise ParameterError(
            f"time_limit: must be a positive number of seconds up to {MAX_TIME_LIMIT_S:g} (got {time_limit!r})"
        )
    if not (1.0 <= rate <= 500.0):
        raise ParameterError(f"control_rate_hz: must be between 1 and 500 (got {rate!r})")
    if not stuck > 0:
        raise ParameterError(f"stuck_time_s: must be positive (got {stuck!r})")
    return TrialSettings(dynamics=dynamics, avoidance=avoidance, control_rate_hz=float(rate),
                         time_limit_s=time_limit, stuck_time_s=float(stuck))


@dataclass(frozen=True)
class _Tracks:
    """What each robot tracks and the planned numbers that go into the result."""

    paths: list[np.ndarray]
    planned_length: list[float]
    smoothed_length: list[float | None]
    turn_points_planned: list[int]
    plan_failed: list[bool]
    planner_parameters: dict[str, Any]
    planning_time_s: float
    plan: Any


def _tracks(
    scenario: Scenario, planner: str, seed: int, plan: Any, paths: Sequence[np.ndarray] | None,
    params: Mapping[str, Any],
) -> _Tracks:
    """Plan (unless given a plan or paths) and extract the per-robot paths and planned metrics."""
    from epso.metrics import turn_points

    R = len(scenario.robots)
    if paths is not None:
        if len(paths) != R:
            raise ParameterError(f"paths: need one path per robot ({R}), got {len(paths)}")
        ps = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
        lengths = [path_length(p) for p in ps]
        return _Tracks(ps, lengths, [None] * R, [turn_points(p) for p in ps], [False] * R,
                       {"explicit_paths": True}, 0.0, None)
    if plan is None:
        from epso.planners import plan as make_plan

        plan = make_plan(scenario, planner, seed, **params)
    ps = [np.asarray(r.path, dtype=float) for r in plan.robots]
    smooths = plan.parameters.get("smoothing", "none") not in (None, "none", "polyline")
    return _Tracks(
        ps,
        [path_length(r.waypoints) for r in plan.robots],
        [float(r.length_m) if smooths else None for r in plan.robots],
        [int(r.turn_points) for r in plan.robots],
        [not bool(r.reached_goal) for r in plan.robots],
        dict(plan.parameters),
        float(plan.planning_time_s),
        plan,
    )


# --------------------------------------------------------------------------- the loop


class _Static:
    """Shelves and walls as arrays, for fast clearance of robot centres.

    Same arithmetic as epso.scenario.box_signed_distance / circle_signed_distance (so the
    numbers are identical), with the box centres and half sizes computed once.
    """

    def __init__(self, scenario: Scenario) -> None:
        obs = scenario.all_obstacles
        self.boxes = np.array([(*o.min, *o.max) for o in obs if isinstance(o, Box)], float).reshape(-1, 4)
        self.circles = np.array([(*o.center, o.radius) for o in obs if isinstance(o, Circle)], float).reshape(-1, 3)
        self.center = 0.5 * (self.boxes[:, :2] + self.boxes[:, 2:])
        self.half = 0.5 * (self.boxes[:, 2:] - self.boxes[:, :2])

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        """Signed distance (N,) of points (N, 2) to the nearest shelf or wall (inf if none)."""
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        d = self._boxes(pts) if len(self.boxes) else np.full(len(pts), np.inf)
        if len(self.circles):
            d = np.minimum(d, circle_signed_distance(pts, self.circles).min(axis=1))
        return d

    def _boxes(self, pts: np.ndarray) -> np.ndarray:
        """Distance (N,) to the nearest box: outside part sqrt(mx² + my²) plus inside part min(max(qx, qy), 0)."""
        q = np.abs(pts[:, None, :] - self.center) - self.half
        qx, qy = q[..., 0], q[..., 1]
        mx, my = np.maximum(qx, 0.0), np.maximum(qy, 0.0)
        return (np.sqrt(mx * mx + my * my) + np.minimum(np.maximum(qx, qy), 0.0)).min(axis=1)


def _run(
    scenario: Scenario,
    planner: str,
    seed: int,
    settings: TrialSettings,
    obs: Any,
    plan: Any,
    paths: Sequence[np.ndarray] | None,
    pursuit: PursuitParams | None,
    avoidance_params: AvoidanceParams | None,
    control_hook: ControlHook | None,
    progress: Callable[[float, float], None] | None,
    params: Mapping[str, Any],
) -> TrialResult:
    t_wall = time.perf_counter()
    tracks = _tracks(scenario, planner, seed, plan, paths, params)
    robot_cfg = scenario.robot
    scene = build_scene(scenario, timestep=settings.timestep_s)
    m, d, ix = scene.model, scene.make_data(), scene.index

    cruise = robot_cfg.cruise_speed
    limit = settings.time_limit_s
    if limit is None:
        limit = min(MAX_TIME_LIMIT_S, max(10.0, 3.0 * max(path_length(p) for p in tracks.paths) / cruise))
    settings = replace(settings, time_limit_s=float(limit), goal_tolerance_m=float(
        tracks.planner_parameters.get("goal_tolerance_m", settings.goal_tolerance_m)))
    pp = pursuit or PursuitParams(cruise_speed=cruise, max_speed=robot_cfg.max_speed)
    ap = replace(avoidance_params or AvoidanceParams(), mode=settings.avoidance, robot_radius=robot_cfg.radius)
    substeps = max(1, int(round(1.0 / (settings.control_rate_hz * m.opt.timestep))))
    dt = substeps * m.opt.timestep
    parameters = {
        "planner": tracks.planner_parameters,
        "trial": asdict(replace(settings, control_rate_hz=1.0 / dt)),
        "controller": asdict(pp),
        "avoidance": asdict(ap),
        "robot": asdict(robot_cfg),
    }
    if obs is not None:
        obs.on_start(scenario, tracks.plan, parameters)

    loop = _Loop(scenario, scene, m, d, ix, settings, pp, ap, tracks, substeps, dt, obs, control_hook, seed)
    status, message = loop.run(progress)
    metrics = robot_metrics(loop.buffers, loop.static)
    cap = float(max(scenario.world.width, scenario.world.height))
    robots = []
    for i, spec in enumerate(scenario.robots):
        ttg = loop.time_to_goal[i]
        robots.append(RobotResult(
            name=spec.name,
            reached=bool(loop.reached[i]),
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
            shelf_contacts=int(loop.touches.events[i, STATIC]),
            robot_contacts=int(loop.touches.events[i, ROBOT]),
            energy_j=float(loop.energy_robot()[i]),
            final_position=(float(loop.final_pose[i, 0]), float(loop.final_pose[i, 1])),
        ))
    result = TrialResult(
        scenario=scenario.name,
        planner=planner,
        seed=int(seed),
        dynamics=settings.dynamics,
        status=status,
        planning_time_s=tracks.planning_time_s,
        wall_time_s=time.perf_counter() - t_wall,
        sim_time_s=round(loop.sim_time, 9),
        sim_steps=loop.steps,
        robots=tuple(robots),
        parameters=parameters,
        message=message,
        trajectory=loop.buffers.trajectory().copy(),
        loop_wall_s=loop.loop_wall_s,
        loop_cpu_s=loop.loop_cpu_s,
    )
    if obs is not None:
        obs.on_event(loop.steps, loop.sim_time, f"status: {status} ({message})",
                     "INFO" if status == "success" else "WARN")
    return result


class _Loop:
    """The state of a running trial (one object so the hot loop reads locals, not dicts)."""

    def __init__(self, scenario, scene, m, d, ix, settings, pp, ap, tracks, substeps, dt, obs, hook, seed):  # noqa: ANN001, PLR0913
        self.scenario, self.m, self.d, self.ix = scenario, m, d, ix
        self.settings, self.pp, self.ap = settings, pp, ap
        self.substeps, self.dt, self.obs, self.hook = substeps, dt, obs, hook
        self.kinematic = settings.dynamics == "kinematic"
        R = ix.n_robots
        self.R = R
        self.names = ix.robot_names
        self.paths = pack_paths(tracks.paths)
        self.plan_failed = np.array(tracks.plan_failed)
        self.goals = np.array([r.goal for r in scenario.robots], dtype=float)
        self.static = _Static(scenario)
        self.rays = RayGeometry(ix.ray_angle, ix.ray_sector, ix.geometry.radius)
        self.rng = np.random.default_rng([int(seed), 5])
        capacity = int(math.ceil(settings.time_limit_s / dt)) + 2
        self.buffers = TrialBuffers.allocate(capacity, R)
        self.touches = TouchCounter(R, 2, release_s=0.1)
        self.energy = np.zeros(m.nu)
        self.power = np.zeros((ENERGY_BATCH_TICKS * substeps, m.nu))
        """|τ·ω| of every substep of the last ticks, summed into ``energy`` every ENERGY_BATCH_TICKS."""
        self.power_tick = 0
        self.energy_twin = np.zeros(R)
        self.reached = np.zeros(R, bool)
        self.stuck = np.zeros(R, bool)
        self.time_to_goal = np.full(R, np.inf)
        self.sim_time = 0.0
        self.steps = 0
        self.final_pose = np.zeros((R, 3))
        self.loop_wall_s = 0.0
        self.loop_cpu_s = 0.0
        self.qidx = ix.qpos_adr[:, None] + np.arange(7)
        self.vidx = ix.qvel_adr[:, None] + np.arange(2)
        self.flags = int(m.opt.disableflags)
        self.flags_nosensor = self.flags | int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self.warn_ids = np.array([int(w) for w in _PHYSICS_WARNINGS])
        self.z0 = d.qpos[self.qidx[:, 2]].copy()
        self.twin_pose = ix.poses(d) if self.kinematic else None
        self.twin_v = np.zeros(R)
        self.twin_w = np.zeros(R)
        self.travel = 2.0 * ix.geometry.max_speed * dt
        self.near_margin = self.travel + 0.05
        self.bound = ix.geometry.radius
        self.gap_static = -1.0
        """Lower bound of the smallest gap of any robot to a shelf or wall (m, < 0: unknown)."""
        self.gap_robot = math.inf if R < 2 else -1.0
        """Lower bound of the smallest robot-robot gap."""
        self.eye_big = np.eye(R) * 1e9
        kinds = ix.geom_kind
        self.geom_static = (kinds == GEOM_SHELF) | (kinds == GEOM_WALL)
        self.geom_robot = ix.geom_robot
        self.geom_is_robot = kinds == GEOM_ROBOT
        act = ix.actuator
        self.act_robot = np.zeros(m.nu, dtype=int)
        self.act_robot[act.ravel()] = np.repeat(np.arange(R), act.shape[1])
        # inertia about z of the whole robot, for the twin's ideal work
        self.inertia_z = float(m.body_subtreemass[ix.body[0]] * ix.geometry.radius**2 / 2.0)
        self._views(m, d, ix)

    def _views(self, m: mujoco.MjModel, d: mujoco.MjData, ix: Any) -> None:
        """MjData arrays and flat indices the hot loop reads every tick (attribute access and
        fancy indexing cost more than the work on three robots; ``take`` is cheap)."""
        self.qpos, self.qvel, self.ctrl = d.qpos, d.qvel, d.ctrl
        self.sensordata = d.sensordata
        self.warn_number = d.warning.number
        self.act_flat = ix.actuator.ravel()
        self.wheel_dof = ix.wheel_dof_adr
        self.ray_rows = ix.ray_rows
        self.ray_range = ix.ray_range
        self.site_xpos = d.site_xpos.reshape(-1)
        self.site_xmat = d.site_xmat.reshape(-1)
        self.ray_pos_idx = ix.ray_site[..., None] * 3 + np.arange(3)
        self.ray_dir_idx = ix.ray_site[..., None] * 9 + np.array([2, 5, 8])
        rows = list(self.power)
        self.power_rows = [rows[i : i + self.substeps] for i in range(0, len(rows), self.substeps)]
        """Per buffered tick, the rows its substeps write."""

    # ------------------------------------------------------------------ readings

    def pose_speed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Planar poses (R, 3), forward speeds (R,) and raw qpos rows (R, 7)."""
        if self.kinematic:
            q = np.zeros((self.R, 7))
            q[:, :2] = self.twin_pose[:, :2]
            q[:, 2] = self.z0
            q[:, 3:] = quaternion_from_yaw(self.twin_pose[:, 2])
            return self.twin_pose.copy(), self.twin_v.copy(), q
        q = self.qpos.take(self.qidx)
        w, x, y, z = q[:, 3], q[:, 4], q[:, 5], q[:, 6]
        yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        vel = self.qvel.take(self.vidx)
        pose = np.empty((self.R, 3))
        pose[:, :2] = q[:, :2]
        pose[:, 2] = yaw
        return pose, vel[:, 0] * np.cos(yaw) + vel[:, 1] * np.sin(yaw), q

    def ray_readings(self) -> np.ndarray:
        """(R, K) rangefinder readings, -1 where nothing is within range."""
        dist = self.sensordata.take(self.ray_rows)
        return np.where((dist < 0) | (dist > self.ray_range), -1.0, dist)

    def ray_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """Ray origins and unit directions (R, K, 3), as SceneIndex.ray_frames, by flat ``take``."""
        return self.site_xpos.take(self.ray_pos_idx), self.site_xmat.take(self.ray_dir_idx)

    def energy_robot(self) -> np.ndarray:
        if self.kinematic:
            return self.energy_twin
        return np.bincount(self.act_robot, weights=self.energy, minlength=self.R)

    def near_anything(self, pose: np.ndarray, clearance: np.ndarray | None = None) -> bool:
        """Could any robot touch a shelf, wall or robot before the next tick?

        Keeps lower bounds of the smallest gap of any robot to static geometry and to another
        robot, shrunk each tick by the farthest a robot can travel; exact distances are
        computed again only when a bound falls below the margin, so far from everything this
        is nearly free. (A scalar bound: rounding is monotonic, so the minimum of per-robot
        bounds shrunk alike equals the shrunk minimum.) ``clearance`` is this tick's
        ``static.signed_distance`` of the robot centres if the caller already has it.
        """
        travel = self.travel
        self.gap_static -= travel
        self.gap_robot -= 2.0 * travel
        margin = self.near_margin
        if self.gap_static < margin:
            sd = self.static.signed_distance(pose[:, :2]) if clearance is None else clearance
            self.gap_static = float((sd - self.bound).min())
        if self.gap_robot < margin and self.R > 1:
            diff = pose[:, None, :2] - pose[None, :, :2]
            sep = np.sqrt((diff**2).sum(axis=2)) + self.eye_big
            self.gap_robot = float((sep.min(axis=1) - 2.0 * self.bound).min())
        return self.gap_static < margin or self.gap_robot < margin

    def contact_flags(self) -> np.ndarray:
        """(R, 2) touching a shelf/wall, touching another robot, from MuJoCo's contact list."""
        flags = np.zeros((self.R, 2), bool)
        n = self.d.ncon
        if n == 0:
            return flags
        g = self.d.contact.geom[:n]
        r0, r1 = self.geom_robot[g[:, 0]], self.geom_robot[g[:, 1]]
        s0, s1 = self.geom_static[g[:, 0]], self.geom_static[g[:, 1]]
        hit = (r0 >= 0) & s1
        flags[r0[hit], STATIC] = True
        hit = (r1 >= 0) & s0
        flags[r1[hit], STATIC] = True
        rr = (r0 >= 0) & (r1 >= 0) & (r0 != r1)
        flags[r0[rr], ROBOT] = True
        flags[r1[rr], ROBOT] = True
        return flags

    def twin_flags(self, pose: np.ndarray) -> np.ndarray:
        """The twin's touches: a robot disc overlapping a shelf or wall, or another robot."""
        flags = np.zeros((self.R, 2), bool)
        flags[:, STATIC] = self.static.signed_distance(pose[:, :2]) < self.bound
        if self.R > 1:
            diff = pose[:, None, :2] - pose[None, :, :2]
            sep = np.sqrt((diff**2).sum(axis=2)) + self.eye_big
            flags[:, ROBOT] = (sep < 2.0 * self.bound).any(axis=1)
        return flags

    def touch(self, flags: np.ndarray, t: float) -> np.ndarray:
        """Debounced touch events that began at sim time ``t``."""
        return self.touches.update(flags, t)

    # ------------------------------------------------------------------ stepping

    def physics(self, near: bool) -> np.ndarray | None:
        """Advance MuJoCo one tick; returns touch events that began, or None if none possible."""
        m, d, opt = self.m, self.d, self.m.opt
        af, av = d.actuator_force, d.actuator_velocity
        h = opt.timestep
        rows = self.power_rows[self.power_tick]
        if not near:
            self._substeps_far(m, d, opt, af, av, rows)
            began_any = None
        else:
            began_any = self._substeps_near(m, d, opt, af, av, h, rows)
        self.power_tick += 1
        if self.power_tick == ENERGY_BATCH_TICKS:
            self.sum_energy()
        self.steps += self.substeps
        self.sim_time = self.steps * h
        return began_any

    def sum_energy(self) -> None:
        """Add the buffered ticks' ∫|τ·ω|dt to ``energy`` and empty the buffer."""
        n = self.power_tick * self.substeps
        self.energy += np.abs(self.power[:n]).sum(axis=0) * self.m.opt.timestep
        self.power_tick = 0

    def _substeps_far(  # noqa: PLR0913
        self, m: mujoco.MjModel, d: mujoco.MjData, opt: Any, af: np.ndarray, av: np.ndarray, rows: list[np.ndarray]
    ) -> None:
        """One tick of mj_step calls with nothing to touch: sensors on the last substep only,
        actuator power τ·ω of every substep into its row of ``rows``."""
        step, multiply = mujoco.mj_step, np.multiply
        opt.disableflags = self.flags_nosensor
        for row in rows[:-1]:
            step(m, d)
            multiply(af, av, out=row)
        opt.disableflags = self.flags
        step(m, d)
        multiply(af, av, out=rows[-1])

    def _substeps_near(  # noqa: PLR0913
        self, m: mujoco.MjModel, d: mujoco.MjData, opt: Any, af: np.ndarray, av: np.ndarray, h: float,
        rows: list[np.ndarray],
    ) -> np.ndarray | None:
        """As _substeps_far, also reading the contact list after every substep; returns the touch
        events that began in the tick."""
        began_any = None
        opt.disableflags = self.flags_nosensor
        last = self.substeps - 1
        for k, row in enumerate(rows):
            if k == last:
                opt.disableflags = self.flags
            mujoco.mj_step(m, d)
            np.multiply(af, av, out=row)
            began = self.touch(self.contact_flags(), self.sim_time + (k + 1) * h)
            began_any = began if began_any is None else (began_any | began)
        return began_any

    def twin(self, wheels: np.ndarray) -> np.ndarray:
        """Advance the twin one tick and cast its rays; returns touch events that began."""
        geo = self.ix.geometry
        v = 0.5 * geo.wheel_radius * (wheels[:, 0] + wheels[:, 1])
        w = geo.wheel_radius * (wheels[:, 1] - wheels[:, 0]) / geo.track
        self.energy_twin += twist_work(self.twin_v, self.twin_w, v, w, float(geo.mass), self.inertia_z)
        self.twin_pose = unicycle_step(self.twin_pose, v, w, self.dt)
        self.twin_v, self.twin_w = v, w
        self.steps += 1
        self.sim_time = self.steps * self.dt
        self.place_twin()
        if not self.near_anything(self.twin_pose):
            return self.touch(np.zeros((self.R, 2), bool), self.sim_time)
        return self.touch(self.twin_flags(self.twin_pose), self.sim_time)

    def place_twin(self) -> None:
        d = self.d
        _, _, q = self.pose_speed()
        d.qpos[self.qidx] = q
        mujoco.mj_kinematics(self.m, d)
        mujoco.mj_sensorPos(self.m, d)

    def unstable(self, pose: np.ndarray) -> str | None:
        if np.count_nonzero(np.isfinite(pose)) < pose.size:
            return "NaN in the robot state"
        if not self.kinematic and np.count_nonzero(self.warn_number):  # any warning at all: which?
            n = self.warn_number.take(self.warn_ids)
            if np.count_nonzero(n):
                w = _PHYSICS_WARNINGS[int(np.flatnonzero(n)[0])]
                return f"MuJoCo warning {w.name}"
        return None

    def event(self, text: str, level: str = "INFO") -> None:
        if self.obs is not None:
            self.obs.on_event(self.steps, self.sim_time, text, level)

    def run(self, progress: Callable[[float, float], None] | None) -> tuple[str, str]:
        """Step until done; returns (status, message)."""
        s = self.settings
        R, dt, obs = self.R, self.dt, self.obs
        paths, pp, ap, geo = self.paths, self.pp, self.ap, self.ix.geometry
        count = np.count_nonzero  # far cheaper than .any() / .all() on arrays of three
        ctrl = initial_state(paths)
        av = initial_avoidance(R)
        active = av.active
        best = np.zeros(R)
        last_progress_t = np.zeros(R)
        if self.kinematic:
            self.place_twin()
        limit = float(s.time_limit_s)
        next_report = 0.0
        unstable_msg: str | None = None
        stuck_msg = ""
        t0, c0 = time.perf_counter(), time.process_time()
        while True:
            pose, speed, q = self.pose_speed()
            unstable_msg = self.unstable(pose)
            if unstable_msg:
                break
            rays = self.ray_readings()
            cmd, ctrl = pursuit_step(pp, paths, ctrl, pose, speed, dt, av.offset)
            v, w, av = avoid_step(ap, av, self.rays, rays, pose, cmd.v, cmd.omega, dt, self.rng, ctrl.arrived)
            wheels = wheel_speeds(v, w, geo.wheel_radius, geo.track, geo.max_wheel_speed)
            if count(self.stuck):
                wheels[self.stuck] = 0.0
            if self.hook is not None:
                self.hook(self.sim_time, wheels)
            self.buffers.record(pose[:, :2], cmd.cross_track)
            # goal, progress, events
            now_reached = ctrl.arrived & ~self.reached
            if count(now_reached):
                self._goals(now_reached, pose)
            moved = ctrl.progress > best + s.progress_epsilon_m
            np.copyto(best, ctrl.progress, where=moved)
            last_progress_t[moved | ctrl.arrived] = self.sim_time
            clearance = None
            if obs is not None:
                active, clearance = self._observe(obs, av, active, pose, speed, q, cmd.cross_track, wheels, rays)
            if progress is not None and self.sim_time >= next_report:
                progress(self.sim_time, limit)
                next_report += 1.0
            # end conditions: every robot arrived or given up as stuck (it then stands still)
            # t - min(last) > limit, robot by robot (exact: t - x is monotonic in x), without the reduction
            idle = self.sim_time - last_progress_t > s.stuck_time_s
            if count(idle):
                stuck_msg = self._stuck(ctrl.arrived, idle, stuck_msg)
            if count(ctrl.arrived | self.stuck) == R:
                break
            if self.sim_time >= limit - 1e-9:
                break
            # act and step
            if not self.kinematic:
                self.ctrl.put(self.act_flat, wheels)
                began = self.physics(self.near_anything(pose, clearance))
            else:
                if count(np.isfinite(wheels)) < wheels.size:
                    unstable_msg = "NaN in the wheel commands"
                    break
                began = self.twin(wheels)
            if began is not None and obs is not None and count(began):
                for i, k in zip(*np.nonzero(began), strict=True):
                    what = "a shelf or wall" if k == STATIC else "another robot"
                    self.event(f"{self.names[i]}: contact with {what}", "WARN")
        self.sum_energy()
        self.loop_wall_s = time.perf_counter() - t0
        self.loop_cpu_s = time.process_time() - c0
        self.final_pose = pose
        if progress is not None:
            progress(self.sim_time, limit)
        return self._status(unstable_msg, stuck_msg, ctrl.arrived)

    def _goals(self, now_reached: np.ndarray, pose: np.ndarray) -> None:
        """Robots that just stopped at their path end: reached if within the goal tolerance."""
        now_reached &= np.hypot(*(pose[:, :2] - self.goals).T) <= self.settings.goal_tolerance_m
        if np.count_nonzero(now_reached):
            self.reached |= now_reached
            self.time_to_goal[now_reached] = self.sim_time
            for i in np.flatnonzero(now_reached):
                self.event(f"{self.names[i]}: goal reached at {self.sim_time:.2f} s")

    def _stuck(self, arrived: np.ndarray, idle: np.ndarray, stuck_msg: str) -> str:
        """Give up on robots ``idle`` (no progress for stuck_time_s) that have not arrived (they
        stand still from now on); returns the status message (the first robot given up names it)."""
        limit = self.settings.stuck_time_s
        newly_stuck = ~arrived & ~self.stuck & idle
        if np.count_nonzero(newly_stuck):
            self.stuck |= newly_stuck
            for i in np.flatnonzero(newly_stuck):
                if not stuck_msg:
                    stuck_msg = f"{self.names[i]} made no progress for {limit:g} s"
                self.event(f"{self.names[i]}: stuck (no progress for {limit:g} s)", "WARN")
        return stuck_msg

    def _observe(  # noqa: PLR0913
        self, obs: Any, av: Any, was_active: np.ndarray, pose: np.ndarray, speed: np.ndarray, q: np.ndarray,
        cross_track: np.ndarray, wheels: np.ndarray, rays: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Tell the observer about this tick (avoidance on/off events, step metrics, rays).

        Returns the avoidance flags (the next tick compares against them) and the robots'
        clearance, which near_anything reuses instead of computing it again.
        """
        active = av.active
        changed = active != was_active
        if np.count_nonzero(changed):
            for i in np.flatnonzero(changed):
                self.event(f"{self.names[i]}: avoidance ({self.ap.mode}) {'on' if active[i] else 'off'}")
        measured = wheels if self.kinematic else self.qvel.take(self.wheel_dof)
        clearance = self.static.signed_distance(pose[:, :2])
        obs.on_step(self.steps, self.sim_time, q[:, :3], q[:, 3:7], {
            "speed": speed, "tracking_error": cross_track, "clearance": clearance,
            "wheel_speed_left": measured[:, 0], "wheel_speed_right": measured[:, 1],
        })
        origins, directions = self.ray_frames()
        obs.on_rays(self.steps, self.sim_time, origins, directions, rays)
        return active, clearance

    def _status(self, unstable_msg: str | None, stuck_msg: str, arrived: np.ndarray) -> tuple[str, str]:
        ev = self.touches.events
        if unstable_msg:
            return "unstable", unstable_msg
        if ev.sum() > 0:
            who = [self.names[i] for i in np.flatnonzero(ev.sum(axis=1))]
            n_static, n_robot = int(ev[:, STATIC].sum()), int(ev[:, ROBOT].sum())
            return "collision", (
                f"{n_static} shelf/wall and {n_robot} robot contact event(s) (counted per robot): {', '.join(who)}"
            )
        if self.reached.all():
            return "success", "every robot reached its goal"
        if any(self.plan_failed):
            who = [self.names[i] for i in np.flatnonzero(self.plan_failed)]
            return "plan_failed", f"the plan does not reach the goal of {', '.join(who)}"
        if stuck_msg:
            return "stuck", stuck_msg
        short = [self.names[i] for i in np.flatnonzero(arrived & ~self.reached)]
        if short:
            return "stuck", f"{', '.join(short)} stopped at the path end, outside the goal tolerance"
        return "timeout", f"time limit {self.settings.time_limit_s:g} s reached"


# --------------------------------------------------------------------------- reporting


def results_table(results: Sequence[TrialResult]) -> str:
    """A short text table, one column per trial (planners side by side), rows per robot metric."""
    if not results:
        return ""
    head = results[0]
    lines = [f"{head.scenario} seed {head.seed}: dynamics {head.dynamics}, avoidance "
             f"{head.parameters['avoidance']['mode']}"]
    rows: list[tuple[str, list[str]]] = [
        ("planner", [r.planner for r in results]),
        ("status", [r.status for r in results]),
        ("sim time (s)", [f"{r.sim_time_s:.1f}" for r in results]),
        ("wall time (s)", [f"{r.wall_time_s:.2f}" for r in results]),
    ]
    for i, name in enumerate(rb.name for rb in head.robots):
        rs = [r.robots[i] for r in results]
        rows += [
            (f"{name} reached", ["yes" if x.reached else "no" for x in rs]),
            (f"{name} time (s)", ["-" if x.time_to_goal_s is None else f"{x.time_to_goal_s:.1f}" for x in rs]),
            (f"{name} path/driven (m)", [
                f"{(x.smoothed_length_m or x.planned_length_m):.1f}/{x.executed_length_m:.1f}" for x in rs]),
            (f"{name} turns plan/driven", [f"{x.turn_points_planned}/{x.turn_points_executed}" for x in rs]),
            (f"{name} track rms/max (m)", [
                f"{x.tracking_error_rms_m:.2f}/{x.tracking_error_max_m:.2f}" for x in rs]),
            (f"{name} min clear/sep (m)", [f"{x.min_clearance_m:.2f}/{x.min_robot_separation_m:.2f}" for x in rs]),
            (f"{name} contacts shelf/robot", [f"{x.shelf_contacts}/{x.robot_contacts}" for x in rs]),
            (f"{name} energy (J)", [f"{x.energy_j:.0f}" for x in rs]),
        ]
    w0 = max(len(k) for k, _ in rows)
    widths = [max(len(v[j]) for _, v in rows) for j in range(len(results))]
    for key, values in rows:
        cells = "  ".join(f"{v:>{widths[j]}}" for j, v in enumerate(values))
        lines.append(f"{key:<{w0}}  {cells}")
    return "\n".join(lines)
