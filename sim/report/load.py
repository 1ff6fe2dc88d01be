"""Read the trials of a results store (DIR/results.sqlite) through the sweep store's readers.

``sim.sweep.store`` owns the file and its ``StoredTrial`` rows; this module only adds the
checks a report needs first (DIR exists, holds a store, the store has trials) as InputErrors.
"""

from __future__ import annotations

import gc
import json
import sqlite3
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from epso.errors import InputError
from sim.sweep.store import STORE_NAME as STORE_FILE
from sim.sweep.store import StoredTrial, open_store, read_meta, read_trials

__all__ = ["Store", "StoredTrial", "load_store", "store_path"]


@dataclass(frozen=True)
class Store:
    """Everything the report reads: the trials in the order they were stored and the ``meta`` table."""

    path: Path
    trials: tuple[StoredTrial, ...]
    meta: Mapping[str, str]


def store_path(store_dir: str | Path) -> Path:
    """DIR/results.sqlite, or InputError naming DIR when it is missing."""
    d = Path(store_dir)
    if not d.is_dir():
        raise InputError(f"{d}: not a directory (expected a sweep's output folder)")
    p = d / STORE_FILE
    if not p.is_file():
        raise InputError(f"{d}: {STORE_FILE}: missing (run `epso-sim sweep FILE --out {d}` first)")
    return p


@contextmanager
def _collector_paused() -> Iterator[None]:
    """The cyclic garbage collector off for a block that only builds acyclic objects (parsed JSON):
    its passes over the growing heap were 0.3 s of the 0.8 s a reproduce store's 17 MB take to parse."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def read_store(path: Path) -> tuple[list[StoredTrial], dict[str, str]]:
    """Every trial and the meta table of the store file ``path`` (the sweep store's own readers)."""
    try:
        with _collector_paused():
            trials = read_trials(path)
        conn = open_store(path)
        try:
            meta = read_meta(conn)
        finally:
            conn.close()
    except sqlite3.DatabaseError as e:
        raise InputError(f"{path}: trials: not a results store ({e})") from None
    except (json.JSONDecodeError, TypeError) as e:
        raise InputError(f"{path}: trials: a spec or result is not JSON ({e})") from None
    return trials, {str(k): str(v) for k, v in meta.items()}


def load_store(store_dir: str | Path) -> Store:
    """Every trial of DIR/results.sqlite, parsed; InputError when the store is missing or empty."""
    path = store_path(store_dir)
    trials, meta = read_store(path)
    if not trials:
        raise InputError(f"{path}: trials: the store holds no trials")
    return Store(path=path, trials=tuple(trials), meta=meta)
