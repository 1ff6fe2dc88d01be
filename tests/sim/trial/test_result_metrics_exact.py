"""Issue 25's scalable result metrics give exactly the floats of the code they replaced
(tests/helpers/result_metrics_reference.py). The compiled robot-robot metrics (sim.trial.pair_kernel):
on real kinematic trials of 8 and 16 robots driven straight at each other, on random walks up to 500
robots x 40 ticks (x 200 ticks slow-marked: the reference takes ~10-20 s), and with NaN positions (a
failed trial). Integrated jerk over blocks of robots: at 1, 64, 65 and 500 robots.
Exact equality, not a tolerance: the result JSON must not move."""

from __future__ import annotations

import numpy as np
import pytest
from result_metrics_reference import (
    executed_lengths_reference,
    integrated_jerk_reference,
    min_separations_reference,
    pairwise_reference,
    tracking_errors_reference,
)

from epso.scenario import load_scenario
from sim.trial import run_settings
from sim.trial.loop import run_loop
from sim.trial.metrics import executed_lengths, min_clearances, min_separations, tracking_errors
from sim.trial.nav_metrics import TTC_HORIZON_S, integrated_jerk
from sim.trial.run import trial_stages
from sim.trial.standard_metrics import _pairwise

DT, RADIUS = 0.04, 0.35


def _same(pos: np.ndarray, radius: float, dt: float) -> None:
    """Every robot-robot metric of ``pos`` (T, R, 2) equals the reference's, NaN for NaN."""
    ttc, near = _pairwise(pos, radius, dt)
    ref_ttc, ref_near = pairwise_reference(pos, radius, dt)
    assert np.array_equal(min_separations(pos), min_separations_reference(pos), equal_nan=True)
    assert np.array_equal(ttc, ref_ttc, equal_nan=True)
    assert np.array_equal(near, ref_near, equal_nan=True)


def _walk(ticks: int, robots: int, seed: int, side: float) -> np.ndarray:
    """Robots on a random walk (some standing still each tick) on a square of ``side`` metres."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(0.0, 0.03, (ticks, robots, 2))
    steps[rng.random((ticks, robots)) < 0.3] = 0.0
    return rng.uniform(0.0, side, (1, robots, 2)) + np.cumsum(steps, axis=0)


@pytest.mark.parametrize("case", ["circle-8", "crossing-16"])
def test_real_trials_give_the_reference_metrics(case: str) -> None:
    scenario = load_scenario(case)
    settings = run_settings(dynamics="kinematic", avoidance="none", time_limit_s=20.0)
    plan = [np.array([r.start, r.goal], dtype=float) for r in scenario.robots]  # straight through the crowd
    _, st = trial_stages(scenario, "straight", 0, settings=settings, plan=plan)
    run_loop(st.backend, st.track, st.avoid, st.monitor, st.feed, None, None, 20.0, st.real)
    pos = st.monitor.buffers.trajectory()
    assert pos.shape[0] > 100 and pos.shape[1] == len(scenario.robots)
    ttc, _ = _pairwise(pos, float(scenario.robot.radius), float(st.backend.dt))
    assert ttc.min() < TTC_HORIZON_S  # robots on collision course: the comparison means something
    _same(pos, float(scenario.robot.radius), float(st.backend.dt))


@pytest.mark.parametrize(("ticks", "robots", "side"), [(1, 1, 5.0), (2, 3, 2.0), (300, 5, 4.0), (100, 70, 20.0),
                                                       (40, 500, 67.0),
                                                       pytest.param(200, 500, 67.0, marks=pytest.mark.slow)])
def test_random_walks_give_the_reference_metrics(ticks: int, robots: int, side: float) -> None:
    _same(_walk(ticks, robots, ticks + robots, side), RADIUS, DT)


def test_nan_positions_give_nan_where_the_reference_did() -> None:
    pos = _walk(60, 16, 3, 3.0)
    pos[20:, 1] = np.nan
    pos[30, 5, 0] = np.nan
    _same(pos, RADIUS, DT)
    assert np.isnan(min_separations(pos)).all()


@pytest.mark.parametrize(("ticks", "robots"), [(3, 4), (200, 1), (200, 64), (200, 65), (300, 500)])
def test_blocked_jerk_gives_the_whole_array_floats(ticks: int, robots: int) -> None:
    rng = np.random.default_rng(robots)
    speed = rng.random((ticks, robots))
    yaw = np.cumsum(rng.normal(0.0, 0.4, (ticks, robots)), axis=0)  # wraps past pi: unwrap matters
    got, ref = integrated_jerk(speed, yaw, DT), integrated_jerk_reference(speed, yaw, DT)
    assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])


@pytest.mark.parametrize(("ticks", "robots"), [(1, 3), (2, 1), (200, 64), (200, 65), (200, 97), (300, 500)])
def test_blocked_lengths_and_tracking_errors_give_the_whole_array_floats(ticks: int, robots: int) -> None:
    rng = np.random.default_rng(robots + 1)
    traj = _walk(ticks, robots, robots, 30.0)
    cross = np.abs(rng.normal(0.0, 0.05, (ticks, robots)))
    assert np.array_equal(executed_lengths(traj), executed_lengths_reference(traj))
    got, ref = tracking_errors(cross), tracking_errors_reference(cross)
    assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])


class _Field:
    """Boxes and discs with a Scenario's two members that min_clearances reads."""

    def __init__(self, boxes: np.ndarray, circles: np.ndarray) -> None:
        self.obstacle_arrays = (boxes, circles)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        from epso.geometry import signed_distance

        return signed_distance(points, *self.obstacle_arrays)


class _Unpruned:
    """The same field showing only ``signed_distance``: min_clearances then takes every obstacle for every
    point in tick chunks (its path for other fields, the code before the pruning): the reference."""

    def __init__(self, field: object) -> None:
        self.signed_distance = field.signed_distance  # type: ignore[attr-defined]


@pytest.mark.parametrize("seed", range(40))
def test_pruned_clearances_give_the_unpruned_floats(seed: int) -> None:
    """Random boxes and discs, random walks through and into them (negative distances clip to 0), a NaN
    now and then: the per-block pruning leaves out only obstacles that cannot hold the least value."""
    rng = np.random.default_rng(seed)
    nb, nc = int(rng.integers(0, 60)), int(rng.integers(0, 5))
    lo = rng.uniform(0, 50, (nb, 2))
    field = _Field(np.hstack([lo, lo + rng.uniform(0.5, 6, (nb, 2))]),
                   np.hstack([rng.uniform(0, 50, (nc, 2)), rng.uniform(0.2, 2, (nc, 1))]))
    T, R = int(rng.integers(1, 900)), int(rng.integers(1, 9))
    traj = np.cumsum(rng.normal(0, 0.05, (T, R, 2)), axis=0) + rng.uniform(0, 50, (1, R, 2))
    if seed % 7 == 0:
        traj[int(rng.integers(0, T)), 0, 0] = np.nan
    got, ref = min_clearances(traj, field), min_clearances(traj, _Unpruned(field))
    assert np.array_equal(got, ref, equal_nan=True)


def test_pruned_clearances_on_the_500_robot_warehouse() -> None:
    """warehouse-10-20-10-2-1's 204 boxes (and walls), 500 robots walking from its random-1 starts: the
    same floats as every box for every point."""
    from pathlib import Path

    from epso.mapf import movingai_scenario

    data = Path(__file__).resolve().parents[2] / "data" / "movingai"
    sc = movingai_scenario(data / "warehouse-10-20-10-2-1.map", data / "warehouse-10-20-10-2-1-random-1.scen",
                           500, 1.0)
    starts = np.array([r.start for r in sc.robots], float)
    traj = starts[None] + np.cumsum(np.random.default_rng(5).normal(0, 0.04, (300, 500, 2)), axis=0)
    got, ref = min_clearances(traj, sc), min_clearances(traj, _Unpruned(sc))
    assert np.array_equal(got, ref) and (got == 0).any() and (got > 0.3).any()  # some walk into shelves
