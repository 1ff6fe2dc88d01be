"""Where numba keeps the per-tick kernels: a directory keyed by a hash of every kernel module's source.

numba's ``cache=True`` checks only the timestamp of the file whose function it compiled, so a
kernel that inlines a helper from another module (yielding's kernel calls yield_pairs', room's,
epso.geometry's point formulas) kept running the old helper after an edit. Keying the cache
directory by the sources of all of them makes any edit start a fresh cache. ``configure`` runs
from ``sim/__init__`` before any kernel module imports numba (numba picks a kernel's cache
locator when the decorator runs), so library use gets it as well as the CLI.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
KERNEL_SOURCES = (
    "epso/coordination/spacetime_kernel.py",
    "epso/geometry.py",
    "sim/avoidance/common.py",
    "sim/avoidance/room.py",
    "sim/avoidance/yield_pairs.py",
    "sim/avoidance/yielding.py",
    "sim/backends/base.py",
    "sim/backends/drive_energy.py",
    "sim/backends/kinematic_kernel.py",
    "sim/backends/mujoco_kernel.py",
    "sim/backends/proximity.py",
    "sim/control/pursuit_kernel.py",
    "sim/estimation/amcl_kernel.py",
    "sim/execution/adg_kernel.py",
    "sim/scene/diffdrive.py",
    "sim/scene/robot.py",
    "sim/trial/fused_kernel.py",
    "sim/trial/jit_clock.py",
    "sim/trial/monitor.py",
    "sim/trial/pair_kernel.py",
)
"""Every module with a compiled kernel and every module whose functions or constants a kernel compiles
in (tests/sim/jit/test_cache.py checks the list against the imports)."""
PREFIX = "epso-kernels-"
"""The name of a keyed directory starts so; a NUMBA_CACHE_DIR already ending in one is left alone."""


def source_key(root: Path = ROOT) -> str:
    """A short hash of the kernel sources (a missing file hashes as empty, so a trimmed install still works)."""
    h = hashlib.sha256()
    for rel in KERNEL_SOURCES:
        p = root / rel
        h.update(rel.encode() + b"\0" + (p.read_bytes() if p.is_file() else b"") + b"\0")
    return h.hexdigest()[:16]


def default_base() -> Path:
    """Beside the package when it is writable (one cache per checkout), else the user's cache directory."""
    local = ROOT / "sim" / "__pycache__"
    if os.access(ROOT / "sim", os.W_OK):
        return local / "numba"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "epso-sim" / "numba"


def keyed_dir(environ: dict | None = None) -> Path:
    """The cache directory for these sources: ``<NUMBA_CACHE_DIR or default>/epso-kernels-<hash>``."""
    env = os.environ if environ is None else environ
    given = env.get("NUMBA_CACHE_DIR")
    if given and Path(given).name.startswith(PREFIX):
        return Path(given)  # set by a parent process that configured it already
    return Path(given or default_base()) / (PREFIX + source_key())


def configure() -> Path:
    """Point numba at the keyed directory (environment, and numba's config if numba is already imported)."""
    d = keyed_dir()
    os.environ["NUMBA_CACHE_DIR"] = str(d)
    import sys

    config = sys.modules.get("numba.core.config")
    if config is not None:  # numba read the variable at import: tell it directly
        config.CACHE_DIR = str(d)
    return d
