"""The per-tick buffers (sim.trial.metrics.TrialBuffers) grow with the ticks run, never with the time limit.

A 500-robot grid plan gets a 1610 s limit: buffers sized by it were 0.8 GB before a tick ran, and growing
them by copying held the old and the new rows at once (issue 25's 2.14 GB peak). Here: rows kept exactly
through in-place growth (and through the copy taken when a view is alive), the last row reused at the
capacity, and one real trial whose buffers hold the same rows under a 60 s and a 3600 s limit.
"""

from __future__ import annotations

import golden_results as gr
import numpy as np

from epso.scenario import scenario_from_dict
from sim.trial import run_settings
from sim.trial.loop import run_loop
from sim.trial.metrics import FIRST_ROWS, GROWTH, TrialBuffers
from sim.trial.run import trial_stages


def _fill(b: TrialBuffers, ticks: int, n_robots: int) -> None:
    for k in range(ticks):
        b.record(np.full((n_robots, 2), float(k)), np.full(n_robots, k + 0.5), float(-k), float(2 * k))


def test_buffers_start_small_grow_by_a_fraction_and_keep_every_row() -> None:
    b = TrialBuffers.allocate(10**6, 4)
    assert len(b.positions) == FIRST_ROWS
    _fill(b, 5000, 4)
    assert b.count == 5000 and 5000 <= len(b.positions) <= 5000 * GROWTH + 1
    k = np.arange(5000.0)
    assert np.array_equal(b.trajectory()[:, 2, 1], k) and np.array_equal(b.cross_track[:5000, 3], k + 0.5)
    assert np.array_equal(b.yaw[:5000, 0], -k) and np.array_equal(b.speed[:5000, 1], 2 * k)
    assert b.positions.flags.owndata  # grown in place, not a copy with a base


def test_growth_with_a_view_alive_copies_and_leaves_the_view_intact() -> None:
    b = TrialBuffers.allocate(10**6, 2)
    _fill(b, FIRST_ROWS, 2)
    view = b.positions[:3]
    _fill(b, 10, 2)  # the 257th row needs a growth while ``view`` holds the first block
    assert len(b.positions) > FIRST_ROWS and view.base is not b.positions
    assert np.array_equal(view[:, 0, 0], [0.0, 1.0, 2.0]) and np.array_equal(b.positions[:3, 0, 0], [0.0, 1.0, 2.0])
    assert np.array_equal(b.positions[FIRST_ROWS:FIRST_ROWS + 10, 1, 0], np.arange(10.0))


def test_at_the_capacity_the_last_row_is_rewritten() -> None:
    b = TrialBuffers.allocate(300, 1)
    _fill(b, 310, 1)
    assert len(b.positions) == 300 and b.count == 300
    assert b.positions[298, 0, 0] == 298.0 and b.positions[299, 0, 0] == 309.0


def _buffer_rows(limit: float) -> tuple[int, int, str]:
    """(rows allocated, ticks recorded, status of the monitor) of the two-robot easy floor on the twin."""
    scenario = scenario_from_dict(gr.EASY)
    paths = [np.array([[3.0, 10.0], [3.0, 15.0], [17.0, 15.0], [17.0, 10.0]]), np.array([[3.0, 3.0], [17.0, 3.0]])]
    settings = run_settings(dynamics="kinematic", avoidance="none", time_limit_s=limit)
    _, st = trial_stages(scenario, "straight", 0, settings=settings, plan=paths)
    run_loop(st.backend, st.track, st.avoid, st.monitor, st.feed, None, None, limit, st.real)
    b = st.monitor.buffers
    return len(b.positions), b.count, "all home" if st.monitor.reached.all() else "not home"


def test_a_trials_buffers_follow_its_ticks_not_its_time_limit() -> None:
    short, long = _buffer_rows(60.0), _buffer_rows(3600.0)
    assert short[2] == long[2] == "all home"
    assert short == long  # same ticks, same rows: the 60x longer limit reserved nothing
    rows, ticks, _ = long
    assert ticks < 60.0 * 25 and rows <= max(FIRST_ROWS, ticks * GROWTH + 1)


def test_trim_keeps_the_rows_in_place_or_copies_them_past_a_view() -> None:
    b = TrialBuffers.allocate(10**6, 3)
    _fill(b, 700, 3)
    assert len(b.positions) > 700
    b.trim()  # no view alive: in place (owns its data, no base), only the recorded rows
    assert b.positions.shape == (700, 3, 2) and b.speed.shape == (700, 3) and b.capacity == 700
    assert b.positions.flags.owndata and b.positions.base is None
    assert np.array_equal(b.trajectory()[:, 1, 0], np.arange(700.0)) and np.array_equal(b.yaw[:, 2], -np.arange(700.0))
    c = TrialBuffers.allocate(10**6, 2)
    _fill(c, 300, 2)
    view = c.cross_track[:10]
    c.trim()  # a view alive: the rows are copied, the view keeps its data
    assert c.cross_track.shape == (300, 2) and np.array_equal(view[:, 0], np.arange(10) + 0.5)


def test_a_trials_result_holds_its_trimmed_rows_read_only() -> None:
    from epso.scenario import load_scenario
    from sim.trial import run_trial

    s = load_scenario("thesis-env1")
    r = run_trial(s, "straight", 0, settings=run_settings(dynamics="kinematic", time_limit_s=5.0),
                  plan=[np.array([rb.start, rb.goal], float) for rb in s.robots])
    assert r.trajectory.shape[1:] == (3, 2) and 120 <= r.trajectory.shape[0] <= 130  # 5 s of 25 Hz ticks
    assert not r.trajectory.flags.writeable and r.trajectory.base is not None
    assert r.trajectory.base.shape == r.trajectory.shape  # no growth slack kept alive behind it
