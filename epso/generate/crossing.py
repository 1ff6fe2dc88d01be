"""Family ``crossing``: robots on a circle or on two facing lines, each going to the opposite point.

Goals are the starts mirrored through the floor's centre, so robots swap places and every
path crosses the middle: the hard multi-robot case. A seed turns the circle (or slides the
lines) and jitters each start a little; an optional pillar stands in the centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from epso.errors import ParameterError
from epso.generate.placement import mm, robot_entries
from epso.generate.registry import register_family
from epso.params import param
from epso.scenario.model import RobotConfig

WALL_M = 0.5
EDGE_M = 1.0
"""Extra room between the outermost robot and the wall, beyond radius, margin and jitter."""


@dataclass(frozen=True)
class CrossingConfig:
    """Parameters of the crossing family."""

    layout: str = param("circle", choices=("circle", "lines"), help="circle, or two facing lines")
    robots: int = param(6, 2, 16, help="number of robots")
    size: float = param(20.0, 6.0, 200.0, help="side of the square floor (m)")
    jitter: float = param(0.3, 0.0, 2.0, help="largest random shift of each start (m)")
    pillar: float = param(0.0, 0.0, 20.0, help="radius of a round pillar in the centre, 0 for none (m)")
    margin: float = param(0.3, 0.0, 1.0, help="clearance beyond the robot radius at starts, goals and passages (m)")

    @classmethod
    def default_config(cls) -> CrossingConfig:
        """The defaults: 6 robots on a circle in a 20 m square."""
        return cls()


@register_family("crossing", "robots on a circle or two facing lines, goals opposite", CrossingConfig)
def build_crossing(config: CrossingConfig, rng: np.random.Generator, name: str) -> dict[str, Any]:
    """Starts on the layout, jittered; goals their point reflections through the centre."""
    radius = RobotConfig().radius
    reach = config.size / 2 - WALL_M - radius - config.margin - config.jitter - EDGE_M
    need = 2 * radius + config.margin + 2 * config.jitter
    if reach <= 0:
        raise ParameterError(f"crossing: size: a {config.size:g} m floor leaves no room inside the walls")
    points = _circle(config, rng, reach, need) if config.layout == "circle" else _lines(config, rng, reach, need)
    if config.pillar > 0 and reach - config.pillar < need:
        raise ParameterError(
            f"crossing: pillar: a {config.pillar:g} m pillar leaves no passage to starts {reach:.2f} m from the centre"
        )
    angles = rng.uniform(0, 2 * math.pi, len(points))
    shift = config.jitter * np.sqrt(rng.uniform(0, 1, len(points)))
    starts = points + np.stack([np.cos(angles), np.sin(angles)], axis=1) * shift[:, None]
    c = config.size / 2
    pairs = [((mm(x), mm(y)), (mm(2 * c - x), mm(2 * c - y))) for x, y in starts]
    obstacles = []
    if config.pillar > 0:
        obstacles.append({"kind": "circle", "name": "pillar", "center": [mm(c), mm(c)], "radius": config.pillar})
    return {
        "name": name,
        "world": {"width": config.size, "height": config.size, "walls": True, "wall_thickness": WALL_M},
        "obstacles": obstacles,
        "robots": robot_entries(pairs),
    }


def _circle(config: CrossingConfig, rng: np.random.Generator, reach: float, need: float) -> np.ndarray:
    """Evenly spaced points on a circle of radius ``reach``, turned by a random angle."""
    n = config.robots
    chord = 2 * reach * math.sin(math.pi / n)
    if chord < need:
        raise ParameterError(
            f"crossing: robots: {n} robots on a circle of {reach:.2f} m are {chord:.2f} m apart, they need "
            f"{need:.2f} m (use a larger size, fewer robots or less jitter)"
        )
    theta = rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.arange(n) / n
    c = config.size / 2
    return np.stack([c + reach * np.cos(theta), c + reach * np.sin(theta)], axis=1)


def _lines(config: CrossingConfig, rng: np.random.Generator, reach: float, need: float) -> np.ndarray:
    """Two vertical lines ``reach`` either side of the centre, half the robots on each, slid at random."""
    n_left = (config.robots + 1) // 2
    span = 2 * reach
    pitch = span / max(n_left - 1, 1) if n_left > 1 else span
    if n_left > 1 and pitch < need:
        raise ParameterError(
            f"crossing: robots: {n_left} robots on a {span:.2f} m line are {pitch:.2f} m apart, they need "
            f"{need:.2f} m (use a larger size, fewer robots or less jitter)"
        )
    c = config.size / 2
    slide = rng.uniform(-0.25, 0.25) * min(pitch - need, 2.0) if n_left > 1 else 0.0
    ys = c - reach + pitch * np.arange(n_left) + slide if n_left > 1 else np.array([c])
    ys = np.clip(ys, c - reach, c + reach)
    left = np.stack([np.full(n_left, c - reach), ys], axis=1)
    right = np.stack([np.full(config.robots - n_left, c + reach), ys[: config.robots - n_left]], axis=1)
    return np.vstack([left, right])
