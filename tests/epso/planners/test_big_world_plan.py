"""epso-safe on a 500 x 500 m world (issue 23 item 11), via the CLI: it reaches every goal, and a
PSO plan that stops short names the limit that stopped it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

BIG = Path(__file__).resolve().parents[2] / "data" / "big500.yaml"


def _plan(*args: str) -> subprocess.CompletedProcess:
    """``epso-sim plan big500.yaml ARGS`` in a subprocess."""
    return subprocess.run([sys.executable, "-m", "sim.cli", "plan", str(BIG), *args],
                          capture_output=True, text=True, timeout=300)


def test_epso_safe_reaches_every_goal_on_a_500_m_world() -> None:
    """The waypoint budget grows with the geodesic distance: 100 waypoints of 5 m stopped r1, r2 short."""
    r = _plan("--planner", "epso-safe")
    assert r.returncode == 0, r.stdout[-800:] + r.stderr[-400:]
    rows = [ln.split() for ln in r.stdout.splitlines() if ln.startswith("r")]
    assert [row[1] for row in rows if row[0] in ("r1", "r2", "r3")] == ["True"] * 3


def test_a_short_plan_names_the_waypoint_budget() -> None:
    """Stopping short is never silent: the note names max_waypoints and the search radius."""
    r = _plan("--planner", "mpso", "--param", "max_waypoints=5")
    assert r.returncode == 1
    assert "note: r1: stopped short of the goal: the waypoint budget ran out (max_waypoints=5" in r.stdout
    assert "search_radius_m=5 m" in r.stdout
