"""Sweep drivers under faults (issue 23 items 1 and 3): a second sweep into one --out is refused
while the first runs, and a ``kill -9``'d driver takes its forkserver, workers and resource
tracker with it. Every case runs the real CLI in its own session."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import time
from pathlib import Path

from cliutil import one_error_line
from sweeputil import block, start_cli, write_sweep


def _group(pgid: int) -> list[int]:
    """Pids of the live (non-zombie) processes in process group ``pgid``."""
    pids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[2]) == pgid and fields[0] != "Z":
            pids.append(int(d.name))
    return pids


def _wait(pred, proc, timeout: float = 120, what: str = "") -> None:  # noqa: ANN001
    t0 = time.monotonic()
    while not pred():
        assert proc.poll() is None, (what, proc.communicate())
        assert time.monotonic() - t0 < timeout, f"timed out waiting for {what}"
        time.sleep(0.1)


def test_second_sweep_into_one_out_is_refused_naming_the_pid(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, block(planners="[epso-safe]", seeds=100, dynamics="[mujoco]"))
    out = tmp_path / "out"
    first = start_cli("sweep", str(path), "--out", str(out), "--workers", "1")
    try:
        _wait((out / "results.sqlite").exists, first, what="the first sweep's store")
        for extra in ((), ("--resume",)):
            second = start_cli("sweep", str(path), "--out", str(out), "--workers", "1", *extra)
            stdout, stderr = second.communicate(timeout=120)
            assert first.poll() is None, "the first sweep ended: the check raced nothing"
            line = one_error_line(subprocess.CompletedProcess(second.args, second.returncode, stdout, stderr),
                                  f"error: --out: {out / 'results.sqlite'}: another epso-sim run")
            assert f"pid {first.pid}" in line
        first.send_signal(signal.SIGTERM)  # the first stops after its trials in flight, its store intact
        stdout, stderr = first.communicate(timeout=300)
        assert first.returncode == 143 and "Traceback" not in stderr, stderr
        with sqlite3.connect(out / "results.sqlite") as conn:
            assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        assert not (out / "results.sqlite.lock").exists()
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
            first.communicate(timeout=30)


def test_workers_die_with_a_kill_9_driver(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, block(planners="[epso-safe]", seeds=200, dynamics="[mujoco]"))
    proc = start_cli("sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "2")
    try:
        # driver, resource tracker, forkserver and two workers
        _wait(lambda: len(_group(proc.pid)) >= 5, proc, what="the workers")
        proc.send_signal(signal.SIGKILL)  # the driver alone
        proc.wait(timeout=10)
        t0 = time.monotonic()
        while _group(proc.pid) and time.monotonic() - t0 < 20:
            time.sleep(0.2)
        assert _group(proc.pid) == [], "processes outlived their sweep driver"
    finally:
        if _group(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=30)  # close the pipes
