"""The registry of avoidance modes by name (``--avoidance``): register, list, construct."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from epso.errors import ParameterError
from sim.avoidance.common import AvoidanceMode, AvoidanceParams, RayGeometry

_MODES: dict[str, type[AvoidanceMode]] = {}


def register_avoidance(name: str) -> Callable[[type[AvoidanceMode]], type[AvoidanceMode]]:
    """Class decorator: make an AvoidanceMode subclass available as ``--avoidance name``."""

    def add(cls: type[AvoidanceMode]) -> type[AvoidanceMode]:
        if name in _MODES and _MODES[name] is not cls:
            raise ValueError(f"avoidance mode {name!r} is already registered")
        _MODES[name] = cls
        cls.name = name
        return cls

    return add


def avoidance_names() -> tuple[str, ...]:
    """Registered mode names, in registration order."""
    return tuple(_MODES)


def check_avoidance(name: str) -> str:
    """``name`` if it is registered, else an InputError naming the choices."""
    if name not in _MODES:
        raise ParameterError(f"avoidance: must be one of {', '.join(_MODES)} (got {name!r})")
    return name


def make_avoidance(params: AvoidanceParams, rays: RayGeometry, rng: np.random.Generator) -> AvoidanceMode:
    """The mode ``params.mode``, built for one trial (the trial then ``attach``es the map)."""
    return _MODES[check_avoidance(params.mode)](params, rays, rng)
