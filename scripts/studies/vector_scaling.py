"""Does the vector env scale with cores? Env steps per wall second and CPU per env step, interleaved rounds.

    python scripts/studies/vector_scaling.py [--rounds 3] [--steps 60]   # the table of docs/gymnasium.md "Speed"
    python scripts/studies/vector_scaling.py --check   # a short round: exit 1 if a vector env's steps differ

For MuJoCo and the twin at 1 and 8 robots on warehouse-0 (one learner; the others follow their
plans): one env in this process, gymnasium's SyncVectorEnv of 8 (the same work as the vector envs,
in this process), sim.envs.vector_env of 8 on 1 and 2 worker processes and on this process + 1
(``main_share``), and gymnasium's AsyncVectorEnv of 2. Each round runs every setup once with the
same seeded random actions, so a busy machine's swings fall on all setups alike; the ratios are
each setup's env steps per wall second over the one env's in the same round, median [min, max]
over rounds. CPU per env step is this process's plus its workers' (from /proc). The load average
is printed: on a machine whose cores are busy, no process-parallel env can get more wall time
than the scheduler gives it, so the CPU column is the figure that carries to idle cores. ``--check``
steps each vector env 20 times next to a SyncVectorEnv of the same envs and fails on any difference
(a correctness check: timings are never checked).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from functools import partial
from typing import Any

import numpy as np

SETUPS = (("1 env", "single", 1, 0, False), ("8 in process", "sync", 8, 0, False),
          ("8 on 1 worker", "fleet", 8, 1, False), ("8 on 2 workers", "fleet", 8, 2, False),
          ("8 on main+1", "fleet", 8, 1, True), ("async x2", "async", 2, 2, False))
"""(name, kind, envs, worker processes, main_share)."""
CASES = (("mujoco", 1), ("mujoco", 8), ("kinematic", 1), ("kinematic", 8))


def _kw(dynamics: str, robots: int) -> dict[str, Any]:
    return {"family": "warehouse", "floor_seed": 0, "family_params": {"robots": robots}, "dynamics": dynamics,
            "observation": "flat"}


def _proc_cpu(pid: int) -> float:
    """User + system CPU seconds of a process from /proc."""
    with open(f"/proc/{pid}/stat", encoding="ascii") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _make(kind: str, n: int, workers: int, share: bool, kw: dict[str, Any]) -> Any:
    """The setup's env (a vector env, or one WarehouseEnv for ``single``)."""
    import gymnasium as gym

    import sim.envs

    if kind == "single":
        return sim.envs.WarehouseEnv(**kw)
    if kind == "fleet":
        return sim.envs.vector_env(n, workers, main_share=share, **kw)
    cls = gym.vector.AsyncVectorEnv if kind == "async" else gym.vector.SyncVectorEnv
    return cls([partial(sim.envs.WarehouseEnv, **kw) for _ in range(n)])


def run(kind: str, n: int, workers: int, share: bool, kw: dict[str, Any], steps: int) -> dict[str, float]:
    """Env steps per wall second and CPU µs per env step (this process, workers) of ``steps`` steps."""
    env = _make(kind, n, workers, share, kw)
    env.reset(seed=0)
    high = env.action_space.high if kind == "single" else env.single_action_space.high
    acts = np.random.default_rng(0).uniform(-1.0, 1.0, (steps + 10, n, 2)).astype(np.float32) * high

    def step(a: np.ndarray) -> None:
        if kind != "single":
            env.step(a)
        elif any(env.step(a[0])[2:4]):
            env.reset()

    for a in acts[:10]:  # warm-up: the workers' first steps load their code
        step(a)
    pids = [p.pid for p in getattr(env, "processes", None) or getattr(env, "_procs", None) or []]
    k0 = [_proc_cpu(p) for p in pids]
    w0, c0 = time.perf_counter(), time.process_time()
    for a in acts[10:]:
        step(a)
    wall, main = time.perf_counter() - w0, time.process_time() - c0
    k1 = [_proc_cpu(p) for p in pids]
    env.close()
    m = n * steps
    return {"steps_per_s": m / wall, "main_us": 1e6 * main / m, "workers_us": 1e6 * (sum(k1) - sum(k0)) / m}


def check() -> int:
    """Each vector setup's first 20 steps against a SyncVectorEnv of the same envs (twin, 1 robot): 0 if equal."""
    import gymnasium as gym

    import sim.envs

    kw, bad = {**_kw("kinematic", 1), "time_limit_s": 0.4}, 0
    for name, kind, n, workers, share in SETUPS:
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
        run("single", 1, 0, False, _kw(d, r), 5)
    res: dict[tuple[str, int, str], list[dict[str, float]]] = {}
    loads = [os.getloadavg()[0]]
    for rnd in range(a.rounds):
        for d, r in cases:
            for name, kind, n, workers, share in SETUPS:
                x = run(kind, n, workers, share, _kw(d, r), a.steps)
                res.setdefault((d, r, name), []).append(x)
                print(f"round {rnd} {d} {r} robots, {name}: {x['steps_per_s']:.0f} steps/s, CPU {x['main_us']:.0f}"
                      f" + {x['workers_us']:.0f} us/env step, load {os.getloadavg()[0]:.1f}", flush=True)
            loads.append(os.getloadavg()[0])
    print(f"\nload average (1 min) over the run: {min(loads):.1f}-{max(loads):.1f} on {os.cpu_count()} CPUs")
    print("| case | setup | env steps/s | x 1 env (median [min, max]) | CPU us/env step | CPU x 1 env |")
    print("| --- | --- | --- | --- | --- | --- |")
    for d, r in cases:
        base = res[(d, r, SETUPS[0][0])]
        for name, *_ in SETUPS:
            xs = res[(d, r, name)]
            ratio = [x["steps_per_s"] / b["steps_per_s"] for x, b in zip(xs, base, strict=True)]
            cpu = [x["main_us"] + x["workers_us"] for x in xs]
            cpu_ratio = [c / b["main_us"] for c, b in zip(cpu, base, strict=True)]
            main_us, workers_us = (statistics.median(x[k] for x in xs) for k in ("main_us", "workers_us"))
            print(f"| {d} {r} | {name} | {statistics.median(x['steps_per_s'] for x in xs):.0f} | "
                  f"{statistics.median(ratio):.2f} [{min(ratio):.2f}, {max(ratio):.2f}] | "
                  f"{main_us:.0f} + {workers_us:.0f} | {statistics.median(cpu_ratio):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
