"""What recording a trial costs: wall time with and without a rerun recording, and file size.

All runs happen in one process on one pre-computed plan (planning time is left out, which
makes the relative overhead stricter). Three variants, run in rotating order each repeat so
machine load hits them alike:

    none      run_trial(..., observer=None)
    null      run_trial(..., observer=NullObserver())   the trial loop's own observer work only
    record    run_trial(..., observer=TrialRecorder(tmp/trial.rrd))   what --record does

Besides wall-time medians (noisy on a shared machine) it reports the recorder's own cost,
measured directly: seconds inside its hooks (on_start .. on_finish, which finalises the
file) plus the CPU of rerun's background threads (process CPU minus main-thread CPU).

Usage: python scripts/bench_recording.py [--scenario thesis-env1] [--planner epso] [--seed 1]
       [--repeats 7] [--dynamics mujoco|kinematic] [--keep-every 1] [--time-limit S] [--json]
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
from typing import Any

from epso.planners import plan as make_plan
from epso.scenario import load_scenario
from sim.observer import NullObserver
from sim.recording import DEFAULT_FLUSH_EVERY, TrialRecorder
from sim.trial import run_trial

VARIANTS = ("none", "null", "record")


class _HookTimer:
    """Forwards every observer hook to a recorder and adds up the wall seconds spent inside them."""

    def __init__(self, inner: TrialRecorder) -> None:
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


def _timed_trial(scenario: Any, plan: Any, dynamics: str, observer: Any, time_limit: float | None) -> dict:
    """Wall, process CPU (all threads) and main-thread CPU seconds of one trial."""
    c0, m0, t0 = os.times(), time.thread_time(), time.perf_counter()
    result = run_trial(
        scenario, plan.planner, plan.seed, plan=plan, dynamics=dynamics, observer=observer, time_limit=time_limit
    )
    wall, m1, c1 = time.perf_counter() - t0, time.thread_time(), os.times()
    cpu = (c1.user - c0.user) + (c1.system - c0.system)
    return {"wall": wall, "cpu": cpu, "main_cpu": m1 - m0, "result": result}


def bench(
    scenario_name: str,
    planner: str,
    seed: int,
    repeats: int,
    dynamics: str = "mujoco",
    keep_every: int = 1,
    flush_every: int = DEFAULT_FLUSH_EVERY,
    time_limit: float | None = None,
) -> dict:
    """Median figures of the three variants, overhead ratios, the recorder's own cost and file size."""
    scenario = load_scenario(scenario_name)
    plan = make_plan(scenario, planner, seed)
    runs: dict[str, list[dict]] = {v: [] for v in VARIANTS}
    own: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trial.rrd"
        _timed_trial(scenario, plan, dynamics, None, time_limit)  # warm-up: imports, caches
        for k in range(repeats):
            for variant in VARIANTS[k % 3 :] + VARIANTS[: k % 3]:
                timer = None
                observer: Any = None
                if variant == "null":
                    observer = NullObserver()
                elif variant == "record":
                    recorder = TrialRecorder(path, keep_every=keep_every, flush_every=flush_every)
                    observer = timer = _HookTimer(recorder)
                run = _timed_trial(scenario, plan, dynamics, observer, time_limit)
                runs[variant].append(run)
                if timer is not None:
                    own.append((timer.seconds + max(run["cpu"] - run["main_cpu"], 0.0)) / run["wall"])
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


def _print(r: dict) -> None:
    w, c = r["wall_s"], r["cpu_s"]
    pct = {k: f"{100 * v:+.1f} %" for k, v in r.items() if k.startswith("overhead") or k.startswith("paired")}
    print(
        f"{r['scenario']} {r['planner']} seed {r['seed']} ({r['dynamics']}): status {r['status']}, "
        f"{r['sim_time_s']:.1f} s simulated, {r['sim_steps']} physics steps, {r['recorded_steps']} recorded steps; "
        f"medians of {r['repeats']}"
    )
    print(f"  none    (no observer)    wall {w['none']:.3f} s  cpu {c['none']:.3f} s")
    print(f"  null    (NullObserver)   wall {w['null']:.3f} s  cpu {c['null']:.3f} s  ({pct['overhead_null_vs_none']})")
    rec = pct["overhead_record_vs_none"]
    print(f"  record  (TrialRecorder)  wall {w['record']:.3f} s  cpu {c['record']:.3f} s  ({rec})")
    print(
        f"  record vs none: median {pct['overhead_record_vs_none']}, best-of {pct['overhead_min_record_vs_none']}, "
        f"paired {pct['paired_overhead_record_vs_none']}; record vs null {pct['overhead_record_vs_null']}"
    )
    print(
        f"  recorder's own cost (hooks + rerun threads): {100 * r['recorder_own_share_of_wall']:.1f} % "
        "of the recorded trial's wall time"
    )
    print(f"  file size {r['file_bytes'] / 1e6:.2f} MB ({r['bytes_per_recorded_step']:.0f} B per recorded step)")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="thesis-env1")
    p.add_argument("--planner", default="epso")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--dynamics", default="mujoco", choices=("mujoco", "kinematic"))
    p.add_argument("--keep-every", type=int, default=1)
    p.add_argument("--flush-every", type=int, default=DEFAULT_FLUSH_EVERY)
    p.add_argument("--time-limit", type=float, default=None, help="trial time limit in s (default: the trial's)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = p.parse_args(argv)
    r = bench(a.scenario, a.planner, a.seed, a.repeats, a.dynamics, a.keep_every, a.flush_every, a.time_limit)
    if a.json:
        print(json.dumps(r, indent=2))
    else:
        _print(r)
    return 0


if __name__ == "__main__":
    sys.exit(main())
