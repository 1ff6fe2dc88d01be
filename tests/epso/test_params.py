"""One parameter system: every settings dataclass (planner, family, trial side) is declared with
epso.params.param and validated by epso.params.with_overrides with one wording."""

from __future__ import annotations

import dataclasses

import pytest

from epso.coordination.priority import CoordinationParams
from epso.errors import ParameterError
from epso.generate import FAMILIES, make_config
from epso.params import describe_param, with_overrides
from epso.planners import PLANNERS
from sim.avoidance import AvoidanceParams
from sim.avoidance.orca_solver import OrcaParams
from sim.control import PursuitParams, TimingParams
from sim.trial.settings import TrialSettings, check_settings, check_trial_param

TRIAL_SIDE = (TrialSettings, PursuitParams, TimingParams, OrcaParams, AvoidanceParams, CoordinationParams)
SET_BY_THE_TRIAL = {("AvoidanceParams", "mode")}
"""Fields a user does not override: the trial sets the avoidance mode from TrialSettings.avoidance."""


FAMILY_CONFIGS = tuple(f.config_type for _n, f in FAMILIES.items())


@pytest.mark.parametrize("cls", TRIAL_SIDE + FAMILY_CONFIGS, ids=lambda c: c.__name__)
def test_every_field_is_declared_with_param(cls: type) -> None:
    undeclared = [f.name for f in dataclasses.fields(cls)
                  if "range" not in f.metadata and (cls.__name__, f.name) not in SET_BY_THE_TRIAL]
    assert not undeclared, f"{cls.__name__}: fields without epso.params.param: {undeclared}"
    for f in dataclasses.fields(cls):  # every declared default is inside its own bounds
        if "range" in f.metadata and f.metadata["choices"] == () and getattr(cls(), f.name) is not None:
            with_overrides(cls(), {f.name: getattr(cls(), f.name)})


def test_planners_families_and_trial_settings_share_one_wording() -> None:
    errors = []
    for call in (lambda: with_overrides(PLANNERS.get("mpso").default_config(), {"swarm_size": 0}, "planner."),
                 lambda: make_config("warehouse", {"robots": 0}),
                 lambda: check_trial_param("control_rate_hz", 0, "trial.control_rate_hz"),
                 lambda: with_overrides(PursuitParams(), {"max_speed": 0}, "pursuit.")):
        with pytest.raises(ParameterError) as info:
            call()
        errors.append(str(info.value))
    assert errors == ["planner.swarm_size: must be between 1 and 10000 (got 0)",
                      "warehouse: robots: must be between 1 and 16 (got 0)",
                      "trial.control_rate_hz: must be between 1 and 500 (got 0)",
                      "pursuit.max_speed: must be between 0.05 and 10 (got 0)"]


def test_trial_settings_take_registry_choices_and_none() -> None:
    s = check_settings(dynamics="kinematic", avoidance="none", time_limit_s=None, stuck_time_s=3)
    assert (s.dynamics, s.avoidance, s.time_limit_s, s.stuck_time_s) == ("kinematic", "none", None, 3.0)
    with pytest.raises(ParameterError, match=r"^dynamics: must be one of mujoco, kinematic.* \(got 'rigid'\)$"):
        check_settings(dynamics="rigid")
    with pytest.raises(ParameterError, match=r"^time_limit_s: must be a number \(got 'soon'\)$"):
        check_settings(time_limit_s="soon")
    with pytest.raises(ParameterError, match=r"^trial\.speed: unknown parameter \(use planner\.K or trial\.K"):
        check_trial_param("speed", 1.0, "trial.speed")


def test_describe_param_lists_bounds_and_choices() -> None:
    fields = {f.name: f for f in dataclasses.fields(TrialSettings)}
    assert describe_param(fields["control_rate_hz"]) == "1..500"
    assert describe_param(fields["dynamics"]).startswith("one of mujoco|kinematic")
    assert fields["stuck_time_s"].metadata["help"]
