"""MAPF (issue 25): MovingAI import, plan parsing and checks, the ADG, the built-in planner, execution."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from epso.errors import InputError
from epso.mapf import build_adg, check_grid_plan, first_conflict, grid_of, merge_boxes, parse_map, parse_smart
from epso.mapf.adg import ADG, check_acyclic
from epso.mapf.movingai import movingai_scenario, parse_scen
from epso.mapf.plans import GridPlan, read_plan_file
from epso.scenario import load_scenario

DATA = Path(__file__).resolve().parents[2] / "data" / "movingai"


def write_map(tmp: Path, rows: list[str], tasks: list[tuple[int, int, int, int]], name: str = "t") -> tuple[Path, Path]:
    """A MovingAI .map and .scen of our own."""
    H, W = len(rows), len(rows[0])
    m = tmp / f"{name}.map"
    m.write_text(f"type octile\nheight {H}\nwidth {W}\nmap\n" + "\n".join(rows) + "\n")
    s = tmp / f"{name}.scen"
    s.write_text("version 1\n" + "".join(f"0\t{name}.map\t{W}\t{H}\t{a}\t{b}\t{c}\t{d}\t1.0\n" for a, b, c, d in tasks))
    return m, s


def test_map_parse_and_greedy_boxes(tmp_path: Path) -> None:
    rows = ["@@@@@", "@..T@", "@.OO@", "@G.S@", "WWWWW"]
    m, _ = write_map(tmp_path, rows, [])
    blocked = parse_map(m.read_text(), "t.map")
    assert blocked.shape == (5, 5) and blocked[1, 3] and not blocked[3, 1] and not blocked[3, 3]
    boxes = merge_boxes(blocked)
    cover = np.zeros_like(blocked)
    for x0, y0, x1, y1 in boxes:
        assert not cover[y0:y1 + 1, x0:x1 + 1].any()  # disjoint
        cover[y0:y1 + 1, x0:x1 + 1] = True
    assert (cover == blocked).all() and len(boxes) == 6 < blocked.sum()


def test_map_errors_name_the_line(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"line 6: row 1: 4 cells, the header says width 5"):
        parse_map("type octile\nheight 2\nwidth 5\nmap\n.....\n....\n", "x.map")
    with pytest.raises(InputError, match="unknown terrain 'x'"):
        parse_map("type octile\nheight 1\nwidth 2\nmap\n.x\n", "x.map")
    with pytest.raises(InputError, match="9 tab-separated"):
        parse_scen("version 1\n0\tm\t2\t2\t0\n", "x.scen")


def test_import_world_frame_and_validates(tmp_path: Path) -> None:
    m, s = write_map(tmp_path, ["....", ".@@.", "...."], [(0, 0, 3, 2), (3, 0, 0, 2)])
    sc = movingai_scenario(m, s, 2, 2.0)
    assert sc.world.width == 8.0 and sc.world.height == 6.0
    assert sc.robots[0].start == (1.0, 5.0) and sc.robots[0].goal == (7.0, 1.0)  # ((x+.5)s, (H-y-.5)s)
    (box,) = sc.obstacles
    assert box.min == (2.0, 2.0) and box.max == (6.0, 4.0)
    assert abs(sc.robot.radius - 0.7) < 1e-12
    grid = grid_of(sc)
    assert grid.cell == 2.0 and grid.blocked.sum() == 2 and grid.blocked[1, 1]
    with pytest.raises(InputError, match="narrower than the smallest robot"):
        movingai_scenario(m, s, 2, 0.3)


@pytest.mark.parametrize("name,limit", [("warehouse-10-20-10-2-1", 600), ("random-32-32-20", 10_000)])
def test_benchmark_maps_import(name: str, limit: int) -> None:
    sc = movingai_scenario(DATA / f"{name}.map", DATA / f"{name}-random-1.scen", 100, 1.0)
    assert len(sc.obstacles) <= limit and len(sc.robots) == 100
    assert (grid_of(sc).blocked == parse_map((DATA / f"{name}.map").read_text(), name)).all()


def test_generated_warehouse_shapes_import(tmp_path: Path) -> None:
    """The other warehouse maps' layout (shelf blocks 10 x 2 around an aisle grid), built to size."""
    for W, H, bw in ((321, 123, 20), (340, 164, 20)):
        rows = [["."] * W for _ in range(H)]
        for y in range(2, H - 2, 3):
            for x in range(bw + 6, W - bw - 6, bw + 1):
                for dy in range(2):
                    rows[y + dy][x:x + bw] = ["@"] * bw
        m, s = write_map(tmp_path, ["".join(r) for r in rows], [(0, 0, W - 1, H - 1)], name=f"w{W}")
        sc = movingai_scenario(m, s, 1, 1.0)
        assert len(sc.obstacles) == sum(1 for _ in merge_boxes(parse_map(m.read_text(), "w")))


def test_smart_example_parses_and_checks() -> None:
    sc = movingai_scenario(DATA / "random-32-32-20.map", DATA / "random-32-32-20-random-1.scen", 50, 1.0)
    xy = read_plan_file(DATA / "example_paths_xy.txt", "smart", sc)
    yx = read_plan_file(DATA / "example_paths_yx.txt", "smart", sc, flip=True)
    assert [r.path.tolist() for r in xy.robots] == [r.path.tolist() for r in yx.robots]
    assert xy.parameters["plan_makespan_steps"] == 48 and xy.parameters["plan_cost_steps"] > 1000
    with pytest.raises(InputError, match="plan-flip"):
        read_plan_file(DATA / "example_paths_yx.txt", "smart", sc)


def test_conflicts_are_named(tmp_path: Path) -> None:
    m, s = write_map(tmp_path, ["....", "....", "...."], [(0, 1, 2, 1), (2, 1, 0, 1)])
    sc = movingai_scenario(m, s, 2, 1.0)
    grid = grid_of(sc)
    swap = parse_smart("Agent 0:(0,1)->(1,1)->(2,1)\nAgent 1:(2,1)->(1,1)->(0,1)\n", "p")
    with pytest.raises(InputError, match=r"vertex conflict: agents 0 and 1 both in cell \(1, 1\) at step 1"):
        check_grid_plan(swap, grid, sc, "p")
    edge = GridPlan((((0, 1), (1, 1), (2, 1), (2, 1)), ((2, 1), (2, 1), (1, 1), (0, 1))))
    assert first_conflict(edge) == "edge conflict: agents 0 and 1 swap cells (1, 1) and (2, 1) at step 2"
    with pytest.raises(InputError, match="not a move to a 4-neighbour"):
        check_grid_plan(parse_smart("Agent 0:(0,1)->(2,1)\nAgent 1:(2,1)->(0,1)\n", "p"), grid, sc, "p")
    wait = parse_smart("Agent 0:(0,1,0)->(1,1,3)\nAgent 1:(2,1,0)\n", "p")
    assert wait.cells[0] == ((0, 1), (0, 1), (0, 1), (1, 1))


def test_adg_precedence_and_cycle() -> None:
    # robot 0 crosses cell (1, 0) at step 1; robot 1 enters it at step 3: it must wait for 0 to leave
    p0 = np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [1.5, 1.5]])
    p1 = np.array([[2.5, 0.5], [2.5, 0.5], [2.5, 0.5], [1.5, 0.5]])
    adg = build_adg([p0, p1], [np.arange(4.0), np.arange(4.0)], 0.5, ["a", "b"])
    assert adg.deps[1][1] == ((0, 2),) and adg.n_edges == 1
    cyc = ADG(adg.points, adg.arrive, adg.depart, (((), (), ((1, 1),)), ((), ((0, 2),))))
    with pytest.raises(InputError, match="cycle: agents"):
        check_acyclic(cyc, ["a", "b"])


def test_prioritized_plans_conflict_free(tmp_path: Path) -> None:
    from epso.planners import plan

    # a corridor with one passing bay: two robots head-on must use it
    m, s = write_map(tmp_path, ["@@.@@@", "......", "@@@@@@"], [(0, 1, 5, 1), (5, 1, 0, 1)])
    sc = movingai_scenario(m, s, 2, 1.0)
    p = plan(sc, "mapf-prioritized", 0)
    assert p.all_reached
    grid = grid_of(sc)
    cells = GridPlan(tuple(tuple(grid.cell_of(tuple(q)) for q in r.path) for r in p.robots))
    assert first_conflict(cells) is None
    assert any(c == (2, 0) for c in cells.cells[1]) or any(c == (2, 0) for c in cells.cells[0])


def _crossing(tmp_path: Path) -> tuple:
    """Four robots crossing a 5 x 5 room, planned by the built-in planner."""
    m, s = write_map(tmp_path, ["....."] * 5, [(0, 2, 4, 2), (4, 2, 0, 2), (2, 0, 2, 4), (2, 4, 2, 0)])
    return movingai_scenario(m, s, 4, 1.0)


@pytest.mark.parametrize("delays", [None, "0.3,2"])
def test_adg_execution_collision_free(tmp_path: Path, delays: str | None) -> None:
    from sim.execution import parse_delays
    from sim.trial import run_settings, run_trial

    r = run_trial(_crossing(tmp_path), "mapf-prioritized", 0,
                  settings=run_settings(avoidance="none", execution="adg", delays=parse_delays(delays)))
    assert r.status == "success", r.message
    assert sum(x.robot_contacts + x.shelf_contacts for x in r.robots) == 0
    assert min(x.min_robot_separation_m for x in r.robots) > 2 * 0.35
    ex = r.execution
    assert ex["goals_reached"] == 4 and ex["makespan_s"] > 0 and len(ex["waiting_s"]) == 4
    assert ex["plan_cost_steps"] >= 16
    if delays:
        assert r.parameters["execution"]["stalls"] > 0


def test_cli_import_and_bad_map(tmp_path: Path) -> None:
    m, s = write_map(tmp_path, ["....", ".@@.", "...."], [(0, 0, 3, 2)])
    out = tmp_path / "floor.yaml"
    cmd = [sys.executable, "-m", "sim.cli", "import", "movingai", str(m), "--scen", str(s), "-o", str(out)]
    assert subprocess.run(cmd, capture_output=True, text=True).returncode == 0
    assert load_scenario(out).planner == {"grid_cell_m": 1.0}
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 2\nmap\n..\n")
    cmd[4] = str(bad)
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith("error: ")


@pytest.mark.parametrize("planner", ["mapf-lacam", "mapf-pibt"])
def test_pibt_and_lacam_conflict_free(tmp_path: Path, planner: str) -> None:
    from epso.planners import plan

    rows = ["@@.@@@", "......", "@@@@@@"] if planner == "mapf-lacam" else ["......"] * 4
    tasks = [(0, 1, 5, 1), (5, 1, 0, 1)] if planner == "mapf-lacam" else [(0, 0, 5, 3), (5, 3, 0, 0), (0, 3, 5, 0)]
    m, s = write_map(tmp_path, rows, tasks)
    sc = movingai_scenario(m, s, len(tasks), 1.0)
    p = plan(sc, planner, 0)
    assert p.all_reached
    grid = grid_of(sc)
    cells = GridPlan(tuple(tuple(grid.cell_of(tuple(q)) for q in r.path) for r in p.robots))
    assert first_conflict(cells) is None
    for c, r in zip(cells.cells, sc.robots, strict=True):
        assert c[0] == grid.cell_of(r.start) and c[-1] == grid.cell_of(r.goal)


def test_cli_trial_plan_file(tmp_path: Path) -> None:
    m, s = write_map(tmp_path, ["....", "....", "...."], [(0, 1, 3, 1), (3, 0, 0, 0)])
    floor = tmp_path / "floor.yaml"
    base = [sys.executable, "-m", "sim.cli"]
    assert subprocess.run([*base, "import", "movingai", str(m), "--scen", str(s), "-o", str(floor)],
                          capture_output=True).returncode == 0
    plan = tmp_path / "plan.txt"
    plan.write_text("Agent 0:(0,1,0)->(1,1,1)->(2,1,2)->(3,1,3)\nAgent 1:(3,0,0)->(2,0,1)->(1,0,2)->(0,0,3)\n")
    out = tmp_path / "run"
    r = subprocess.run([*base, "trial", str(floor), "--plan-file", str(plan), "--dynamics", "kinematic",
                        "--delays", "0.5,1", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    from sim.trial.result import load_result

    res = load_result(out / "result.json")
    assert res.status == "success" and res.execution["plan_cost_steps"] == 6
    assert res.parameters["execution"]["mode"] == "adg" and res.parameters["avoidance"]["mode"] == "none"
    plan.write_text("Agent 0:(0,1)->(1,1)->(2,1)->(3,1)\nAgent 1:(3,0)->(2,0)->(2,1)->(1,1)->(1,0)->(0,0)\n")
    r = subprocess.run([*base, "trial", str(floor), "--plan-file", str(plan), "--dynamics", "kinematic"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.strip().count("\n") == 0
    assert "vertex conflict: agents 0 and 1 both in cell (2, 1) at step 2" in r.stderr
