"""The first trial after install (issue 23 item 14): numba's kernel compile is not the trial's
wall time. With an empty NUMBA_CACHE_DIR the CLI compiles every per-tick kernel; it says how long
that took, and ``wall_time_s`` leaves it out (it was 36.66 s of compile in a 2 s trial)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.slow
def test_compile_time_is_reported_apart_from_wall_time(tmp_path: Path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "sim.cli", "trial", "corridor-bay", "--planner", "mpso",
                           "--dynamics", "kinematic", "--time-limit", "2", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode in (0, 1), proc.stderr
    said = re.search(r"note: ([\d.]+) s of numba kernel compile/load, left out of wall_time_s", proc.stderr)
    assert said, proc.stderr
    compile_s = float(said.group(1))
    wall = json.loads((out / "result.json").read_text())["wall_time_s"]
    assert compile_s > 1.0 and 0 < wall < compile_s, (compile_s, wall)  # the compile is not in the trial's wall
