"""Occupancy raster and distance field agree with brute-force geometry."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epso.errors import ParameterError
from epso.maps.occupancy import build_grid
from epso.scenario import load_scenario, scenario_from_dict

W, H = 30.0, 20.0


def brute_clearance(points: np.ndarray, boxes: list, circles: list) -> np.ndarray:
    """Distance to the nearest obstacle surface by dense sampling of every boundary (0 inside)."""
    samples = []
    for (x0, y0), (x1, y1) in boxes:
        t = np.linspace(0, 1, 400)
        samples += [np.c_[x0 + t * (x1 - x0), np.full_like(t, y)] for y in (y0, y1)]
        samples += [np.c_[np.full_like(t, x), y0 + t * (y1 - y0)] for x in (x0, x1)]
    for (cx, cy), r in circles:
        a = np.linspace(0, 2 * np.pi, 1200)
        samples.append(np.c_[cx + r * np.cos(a), cy + r * np.sin(a)])
    surface = np.vstack(samples)
    d = np.linalg.norm(points[:, None] - surface[None], axis=2).min(axis=1)
    inside = np.zeros(len(points), dtype=bool)
    for (x0, y0), (x1, y1) in boxes:
        inside |= (points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0) & (points[:, 1] <= y1)
    for (cx, cy), r in circles:
        inside |= np.hypot(points[:, 0] - cx, points[:, 1] - cy) <= r
    return np.where(inside, 0.0, d)


boxes_st = st.lists(
    st.tuples(
        st.floats(2, W - 8), st.floats(2, H - 8), st.floats(0.5, 5), st.floats(0.5, 5)
    ).map(lambda b: ((b[0], b[1]), (b[0] + b[2], b[1] + b[3]))),
    min_size=0,
    max_size=4,
)
circles_st = st.lists(
    st.tuples(st.floats(5, W - 5), st.floats(5, H - 5), st.floats(0.3, 3.5)).map(
        lambda c: ((c[0], c[1]), c[2])
    ),
    min_size=0,
    max_size=3,
)


def make(boxes: list, circles: list):
    obstacles = [{"kind": "box", "min": list(a), "max": list(b)} for a, b in boxes]
    obstacles += [{"kind": "circle", "center": list(c), "radius": r} for c, r in circles]
    return scenario_from_dict(
        {
            "name": "random",
            "world": {"width": W, "height": H, "walls": False},
            "obstacles": obstacles,
            # A robot somewhere free; placement checks are not what is tested here.
            "robots": [{"name": "r", "start": [0.5, 0.5], "goal": [W - 0.5, H - 0.5]}],
            "robot": {"radius": 0.15},
        }
    )


def free_corners(boxes: list, circles: list) -> bool:
    pts = np.array([[0.5, 0.5], [W - 0.5, H - 0.5]])
    return bool((brute_clearance(pts, boxes, circles) > 0.2).all())


@settings(max_examples=25, deadline=None)
@given(boxes=boxes_st, circles=circles_st, seed=st.integers(0, 2**16))
def test_clearance_matches_brute_force(boxes: list, circles: list, seed: int) -> None:
    if not (boxes or circles) or not free_corners(boxes, circles):
        return
    s = make(boxes, circles)
    pts = np.random.default_rng(seed).uniform([0, 0], [W, H], size=(200, 2))
    truth = brute_clearance(pts, boxes, circles)
    exact = s.clearance(pts)
    np.testing.assert_allclose(exact, truth, atol=0.03)  # boundary sampling error only
    grid = build_grid(s, resolution=0.1)
    approx = grid.clearance(pts)
    assert np.abs(approx - truth).max() <= 0.1 + 1e-9  # one cell
    assert (s.is_occupied(pts) == (truth == 0)).all()
    centres = grid.cell_centers().reshape(-1, 2)
    assert (grid.occupied.ravel() == s.is_occupied(centres)).all()  # raster painting == exact test


def test_grid_raster_and_inflation_on_env1() -> None:
    s = load_scenario("thesis-env1")
    g = build_grid(s, resolution=0.5)
    assert g.shape == (200, 200)
    # Shelf-1 interior occupied, the centre of the map free, the wall occupied.
    assert g.is_occupied(np.array([[32, 70], [50, 50], [0.2, 50]])).tolist() == [True, False, True]
    inflated = g.inflate(1.0)
    assert inflated.sum() > g.occupied.sum()
    # A point 0.75 m left of shelf-1 (x = 29) is free but not for a 1 m disc.
    p = np.array([[28.25, 70.0]])
    assert g.points_free(p, 0.5).tolist() == [True]
    assert g.points_free(p, 1.0).tolist() == [False]


def test_segment_free() -> None:
    s = load_scenario("thesis-env1")
    g = build_grid(s)
    a = np.array([[50, 50], [20, 70], [50, 90]])
    b = np.array([[50, 55], [40, 70], [80, 90]])
    # straight in free space; through shelf-1 (x 29-35 at y 70); along the top, 9 m below the wall.
    assert g.segment_free(a, b, 0.35).tolist() == [True, False, True]
    assert g.segment_free([50, 90], [80, 90], 9.5).tolist() == [False]
    assert g.path_free(np.array([[50, 50], [50, 55], [52, 58]]), 0.35)


def test_outside_world_is_occupied_and_negative() -> None:
    g = build_grid(load_scenario("thesis-env1"), resolution=1.0)
    pts = np.array([[-1.0, 50.0], [50.0, 101.0]])
    assert g.is_occupied(pts).all()
    assert (g.signed_distance(pts) < 0).all()


def test_resolution_limits() -> None:
    s = load_scenario("thesis-env1")
    with pytest.raises(ParameterError, match="over the limit"):
        build_grid(s, resolution=0.001)
    with pytest.raises(ParameterError, match="resolution"):
        build_grid(s, resolution=float("nan"))


def test_vectorised_speed_budget() -> None:
    """10^5 clearance lookups in one call: the planner's budget per plan (loose bound, not a benchmark)."""
    g = build_grid(load_scenario("thesis-env2"))
    pts = np.random.default_rng(0).uniform(0, 100, size=(100_000, 2))
    c = g.clearance(pts)
    assert c.shape == (100_000,) and np.isfinite(c).all()
