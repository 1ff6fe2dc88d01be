"""Yield in a 1.5 m corridor with a 2.5 m passing bay behind the yielder (issue 23 item 13), via the CLI.

The reverse-out asked for room 2 m ahead before stepping aside, which a bay narrower than
2 m + 2r never gives, so robot-b backed past the bay to the dead end and both ended stuck.

L- and T-shaped corridors (tests/data/corridor-l-*.yaml, corridor-t-*.yaml): the T with a
bay south of it is solved now and was stuck under the numpy yield before the compiled kernel
(089b81b). Two are still stuck, exactly as under that numpy code (same places to 0.01 m, so
no regression of the kernel, a limit of the yield rule): in an L the robots meet at the
corner, where neither can reverse straight out (robot-b's heading is turned by the corner),
and a T's side stem is not taken as a passing place. Those are strict xfails: a fix turns
them into failures to be promoted.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.mark.parametrize("scen,dynamics", [("corridor-bay-east.yaml", "kinematic"),
                                           ("corridor-bay-east-south.yaml", "kinematic"),
                                           ("corridor-bay-east.yaml", "mujoco"),
                                           ("corridor-t-bay-south.yaml", "kinematic")])
def test_yielder_backs_into_the_bay_behind_it(scen: str, dynamics: str, tmp_path: Path) -> None:
    """Both robots swap ends: robot-b reverses into the bay (north or south) and lets robot-a pass."""
    r = subprocess.run([sys.executable, "-m", "sim.cli", "trial", str(DATA / scen), "--planner", "epso-safe",
                        "--avoidance", "yield", "--dynamics", dynamics, "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-600:] + r.stderr[-600:]
    assert "stuck" not in r.stdout
    assert (tmp_path / "result.json").exists()


STILL_STUCK = "both robots end stuck, as under the numpy yield before the compiled kernel (089b81b)"


@pytest.mark.parametrize("scen", [
    pytest.param("corridor-l-bay-outer.yaml", marks=pytest.mark.xfail(strict=True, reason=STILL_STUCK)),
    pytest.param("corridor-l-bay-inner.yaml", marks=pytest.mark.xfail(strict=True, reason=STILL_STUCK)),
    pytest.param("corridor-t-stem.yaml", marks=pytest.mark.xfail(strict=True, reason=STILL_STUCK)),
])  # fmt: skip
def test_l_and_t_corridors_known_stuck(scen: str, tmp_path: Path) -> None:
    """An L with a bay on either side of its far leg, and a T whose stem is the only passing place."""
    r = subprocess.run([sys.executable, "-m", "sim.cli", "trial", str(DATA / scen), "--planner", "epso-safe",
                        "--avoidance", "yield", "--dynamics", "kinematic", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stdout[-600:] + r.stderr[-600:]
    assert "stuck" not in r.stdout
