"""The tracker finds the segment at an arc length in the packed arc, not as s / ds.

Paths are resampled every ds of the original polyline's arc length, and the packed arc is the
sum of the chords between the samples, which falls behind i * ds after every curve. The lookup
the kernels had (segment ``int(s / ds)``) then picked a segment too early on a curved plan and
extrapolated past its end: look-ahead points centimetres off the path and, near the end, off
its end (an ADG floor's robot turned in place on such a point until it was declared stuck).
Straight paths, whose chords are ds, keep the old values.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from epso.planners import plan
from sim.control.pursuit import ControllerState, PathSet, PursuitParams, pack_paths, point_at, pursuit_step


def by_index(ps: PathSet, r: int, s: float) -> tuple[np.ndarray, np.ndarray]:
    """The lookup this replaced, in numpy: segment int(s / ds), as if arc[r, i] were i * ds."""
    s = min(max(s, 0.0), float(ps.length[r]))
    i = min(int(s * (1.0 / ps.ds)), int(ps.last[r]))
    d = ps.points[r, i + 1] - ps.points[r, i] if i + 1 < ps.points.shape[1] else np.zeros(2)
    seg2 = max(float(d @ d), 1e-12)
    frac = (s - ps.arc[r, i]) / (math.sqrt(seg2) if seg2 > 1e-11 else np.inf)
    return np.array([ps.points[r, i, 0] + frac * d[0], ps.points[r, i, 1] + frac * d[1]]), ps.tangents[r, i]


def off_path(p: np.ndarray, poly: np.ndarray) -> float:
    """Distance (m) of point p from the polyline poly (N, 2)."""
    a, d = poly[:-1], np.diff(poly, axis=0)
    t = np.clip(((p - a) * d).sum(1) / np.maximum((d * d).sum(1), 1e-18), 0.0, 1.0)
    return float(np.hypot(*(a + t[:, None] * d - p).T).min())


@pytest.fixture(scope="module")
def curved() -> PathSet:
    """The mpso plan of thesis-env1, seed 0 (three smoothed, curved paths), packed as a trial packs it."""
    return pack_paths([np.asarray(r.path, float) for r in plan("thesis-env1", "mpso", 0).robots])


def test_the_packed_arc_falls_behind_i_ds_on_a_curved_plan(curved):
    r = np.arange(curved.n_robots)
    lag = (curved.last - 1) * curved.ds - curved.arc[r, curved.last - 1]  # before the shorter last chord
    assert lag.max() > 0.05  # measured 6.3 cm: int(s / ds) then names a segment before s's own


def test_points_on_a_curved_path_lie_on_it_where_the_index_lookup_was_centimetres_off(curved):
    new_off, old_off = [], []
    for s in np.linspace(0.0, curved.length.max(), 700):
        pts, _ = point_at(curved, np.minimum(np.full(curved.n_robots, s), curved.length))
        for r in range(curved.n_robots):
            poly = curved.points[r, : curved.last[r] + 1]
            sr = min(s, float(curved.length[r]))
            new_off.append(off_path(pts[r], poly))
            old_off.append(off_path(by_index(curved, r, sr)[0], poly))
    assert max(new_off) < 1e-9
    assert max(old_off) > 5e-3  # measured 1.1 cm (robot 1)


def test_the_lookahead_point_near_the_end_is_the_path_end(curved):
    """A robot on its path 0.3 m before the end, standing: the look-ahead (0.6 m) is clamped to the
    path end, which the pursuit's target now is; the index lookup put it up to 9 mm beyond."""
    R = curved.n_robots
    s0 = curved.length - 0.3
    pts, tan = point_at(curved, s0)
    pose = np.column_stack([pts, np.arctan2(tan[:, 1], tan[:, 0])])
    state = ControllerState(s0.copy(), np.zeros(R, bool), np.zeros(R, bool), np.zeros(R))
    cmd, _ = pursuit_step(PursuitParams(), curved, state, pose, np.zeros(R), 0.04)
    end = curved.points[np.arange(R), curved.last]
    np.testing.assert_allclose(cmd.target, end, rtol=0, atol=1e-12)
    old_gap = [np.hypot(*(by_index(curved, r, float(curved.length[r]))[0] - end[r])) for r in range(R)]
    assert max(old_gap) > 5e-3  # measured 8.8 mm


STRAIGHT = [np.array([[0.0, 0.0], [7.3, 0.0]]), np.array([[1.0, 2.0], [4.1, -3.3]]),
            np.array([[0.5, 0.5], [0.5, 4.5], [3.5, 4.5]])]  # the last a grid path: corners on the samples


def test_straight_paths_give_the_old_values():
    ps = pack_paths(STRAIGHT)
    for s in np.random.default_rng(1).uniform(-0.5, 7.5, 3000):
        pts, tan = point_at(ps, np.full(ps.n_robots, s))
        for r in range(ps.n_robots):
            p, t = by_index(ps, r, s)
            np.testing.assert_array_equal(pts[r], p)
            np.testing.assert_array_equal(tan[r], t)


def test_straight_paths_on_the_samples_within_an_ulp():
    """At s = k * ds the float chord sum and s / ds may round to neighbouring segments: the same
    point from either end of its segment, a few 1e-16 m apart."""
    ps = pack_paths(STRAIGHT)
    for s in np.arange(0, 75) * ps.ds:
        pts, tan = point_at(ps, np.full(ps.n_robots, s))
        for r in range(ps.n_robots):
            p, t = by_index(ps, r, float(s))
            np.testing.assert_allclose(pts[r], p, rtol=0, atol=1e-14)
            np.testing.assert_allclose(tan[r], t, rtol=0, atol=1e-14)
