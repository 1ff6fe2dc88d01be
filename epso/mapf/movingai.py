"""MovingAI MAPF benchmark files (Sturtevant 2012): ``.map`` grids and ``.scen`` tasks -> Scenario.

``.map``: ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W characters;
``.``, ``G`` and ``S`` are passable, ``@``, ``O``, ``T`` and ``W`` blocked; (0, 0) is the top-left.
``.scen``: ``version 1`` (or ``version x.x``), then one task per line of nine tab-separated
fields: bucket, map, width, height, start x, start y, goal x, goal y, optimal length (x the
column, y the row). Blocked cells become few boxes (greedy maximal rectangles), the robot is
scaled to the cell (radius 0.35 of it), and the cell size is kept in ``planner.grid_cell_m``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from epso.errors import InputError
from epso.mapf.grid import GRID_KEY, Cell
from epso.scenario import MAX_ROBOTS, RobotConfig, Scenario, scenario_from_dict

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
ROBOT_PER_CELL = 0.35
"""Robot radius as a fraction of the cell (the default 0.35 m robot in 1 m cells): ≤ 0.4 of a cell."""
MIN_RADIUS_M = 0.15
"""The smallest robot the scenario schema accepts (smaller ones tip in MuJoCo)."""


@dataclass(frozen=True)
class Task:
    """One ``.scen`` line: start and goal cells (x = column, y = row) and the optimal length."""

    start: Cell
    goal: Cell
    optimal: float


def parse_map(text: str, where: str) -> np.ndarray:
    """Blocked cells (H, W) [row, column] of a ``.map`` text; InputError naming line and field."""
    lines = text.splitlines()
    head: dict[str, str] = {}
    k = 0
    while k < len(lines) and lines[k].strip().lower() != "map":
        parts = lines[k].split()
        if len(parts) == 2:
            head[parts[0].lower()] = parts[1]
        elif parts:
            raise InputError(f"{where}: line {k + 1}: header: expected 'key value' or 'map' (got {lines[k]!r})")
        k += 1
    if k == len(lines):
        raise InputError(f"{where}: map: no 'map' line after the header")
    if head.get("type") != "octile":
        raise InputError(f"{where}: type: must be octile (got {head.get('type')!r})")
    try:
        H, W = int(head["height"]), int(head["width"])
    except (KeyError, ValueError):
        raise InputError(f"{where}: height/width: need positive integers (got {head})") from None
    if H <= 0 or W <= 0:
        raise InputError(f"{where}: height/width: need positive integers (got {H} x {W})")
    rows = [r.rstrip("\r") for r in lines[k + 1:k + 1 + H]]
    if len(rows) < H:
        raise InputError(f"{where}: map: {len(rows)} rows, the header says height {H}")
    blocked = np.zeros((H, W), dtype=bool)
    for y, row in enumerate(rows):
        if len(row) != W:
            raise InputError(f"{where}: line {k + 2 + y}: row {y}: {len(row)} cells, the header says width {W}")
        bad = set(row) - PASSABLE - BLOCKED
        if bad:
            raise InputError(f"{where}: line {k + 2 + y}: row {y}: unknown terrain {''.join(sorted(bad))!r}")
        blocked[y] = [ch in BLOCKED for ch in row]
    return blocked


def parse_scen(text: str, where: str, shape: tuple[int, int] | None = None) -> list[Task]:
    """The tasks of a ``.scen`` text; with the map's (H, W), each must match its size."""
    lines = text.splitlines()
    if not lines or not re.fullmatch(r"version\s+\d+(\.\d+)?", lines[0].strip()):
        raise InputError(f"{where}: line 1: version: expected 'version 1' (got {lines[0][:40] if lines else ''!r})")
    tasks = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        f = line.rstrip("\r\n").split("\t")
        if len(f) != 9:
            raise InputError(f"{where}: line {n}: expected 9 tab-separated fields (got {len(f)})")
        try:
            w, h, sx, sy, gx, gy = (int(v) for v in f[2:8])
            opt = float(f[8])
        except ValueError:
            raise InputError(f"{where}: line {n}: width..goal y: need integers, optimal length a number") from None
        if shape is not None and (h, w) != shape:
            raise InputError(f"{where}: line {n}: width/height: {w} x {h}, the map is {shape[1]} x {shape[0]}")
        tasks.append(Task((sx, sy), (gx, gy), opt))
    return tasks


def merge_boxes(blocked: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Blocked cells as disjoint rectangles (x0, y0, x1, y1), inclusive cells: greedy, row-major, each
    grown right as far as it goes, then down while the whole span stays blocked and unclaimed."""
    todo = blocked.copy()
    H, W = todo.shape
    out = []
    for y in range(H):
        x = 0
        while x < W:
            if not todo[y, x]:
                x += 1
                continue
            x1 = x
            while x1 + 1 < W and todo[y, x1 + 1]:
                x1 += 1
            y1 = y
            while y1 + 1 < H and todo[y1 + 1, x:x1 + 1].all():
                y1 += 1
            todo[y:y1 + 1, x:x1 + 1] = False
            out.append((x, y, x1, y1))
            x = x1 + 1
    return out


def robot_for_cell(cell: float, where: str) -> RobotConfig:
    """The default robot scaled to the cell; InputError when the corridors (one cell) are too narrow."""
    scale = ROBOT_PER_CELL * cell / RobotConfig.radius
    radius = RobotConfig.radius * scale
    if radius < MIN_RADIUS_M:
        raise InputError(f"{where}: --cell-size: one-cell corridors of {cell:g} m are narrower than the smallest "
                         f"robot (a {2 * MIN_RADIUS_M:g} m disc needs cells of at least "
                         f"{MIN_RADIUS_M / ROBOT_PER_CELL:.3f} m; got {cell:g})")
    if scale == 1.0:
        return RobotConfig()
    return RobotConfig(radius=radius, wheel_radius=RobotConfig.wheel_radius * scale,
                       track=RobotConfig.track * scale, mass=RobotConfig.mass * scale**2)


def movingai_scenario(map_path: Path, scen_path: Path | None, agents: int | None, cell: float,
                      name: str | None = None) -> Scenario:
    """The Scenario of a MovingAI map and the first ``agents`` tasks of a scenario file (all without ``agents``)."""
    blocked = parse_map(_read(map_path, "MAP"), str(map_path))
    H, W = blocked.shape
    if scen_path is None:
        raise InputError("--scen: required: a scenario needs robots (a MovingAI .scen file gives their tasks)")
    tasks = parse_scen(_read(scen_path, "--scen"), str(scen_path), (H, W))
    n = len(tasks) if agents is None else agents
    if not 1 <= n <= min(len(tasks), MAX_ROBOTS):
        raise InputError(f"--agents: must be 1..{min(len(tasks), MAX_ROBOTS)} ({len(tasks)} tasks in "
                         f"{scen_path}; at most {MAX_ROBOTS} robots) (got {n})")
    robot = robot_for_cell(cell, str(map_path))
    for i, t in enumerate(tasks[:n]):
        for key, c in (("start", t.start), ("goal", t.goal)):
            if not (0 <= c[0] < W and 0 <= c[1] < H) or blocked[c[1], c[0]]:
                raise InputError(f"{scen_path}: line {i + 2}: {key}: cell {c} is blocked or off the map")
    boxes = [{"kind": "box", "name": f"cell-block-{k + 1}", "min": [x0 * cell, (H - 1 - y1) * cell],
              "max": [(x1 + 1) * cell, (H - y0) * cell], "height": 2.0}
             for k, (x0, y0, x1, y1) in enumerate(merge_boxes(blocked))]
    centre = lambda c: [(c[0] + 0.5) * cell, (H - c[1] - 0.5) * cell]  # noqa: E731
    stem = re.sub(r"[^a-z0-9-]+", "-", (name or map_path.stem).lower()).strip("-")[:64] or "movingai"
    data = {
        "name": stem,
        "description": f"MovingAI map {map_path.name} ({W} x {H} cells of {cell:g} m)"
                       + (f", first {n} tasks of {scen_path.name}" if scen_path else ""),
        "world": {"width": W * cell, "height": H * cell, "walls": False},
        "obstacles": boxes,
        "robots": [{"name": f"a{i}", "start": centre(t.start), "goal": centre(t.goal)}
                   for i, t in enumerate(tasks[:n])],
        "planner": {GRID_KEY: float(cell)},
    }
    if robot != RobotConfig():
        data["robot"] = {k: getattr(robot, k) for k in ("radius", "wheel_radius", "track", "mass")}
    return scenario_from_dict(data, str(map_path))


def _read(path: Path, what: str) -> str:
    """A file's text; InputError naming it when it cannot be read."""
    try:
        return Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"{what}: {path}: cannot read ({exc.strerror})") from None


__all__ = ["BLOCKED", "PASSABLE", "Task", "merge_boxes", "movingai_scenario", "parse_map", "parse_scen",
           "robot_for_cell"]
