"""The signed distance field of a raster, kept on disk so a fresh process skips scipy.ndimage.

A fresh ``epso-sim trial`` spent most of its map set-up importing scipy.ndimage (0.25-0.4 s of
CPU) for two distance transforms of a few milliseconds. ``cached_field`` reads the field saved
by an earlier process for the same raster (keyed by the raster's bits, the resolution and the
scipy version, so a hit is the very array the transforms give) and otherwise computes it; it
saves only when computing it cost this process the scipy.ndimage import, so sweep workers
(which preload scipy) never churn the folder. At most MAX_ENTRIES files are kept (oldest go).
The folder: ``EPSO_CACHE_DIR``/fields, else the user's cache; ``EPSO_CACHE_DIR=off`` disables it.
"""

from __future__ import annotations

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


def cache_folder() -> Path | None:
    """Where fields are kept (None when ``EPSO_CACHE_DIR=off``)."""
    base = os.environ.get("EPSO_CACHE_DIR")
    if base == "off":
        return None
    root = Path(base) if base else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "epso-sim"
    return root / "fields"


def field_key(occ: np.ndarray, resolution: float, cap: float | None) -> str:
    """A hash of what the field depends on: the raster's bits and shape, resolution, cap, scipy's version."""
    from importlib.metadata import version

    h = hashlib.sha256(np.packbits(occ).tobytes())
    h.update(repr((occ.shape, float(resolution), cap, version("scipy"), np.__version__)).encode())
    return h.hexdigest()[:24]


def cached_field(occ: np.ndarray, resolution: float, compute: Callable[[], np.ndarray]) -> np.ndarray:
    """The field of ``occ`` from the folder, or ``compute()`` (saved when it imported scipy.ndimage)."""
    folder = cache_folder()
    if folder is None or occ.size > MAX_CELLS:
        return compute()
    path = folder / f"{field_key(occ, resolution, None)}.npy"
    try:
        field = np.load(path, allow_pickle=False)
        if field.shape == occ.shape and field.dtype == np.float64:
            os.utime(path)  # recently used: kept longest
            return field
    except (OSError, ValueError):
        pass
    fresh = "scipy.ndimage" not in sys.modules
    field = compute()
    if fresh:
        _save(folder, path, field)
    return field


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
