"""Issue 12's speed figures: loop vs raw mj_step at 1, 3 and 16 robots, physics per robot and tick,
sim-s per CPU-s for MuJoCo and the twin, the 2-worker speedup and the start-up time of validate.

The robot counts share one map (crossing-16, straight paths through the centre, its first
1, 3 or 16 robots), so only the robot count changes between them. "Raw" is the same work:
the trial's own wheel commands replayed open-loop through mj_step (sim.bench.physics.replay),
which ends on the trial's final poses; the loop's extra CPU is all its Python.
"""

from __future__ import annotations

import dataclasses
import resource
import statistics
import subprocess
import sys
import time
from typing import Any

import numpy as np

from epso.scenario.model import load_scenario
from sim.bench.common import Tick, tick_once
from sim.bench.physics import replay, step_rate

ROBOT_COUNTS = (1, 3, 16)
LOOP_GOALS = {3: 0.90, 16: 0.97}
"""Loop rate / raw mj_step of the same work (rays once per tick): issue 27 item 2 (issue 12's were 0.85, 0.95)."""
TWIN_GOAL = 3.0
"""Twin sim-s per CPU-s over MuJoCo's at 3 robots (issue 27 item 2)."""
PREVIOUS_TIMESTEP = 0.002
"""The default step when issue 12 set the loop goals (now 4 ms): the loop ratios are also shown at it."""
WORKER_GOAL = 1.7
STARTUP_GOAL_S = 0.3
STARTUP_CMD = ("-m", "sim.cli", "validate", "thesis-env1")


def straight_trial(s: Any, dynamics: str, time_limit: float, timestep: float | None,
                   record: bool = True) -> tuple[Any, list[np.ndarray]]:
    """One trial of ``s`` on straight start-goal paths, and the wheel commands of every tick if ``record``
    (through a control hook, which makes the fused tick one compiled call per tick: timed runs go without)."""
    from sim.trial import run_settings, run_trial

    paths = [np.array([r.start, r.goal], float) for r in s.robots]
    wheels: list[np.ndarray] = []
    settings = run_settings(dynamics=dynamics, time_limit_s=time_limit, timestep_s=timestep)
    hook = (lambda _t, w: wheels.append(w.copy())) if record else None
    r = run_trial(s, "straight", 0, settings=settings, plan=paths, control_hook=hook)
    return r, wheels


def plain_vs_fused(robots: int, dynamics: str, time_limit: float, repeats: int = 3) -> dict[str, Any]:
    """Loop CPU of the plain loop and of the fused tick (sim.trial.fused) on the same straight trial of the
    first ``robots`` of crossing-16, ``repeats`` pairs in turn (medians); the ticks are identical."""
    from sim.trial import run_settings
    from sim.trial.loop import run_loop
    from sim.trial.run import trial_stages

    full = load_scenario("crossing-16")
    s = dataclasses.replace(full, robots=full.robots[:robots])
    paths = [np.array([r.start, r.goal], float) for r in s.robots]
    cpu: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(max(1, repeats)):
        for fused in (False, True):
            _, st = trial_stages(s, "straight", 0, settings=run_settings(dynamics=dynamics, time_limit_s=time_limit),
                                 plan=paths)
            end = run_loop(st.backend, st.track, st.avoid, st.monitor, st.feed, None, None, time_limit, st.real,
                           fused=fused)
            cpu[fused].append(end.cpu_s)
    return {"robots": robots, "dynamics": dynamics, "plain_loop_cpu_s": statistics.median(cpu[False]),
            "fused_loop_cpu_s": statistics.median(cpu[True]), "rounds": {"plain": cpu[False], "fused": cpu[True]}}


def loop_vs_raw(  # noqa: PLR0913
    robots: int, time_limit: float, raw_steps: int, dynamics: str = "mujoco", timestep: float | None = None,
    repeats: int = 3,
) -> dict[str, Any]:
    """Straight-path trials of the first ``robots`` of crossing-16 (at ``timestep``, None: the default)
    and raw mj_step of its model doing the same work, ``repeats`` pairs in turn (medians of CPU)."""
    from sim.scene.build import build_scene

    full = load_scenario("crossing-16")
    s = dataclasses.replace(full, robots=full.robots[:robots])
    scene = build_scene(s) if timestep is None else build_scene(s, timestep=timestep)
    h = scene.model.opt.timestep
    substeps = max(1, round(1.0 / (25.0 * h)))
    loop_cpu, raw_cpu = [], []
    _, wheels = straight_trial(s, dynamics, time_limit, timestep)  # the commands, recorded once (deterministic)
    for _ in range(max(1, repeats)):
        r, _ = straight_trial(s, dynamics, time_limit, timestep, record=False)
        loop_cpu.append(r.loop_cpu_s)
        if dynamics == "mujoco":
            raw = replay(scene, wheels[: r.sim_steps // substeps], substeps)  # the last tick ended the loop unstepped
            raw_cpu.append(raw.cpu_s)
    cpu = statistics.median(loop_cpu)
    out = {"robots": robots, "dynamics": dynamics, "sim_time_s": r.sim_time_s, "loop_cpu_s": cpu,
           "loop_cpu_s_rounds": loop_cpu,
           "sim_s_per_cpu_s": r.sim_time_s / max(cpu, 1e-9), "repeats": len(loop_cpu)}
    if dynamics == "mujoco":
        final = np.array([rb.final_position for rb in r.robots])
        phys = step_rate(scene, raw_steps, 0)
        raw_s = statistics.median(raw_cpu)
        raw_rate = raw.steps / max(raw_s, 1e-9)
        ticks = max(raw.steps // substeps, 1)
        out.update(loop_steps_per_cpu_s=r.sim_steps / max(cpu, 1e-9), raw_steps_per_cpu_s=raw_rate,
                   raw_sim_s_per_cpu_s=raw_rate * h, replay_final_diff_m=float(np.abs(raw.final_xy - final).max()),
                   raw_cpu_s_rounds=raw_cpu, loop_python_us_per_tick=1e6 * (cpu - raw_s) / ticks,
                   physics_us_per_robot_tick=1e6 * substeps / phys.cpu / robots, substeps=substeps)
        out.update(difference_noise(loop_cpu, raw_cpu, 1e6 / ticks, "loop_python_us_per_tick"))
    return out


def difference_noise(a: list[float], b: list[float], scale: float, name: str) -> dict[str, Any]:
    """The noise of a figure that is a difference of two timings (median(a) - median(b), times ``scale``).

    Each round's difference is kept; the noise is half their range, or, with one round, the
    larger of the two timings' own spreads (unknown: None). A figure whose magnitude does not
    clear its noise (or that is not positive, as an overhead must be) is flagged
    ``<name>_within_noise``: it is reported as measured, never trusted for its sign.
    """
    rounds = [scale * (x - y) for x, y in zip(a, b, strict=True)]
    value = scale * (statistics.median(a) - statistics.median(b))
    noise = (max(rounds) - min(rounds)) / 2 if len(rounds) > 1 else None
    within = value <= 0 or (noise is not None and abs(value) <= noise)
    return {f"{name}_rounds": rounds, f"{name}_noise": noise, f"{name}_within_noise": within}


def child_seconds(args: tuple[str, ...], runs: int, check: bool = True) -> float:
    """Median CPU seconds (user + system) of ``runs`` fresh ``python args`` processes (``check``: exit 0)."""
    cpus = []
    for _ in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=check)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(cpus)


def bench_speed(time_limit: float, raw_steps: int, worker_trials: int, startup_runs: int,
                tick: Tick | None = None) -> dict[str, Any]:
    """Every figure of issue 12, measured in this run (worker_trials 0 skips the worker speedup)."""
    out: dict[str, Any] = {"loop": {}, "time_limit_s": time_limit}
    loop_vs_raw(3, 16.0, 10, repeats=1)  # warm-up: every kernel loads (they meet at ~15 s: avoidance's too)
    for n in ROBOT_COUNTS:
        out["loop"][str(n)] = loop_vs_raw(n, time_limit, raw_steps)
        tick_once(tick)
    out["loop_previous_step"] = {str(n): loop_vs_raw(n, time_limit, raw_steps, timestep=PREVIOUS_TIMESTEP)
                                 for n in LOOP_GOALS}
    out["twin"] = loop_vs_raw(3, time_limit, raw_steps, "kinematic")
    out["fused"] = {dyn: plain_vs_fused(3, dyn, time_limit) for dyn in ("mujoco", "kinematic")}
    out["workers"] = None
    if worker_trials > 0:
        from sim.bench.scaling import thesis_trials, worker_scaling

        t0 = time.perf_counter()
        rows = worker_scaling(thesis_trials()[:worker_trials], (1, 2))
        out["workers"] = {"trials": worker_trials, "speedup": rows[1].speedup, "wall_1_s": rows[0].wall_s,
                          "wall_2_s": rows[1].wall_s, "seconds": time.perf_counter() - t0}
    tick_once(tick)
    out["startup"] = {"validate_cpu_s": child_seconds(STARTUP_CMD, startup_runs),
                      "python_pass_cpu_s": child_seconds(("-c", "pass"), startup_runs), "runs": startup_runs}
    tick_once(tick)
    return out
