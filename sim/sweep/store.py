"""The results store: ``DIR/results.sqlite`` (stdlib sqlite3, WAL), one row per trial.

The sweep's driver is the only writer and commits each trial in its own transaction
(synchronous=FULL), so a killed sweep loses at most the trials in flight, the primary key
makes a duplicate impossible, and a row is either all there or not there. Readers (the
report, ``epso-sim results``) may read while a sweep writes. Schema: docs/sweeps.md.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

STORE_NAME = "results.sqlite"
SCHEMA = """
CREATE TABLE IF NOT EXISTS trials (
  key TEXT PRIMARY KEY,
  sweep TEXT NOT NULL,
  spec TEXT NOT NULL,
  status TEXT NOT NULL,
  result TEXT,
  error TEXT,
  started_at REAL, finished_at REAL, host TEXT, worker TEXT, git_commit TEXT, version TEXT,
  versions TEXT
);
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
"""
COLUMNS = ("key", "sweep", "spec", "status", "result", "error", "started_at", "finished_at",
           "host", "worker", "git_commit", "version", "versions")
"""``versions``: JSON of the dependency versions the trial ran on (epso.versions); NULL in stores
written before it was recorded (the column is added when such a store is opened for writing)."""


@dataclass(frozen=True)
class StoredTrial:
    """One row of the trials table with ``spec`` and ``result`` parsed from JSON."""

    key: str
    sweep: str
    spec: dict[str, Any]
    status: str
    result: dict[str, Any] | None
    error: str | None
    started_at: float | None
    finished_at: float | None
    host: str | None
    worker: str | None
    git_commit: str | None
    version: str | None
    versions: dict[str, str] | None = None


def store_path(path: str | Path) -> Path:
    """``DIR/results.sqlite`` for a directory, the path itself for a file."""
    path = Path(path)
    return path if path.suffix == ".sqlite" else path / STORE_NAME


def open_store(path: str | Path, create: bool = False) -> sqlite3.Connection:
    """A connection to the store in DIR (or the .sqlite file); FileNotFoundError unless ``create``."""
    file = store_path(path)
    if not create and not file.is_file():
        raise FileNotFoundError(f"{file}: no results store")
    file.parent.mkdir(parents=True, exist_ok=True)
    conn = sqlite3.connect(file, timeout=30.0, isolation_level=None)
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA synchronous=FULL")
    if create:
        conn.executescript(SCHEMA)
        if "versions" not in _columns(conn):
            conn.execute("ALTER TABLE trials ADD COLUMN versions TEXT")
    return conn


def _columns(conn: sqlite3.Connection) -> set[str]:
    """Column names of the trials table (older stores lack ``versions``)."""
    return {row[1] for row in conn.execute("PRAGMA table_info(trials)")}


def write_meta(conn: sqlite3.Connection, values: Mapping[str, str]) -> None:
    """Set meta keys (sweep name, sweep file text, command line, created_at) in one transaction."""
    with _transaction(conn):
        conn.executemany("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)",
                         [(k, str(v)) for k, v in values.items()])


def read_meta(conn: sqlite3.Connection) -> dict[str, str]:
    """The meta table as a dict."""
    return dict(conn.execute("SELECT key, value FROM meta").fetchall())


def stored_keys(conn: sqlite3.Connection) -> set[str]:
    """Keys of every trial in the store (finished or errored)."""
    return {k for (k,) in conn.execute("SELECT key FROM trials")}


def delete_errors(conn: sqlite3.Connection, keys: Iterable[str]) -> int:
    """Delete the ``error`` rows among ``keys`` in one transaction (``--retry-errors``); returns how many."""
    keys = list(keys)
    with _transaction(conn):
        before = conn.total_changes
        conn.executemany("DELETE FROM trials WHERE key = ? AND status = 'error'", [(k,) for k in keys])
        return conn.total_changes - before


def insert_trial(conn: sqlite3.Connection, row: Mapping[str, Any]) -> None:
    """Insert one finished trial in its own transaction (sqlite3.IntegrityError if the key is stored)."""
    values = [row.get(c) for c in COLUMNS]
    with _transaction(conn):
        conn.execute(f"INSERT INTO trials ({', '.join(COLUMNS)}) VALUES ({', '.join('?' * len(COLUMNS))})", values)


class _transaction:
    """BEGIN IMMEDIATE ... COMMIT, ROLLBACK on any exception (autocommit connection)."""

    def __init__(self, conn: sqlite3.Connection) -> None:
        """Wrap an autocommit connection."""
        self.conn = conn

    def __enter__(self) -> sqlite3.Connection:
        """BEGIN IMMEDIATE: take the write lock now."""
        self.conn.execute("BEGIN IMMEDIATE")
        return self.conn

    def __exit__(self, exc_type: Any, *_: Any) -> None:
        """COMMIT, or ROLLBACK when the block raised."""
        self.conn.execute("ROLLBACK" if exc_type else "COMMIT")


def read_trials(path: str | Path, statuses: Iterable[str] | None = None) -> list[StoredTrial]:
    """Every trial in the store of DIR (optionally only some statuses), in insertion order."""
    conn = open_store(path)
    try:
        present = _columns(conn)
        select = ", ".join(c if c in present else f"NULL AS {c}" for c in COLUMNS)
        rows = conn.execute(f"SELECT {select} FROM trials ORDER BY rowid").fetchall()
    finally:
        conn.close()
    wanted = set(statuses) if statuses is not None else None
    return [_stored(r) for r in rows if wanted is None or r[3] in wanted]


def _stored(row: tuple) -> StoredTrial:
    """A StoredTrial from a raw row (JSON columns parsed)."""
    d = dict(zip(COLUMNS, row, strict=True))
    d["spec"] = json.loads(d["spec"])
    d["result"] = json.loads(d["result"]) if d["result"] is not None else None
    d["versions"] = json.loads(d["versions"]) if d["versions"] is not None else None
    return StoredTrial(**d)


def now() -> float:
    """Wall-clock seconds since the epoch (the store's time unit)."""
    return time.time()
