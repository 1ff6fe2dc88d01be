"""A sweep with realism as a swept dimension (issue 24), run by the real driver and workers under
MuJoCo: the none level is today's trial, the nominal level carries the estimate's error, the same
seed gives the same result in a worker as in this process, and the report gains the Robustness
section with its figure and verdict."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from sweeputil import write_sweep

from epso.planners import plan
from epso.scenario import load_scenario
from sim.report.figures import SIZE_PX
from sim.sweep.executor import ExecutorOptions
from sim.sweep.expand import expand
from sim.sweep.runner import run_sweep
from sim.sweep.schema import load_sweep
from sim.sweep.store import read_trials
from sim.trial import run_settings, run_trial

SWEEP = """\
name: tiny-robustness
blocks:
  - name: levels
    scenarios: ["{scenario}"]
    planners: [mpso, epso-safe]
    seeds: 1
    dynamics: [mujoco]
    params: {planner.swarm_size: 20, trial.time_limit: 60}
    cases:
      - {realism.preset: none, realism.localisation: truth}
      - {realism.preset: nominal, realism.localisation: ekf}
"""
TIMINGS = ("wall_time_s", "planning_time_s", "setup_time_s", "versions")


def _same(d: dict) -> str:
    """A result dict without what may differ between two runs of one trial (timings, versions)."""
    return json.dumps({k: v for k, v in d.items() if k not in TIMINGS})


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The tiny realism sweep run once on two workers: (its store folder, the sweep file)."""
    tmp = tmp_path_factory.mktemp("robust")
    path = write_sweep(tmp, SWEEP)
    summary = run_sweep(expand(load_sweep(path)), tmp / "out", sweep_name="tiny-robustness",
                        options=ExecutorOptions(workers=2), progress=False)
    assert (summary.total, summary.stored, summary.errors) == (4, 4, 0)
    return tmp / "out", tmp / "tiny.yaml"


def test_realism_levels_in_a_sweep_are_todays_trial_and_the_estimated_one(store: tuple[Path, Path]) -> None:
    out, floor = store
    rows = {(t.spec["planner"], t.spec["params"]["realism.preset"]): t for t in read_trials(out)}
    assert len(rows) == 4
    scenario = load_scenario(floor)
    for (planner, preset), t in rows.items():
        p = plan(scenario, planner, 0, swarm_size=20)
        settings = run_settings(time_limit_s=60, realism=preset, localisation=t.spec["params"]["realism.localisation"])
        here = run_trial(scenario, planner, 0, settings=settings, plan=p).to_dict()
        assert _same(t.result) == _same(here), (planner, preset)  # one seed, one result, in any process
        if preset == "none":
            today = run_trial(scenario, planner, 0, settings=run_settings(time_limit_s=60), plan=p).to_dict()
            assert _same(t.result) == _same(today) and "realism" not in t.result["parameters"]
        else:
            assert t.result["parameters"]["realism"]["preset"] == "nominal"
            for r in t.result["robots"]:
                assert 0 < r["navigation"]["localisation_rms_m"] < 0.5


def test_the_report_of_a_realism_sweep_has_the_robustness_section(store: tuple[Path, Path]) -> None:
    from sim.report.write import write_report

    out, _ = store
    write_report(out)
    md = next(out.rglob("report.md")).read_text()
    section = md[md.index("## Robustness"):]
    section = section[:section.find("\n## ", 3) if "\n## " in section[3:] else None]
    rows = [line for line in section.splitlines() if line.startswith("| realism |")]
    assert {line.split("|")[2].strip() for line in rows} == {"none", "nominal"}
    assert {line.split("|")[3].strip() for line in rows} == {"mpso", "epso-safe"}
    assert "**Claim: the planner ranking survives realistic sensing.** Verdict: **" in section
    figure = next(line for line in section.splitlines() if line.startswith("![robustness]("))
    png = out / figure[len("![robustness]("):-1]
    im = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    assert (im.shape[1], im.shape[0]) == SIZE_PX
    packed = (im[::4, ::4] @ np.array([65536.0, 256.0, 1.0])).ravel()
    assert im.std() > 10 and len(np.unique(packed)) > 50  # drawn, not blank
