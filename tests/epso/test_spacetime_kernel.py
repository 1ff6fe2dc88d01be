"""The compiled space-time A* (epso.coordination.spacetime_kernel) is held to the plain loop's recorded
results: the searches the priority coordinator makes on corridor-bay, corridor-deadlock, an L corridor and
two generated 8-robot warehouse floors (tests/data/spacetime_cases.npz, scripts/fixtures/record_spacetime_cases.py)."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from epso.coordination.priority import CoordinationParams, _Space
from epso.coordination.profile import Blocked
from epso.coordination.spacetime import search
from epso.coordination.trajectory import Trajectory
from epso.generate import generate
from epso.maps.geodesic import FreeSpaceGraph
from epso.scenario.model import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DATA = np.load(ROOT / "tests" / "data" / "spacetime_cases.npz")
META = json.loads(str(DATA["meta"]))


@cache
def _space(spec: str) -> FreeSpaceGraph:
    """The coordinator's free-space raster for a recorded case's scenario."""
    if spec.startswith("warehouse:"):
        scenario = generate("warehouse", int(spec.split(":")[1]), robots=8)
    else:
        scenario = load_scenario(ROOT / spec if spec.endswith(".yaml") else spec)
    return _Space(scenario, CoordinationParams()).get()


def _run(k: int, compiled: bool) -> Trajectory | Blocked:
    m = META[k]
    others = [Trajectory(DATA[f"{k}_o{j}_points"], DATA[f"{k}_o{j}_times"]) for j in range(m["others"])]
    return search(_space(m["case"]), DATA[f"{k}_start"], DATA[f"{k}_goal"], others, compiled=compiled, **m["kw"])


def _assert_recorded(k: int, out: Trajectory | Blocked) -> None:
    m = META[k]
    if m["trajectory"]:
        assert isinstance(out, Trajectory), out
        assert out.points.tobytes() == DATA[f"{k}_points"].tobytes()
        assert out.times.tobytes() == DATA[f"{k}_times"].tobytes()
    else:
        assert out == Blocked(tuple(m["robots"]), tuple(m["where"]), m["reason"])


def test_the_recorded_cases_cover_routes_blocks_and_warehouse_floors() -> None:
    assert {m["trajectory"] for m in META} == {True, False}
    assert {"corridor-bay", "corridor-deadlock", "warehouse:0", "warehouse:1"} <= {m["case"] for m in META}
    assert any(m["replay_plain"] and m["case"].startswith("warehouse") for m in META)


@pytest.mark.parametrize("k", range(len(META)), ids=[f"{m['case']}-{k}" for k, m in enumerate(META)])
def test_compiled_search_returns_the_plain_loops_recorded_result(k: int) -> None:
    _assert_recorded(k, _run(k, compiled=True))


@pytest.mark.parametrize("k", [k for k, m in enumerate(META) if m["replay_plain"]])
def test_the_plain_loop_still_gives_its_recording(k: int) -> None:
    """The recording is the plain loop's present result (the cheap searches; the slow ones take 2-17 s each)."""
    _assert_recorded(k, _run(k, compiled=False))
