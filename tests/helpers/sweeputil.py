"""Helpers for the sweep tests: a tiny two-robot floor and sweep files around it (fast trials)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

TINY_SCENARIO = """\
name: tiny
world: {width: 30, height: 20}
obstacles:
  - {kind: box, name: shelf, min: [13, 7], max: [17, 13]}
robots:
  - {name: r1, start: [3, 4], goal: [27, 16]}
  - {name: r2, start: [3, 16], goal: [27, 4]}
"""


# Eight robots down a 100 m floor: a MuJoCo trial that runs for seconds, for tests that must
# catch a trial in flight.
LONG_SCENARIO = "name: long\nworld: {width: 100, height: 20}\nobstacles: []\nrobots:\n" + "".join(
    f"  - {{name: r{i}, start: [3, {2 + 2.2 * i:.1f}], goal: [97, {2 + 2.2 * i:.1f}]}}\n" for i in range(8))


def write_sweep(tmp: Path, body: str, name: str = "sweep.yaml", scenario_text: str = TINY_SCENARIO) -> Path:
    """Write a scenario (the tiny one unless told) next to a sweep file whose text is ``body``
    ({scenario} is its path)."""
    scenario = tmp / "tiny.yaml"
    scenario.write_text(scenario_text)
    path = tmp / name
    path.write_text(body.replace("{scenario}", str(scenario)))
    return path


def block(planners: str = "[mpso]", seeds: int = 2, dynamics: str = "[kinematic]", extra: str = "") -> str:
    """A one-block sweep over the tiny floor (swarm of 20: plans in tens of milliseconds)."""
    return f"""\
name: tiny-sweep
blocks:
  - name: main
    scenarios: ["{{scenario}}"]
    planners: {planners}
    seeds: {seeds}
    dynamics: {dynamics}
    params: {{planner.swarm_size: 20, trial.time_limit: 60}}
{extra}"""


def env() -> dict[str, str]:
    """The environment for a CLI subprocess: this checkout first on the path, headless GL."""
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join([str(ROOT), e.get("PYTHONPATH", "")])
    e.setdefault("MUJOCO_GL", "egl")
    return e


def start_cli(*args: str, **kwargs) -> subprocess.Popen:
    """``python -m sim.cli ARGS`` in its own session (so a test can signal or kill the whole group)."""
    return subprocess.Popen([sys.executable, "-m", "sim.cli", *args], env=env(), cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, **kwargs)
