"""The family registry and ``generate``: parameters checked, floor built, guarantees checked.

A family is a frozen config dataclass (its parameters, each a ``param`` field with bounds
and help) plus a build function ``build(config, rng, name) -> dict`` returning a raw
scenario dict. ``generate`` validates that dict exactly as a loaded file is validated and
then checks the guarantees; a build that misses them is retried with the same generator
(deterministic), and a family that cannot meet them raises one clear GenerationError.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from epso.errors import GenerationError, ParameterError
from epso.generate.guarantees import check_guarantees
from epso.scenario.model import Scenario, scenario_from_dict

MAX_SEED = 2**63 - 1
"""Largest floor seed (the CLI's seed bound: numpy takes it, rerun stores seeds as int64)."""
ATTEMPTS = 6
"""Builds tried per seed before a family gives up with a GenerationError."""


def param(default: Any, help: str, lo: float | None = None, hi: float | None = None,
          choices: tuple[str, ...] | None = None, quiet: bool = False) -> Any:
    """A family parameter: a dataclass field with its default, bounds or choices, and help text.
    ``quiet``: left out of the floor's description while at its default (parameters added later, so
    older floors keep their description byte for byte)."""
    return dataclasses.field(default=default, metadata={"help": help, "lo": lo, "hi": hi, "choices": choices,
                                                        "quiet": quiet})


@dataclass(frozen=True)
class Family:
    """A registered scenario family: its name, one-line description, config type and builder."""

    name: str
    description: str
    config_type: type
    build: Callable[[Any, np.random.Generator, str], dict[str, Any]]

    def default_config(self) -> Any:
        """The family's parameters at their defaults."""
        return self.config_type()

    def params(self) -> list[dataclasses.Field]:
        """The config fields, in declaration order."""
        return list(dataclasses.fields(self.config_type))


_FAMILIES: dict[str, Family] = {}


def register_family(name: str, description: str, config_type: type) -> Callable:
    """Decorator: register ``build(config, rng, name) -> dict`` as family ``name`` with its config type."""

    def wrap(build: Callable[[Any, np.random.Generator, str], dict[str, Any]]) -> Callable:
        """Register ``build`` under ``name`` (twice is a bug, not an override)."""
        if name in _FAMILIES:
            raise ValueError(f"scenario family {name!r} registered twice")
        _FAMILIES[name] = Family(name, description, config_type, build)
        return build

    return wrap


def family_names() -> list[str]:
    """Registered family names, sorted."""
    return sorted(_FAMILIES)


def get_family(name: str) -> Family:
    """The family called ``name``; ParameterError listing the known ones otherwise."""
    if name not in _FAMILIES:
        raise ParameterError(f"{name}: no such scenario family (families: {', '.join(family_names())})")
    return _FAMILIES[name]


def default_config(family: str) -> Any:
    """The default parameters (a frozen dataclass) of a family."""
    return get_family(family).default_config()


def make_config(family: str, params: dict[str, Any]) -> Any:
    """The family's config with ``params`` applied, each coerced to its field's type and bounds-checked."""
    fam = get_family(family)
    fields = {f.name: f for f in fam.params()}
    hints = typing.get_type_hints(fam.config_type)
    values = {}
    for key, value in params.items():
        if key not in fields:
            raise ParameterError(f"{family}: {key}: unknown parameter (parameters: {', '.join(fields)})")
        values[key] = coerce(f"{family}: {key}", value, hints[key], fields[key].metadata)
    return fam.config_type(**values)


def coerce(where: str, value: Any, kind: type, meta: typing.Mapping[str, Any]) -> Any:
    """``value`` as ``kind`` (int, float, str or bool) within the field's bounds or choices."""
    if kind is bool:
        if not isinstance(value, bool):
            raise ParameterError(f"{where}: must be true or false (got {value!r})")
        return value
    if kind is str:
        choices = meta.get("choices")
        if not isinstance(value, str) or (choices and value not in choices):
            raise ParameterError(f"{where}: must be one of {', '.join(choices or ())} (got {value!r})")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParameterError(f"{where}: must be a number (got {value!r})")
    if kind is int:
        if value != int(value):
            raise ParameterError(f"{where}: must be an integer (got {value!r})")
        value = int(value)
    else:
        value = float(value)
    lo, hi = meta.get("lo"), meta.get("hi")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ParameterError(f"{where}: must be between {lo:g} and {hi:g} (got {value!r})")
    return value


def check_seed(seed: Any) -> int:
    """A floor seed: an integer in 0..MAX_SEED."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= int(seed) <= MAX_SEED:
        raise ParameterError(f"seed: must be an integer from 0 to {MAX_SEED} (got {seed!r})")
    return int(seed)


def describe(family: str, seed: int, config: Any) -> str:
    """How a floor was made, for its description: family, seed and every parameter."""
    items = ", ".join(f"{f.name}={getattr(config, f.name)}" for f in dataclasses.fields(config)
                      if not (f.metadata.get("quiet") and getattr(config, f.name) == f.default))
    return f"generated by epso.generate: family {family}, seed {seed}, {items}"


def generate(family: str, seed: int, **params: Any) -> Scenario:
    """A checked Scenario of ``family`` for ``seed`` and ``params`` (same value type as a loaded file).

    Raises ParameterError for bad parameters and GenerationError when the family cannot meet
    its guarantees with them; never returns a floor that misses one.
    """
    fam = get_family(family)
    seed = check_seed(seed)
    config = make_config(family, params)
    rng = np.random.default_rng(seed)
    name = f"{family}-{seed}"
    where = f"generate {family} seed {seed}"
    problem = ""
    for _ in range(ATTEMPTS):
        try:
            raw = fam.build(config, rng, name)
            raw["description"] = describe(family, seed, config)
            scenario = scenario_from_dict(raw, where=where)
            check_guarantees(scenario, config.margin, where)
            return scenario
        except GenerationError as exc:
            problem = str(exc)
    raise GenerationError(f"{problem} (after {ATTEMPTS} attempts; ease the parameters)")
