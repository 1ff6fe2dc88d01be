"""`validate` catches scenarios that load but cannot run: overlapping robots, unreachable goals,
starts pressed into a wall (issue 11, item 6). Every case goes through the real CLI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from epso.maps.reachability import unreachable_robots
from epso.scenario import load_scenario, scenario_from_dict

BASE = {
    "name": "two-robots",
    "world": {"width": 20, "height": 12, "walls": True, "wall_thickness": 0.5},
    "obstacles": [{"kind": "box", "name": "shelf", "min": [9, 3], "max": [11, 9]}],
    "robots": [
        {"name": "robot1", "start": [3, 3], "goal": [17, 3]},
        {"name": "robot2", "start": [3, 8], "goal": [17, 8]},
    ],
}
# A closed room (four boxes) around robot2's goal: loads, but no path leads in.
WALLED_GOAL = {
    **BASE,
    "name": "walled-goal",
    "obstacles": [
        {"kind": "box", "name": "room-s", "min": [14, 6], "max": [19, 6.5]},
        {"kind": "box", "name": "room-n", "min": [14, 10], "max": [19, 10.5]},
        {"kind": "box", "name": "room-w", "min": [14, 6], "max": [14.5, 10.5]},
    ],
}


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True, timeout=120)


def write(tmp_path: Path, data: dict, **robots: list[float]) -> Path:
    """Write ``data`` with robot fields replaced, e.g. write(p, BASE, robot2_start=[3.3, 3])."""
    data = yaml.safe_load(yaml.safe_dump(data))
    for key, value in robots.items():
        name, field = key.rsplit("_", 1)
        next(r for r in data["robots"] if r["name"] == name)[field] = value
    path = tmp_path / "floor.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def one_error_line(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def test_overlapping_starts_name_both_robots(tmp_path: Path) -> None:
    line = one_error_line(run_cli("validate", str(write(tmp_path, BASE, robot2_start=[3.3, 3]))))
    assert "robots[1].start" in line and "robot2" in line and "robot1" in line and "overlaps" in line
    assert "0.30 m apart" in line and "0.7 m" in line


def test_shared_goal_is_rejected(tmp_path: Path) -> None:
    line = one_error_line(run_cli("validate", str(write(tmp_path, BASE, robot2_goal=[17, 3]))))
    assert "robots[1].goal" in line and "robot1's goal" in line and "robot2's goal" in line


def test_robots_exactly_two_radii_apart_are_fine(tmp_path: Path) -> None:
    proc = run_cli("validate", str(write(tmp_path, BASE, robot2_start=[3.7, 3])))
    assert proc.returncode == 0 and proc.stdout.strip().endswith("ok"), proc.stderr


def test_start_against_the_wall_says_too_close_to_the_wall(tmp_path: Path) -> None:
    # 0.3 m from the world edge: inside the 0.5 m wall, which lies inside the world.
    line = one_error_line(run_cli("validate", str(write(tmp_path, BASE, robot1_start=[0.3, 3]))))
    assert "robots[0].start: too close to the wall" in line and "inside an obstacle" not in line
    assert "0.85 m from the world edge" in line
    line = one_error_line(run_cli("validate", str(write(tmp_path, BASE, robot1_goal=[17, 0.7]))))
    assert "robots[0].goal: too close to the wall" in line


def test_unreachable_goal_fails_validate_unless_allowed(tmp_path: Path) -> None:
    path = write(tmp_path, WALLED_GOAL)
    line = one_error_line(run_cli("validate", str(path)))
    assert "robots[1].goal" in line and "robot2's goal [17.0, 8.0] cannot be reached" in line
    proc = run_cli("validate", str(path), "--allow-unreachable")
    assert proc.returncode == 0 and "ok" in proc.stdout, proc.stderr
    assert "robot2: goal unreachable" in proc.stdout


def test_loading_does_not_run_the_reachability_check() -> None:
    """Library loading stays cheap and deliberate trap scenarios still load (plan and trial use them)."""
    s = scenario_from_dict(WALLED_GOAL)
    assert unreachable_robots(s) == ["robot2"]
    assert unreachable_robots(scenario_from_dict(BASE)) == []


def test_reachability_sees_a_gap_narrower_than_the_robot() -> None:
    """A 0.6 m gap in a wall stops a 0.7 m robot; a 1.2 m gap lets it through."""

    def split(gap: float) -> list[str]:
        wall = [{"kind": "box", "name": "low", "min": [9, 0], "max": [10, 6 - gap / 2]},
                {"kind": "box", "name": "high", "min": [9, 6 + gap / 2], "max": [10, 12]}]
        return unreachable_robots(scenario_from_dict({**BASE, "obstacles": wall}))

    assert split(0.6) == ["robot1", "robot2"]
    assert split(1.2) == []


@pytest.mark.parametrize("name", ["thesis-env1", "thesis-env2", "thesis-env3"])
def test_thesis_maps_are_reachable(name: str) -> None:
    assert unreachable_robots(load_scenario(name)) == []


def test_check_stays_bounded_on_a_500_m_world() -> None:
    """The check coarsens its raster on huge worlds (at most MAX_CHECK_CELLS cells), so it stays cheap."""
    from epso.maps.reachability import MAX_CHECK_CELLS, check_resolution

    big = scenario_from_dict({**BASE, "name": "big", "world": {"width": 500, "height": 500}, "obstacles": []})
    res = check_resolution(big.world)
    assert res > 0.1 and (500 / res) ** 2 <= MAX_CHECK_CELLS * 1.0001
    assert unreachable_robots(big) == []
