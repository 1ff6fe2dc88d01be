"""Parameter dataclasses and the one place their overrides are validated.

Every tunable part (of a planner: the swarm, the smoother, the metrics, an OMPL baseline; of a
scenario family; of a trial: its settings, pursuit, avoidance, timing) is a frozen dataclass whose
fields are declared with ``param(default, lo, hi, help=...)`` or ``param(default, choices=...)``
(a tuple, or a ``Registry`` whose names are the choices). ``with_overrides(obj, overrides, prefix)`` checks names,
types and ranges from those declarations and returns a new value; its errors name
``prefix + key`` (``planner.swarm_size: must be between 1 and 10000 (got 0)``).
A composite (a planner's config made of parts) is flattened: each key lives in exactly one
part. Imports only epso.errors and epso.registry.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from epso.errors import ParameterError
from epso.registry import Registry, unknown_name


def param(default: Any, lo: float | None = None, hi: float | None = None,
          choices: tuple[str, ...] | Registry = (), *, help: str = "") -> Any:
    """A dataclass field with its allowed range (numbers) or choices (strings) and a line of help."""
    return dataclasses.field(default=default, metadata={
        "range": (lo, hi), "choices": choices if isinstance(choices, Registry) else tuple(choices), "help": help})


def describe_param(f: dataclasses.Field) -> str:
    """What a field admits, for listings: ``one of a|b``, ``lo..hi`` or nothing."""
    choices = f.metadata.get("choices", ())
    if choices:
        return f"one of {'|'.join(choices.names() if isinstance(choices, Registry) else choices)}"
    lo, hi = f.metadata.get("range", (None, None))
    return f"{lo:g}..{hi:g}" if lo is not None and hi is not None else ""


def is_part(value: Any) -> bool:
    """True for a parameter dataclass instance (a part of a composite config)."""
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def flat_fields(obj: Any) -> dict[str, tuple[Any, dataclasses.Field]]:
    """Every leaf parameter of ``obj`` (parts flattened) mapped to (owning dataclass, field)."""
    out: dict[str, tuple[Any, dataclasses.Field]] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if is_part(value):
            out.update(flat_fields(value))
        else:
            out[f.name] = (obj, f)
    return out


def flat_dict(obj: Any) -> dict[str, Any]:
    """Leaf parameters of ``obj`` as one flat dict (parts in declaration order)."""
    return {name: getattr(owner, name) for name, (owner, _) in flat_fields(obj).items()}


def with_overrides(obj: Any, overrides: Mapping[str, Any], prefix: str = "", *, skip_unknown: bool = False) -> Any:
    """A copy of ``obj`` with ``overrides`` (flat keys) applied after validation.

    Unknown keys raise ParameterError listing the known ones, unless ``skip_unknown``.
    """
    leaves = flat_fields(obj)
    updates: dict[int, dict[str, Any]] = {}
    for key, value in overrides.items():
        where = f"{prefix}{key}"
        if key not in leaves:
            if skip_unknown:
                continue
            raise ParameterError(f"{where}: unknown parameter (got {value!r}; known: {', '.join(leaves)})")
        owner, f = leaves[key]
        updates.setdefault(id(owner), {})[key] = coerce(where, f, value)
    return _rebuild(obj, updates)


def _rebuild(obj: Any, updates: dict[int, dict[str, Any]]) -> Any:
    """``obj`` with each touched part replaced (recursively)."""
    changes = dict(updates.get(id(obj), {}))
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if is_part(value):
            new = _rebuild(value, updates)
            if new is not value:
                changes[f.name] = new
    return dataclasses.replace(obj, **changes) if changes else obj


def coerce(where: str, f: dataclasses.Field, value: Any) -> Any:
    """One value checked against its field's type, range or choices; returned as the field's type."""
    kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
    if value is None and kind.replace(" ", "").endswith("|None"):
        return None
    kind = kind.replace(" ", "").removesuffix("|None")
    if kind == "bool":
        if not isinstance(value, bool):
            raise ParameterError(f"{where}: must be true or false (got {value!r})")
        return value
    if kind == "str":
        choices = f.metadata.get("choices", ())
        if isinstance(choices, Registry):
            return choices.check(value, where)
        if value not in choices:
            raise unknown_name(where, value, choices)
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{where}: must be a number (got {value!r})")
    given = value
    if kind == "int":
        if isinstance(value, float) and not value.is_integer():
            raise ParameterError(f"{where}: must be a whole number (got {value!r})")
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f"{where}: must be finite (got {value!r})")
    lo, hi = f.metadata.get("range", (None, None))
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ParameterError(f"{where}: must be between {lo:g} and {hi:g} (got {given!r})")
    return value
