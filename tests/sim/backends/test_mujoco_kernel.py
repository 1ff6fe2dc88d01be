"""sim.backends.mujoco_kernel: the probed struct views, the contact view and the compiled substep loop.

Real MuJoCo throughout: the kernel's substeps against the same substeps through the Python
bindings (bit for bit), its contact view against ``data.contact``, and a fresh process that
loads the cached kernels (as sweep workers do) against this one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from epso.scenario import scenario_from_dict
from sim.backends.mujoco_kernel import StepViews, probe_int, substeps_far, substeps_near
from sim.scene import GEOM_SHELF, GEOM_WALL, build_scene

ROOT = Path(__file__).resolve().parents[3]
WALL = {  # one robot driving into the world's wall: contacts with the floor, then the wall
    "name": "wall", "world": {"width": 6, "height": 5},
    "robots": [{"name": "r1", "start": [3.5, 2.5], "goal": [4.6, 2.5], "heading_deg": 0}],
}
SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def _scene():
    scene = build_scene(scenario_from_dict(WALL))
    return scene, scene.make_data()


def test_probe_finds_disableflags_and_ncon() -> None:
    scene, d = _scene()
    v = StepViews.of(scene.model, d)
    flags = int(scene.model.opt.disableflags)
    v.disableflags[0] = flags | SENSOR_OFF
    assert scene.model.opt.disableflags == flags | SENSOR_OFF
    v.disableflags[0] = flags
    assert scene.model.opt.disableflags == flags
    mujoco.mj_step(scene.model, d)
    assert d.ncon > 0 and v.ncon[0] == d.ncon


def test_probe_refuses_a_field_it_cannot_find() -> None:
    """An accessor that writes no memory near ``start`` (here a Python attribute) is refused."""
    scene, d = _scene()

    class Box:
        value = 0

    with pytest.raises(RuntimeError, match="words followed the probe values"):
        probe_int(d.warning.number.ctypes.data, lambda: Box.value, lambda x: setattr(Box, "value", x))


def _python_substeps(m, d, flags: int, n: int, power: np.ndarray) -> None:
    """Today's loop through the bindings: sensors on the last substep only, power per substep."""
    for k in range(n):
        m.opt.disableflags = flags if k == n - 1 else flags | SENSOR_OFF
        mujoco.mj_step(m, d)
        np.multiply(d.actuator_force, d.actuator_velocity, out=power[k])


def test_kernel_matches_the_bindings_and_reads_contacts() -> None:
    scene, d = _scene()
    ref = scene.make_data()
    m, ix = scene.model, scene.index
    for data in (d, ref):
        ix.set_wheel_speeds(data, np.array([[8.0, 8.0]]))
    v = StepViews.of(m, d)
    flags, n = int(m.opt.disableflags), 20
    geom_static = (ix.geom_kind == GEOM_SHELF) | (ix.geom_kind == GEOM_WALL)
    touching, touched = np.zeros((n, 1, 2), bool), np.zeros(n, bool)
    hit_wall = False
    for _ in range(60):  # 2.4 s at full speed: into the wall face 1.5 m ahead
        got, want = np.zeros((n, m.nu)), np.zeros((n, m.nu))
        substeps_near(v.model, v.data, v.disableflags, flags, flags | SENSOR_OFF, v.force, v.velocity, got, 0, n,
                      v.ncon, v.contacts, v.geom_col, ix.geom_robot, geom_static, touching, touched)
        _python_substeps(m, ref, flags, n, want)
        assert np.array_equal(got, want) and np.array_equal(d.qpos, ref.qpos)
        assert np.array_equal(d.sensordata, ref.sensordata) and m.opt.disableflags == flags
        assert np.array_equal(v.contacts[: d.ncon, v.geom_col : v.geom_col + 2], d.contact.geom)
        hit_wall |= bool(touched.any())
    assert hit_wall and touching[-1, 0, 0]
    got = np.zeros((n, m.nu))
    substeps_far(v.model, v.data, v.disableflags, flags, flags | SENSOR_OFF, v.force, v.velocity, got, 0, n)
    _python_substeps(m, ref, flags, n, want)
    assert np.array_equal(got, want) and np.array_equal(d.qpos, ref.qpos)


def stepped() -> dict[str, list]:
    """Ten ticks of 20 compiled substeps from a fixed start: the final qpos and the last power rows."""
    scene, d = _scene()
    scene.index.set_wheel_speeds(d, np.array([[5.0, 6.0]]))
    v = StepViews.of(scene.model, d)
    flags = int(scene.model.opt.disableflags)
    power = np.zeros((20, scene.model.nu))
    for _ in range(10):
        substeps_far(v.model, v.data, v.disableflags, flags, flags | SENSOR_OFF, v.force, v.velocity, power, 0, 20)
    return {"qpos": d.qpos.tolist(), "power": power.tolist()}


CHILD = """
import json, sys
sys.path.insert(0, {tests!r})
from test_mujoco_kernel import stepped
print(json.dumps(stepped()))
"""


def test_a_fresh_process_runs_the_cached_kernel_alike() -> None:
    """Sweep and Ray workers are fresh processes: they load the cached kernels and step alike."""
    code = CHILD.format(tests=str(Path(__file__).resolve().parent))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    child = json.loads(out.stdout.strip().splitlines()[-1])
    assert child == stepped()
