"""Whether this install has compiled its per-tick kernels yet (numba's cache), so the CLI can say so.

The trial loop's kernels are ``@numba.njit(cache=True)``: each compiles on its first call and
numba keeps the machine code next to the source (``__pycache__``), in ``NUMBA_CACHE_DIR``, or in
its user-wide cache when the package directory is read-only. A fresh install pays the compile
once (about 45-55 s of CPU on a 2-core machine with the fused tick), which would look like a hang
without a word.
"""

from __future__ import annotations

import os
from pathlib import Path

SENTINEL = "monitor.bookkeep-*.nbi"
"""The cache index of a public kernel every tick calls (sim.trial.monitor.bookkeep): present means compiled."""
FIRST_RUN_NOTE = ("note: first run after install: compiling the per-tick kernels "
                  "(numba, about a minute, once; later runs reuse them)")


def cache_dirs() -> list[Path]:
    """Where numba may keep this package's kernels: beside the source, NUMBA_CACHE_DIR, the user cache."""
    if os.environ.get("NUMBA_CACHE_DIR"):  # numba then keeps everything there and nowhere else
        return [Path(os.environ["NUMBA_CACHE_DIR"])]
    return [Path(__file__).resolve().parents[1] / "trial" / "__pycache__",
            Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "numba"]


def kernels_cached() -> bool:
    """True when the sentinel kernel's cache index exists in one of ``cache_dirs`` (a cheap file check)."""
    for d in cache_dirs():
        if d.is_dir() and (any(d.glob(SENTINEL)) or (d.name != "__pycache__" and any(d.rglob(SENTINEL)))):
            return True
    return False
