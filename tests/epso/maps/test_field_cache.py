"""The signed distance field kept on disk (epso.maps.field_cache): a hit is the very array, bit for bit."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from epso.maps import field_cache
from epso.maps.field_cache import cached_field
from epso.maps.occupancy import build_grid, signed_field
from epso.scenario.model import parse_scenario

FLOOR = """\
name: cache-floor
world: {width: 16, height: 10}
obstacles:
  - {kind: box, name: shelf, min: [4, 2], max: [6, 5]}
  - {kind: circle, name: post, center: [9, 6], radius: 0.7}
robots:
  - {name: r1, start: [2, 2], goal: [13, 8]}
"""


def _occ(seed: int) -> np.ndarray:
    occ = np.zeros((40, 60), bool)
    occ[10 + seed:20, 15:30 + seed] = True
    return occ


def _fail() -> np.ndarray:
    raise AssertionError("a hit must not compute the field")


def test_a_fresh_process_saves_and_the_next_reads_the_same_bits(monkeypatch, tmp_path):
    monkeypatch.setenv("EPSO_CACHE_DIR", str(tmp_path))
    occ = _occ(0)
    field = signed_field(occ, 0.1)
    monkeypatch.delitem(sys.modules, "scipy.ndimage", raising=False)  # as if computing imported it
    assert cached_field(occ, 0.1, lambda: field) is field
    [saved] = (tmp_path / "fields").glob("*.npy")
    hit = cached_field(occ, 0.1, _fail)
    assert hit.tobytes() == field.tobytes() and hit.dtype == np.float64
    assert cached_field(occ, 0.2, lambda: field + 1.0)[0, 0] == field[0, 0] + 1.0  # another key: computed
    assert not list((tmp_path / "fields").glob("*.partial"))


def test_a_process_that_had_scipy_loaded_does_not_write(monkeypatch, tmp_path):
    monkeypatch.setenv("EPSO_CACHE_DIR", str(tmp_path))
    import scipy.ndimage  # noqa: F401

    occ = _occ(1)
    cached_field(occ, 0.1, lambda: signed_field(occ, 0.1))
    assert not (tmp_path / "fields").exists()


def test_off_disables_and_old_entries_are_dropped(monkeypatch, tmp_path):
    monkeypatch.setenv("EPSO_CACHE_DIR", "off")
    assert field_cache.cache_folder() is None
    monkeypatch.setenv("EPSO_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(field_cache, "MAX_ENTRIES", 2)
    for seed in range(4):
        monkeypatch.delitem(sys.modules, "scipy.ndimage", raising=False)
        occ = _occ(seed)
        cached_field(occ, 0.1, lambda occ=occ: np.zeros(occ.shape))
    assert len(list((tmp_path / "fields").glob("*.npy"))) == 2


@pytest.mark.parametrize("cache", ["off", "dir"])
def test_build_grid_is_the_same_with_or_without_the_cache(monkeypatch, tmp_path, cache):
    monkeypatch.setenv("EPSO_CACHE_DIR", "off")
    want = build_grid(parse_scenario(FLOOR, source="<t>"), 0.1).distance
    monkeypatch.setenv("EPSO_CACHE_DIR", "off" if cache == "off" else str(tmp_path))
    for _ in range(2):  # the second build reads what the first saved
        monkeypatch.delitem(sys.modules, "scipy.ndimage", raising=False)
        got = build_grid(parse_scenario(FLOOR, source="<t>"), 0.1).distance
        assert got.tobytes() == want.tobytes()
    assert len(list((tmp_path / "fields").glob("*.npy"))) == (0 if cache == "off" else 1)


def test_a_searched_length_is_kept_and_read_back_bit_for_bit(monkeypatch, tmp_path):
    from epso.maps.shortest import VisibilityGraph

    scenario = parse_scenario(FLOOR, source="<t>")
    ends = ((2.0, 2.0), (13.0, 8.0))  # the shelf is in the way: a searched (Dijkstra) length
    monkeypatch.setenv("EPSO_CACHE_DIR", "off")
    want = VisibilityGraph(scenario, 0.35).length(*ends)
    monkeypatch.setenv("EPSO_CACHE_DIR", str(tmp_path))
    import scipy.sparse.csgraph  # noqa: F401

    assert VisibilityGraph(scenario, 0.35).length(*ends) == want
    assert not (tmp_path / "lengths").exists()  # scipy was loaded already: nothing gained by a file
    monkeypatch.delitem(sys.modules, "scipy.sparse.csgraph")  # as if the search imported it
    assert VisibilityGraph(scenario, 0.35).length(*ends) == want
    assert len(list((tmp_path / "lengths").glob("*.npy"))) == 1
    graph = VisibilityGraph(scenario, 0.35)
    monkeypatch.setattr(graph, "_dijkstra", _fail)
    assert graph.length(*ends) == want  # read back: not searched again
    assert VisibilityGraph(scenario, 0.5).length(*ends) != want  # another clearance, another key
