"""Yield in a 1.5 m corridor with a 2.5 m passing bay behind the yielder (issue 23 item 13), via the CLI.

The reverse-out asked for room 2 m ahead before stepping aside, which a bay narrower than
2 m + 2r never gives, so robot-b backed past the bay to the dead end and both ended stuck.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.mark.parametrize("scen,dynamics", [("corridor-bay-east.yaml", "kinematic"),
                                           ("corridor-bay-east-south.yaml", "kinematic"),
                                           ("corridor-bay-east.yaml", "mujoco")])
def test_yielder_backs_into_the_bay_behind_it(scen: str, dynamics: str, tmp_path: Path) -> None:
    """Both robots swap ends: robot-b reverses into the bay (north or south) and lets robot-a pass."""
    r = subprocess.run([sys.executable, "-m", "sim.cli", "trial", str(DATA / scen), "--planner", "epso-safe",
                        "--avoidance", "yield", "--dynamics", dynamics, "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-600:] + r.stderr[-600:]
    assert "stuck" not in r.stdout
    assert (tmp_path / "result.json").exists()
