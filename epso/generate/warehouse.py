"""Family ``warehouse``: parallel shelf rows with aisles and cross-aisles, stations along the walls.

Layout (x right, y up): pick stations stand against the left wall and drop stations against
the right wall, each with a parking spot in front of it; between the station lanes, shelf
rows run along x, ``aisle_width`` apart, cut by ``cross_aisles`` cross-aisles. Each robot
starts at a free pick (or drop) station and goes to a free station on the other wall. A
seed moves the cross-aisles, shifts the block, drops pallets against shelf faces (never
two facing each other, so an aisle keeps room to pass) and picks the stations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from epso.errors import ParameterError
from epso.generate.placement import mm, robot_entries
from epso.generate.registry import register_family
from epso.params import param
from epso.scenario.model import RobotConfig

WALL_M = 0.5
STATION_DEPTH_M = 0.8
STATION_WIDTH_M = 1.0
SHELF_HEIGHT_M = 2.5
STATION_HEIGHT_M = 1.0
STATION_PITCH_M = 1.7
"""Least distance between station centres along a wall (16 per wall on a 30 m floor)."""
PALLET_M = (1.2, 0.8)
"""Pallet length along the shelf and its largest depth into the aisle."""
PARK_GAP_M = 0.8
"""Parking spot distance from the station face (and end stations' from the wall) beyond radius + margin:
room to turn in (epso-safe stops short of goals much closer than 1 m to an obstacle)."""
BLOCK_SPREAD = 0.3
"""Block lengths vary by up to ±30 % of shelf_length around it (the cross-aisles move)."""


@dataclass(frozen=True)
class WarehouseConfig:
    """Parameters of the warehouse family."""

    width: float = param(40.0, 10.0, 200.0, help="floor width (m)")
    height: float = param(30.0, 10.0, 200.0, help="floor height (m)")
    aisle_width: float = param(2.5, 1.4, 10.0, help="width of aisles and cross-aisles (m)")
    shelf_length: float = param(7.5, 2.0, 100.0, help="mean length of a shelf block between cross-aisles (m)")
    shelf_depth: float = param(1.5, 0.5, 6.0, help="depth of a shelf row (m)")
    cross_aisles: int = param(2, 0, 10, help="cross-aisles cutting every row")
    pallets: int = param(3, 0, 30, help="pallets left in aisles against shelf faces")
    robots: int = param(4, 1, 16, help="number of robots")
    heading: str = param("goal", choices=("goal", "station", "random"),
                         help="start heading: face the goal, face away from the station, or random")
    margin: float = param(0.3, 0.0, 1.0, help="clearance beyond the robot radius at starts, goals and passages (m)")
    people: int = param(0, 0, 32, help="people walking to and fro across the shelf rows in cross-aisles (sim.actors)")
    forklifts: int = param(0, 0, 2, help="forklifts looping up and down the station lanes (sim.actors)")
    QUIET_AT_DEFAULT: ClassVar[tuple[str, ...]] = ("people", "forklifts")
    """Left out of the floor's description at their default (epso.generate.registry.describe)."""

    @classmethod
    def default_config(cls) -> WarehouseConfig:
        """The defaults: 40 x 30 m, 2.5 m aisles, 7.5 m blocks, 2 cross-aisles, 4 robots."""
        return cls()


@register_family("warehouse", "shelf rows with aisles and cross-aisles, pick/drop stations on the walls",
                 WarehouseConfig)
def build_warehouse(config: WarehouseConfig, rng: np.random.Generator, name: str) -> dict[str, Any]:
    """Stations, shelf blocks and pallets, then robots travelling between stations."""
    radius = RobotConfig().radius
    park_x = WALL_M + STATION_DEPTH_M + radius + config.margin + PARK_GAP_M
    stations_y = _station_rows(config, radius)
    obstacles = _stations(config, stations_y)
    shelves = _shelves(config, rng, park_x + radius)
    obstacles += shelves
    obstacles += _pallets(config, rng, shelves, radius)
    out = {
        "name": name,
        "world": {"width": config.width, "height": config.height, "walls": True, "wall_thickness": WALL_M},
        "obstacles": obstacles,
        "robots": _robots(config, rng, stations_y, park_x),
    }
    if config.people or config.forklifts:  # drawn last: the floor is the same with or without actors
        out["actors"] = _actors(config, rng, shelves, park_x + radius)
    return out


def _actors(config: WarehouseConfig, rng: np.random.Generator, shelves: list[dict[str, Any]],
            lane_x: float) -> list[dict[str, Any]]:
    """People crossing the rows in the cross-aisles (social force, looping), forklifts looping the station lanes."""
    row1 = sorted((s for s in shelves if s["name"].startswith("shelf-1-")), key=lambda s: s["min"][0])
    gaps = [0.5 * (a["max"][0] + b["min"][0]) for a, b in zip(row1[:-1], row1[1:], strict=False)]
    if config.people and not gaps:
        raise ParameterError("warehouse: people: people cross the rows in cross-aisles; give cross_aisles >= 1")
    lo, hi = WALL_M + 0.5 * config.aisle_width, config.height - WALL_M - 0.5 * config.aisle_width
    actors = []
    for i in range(config.people):
        x = mm(float(gaps[int(rng.integers(len(gaps)))]) + float(rng.uniform(-0.3, 0.3)) * config.aisle_width * 0.5)
        ends = [[x, mm(lo)], [x, mm(hi)]] if rng.integers(2) else [[x, mm(hi)], [x, mm(lo)]]
        actors.append({"name": f"person-{i + 1}", "kind": "person", "behaviour": "social-force",
                       "path": [*ends, ends[0]], "loop": True, "pause_s": float(rng.integers(0, 4))})
    for i in range(config.forklifts):
        x = mm(lane_x + 0.5 * config.aisle_width if i == 0 else config.width - lane_x - 0.5 * config.aisle_width)
        actors.append({"name": f"forklift-{i + 1}", "kind": "forklift", "path": [[x, mm(lo + 1.3)], [x, mm(hi - 1.3)]],
                       "loop": True, "pause_s": 2.0})
    return actors


def _station_rows(config: WarehouseConfig, radius: float) -> np.ndarray:
    """Station centre heights, evenly spread along a side wall, at least two radii + margin apart."""
    end = radius + config.margin + PARK_GAP_M
    lo, hi = WALL_M + end, config.height - WALL_M - end
    pitch = max(STATION_PITCH_M, 2 * radius + config.margin + 0.1)
    k = int((hi - lo) // pitch) + 1
    if config.robots > k:
        raise ParameterError(
            f"warehouse: robots: {config.robots} robots need {config.robots} stations on each side wall, but a "
            f"{config.height:g} m tall floor has room for {k} ({pitch:g} m apart); use fewer robots or a taller floor"
        )
    step = (hi - lo) / (k - 1) if k > 1 else 0.0
    return np.array([mm(lo + step * i) if k > 1 else mm((lo + hi) / 2) for i in range(k)])


def _box(name: str, lo: tuple[float, float], hi: tuple[float, float], height: float) -> dict[str, Any]:
    """A box obstacle entry with millimetre-rounded corners."""
    return {"kind": "box", "name": name, "min": [mm(lo[0]), mm(lo[1])], "max": [mm(hi[0]), mm(hi[1])],
            "height": height}


def _stations(config: WarehouseConfig, ys: np.ndarray) -> list[dict[str, Any]]:
    """Pick stations against the left wall, drop stations against the right wall."""
    half = STATION_WIDTH_M / 2
    right = config.width - WALL_M
    out = [_box(f"pick-{i + 1}", (WALL_M, y - half), (WALL_M + STATION_DEPTH_M, y + half), STATION_HEIGHT_M)
           for i, y in enumerate(ys)]
    out += [_box(f"drop-{i + 1}", (right - STATION_DEPTH_M, y - half), (right, y + half), STATION_HEIGHT_M)
            for i, y in enumerate(ys)]
    return out


def _block_lengths(config: WarehouseConfig, rng: np.random.Generator, zone: float) -> np.ndarray:
    """Lengths of the blocks of a row (cross_aisles + 1 of them), varied by the seed, summing to the mean."""
    n = config.cross_aisles + 1
    need = n * config.shelf_length + config.cross_aisles * config.aisle_width
    if need > zone:
        raise ParameterError(
            f"warehouse: shelf_length: {n} blocks of {config.shelf_length:g} m and {config.cross_aisles} "
            f"cross-aisle(s) of {config.aisle_width:g} m need {need:.2f} m, but only {max(zone, 0.0):.2f} m lie "
            f"between the station lanes; use a wider floor, shorter blocks or fewer cross-aisles"
        )
    lengths = config.shelf_length * (1 + rng.uniform(-BLOCK_SPREAD, BLOCK_SPREAD, n))
    return lengths * (n * config.shelf_length / lengths.sum())


def _row_bottoms(config: WarehouseConfig) -> np.ndarray:
    """Lower edges of the shelf rows, centred between aisles along the bottom and top walls."""
    lo, hi = WALL_M + config.aisle_width, config.height - WALL_M - config.aisle_width
    pitch = config.shelf_depth + config.aisle_width
    n = int((hi - lo + config.aisle_width) // pitch)
    if n < 1:
        raise ParameterError(
            f"warehouse: height: a {config.height:g} m floor has no room for a {config.shelf_depth:g} m shelf row "
            f"between {config.aisle_width:g} m aisles; use a taller floor or narrower aisles"
        )
    span = n * config.shelf_depth + (n - 1) * config.aisle_width
    return lo + (hi - lo - span) / 2 + pitch * np.arange(n)


def _shelves(config: WarehouseConfig, rng: np.random.Generator, lane_x: float) -> list[dict[str, Any]]:
    """Shelf blocks: every row cut at the same (seeded) cross-aisle positions, the block shifted at random."""
    x0 = lane_x + config.aisle_width
    zone = config.width - 2 * x0
    lengths = _block_lengths(config, rng, zone)
    slack = zone - lengths.sum() - config.cross_aisles * config.aisle_width
    starts = x0 + rng.uniform(0, max(slack, 0.0)) + np.concatenate([[0.0], np.cumsum(lengths[:-1])])
    starts += config.aisle_width * np.arange(len(lengths))
    out = []
    for r, y in enumerate(_row_bottoms(config)):
        for b, (x, length) in enumerate(zip(starts, lengths, strict=True)):
            out.append(_box(f"shelf-{r + 1}-{b + 1}", (x, y), (x + length, y + config.shelf_depth), SHELF_HEIGHT_M))
    return out


def _pallets(config: WarehouseConfig, rng: np.random.Generator, shelves: list[dict[str, Any]],
             radius: float) -> list[dict[str, Any]]:
    """Pallets against shelf faces; never two in one aisle at overlapping x, so every aisle stays passable."""
    if config.pallets == 0:
        return []
    depth = min(PALLET_M[1], config.aisle_width - 2 * (radius + config.margin) - 0.2)
    if depth < 0.3:
        raise ParameterError(
            f"warehouse: pallets: {config.aisle_width:g} m aisles leave no room for a pallet beside a passing "
            f"robot; use pallets=0 or wider aisles"
        )
    taken: dict[float, list[tuple[float, float]]] = {}
    out: list[dict[str, Any]] = []
    for _ in range(20 * config.pallets):
        if len(out) == config.pallets:
            break
        shelf = shelves[int(rng.integers(len(shelves)))]
        (sx0, sy0), (sx1, sy1) = shelf["min"], shelf["max"]
        if sx1 - sx0 < PALLET_M[0]:
            continue
        above = bool(rng.integers(2))
        x = float(rng.uniform(sx0, sx1 - PALLET_M[0]))
        aisle = mm(sy1 + config.aisle_width / 2) if above else mm(sy0 - config.aisle_width / 2)
        if any(x < b + 0.5 and x + PALLET_M[0] > a - 0.5 for a, b in taken.get(aisle, [])):
            continue
        taken.setdefault(aisle, []).append((x, x + PALLET_M[0]))
        lo_y, hi_y = (sy1, sy1 + depth) if above else (sy0 - depth, sy0)
        out.append(_box(f"pallet-{len(out) + 1}", (x, lo_y), (x + PALLET_M[0], hi_y), 1.2))
    return out


def _robots(config: WarehouseConfig, rng: np.random.Generator, ys: np.ndarray, park_x: float) -> list[dict]:
    """Each robot from a free station on one wall to a free station on the other (direction by coin flip)."""
    left = rng.permutation(len(ys))[: config.robots]
    right = rng.permutation(len(ys))[: config.robots]
    far_x = config.width - park_x
    pairs, headings = [], []
    for a, b in zip(left, right, strict=True):
        pick, drop = (mm(park_x), float(ys[a])), (mm(far_x), float(ys[b]))
        forward = bool(rng.integers(2))
        pairs.append((pick, drop) if forward else (drop, pick))
        if config.heading == "station":
            headings.append(0.0 if forward else 180.0)
        elif config.heading == "random":
            headings.append(float(rng.integers(0, 360)))
        else:
            headings.append(None)
    return robot_entries(pairs, headings)
