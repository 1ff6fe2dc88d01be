"""The environments' speed (issue 26): env steps per CPU second at 1 and 8 robots, MuJoCo and the twin.

The baseline is the trial loop doing the same work in this process: a trial of the same
generated floor (warehouse, floor seed 0) on straight start-goal paths, whose wheel commands
are then fed to the env as actions (``action="wheels"``, every robot learning), one step per
control tick. The ratio is the env's steps per CPU second over the loop's ticks per CPU second:
what the Gymnasium/PettingZoo layer costs on top of the stages it drives. Skipped (None) when
the ``rl`` extra (gymnasium, pettingzoo) is not installed.

``bench_vector`` is the vector envs' scaling: env steps per wall second of gymnasium's
``AsyncVectorEnv`` (2 envs, one per process), of the SyncVectorEnv of 8 envs in this process and of
sim.envs.vector's batched FleetVectorEnv (8 envs on 1 and 2 worker processes, and on this process + 1)
against one env stepped in this process, in interleaved rounds, with each setup's CPU per env step
(this process + its workers, from /proc) beside the in-process one.
"""

from __future__ import annotations

import importlib.util
import statistics
import time
from typing import Any

import numpy as np

from sim.bench.common import Tick, tick_once
from sim.bench.figures import Figure, figure

ENV_ROBOTS = (1, 8)
ENV_DYNAMICS = ("mujoco", "kinematic")
FLOOR = ("warehouse", 0)


def _baseline(n: int, dynamics: str, time_limit: float) -> tuple[list[np.ndarray], float]:
    """The loop's wheel commands per tick and its CPU seconds on the floor's straight paths."""
    from epso.generate import generate
    from sim.trial import run_settings, run_trial

    s = generate(FLOOR[0], FLOOR[1], robots=n)
    wheels: list[np.ndarray] = []
    r = run_trial(s, "straight", 0, settings=run_settings(dynamics=dynamics, time_limit_s=time_limit),
                  plan=[np.array([x.start, x.goal], float) for x in s.robots], control_hook=lambda _t,
                  w: wheels.append(w.copy()))
    return wheels, r.loop_cpu_s


def _env_cpu(n: int, dynamics: str, wheels: list[np.ndarray], time_limit: float) -> tuple[int, float]:
    """Steps the env took feeding it ``wheels`` (it may end earlier: a collision) and their CPU seconds."""
    import sim.envs

    kw = {"family": FLOOR[0], "floor_seed": FLOOR[1], "family_params": {"robots": n}, "dynamics": dynamics,
          "action": "wheels", "time_limit_s": time_limit}
    env = sim.envs.parallel_env(**kw)
    env.reset(seed=0)
    steps, c0 = 0, time.process_time()
    for w in wheels:
        if not env.agents:
            break
        env.step({a: w[i] for i, a in enumerate(env.possible_agents) if a in env.agents})
        steps += 1
    return steps, time.process_time() - c0


def bench_envs(time_limit: float, repeats: int = 3, tick: Tick | None = None) -> dict[str, Any] | None:
    """Env vs loop per robot count and dynamics; None without gymnasium/pettingzoo."""
    if importlib.util.find_spec("gymnasium") is None or importlib.util.find_spec("pettingzoo") is None:
        return None
    out: dict[str, Any] = {"time_limit_s": time_limit, "floor": f"{FLOOR[0]}-{FLOOR[1]}", "repeats": repeats,
                           "runs": {}}
    for dynamics in ENV_DYNAMICS:
        _env_cpu(1, dynamics, _baseline(1, dynamics, 1.0)[0], 1.0)  # warm-up: kernels and caches load untimed
        for n in ENV_ROBOTS:
            pairs = []
            for _ in range(max(1, repeats)):  # env and loop in turn, medians (a busy machine swings single runs)
                wheels, loop_cpu = _baseline(n, dynamics, time_limit)
                pairs.append((*_env_cpu(n, dynamics, wheels, time_limit), loop_cpu))
            steps = pairs[0][0]
            env_cpu, loop_cpu = statistics.median(p[1] for p in pairs), statistics.median(p[2] for p in pairs)
            out["runs"][f"{dynamics} {n}"] = {
                "robots": n, "dynamics": dynamics, "env_steps": steps, "env_cpu_s": env_cpu,
                "env_steps_per_cpu_s": steps / max(env_cpu, 1e-9), "loop_ticks": len(wheels), "loop_cpu_s": loop_cpu,
                "loop_ticks_per_cpu_s": len(wheels) / max(loop_cpu, 1e-9)}
            tick_once(tick)
    out["vector"] = bench_vector(max(40, round(time_limit * VECTOR_STEPS_PER_SIM_S)), min(max(1, repeats), 2))
    return out


VECTOR_STEPS_PER_SIM_S = 10
"""Vector steps of each vector run per sim second of ``env_time_limit`` (at least 40: 200 at the default 20 s)."""
VECTOR_RUNS = (("1 env, this process", "sync", 1, 0, False), ("8 in process", "sync", 8, 0, False),
               ("async x2", "async", 2, 2, False), ("batched 8 on 1", "fleet", 8, 1, False),
               ("batched 8 on 2", "fleet", 8, 2, False), ("batched 8 main+1", "fleet", 8, 1, True))
"""(name, kind, envs, worker processes, main_share): the in-process baseline, gymnasium's SyncVectorEnv of the
same 8 envs the batched runs step, gymnasium's AsyncVectorEnv, sim.envs.vector_env on 1 and 2 workers and on
this process + 1 worker."""
VECTOR_FLOOR = {"family": FLOOR[0], "floor_seed": FLOOR[1], "family_params": {"robots": 1}, "dynamics": "mujoco",
                "observation": "flat"}
"""The vector runs' env: the bench floor with its single learner (no followers to plan)."""


def _proc_cpu(pid: int) -> float | None:
    """CPU seconds of a worker: its main (stepping) thread's from /proc's schedstat (ns) where there is one,
    else the process's user + system from stat (clock ticks, 10 ms); None where there is no /proc."""
    import os

    try:
        with open(f"/proc/{pid}/schedstat", encoding="ascii") as f:
            return int(f.read().split()[0]) * 1e-9
    except (OSError, ValueError, IndexError):
        pass
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _vector(kind: str, n: int, workers: int, share: bool, kw: dict[str, Any]) -> Any:
    """The vector env of a run: gymnasium's Sync/AsyncVectorEnv or sim.envs.vector_env (``fleet``)."""
    from functools import partial

    import gymnasium as gym

    import sim.envs

    if kind == "fleet":
        return sim.envs.vector_env(n, workers, main_share=share, **kw)
    cls = gym.vector.AsyncVectorEnv if kind == "async" else gym.vector.SyncVectorEnv
    return cls([partial(sim.envs.WarehouseEnv, **kw) for _ in range(n)])


def vector_run(kind: str, n: int, workers: int, share: bool, steps: int,
               kw: dict[str, Any] | None = None) -> dict[str, Any]:
    """Wall and CPU (this process and the workers) of ``steps`` vector steps with seeded random actions."""
    envs = _vector(kind, n, workers, share, kw or VECTOR_FLOOR)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1.0, 1.0, (steps + 10, n, 2)).astype(np.float32) * envs.single_action_space.high
    for a in acts[:10]:  # warm-up: the workers' first steps load their code
        envs.step(a)
    pids = [p.pid for p in getattr(envs, "processes", None) or getattr(envs, "_procs", [])]
    k0 = [_proc_cpu(p) for p in pids]
    w0, c0 = time.perf_counter(), time.process_time()
    for a in acts[10:]:
        envs.step(a)
    wall, main = time.perf_counter() - w0, time.process_time() - c0
    k1 = [_proc_cpu(p) for p in pids]
    envs.close()
    known = None not in k0 + k1
    workers_cpu = sum(b - a for a, b in zip(k0, k1, strict=True)) if known else None
    env_steps = n * steps
    return {"envs": n, "processes": workers + int(share) or 1, "env_steps": env_steps, "wall_s": wall,
            "env_steps_per_s": env_steps / max(wall, 1e-9), "main_cpu_us_per_env_step": 1e6 * main / env_steps,
            "worker_cpu_us_per_env_step": None if workers_cpu is None else 1e6 * workers_cpu / env_steps}


def bench_vector(steps: int, rounds: int = 2) -> dict[str, Any]:
    """Vector envs against one env in this process, in interleaved rounds (a busy machine's swings fall on
    every run alike): medians of env steps per wall second and of CPU per env step, and each run's ratio
    to the one env of its round (median, min, max)."""
    import os

    loads = [os.getloadavg()[0]]
    per: dict[str, list[dict[str, Any]]] = {name: [] for name, *_ in VECTOR_RUNS}
    for _ in range(max(1, rounds)):
        for name, kind, n, w, share in VECTOR_RUNS:
            per[name].append(vector_run(kind, n, w, share, steps))
        loads.append(os.getloadavg()[0])
    base = per[VECTOR_RUNS[0][0]]
    runs = {}
    for name, rs in per.items():
        r = {k: statistics.median(x[k] for x in rs) if isinstance(rs[0][k], float) else rs[0][k] for k in rs[0]}
        w = r["worker_cpu_us_per_env_step"]
        r["cpu_us_per_env_step"] = None if w is None else r["main_cpu_us_per_env_step"] + w
        ratios = [x["env_steps_per_s"] / b["env_steps_per_s"] for x, b in zip(rs, base, strict=True)]
        r["ratio_to_1_env"] = {"median": statistics.median(ratios), "min": min(ratios), "max": max(ratios)}
        runs[name] = r
    return {"steps": steps, "rounds": max(1, rounds), "cpus": os.cpu_count(), "load_average": loads[0],
            "load_average_range": [min(loads), max(loads)], "runs": runs}


def env_figures(e: dict[str, Any] | None) -> list[Figure]:
    """Env steps per CPU second against the trial loop's ticks per CPU second (no goal: the issue sets none)."""
    if e is None:
        return []
    out = [figure(f"env steps/s, {name}", r["env_steps_per_cpu_s"], "steps/s", r["loop_ticks_per_cpu_s"],
                  "trial loop ticks/s, same work") for name, r in e["runs"].items()]
    v = e.get("vector")
    if v is None:
        return out
    base = v["runs"][VECTOR_RUNS[0][0]]
    for name, *_ in VECTOR_RUNS[1:]:
        r = v["runs"][name]
        out.append(figure(f"vector {name}", r["env_steps_per_s"], "steps/s", base["env_steps_per_s"],
                          "1 env, this process, wall"))
        if r["cpu_us_per_env_step"] is not None:  # > 1: CPU the processes add per env step
            out.append(figure(f"CPU/step {name}", r["cpu_us_per_env_step"], "us", base["main_cpu_us_per_env_step"],
                              "1 env, this process"))
    return out
