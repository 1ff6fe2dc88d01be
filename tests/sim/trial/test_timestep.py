"""The trial's MuJoCo step is a setting (issue 12 item 1): run_trial(timestep_s=...) and trial --timestep."""

from __future__ import annotations

import numpy as np
import pytest

from epso.errors import ParameterError
from epso.scenario import scenario_from_dict
from sim.cli import main
from sim.trial import run_settings, run_trial
from sim.trial.settings import TrialSettings

LINE = scenario_from_dict({"name": "line", "world": {"width": 12, "height": 6},
                           "robots": [{"name": "r1", "start": [2, 3], "goal": [9, 3]}]})
PATH = [np.array([[2.0, 3.0], [9.0, 3.0]])]


def test_timestep_setting_reaches_the_model_and_the_result():
    a = run_trial(LINE, "straight", 0, settings=run_settings(timestep_s=0.001), plan=PATH)
    b = run_trial(LINE, "straight", 0, settings=run_settings(timestep_s=0.004), plan=PATH)
    assert a.parameters["trial"]["timestep_s"] == 0.001 and b.parameters["trial"]["timestep_s"] == 0.004
    assert a.status == b.status == "success"
    assert a.sim_steps == pytest.approx(4 * b.sim_steps, abs=40)  # same sim time, four times the steps
    assert a.robots[0].time_to_goal_s == pytest.approx(b.robots[0].time_to_goal_s, rel=0.01)


def test_default_is_the_documented_step():
    r = run_trial(LINE, "straight", 0, settings=run_settings(time_limit_s=1.0), plan=PATH)
    assert r.parameters["trial"]["timestep_s"] == TrialSettings.timestep_s


@pytest.mark.parametrize("bad", [0.0, -0.001, 0.006, float("nan")])
def test_a_step_outside_the_stable_range_is_refused(bad):
    with pytest.raises(ParameterError, match="timestep_s"):
        run_trial(LINE, "straight", 0, settings=run_settings(timestep_s=bad), plan=PATH)


def test_cli_trial_timestep_over_the_limit_is_one_error_line(capsys):
    assert main(["trial", "thesis-env1", "--planner", "mpso", "--timestep", "0.01"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "timestep" in err[0]
