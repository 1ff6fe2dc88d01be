"""Generated scenarios: families of floors that make seeds real replicates and layouts unseen.

Owns the family registry (``register_family``), ``generate(family, seed, **params) ->
Scenario`` and the four built-in families (warehouse, clutter, thesis-pairs, crossing), each
with its parameters in a frozen dataclass. Every generated scenario passes the same
validation as a loaded file plus the guarantees in ``epso.generate.guarantees``.
May import epso.scenario.model, epso.scenario.dump, epso.maps.occupancy, epso.maps.reachability, epso.errors
and numpy/scipy; never mujoco, rerun or sim.
"""

from epso.generate import clutter, crossing, thesis_pairs, warehouse  # noqa: F401  (registers the families)
from epso.generate.registry import (
    FAMILIES,
    Family,
    default_config,
    family_names,
    generate,
    get_family,
    make_config,
    register_family,
)

__all__ = [
    "FAMILIES", "Family", "default_config", "family_names", "generate", "get_family", "make_config", "register_family",
]
