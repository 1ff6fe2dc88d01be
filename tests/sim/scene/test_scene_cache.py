"""sim.scene.cache: a trial's kept scene is byte for byte a fresh build, and each trial edits its own model."""

from __future__ import annotations

import json

import mujoco
import numpy as np

from epso.planners import plan
from epso.scenario.model import load_scenario
from sim.scene.build import build_scene
from sim.scene.cache import clear_scenes, trial_scene
from sim.trial import run_settings, run_trial

TIMINGS = ("wall_time_s", "planning_time_s", "setup_time_s")


def _stepped(model: mujoco.MjModel, steps: int = 300) -> np.ndarray:
    """qpos after driving every actuator at a fixed command for ``steps`` steps."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    data.ctrl[:] = np.linspace(-4.0, 6.0, model.nu)
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return data.qpos.copy()


def test_a_kept_scene_steps_exactly_as_a_fresh_build_and_its_model_is_the_trials_own() -> None:
    clear_scenes()
    sc = load_scenario("thesis-env1")
    fresh = build_scene(sc)
    first = trial_scene(sc)
    first.model.geom_friction[:] = 0.01  # a trial editing its model (as sim.realism's variation does)
    first.model.opt.timestep = 0.001
    second = trial_scene(sc)
    assert second.model is not first.model and second.index is first.index  # the model copied, the index shared
    assert second.model.opt.timestep == fresh.model.opt.timestep == 0.004
    assert np.array_equal(second.model.geom_friction, fresh.model.geom_friction)
    assert second.model.nbody == fresh.model.nbody and second.model.nsensordata == fresh.model.nsensordata
    assert np.array_equal(_stepped(second.model), _stepped(fresh.model))  # the same bytes, the same physics
    assert trial_scene(sc, timestep=0.002).model.opt.timestep == 0.002  # options are part of the key


def test_a_scenario_loaded_anew_builds_anew() -> None:
    clear_scenes()
    a, b = load_scenario("thesis-env2"), load_scenario("thesis-env2")  # equal, not the same object
    sa, sb = trial_scene(a), trial_scene(b)
    assert sa.index is not sb.index and sb.scenario is b


def _same(result) -> str:
    d = result.to_dict()
    for k in TIMINGS:
        d.pop(k)
    return json.dumps(d)


def test_trials_on_a_kept_scene_give_a_fresh_builds_results() -> None:
    sc = load_scenario("thesis-env2")
    p = plan(sc, "mpso", 1)
    for dynamics in ("mujoco", "kinematic"):
        settings = run_settings(dynamics=dynamics, time_limit_s=15)
        clear_scenes()
        fresh = _same(run_trial(sc, "mpso", 1, settings=settings, plan=p))
        kept = [_same(run_trial(sc, "mpso", 1, settings=settings, plan=p)) for _ in range(2)]
        assert kept == [fresh, fresh]
        assert json.loads(fresh)["sim_steps"] >= 375  # 15 s driven (ticks of 40 ms, or 4 ms steps)
