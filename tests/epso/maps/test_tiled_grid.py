"""The tiled distance field (big worlds) equals the dense one wherever it is exact, and stays lazy."""

import numpy as np
import pytest

from epso.maps.geodesic import MAX_GRAPH_CELLS, graph_resolution
from epso.maps.occupancy import OccupancyGrid, build_grid
from epso.maps.tiled import FAR_M, TILE_CELLS, TiledGrid, planning_grid
from epso.scenario import scenario_from_dict

YARD = {
    "name": "yard",
    "world": {"width": 70, "height": 60},
    "obstacles": [
        {"kind": "box", "min": [10, 10], "max": [12, 50]},
        {"kind": "box", "min": [30, 5], "max": [55, 6]},
        {"kind": "circle", "center": [45, 35], "radius": 4},
        {"kind": "box", "min": [25.55, 25.05], "max": [25.7, 40.3]},
    ],
    "robots": [{"name": "r1", "start": [5, 5], "goal": [65, 55]}],
}


@pytest.fixture(scope="module")
def yard():
    return scenario_from_dict(YARD)


def test_tiles_equal_the_dense_field_within_far(yard) -> None:
    dense = build_grid(yard, 0.1)
    tiled = TiledGrid(yard, 0.1)
    ny, nx = dense.shape
    rows, cols = np.mgrid[0:ny, 0:nx]
    got = tiled.cell_distance(rows, cols)
    near = np.abs(dense.distance) < FAR_M - 0.05
    assert near.mean() > 0.3 and (~near).mean() > 0.1  # both regimes are exercised
    assert np.array_equal(got[near], dense.distance[near])  # bit for bit where exact
    assert np.all(np.abs(got[~near]) == FAR_M - 0.05)  # the far field reads FAR_M (minus half a cell)
    pts = np.random.default_rng(0).uniform([0, 0], [70, 60], size=(5000, 2))
    d, t = dense.signed_distance(pts), tiled.signed_distance(pts)
    close = np.abs(d) < FAR_M - 0.3
    assert np.array_equal(d[close], t[close])
    a, b = pts[:200], pts[200:400]
    assert np.array_equal(dense.segment_free(a, b, 0.5), tiled.segment_free(a, b, 0.5))


def test_tiles_are_computed_only_where_asked(yard) -> None:
    tiled = TiledGrid(yard, 0.1)
    assert tiled.tiles_computed == 0
    tiled.signed_distance(np.array([[5.0, 5.0]]))
    assert tiled.tiles_computed == 1
    total = -(-600 // TILE_CELLS) * -(-700 // TILE_CELLS)
    assert total > 4


def test_planning_grid_is_dense_for_thesis_sized_worlds(yard) -> None:
    assert isinstance(planning_grid(yard, 0.1), OccupancyGrid)
    big = scenario_from_dict({**YARD, "world": {"width": 500, "height": 500}})
    grid = planning_grid(big, 0.1)
    assert isinstance(grid, TiledGrid) and grid.tiles_computed == 0


def test_graph_is_coarsened_only_on_huge_worlds() -> None:
    assert graph_resolution(100, 100, 0.25) == 0.25  # the thesis maps keep their graph
    res = graph_resolution(500, 500, 0.25)
    assert res > 0.25 and (500 / res) ** 2 <= MAX_GRAPH_CELLS * 1.0001
