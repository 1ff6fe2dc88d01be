"""The thesis maps in YAML match an independent rasterisation of the MATLAB Environment code."""

import numpy as np
import pytest

from epso.maps.occupancy import rasterize
from epso.scenario import load_scenario

END = 100

# Appendix A, Environment(value): the obs(rows, cols) = 1 assignments, 1-based inclusive.
MATLAB_RANGES = {
    "thesis-env1": [
        ((20, 40), (30, 35)),
        ((20, 40), (60, 65)),
        ((60, 80), (60, 65)),
        ((20, 25), (60, 75)),
        ((20, 40), (95, END)),
        ((60, 80), (95, END)),
        ((65, 75), (1, 20)),
        ((60, 80), (20, 25)),
    ],
    "thesis-env2": [
        ((60, 80), (10, 15)),
        ((65, 75), (1, 10)),
        ((20, 40), (85, 90)),
        ((25, 35), (90, END)),
        ((20, 40), (20, 25)),
        ((20, 25), (25, 40)),
        ((60, 80), (95, END)),
        ((75, 80), (85, 95)),
        ((20, 30), (60, 70)),
        ((80, 85), (35, 65)),
        ((75, 80), (35, 40)),
        ((75, 80), (60, 65)),
    ],
    "thesis-env3": [
        ((60, 75), (20, 23)),
        ((65, 70), (1, 20)),
        ((20, 40), (20, 23)),
        ((20, 40), (77, 80)),
        ((60, 80), (77, 80)),
        ((77, 80), (40, 60)),
        ((20, 23), (40, 60)),
        ((60, 80), (95, END)),
    ],
}
MATLAB_DISCS = {"thesis-env2": (50, 50, 5), "thesis-env3": (50, 50, 7)}  # (row, col, radius) in cells


def matlab_obs(name: str) -> np.ndarray:
    """obs(r, c) exactly as the MATLAB code builds it (row 1 = top), walls included."""
    obs = np.zeros((100, 100), dtype=bool)
    obs[0, :] = obs[-1, :] = obs[:, 0] = obs[:, -1] = True
    for (r1, r2), (c1, c2) in MATLAB_RANGES[name]:
        obs[r1 - 1 : r2, c1 - 1 : c2] = True
    if name in MATLAB_DISCS:
        rc, cc, radius = MATLAB_DISCS[name]
        rows, cols = np.meshgrid(np.arange(1, 101), np.arange(1, 101), indexing="ij")
        obs[(rows - rc) ** 2 + (cols - cc) ** 2 <= radius**2] = True
    return obs


def to_world_raster(obs: np.ndarray) -> np.ndarray:
    """MATLAB obs(r, c) -> world raster [iy, ix] with iy = 100 - r, ix = c - 1 (docs/design.md)."""
    return obs[::-1, :]


def circle_edge_cells(name: str) -> np.ndarray:
    """Cells whose centre lies within half a cell of a round shelf's rim (allowed to differ)."""
    mask = np.zeros((100, 100), dtype=bool)
    if name in MATLAB_DISCS:
        _, _, radius = MATLAB_DISCS[name]
        iy, ix = np.meshgrid(np.arange(100), np.arange(100), indexing="ij")
        d = np.hypot(ix + 0.5 - 49.5, iy + 0.5 - 50.5)
        mask = np.abs(d - radius) <= 0.75
    return mask


@pytest.mark.parametrize("name", sorted(MATLAB_RANGES))
def test_yaml_matches_matlab_cell_by_cell(name: str) -> None:
    ours = rasterize(load_scenario(name), resolution=1.0)
    theirs = to_world_raster(matlab_obs(name))
    assert ours.shape == (100, 100)
    diff = ours != theirs
    allowed = circle_edge_cells(name)
    bad = np.argwhere(diff & ~allowed)
    assert len(bad) == 0, f"{name}: {len(bad)} cells differ, first (iy, ix): {bad[:5].tolist()}"
    # The thesis maps are mostly free, with a realistic amount of shelving.
    assert 0.1 < ours.mean() < 0.3


def test_design_md_example_box() -> None:
    """docs/design.md: obs(20:40, 30:35) is the box x in [29, 35], y in [60, 81]."""
    s = load_scenario("thesis-env1")
    shelf = next(o for o in s.obstacles if o.name == "shelf-1")
    assert (shelf.min, shelf.max) == ((29, 60), (35, 81))


def test_issue_examples() -> None:
    env1 = load_scenario("thesis-env1")
    assert env1.is_occupied([[32, 70], [50, 50]]).tolist() == [True, False]
    env2 = load_scenario("thesis-env2")
    assert env2.is_occupied([[50, 51]]).tolist() == [True]
    walls = [[0.5, 50], [99.5, 50], [50, 0.5], [50, 99.5]]
    for name in MATLAB_RANGES:
        assert load_scenario(name).is_occupied(walls).all()


def test_thesis_robots_table_4_5() -> None:
    for name in MATLAB_RANGES:
        s = load_scenario(name)
        assert [(r.name, r.start, r.goal) for r in s.robots] == [
            ("robot1", (90, 50), (10, 10)),
            ("robot2", (10, 50), (90, 10)),
            ("robot3", (10, 90), (90, 90)),
        ]
