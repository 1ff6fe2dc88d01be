"""Cached kernels load without numba's lowering library (sim.jit.light): same values; numba compiles after."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from sim.jit.cache import ROOT

PROBE = """
import json, sys
import numpy as np
import sim  # installs the light cache load
import numba
from numba.core import caching
from sim.avoidance.yield_pairs import head_min
from sim.avoidance.yielding import quiet

a = np.array([3.0, 1.0, np.nan, 0.5])
out = {"light": getattr(caching.FunctionCache.load_overload, "_epso_light", False),
       "head_min": [head_min(a, 2), head_min(a, 1), head_min(a[[0, 1, 3]], 9)],
       "quiet": [quiet(np.zeros(2, np.bool_), np.zeros(2), np.full((2, 2), 9.0), 4.0),
                 quiet(np.zeros(2, np.bool_), np.array([0.0, 0.1]), np.full((2, 2), 9.0), 4.0),
                 quiet(np.zeros(2, np.bool_), np.zeros(2), np.array([[9.0, 3.0], [9.0, 9.0]]), 4.0)],
       "lowering_loaded": "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules}

@numba.njit
def numba_min(x):  # compiled after the kernels' light load: numba refreshes its target itself
    return x.min()

out["numba_min"] = [numba_min(a[:2]), numba_min(a[:1]), numba_min(a[[0, 1, 3]])]
print(json.dumps(out))
"""


def _probe(cache: str, **extra: str) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT), **extra}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[-1])


@pytest.mark.slow  # two fresh processes; the first compiles two small kernels (a few s of CPU)
def test_a_cached_kernel_loads_light_and_numba_still_compiles_after(tmp_path):
    compiled = _probe(str(tmp_path / "cache"))  # cold: compiles and saves
    loaded = _probe(str(tmp_path / "cache"))  # warm: loads from the cache, light
    assert compiled["light"] and loaded["light"]
    assert not loaded["lowering_loaded"]  # neither numba's arraymath nor scipy.linalg came with the load
    for got in (compiled, loaded):
        assert got["head_min"] == got["numba_min"][:2] + [got["numba_min"][2]]  # numba's own min, NaN included
        assert got["quiet"] == [True, False, False]
    assert {k: v for k, v in loaded.items() if k != "lowering_loaded"} == \
        {k: v for k, v in compiled.items() if k != "lowering_loaded"}
    untouched = _probe(str(tmp_path / "cache"), EPSO_NUMBA_LIGHT_LOAD="0")  # the opt-out: numba's own load
    assert not untouched["light"] and untouched["head_min"] == loaded["head_min"]


def test_head_min_is_numba_min_with_its_nan_rule():
    from sim.avoidance.yield_pairs import head_min

    for a in (np.array([2.0, -1.0, 4.0]), np.array([np.nan, 1.0]), np.array([1.0, np.nan, -5.0])):
        for w in (1, 2, 3, 5):
            want = a[:w].min()
            got = head_min(a, w)
            assert (np.isnan(want) and np.isnan(got)) or got == want
    with pytest.raises(ValueError, match="zero-size"):
        head_min(np.zeros(0), 2)
