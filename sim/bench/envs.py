"""The environments' speed (issue 26): env steps per CPU second at 1 and 8 robots, MuJoCo and the twin.

The baseline is the trial loop doing the same work in this process: a trial of the same
generated floor (warehouse, floor seed 0) on straight start-goal paths, whose wheel commands
are then fed to the env as actions (``action="wheels"``, every robot learning), one step per
control tick. The ratio is the env's steps per CPU second over the loop's ticks per CPU second:
what the Gymnasium/PettingZoo layer costs on top of the stages it drives. Skipped (None) when
the ``rl`` extra (gymnasium, pettingzoo) is not installed.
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
    return out


def env_figures(e: dict[str, Any] | None) -> list[Figure]:
    """Env steps per CPU second against the trial loop's ticks per CPU second (no goal: the issue sets none)."""
    if e is None:
        return []
    return [figure(f"env steps/s, {name}", r["env_steps_per_cpu_s"], "steps/s", r["loop_ticks_per_cpu_s"],
                   "trial loop ticks/s, same work") for name, r in e["runs"].items()]
