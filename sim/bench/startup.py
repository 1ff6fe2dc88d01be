"""Issue 27 item 1: a fresh ``epso-sim trial thesis-env1 --planner epso --seed 0`` in CPU seconds.

Each run is a new interpreter (kernels cached, as after the first run of an install), timed by
the children's rusage; the baseline is run in the same bench: ``python -c "import mujoco"``,
the least any MuJoCo trial can cost. The planning share is the trial's own planning plus map
set-up over its wall time (result.json), the figure the issue sets at <= 10 %.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from sim.bench.common import Tick, tick_once
from sim.bench.figures import Figure, figure
from sim.bench.speed import child_seconds

FRESH_TRIAL = ("-m", "sim.cli", "trial", "thesis-env1", "--planner", "epso", "--seed", "0")
FRESH_GOAL_S = 1.2
PLANNING_SHARE_GOAL = 0.10


def fresh_trial(runs: int) -> dict[str, Any]:
    """Median CPU seconds of ``runs`` fresh trial processes and each one's planning share of wall time."""
    cpus, shares = [], []
    for _ in range(runs):
        with tempfile.TemporaryDirectory(prefix="bench-fresh-") as out:
            cpus.append(child_seconds((*FRESH_TRIAL, "--out", out), 1, check=False))
            r = json.loads((Path(out) / "result.json").read_text())
            shares.append((r["planning_time_s"] + r.get("setup_time_s", 0.0)) / r["wall_time_s"])
    return {"cpu_s": statistics.median(cpus), "cpu_rounds": cpus, "planning_share": statistics.median(shares),
            "planning_share_rounds": shares}


def bench_startup(runs: int, tick: Tick | None = None, warm: bool = True) -> dict[str, Any]:
    """The fresh trial and its same-run baselines (bare python, python importing mujoco); ``warm`` first runs
    a 1-s trial so the timed ones find what a second run of an install finds (the map field on disk)."""
    if warm:
        subprocess.run([sys.executable, *FRESH_TRIAL, "--time-limit", "1"], capture_output=True, check=False)
    tick_once(tick)
    out = {"runs": runs, "trial": fresh_trial(runs)}
    tick_once(tick)
    out["python_pass_cpu_s"] = child_seconds(("-c", "pass"), runs)
    out["import_mujoco_cpu_s"] = child_seconds(("-c", "import mujoco"), runs)
    return out


def startup_figures(st: dict[str, Any]) -> list[Figure]:
    """Fresh trial CPU (<= 1.2 s), the same against `import mujoco`, and the planning share (<= 10 %)."""
    cpu = st["trial"]["cpu_s"]
    return [
        figure("fresh trial (CPU)", cpu, "s", 1.0, "1 s (goal in seconds)", at_most=FRESH_GOAL_S),
        figure("fresh trial vs import mujoco", cpu, "s", st["import_mujoco_cpu_s"], "python -c 'import mujoco'"),
        figure("import mujoco vs bare python", st["import_mujoco_cpu_s"], "s", st["python_pass_cpu_s"],
               "python -c pass"),
        figure("planning+set-up of trial wall", st["trial"]["planning_share"], "share", 1.0, "the trial's wall",
               at_most=PLANNING_SHARE_GOAL),
    ]
