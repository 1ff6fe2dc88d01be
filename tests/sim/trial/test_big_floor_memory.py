"""A world that validates also builds and runs (issue 23 item 8): 500 m with 2000 round shelves.

It died in MuJoCo's broad phase (``mj_stackAlloc: out of memory``); with the arena sized up, the
trial then grew to 24 GB: the shortest-length visibility graph (the optimum SPL divides by) took
every pair of its 32,000 nodes (3.6 GB of indices, then pairs x obstacles temporaries). Now the
arena is sized from the body count and the graph is searched lazily past a work bound, giving the
same lengths as the whole graph.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import mujoco
import numpy as np
import pytest
import yaml

import epso.maps.shortest as shortest
from epso.generate import generate
from epso.scenario import load_scenario, scenario_from_dict, scenario_to_dict
from sim.scene.build import build_scene


def _circles(n: int, robots: list[dict], seed: int = 1) -> object:
    rng = np.random.default_rng(seed)
    centres = rng.uniform(30, 470, size=(n, 2)).round(2)
    obstacles = [{"kind": "circle", "center": c.tolist(), "radius": 0.5} for c in centres]
    return scenario_from_dict({"name": f"circles{n}", "world": {"width": 500, "height": 500},
                               "obstacles": obstacles, "robots": robots})  # fmt: skip


def test_two_thousand_round_shelves_build_and_step() -> None:
    s = _circles(2000, [{"name": "a", "start": [10, 10], "goal": [20, 20]}])
    scene = build_scene(s)
    data = scene.make_data()  # mj_forward: the broad phase ran out of arena here
    for _ in range(5):
        mujoco.mj_step(scene.model, data)
    assert scene.model.nbody > 2000 and np.isfinite(data.qpos).all()


def test_the_visibility_graph_of_a_big_floor_is_searched_lazily_in_bounded_memory() -> None:
    """A 6 m leg around one shelf of the field; the 2000-circle graph would need 512M node pairs."""
    s = _circles(2000, [{"name": "a", "start": [10, 10], "goal": [20, 20]}])
    graph = shortest.VisibilityGraph(s, 0.35)
    c = np.array(s.obstacles[0].center)
    length = graph.length(tuple(c - [3.0, 0.0]), tuple(c + [3.0, 0.0]))  # around one shelf
    assert graph.lazy and len(graph.pts) > 30_000 and len(graph.i) == 0  # no node-pair arrays
    assert 6.0 < length < 6.6  # around a 0.85 m inflated circle: a little over the straight 6 m


@pytest.mark.parametrize("floor", ["thesis-env1", "warehouse"])
def test_lazy_search_gives_the_whole_graphs_lengths(floor: str, monkeypatch: pytest.MonkeyPatch) -> None:
    s = generate("warehouse", 1, robots=6) if floor == "warehouse" else load_scenario(floor)
    eager = shortest.VisibilityGraph(s, s.robot.radius)
    monkeypatch.setattr(shortest, "MAX_EAGER_WORK", 0.0)
    lazy = shortest.VisibilityGraph(s, s.robot.radius)
    assert lazy.lazy and not eager.lazy
    for r in s.robots:
        assert lazy.length(r.start, r.goal) == pytest.approx(eager.length(r.start, r.goal), abs=1e-9)


@pytest.mark.slow
def test_trial_on_the_big_floor_runs_under_a_memory_limit(tmp_path) -> None:
    """CLI: trial on the 2000-circle floor under a 3 GB address-space limit (it needed 24 GB)."""
    floor = tmp_path / "circles.yaml"
    s = _circles(2000, [{"name": "a", "start": [10, 10], "goal": [20, 20]},
                        {"name": "b", "start": [490, 490], "goal": [480, 480]}])  # fmt: skip
    floor.write_text(yaml.safe_dump(scenario_to_dict(s)))
    code = textwrap.dedent(f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))
        from sim.cli import main
        sys.exit(main(["trial", {str(floor)!r}, "--planner", "mpso", "--time-limit", "0.5",
                       "--out", {str(tmp_path / "out")!r}, "--exit-zero"]))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (tmp_path / "out" / "result.json").is_file()
