"""The registry of avoidance modes by name (``--avoidance``): register, list, construct."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from epso.registry import Registry
from sim.avoidance.common import AvoidanceMode, AvoidanceParams, RayGeometry

MODES: Registry[type[AvoidanceMode]] = Registry("avoidance")
"""Registered avoidance mode classes by name, in registration order."""


def register_avoidance(name: str) -> Callable[[type[AvoidanceMode]], type[AvoidanceMode]]:
    """Class decorator: make an AvoidanceMode subclass available as ``--avoidance name``."""

    def add(cls: type[AvoidanceMode]) -> type[AvoidanceMode]:
        MODES.register(name, cls)
        cls.name = name
        return cls

    return add


avoidance_names = MODES.names
"""Registered mode names, in registration order (the registry's own listing)."""
check_avoidance = MODES.check
"""``name`` if it is registered, else a ParameterError in the registry's one wording."""


def make_avoidance(params: AvoidanceParams, rays: RayGeometry, rng: np.random.Generator) -> AvoidanceMode:
    """The mode ``params.mode``, built for one trial (the trial then ``attach``es the map)."""
    return MODES.get(params.mode)(params, rays, rng)
