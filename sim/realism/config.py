"""The realism a trial runs with: the CLI's or sweep's choice over the scenario's ``realism:`` block.

The block holds ``preset`` and ``localisation`` and any flat realism parameters; the trial's own
``realism`` preset, ``localisation`` and overrides (``--param realism.K=V``) win over it. Every
key is checked by epso.params (errors name ``realism.K``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from epso.registry import unknown_name
from sim.estimation import ESTIMATORS
from sim.realism.presets import PRESETS, realism_settings
from sim.realism.runtime import RealismConfig


def realism_config(scenario: Any, preset: str | None, localisation: str | None,
                   overrides: Mapping[str, Any] | None) -> RealismConfig:
    """The RealismConfig of one trial (ParameterError naming the first bad key)."""
    block = dict(getattr(scenario, "realism", {}) or {})
    chosen = preset if preset is not None else block.pop("preset", "none")
    block.pop("preset", None)
    loc = localisation if localisation is not None else block.pop("localisation", "truth")
    block.pop("localisation", None)
    if not isinstance(chosen, str):
        raise unknown_name("realism", chosen, PRESETS.names())
    PRESETS.check(chosen)
    if not isinstance(loc, str):
        raise unknown_name("localisation", loc, ESTIMATORS.names())
    ESTIMATORS.check(loc)
    settings = realism_settings(chosen, {**block, **dict(overrides or {})})
    return RealismConfig(settings=settings, localisation=loc, preset=chosen)


def split_realism_params(params: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(planner overrides, realism overrides) of ``--param`` keys: ``realism.K`` go to the second."""
    planner = {k: v for k, v in params.items() if not k.startswith("realism.")}
    real = {k[len("realism."):]: v for k, v in params.items() if k.startswith("realism.")}
    return planner, real


def check_realism_param(name: str, value: Any) -> None:
    """One sweep ``realism.K`` value: ``preset``, ``localisation`` or a realism parameter (ParameterError)."""
    if name == "preset":
        PRESETS.check(value) if isinstance(value, str) else PRESETS.check(repr(value))
    elif name == "localisation":
        ESTIMATORS.check(value) if isinstance(value, str) else ESTIMATORS.check(repr(value))
    else:
        realism_settings("none", {name: value})


def realism_kwargs(params: Mapping[str, Any]) -> dict[str, Any]:
    """run_settings' realism keys from a sweep trial's ``realism.K`` parameters (none: {})."""
    real = {k.partition(".")[2]: v for k, v in params.items() if k.startswith("realism.")}
    if not real:
        return {}
    preset, loc = real.pop("preset", None), real.pop("localisation", None)
    return {"realism": preset, "localisation": loc, "realism_params": real}
