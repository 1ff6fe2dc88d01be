"""numba's cache is keyed by the kernel sources (sim.jit.cache): an edited callee runs, never a stale copy."""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys

import pytest

from sim.jit.cache import KERNEL_SOURCES, PREFIX, ROOT, keyed_dir, source_key

PY_SIDE = {"sim/avoidance/registry.py", "sim/avoidance/__init__.py", "sim/backends/__init__.py",
           "sim/control/pursuit.py", "sim/trial/metrics.py", "sim/trial/settings.py", "epso/params.py",
           "epso/errors.py", "epso/paths.py", "epso/scenario/model.py"}
"""Modules kernel modules import for Python-side classes only (nothing of them is compiled in)."""

PROBE = ("import numpy as np; from sim.avoidance.room import map_distance; "
         "print(map_distance(0.0, 0.0, np.array([[2.0, 0.0]]), np.array([[1.0, 1.0]]), np.zeros((0, 3))))")


def _module_file(name: str) -> str:
    return name.replace(".", "/") + ".py" if (ROOT / (name.replace(".", "/") + ".py")).is_file() \
        else name.replace(".", "/") + "/__init__.py"


def test_every_kernel_module_and_what_it_compiles_in_is_hashed():
    numba_users = {str(p.relative_to(ROOT)) for pkg in ("sim", "epso") for p in (ROOT / pkg).rglob("*.py")
                   if "import numba" in p.read_text() or "from numba" in p.read_text()}
    assert numba_users - {"sim/sweep/preload.py", "sim/jit/light.py"} <= set(KERNEL_SOURCES)  # no kernels
    for rel in KERNEL_SOURCES:
        for node in ast.parse((ROOT / rel).read_text()).body:
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in ("sim", "epso"):
                dep = _module_file(node.module)
                assert dep in KERNEL_SOURCES or dep in PY_SIDE, f"{rel} imports {dep}: add it to KERNEL_SOURCES"


def test_the_key_follows_the_sources_and_a_keyed_dir_is_kept(tmp_path):
    assert keyed_dir({"NUMBA_CACHE_DIR": str(tmp_path)}) == tmp_path / (PREFIX + source_key())
    assert keyed_dir({"NUMBA_CACHE_DIR": str(tmp_path / (PREFIX + "x"))}) == tmp_path / (PREFIX + "x")
    copy = tmp_path / "src"
    (copy / "epso").mkdir(parents=True)
    shutil.copy(ROOT / "epso" / "geometry.py", copy / "epso" / "geometry.py")
    before = source_key(copy)
    with (copy / "epso" / "geometry.py").open("a") as f:
        f.write("\n# edited\n")
    assert source_key(copy) != before


@pytest.mark.slow  # two fresh processes that compile a small kernel each (about 4 s CPU)
def test_an_edited_callee_runs_after_a_cached_run(tmp_path):
    """room.map_distance inlines epso.geometry's box formula: edit only geometry.py, the new formula runs."""
    src = tmp_path / "src"
    for pkg in ("sim", "epso"):
        shutil.copytree(ROOT / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}

    def probe() -> float:
        out = subprocess.run([sys.executable, "-c", PROBE], env=env, cwd=src, capture_output=True, text=True,
                             check=True)
        return float(out.stdout.split()[-1])

    assert probe() == 1.0
    geometry = src / "epso" / "geometry.py"
    text = geometry.read_text()
    geometry.write_text(text.replace("np.minimum(np.maximum(qx, qy), 0.0)\n",
                                     "np.minimum(np.maximum(qx, qy), 0.0) + 100.0\n", 1))
    assert probe() == 101.0
    assert len(list((tmp_path / "cache").glob(PREFIX + "*"))) == 2
