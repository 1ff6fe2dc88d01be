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

The measuring lives in sim.bench (also run by ``epso-sim bench``); this prints it.

Usage: python scripts/bench_recording.py [--scenario thesis-env1] [--planner epso] [--seed 1]
       [--repeats 7] [--dynamics mujoco|kinematic] [--keep-every 1] [--time-limit S] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys

from sim.bench import bench_recording as bench
from sim.recording import DEFAULT_FLUSH_EVERY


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
