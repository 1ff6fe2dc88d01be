"""Read the trials of a results store (DIR/results.sqlite, the sweep's SQLite contract).

One function, ``read_rows``, touches SQLite; everything else works on ``StoredTrial`` values,
so the reader can become ``sim.sweep.store.read_trials`` without changes elsewhere.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from epso.errors import InputError

STORE_FILE = "results.sqlite"


@dataclass(frozen=True)
class StoredTrial:
    """One row of the ``trials`` table with its JSON columns parsed."""

    key: str
    sweep: str
    spec: Mapping[str, Any]
    status: str
    result: Mapping[str, Any] | None
    error: str | None
    git_commit: str | None = None
    version: str | None = None


@dataclass(frozen=True)
class Store:
    """Everything the report reads: the trials in key order and the ``meta`` table."""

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


def read_rows(path: Path) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """The raw trials rows (as dicts) and the meta table of the SQLite file at ``path``, read-only."""
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    except sqlite3.Error as e:
        raise InputError(f"{path}: cannot open: {e}") from None
    try:
        con.row_factory = sqlite3.Row
        rows = [dict(r) for r in con.execute("SELECT * FROM trials ORDER BY key")]
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        meta = dict(con.execute("SELECT key, value FROM meta").fetchall()) if "meta" in tables else {}
    except sqlite3.DatabaseError as e:
        raise InputError(f"{path}: trials: not a results store ({e})") from None
    finally:
        con.close()
    return rows, {str(k): str(v) for k, v in meta.items()}


def _parse(row: Mapping[str, Any], path: Path) -> StoredTrial:
    """A StoredTrial from a raw row; a JSON column that does not parse is an InputError."""
    try:
        spec = json.loads(row["spec"])
        result = json.loads(row["result"]) if row.get("result") else None
    except (TypeError, json.JSONDecodeError) as e:
        raise InputError(f"{path}: trials[{row.get('key')}]: spec/result: not JSON ({e})") from None
    return StoredTrial(
        key=str(row["key"]), sweep=str(row.get("sweep") or ""), spec=spec, status=str(row["status"]),
        result=result, error=row.get("error"), git_commit=row.get("git_commit"), version=row.get("version"),
    )


def load_store(store_dir: str | Path) -> Store:
    """Every trial of DIR/results.sqlite, parsed; InputError when the store is missing or empty."""
    path = store_path(store_dir)
    rows, meta = read_rows(path)
    if not rows:
        raise InputError(f"{path}: trials: the store holds no trials")
    return Store(path=path, trials=tuple(_parse(r, path) for r in rows), meta=meta)
