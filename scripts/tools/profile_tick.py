"""Where a control tick's time goes: CPU µs per tick of each loop stage inside a real trial.

    python scripts/tools/profile_tick.py [--robots 3] [--time 20] [--scenario crossing-16] [--planner epso-safe]

Wraps each stage call of sim.trial.loop (the backend's observe/advance, the tracker, the avoider,
the monitor's calls) with a thread-CPU timer, runs one trial after a warm-up trial (so numba's
one-time load is outside the figures) and prints µs per tick per stage and the loop's remainder
("glue": the loop body itself plus the timers' own cost, ~0.3 µs per wrapped call). On
crossing-16 the first ``--robots`` robots drive straight paths through the centre (as the
bench); on another scenario the planner plans it. Complements py-spy/pyinstrument (which
inflate small calls) with the loop's own stage boundaries. It profiles the plain loop (the
reference the fused tick replays; ``epso-sim bench`` compares the two).
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import sys
import time
from typing import Any

import numpy as np

import sim.trial.fused as fused
import sim.trial.loop as loop
from epso.scenario import load_scenario
from sim.backends.mujoco import MujocoBackend
from sim.control.tracker import PursuitTracker
from sim.trial import run_settings, run_trial
from sim.trial.monitor import Monitor

STAGES = [(MujocoBackend, "observe"), (MujocoBackend, "advance"), (MujocoBackend, "check_commands"),
          (PursuitTracker, "__call__"), (loop.Avoider, "__call__"), (Monitor, "update"), (Monitor, "unstable"),
          (Monitor, "hold"), (Monitor, "finished"), (Monitor, "contacts")]
SPENT: collections.Counter = collections.Counter()


def timed(cls: type, name: str) -> None:
    """Replace ``cls.name`` by a wrapper that adds its thread CPU time to SPENT."""
    f = getattr(cls, name)

    def wrapper(self: Any, *a: Any, **k: Any) -> Any:
        t = time.thread_time()
        r = f(self, *a, **k)
        SPENT[f"{cls.__name__}.{name}"] += time.thread_time() - t
        return r

    setattr(cls, name, wrapper)


def trial(scenario: str, robots: int, planner: str, limit: float) -> Any:
    """The trial the figures come from (crossing-16: its first ``robots`` on straight paths)."""
    s = load_scenario(scenario)
    if scenario == "crossing-16":
        s = dataclasses.replace(s, robots=s.robots[:robots])
        paths = [np.array([r.start, r.goal], float) for r in s.robots]
        return run_trial(s, "straight", 0, settings=run_settings(time_limit_s=limit), plan=paths)
    return run_trial(s, planner, 0, settings=run_settings(time_limit_s=limit))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=3, help="crossing-16 only: how many of its robots")
    ap.add_argument("--time", type=float, default=20.0, help="simulated seconds")
    ap.add_argument("--scenario", default="crossing-16")
    ap.add_argument("--planner", default="epso-safe", help="for scenarios other than crossing-16")
    args = ap.parse_args(argv)
    from epso.errors import InputError

    try:
        robots = len(load_scenario(args.scenario).robots)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not 1 <= args.robots <= robots:
        print(f"error: --robots: must be between 1 and {robots}, the robots of {args.scenario} (got {args.robots})",
              file=sys.stderr)
        return 2
    fused.fused_tick = lambda *_a: None  # the plain loop: the fused tick (sim.trial.fused) has no stage calls
    for cls, name in STAGES:
        timed(cls, name)
    trial("crossing-16", 3, args.planner, 16.0)  # warm-up: numba loads every kernel (they meet at ~15 s)
    SPENT.clear()
    r = trial(args.scenario, args.robots, args.planner, args.time)
    ticks = max(1, round(r.sim_time_s * float(r.parameters["trial"]["control_rate_hz"])))
    print(f"{args.scenario}, {len(r.robots)} robots, {r.status}: {ticks} ticks, "
          f"loop {1e6 * r.loop_cpu_s / ticks:.1f} us CPU per tick")
    for key, s in SPENT.most_common():
        print(f"  {key:30s} {1e6 * s / ticks:8.1f} us/tick")
    print(f"  {'glue (loop - stages)':30s} {1e6 * (r.loop_cpu_s - sum(SPENT.values())) / ticks:8.1f} us/tick")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
