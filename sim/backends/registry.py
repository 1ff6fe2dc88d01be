"""The registry of physics backends by name (``--dynamics``): register, list, construct."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from epso.errors import ParameterError

_BACKENDS: dict[str, type] = {}


def register_backend(name: str) -> Callable[[type], type]:
    """Class decorator: make ``cls(scene, field, substeps)`` available as dynamics ``name``."""

    def add(cls: type) -> type:
        if name in _BACKENDS and _BACKENDS[name] is not cls:
            raise ValueError(f"physics backend {name!r} is already registered")
        _BACKENDS[name] = cls
        cls.name = name
        return cls

    return add


def backend_names() -> tuple[str, ...]:
    """Registered backend names, in registration order."""
    return tuple(_BACKENDS)


def make_backend(name: str, scene: Any, field: Any, substeps: int) -> Any:
    """A fresh backend ``name`` on ``scene`` (InputError for an unknown name)."""
    cls = _BACKENDS.get(name)
    if cls is None:
        raise ParameterError(f"dynamics: must be one of {', '.join(_BACKENDS)} (got {name!r})")
    return cls(scene, field, substeps)
