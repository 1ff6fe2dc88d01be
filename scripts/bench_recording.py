"""What recording a trial costs: wall time with and without a rerun recording, and file size.

All runs happen in one process on one pre-computed plan (planning time is left out, which
makes the relative overhead stricter), interleaved so machine load hits each variant alike:

    none      run_trial(..., observer=None)
    null      run_trial(..., observer=NullObserver())   the trial's own observer work only
    record    run_trial(..., observer=TrialRecorder(tmp/trial.rrd)), including finalising

Usage: python scripts/bench_recording.py [--scenario thesis-env1] [--planner epso] [--seed 1]
       [--repeats 5] [--dynamics mujoco|kinematic] [--keep-every 1] [--time-limit S] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from epso.planners import plan as make_plan
from epso.scenario import load_scenario
from sim.observer import NullObserver
from sim.recording import DEFAULT_FLUSH_EVERY, TrialRecorder
from sim.trial import run_trial


class _HookTimer:
    """Forwards every observer hook to a recorder and adds up the seconds spent inside them."""

    def __init__(self, inner: TrialRecorder) -> None:
        self.inner = inner
        self.seconds = 0.0

    def _call(self, name: str, *args) -> None:  # noqa: ANN002
        t0 = time.perf_counter()
        getattr(self.inner, name)(*args)
        self.seconds += time.perf_counter() - t0

    def on_start(self, *args) -> None:  # noqa: ANN002
        self._call("on_start", *args)

    def on_step(self, *args) -> None:  # noqa: ANN002
        self._call("on_step", *args)

    def on_rays(self, *args) -> None:  # noqa: ANN002
        self._call("on_rays", *args)

    def on_event(self, *args) -> None:  # noqa: ANN002
        self._call("on_event", *args)

    def on_finish(self, *args) -> None:  # noqa: ANN002
        self._call("on_finish", *args)


def _timed_trial(scenario, plan, dynamics: str, observer, time_limit=None) -> tuple[float, float, object]:  # noqa: ANN001
    """Wall and process CPU seconds (all threads: rerun encodes and writes on its own) of one
    trial; the recorder finalises in on_finish, inside the timing."""
    c0, t0 = os.times(), time.perf_counter()
    result = run_trial(
        scenario, plan.planner, plan.seed, plan=plan, dynamics=dynamics, observer=observer, time_limit=time_limit
    )
    wall, c1 = time.perf_counter() - t0, os.times()
    return wall, (c1.user - c0.user) + (c1.system - c0.system), result


def bench(
    scenario_name: str,
    planner: str,
    seed: int,
    repeats: int,
    dynamics: str,
    keep_every: int,
    flush_every: int,
    time_limit: float | None = None,
) -> dict:
    """Median wall times of the three variants, the overhead ratios and the recording's size."""
    scenario = load_scenario(scenario_name)
    plan = make_plan(scenario, planner, seed)
    times: dict[str, list[float]] = {"none": [], "null": [], "record": []}
    cpu: dict[str, list[float]] = {"none": [], "null": [], "record": []}
    in_hooks: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trial.rrd"
        _timed_trial(scenario, plan, dynamics, None, time_limit)  # warm-up: imports, scene compile caches
        for _ in range(repeats):
            t, c, result = _timed_trial(scenario, plan, dynamics, None, time_limit)
            times["none"].append(t)
            cpu["none"].append(c)
            t, c, _ = _timed_trial(scenario, plan, dynamics, NullObserver(), time_limit)
            times["null"].append(t)
            cpu["null"].append(c)
            recorder = TrialRecorder(path, keep_every=keep_every, flush_every=flush_every)
            timer = _HookTimer(recorder)
            t, c, _ = _timed_trial(scenario, plan, dynamics, timer, time_limit)
            times["record"].append(t)
            cpu["record"].append(c)
            in_hooks.append(timer.seconds / t)
        size = path.stat().st_size
        steps = recorder.steps_recorded
    med = {k: statistics.median(v) for k, v in times.items()}
    best = {k: min(v) for k, v in times.items()}
    cpu_med = {k: statistics.median(v) for k, v in cpu.items()}
    return {
        "scenario": scenario_name,
        "planner": planner,
        "seed": seed,
        "dynamics": dynamics,
        "status": result.status,
        "sim_time_s": result.sim_time_s,
        "sim_steps": result.sim_steps,
        "recorded_steps": steps,
        "keep_every": keep_every,
        "flush_every": flush_every,
        "repeats": repeats,
        "wall_s": {k: round(v, 4) for k, v in med.items()},
        "wall_s_all": {k: [round(x, 4) for x in v] for k, v in times.items()},
        "wall_s_min": {k: round(v, 4) for k, v in best.items()},
        "cpu_s": {k: round(v, 4) for k, v in cpu_med.items()},
        "cpu_overhead_record_vs_none": round(cpu_med["record"] / cpu_med["none"] - 1.0, 4),
        "overhead_record_vs_none": round(med["record"] / med["none"] - 1.0, 4),
        "overhead_record_vs_null": round(med["record"] / med["null"] - 1.0, 4),
        "overhead_min_record_vs_none": round(best["record"] / best["none"] - 1.0, 4),
        "recorder_share_of_wall": round(statistics.median(in_hooks), 4),
        "file_bytes": size,
        "bytes_per_recorded_step": round(size / max(steps, 1), 1),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="thesis-env1")
    p.add_argument("--planner", default="epso")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--dynamics", default="mujoco", choices=("mujoco", "kinematic"))
    p.add_argument("--keep-every", type=int, default=1)
    p.add_argument("--flush-every", type=int, default=DEFAULT_FLUSH_EVERY)
    p.add_argument("--time-limit", type=float, default=None, help="trial time limit in s (default: the trial's)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = p.parse_args(argv)
    r = bench(args.scenario, args.planner, args.seed, args.repeats, args.dynamics, args.keep_every, args.flush_every)
    if args.json:
        print(json.dumps(r, indent=2))
        return 0
    w = r["wall_s"]
    print(
        f"{r['scenario']} {r['planner']} seed {r['seed']} ({r['dynamics']}): status {r['status']}, "
        f"{r['sim_time_s']:.1f} s simulated, {r['sim_steps']} physics steps, "
        f"{r['recorded_steps']} recorded steps; median of {r['repeats']}"
    )
    print(f"  trial without observer   {w['none']:.3f} s")
    print(f"  trial with NullObserver  {w['null']:.3f} s")
    print(
        f"  trial with --record      {w['record']:.3f} s   overhead {100 * r['overhead_record_vs_none']:+.1f} % "
        f"(vs NullObserver {100 * r['overhead_record_vs_null']:+.1f} %)"
    )
    print(
        f"  best of {r['repeats']}: none {r['wall_s_min']['none']:.3f} s, record {r['wall_s_min']['record']:.3f} s "
        f"({100 * r['overhead_min_record_vs_none']:+.1f} %); time inside the recorder's hooks: "
        f"{100 * r['recorder_share_of_wall']:.1f} % of the recorded trial's wall time"
    )
    c = r["cpu_s"]
    print(
        f"  process CPU (all threads) median: none {c['none']:.3f} s, null {c['null']:.3f} s, "
        f"record {c['record']:.3f} s ({100 * r['cpu_overhead_record_vs_none']:+.1f} %)"
    )
    print(f"  file size                {r['file_bytes'] / 1e6:.2f} MB ({r['bytes_per_recorded_step']:.0f} B per step)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
