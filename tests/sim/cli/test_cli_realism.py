"""The trial CLI's realism flags (issue 24), in a fresh process: ``--realism none`` is the golden,
``--realism nominal --localisation ekf`` on thesis-env1 is the issue's own command, bad flags are one
line and exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cliutil import cli, one_error_line, write_yaml
from golden_results import EASY, UNSTABLE, all_cases, compare, run_case


def _golden_text(result_json: Path) -> str:
    """A CLI result.json in the goldens' form: compact, without the timings and versions."""
    d = json.loads(result_json.read_text())
    for key in UNSTABLE:
        d.pop(key, None)
    return json.dumps(d, separators=(",", ":")) + "\n"


def test_realism_none_on_the_cli_is_todays_golden(tmp_path: Path, exact_goldens: bool) -> None:
    """``--realism none --localisation truth`` writes the golden case-easy-epso-safe (the golden's rules),
    byte for byte what the same trial writes without the flags on this machine."""
    case = next(c for c in all_cases() if c.name == "case-easy-epso-safe")
    floor = write_yaml(tmp_path / "easy.yaml", EASY)
    proc = cli("trial", floor, "--planner", "epso-safe", "--seed", 0, "--realism", "none", "--localisation", "truth",
               "--out", tmp_path / "none", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = _golden_text(tmp_path / "none" / "result.json")
    assert "realism" not in json.loads(got)["parameters"] and "navigation" not in json.loads(got)["robots"][0]
    assert compare(case, case.path.read_text(), got, exact=exact_goldens) == []
    assert got == run_case(case)


@pytest.mark.parametrize(("flags", "message"), [
    (["--realism", "fancy"], "error: realism: must be one of none, nominal, double, harsh (got 'fancy')"),
    (["--localisation", "gps"], "error: localisation: must be one of truth, odometry, ekf, amcl (got 'gps')"),
    (["--param", "realism.range_sigma_m=-1"], "error: realism.range_sigma_m: must be between 0 and 1 (got -1)"),
    (["--param", "realism.nope=1"], "error: realism.nope: unknown parameter"),
])
def test_bad_realism_flags_are_one_line_and_exit_2(tmp_path: Path, flags: list[str], message: str) -> None:
    proc = cli("trial", "thesis-env1", "--planner", "epso-safe", *flags, "--out", tmp_path / "out", cwd=tmp_path)
    one_error_line(proc, message)
    assert not (tmp_path / "out" / "result.json").exists()


@pytest.mark.slow
def test_the_issues_nominal_ekf_command(tmp_path: Path) -> None:
    """`epso-sim trial thesis-env1 --planner epso-safe --seed 0 --realism nominal --localisation ekf`:
    exit 0, success, and localisation RMS/max per robot in (0, 0.5) m in result.json (measured
    RMS 0.11-0.18 m, max 0.22-0.38 m)."""
    proc = cli("trial", "thesis-env1", "--planner", "epso-safe", "--seed", 0, "--realism", "nominal",
               "--localisation", "ekf", "--out", tmp_path / "ekf", timeout=900, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    d = json.loads((tmp_path / "ekf" / "result.json").read_text())
    nav = d["robots"][0]["navigation"]
    assert f"{nav['localisation_rms_m']:.2f}/{nav['localisation_max_m']:.2f}" in next(
        line for line in proc.stdout.splitlines() if line.startswith("robot1 localisation rms/max (m)"))
    assert d["status"] == "success" and d["parameters"]["realism"]["preset"] == "nominal"
    assert len(d["robots"]) == 3
    for r in d["robots"]:
        nav = r["navigation"]
        assert nav["localisation"] == "ekf"
        assert 0 < nav["localisation_rms_m"] <= nav["localisation_max_m"] < 0.5, (r["name"], nav)
