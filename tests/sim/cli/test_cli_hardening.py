"""CLI hardening (issue 11): each test drives the real console entry point in a fresh process.

Covers: concurrent runs into one output (2), outputs checked before any work (3), SIGTERM
handled like SIGINT (4), a closed stdout pipe (5), `plan` exiting 1 on an unreachable goal
(8), and the argument checks (10).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

EASY = {
    "name": "easy",
    "world": {"width": 20, "height": 20},
    "obstacles": [{"kind": "box", "name": "shelf", "min": [8, 7], "max": [12, 13]}],
    "robots": [{"name": "r1", "start": [3, 10], "goal": [17, 10]}, {"name": "r2", "start": [3, 3], "goal": [17, 3]}],
}
# r2's goal sits in a closed pen of four boxes: the scenario loads, but no path reaches it.
PEN = {
    "name": "pen",
    "world": {"width": 20, "height": 20},
    "obstacles": [
        {"kind": "box", "min": [13, 13], "max": [17.5, 13.5]},
        {"kind": "box", "min": [13, 16.5], "max": [17.5, 17]},
        {"kind": "box", "min": [13, 13], "max": [13.5, 17]},
        {"kind": "box", "min": [17, 13], "max": [17.5, 17]},
    ],
    "robots": [
        {"name": "r1", "start": [3, 3], "goal": [4.5, 3]},
        {"name": "r2", "start": [3, 10], "goal": [15.25, 15]},
    ],
}
FAST = ["--param", "max_waypoints=6", "--param", "swarm_size=20"]
# The largest world that validates, with long crossings (issue 11 item 1).
BIG = Path(__file__).resolve().parents[2] / "data" / "big500.yaml"
PEAK_RSS = """
import json, sys
from sim.cli import main
code = main(sys.argv[1:])
hwm = next(line for line in open("/proc/self/status") if line.startswith("VmHWM:"))
print(json.dumps({"code": code, "rss_mb": int(hwm.split()[1]) / 1024}), file=sys.stderr)
"""
# VmHWM, not ru_maxrss: the latter survives exec, so a child of a big pytest process reports the parent's peak.


def cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``python -m sim.cli ARGS`` in a fresh interpreter."""
    return subprocess.run([sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True, timeout=timeout)


def one_error_line(proc: subprocess.CompletedProcess, prefix: str) -> str:
    """Exit 2, exactly one stderr line starting with ``prefix``, no traceback; returns the line."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(prefix), proc.stderr[-2000:]
    return lines[0]


@pytest.fixture
def easy(tmp_path: Path) -> Path:
    path = tmp_path / "easy.yaml"
    path.write_text(yaml.safe_dump(EASY))
    return path


# --------------------------------------------------------------------------- 1: big worlds


@pytest.fixture(scope="module")
def big(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("big") / "big500.yaml"
    shutil.copyfile(BIG, path)
    return path


def test_biggest_world_validates_builds_and_renders(big: Path, tmp_path: Path) -> None:
    assert cli("validate", str(big)).returncode == 0
    scene = cli("scene", str(big), "-o", str(tmp_path / "s.xml"))
    assert scene.returncode == 0 and "3 robots" in scene.stdout, scene.stderr
    for w, h in ((640, 480), (300, 900)):  # wide and tall images both frame the whole world
        png = tmp_path / f"top-{w}x{h}.png"
        proc = cli("render", str(big), "-o", str(png), "--width", str(w), "--height", str(h))
        assert proc.returncode == 0, proc.stderr
        from PIL import Image

        img = np.asarray(Image.open(png).convert("RGB")).astype(int)
        assert img.shape == (h, w, 3)
        margin = img[2, 2] if w > h else img[2, w // 2]  # outside the square world (letterbox)
        wall_row, wall_col = (h // 2, (w - int(h / 1.02)) // 2 + 2) if w > h else ((h - int(w / 1.02)) // 2 + 2, w // 2)
        assert np.abs(img[h // 2, w // 2] - margin).sum() > 20  # the floor is in frame, not background
        assert np.abs(img[wall_row, wall_col] - margin).sum() > 20  # and so is the world's edge


def test_biggest_world_plans_in_little_memory_and_runs(big: Path, tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-c", PEAK_RSS, "plan", str(big), "--planner", "epso-safe", "--json"],
                          capture_output=True, text=True, timeout=300)
    report = json.loads(proc.stderr.strip().splitlines()[-1])
    assert report["code"] in (0, 1) and json.loads(proc.stdout)["robots"][2]["reached_goal"], proc.stderr
    assert report["rss_mb"] < 500, report  # was 1.1-1.8 GB with one dense 0.1 m field
    trial = cli("trial", str(big), "--planner", "mpso", "--dynamics", "kinematic", "--time-limit", "2",
                "--drive-anyway", "--out", str(tmp_path / "run"))  # mpso's plans fall short here: drive them
    assert trial.returncode in (0, 1) and "Traceback" not in trial.stderr, trial.stderr
    assert json.loads((tmp_path / "run" / "result.json").read_text())["sim_time_s"] > 1.9


# --------------------------------------------------------------------------- 3: outputs checked first


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (("plan", "thesis-env1", "--planner", "epso-safe", "--plot", "{f}/p.png"), "--plot"),
        (("plan", "thesis-env1", "--planner", "epso-safe", "--record", "{f}/p.rrd"), "--record"),
        (("trial", "thesis-env1", "--planner", "mpso", "--out", "{f}/run"), "--out"),
        (("trial", "thesis-env1", "--planner", "mpso", "--record", "{f}/t.rrd"), "--record"),
        (("render", "thesis-env1", "--planner", "epso-safe", "-o", "{f}/r.png"), "-o/--out"),
        (("scene", "thesis-env1", "-o", "{f}/s.xml"), "--out"),
    ],
)
def test_bad_output_path_is_refused_before_any_work(tmp_path: Path, args: tuple[str, ...], flag: str) -> None:
    blocker = tmp_path / "a-file"  # a regular file used as a directory: no user can write under it
    blocker.write_text("x")
    proc = cli(*(a.format(f=blocker) for a in args), timeout=120)
    line = one_error_line(proc, f"error: {flag}: ")
    assert "not a directory" in line
    assert proc.stdout == ""  # refused before any work: no plan summary, no trial table
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


# --------------------------------------------------------------------------- 10: argument checks


@pytest.mark.parametrize(
    ("args", "prefix"),
    [
        (("scene", "{easy}", "-o", "{tmp}/s.xml", "--timestep", "0"), "error: epso-sim scene: argument --timestep"),
        (("plan", "{easy}", "--planner", "mpso", "--seed", "1" + "0" * 22), "error: epso-sim plan: argument --seed"),
        (("trial", "{easy}", "--planner", "mpso,,epso"), "error: --planner: empty planner name"),
        (("trial", "{easy}", "--planner", "mpso,mpso"), "error: --planner: planner named twice"),
        (("plan", "{easy}", "--planner", "mpso", "--plot", "{tmp}/p.jpg"), "error: --plot: "),
        (("render", "{easy}", "-o", "{tmp}/p.jpg"), "error: -o/--out: "),
    ],
)
def test_bad_arguments_are_refused(easy: Path, tmp_path: Path, args: tuple[str, ...], prefix: str) -> None:
    proc = cli(*(a.format(easy=easy, tmp=tmp_path) for a in args), timeout=60)
    one_error_line(proc, prefix)
    assert not list(tmp_path.glob("p.*")) and not (tmp_path / "s.xml").exists()


def test_image_outputs_share_one_rule(easy: Path, tmp_path: Path) -> None:
    """`plan --plot` and `render` refuse .jpg with the same message and both write PNG."""
    plot = one_error_line(cli("plan", str(easy), "--planner", "mpso", "--plot", str(tmp_path / "a.jpg")), "error:")
    render = one_error_line(cli("render", str(easy), "-o", str(tmp_path / "a.jpg")), "error:")
    assert plot.split(": ", 2)[2].endswith("must end in .png") and render.split(": ", 2)[2].endswith("must end in .png")


def test_integral_float_param_is_accepted(easy: Path) -> None:
    proc = cli("plan", str(easy), "--planner", "mpso", "--json", "--param", "swarm_size=2e1",
               "--param", "max_waypoints=1e1", timeout=60)
    assert proc.returncode in (0, 1), proc.stderr
    params = json.loads(proc.stdout)["parameters"]
    assert params["swarm_size"] == 20 and params["max_waypoints"] == 10


def test_non_integral_param_says_whole_number(easy: Path) -> None:
    proc = cli("plan", str(easy), "--planner", "mpso", "--param", "swarm_size=1.55e1")
    one_error_line(proc, "error: swarm_size: must be a whole number")


def test_seed_at_the_bound_is_accepted(easy: Path) -> None:
    proc = cli("plan", str(easy), "--planner", "mpso", "--seed", str(2**63 - 1), *FAST, timeout=60)
    assert proc.returncode in (0, 1) and "Traceback" not in proc.stderr, proc.stderr


# --------------------------------------------------------------------------- 11: large plots


def test_sixteen_robot_plot_is_a_grid_not_a_strip(tmp_path: Path) -> None:
    from PIL import Image

    png = tmp_path / "p16.png"
    proc = cli("plan", "crossing-16", "--planner", "mpso", "--plot", str(png), *FAST)
    assert proc.returncode in (0, 1) and png.exists(), proc.stderr
    with Image.open(png) as im:  # closed: the suite runs with warnings (ResourceWarning) as errors
        w, h = im.size
    assert h > 1000 and w / h < 2 and w < 4000, (w, h)  # was 9152 x 594: one row of 16 panels


# --------------------------------------------------------------------------- 8: unreachable goal


def test_plan_exits_1_when_a_goal_is_not_reached(tmp_path: Path) -> None:
    pen = tmp_path / "pen.yaml"
    pen.write_text(yaml.safe_dump(PEN))
    proc = cli("plan", str(pen), "--planner", "epso-safe", *FAST, timeout=60)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().splitlines() == ["plan does not reach the goal: r2"]
    assert "r2" in proc.stdout and "False" in proc.stdout  # the table is still printed


# --------------------------------------------------------------------------- 5: closed pipe


def test_plan_json_into_a_closed_pipe_exits_quietly(easy: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-m", "sim.cli", "plan", str(easy), "--planner", "mpso", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # like `| head` that has already exited when the JSON is written
    _, err = proc.communicate(timeout=60)
    assert err.decode() == "" and proc.returncode == 141


def test_plan_json_piped_into_head(easy: Path) -> None:
    cmd = f"{sys.executable} -m sim.cli plan {easy} --planner epso-safe --json | head -c 100"
    proc = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True, timeout=60)
    assert proc.stdout.startswith('{"schema"') and "Traceback" not in proc.stderr and "Broken" not in proc.stderr


# --------------------------------------------------------------------------- 2 and 4: concurrent runs, SIGTERM


def _start_trial(scenario: str, out: Path, *extra: str) -> subprocess.Popen:
    args = [sys.executable, "-m", "sim.cli", "trial", scenario, "--planner", "mpso", "--out", str(out),
            "--record", str(out / "trial.rrd"), *extra]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 60) -> None:
    t0 = time.perf_counter()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.perf_counter() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.05)


def test_second_run_into_the_same_out_is_refused_and_the_first_keeps_its_result(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = _start_trial("thesis-env1", out, "--time-limit", "3")
    lock = out / "result.json.lock"
    _wait_for(lock, first)
    while lock.exists() and lock.read_text().strip() != str(first.pid):  # its pid is written once it holds the lock
        assert first.poll() is None, first.communicate()
        time.sleep(0.01)
    os.kill(first.pid, signal.SIGSTOP)  # held while the second tries: a fast first run must not finish meanwhile
    try:
        second = cli("trial", "thesis-env1", "--planner", "mpso", "--out", str(out), "--record", str(out / "trial.rrd"))
    finally:
        os.kill(first.pid, signal.SIGCONT)
        stdout, stderr = first.communicate(timeout=300)  # never left running (or its pipes open) for the next test
    line = one_error_line(second, "error: --out: ")
    assert "another epso-sim run" in line and str(first.pid) in line
    assert first.returncode in (0, 1), stderr
    result = json.loads((out / "result.json").read_text())
    assert result["planner"] == "mpso" and result["sim_time_s"] > 0
    assert (out / "trial.rrd").stat().st_size > 0 and not (out / "trial.rrd.partial").exists()
    assert sorted(p.name for p in out.iterdir()) == ["result.json", "trial.rrd"]  # locks are gone


def test_sigterm_finalises_the_recording_and_exits_143(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = _start_trial("thesis-env1", out)
    _wait_for(out / "trial.rrd.partial", proc)
    time.sleep(0.3)  # some physics steps into the recording
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 143, stderr
    assert stderr.strip().splitlines()[-1] == "error: terminated (SIGTERM)" and "Traceback" not in stderr
    rrd = out / "trial.rrd"
    assert rrd.exists() and not (out / "trial.rrd.partial").exists()
    rerun = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    verify = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=60)
    assert verify.returncode == 0, verify.stderr
    assert not any(p.name.endswith(".lock") for p in out.iterdir())


def test_trial_param_trial_keys_go_through_the_sweep_files_validator(easy: Path, tmp_path: Path) -> None:
    """``--param trial.K=V`` is a sweep's ``trial.K``: same keys, same checks, same wording; it reaches the result."""
    bad = cli("trial", str(easy), "--planner", "mpso", "--param", "trial.stuck_time_s=-1", *FAST)
    one_error_line(bad, "error: trial.stuck_time_s: must be between 0.01 and 36000 (got -1)")
    unknown = cli("trial", str(easy), "--planner", "mpso", "--param", "trial.nope=1", *FAST)
    one_error_line(unknown, "error: trial.nope: unknown parameter (use planner.K or trial.K with K in time_limit")
    both = cli("trial", str(easy), "--planner", "mpso", "--param", "trial.time_limit=3", "--time-limit", "4", *FAST)
    one_error_line(both, "error: --param trial.time_limit: also given as --time-limit")
    proc = cli("trial", str(easy), "--planner", "mpso", "--dynamics", "kinematic", "--param", "trial.time_limit=3",
               "--param", "trial.stuck_time_s=7", *FAST, "--out", str(tmp_path / "t"), timeout=180)
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    trial = json.loads((tmp_path / "t" / "result.json").read_text())["parameters"]["trial"]
    assert trial["time_limit_s"] == 3.0 and trial["stuck_time_s"] == 7.0
