"""Does the vector env scale with cores? Env steps per wall second and CPU per env step, interleaved rounds.

    python scripts/studies/vector_scaling.py [--rounds 3] [--steps 60]   # the table of docs/gymnasium.md "Speed"
    python scripts/studies/vector_scaling.py --check   # a short round: exit 1 if a vector env's steps differ

For MuJoCo and the twin at 1 and 8 robots on warehouse-0 (one learner; the others follow their
plans), the runs of ``epso-sim bench``'s vector part (sim.bench.envs.VECTOR_RUNS): one env in this
process, gymnasium's SyncVectorEnv of 8 (the same work as the vector envs, in this process),
gymnasium's AsyncVectorEnv of 2, and sim.envs.vector_env of 8 on 1 and 2 worker processes and on
this process + 1 (``main_share``); and the ceiling, 2 free processes that each step their own env and
never wait (what any process-parallel env could at best get from this machine now). Each round runs
every setup once with the same seeded random actions, so a busy machine's swings fall on all setups
alike; the ratios are each setup's env steps per wall second over the one env's in the same round, median [min, max]
over rounds. CPU per env step is this process's plus its workers' (from /proc). The load average
is printed: on a machine whose cores are busy, no process-parallel env can get more wall time
than the scheduler gives it, so the CPU columns are the figures that carry to idle cores; the last
column is the wall ratio idle cores would give at those CPU costs (this process's part, then the
workers' parts side by side; free cores also evict less of a sleeping worker's cache). ``--check``
steps each vector env 20 times next to a SyncVectorEnv of the same envs and fails on any difference
(a correctness check: timings are never checked).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from functools import partial
from typing import Any

import numpy as np

from sim.bench.envs import VECTOR_RUNS, vector_run

CASES = (("mujoco", 1), ("mujoco", 8), ("kinematic", 1), ("kinematic", 8))


def _kw(dynamics: str, robots: int) -> dict[str, Any]:
    return {"family": "warehouse", "floor_seed": 0, "family_params": {"robots": robots}, "dynamics": dynamics,
            "observation": "flat"}


FREE = ("2 free processes", 2)
"""The ceiling: envs stepped by that many processes that never wait for each other or for this process."""


def _free_child(kw: dict[str, Any], steps: int, barrier: Any, q: Any) -> None:
    """One free process: its own env, then (all started together) ``steps`` seeded random steps; puts its
    (start, end, CPU seconds) on ``q``."""
    import time

    import sim.envs

    env = sim.envs.WarehouseEnv(**kw)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    high = env.action_space.high
    for _ in range(10):  # warm-up, as the vector runs'
        env.step(rng.uniform(-1.0, 1.0, 2).astype(np.float32) * high)
    barrier.wait()
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        if any(env.step(rng.uniform(-1.0, 1.0, 2).astype(np.float32) * high)[2:4]):
            env.reset()
    q.put((w0, time.perf_counter(), time.process_time() - c0))


def free_run(n: int, steps: int, kw: dict[str, Any]) -> dict[str, float]:
    """``n`` free processes of ``steps`` env steps each: env steps per wall second from their common start to
    the last one's end, and CPU per env step."""
    import multiprocessing as mp

    q, barrier = mp.Queue(), mp.Barrier(n)
    procs = [mp.Process(target=_free_child, args=(kw, steps, barrier, q)) for _ in range(n)]
    for p in procs:
        p.start()
    got = [q.get() for _ in procs]
    for p in procs:
        p.join()
    wall = max(g[1] for g in got) - min(g[0] for g in got)
    return {"steps_per_s": n * steps / wall, "main_us": 0.0, "workers_us": 1e6 * sum(g[2] for g in got) / (n * steps)}


def _critical_us(main_us: float, workers_us: float, workers: int, share: bool) -> float:
    """Wall µs per env step on idle cores at these CPU costs: this process's part runs alone, then (or, under
    ``main_share``, beside its own share) the workers' parts side by side (an even split)."""
    if share:
        return max(main_us, workers_us / max(workers, 1))
    return main_us + workers_us / max(workers, 1)


def check() -> int:
    """Each vector setup's first 20 steps against a SyncVectorEnv of the same envs (twin, 1 robot): 0 if equal."""
    import gymnasium as gym

    import sim.envs

    kw, bad = {**_kw("kinematic", 1), "time_limit_s": 0.4}, 0
    for name, kind, n, workers, share in VECTOR_RUNS:
        if kind != "fleet":
            continue
        ref = gym.vector.SyncVectorEnv([partial(sim.envs.WarehouseEnv, **kw) for _ in range(n)])
        vec = sim.envs.vector_env(n, workers, main_share=share, **kw)
        same = np.array_equal(ref.reset(seed=3)[0], vec.reset(seed=3)[0])
        rng = np.random.default_rng(0)
        for _ in range(20):
            a = rng.uniform(-15, 15, (n, 2)).astype(np.float32)
            same &= all(np.array_equal(x, y) for x, y in zip(ref.step(a)[:4], vec.step(a)[:4], strict=True))
        vec.close()
        print(f"{name}: {'same as SyncVectorEnv' if same else 'DIFFERS from SyncVectorEnv'}")
        bad += not same
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    """Interleaved rounds of every setup per case; prints each run and the ratio table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=60, help="vector steps per run after 10 warm-up steps")
    ap.add_argument("--cases", default=",".join(f"{d}:{r}" for d, r in CASES), help="dynamics:robots,...")
    ap.add_argument("--check", action="store_true", help="only check the vector envs' steps (no timings)")
    a = ap.parse_args(argv)
    if a.check:
        return check()
    cases = [(c.split(":")[0], int(c.split(":")[1])) for c in a.cases.split(",")]
    for d, r in cases:  # warm-up: kernels and caches load untimed
        vector_run("sync", 1, 0, False, 5, _kw(d, r))
    res: dict[tuple[str, int, str], list[dict[str, float]]] = {}
    loads = [os.getloadavg()[0]]
    for rnd in range(a.rounds):
        for d, r in cases:
            for name, kind, n, workers, share in (*VECTOR_RUNS, (FREE[0], "free", FREE[1], FREE[1], False)):
                if kind == "free":
                    x = free_run(n, 4 * a.steps, _kw(d, r))  # 4 x: as many env steps as 8 envs
                else:
                    x = vector_run(kind, n, workers, share, a.steps, _kw(d, r))
                    x = {"steps_per_s": x["env_steps_per_s"], "main_us": x["main_cpu_us_per_env_step"],
                         "workers_us": x["worker_cpu_us_per_env_step"] or 0.0}
                res.setdefault((d, r, name), []).append(x)
                print(f"round {rnd} {d} {r} robots, {name}: {x['steps_per_s']:.0f} steps/s, CPU {x['main_us']:.0f}"
                      f" + {x['workers_us']:.0f} us/env step, load {os.getloadavg()[0]:.1f}", flush=True)
            loads.append(os.getloadavg()[0])
    print(f"\nload average (1 min) over the run: {min(loads):.1f}-{max(loads):.1f} on {os.cpu_count()} CPUs")
    print("| case | setup | env steps/s | x 1 env (median [min, max]) | CPU us/env step: this process + workers "
          "| CPU x 1 env | idle-core bound x 1 env |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for d, r in cases:
        base = res[(d, r, VECTOR_RUNS[0][0])]
        for name, _, _, workers, share in (*VECTOR_RUNS, (FREE[0], "free", FREE[1], FREE[1], False)):
            xs = res[(d, r, name)]
            ratio = [x["steps_per_s"] / b["steps_per_s"] for x, b in zip(xs, base, strict=True)]
            main_us, workers_us = (statistics.median(x[k] for x in xs) for k in ("main_us", "workers_us"))
            base_us = statistics.median(b["main_us"] for b in base)
            print(f"| {d} {r} | {name} | {statistics.median(x['steps_per_s'] for x in xs):.0f} | "
                  f"{statistics.median(ratio):.2f} [{min(ratio):.2f}, {max(ratio):.2f}] | "
                  f"{main_us:.0f} + {workers_us:.0f} | {(main_us + workers_us) / base_us:.2f} | "
                  f"{base_us / _critical_us(main_us, workers_us, workers, share):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
