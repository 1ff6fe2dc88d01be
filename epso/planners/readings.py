"""The readings of the thesis' unstated fitness term, each a named bundle of swarm parameters.

The thesis' fitness totals hold a term beyond eq. 3.6-3.7 it never writes down; each reading
is one way to fill it (docs/planners.md "Readings" quotes the passage each rests on and the
rule that picked the default). ``reproduce`` runs the thesis comparison under every reading,
passing ``READINGS.get(name)`` as planner parameters.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

from epso.registry import Registry

READINGS: Registry[MappingProxyType] = Registry("reading")


def _reading(name: str, **params: Any) -> None:
    """Register ``name`` as the read-only parameter bundle ``params``."""
    READINGS.register(name, MappingProxyType(dict(params)))


_reading("inverse-clearance", unstated_term="inverse-clearance", unstated_weight=100.0)
_reading("weak-clearance", unstated_term="inverse-clearance", unstated_weight=1.0)
_reading("constant", unstated_term="constant", unstated_weight=10.74)
_reading("none", unstated_term="none")
_reading("hinge", unstated_term="hinge", unstated_weight=100.0, hinge_range_m=1.0)

DEFAULT_READING = "weak-clearance"
"""The reading mpso/epso run by default (epso.pso.SwarmParams' defaults): picked by the rule of docs/planners.md."""

TUNED_ON_FLOORS = frozenset({"weak-clearance", "hinge"})
"""Readings whose free constant was chosen on the tuning floors (warehouse, thesis-pairs seeds 100-119)."""


def reading_params(name: str) -> dict[str, Any]:
    """The swarm parameters of reading ``name`` (ParameterError naming the readings if unknown)."""
    return dict(READINGS.get(name))
