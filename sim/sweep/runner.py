"""The sweep driver: run the missing trials on an executor and commit each to the store.

The driver is the store's only writer. It keeps one group per executor slot in flight,
shows a tqdm bar (done, failures, errors, ETA) on stderr when it is a terminal, and handles
interrupts: the first Ctrl-C or SIGTERM stops after the trials in flight, a second stops at
once (running trials are killed and lost, finished ones are kept). ``--resume`` runs exactly
the trials whose keys are not in the store.
"""

from __future__ import annotations

import json
import shlex
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TextIO

from epso import __version__
from epso.versions import dependency_versions
from sim.sweep.executor import ExecutorOptions, WorkerLost, make_executor
from sim.sweep.expand import Trial, canonical_json, group_trials
from sim.sweep.store import (
    delete_errors,
    insert_trial,
    open_store,
    read_meta,
    store_path,
    stored_keys,
    write_meta,
)
from sim.sweep.worker import WorkerResult

POLL_S = 0.2
COST = {"mujoco": 3.0, "kinematic": 1.0, "plan": 0.3}
"""Relative cost of a trial by dynamics: heavy groups start first so no worker idles at the end."""


@dataclass(frozen=True)
class SweepSummary:
    """What a run of the driver did."""

    total: int
    already: int
    stored: int
    failures: int
    errors: int
    wall_s: float
    cpu_s: float = 0.0
    """CPU seconds the workers spent on the trials run now (wall x workers on an idle machine)."""
    stopped_by: str | None = None
    """'SIGINT' / 'SIGTERM' when interrupted, 'worker' when a worker died, None when complete."""

    @property
    def complete(self) -> bool:
        """True when every trial of the sweep is in the store."""
        return self.stopped_by is None and self.already + self.stored == self.total


class _Stop:
    """Signal state: the first SIGINT/SIGTERM asks to stop after the trials in flight, a second at once."""

    def __init__(self, notify: Callable[[str], None]) -> None:
        """``notify`` prints the first-signal message."""
        self.signal: str | None = None
        self.now = False
        self.notify = notify
        self.previous: dict[int, Any] = {}

    def handle(self, signum: int, _frame: Any) -> None:
        """Signal handler: first signal -> stop after in-flight trials; second -> stop now."""
        if self.signal is None:
            self.signal = signal.Signals(signum).name
            self.notify(f"{self.signal}: stopping after the trials in flight (again to stop at once)")
        else:
            self.now = True

    def __enter__(self) -> _Stop:
        """Install the handlers (main thread only; elsewhere signals stay as they are)."""
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self.previous[s] = signal.signal(s, self.handle)
        return self

    def __exit__(self, *_: Any) -> None:
        """Restore the previous handlers."""
        for s, h in self.previous.items():
            signal.signal(s, h)


def run_sweep(  # noqa: PLR0913
    trials: Sequence[Trial],
    out_dir: str | Path,
    *,
    sweep_name: str,
    executor: str = "local",
    options: ExecutorOptions,
    meta: dict[str, str] | None = None,
    progress: bool | None = None,
    log: TextIO | None = None,
    retry_errors: bool = False,
) -> SweepSummary:
    """Run every trial not yet in ``out_dir``'s store (and its ``error`` trials when ``retry_errors``);
    returns what happened (never raises on a trial)."""
    log = log or sys.stderr
    started = time.perf_counter()
    done = _stored_keys(out_dir, retry_errors)
    todo = [t for t in trials if t.key not in done]
    groups = sorted(group_trials(todo), key=lambda g: -sum(COST.get(t.spec["dynamics"], 3.0) for t in g))
    if options.workers and options.workers > len(groups) > 0:  # a worker per plan group at most: no idle processes
        options = replace(options, workers=len(groups))
    ex = make_executor(executor, options) if groups else None  # first: a failed start writes nothing
    try:
        conn = _prepare_store(out_dir, sweep_name, meta, [t.key for t in todo] if retry_errors else [])
    except BaseException:
        if ex is not None:
            ex.close(now=True)
        raise
    commit = git_commit()
    counts = {"stored": 0, "failures": 0, "errors": 0, "cpu_s": 0.0}
    stopped_by: str | None = None
    bar = _bar(len(trials), len(trials) - len(todo), progress)
    failed = False
    with _Stop(lambda msg: _say(bar, log, msg)) as stop:
        try:
            if ex is not None:
                stopped_by = _drive(ex, groups, stop, lambda o, t: _store(conn, t, o, sweep_name, commit, counts, bar))
        except BaseException:  # a worker's full disk, say: the other workers are not waited for
            failed = True
            raise
        finally:
            if ex is not None:
                ex.close(now=stop.now or stopped_by == "worker" or failed)
            bar.close()
            conn.close()
    return SweepSummary(len(trials), len(trials) - len(todo), counts["stored"], counts["failures"],
                        counts["errors"], time.perf_counter() - started, counts["cpu_s"], stopped_by)


def _prepare_store(out_dir: str | Path, sweep: str, meta: dict[str, str] | None, retry: list[str]) -> Any:
    """Open (or create) the store, write the meta keys, delete the error rows about to be retried."""
    conn = open_store(out_dir, create=True)
    first = {} if "created_at" in read_meta(conn) else {"created_at": f"{time.time():.3f}"}
    write_meta(conn, {"sweep": sweep, **first, **(meta or {})})
    if retry:
        delete_errors(conn, retry)
    return conn


def _stored_keys(out_dir: str | Path, without_errors: bool) -> set[str]:
    """Keys already in the store (none when there is no store yet); errored keys left out if asked."""
    if not store_path(out_dir).is_file():
        return set()
    conn = open_store(out_dir)
    try:
        keys = stored_keys(conn)
        if without_errors:
            keys -= {k for (k,) in conn.execute("SELECT key FROM trials WHERE status = 'error'")}
        return keys
    finally:
        conn.close()


def _drive(ex: Any, groups: list[list[Trial]], stop: _Stop, store: Callable[[WorkerResult, Trial], None]) -> str | None:
    """Keep ``depth`` groups submitted while no stop was asked (``ex.depth``, else one per slot); store
    outcomes as they come. Freed places are refilled before the outcomes are committed, and a local pool
    keeps one group queued behind each running one, so no worker waits for the driver's commits."""
    queue = list(reversed(groups))
    in_flight: dict[str, Trial] = {}
    depth = max(int(getattr(ex, "depth", ex.slots)), ex.slots)
    running = 0

    def fill() -> None:
        nonlocal running
        while queue and stop.signal is None and running < depth:
            group = queue.pop()
            in_flight.update((t.key, t) for t in group)
            ex.submit(group)
            running += 1

    while queue or in_flight:
        fill()
        if stop.now or (stop.signal is not None and not in_flight):
            break
        try:
            finished = ex.wait(POLL_S)
        except WorkerLost:
            return "worker"
        running -= len(finished)
        fill()
        for outcomes in finished:
            for o in outcomes:
                store(o, in_flight.pop(o.key))
    return stop.signal if (queue or in_flight) else None


def _versions_json(o: WorkerResult) -> str:
    """The dependency versions of the worker that ran the trial (from its result), else the driver's."""
    versions = json.loads(o.result).get("versions") if o.result else None
    return canonical_json(versions or dependency_versions())


def _store(conn: Any, t: Trial, o: WorkerResult, sweep: str, commit: str | None, counts: dict, bar: Any) -> None:
    """Commit one trial (its own transaction) and advance the bar."""
    insert_trial(conn, {
        "key": t.key, "sweep": sweep, "spec": canonical_json(t.spec), "status": o.status, "result": o.result,
        "error": o.error, "started_at": o.started_at, "finished_at": o.finished_at, "host": o.host,
        "worker": o.worker, "git_commit": commit, "version": __version__, "versions": _versions_json(o),
    })
    counts["stored"] += 1
    counts["cpu_s"] += o.cpu_s
    if o.status == "error":
        counts["errors"] += 1
    elif o.status != "success":
        counts["failures"] += 1
    bar.set_postfix(failures=counts["failures"], errors=counts["errors"], refresh=False)
    bar.update(1)


class _Lines:
    """Off a terminal: one stderr line per tenth of the trials, once LINES_AFTER_S have passed (so a long
    sweep's log shows it moving and a short one's stays as it was); the bar's calls, nothing drawn."""

    disable = True

    def __init__(self, total: int, initial: int) -> None:
        self.total, self.n, self.t0, self.shown, self.postfix = total, initial, time.perf_counter(), 0, ""

    def set_postfix(self, refresh: bool = False, **kw: Any) -> None:
        """Remember the failures and errors for the next line."""
        self.postfix = ", ".join(f"{k} {v}" for k, v in kw.items())

    def update(self, k: int = 1) -> None:
        """Count ``k`` more trials; print a line when another tenth is done."""
        self.n += k
        tenth = int(10 * self.n / self.total) if self.total else 10
        wall = time.perf_counter() - self.t0
        if tenth > self.shown and wall >= LINES_AFTER_S:
            self.shown = tenth
            print(f"sweep: {self.n}/{self.total} trials ({100 * self.n // max(self.total, 1)} %), {wall:.0f} s "
                  f"elapsed, {self.postfix}", file=sys.stderr, flush=True)

    def close(self) -> None:
        """Nothing to clear."""


LINES_AFTER_S = 30.0
"""Off a terminal, the sweep's progress lines start after this much wall time."""


def _bar(total: int, initial: int, progress: bool | None) -> Any:
    """The tqdm bar (on stderr; off a terminal progress lines instead unless ``progress`` says otherwise)."""
    from tqdm import tqdm

    if progress is None and not sys.stderr.isatty():
        return _Lines(total, initial)
    disable = None if progress is None else not progress
    return tqdm(total=total, initial=initial, unit="trial", desc="sweep", file=sys.stderr, disable=disable,
                dynamic_ncols=True)


def _say(bar: Any, log: TextIO, msg: str) -> None:
    """Print a line without breaking the bar."""
    if getattr(bar, "disable", True):
        print(msg, file=log, flush=True)
    else:
        bar.write(msg, file=log)


def git_commit() -> str | None:
    """HEAD of the project's git checkout, or None outside one."""
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def resume_command(argv: Sequence[str]) -> str:
    """The command line that resumes this sweep (``--resume`` added once)."""
    args = [a for a in argv if a != "--resume"]
    return shlex.join(["epso-sim", *args, "--resume"])
