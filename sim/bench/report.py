"""The whole bench: settings, ``run_bench`` (the JSON of ``epso-sim bench --json``) and the table."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from sim.bench.common import CONTROL_SUBSTEPS, PSO_PLANNERS, SCENARIO, cpu_count
from sim.bench.envs import bench_envs, env_figures
from sim.bench.estimators import bench_estimators, estimator_figures
from sim.bench.figures import (
    Figure,
    physics_figures,
    planning_figures,
    planning_share_figures,
    recording_figures,
    speed_figures,
    trial_figures,
)
from sim.bench.mapf import bench_mapf, mapf_figures
from sim.bench.physics import bench_physics
from sim.bench.planning import bench_plans, bench_swarm
from sim.bench.recording import bench_recording
from sim.bench.speed import bench_speed
from sim.bench.startup import bench_startup, startup_figures
from sim.bench.trial import bench_trial

SCHEMA = 1


@dataclass(frozen=True)
class BenchSettings:
    """How long each part runs: repeats, step counts and trial time limits (None: the trial's own)."""

    scenario: str = SCENARIO
    plan_repeats: int = 5
    loop_repeats: int = 3
    step_steps: int = 2000
    step_repeats: int = 15
    ray_every: int = CONTROL_SUBSTEPS
    """Third physics variant: rays once per control tick, as the trial loop asks at the default step."""
    trial_planner: str = "epso-safe"
    trial_seed: int = 0
    trial_repeats: int = 3
    raw_steps: int = 20000
    trial_time_limit: float | None = None
    record_planner: str = "epso"
    record_seed: int = 1
    record_repeats: int = 4
    record_time_limit: float | None = None
    speed_time_limit: float = 20.0
    """Sim seconds of each straight-path trial of the speed part (1, 3, 16 robots and the twin)."""
    speed_raw_steps: int = 4000
    worker_trials: int = 24
    """Thesis-sweep trials timed on 1 and 2 workers (0: skip the worker speedup). Trials sharing a plan
    run as one group on one worker (3 per group here), so fewer than 6 cannot use a second worker."""
    startup_runs: int = 7
    env_time_limit: float = 20.0
    """Sim seconds of each env-vs-loop run of the envs part (1 and 8 robots, MuJoCo and the twin)."""
    env_repeats: int = 3
    estimator_time_limit: float = 10.0
    """Sim seconds of the nominal-realism trial whose ticks the estimators part replays."""
    estimator_repeats: int = 5
    mapf_agents: int = 500
    """Robots of the MAPF scale part (warehouse-10-20-10-2-1 random-1, mapf-lacam, ADG under MuJoCo)."""
    mapf_time_limit: float = 20.0
    """Sim seconds the MAPF scale run drives (its first seconds, every robot still moving)."""
    fresh_runs: int = 3
    """Fresh ``epso-sim trial thesis-env1`` processes timed by the startup part (issue 27 item 1)."""
    fresh_warm: bool = True
    """Run a 1-s fresh trial before timing (off in QUICK: the tests' bench stays short)."""

    def ticks(self, parts: tuple[str, ...] | None = None) -> int:
        """Progress ticks run_bench makes with these settings (of ``parts``; None: all)."""
        each = {"planning": len(PSO_PLANNERS) * self.plan_repeats + 1 + max(1, self.loop_repeats),
                "physics": self.step_repeats, "trial": self.trial_repeats, "recording": self.record_repeats,
                "speed": 5, "startup": 2, "envs": 4, "estimators": 1, "mapf": 3}
        return sum(n for name, n in each.items() if parts is None or name in parts)


QUICK = BenchSettings(
    plan_repeats=3, loop_repeats=1, step_steps=1000, step_repeats=7, trial_repeats=1, raw_steps=8000,
    trial_time_limit=30.0, record_repeats=3, record_time_limit=15.0,
    speed_time_limit=5.0, speed_raw_steps=2000, worker_trials=6, startup_runs=3, env_time_limit=4.0, env_repeats=1,
    estimator_time_limit=4.0, estimator_repeats=2, fresh_runs=1, fresh_warm=False, mapf_agents=20, mapf_time_limit=2.0,
)
"""About 15 s: fewer repeats and trials cut short by a time limit (the tests run this)."""


def machine_info() -> dict[str, Any]:
    """What the figures depend on besides the code: CPUs and library versions."""
    import platform

    import rerun

    return {
        "cpu_count": cpu_count(), "cpu_count_os": os.cpu_count(), "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(), "python": platform.python_version(),
        "mujoco": mujoco.__version__, "numpy": np.__version__, "rerun": getattr(rerun, "__version__", "?"),
    }


def _section(figures: list[Figure], seconds: float, **details: Any) -> dict[str, Any]:
    from dataclasses import asdict

    return {"figures": [asdict(f) for f in figures], "seconds": seconds, **details}


SECTIONS = ("planning", "physics", "trial", "recording", "speed", "startup", "envs", "estimators", "mapf")
"""The bench's parts, in run order (``epso-sim bench --part NAME`` runs some of them)."""


def run_bench(settings: BenchSettings = BenchSettings(), bar: Any = None,
              parts: tuple[str, ...] = SECTIONS) -> dict[str, Any]:
    """The ``parts`` (all by default); the JSON object of ``epso-sim bench --json``.

    ``bar`` (a tqdm bar or anything with ``update(n)`` and ``set_description(str)``) is told
    about every finished repeat; its total is ``settings.ticks()``.
    """
    c = settings
    tick = None if bar is None else (lambda: bar.update(1))
    out: dict[str, Any] = {"schema": SCHEMA, "machine": machine_info(), "settings": _settings_dict(c)}
    for name in SECTIONS:
        if name in parts:
            if bar is not None:
                bar.set_description(name)
            t = time.perf_counter()
            figures, details = _PARTS[name](c, tick)
            out[name] = _section(figures, time.perf_counter() - t, **details)
    if "planning" in out and "trial" in out:  # planning's share of a trial needs both
        share = planning_share_figures(out["planning"]["plans"], _trial_numbers(out["trial"]))
        out["planning"]["figures"] += _section(share, 0.0)["figures"]
    return out


def _trial_numbers(section: dict[str, Any]) -> dict[str, Any]:
    """The trial part's numbers (its section without the figures and seconds)."""
    return {k: v for k, v in section.items() if k not in ("figures", "seconds")}


def _planning(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """plan() per PSO planner and the vectorised swarm against its per-particle loop."""
    plans = bench_plans(c.plan_repeats, c.scenario, tick)
    swarm = bench_swarm(c.plan_repeats, c.scenario, c.loop_repeats, tick)
    return planning_figures(plans, swarm), {"plans": plans, "swarm": swarm}


def _physics(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """Raw mj_step with and without rangefinders (and rays once per control tick)."""
    phys = bench_physics(c.scenario, c.step_steps, c.step_repeats, ray_every=c.ray_every, tick=tick)
    return physics_figures(phys), phys


def _trial(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """The trial loop against raw mj_step of the same model."""
    tr = bench_trial(c.scenario, c.trial_planner, c.trial_seed, c.trial_repeats, c.raw_steps, c.trial_time_limit,
                     tick)
    return trial_figures(tr), tr


def _recording(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """A trial with and without a rerun recording: overhead and file size."""
    rec = bench_recording(c.scenario, c.record_planner, c.record_seed, c.record_repeats,
                          time_limit=c.record_time_limit, tick=tick)
    return recording_figures(rec), rec


def _speed(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """Loop vs replayed mj_step at 1, 3 and 16 robots, worker speedup, start-up CPU."""
    sp = bench_speed(c.speed_time_limit, c.speed_raw_steps, c.worker_trials, c.startup_runs, tick)
    return speed_figures(sp), sp


def _startup(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """A fresh `epso-sim trial thesis-env1` in CPU seconds against `import mujoco` (sim.bench.startup)."""
    st = bench_startup(c.fresh_runs, tick, c.fresh_warm)
    return startup_figures(st), st


def _envs(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """The PettingZoo/Gymnasium env against the trial loop (skipped without the rl extra)."""
    ev = bench_envs(c.env_time_limit, c.env_repeats, tick)
    return env_figures(ev), ev or {"skipped": "no gymnasium/pettingzoo"}


def _estimators(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """The localisation estimators replayed on the ticks of a nominal-realism trial."""
    es = bench_estimators(c.estimator_time_limit, c.estimator_repeats, tick)
    return estimator_figures(es), es


def _mapf(c: BenchSettings, tick: Any) -> tuple[list[Figure], dict[str, Any]]:
    """A MovingAI warehouse at scale: LaCAM's plan run by ADG under MuJoCo (skipped without the maps)."""
    mp = bench_mapf(c.mapf_agents, c.mapf_time_limit, tick)
    return mapf_figures(mp), mp or {"skipped": "no tests/data/movingai"}


_PARTS = {"planning": _planning, "physics": _physics, "trial": _trial, "recording": _recording, "speed": _speed,
          "startup": _startup, "envs": _envs, "estimators": _estimators, "mapf": _mapf}
"""Each part: its numbers and Figures from the settings (the measuring lives in its own module)."""


def _settings_dict(settings: BenchSettings) -> dict[str, Any]:
    from dataclasses import asdict

    return asdict(settings)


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
    for name in (n for n in SECTIONS if n in report):
        sec = report[name]
        lines.append(f"{name} ({sec['seconds']:.1f} s)")
        for f in sec["figures"]:
            met = "" if f["met"] is None else ("met" if f["met"] else "NOT MET")
            lines.append(
                f"  {f['name']:<28} {_num(f['value']):>12} {f['unit']:<8} {_num(f['baseline']):>12}  "
                f"{f['baseline_name']:<30} {_ratio(f['ratio']):>8} {f['goal']:>7}  {met}"
                + (f"  [{f['note']}]" if f.get("note") else "")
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
    if name == "mapf":
        if "skipped" in sec:
            return ["  skipped: needs the repository's tests/data/movingai"]
        return [f"  {sec['map']} random-1, {sec['agents']} robots, mapf-lacam ({sec['plan_makespan_steps']} steps), "
                f"ADG under MuJoCo for {sec['sim_s']:.1f} sim-s ({sec['arrived']} home); RSS is the process' peak"]
    if name == "envs":
        if "skipped" in sec:
            return ["  skipped: install the rl extra (pip install -e '.[rl]')"]
        v = sec["vector"]
        lo, hi = v["load_average_range"]
        return [f"  {sec['floor']} on straight paths, {sec['time_limit_s']:g} sim-s; the loop's wheel commands fed to "
                f"the PettingZoo env as actions; median of {sec['repeats']}; rates per CPU second",
                f"  vector: {v['steps']} steps of random actions, 1 learner, MuJoCo; rates per wall second on "
                f"{v['cpus']} CPUs at load average {lo:.1f}-{hi:.1f}; CPU/step = this process + its workers; "
                f"medians of {v['rounds']} interleaved rounds, ratio ranges: " + ", ".join(
                    f"{k} {r['ratio_to_1_env']['min']:.2f}-{r['ratio_to_1_env']['max']:.2f}"
                    for k, r in list(v["runs"].items())[1:])]
    if name == "startup":
        return [f"  median of {sec['runs']} fresh `epso-sim trial thesis-env1 --planner epso --seed 0` processes "
                f"(kernels cached), child CPU (user + system)"]
    if name == "estimators":
        return [f"  {sec['robots']} robots, {sec['ticks']} ticks of a nominal-realism straight-path trial "
                f"({sec['scan_rays']}-ray scanner); estimates equal the numpy filter's: max diff "
                f"{sec['same_estimate_max_diff_m']:.1e} m; median of {sec['repeats']}; CPU seconds"]
    if name == "speed":
        w = sec["workers"]
        diff = max(r["replay_final_diff_m"] for r in sec["loop"].values())
        return [f"  crossing-16's first 1/3/16 robots on straight paths, {sec['time_limit_s']:g} sim-s each;"
                f" raw = the trial's wheel commands replayed through mj_step",
                f"  (final poses equal the trial's: max diff {diff:.1e} m)",
                f"  workers: {'skipped' if w is None else str(w['trials']) + ' thesis-sweep trials'}; start-up: "
                f"median child CPU of {sec['startup']['runs']} fresh processes"]
    return [f"  {sec['planner']} seed {sec['seed']}: {sec['status']}, {sec['sim_time_s']:.1f} sim-s, "
            f"{sec['recorded_steps']} recorded steps; median of {sec['repeats']}; recorder's own cost "
            f"{100 * sec['recorder_own_share_of_wall']:.1f} % of wall; paired overhead "
            f"{100 * sec['paired_overhead_record_vs_none']:+.1f} %"]
