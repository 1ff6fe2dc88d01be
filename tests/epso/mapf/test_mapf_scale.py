"""Issue 25 at scale: PIBT's swap passes robots in one-cell aisles, rotations are held (an ADG cannot
order them), LaCAM plans warehouse-10-20-10-2-1 random-1 (200 robots here; 500 in the bench),
finished robots sleep in MuJoCo, and the space-time search's step field is the raster's exact
breadth-first count."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np

from epso.mapf import parse_map
from epso.mapf.lacam import run_lacam
from epso.mapf.movingai import parse_scen
from epso.mapf.pibt import run_pibt
from epso.mapf.plans import GridPlan, first_conflict, first_rotation

DATA = Path(__file__).resolve().parents[2] / "data" / "movingai"


def grid(rows: list[str]) -> tuple[list[list[int]], int]:
    """4-neighbours of the free cells of a map given as rows ('@' blocked), and its width."""
    H, W = len(rows), len(rows[0])
    nbr: list[list[int]] = [[] for _ in range(H * W)]
    for y in range(H):
        for x in range(W):
            if rows[y][x] == "@":
                continue
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                u, v = x + dx, y + dy
                if 0 <= u < W and 0 <= v < H and rows[v][u] != "@":
                    nbr[y * W + x].append(v * W + u)
    return nbr, W


def as_plan(configs: list[list[int]] | list[tuple[int, ...]], W: int) -> GridPlan:
    n = len(configs[0])
    return GridPlan(tuple(tuple((q[i] % W, q[i] // W) for q in configs) for i in range(n)))


def test_swap_passes_two_robots_head_on_in_an_aisle() -> None:
    # a one-cell aisle with a bay above its middle: the robots must meet, one backs into the bay
    nbr, W = grid(["@@@.@@@", "......."])
    starts, goals = [W + 0, W + 6], [W + 6, W + 0]
    _, plain = run_pibt(nbr, starts, goals, 200, np.random.default_rng(0), swap=False)
    configs, done = run_pibt(nbr, starts, goals, 200, np.random.default_rng(0), swap=True)
    assert not plain  # facing each other for ever without the swap
    assert done and list(configs[-1]) == goals
    gp = as_plan(configs, W)
    assert first_conflict(gp) is None and first_rotation(gp) is None


def test_rotation_is_named_and_pibt_holds_it() -> None:
    nbr, W = grid(["..", ".."])  # four robots each wanting the next cell of a 2 x 2 ring
    ring = [0, 1, 3, 2]
    nxt = ring[1:] + ring[:1]
    rotated = GridPlan(tuple(((c % W, c // W), (n % W, n // W)) for c, n in zip(ring, nxt, strict=True)))
    assert first_conflict(rotated) is None
    assert first_rotation(rotated) == "rotation: agents 0, 1, 2, 3 move in a cycle at step 1"
    configs = run_lacam(nbr, ring, ring[1:] + ring[:1], 10_000, np.random.default_rng(0))
    assert configs is None or first_rotation(as_plan(configs, W)) is None  # never a rotation
    gp, _ = run_pibt(nbr, ring, ring[1:] + ring[:1], 50, np.random.default_rng(0))
    assert first_rotation(as_plan(gp, W)) is None and first_conflict(as_plan(gp, W)) is None


def test_lacam_plans_200_robots_on_the_warehouse() -> None:
    name = "warehouse-10-20-10-2-1"
    blocked = parse_map((DATA / f"{name}.map").read_text(), name)
    tasks = parse_scen((DATA / f"{name}-random-1.scen").read_text(), name, blocked.shape)[:200]
    rows = ["".join("@" if b else "." for b in row) for row in blocked]
    nbr, W = grid(rows)
    starts = [t.start[1] * W + t.start[0] for t in tasks]
    goals = [t.goal[1] * W + t.goal[0] for t in tasks]
    configs = run_lacam(nbr, starts, goals, 20_000, np.random.default_rng(0))
    assert configs is not None and list(configs[-1]) == goals
    gp = as_plan(configs, W)
    assert first_conflict(gp) is None and first_rotation(gp) is None


def test_finished_robots_sleep_and_wake(tmp_path: Path) -> None:
    import mujoco

    from epso.mapf.movingai import movingai_scenario
    from sim.execution import FinishedSleep
    from sim.scene.build import build_scene

    m_path, s_path = tmp_path / "t.map", tmp_path / "t.scen"
    m_path.write_text("type octile\nheight 3\nwidth 7\nmap\n.......\n.......\n.......\n")
    s_path.write_text("version 1\n" + "".join(f"0\tt.map\t7\t3\t{x}\t1\t{x}\t1\t0\n" for x in (0, 2, 4, 6)))
    scene = build_scene(movingai_scenario(m_path, s_path, 4, 1.0), with_rays=False)
    m, d = scene.model, scene.make_data()
    rest = FinishedSleep(m, scene.index.body)
    rest(np.array([True, False, True, False]))
    for _ in range(300):
        mujoco.mj_step(m, d)
    asleep = d.tree_asleep[rest.tree] >= 0
    assert asleep.tolist() == [True, False, True, False]
    rest(np.zeros(4, bool))  # a robot no longer done wakes (its tree may not sleep again)
    mujoco.mj_step(m, d)
    assert (d.tree_asleep[rest.tree] < 0).all()


def test_step_field_is_the_breadth_first_count() -> None:
    from epso.coordination.spacetime import _neighbours, step_field

    free = np.random.default_rng(3).random((15, 21)) > 0.3
    free[4, 4] = True
    start = 4 * 21 + 4
    ref = np.full(free.shape, np.inf)
    ref.flat[start] = 0
    q = deque([start])
    while q:
        c = q.popleft()
        for n in _neighbours(free, c):
            if np.isinf(ref.flat[n]):
                ref.flat[n] = ref.flat[c] + 1
                q.append(n)
    assert np.array_equal(step_field(free, start), ref)
