"""Trial parameters and results as flat recording-property values (rerun AnyValues)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from sim.recording.names import entity_name


def jsonable(value: Any) -> Any:
    """Plain JSON-able value (numpy scalars and arrays, tuples, paths, dataclasses)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return jsonable(dataclasses.asdict(value))
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return str(value)


def property_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """Scalars as they are, everything else as a JSON string (AnyValues needs flat values)."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        v = jsonable(value)
        if v is None:
            continue
        if isinstance(v, bool | int | float | str):
            out[entity_name(key)] = v
        else:
            out[entity_name(key)] = json.dumps(v, sort_keys=True)
    return out


def named(values: Mapping[str, Any], key: str, kind: type) -> Any:
    """``values[key]`` if it is a ``kind`` (trial parameters nest some names), else None."""
    value = values.get(key)
    return value if isinstance(value, kind) and not isinstance(value, bool) else None


def result_dict(result: Any) -> dict[str, Any]:
    """The TrialResult as the result-JSON dict, whatever form the trial returns it in."""
    if result is None:
        return {}
    if isinstance(result, Mapping):
        return dict(result)
    for name in ("to_dict", "as_dict", "to_json_dict"):
        method = getattr(result, name, None)
        if callable(method):
            return dict(method())
    if dataclasses.is_dataclass(result):
        return dataclasses.asdict(result)
    return dict(vars(result))
