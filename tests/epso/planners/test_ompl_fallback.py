"""OMPL baselines in corridors that validate but that radius + clearance_margin_m closes (issue 23
item 12): the plan falls back to the smallest margin the robot fits, says so, and reaches the goal."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cliutil import cli, write_yaml


def corridor(tmp_path: Path, gap: float) -> Path:
    """A 14 m corridor ``gap`` metres wide between two shelves, one robot through it."""
    lo, hi = 5 - gap / 2, 5 + gap / 2
    return write_yaml(tmp_path / "corridor.yaml", {
        "name": "corridor", "world": {"width": 30, "height": 10},
        "obstacles": [{"kind": "box", "min": [8, hi], "max": [22, 9]}, {"kind": "box", "min": [8, 1], "max": [22, lo]}],
        "robots": [{"name": "r1", "start": [3, 5], "goal": [27, 5]}],
    })


@pytest.mark.parametrize("planner", ["bit-star", "rrt-star"])
@pytest.mark.parametrize("gap", [1.2, 1.3])
def test_narrow_corridor_plans_at_the_margin_the_robot_fits(tmp_path: Path, planner: str, gap: float) -> None:
    f = corridor(tmp_path, gap)
    assert cli("validate", f).returncode == 0
    proc = cli("plan", f, "--planner", planner, "--json")
    assert proc.returncode == 0, proc.stderr  # was plan_failed with an empty path
    robot = json.loads(proc.stdout)["robots"][0]
    assert robot["reached_goal"] and robot["collision_free"] and len(robot["path"]) >= 2
    if gap < 1.25:  # 0.35 + 0.2 (+ half a 0.1 m cell's diagonal) closes 1.2 m; 1.3 m stays open on this raster
        assert robot["note"].startswith("clearance_margin_m 0.2: radius 0.35 + margin closes the way")
        assert "note: r1: clearance_margin_m 0.2" in cli("plan", f, "--planner", planner).stdout


def test_a_wide_corridor_keeps_the_asked_margin_and_no_note(tmp_path: Path) -> None:
    proc = cli("plan", corridor(tmp_path, 2.0), "--planner", "bit-star", "--json")
    assert proc.returncode == 0 and "note" not in json.loads(proc.stdout)["robots"][0]
