"""Argument checks and refused runs (issue 23 items 5, 9, 10): bounds said in --help and in one
error line, paths that lead nowhere named, and nothing created when a run is refused."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cliutil import cli, one_error_line
from sweeputil import block, write_sweep


@pytest.mark.parametrize("value", ["1e-9", "1e-6", "1"])
def test_timestep_outside_its_range_names_the_flag(tmp_path: Path, value: str) -> None:
    proc = cli("trial", "thesis-env1", "--planner", "mpso", "--timestep", value, "--out", tmp_path / "runs" / "ts")
    line = one_error_line(proc, "error: epso-sim trial: argument --timestep: must be between 0.0001 and 0.005 s")
    assert "timestep_s" not in line
    assert not (tmp_path / "runs").exists()  # nothing made for a refused run


def test_help_states_the_ranges_the_code_checks() -> None:
    from sim.scene.build import MAX_TIMESTEP, MIN_TIMESTEP
    from sim.viz.renderer import MAX_SIDE

    render = " ".join(cli("render", "--help").stdout.split())
    assert f"pixels, 16 to {MAX_SIDE}" in render
    for command in ("trial", "scene"):
        text = " ".join(cli(command, "--help").stdout.split())
        assert f"MuJoCo step in seconds, {MIN_TIMESTEP:g} to {MAX_TIMESTEP:g}" in text, command
    one_error_line(cli("render", "thesis-env1", "--width", "100000", "-o", "x.png"),
                   f"error: epso-sim render: argument --width: must be between 16 and {MAX_SIDE} pixels")


def test_out_at_a_symlink_loop_is_named(tmp_path: Path) -> None:
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    one_error_line(cli("trial", "thesis-env1", "--planner", "mpso", "--out", tmp_path / "a"),
                   f"error: --out: {tmp_path / 'a'}: is a symbolic link loop")
    one_error_line(cli("plan", "thesis-env1", "--planner", "mpso", "--plot", tmp_path / "a"),
                   f"error: --plot: {tmp_path / 'a'}: is a symbolic link loop")


def test_read_only_media_is_not_called_permission_denied(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    mount = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m,ro", "tmpfs", str(ro)], capture_output=True)
    if mount.returncode != 0:
        pytest.skip("needs root to mount a read-only tmpfs")
    try:
        line = one_error_line(cli("trial", "thesis-env1", "--planner", "mpso", "--out", ro / "run"), "error: --out: ")
        assert line.endswith("(read-only file system)")
    finally:
        subprocess.run(["umount", str(ro)], check=True)


def test_claims_that_are_not_a_file_are_named(tmp_path: Path) -> None:
    store = tmp_path / "d"
    store.mkdir()
    sqlite3.connect(store / "results.sqlite").close()
    one_error_line(cli("report", store, "--claims", "/dev/null"),
                   "error: /dev/null: is not a regular file, expected a claim file")
    (tmp_path / "c.yaml").mkdir()
    one_error_line(cli("report", store, "--claims", tmp_path / "c.yaml"),
                   f"error: {tmp_path / 'c.yaml'}: is a directory, expected a claim file")


def test_workers_above_the_cores_warn_and_are_capped_at_the_plan_groups(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, block(seeds=3))
    proc = cli("sweep", path, "--out", tmp_path / "out", "--workers", "1000", timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "warning: --workers 1000 is more than the" in proc.stderr and "at most 3 start" in proc.stderr
    with sqlite3.connect(tmp_path / "out" / "results.sqlite") as conn:
        workers = {w for (w,) in conn.execute("SELECT worker FROM trials")}
    assert 1 <= len(workers) <= 3


def test_a_locked_record_leaves_no_empty_out_folder(tmp_path: Path) -> None:
    rrd = tmp_path / "t.rrd"
    first = subprocess.Popen([sys.executable, "-m", "sim.cli", "trial", "thesis-env1", "--planner", "mpso",
                              "--record", str(rrd), "--time-limit", "5"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while not Path(str(rrd) + ".lock").exists():
            assert first.poll() is None and time.monotonic() - t0 < 120, first.communicate()
            time.sleep(0.05)
        out = tmp_path / "runs" / "second"
        proc = cli("trial", "thesis-env1", "--planner", "mpso", "--record", rrd, "--out", out)
        one_error_line(proc, f"error: --record: {rrd}: another epso-sim run")
        assert not (tmp_path / "runs").exists()
    finally:
        first.kill()
        first.communicate(timeout=30)


def _closed_sets() -> list[tuple[list[str], str, tuple[str, ...]]]:
    """(argv with 'bogus' for one closed-set argument, its name in errors, its choices), for every
    argument with ``choices`` of every command, and for the command name itself."""
    import argparse

    from sim.cli import build_parser
    from sim.cli.args import option_name

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = [(["bogus"], "command", tuple(sub.choices))]
    for name, sp in sub.choices.items():
        positionals = [a for a in sp._actions if not a.option_strings]
        for a in sp._actions:
            if a.choices is None:
                continue
            if a.option_strings:
                argv = [name, a.option_strings[-1], "bogus"]
            else:
                before = positionals[: positionals.index(a)]
                argv = [name, *(next(iter(p.choices)) if p.choices else "x" for p in before), "bogus"]
            out.append((argv, option_name(a), tuple(a.choices)))
    return out


def test_every_closed_set_argument_refuses_in_the_registries_wording(capsys: pytest.CaptureFixture) -> None:
    from sim.cli import main

    cases = _closed_sets()
    assert {" ".join(c[0][:2]) for c in cases} >= {"trial --coordination", "results --format", "export bogus",
                                                    "import bogus", "bogus"}  # the walk sees them all
    for argv, name, choices in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err == f"error: {name}: must be one of {', '.join(choices)} (got 'bogus')\n", argv
        assert "invalid choice" not in err


def test_the_library_behind_the_closed_sets_says_it_the_same_way(tmp_path: Path) -> None:
    from epso.errors import InputError
    from epso.mapf.plans import read_plan_file
    from epso.scenario import load_scenario
    from sim.realism.config import realism_config
    from sim.sweep.export import export

    env1 = load_scenario("thesis-env1")
    cases = [
        (lambda: export(tmp_path, "xml", tmp_path / "x"), "--format: must be one of csv, parquet, jsonl (got 'xml')"),
        (lambda: read_plan_file(tmp_path / "p", "yaml", env1),
         "--plan-format: must be one of smart, json (got 'yaml')"),
        (lambda: realism_config(env1, 3, None, None), "realism: must be one of none, nominal, double, harsh (got 3)"),
        (lambda: realism_config(env1, None, 3, None),
         "localisation: must be one of truth, odometry, ekf, amcl (got 3)"),
    ]
    for call, message in cases:
        with pytest.raises(InputError) as info:
            call()
        assert str(info.value) == message
