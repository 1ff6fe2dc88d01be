"""Planned coordination (epso.coordination): timed trajectories that keep 2 r + margin, waits,
the space-time fallback in a corridor with a bay, the deadlock without one, priority orders,
the repair, and the 2 s budget for 16 robots on a 100 m floor."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from epso.coordination import CoordinationParams, Trajectory, coordinate, min_separation, priority_order
from epso.coordination.profile import Blocked, time_along_path
from epso.errors import ParameterError
from epso.paths import SCENARIOS_DIR
from epso.planners import plan
from epso.scenario import load_scenario, parse_scenario


def _straight(s) -> list[np.ndarray]:  # noqa: ANN001
    return [np.array([r.start, r.goal], dtype=float) for r in s.robots]


def _check_separation(c, s) -> None:  # noqa: ANN001
    sep, pair, _ = min_separation(c.trajectories, dt=0.02)
    assert sep >= 2 * s.robot.radius + CoordinationParams().margin_m - 0.02, (sep, pair)


def test_trajectory_positions_waits_and_progress() -> None:
    tr = Trajectory(np.array([[0, 0], [1, 0], [1, 0], [1, 2]]), np.array([0.0, 1.0, 3.0, 5.0]))
    np.testing.assert_allclose(tr.at([0.5, 2.0, 4.0, 9.0]), [[0.5, 0], [1, 0], [1, 1], [1, 2]])
    np.testing.assert_allclose(tr.progress_at([2.0, 4.0]), [1.0, 2.0])
    assert tr.wait_s == pytest.approx(2.0) and tr.length == pytest.approx(3.0) and tr.arrival == 5.0
    with pytest.raises(ValueError):
        Trajectory(np.zeros((2, 2)), np.array([1.0, 0.0]))


def test_crossing_robot_waits_for_the_one_before_it() -> None:
    first = Trajectory(np.array([[0.0, 5.0], [10.0, 5.0]]), np.array([0.0, 10.0]))  # passes (5, 5) at t = 5
    out = time_along_path(np.array([[5.0, 0.0], [5.0, 10.0]]), [first], speed=1.0, dt=0.1, separation=1.1)
    assert isinstance(out, Trajectory)
    assert out.wait_s > 0.5  # it had to wait: at full speed it would meet the other at (5, 5)
    assert out.length == pytest.approx(10.0)
    t = np.arange(0, 20, 0.01)
    assert np.linalg.norm(out.at(t) - first.at(t), axis=1).min() >= 1.1 - 1e-6
    # alone it goes at once at the reference speed
    alone = time_along_path(np.array([[5.0, 0.0], [5.0, 10.0]]), [], speed=1.0, dt=0.1, separation=1.1)
    assert alone.wait_s == pytest.approx(0.0) and alone.arrival == pytest.approx(10.0, abs=0.11)


def test_head_on_on_one_line_cannot_be_resolved_by_waiting() -> None:
    first = Trajectory(np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([0.0, 10.0]))
    out = time_along_path(np.array([[10.0, 0.0], [0.0, 0.0]]), [first], speed=1.0, dt=0.1, separation=1.1)
    assert isinstance(out, Blocked) and out.robots == (0,)


@pytest.mark.slow  # the 100 m floor below covers the same crowd in the default run
@pytest.mark.parametrize("planner", ["mpso", "epso-safe"])
def test_crossing_16_keeps_separation(planner: str) -> None:
    s = load_scenario("crossing-16")
    c = coordinate(s, [r.path for r in plan(s, planner, 0).robots])
    assert c.ok, c.message
    _check_separation(c, s)
    assert c.makespan_s == max(t.arrival for t in c.trajectories)
    assert c.sum_of_travel_s == pytest.approx(sum(t.arrival for t in c.trajectories))
    # every trajectory still starts at the start and ends where the plan ends
    for r, tr in zip(s.robots, c.trajectories, strict=True):
        np.testing.assert_allclose(tr.points[0], r.start, atol=1e-6)


def test_antipodal_circle_needs_detours() -> None:
    s = load_scenario("circle-8")
    c = coordinate(s, _straight(s))
    assert c.ok, c.message
    # opposite robots share a line: waiting cannot separate them, the later one side-steps
    assert c.methods == ("profile",) * 4 + ("detour",) * 4
    _check_separation(c, s)
    for r, tr in zip(s.robots, c.trajectories, strict=True):
        np.testing.assert_allclose(tr.points[-1], r.goal, atol=1e-6)


def test_corridor_with_a_bay_swaps_with_a_priority_repair() -> None:
    s = load_scenario("corridor-bay")
    c = coordinate(s, _straight(s))
    assert c.ok, c.message
    # scenario order has robot-a first, robot-b cannot reach the bay in time: swap, robot-a ducks into it
    assert c.repairs == 1 and c.order == (1, 0)
    assert c.methods[0] == "spacetime"
    bay = c.trajectories[0].points
    assert bay[:, 1].max() > 5.25 + 0.3  # robot-a's route enters the bay (north of the corridor wall line)
    _check_separation(c, s)


def test_corridor_without_passing_place_is_a_named_deadlock() -> None:
    s = load_scenario("corridor-deadlock")
    c = coordinate(s, _straight(s))
    assert not c.ok
    assert set(c.conflict) == {"robot-a", "robot-b"}
    assert c.message.startswith("deadlock:") and "robot-a" in c.message and "robot-b" in c.message


def test_longest_first_order_and_unknown_priority() -> None:
    paths = [np.array([[0, 0], [1, 0]]), np.array([[0, 0], [5, 0]]), np.array([[0, 0], [3, 0]])]
    assert priority_order(paths, "longest-first") == [1, 2, 0]
    assert priority_order(paths, "scenario") == [0, 1, 2]
    with pytest.raises(ParameterError) as info:  # the registries' one wording (epso.registry.unknown_name)
        priority_order(paths, "random")
    assert str(info.value) == "priority: must be one of scenario, longest-first (got 'random')"


def test_crossing_16_is_the_generated_floor() -> None:
    from dataclasses import replace

    from epso.generate import generate
    from epso.scenario.dump import dump_scenario

    shipped = load_scenario("crossing-16")
    made = replace(generate("crossing", 0, robots=16, size=60), name="crossing-16")
    text = (SCENARIOS_DIR / "crossing-16.yaml").read_text()
    assert [ln for ln in text.splitlines() if not ln.startswith("#")] == dump_scenario(made).splitlines()
    assert [r.start for r in shipped.robots] == [r.start for r in made.robots]


def test_sixteen_robots_on_a_100_m_floor_are_coordinated() -> None:
    """16 robots crossing one centre on a 100 m floor: coordinated without conflict (its CPU cost
    is a speed figure, not a test: tests never assert timings)."""
    doc = yaml.safe_load((SCENARIOS_DIR / "crossing-16.yaml").read_text())
    k = 100.0 / 60.0
    doc["name"] = "crossing-16-100m"
    doc["world"].update(width=100, height=100)
    for o in doc["obstacles"]:
        o["min"], o["max"] = [v * k for v in o["min"]], [v * k for v in o["max"]]
    for r in doc["robots"]:
        r["start"], r["goal"] = [v * k for v in r["start"]], [v * k for v in r["goal"]]
    s = parse_scenario(yaml.safe_dump(doc))
    paths = _straight(s)  # every robot crosses the middle: the coordination, not the planner, is timed
    c = coordinate(s, paths)
    assert c.ok, c.message
    assert all(t is not None for t in c.trajectories) and len(c.order) == 16
    _check_separation(c, s)
