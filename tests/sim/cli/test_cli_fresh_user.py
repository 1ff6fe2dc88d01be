"""What a new user hits with the README in hand (QA pass): run as subprocesses, like a shell would.

Each test pins one behaviour the QA pass fixed: ``--help`` names every registered planner,
``results -o -`` writes to stdout (as ``scene``/``generate`` do) instead of a file named ``-``,
the report dates the sweep instead of printing raw Unix seconds, and a dry run checks --out.
"""

from __future__ import annotations

import csv
import io
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from epso.planners import planner_names

ROOT = Path(__file__).resolve().parents[3]

SWEEP = """name: qa-one
blocks:
  - name: one
    families: [{family: clutter, floor_seeds: 1, params: {robots: 2}}]
    planners: [mpso]
    seeds: 1
    dynamics: [plan]
"""


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m sim.cli ARGS`` with this checkout on the path."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "400", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run([sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True,
                          cwd=cwd or ROOT, env=env, timeout=300)


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One plan-only trial in a real results store, written by the real ``sweep`` command."""
    d = tmp_path_factory.mktemp("qa")
    (d / "one.yaml").write_text(SWEEP)
    r = cli("sweep", str(d / "one.yaml"), "--out", str(d / "out"), "--workers", "1")
    assert r.returncode == 0, r.stderr
    return d / "out"


@pytest.mark.parametrize("command", ["plan", "trial", "render"])
def test_planner_help_names_every_registered_planner(command: str) -> None:
    r = cli(command, "--help")
    assert r.returncode == 0
    text = r.stdout
    missing = [n for n in planner_names() if not re.search(rf"(?<![\w-]){re.escape(n)}(?![\w-])", text)]
    assert not missing, f"{command} --help does not name {missing}"


def test_results_dash_writes_csv_to_stdout_not_a_file(store: Path, tmp_path: Path) -> None:
    r = cli("results", str(store), "-o", "-", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "-").exists()
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [row["planner"] for row in rows] == ["mpso", "mpso"]  # one row per robot
    assert "wrote 2 rows to stdout" in r.stderr


def test_report_dates_the_sweep_in_utc(store: Path) -> None:
    r = cli("report", str(store), "--no-figures")
    assert r.returncode == 0, r.stderr
    text = (store / "report.md").read_text()
    assert re.search(r"Sweep created at 20\d\d-\d\d-\d\d \d\d:\d\d:\d\d UTC\.", text), text[:600]


@pytest.mark.parametrize("command", [("sweep", "{sweep}"), ("reproduce", "--runs", "1")])
def test_dry_run_refuses_an_unusable_out_like_the_real_run(command: tuple[str, ...], tmp_path: Path) -> None:
    (tmp_path / "one.yaml").write_text(SWEEP)
    (tmp_path / "file").write_text("not a directory")
    args = [a.format(sweep=tmp_path / "one.yaml") for a in command]
    r = cli(*args, "--out", str(tmp_path / "file"), "--dry-run")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines() == [f"error: --out: {tmp_path / 'file'}: exists and is not a directory"]


def test_results_refuses_a_file_suffix_that_contradicts_the_format(tmp_path) -> None:
    """`results --format csv -o x.parquet` would write CSV into a .parquet file: refused before any work."""
    import sqlite3
    (tmp_path / "results.sqlite").touch()
    sqlite3.connect(tmp_path / "results.sqlite").close()
    out = tmp_path / "x.parquet"
    argv = [sys.executable, "-m", "sim.cli", "results", str(tmp_path), "--format", "csv", "-o", str(out)]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("error: --output:") and "--format parquet" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not out.exists()
