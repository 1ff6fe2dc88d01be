"""Issue 25's scale figures: warehouse-10-20-10-2-1 (random-1 tasks) planned by mapf-lacam and executed
under MuJoCo with the ADG, at 500 robots by default.

Measured in this process: sim-s per loop CPU-s of a time-limited run (goal >= 0.5: the first seconds,
every robot still moving, are the dearest), the share of the loop's CPU the backend's advance took
(MuJoCo's substeps, their contact flags, the contact gate; the rest is our stages), the process' peak
RSS against the 2 GB budget, the plan's CPU against the loop's, and one mj_step of the same scene with
every robot asleep (what finished robots cost, sim.execution.FinishedSleep) against every robot awake.
The trial's stages run without its result stage (metrics of 500 robots are minutes, not what this
measures). The map and tasks are the repository's test data (MovingAI, ODC-By); without them the part
is skipped.
"""

from __future__ import annotations

import resource
import time
from pathlib import Path
from typing import Any

import mujoco

from sim.bench.common import Tick, tick_once
from sim.bench.figures import Figure, figure

DATA = Path(__file__).resolve().parents[2] / "tests" / "data" / "movingai"
MAP = "warehouse-10-20-10-2-1"
RTF_GOAL = 0.5
RSS_BUDGET_GB = 2.0


def bench_mapf(agents: int, time_limit: float, tick: Tick | None = None) -> dict[str, Any] | None:
    """Plan ``agents`` robots with mapf-lacam, run ``time_limit`` sim-s under MuJoCo with the ADG; None
    without the test data."""
    from epso.mapf.movingai import movingai_scenario
    from epso.planners import plan as make_plan
    from sim.trial.loop import run_loop
    from sim.trial.run import trial_stages
    from sim.trial.settings import run_settings

    mp, sc = DATA / f"{MAP}.map", DATA / f"{MAP}-random-1.scen"
    if not (mp.is_file() and sc.is_file()):
        return None
    scenario = movingai_scenario(mp, sc, agents, 1.0)
    c0 = time.process_time()
    plan = make_plan(scenario, "mapf-lacam", 0)
    plan_cpu = time.process_time() - c0
    tick_once(tick)
    settings = run_settings(avoidance="none", execution="adg", time_limit_s=time_limit)
    tracks, setup = trial_stages(scenario, "mapf-lacam", 0, settings=settings, plan=plan)
    advance_cpu = _time_advance(setup.backend)
    end = run_loop(setup.backend, setup.track, setup.avoid, setup.monitor, None, None, None, time_limit,
                   setup.real, setup.rest)
    tick_once(tick)
    awake, asleep = _step_ms(setup.backend.model, setup.backend.data, setup.rest)
    tick_once(tick)
    return {"map": MAP, "agents": agents, "time_limit_s": time_limit, "plan_cpu_s": plan_cpu,
            "plan_makespan_steps": max(len(r.timing) for r in plan.robots) - 1,  # a planner's Plan has no such key
            "sim_s": float(setup.backend.sim_time), "loop_cpu_s": end.cpu_s, "loop_wall_s": end.wall_s,
            "arrived": int(end.arrived.sum()), "peak_rss_gb": _peak_rss_gb(), "advance_cpu_s": advance_cpu[0],
            "step_awake_ms": awake, "step_asleep_ms": asleep}


def _time_advance(backend: Any) -> list[float]:
    """Sum the CPU of the backend's ``advance`` (the substeps' mj_step, their contact flags, the contact
    gate) into the returned one-element list as the loop runs: the rest of the loop's CPU is our stages."""
    total, advance = [0.0], backend.advance

    def timed(*args: Any) -> Any:
        c0 = time.process_time()
        try:
            return advance(*args)
        finally:
            total[0] += time.process_time() - c0

    backend.advance = timed
    return total


def _step_ms(model: Any, data: Any, rest: Any, steps: int = 50) -> tuple[float, float]:
    """CPU ms of one mj_step with every robot awake, then with every robot let sleep (until MuJoCo has
    put them to sleep); the model's sleep policy is left as it was."""
    import numpy as np

    def timed() -> float:
        c0 = time.process_time()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        return (time.process_time() - c0) / steps * 1e3

    data.ctrl[:] = 0.0
    data.qvel[:] = 0.0  # robots at rest, as finished robots are
    policy = model.tree_sleep_policy.copy()
    awake = timed()
    if rest is not None:
        rest(np.ones(len(rest.tree), bool))
        for _ in range(1000):
            if data.ntree_awake == 0:
                break
            mujoco.mj_step(model, data)
    asleep = timed()
    model.tree_sleep_policy[:] = policy
    return awake, asleep


def _peak_rss_gb() -> float:
    """This process' peak resident set so far (Linux reports kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024 ** 2


def mapf_figures(m: dict[str, Any] | None) -> list[Figure]:
    """Real-time factor (goal >= 0.5), the physics' share of the loop, peak RSS vs 2 GB (goal <= 1), plan vs loop
    CPU, asleep vs awake step."""
    if m is None:
        return []
    return [
        figure("ADG run", m["sim_s"], "sim-s", m["loop_cpu_s"], "loop CPU-s", at_least=RTF_GOAL),
        figure("advance (mj_step)", m["advance_cpu_s"], "CPU-s", m["loop_cpu_s"], "loop CPU-s"),
        figure("peak RSS (process)", m["peak_rss_gb"], "GB", RSS_BUDGET_GB, "2 GB budget", at_most=1.0),
        figure("mapf-lacam plan", m["plan_cpu_s"], "CPU-s", m["loop_cpu_s"], "loop CPU-s"),
        figure("step, all robots asleep", m["step_asleep_ms"], "ms", m["step_awake_ms"], "all awake"),
    ]


__all__ = ["bench_mapf", "mapf_figures"]
