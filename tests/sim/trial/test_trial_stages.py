"""The trial loop's extension points: an avoidance mode and a physics backend added from a test
file (no package edit), run through the CLI's entry point; observers reach the backend's MuJoCo data."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from epso.scenario import scenario_from_dict
from sim.avoidance import AvoidanceMode, avoidance_names, register_avoidance
from sim.avoidance.registry import MODES
from sim.backends import backend_names, register_backend
from sim.backends.kinematic import KinematicBackend
from sim.backends.registry import BACKENDS
from sim.cli import main
from sim.trial import run_settings, run_trial
from sim.trial.observer import TrialObserver

OPEN = {
    "name": "open",
    "world": {"width": 20, "height": 10},
    "robots": [{"name": "r1", "start": [3, 5], "goal": [15, 5], "heading_deg": 0}],
}
LINE = [np.array([[3.0, 5.0], [15.0, 5.0]])]


class HalfSpeed(AvoidanceMode):
    """Toy mode: every robot drives at half the tracker's speed, whatever it sees."""

    def step(self, state, distances, poses, v, omega, dt, done):  # noqa: ANN001, ANN201
        return 0.5 * v, 0.5 * omega, state


class SlowTwin(KinematicBackend):
    """Toy backend: the kinematic twin whose wheels turn at half the commanded rate."""

    def advance(self, wheels, touch, clearance=None):  # noqa: ANN001, ANN201
        return super().advance(0.5 * wheels, touch, clearance)


@pytest.fixture(autouse=True, scope="module")
def toy_entries():
    """The toy mode and backend registered for this module's tests only: the registries are the
    process's, and other tests check the registered names (one wording lists them all)."""
    register_avoidance("test-half-speed")(HalfSpeed)
    register_backend("test-slow-twin")(SlowTwin)
    yield
    MODES.remove("test-half-speed")
    BACKENDS.remove("test-slow-twin")


def test_registered_mode_and_backend_are_listed():
    assert avoidance_names()[:3] == ("yield", "thesis", "none") and "test-half-speed" in avoidance_names()
    assert backend_names()[:2] == ("mujoco", "kinematic") and "test-slow-twin" in backend_names()


def test_cli_trial_runs_a_mode_registered_in_this_file(tmp_path, capsys):
    scenario = tmp_path / "open.yaml"
    scenario.write_text(yaml.safe_dump(OPEN))
    times = {}
    for mode in ("none", "test-half-speed"):
        out = tmp_path / mode
        code = main(["trial", str(scenario), "--planner", "mpso", "--dynamics", "kinematic",
                     "--avoidance", mode, "--out", str(out)])
        assert code == 0, capsys.readouterr().err
        d = json.loads((out / "result.json").read_text())
        assert d["status"] == "success" and d["parameters"]["avoidance"]["mode"] == mode
        times[mode] = d["robots"][0]["time_to_goal_s"]
    # half the speed on a 12 m straight: close to twice the time (the ramps are a small part)
    assert 1.7 < times["test-half-speed"] / times["none"] < 2.1


def test_cli_trial_refuses_an_unregistered_mode_before_work(tmp_path, capsys):
    scenario = tmp_path / "open.yaml"
    scenario.write_text(yaml.safe_dump(OPEN))
    assert main(["trial", str(scenario), "--planner", "mpso", "--avoidance", "polite", "--out",
                 str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "test-half-speed" in err and "yield" in err
    assert not (tmp_path / "o" / "result.json").exists()


def test_a_backend_registered_in_this_file_runs_the_same_loop():
    s = scenario_from_dict(OPEN)
    twin = run_trial(s, "line", 0, settings=run_settings(dynamics="kinematic", avoidance="none"), plan=LINE)
    slow = run_trial(s, "line", 0, settings=run_settings(dynamics="test-slow-twin", avoidance="none"), plan=LINE)
    assert twin.status == slow.status == "success" and slow.dynamics == "test-slow-twin"
    ratio = slow.robots[0].time_to_goal_s / twin.robots[0].time_to_goal_s
    assert 1.6 < ratio < 2.2


class Attached(TrialObserver):
    """An observer that checks, every step, that the backend's MuJoCo data holds the observed poses."""

    def __init__(self) -> None:
        self.backend = None
        self.checked = 0
        self.max_err = 0.0

    def on_start(self, scenario, plans, parameters):  # noqa: ANN001, ANN201
        pass

    def on_attach(self, backend):  # noqa: ANN001, ANN201
        self.backend = backend

    def on_step(self, step, sim_time, positions, quaternions, metrics):  # noqa: ANN001, ANN201
        b = self.backend
        ix = np.array([b.model.jnt_qposadr[j] for j in range(b.model.njnt) if b.model.jnt_type[j] == 0])
        self.max_err = max(self.max_err, float(np.abs(b.data.qpos[ix[:, None] + np.arange(3)] - positions).max()))
        self.checked += 1

    def on_rays(self, step, sim_time, origins, directions, distances):  # noqa: ANN001, ANN201
        pass

    def on_event(self, step, sim_time, text, level="INFO"):  # noqa: ANN001, ANN201
        pass

    def on_finish(self, result):  # noqa: ANN001, ANN201
        pass


@pytest.mark.parametrize("dynamics", ["mujoco", "kinematic"])
def test_observer_on_attach_reaches_the_backends_mujoco_data(dynamics):
    obs = Attached()
    r = run_trial(scenario_from_dict(OPEN), "line", 0, settings=run_settings(dynamics=dynamics, time_limit_s=4.0),
                  plan=LINE, observer=obs)
    assert obs.backend is not None and obs.backend.name == dynamics
    assert obs.checked == len(r.trajectory) > 50
    assert obs.max_err == 0.0
