"""Timed tracking (sim.control.timed): the speed law, cusp splitting, and a unicycle that
keeps to a schedule with a wait and a cusp (into a bay and out again)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.control.pursuit import PursuitParams
from sim.control.timed import Reference, TimedTracker, TimingParams, cusp_indices, timed_speed


def test_speed_law_catches_up_waits_and_keeps_curvature() -> None:
    p = TimingParams(gain=1.5, catch_up_speed=1.3)
    s_ref = np.array([5.0, 5.0, 5.0])
    progress = np.array([4.0, 5.0, 5.5])  # behind by 1 m, on time, ahead
    v_ref = np.array([0.7, 0.7, 0.0])
    v, w = timed_speed(p, s_ref, v_ref, progress, np.full(3, 1.3), np.full(3, 0.65), np.zeros(3, bool))
    np.testing.assert_allclose(v, [1.3, 0.7, 0.0])  # capped catch-up, on time, waits
    np.testing.assert_allclose(w / np.maximum(v, 1e-9) * (v > 0), [0.5, 0.5, 0.0])  # curvature kept
    # an in-place rotation goes on while waiting
    v, w = timed_speed(p, s_ref, v_ref, progress, np.zeros(3), np.full(3, 1.0), np.ones(3, bool))
    np.testing.assert_allclose(w, 1.0)


def test_reference_progress_with_a_wait() -> None:
    ref = Reference.from_timed_paths([np.array([[0, 0], [2, 0], [2, 0], [4, 0]])], [[0.0, 2.0, 5.0, 7.0]])
    np.testing.assert_allclose(ref.progress(1.0), [1.0])
    np.testing.assert_allclose(ref.progress(4.0), [2.0])
    np.testing.assert_allclose(ref.speed(3.0, 0.1), [0.0], atol=1e-6)
    assert ref.makespan == pytest.approx(7.0)
    with pytest.raises(ValueError, match="timing"):
        Reference.from_timed_paths([np.zeros((3, 2))], [[0.0, 1.0]])


def test_cusps_found_where_the_path_turns_back_only() -> None:
    bay = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 1], [2.2, 0.2], [3, 0], [4, 0]])
    assert cusp_indices(bay) == [4]  # the last point of the wait in the bay
    assert cusp_indices(np.array([[0, 0], [1, 0], [1, 1], [2, 1]])) == []  # right angles are not cusps
    zigzag = np.array([[0, 0], [0.25, 0.25], [0.5, 0], [0.75, 0.25], [1.0, 0]])  # grid steps
    assert cusp_indices(zigzag) == []


def _drive(tracker: TimedTracker, pose: np.ndarray, seconds: float, dt: float = 0.04) -> tuple[list, np.ndarray]:
    """Ideal unicycle following the tracker; returns (t, pose, progress, arrived) per tick."""
    log = []
    speed = np.zeros(len(pose))
    for n in range(int(seconds / dt)):
        t = n * dt
        cmd, progress, arrived = tracker.step(pose, speed, dt, t)
        speed = cmd.v
        pose = pose + dt * np.column_stack([cmd.v * np.cos(pose[:, 2]), cmd.v * np.sin(pose[:, 2]), cmd.omega])
        log.append((t, pose.copy(), progress.copy(), arrived.copy()))
    return log, pose


def test_unicycle_keeps_to_the_schedule_through_a_wait_and_a_bay() -> None:
    # 5 m east, up 1 m into a bay, wait there 10 s, back down and on to x = 10
    path = np.array([[0, 0], [5, 0], [5, 1], [5, 1], [5.05, 0.0], [10, 0]])
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(seg / 0.7)])
    times[3:] += 10.0  # the wait
    tracker = TimedTracker(TimingParams(), PursuitParams(), [path], [times])
    log, pose = _drive(tracker, np.array([[0.0, 0.0, 0.0]]), times[-1] + 15.0)
    ys = np.array([p[0, 1] for _, p, _, _ in log])
    t = np.array([x[0] for x in log])
    assert ys.max() > 0.75  # into the bay, up to the pursuit's stop tolerance (a cusp cut short stays near y = 0.45)
    in_bay = (t > times[2] + 2.0) & (t < times[3] - 0.5)
    assert np.all(ys[in_bay] > 0.7)  # and waited there
    lag = np.array([tracker.ref.progress(x)[0] - pr[0] for x, _, pr, _ in log])
    assert np.abs(lag[t < times[-1]]).max() < 0.9  # never far off the schedule
    assert log[-1][3][0] and np.hypot(pose[0, 0] - 10.0, pose[0, 1]) < 0.25
