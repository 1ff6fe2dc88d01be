"""Speed figures for this machine, each against a baseline measured in the same process.

Two-core machines shared with other work are noisy, so no figure here is an absolute
promise: every one comes with an in-process baseline and their ratio, and the goals are
set on ratios. Four parts, also run alone by ``scripts/bench_*.py``:

* planning: the vectorised swarm against a per-particle Python loop of the same update
  (same random numbers, so the loop must find the same best waypoints), ``plan()`` time
  per planner and fitness evaluations per second;
* physics: raw ``mj_step`` rate of a scene with and without the rangefinders;
* trial: the trial loop's physics steps per second against raw ``mj_step`` on the same
  model, wall time per trial and sim-seconds per wall-second;
* recording: trial wall time with and without the rerun recorder, and the file size.

``run_bench(settings)`` runs all four and returns the JSON-ready report of ``epso-sim bench``.
"""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from epso.fitness import Fitness, euclidean_distance
from epso.planners import PLANNERS, map_cache, plan, resolve_params
from epso.planners.pso_planners import PsoPlanner
from epso.pso import SwarmParams, swarm_search
from epso.pso_reference import RecordingRng, reference_swarm
from epso.scenario import load_scenario

Tick = Callable[[], None]
"""Called once per finished repeat (progress bars)."""

SCENARIO = "thesis-env1"
PSO_PLANNERS = tuple(name for name, cls in PLANNERS.items() if issubclass(cls, PsoPlanner))
"""The swarm planners the planning figures cover (the OMPL baselines are not the swarm's speed)."""
PLANNING_SHARE_GOAL = 0.05
"""Planning at most 5 % of a thesis-env1 trial's wall time (plan + drive), for every swarm planner."""
SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def _tick(tick: Tick | None) -> None:
    if tick is not None:
        tick()


# --------------------------------------------------------------------------- planning


def bench_plans(repeats: int, scenario: str = SCENARIO, tick: Tick | None = None) -> dict[str, dict[str, float]]:
    """Seconds per plan() for each planner (map cache warm), over seeds 0..repeats-1."""
    s = load_scenario(scenario)
    t0 = time.perf_counter()
    map_cache(s, SwarmParams().resolution_m)
    cold = time.perf_counter() - t0
    out: dict[str, dict[str, float]] = {"_grid_build": {"seconds": cold}}
    for name in PSO_PLANNERS:
        plan(s, name, 0)  # warm geodesic fields too
        times, evals = [], []
        for seed in range(repeats):
            t = time.perf_counter()
            p = plan(s, name, seed)
            times.append(time.perf_counter() - t)
            evals.append(p.evaluations)
            _tick(tick)
        out[name] = {
            "mean_s": float(np.mean(times)),
            "min_s": float(np.min(times)),
            "evaluations": float(np.mean(evals)),
            "evals_per_s": float(np.sum(evals) / np.sum(times)),
        }
    return out


def bench_swarm(
    repeats: int, scenario: str = SCENARIO, loop_repeats: int = 1, tick: Tick | None = None
) -> dict[str, float]:
    """Fitness evaluations per second: vectorised swarm_search vs the per-particle loop (medians)."""
    s = load_scenario(scenario)
    params = resolve_params(s, "mpso-tuned").swarm  # 10 updates per search: the work a per-particle loop repeats
    grid = map_cache(s, params.resolution_m).grid
    centers = np.array([r.start for r in s.robots], dtype=float)
    goals = np.array([r.goal for r in s.robots], dtype=float)
    radius = s.robot.radius + 0.5 * params.resolution_m
    fit = Fitness(grid, euclidean_distance(goals), centers, radius, params)
    bounds = (grid.width, grid.height)
    evals = len(centers) * params.swarm_size * (params.inner_iterations + 1)

    vec_times = []
    for seed in range(repeats):
        t = time.perf_counter()
        swarm_search(np.random.default_rng(seed), centers, fit, params, bounds)
        vec_times.append(time.perf_counter() - t)
    _tick(tick)
    rec = RecordingRng(np.random.default_rng(0))
    vec = swarm_search(rec, centers, fit, params, bounds)  # type: ignore[arg-type]
    loop_times = []
    for _ in range(max(1, loop_repeats)):
        t = time.perf_counter()
        loop_pos, loop_fit = reference_swarm(rec.draws, centers, fit, params, bounds)
        loop_times.append(time.perf_counter() - t)
        _tick(tick)
    vec_time, loop_time = float(np.median(vec_times)), float(np.median(loop_times))
    return {
        "evaluations_per_search": evals,
        "vectorised_s": vec_time,
        "loop_s": loop_time,
        "vectorised_evals_per_s": evals / vec_time,
        "loop_evals_per_s": evals / loop_time,
        "speedup": loop_time / vec_time,
        "same_result_max_diff_m": float(np.abs(loop_pos - vec.best).max()),
        "same_fitness_max_diff": float(np.abs(loop_fit - vec.best_fitness).max()),
    }


# --------------------------------------------------------------------------- physics


@dataclass(frozen=True)
class StepRate:
    """mj_step calls per wall-clock second and per CPU second of this process."""

    wall: float
    cpu: float


def step_rate(scene: Any, steps: int, ray_every: int = 1) -> StepRate:
    """Raw mj_step rate over ``steps`` steps from the start pose, every robot driving straight at cruise speed.

    ``ray_every`` > 1 computes the sensors only on every ``ray_every``-th step (the others run
    with mjDSBL_SENSOR set, which keeps the last readings): rays at a control rate, as the
    trial loop does. ``ray_every`` = 0 never computes them (physics only).
    """
    m, d, ix = scene.model, scene.make_data(), scene.index
    n = ix.n_robots
    ix.set_wheel_speeds(d, ix.geometry.wheel_speeds(np.full(n, scene.scenario.robot.cruise_speed), np.zeros(n)))
    flags = int(m.opt.disableflags)
    if ray_every == 0:
        m.opt.disableflags = flags | SENSOR_OFF
    try:
        for _ in range(200):  # leave the start transient out of the timing
            mujoco.mj_step(m, d)
        t0, c0 = time.perf_counter(), time.process_time()
        if ray_every <= 1:
            for _ in range(steps):
                mujoco.mj_step(m, d)
        else:
            for i in range(steps):
                m.opt.disableflags = flags if i % ray_every == 0 else flags | SENSOR_OFF
                mujoco.mj_step(m, d)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        m.opt.disableflags = flags
    return StepRate(steps / wall, steps / max(cpu, 1e-9))


def bench_physics(
    scenario: str = SCENARIO,
    steps: int = 2000,
    repeats: int = 15,
    timestep: float | None = None,
    ray_every: int = 10,
    tick: Tick | None = None,
) -> dict[str, Any]:
    """Median raw mj_step rates with rangefinders, without them, and with rays every ``ray_every`` steps.

    The variants are timed interleaved so background load affects them alike; rates per CPU
    second are steadier than wall time on a busy machine and are what the ratios use.
    """
    from sim.scene import DEFAULT_TIMESTEP, build_scene

    timestep = DEFAULT_TIMESTEP if timestep is None else timestep
    s = load_scenario(scenario)
    rays = build_scene(s, with_rays=True, timestep=timestep)
    scenes = {
        "with_rays": rays,
        "without_rays": build_scene(s, with_rays=False, timestep=timestep),
        f"rays_every_{ray_every}": rays,
    }
    every = {k: (ray_every if k.startswith("rays_every") else 1) for k in scenes}
    rates: dict[str, list[StepRate]] = {k: [] for k in scenes}
    for _ in range(repeats):
        for k, scene in scenes.items():
            rates[k].append(step_rate(scene, steps, every[k]))
        _tick(tick)
    out: dict[str, Any] = {
        "scenario": s.name, "timestep_s": timestep, "robots": len(s.robots), "mujoco": mujoco.__version__,
        "steps": steps, "repeats": repeats,
    }
    for k, scene in scenes.items():
        med = statistics.median(r.wall for r in rates[k])
        cpu = statistics.median(r.cpu for r in rates[k])
        out[k] = {
            "rangefinders": int(scene.model.nsensor),
            "steps_per_s": med,
            "sim_s_per_wall_s": med * timestep,
            "steps_per_cpu_s": cpu,
            "us_per_step_cpu": 1e6 / cpu,
        }
    out["rays_cost_fraction"] = 1 - out["with_rays"]["steps_per_cpu_s"] / out["without_rays"]["steps_per_cpu_s"]
    return out


def _cpu_count() -> int:
    """CPUs this process may run on (the affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


# --------------------------------------------------------------------------- trial loop


@dataclass(frozen=True)
class TrialRepeat:
    """One trial and the raw mj_step rates of the same model measured around it (rates per CPU second)."""

    status: str
    control_rate_hz: float
    substeps: int
    sim_steps: int
    sim_time_s: float
    loop_steps_per_cpu_s: float
    raw_sensors_per_cpu_s: float
    """Rangefinders on every step: the model as built."""
    raw_control_rate_per_cpu_s: float
    """Rangefinders on the last step of each control tick: the work the trial loop asks of MuJoCo."""
    raw_physics_per_cpu_s: float
    """Sensors off: the physics-only floor."""
    raw_control_rate_per_wall_s: float
    wall_s: float
    """Planning + scene building + stepping loop, wall-clock."""
    planning_s: float
    loop_wall_s: float


def trial_repeat(
    scenario: Any, plan_: Any, scene: Any, raw_steps: int, dynamics: str = "mujoco", **trial_args: Any
) -> TrialRepeat:
    """Run ``plan_`` once with sim.trial.run_trial, timing raw mj_step on ``scene`` (the same model) around it."""
    from sim.trial import run_trial

    raw_s = step_rate(scene, raw_steps, 1)
    t0 = time.perf_counter()
    result = run_trial(scenario, plan_.planner, plan_.seed, plan=plan_, dynamics=dynamics, **trial_args)
    wall = time.perf_counter() - t0 + plan_.planning_time_s
    hz = float(result.parameters["trial"]["control_rate_hz"])
    substeps = max(1, int(round(1.0 / (hz * scene.model.opt.timestep))))
    raw_c = step_rate(scene, raw_steps, substeps)
    raw_p = step_rate(scene, raw_steps, 0)
    return TrialRepeat(
        status=result.status, control_rate_hz=hz, substeps=substeps, sim_steps=result.sim_steps,
        sim_time_s=result.sim_time_s, loop_steps_per_cpu_s=result.sim_steps / max(result.loop_cpu_s, 1e-9),
        raw_sensors_per_cpu_s=raw_s.cpu, raw_control_rate_per_cpu_s=raw_c.cpu, raw_physics_per_cpu_s=raw_p.cpu,
        raw_control_rate_per_wall_s=raw_c.wall, wall_s=wall, planning_s=plan_.planning_time_s,
        loop_wall_s=result.loop_wall_s,
    )


def trial_medians(rows: list[TrialRepeat]) -> dict[str, Any]:
    """Field-wise medians of the repeats (status and step counts from the last one)."""
    last = rows[-1]
    out: dict[str, Any] = {"status": last.status, "control_rate_hz": last.control_rate_hz,
                           "substeps": last.substeps, "sim_steps": last.sim_steps, "repeats": len(rows)}
    for name in TrialRepeat.__dataclass_fields__:
        if name not in out:
            out[name] = statistics.median(getattr(r, name) for r in rows)
    return out


def bench_trial(
    scenario: str = SCENARIO,
    planner: str = "epso-safe",
    seed: int = 0,
    repeats: int = 3,
    raw_steps: int = 20000,
    time_limit: float | None = None,
    tick: Tick | None = None,
) -> dict[str, Any]:
    """Medians of ``repeats`` trials of one plan against raw mj_step on the same compiled model."""
    from sim.scene import build_scene

    s = load_scenario(scenario)
    p = plan(s, planner, seed)
    scene = build_scene(s)
    rows = []
    for _ in range(repeats):
        rows.append(trial_repeat(s, p, scene, raw_steps, time_limit=time_limit))
        _tick(tick)
    out = trial_medians(rows)
    out.update(scenario=s.name, planner=planner, seed=seed, raw_steps=raw_steps, time_limit_s=time_limit)
    return out


# --------------------------------------------------------------------------- recording

VARIANTS = ("none", "null", "record")


class _HookTimer:
    """Forwards every observer hook to a recorder and adds up the wall seconds spent inside them."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.seconds = 0.0

    def _call(self, name: str, *args: Any) -> None:
        t0 = time.perf_counter()
        getattr(self.inner, name)(*args)
        self.seconds += time.perf_counter() - t0

    def on_start(self, *args: Any) -> None:
        self._call("on_start", *args)

    def on_step(self, *args: Any) -> None:
        self._call("on_step", *args)

    def on_rays(self, *args: Any) -> None:
        self._call("on_rays", *args)

    def on_event(self, *args: Any) -> None:
        self._call("on_event", *args)

    def on_finish(self, *args: Any) -> None:
        self._call("on_finish", *args)


def _timed_trial(scenario: Any, plan_: Any, dynamics: str, observer: Any, time_limit: float | None) -> dict:
    """Wall, process CPU (all threads) and main-thread CPU seconds of one trial."""
    from sim.trial import run_trial

    c0, m0, t0 = os.times(), time.thread_time(), time.perf_counter()
    result = run_trial(
        scenario, plan_.planner, plan_.seed, plan=plan_, dynamics=dynamics, observer=observer, time_limit=time_limit
    )
    wall, m1, c1 = time.perf_counter() - t0, time.thread_time(), os.times()
    cpu = (c1.user - c0.user) + (c1.system - c0.system)
    return {"wall": wall, "cpu": cpu, "main_cpu": m1 - m0, "result": result}


def bench_recording(
    scenario_name: str = SCENARIO,
    planner: str = "epso",
    seed: int = 1,
    repeats: int = 7,
    dynamics: str = "mujoco",
    keep_every: int = 1,
    flush_every: int | None = None,
    time_limit: float | None = None,
    tick: Tick | None = None,
) -> dict:
    """Median figures of the three variants, overhead ratios, the recorder's own cost and file size.

    Variants (one pre-computed plan, planning left out, which makes the relative overhead
    stricter), in rotating order each repeat: ``none`` (no observer), ``null`` (NullObserver:
    the loop's own observer work), ``record`` (TrialRecorder, what ``--record`` does).
    """
    import tempfile
    from pathlib import Path

    from sim.observer import NullObserver
    from sim.recording import DEFAULT_FLUSH_EVERY, TrialRecorder

    flush_every = DEFAULT_FLUSH_EVERY if flush_every is None else flush_every
    scenario = load_scenario(scenario_name)
    plan_ = plan(scenario, planner, seed)
    runs: dict[str, list[dict]] = {v: [] for v in VARIANTS}
    own: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trial.rrd"
        _timed_trial(scenario, plan_, dynamics, None, time_limit)  # warm-up: imports, caches
        for k in range(repeats):
            for variant in VARIANTS[k % 3 :] + VARIANTS[: k % 3]:
                timer = None
                observer: Any = None
                if variant == "null":
                    observer = NullObserver()
                elif variant == "record":
                    recorder = TrialRecorder(path, keep_every=keep_every, flush_every=flush_every)
                    observer = timer = _HookTimer(recorder)
                run = _timed_trial(scenario, plan_, dynamics, observer, time_limit)
                runs[variant].append(run)
                if timer is not None:
                    own.append((timer.seconds + max(run["cpu"] - run["main_cpu"], 0.0)) / run["wall"])
            _tick(tick)
        size = path.stat().st_size
        steps = recorder.steps_recorded
    result = runs["none"][-1]["result"]
    med = {v: {m: statistics.median(r[m] for r in runs[v]) for m in ("wall", "cpu", "main_cpu")} for v in VARIANTS}
    best = {v: min(r["wall"] for r in runs[v]) for v in VARIANTS}
    paired = [r["wall"] / n["wall"] - 1.0 for r, n in zip(runs["record"], runs["none"], strict=True)]
    return {
        "scenario": scenario_name,
        "planner": planner,
        "seed": seed,
        "dynamics": dynamics,
        "status": result.status,
        "sim_time_s": result.sim_time_s,
        "sim_steps": result.sim_steps,
        "robots": len(scenario.robots),
        "recorded_steps": steps,
        "keep_every": keep_every,
        "flush_every": flush_every,
        "repeats": repeats,
        "wall_s": {v: round(med[v]["wall"], 4) for v in VARIANTS},
        "wall_s_min": {v: round(best[v], 4) for v in VARIANTS},
        "wall_s_all": {v: [round(r["wall"], 4) for r in runs[v]] for v in VARIANTS},
        "cpu_s": {v: round(med[v]["cpu"], 4) for v in VARIANTS},
        "overhead_record_vs_none": round(med["record"]["wall"] / med["none"]["wall"] - 1.0, 4),
        "overhead_record_vs_null": round(med["record"]["wall"] / med["null"]["wall"] - 1.0, 4),
        "overhead_null_vs_none": round(med["null"]["wall"] / med["none"]["wall"] - 1.0, 4),
        "overhead_min_record_vs_none": round(best["record"] / best["none"] - 1.0, 4),
        "paired_overhead_record_vs_none": round(statistics.median(paired), 4),
        "recorder_own_share_of_wall": round(statistics.median(own), 4),
        "file_bytes": size,
        "bytes_per_recorded_step": round(size / max(steps, 1), 1),
    }


# --------------------------------------------------------------------------- the whole bench

SCHEMA = 1


@dataclass(frozen=True)
class BenchSettings:
    """How long each part runs: repeats, step counts and trial time limits (None: the trial's own)."""

    scenario: str = SCENARIO
    plan_repeats: int = 5
    loop_repeats: int = 3
    step_steps: int = 2000
    step_repeats: int = 15
    ray_every: int = 20
    """Third physics variant: rays every 20 steps, the trial loop's 25 Hz at 2 ms steps."""
    trial_planner: str = "epso-safe"
    trial_seed: int = 0
    trial_repeats: int = 3
    raw_steps: int = 20000
    trial_time_limit: float | None = None
    record_planner: str = "epso"
    record_seed: int = 1
    record_repeats: int = 4
    record_time_limit: float | None = None

    def ticks(self) -> int:
        """Progress ticks run_bench makes with these settings."""
        plans = len(PSO_PLANNERS) * self.plan_repeats + 1 + max(1, self.loop_repeats)
        return plans + self.step_repeats + self.trial_repeats + self.record_repeats


QUICK = BenchSettings(
    plan_repeats=3, loop_repeats=1, step_steps=1000, step_repeats=7, trial_repeats=1, raw_steps=8000,
    trial_time_limit=30.0, record_repeats=3, record_time_limit=15.0,
)
"""About 15 s: fewer repeats and trials cut short by a time limit (the tests run this)."""


@dataclass(frozen=True)
class Figure:
    """One printed figure: a measured value, the in-process baseline it is judged against, and value / baseline."""

    name: str
    value: float
    unit: str
    baseline: float
    baseline_name: str
    ratio: float
    goal: str = ""
    """'>= X' or '<= X' on the ratio; empty when the figure has no goal."""
    met: bool | None = None


def figure(
    name: str, value: float, unit: str, baseline: float, baseline_name: str,
    at_least: float | None = None, at_most: float | None = None,
) -> Figure:
    """A Figure with its ratio and, when a goal bound is given, whether the ratio meets it."""
    ratio = float(value) / float(baseline)
    goal, met = "", None
    if at_least is not None:
        goal, met = f">= {at_least:g}", ratio >= at_least
    elif at_most is not None:
        goal, met = f"<= {at_most:g}", ratio <= at_most
    return Figure(name, float(value), unit, float(baseline), baseline_name, ratio, goal, met)


def planning_figures(plans: dict[str, dict[str, float]], swarm: dict[str, float]) -> list[Figure]:
    """Vectorised vs per-particle loop (goal >= 50x), plan time per planner vs mpso, evals/s vs the loop."""
    loop = swarm["loop_evals_per_s"]
    out = [figure("swarm search", swarm["vectorised_evals_per_s"], "evals/s", loop, "per-particle loop",
                  at_least=50.0)]
    for name in PSO_PLANNERS:
        out.append(figure(f"plan time {name}", plans[name]["mean_s"], "s", plans["mpso"]["mean_s"], "mpso"))
    for name in PSO_PLANNERS:
        out.append(figure(f"fitness evals {name}", plans[name]["evals_per_s"], "evals/s", loop, "per-particle oracle"))
    return out


def planning_share_figures(plans: dict[str, dict[str, float]], trial: dict[str, Any]) -> list[Figure]:
    """Each swarm planner's plan time against a whole thesis-env1 trial (its plan + the trial's drive), goal <= 5 %."""
    drive = trial["wall_s"]
    return [figure(f"planning share {name}", plans[name]["mean_s"], "s", plans[name]["mean_s"] + drive,
                   f"plan + {trial['planner']} trial wall", at_most=PLANNING_SHARE_GOAL) for name in PSO_PLANNERS]


def physics_figures(phys: dict[str, Any]) -> list[Figure]:
    """mj_step rates (per CPU second) with rangefinders, against the same scene without them."""
    base = phys["without_rays"]["steps_per_cpu_s"]
    every = next(k for k in phys if k.startswith("rays_every_"))
    n = every.removeprefix("rays_every_")
    return [
        figure("mj_step, rays every step", phys["with_rays"]["steps_per_cpu_s"], "steps/s", base, "no rangefinders"),
        figure(f"mj_step, rays every {n} steps", phys[every]["steps_per_cpu_s"], "steps/s", base, "no rangefinders"),
    ]


def trial_figures(t: dict[str, Any]) -> list[Figure]:
    """Loop rate vs raw mj_step of the same model (goal >= 0.8 against rays at the control rate), wall time."""
    loop, n = t["loop_steps_per_cpu_s"], t["substeps"]
    raw_wall = t["raw_control_rate_per_wall_s"]
    timestep = t["sim_time_s"] / t["sim_steps"]
    return [
        figure("trial loop", loop, "steps/s", t["raw_control_rate_per_cpu_s"], f"raw mj_step, rays every {n}",
               at_least=0.8),
        figure("trial loop", loop, "steps/s", t["raw_sensors_per_cpu_s"], "raw mj_step, rays every step"),
        figure("trial loop", loop, "steps/s", t["raw_physics_per_cpu_s"], "raw mj_step, no sensors"),
        figure("wall time per trial", t["wall_s"], "s", t["sim_steps"] / raw_wall, "raw mj_step, same steps"),
        figure("sim time per wall time", t["sim_time_s"] / t["wall_s"], "sim-s/s", raw_wall * timestep,
               "raw mj_step"),
    ]


PAYLOAD_FLOATS = 12
"""Per robot and recorded step: position (3), quaternion (4) and five metrics: the file-size baseline
(the bare per-step data as float32; rays, static geometry, the blueprint and the format come on top)."""


def recording_figures(r: dict[str, Any]) -> list[Figure]:
    """Recorded trial's wall time vs no recorder (goal <= 1.1), file size vs the raw float32 per-step payload."""
    payload = r["recorded_steps"] * r["robots"] * PAYLOAD_FLOATS * 4
    return [
        figure("trial wall, recording", r["wall_s"]["record"], "s", r["wall_s"]["none"], "no recorder",
               at_most=1.1),
        figure("trial wall, NullObserver", r["wall_s"]["null"], "s", r["wall_s"]["none"], "no observer"),
        figure("file size", r["file_bytes"], "B", max(payload, 1), "float32 pose+metrics"),
    ]


def machine_info() -> dict[str, Any]:
    """What the figures depend on besides the code: CPUs and library versions."""
    import platform

    import rerun

    return {
        "cpu_count": _cpu_count(), "cpu_count_os": os.cpu_count(), "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(), "python": platform.python_version(),
        "mujoco": mujoco.__version__, "numpy": np.__version__, "rerun": getattr(rerun, "__version__", "?"),
    }


def _section(figures: list[Figure], seconds: float, **details: Any) -> dict[str, Any]:
    from dataclasses import asdict

    return {"figures": [asdict(f) for f in figures], "seconds": seconds, **details}


def run_bench(settings: BenchSettings = BenchSettings(), bar: Any = None) -> dict[str, Any]:
    """All four parts; the JSON object of ``epso-sim bench --json``.

    ``bar`` (a tqdm bar or anything with ``update(n)`` and ``set_description(str)``) is told
    about every finished repeat; its total is ``settings.ticks()``.
    """
    c = settings
    tick = None if bar is None else (lambda: bar.update(1))

    def start(name: str) -> float:
        if bar is not None:
            bar.set_description(name)
        return time.perf_counter()

    t = start("planning")
    plans = bench_plans(c.plan_repeats, c.scenario, tick)
    swarm = bench_swarm(c.plan_repeats, c.scenario, c.loop_repeats, tick)
    planning = _section(planning_figures(plans, swarm), time.perf_counter() - t, plans=plans, swarm=swarm)
    t = start("physics")
    phys = bench_physics(c.scenario, c.step_steps, c.step_repeats, ray_every=c.ray_every, tick=tick)
    physics = _section(physics_figures(phys), time.perf_counter() - t, **phys)
    t = start("trial")
    tr = bench_trial(c.scenario, c.trial_planner, c.trial_seed, c.trial_repeats, c.raw_steps, c.trial_time_limit,
                     tick)
    trial = _section(trial_figures(tr), time.perf_counter() - t, **tr)
    planning["figures"] += _section(planning_share_figures(plans, tr), 0.0)["figures"]
    t = start("recording")
    rec = bench_recording(c.scenario, c.record_planner, c.record_seed, c.record_repeats,
                          time_limit=c.record_time_limit, tick=tick)
    recording = _section(recording_figures(rec), time.perf_counter() - t, **rec)
    return {"schema": SCHEMA, "machine": machine_info(), "settings": _settings_dict(c), "planning": planning,
            "physics": physics, "trial": trial, "recording": recording}


def _settings_dict(settings: BenchSettings) -> dict[str, Any]:
    from dataclasses import asdict

    return asdict(settings)


SECTIONS = ("planning", "physics", "trial", "recording")


def format_report(report: dict[str, Any]) -> str:
    """The readable table of ``epso-sim bench``: every figure, its baseline, the ratio and its goal."""
    m = report["machine"]
    lines = [
        f"epso-sim bench on {m['cpu_count']} CPUs, python {m['python']}, mujoco {m['mujoco']}, numpy {m['numpy']}; "
        f"scenario {report['settings']['scenario']}; ratios = value / baseline, both measured in this process",
        "",
        f"{'figure':<30} {'value':>12} {'unit':<8} {'baseline':>12}  {'(baseline)':<30} {'ratio':>8} "
        f"{'goal':>7}  met",
    ]
    for name in SECTIONS:
        sec = report[name]
        lines.append(f"{name} ({sec['seconds']:.1f} s)")
        for f in sec["figures"]:
            met = "" if f["met"] is None else ("met" if f["met"] else "NOT MET")
            lines.append(
                f"  {f['name']:<28} {_num(f['value']):>12} {f['unit']:<8} {_num(f['baseline']):>12}  "
                f"{f['baseline_name']:<30} {_ratio(f['ratio']):>8} {f['goal']:>7}  {met}"
            )
        lines.extend(_notes(name, sec))
    return "\n".join(lines)


def _num(x: float) -> str:
    """A figure at a readable precision: thousands separators for big numbers, 3 significant digits else."""
    return f"{x:,.0f}" if abs(x) >= 1000 else f"{x:.3g}"


def _ratio(x: float) -> str:
    """Ratios to three decimals below 10 (so 1.104 does not print as a goal-meeting 1.1), fewer above."""
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}" if x >= 10 else f"{x:.3f}"


def _notes(name: str, sec: dict[str, Any]) -> list[str]:
    """One or two lines under a section with what its figures rest on."""
    if name == "planning":
        s = sec["swarm"]
        return [f"  same best waypoints as the loop: max diff {s['same_result_max_diff_m']:.1e} m, "
                f"fitness {s['same_fitness_max_diff']:.1e}; occupancy grid build "
                f"{sec['plans']['_grid_build']['seconds']:.2f} s (once per process)"]
    if name == "physics":
        return [f"  {sec['robots']} robots, {sec['with_rays']['rangefinders']} rangefinders, timestep "
                f"{sec['timestep_s']:g} s; median of {sec['repeats']} x {sec['steps']} steps, rates per CPU second"]
    if name == "trial":
        return [f"  {sec['planner']} seed {sec['seed']}: {sec['status']}, {sec['sim_time_s']:.1f} sim-s, "
                f"{sec['sim_steps']} steps at {sec['control_rate_hz']:g} Hz control; median of {sec['repeats']}; "
                f"rates per CPU second"]
    return [f"  {sec['planner']} seed {sec['seed']}: {sec['status']}, {sec['sim_time_s']:.1f} sim-s, "
            f"{sec['recorded_steps']} recorded steps; median of {sec['repeats']}; recorder's own cost "
            f"{100 * sec['recorder_own_share_of_wall']:.1f} % of wall; paired overhead "
            f"{100 * sec['paired_overhead_record_vs_none']:+.1f} %"]
