"""CLI basics: scenarios, validate, --version, --help, and the one-line error contract."""

import subprocess
import sys
from pathlib import Path

import pytest

from sim.cli import build_parser, main


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """The real console entry point in a fresh interpreter."""
    return subprocess.run(
        [sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_scenarios_lists_thesis_maps(capsys: pytest.CaptureFixture) -> None:
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in ("thesis-env1", "thesis-env2", "thesis-env3"):
        assert name in out
    assert "100 x 100" in out


def test_validate_accepts_builtins(capsys: pytest.CaptureFixture) -> None:
    for name in ("thesis-env1", "thesis-env2", "thesis-env3"):
        assert main(["validate", name]) == 0
    out = capsys.readouterr().out
    assert "robot1: start (90, 50) -> goal (10, 10)" in out


def test_bad_scenario_one_line_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: bad\nworld: {width: 10, height: 10}\n"
        "robots: [{name: r, start: [5, 5], goal: [8, 8]}]\nobstacles: [{kind: box, min: [4, 4], max: [6, 6]}]\n"
    )
    proc = run_cli("validate", str(bad))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: ") and "robots[0].start" in lines[0]
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "args",
    [("validate", "/no/such/file.yaml"), ("validate",), ("frobnicate",), ("validate", "no-such-name")],
)
def test_usage_errors_exit_2(args: tuple[str, ...]) -> None:
    proc = run_cli(*args)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ")
    assert len(proc.stderr.strip().splitlines()) == 1


def test_version_and_help() -> None:
    proc = run_cli("--version")
    assert proc.returncode == 0 and proc.stdout.startswith("epso-sim ")
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, subparser in sub.choices.items():
        text = subparser.format_help()
        assert name in text and len(text) > 40
