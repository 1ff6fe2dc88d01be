"""The MuJoCo backend reproduces its recorded ticks (tests/data/backend_ticks.npz,
scripts/fixtures/record_backend_ticks.py).

Each case replays the recorded wheel commands on a fresh backend of the same scene and checks
every kept observation (poses and speeds within 1e-12 m, m/s and rad: they pass through atan2 /
cos / sin, which numba and numpy may round differently by an ulp; free joints and rays exactly),
the near/far decision, the touch flags and times fed to the monitor and the touches that began
(exactly), the first ticks' power rows (exactly), the energy (1e-12 relative) and the warning.

Once two robots touch (the head-on swap without avoidance pushes for seconds), MuJoCo's contact
solver is where a dependency version moves numbers: mujoco 4.2.0 / numpy 2.4.6 moved that case's
poses by 4.7e-7, free joints by 2.4e-7 and rays by 1.3e-6 after the first robot contact (and by
nothing before it; no other case moved at all). Observations after a robot-robot touch began are
held to AFTER_PUSH_TOL instead (about 8x what that version change moved); everything before it,
and every case without such a touch, keeps the tight tolerances.
"""

from __future__ import annotations

from pathlib import Path

import golden_results as gr
import numpy as np
import pytest

from epso.scenario import load_scenario, scenario_from_dict
from sim.backends import StaticField
from sim.backends.base import ROBOT
from sim.backends.mujoco import MujocoBackend
from sim.scene import build_scene
from sim.trial.metrics import TouchCounter

FIXTURE = Path(__file__).resolve().parents[2] / "data" / "backend_ticks.npz"
SCENARIOS = {"case-head-on-swap": gr.SWAP, "case-x-crossing": gr.CROSS, "case-wall-drive": gr.WALL, "case-nan": gr.EASY}
TOL = 1e-12
AFTER_PUSH_TOL = 1e-5
"""m, rad, m/s: allowed after the first robot-robot touch (measured drift across versions: 1.3e-6)."""
POSE_EVERY, RAY_EVERY = 2, 5
DATA = np.load(FIXTURE)
FIXTURE_TIMESTEP = float(DATA["timestep"]) if "timestep" in DATA.files else 0.002
"""The MuJoCo step the fixture was recorded at (the default then; files before the key: 2 ms)."""


def _scenario(case: str):
    for prefix, spec in SCENARIOS.items():
        if case.startswith(prefix):
            return scenario_from_dict(spec)
    return load_scenario(case.split("-")[0] + "-" + case.split("-")[1])


def replay(case: str) -> dict[str, list]:
    """Drive a fresh backend with the case's recorded wheel commands; what it observed and fed."""
    scenario = _scenario(case)
    scene = build_scene(scenario, timestep=FIXTURE_TIMESTEP)
    substeps = max(1, int(round(1.0 / (25.0 * scene.model.opt.timestep))))
    b = MujocoBackend(scene, StaticField(scenario), substeps)
    counter = TouchCounter(b.n_robots, 2, release_s=0.1)
    out: dict[str, list] = {k: [] for k in ("obs", "near", "began", "touch_t", "touch_flags", "warning")}

    def touch(flags: np.ndarray, t: float) -> np.ndarray:
        out["touch_t"].append(t)
        out["touch_flags"].append(flags.copy())
        return counter.update(flags, t)

    wheels = DATA[f"{case}/wheels"]
    for k in range(len(wheels) + 1):
        out["obs"].append(b.observe())
        out["warning"].append(b.warning() or "")
        if k == len(wheels):
            break
        began = b.advance(wheels[k].copy(), touch)
        out["near"].append(began is not None)
        out["began"].append(np.zeros((b.n_robots, 2), bool) if began is None else began)
        if k + 1 == len(DATA[f"{case}/power"]) // substeps:
            out["power"] = [b.power[: (k + 1) * substeps].copy()]
    out["energy"] = [b.energy()]
    return out


def first_push(began: np.ndarray) -> int:
    """The tick at which the first robot-robot touch began (len(began) if none did)."""
    robot = np.asarray(began)[..., ROBOT].any(axis=-1)
    return int(np.argmax(robot)) if robot.any() else len(robot)


def test_only_the_pushing_case_gets_the_looser_tolerance() -> None:
    pushing = [str(c) for c in DATA["cases"] if first_push(DATA[f"{c}/began"]) < len(DATA[f"{c}/began"])]
    assert pushing == ["case-head-on-swap-none"]


@pytest.mark.parametrize("case", [str(c) for c in DATA["cases"]])
def test_backend_replays_recorded_ticks(case: str) -> None:
    got = replay(case)
    rec = {k.split("/", 1)[1]: DATA[k] for k in DATA.files if k.startswith(case + "/")}
    obs = got["obs"]
    push = first_push(rec["began"])
    for every, key, tol in ((POSE_EVERY, "pose", TOL), (POSE_EVERY, "speed", TOL), (RAY_EVERY, "qpos", 0.0),
                            (RAY_EVERY, "rays", 0.0)):
        values = np.array([getattr(o, key) for o in obs[::every]])
        before = (np.arange(len(values)) * every) <= push  # observation k is taken before tick k's step
        diff = np.abs(values - rec[key])
        assert np.all(np.nan_to_num(diff[before]) <= tol), key
        assert np.all(np.nan_to_num(diff[~before]) <= AFTER_PUSH_TOL), key
        assert np.array_equal(np.isnan(values), np.isnan(rec[key])), key
    assert got["near"] == rec["near"].tolist()
    assert np.array_equal(np.array(got["began"]), rec["began"])
    touched = rec["touch_flags"].any(axis=(1, 2))  # calls with all-false flags may be skipped (base.TouchFn)
    got_flags = np.array(got["touch_flags"], bool).reshape(-1, *rec["touch_flags"].shape[1:])
    got_touched = got_flags.any(axis=(1, 2))
    assert np.array_equal(np.array(got["touch_t"], float)[got_touched], rec["touch_t"][touched])
    assert np.array_equal(got_flags[got_touched], rec["touch_flags"][touched])
    assert np.array_equal(got["power"][0], rec["power"], equal_nan=True)
    energy_tol = TOL if push >= len(rec["began"]) else AFTER_PUSH_TOL
    assert np.allclose(got["energy"][0], rec["energy"], rtol=energy_tol, atol=0, equal_nan=True)
    assert got["warning"] == rec["warning"].tolist()


def test_fixture_covers_contacts_and_warnings() -> None:
    """The recorded cases exercise the near path, both touch kinds and a MuJoCo warning."""
    flags = [DATA[f"{c}/touch_flags"] for c in DATA["cases"]]
    assert any(f[..., 0].any() for f in flags) and any(f[..., 1].any() for f in flags)
    assert any(w.startswith("MuJoCo warning") for w in DATA["case-nan-mujoco/warning"])
