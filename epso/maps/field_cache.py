"""Small arrays kept on disk so a fresh process skips a scipy import: the raster's distance field.

A fresh ``epso-sim trial`` spent most of its map set-up importing scipy.ndimage (0.25-0.4 s of
CPU) for two distance transforms of a few milliseconds, and its metrics importing
scipy.sparse.csgraph (0.3 s) for three Dijkstra searches (epso.maps.shortest). ``cached_array``
reads what an earlier process saved under the same key (the key holds every input and the
versions that make the array, so a hit is the very array computing gives) and otherwise computes
it; it saves only when computing it cost this process the scipy import, so sweep workers (which
preload scipy) never churn the folder. At most MAX_ENTRIES files are kept per kind (oldest go).
The folder: ``EPSO_CACHE_DIR``/<kind>, else the user's cache; ``EPSO_CACHE_DIR=off`` disables it.
``cached_field`` is the distance field's use.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

MAX_CELLS = 2_000_000
"""Rasters up to this many cells are cached (16 MB of float64 each at most)."""
MAX_ENTRIES = 16
"""Files kept in the folder; the least recently used go first."""


def cache_folder(kind: str = "fields") -> Path | None:
    """Where arrays of ``kind`` are kept (None when ``EPSO_CACHE_DIR=off``)."""
    base = os.environ.get("EPSO_CACHE_DIR")
    if base == "off":
        return None
    root = Path(base) if base else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "epso-sim"
    return root / kind


@functools.cache
def scipy_version() -> str:
    """scipy's installed version, read once (importlib.metadata parses the package's metadata: ~10 ms a call)."""
    from importlib.metadata import version

    return version("scipy")


def field_key(occ: np.ndarray, resolution: float, cap: float | None) -> str:
    """A hash of what the field depends on: the raster's bits and shape, resolution, cap, scipy's version."""
    h = hashlib.sha256(np.packbits(occ).tobytes())
    h.update(repr((occ.shape, float(resolution), cap, scipy_version(), np.__version__)).encode())
    return h.hexdigest()[:24]


def cached_field(occ: np.ndarray, resolution: float, compute: Callable[[], np.ndarray]) -> np.ndarray:
    """The field of ``occ`` from the folder, or ``compute()`` (saved when it imported scipy.ndimage)."""
    if occ.size > MAX_CELLS:
        return compute()
    return cached_array("fields", field_key(occ, resolution, None), compute, "scipy.ndimage",
                        lambda a: a.shape == occ.shape and a.dtype == np.float64)


def cached_array(kind: str, key: str, compute: Callable[[], np.ndarray], module: str,
                 valid: Callable[[np.ndarray], bool]) -> np.ndarray:
    """The ``kind`` array saved under ``key`` (when ``valid``), or ``compute()``, saved when computing it
    imported ``module`` into this process (a process that had it loaded already gains nothing from a file)."""
    folder = cache_folder(kind)
    if folder is None:
        return compute()
    path = folder / f"{key}.npy"
    try:
        found = np.load(path, allow_pickle=False)
        if valid(found):
            os.utime(path)  # recently used: kept longest
            return found
    except (OSError, ValueError):
        pass
    fresh = module not in sys.modules
    out = compute()
    if fresh:
        _save(folder, path, out)
    return out


def _save(folder: Path, path: Path, field: np.ndarray) -> None:
    """Write atomically (a partial file, then rename) and drop the oldest entries; never fail the caller."""
    tmp = None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".partial")
        with os.fdopen(fd, "wb") as f:
            np.save(f, field, allow_pickle=False)
        os.replace(tmp, path)
        tmp = None
        entries = sorted(folder.glob("*.npy"), key=lambda p: p.stat().st_mtime)
        for old in entries[:-MAX_ENTRIES]:
            old.unlink(missing_ok=True)
    except OSError:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
