"""µs per pursuit_step call: the numpy tracker (from git) against the compiled one, on the same inputs.

    python scripts/tools/bench_pursuit.py [--old REV] [--ticks 400] [--repeat 5] [--compile]

Records the tracker's inputs on crossing-16 (straight paths, yield avoidance, the kinematic
twin: the inputs are what matter) with scripts/fixtures/record_pursuit_ticks.py's recorder, then times
both implementations in this process on the first 1, 3 and 16 robots of the same ticks
(median of every call, the two interleaved). ``--old`` is the commit whose sim/control/pursuit.py is
the numpy tracker (default: the newest such commit). ``--compile`` also times, in fresh
processes with an empty and then a filled numba cache, the import plus the first tick.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts" / "fixtures"))
sys.path.insert(0, str(ROOT))

import record_pursuit_ticks as rec  # noqa: E402

import sim.control.pursuit as new  # noqa: E402


def numpy_rev() -> str:
    """The newest commit whose sim/control/pursuit.py is the numpy tracker (no compiled kernel)."""
    revs = subprocess.run(["git", "log", "--format=%H", "--", "sim/control/pursuit.py"], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout.split()
    for rev in revs:
        if "pursuit_kernel" not in _source(rev):
            return rev
    raise SystemExit("error: --old: no commit with the numpy tracker")


def _source(rev: str) -> str:
    return subprocess.run(["git", "show", f"{rev}:sim/control/pursuit.py"], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout


def load_old(rev: str) -> types.ModuleType:
    """sim/control/pursuit.py of ``rev`` as a module of its own."""
    mod = types.ModuleType("old_controller")
    sys.modules[mod.__name__] = mod  # dataclasses look their module up
    exec(compile(_source(rev), f"{rev[:8]}:sim/control/pursuit.py", "exec"), mod.__dict__)  # noqa: S102
    return mod


def record(n_ticks: int) -> tuple[list[np.ndarray], list[dict[str, Any]]]:
    """crossing-16's raw paths and ``n_ticks`` evenly spaced recorded calls."""
    from epso.scenario import load_scenario
    from sim.trial import run_settings, run_trial

    r = rec.Recorder()
    r.install()
    s = load_scenario("crossing-16")
    paths = [np.array([x.start, x.goal], float) for x in s.robots]
    run_trial(s, "straight", 0, settings=run_settings(dynamics="kinematic", time_limit_s=90.0), plan=paths)
    keep = np.linspace(0, len(r.calls) - 1, min(n_ticks, len(r.calls))).astype(int)
    return paths, [r.calls[i] for i in keep]


def time_both(old: types.ModuleType, paths: list, calls: list, n: int, repeat: int) -> tuple[float, float]:
    """Median µs per call of the old and the new pursuit_step on the first ``n`` robots."""
    ps_old, ps_new = old.pack_paths(paths[:n]), new.pack_paths(paths[:n])
    params = new.PursuitParams()
    args = []
    for c in calls:
        st = (c["progress0"][:n].copy(), c["rotating0"][:n].copy(), c["arrived0"][:n].copy(), c["v_cmd0"][:n].copy())
        args.append((st, c["pose"][:n].copy(), c["speed"][:n].copy(), c["dt"], c["offset"][:n].copy()))
    t_old, t_new = [], []
    clock = time.perf_counter_ns
    for _ in range(repeat):
        for st, pose, speed, dt, off in args:
            s_old, s_new = old.ControllerState(*st), new.ControllerState(*st)
            t0 = clock()
            old.pursuit_step(params, ps_old, s_old, pose, speed, dt, off)
            t1 = clock()
            new.pursuit_step(params, ps_new, s_new, pose, speed, dt, off)
            t2 = clock()
            t_old.append(t1 - t0)
            t_new.append(t2 - t1)
    return float(np.median(t_old)) / 1e3, float(np.median(t_new)) / 1e3


FIRST_TICK = """
import time; t0 = time.perf_counter()
import numpy as np
import sim.control.pursuit as c
t1 = time.perf_counter()
ps = c.pack_paths([np.array([[0, 0], [10, 0.0]])])
c.pursuit_step(c.PursuitParams(), ps, c.initial_state(ps), np.zeros((1, 3)), np.zeros(1), 0.04, np.zeros(1))
t2 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f}")
"""


def compile_cost() -> list[tuple[str, float, float]]:
    """(label, import s, first tick s) in fresh processes: an empty numba cache, then the filled one."""
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT)}
        for label in ("cold (empty cache)", "warm (cache filled)"):
            res = subprocess.run([sys.executable, "-c", FIRST_TICK], env=env, check=True, capture_output=True,
                                 text=True, cwd=ROOT).stdout.split()
            out.append((label, float(res[0]), float(res[1])))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", default=None, help="commit with the numpy tracker (default: the newest)")
    ap.add_argument("--ticks", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--compile", action="store_true", help="also time the first tick with a cold and a warm cache")
    args = ap.parse_args(argv)
    rev = args.old or numpy_rev()
    old = load_old(rev)
    paths, calls = record(args.ticks)
    print(f"numpy tracker from {rev[:10]}; {len(calls)} crossing-16 ticks x {args.repeat}")
    print("robots  numpy µs/call  compiled µs/call  speed-up")
    for n in (1, 3, 16):
        a, b = time_both(old, paths, calls, n, args.repeat)
        print(f"{n:6d}  {a:13.1f}  {b:16.1f}  {a / b:7.1f}x")
    if args.compile:
        for label, imp, first in compile_cost():
            print(f"{label}: import sim.control.pursuit {imp:.3f} s, first tick {first:.3f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
