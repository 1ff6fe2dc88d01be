"""Model tests in the style of mujoco_menagerie: every scenario compiles and steps cleanly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from epso.scenario import builtin_scenarios
from sim.scene import MAX_TIMESTEP, build_scene
from sim.scene.robot import DIFFDRIVE_XML

SCENARIOS = sorted(builtin_scenarios())


def _step_randomly(model: mujoco.MjModel, data: mujoco.MjData, seconds: float, seed: int) -> None:
    """Step with wheel commands drawn uniformly inside ctrlrange, a new draw every 0.1 s."""
    rng = np.random.default_rng(seed)
    lo, hi = model.actuator_ctrlrange.T
    hold = max(1, round(0.1 / model.opt.timestep))
    for i in range(round(seconds / model.opt.timestep)):
        if i % hold == 0:
            data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data)


def _assert_clean(data: mujoco.MjData) -> None:
    for i, w in enumerate(data.warning):
        assert w.number == 0, f"MuJoCo warning {mujoco.mjtWarning(i).name} raised {w.number} time(s)"
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    assert np.isfinite(data.sensordata).all()


def test_there_are_scenarios_to_test() -> None:
    assert {"thesis-env1", "thesis-env2", "thesis-env3"} <= set(SCENARIOS)


def test_robot_mjcf_compiles_on_its_own() -> None:
    model = mujoco.MjModel.from_xml_path(str(DIFFDRIVE_XML))
    assert model.nu == 2 and model.njnt == 3
    assert mujoco.mj_getTotalmass(model) == pytest.approx(40.0)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("timestep", [0.002, MAX_TIMESTEP])
def test_scenario_compiles_and_steps_with_random_controls(name: str, timestep: float) -> None:
    scene = build_scene(name, timestep=timestep)
    model, data = scene.model, scene.make_data()
    assert model.opt.timestep == timestep
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert model.nu == 2 * len(scene.scenario.robots)
    assert (model.actuator_forcelimited == 1).all() and (model.actuator_ctrllimited == 1).all()
    _step_randomly(model, data, 2.0, seed=0)
    _assert_clean(data)
    # the robots stay upright on the floor
    z = data.qpos[scene.index.qpos_adr + 2]
    np.testing.assert_allclose(z, scene.index.geometry.wheel_radius, atol=0.01)
