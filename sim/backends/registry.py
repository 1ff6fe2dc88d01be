"""The registry of physics backends by name (``--dynamics``): register, list, construct."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from epso.registry import Registry

BACKENDS: Registry[type] = Registry("dynamics")
"""Registered backend classes by name (the ``dynamics`` a trial is driven with), in registration order."""


def register_backend(name: str) -> Callable[[type], type]:
    """Class decorator: make ``cls(scene, field, substeps)`` available as dynamics ``name``."""

    def add(cls: type) -> type:
        BACKENDS.register(name, cls)
        cls.name = name
        return cls

    return add


backend_names = BACKENDS.names
"""Registered backend names, in registration order (the registry's own listing)."""


def make_backend(name: str, scene: Any, field: Any, substeps: int) -> Any:
    """A fresh backend ``name`` on ``scene`` (ParameterError in the registry's wording for an unknown name)."""
    return BACKENDS.get(name)(scene, field, substeps)
