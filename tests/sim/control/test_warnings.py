"""Warnings that used to leak into sweep output (issue 23 item 10), checked in a fresh process run
with ``-W error`` so any RuntimeWarning fails the command instead of printing a line."""

from __future__ import annotations

import subprocess
import sys

DOUBLE_BACK = """
import numpy as np
from sim.control.pursuit import pack_paths
# out 1.05 m and back: the samples at 1.0 m and 1.1 m of arc land on one point (a zero-length direction)
ps = pack_paths([np.array([[0.0, 0.0], [1.05, 0.0], [0.0, 0.0]]), np.array([[1.0, 1.0], [1.0, 1.0]])])
assert np.isfinite(ps.tangents).all(), ps.tangents
assert np.allclose(np.linalg.norm(ps.tangents, axis=2), 1.0)
print("ok")
"""


def test_a_path_that_doubles_back_packs_without_a_runtime_warning() -> None:
    proc = subprocess.run([sys.executable, "-W", "error", "-c", DOUBLE_BACK], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-1500:]
    assert "RuntimeWarning" not in proc.stderr
