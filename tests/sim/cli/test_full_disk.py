"""A full disk (issue 23 item 2): every writer checks its bytes reached the disk before the rename,
says "no space left on device" in one line, exits 1, removes its partial files and leaves nothing
broken under a final name. A real 2 MB tmpfs, filled to leave a little room (needs root)."""

from __future__ import annotations

import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from cliutil import cli, one_error_line
from sweeputil import block, write_sweep


@pytest.fixture
def disk(tmp_path: Path) -> Iterator[Path]:
    """A mounted 2 MB tmpfs (unmounted afterwards)."""
    d = tmp_path / "disk"
    d.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(d)], capture_output=True).returncode:
        pytest.skip("needs root to mount a small tmpfs")
    try:
        yield d
    finally:
        subprocess.run(["umount", str(d)], check=True)


def fill(d: Path, leave_kb: int) -> None:
    """Fill the tmpfs, then free ``leave_kb`` KiB again."""
    with (d / "filler").open("wb") as f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError:
            pass
    size = (d / "filler").stat().st_size
    with (d / "filler").open("r+b") as f:
        f.truncate(max(0, size - leave_kb * 1024))


def says_disk_full(proc: subprocess.CompletedProcess) -> None:
    """Exit 1, no traceback, our one line last (rerun's own log lines about the failed write may precede it)."""
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-1].startswith("error: no space left on device"), proc.stderr[-2000:]


def left(d: Path) -> list[str]:
    return sorted(p.name for p in d.rglob("*") if p.name != "filler")


def test_trial_with_recording_plot_and_result(disk: Path) -> None:
    fill(disk, 300)  # a thesis-env1 recording is ~2 MB
    proc = cli("trial", "thesis-env1", "--planner", "mpso,epso-safe", "--dynamics", "kinematic",
               "--record", disk / "t.rrd", "--plot", disk / "t.png", "--out", disk / "run")
    says_disk_full(proc)
    assert left(disk) == []  # no .partial, no 0-byte png, no footer-less rrd, no empty run folder


def test_results_export(disk: Path, tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, block(seeds=4))
    assert cli("sweep", sweep, "--out", tmp_path / "out", "--workers", "1", timeout=300).returncode == 0
    fill(disk, 4)
    one_error_line(cli("results", tmp_path / "out", "-o", disk / "t.csv"), "error: no space left on device", code=1)
    assert left(disk) == []  # no hidden .t.csv.partial


def test_plan_record(disk: Path) -> None:
    fill(disk, 0)
    says_disk_full(cli("plan", "thesis-env1", "--planner", "mpso", "--record", disk / "p.rrd"))
    assert left(disk) == []


@pytest.mark.slow
def test_render_video(disk: Path) -> None:
    fill(disk, 64)
    proc = cli("render", "corridor-bay", "--planner", "epso-safe", "--video", disk / "v.mp4", "--width", "320",
               "--time-limit", "20", timeout=600)
    says_disk_full(proc)
    assert left(disk) == []


def test_sweep_recording_all_stops_with_one_line_and_keeps_what_finished(disk: Path, tmp_path: Path) -> None:
    """6 recorded trials (~420 KB each) on the 2 MB disk: rerun's writer used to die of ENOSPC and the
    worker hang in its flush for good, or the cut-short trials were stored as ``error`` rows."""
    import sqlite3

    sweep = write_sweep(tmp_path, block(seeds=6).replace("    params:", "    record: all\n    params:"))
    proc = cli("sweep", sweep, "--out", disk / "out", "--workers", "1", timeout=240)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr[-2000:]
    assert lines[0].startswith("error: no space left on device"), lines
    names = left(disk)
    assert not [n for n in names if n.endswith(".partial")], names  # nothing half-written
    recordings = sorted((disk / "out" / "recordings").glob("*.rrd"))
    conn = sqlite3.connect(f"file:{disk / 'out' / 'results.sqlite'}?mode=ro", uri=True)
    try:
        assert conn.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        rows = conn.execute("SELECT key, status FROM trials").fetchall()
    finally:
        conn.close()
    assert 1 <= len(rows) < 6 and {s for _, s in rows} == {"success"}  # no error rows for the cut-short trials
    assert sorted(r.name for r in recordings) == sorted(f"{k[:16]}.rrd" for k, _ in rows)  # one whole file per row
    assert all(r.stat().st_size > 100_000 for r in recordings)
