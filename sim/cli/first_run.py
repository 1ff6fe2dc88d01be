"""Whether this install has compiled its per-tick kernels yet (numba's cache), so the CLI can say so.

The trial loop's kernels are ``@numba.njit(cache=True)``: each compiles on its first call and
numba keeps the machine code in the directory sim.jit.cache keys by the kernel sources (under
``NUMBA_CACHE_DIR``, beside the package, or in the user's cache when the package is read-only).
A fresh install pays the compile once (about 35-40 s of CPU on a 2-core machine with the fused
tick), which would look like a hang without a word.
"""

from __future__ import annotations

from pathlib import Path

from sim.jit.cache import keyed_dir

SENTINEL = "monitor.bookkeep-*.nbi"
"""The cache index of a public kernel every tick calls (sim.trial.monitor.bookkeep): present means compiled."""
FIRST_RUN_NOTE = ("note: first run after install: compiling the per-tick kernels "
                  "(numba, about a minute, once; later runs reuse them)")


def cache_dirs() -> list[Path]:
    """Where numba keeps this package's kernels: the directory keyed by the current kernel sources."""
    return [keyed_dir()]


def kernels_cached() -> bool:
    """True when the sentinel kernel's cache index exists in one of ``cache_dirs`` (a cheap file check)."""
    return any(d.is_dir() and any(d.rglob(SENTINEL)) for d in cache_dirs())
