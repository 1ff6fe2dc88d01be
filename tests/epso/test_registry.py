"""epso.registry.Registry: the one registry of every extensible kind, its listing and its one wording."""

from __future__ import annotations

import re

import pytest

from epso.errors import ParameterError
from epso.generate import FAMILIES
from epso.paths import ROOT
from epso.planners import PLANNERS, get_planner, planner_names
from epso.planners.readings import READINGS
from epso.registry import Registry
from epso.scenario.actors import ACTOR_KINDS
from sim.actors.behaviours import BEHAVIOURS
from sim.avoidance import MODES, avoidance_names
from sim.backends import BACKENDS, backend_names
from sim.cli import COMMAND_MODULES, COMMANDS
from sim.estimation import ESTIMATORS
from sim.execution import EXECUTIONS
from sim.export import EXPORTERS
from sim.realism.presets import PRESETS
from sim.sweep.executor import EXECUTORS, executor_names

KINDS = {"planner": PLANNERS, "avoidance": MODES, "dynamics": BACKENDS, "family": FAMILIES,
         "--executor": EXECUTORS, "command": COMMAND_MODULES, "reading": READINGS, "actor kind": ACTOR_KINDS,
         "actor behaviour": BEHAVIOURS, "realism": PRESETS, "localisation": ESTIMATORS, "execution": EXECUTIONS,
         "exporter": EXPORTERS}
"""Every Registry of the project (test_every_registry_is_listed_here finds any new one)."""


def test_register_get_names_in_registration_order() -> None:
    reg: Registry[int] = Registry("thing")
    reg.register("b", 2)

    @reg.register("a")
    def a() -> int:
        return 1

    assert reg.names() == ("b", "a") and list(reg) == ["b", "a"] and len(reg) == 2
    assert reg.get("b") == 2 and reg["a"] is a and "a" in reg and "c" not in reg
    reg.register("b", 2)  # the same entry again is no change
    with pytest.raises(ValueError, match="thing 'b' is already registered"):
        reg.register("b", 3)


def test_lazy_entries_import_on_first_get_only() -> None:
    reg: Registry[object] = Registry("thing")
    reg.register("dumps", "json:dumps")
    reg.register("module", "json:")
    assert reg.names() == ("dumps", "module")
    import json

    assert reg.get("dumps") is json.dumps and reg.get("module") is json
    assert reg.items() == [("dumps", json.dumps), ("module", json)]


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_refuses_an_unknown_name_with_the_one_wording(kind: str) -> None:
    reg = KINDS[kind]
    assert isinstance(reg, Registry) and reg.kind == kind and len(reg) >= 2
    with pytest.raises(ParameterError) as info:
        reg.get("no-such")
    assert str(info.value) == f"{kind}: must be one of {', '.join(reg.names())} (got 'no-such')"
    with pytest.raises(ParameterError, match=re.escape("blocks[1].x: must be one of ")):
        reg.check("no-such", "blocks[1].x")


def test_every_registry_is_listed_here() -> None:
    """A new ``Registry("kind")`` in sim/ or epso/ joins KINDS, so the wording test covers it."""
    made = sorted(m for path in sorted((ROOT / "sim").rglob("*.py")) + sorted((ROOT / "epso").rglob("*.py"))
                  if path.name != "registry.py" or path.parent.name != "epso"
                  for m in re.findall(r'Registry\("([^"]+)"\)', path.read_text(encoding="utf-8")))
    assert made == sorted(KINDS), made


def test_the_listing_functions_are_the_registries_own() -> None:
    assert planner_names() == PLANNERS.names() and {"mpso", "epso", "epso-safe"} <= set(planner_names())
    assert avoidance_names() == MODES.names() and MODES.names()[:4] == ("yield", "thesis", "none", "orca")
    assert backend_names() == BACKENDS.names() and BACKENDS.names()[:2] == ("mujoco", "kinematic")
    assert executor_names() == EXECUTORS.names() == ("local", "ray")
    assert COMMAND_MODULES.names() == tuple(COMMANDS)
    assert get_planner("epso").name == "epso"


def test_a_lazy_entry_accepts_the_object_it_names_and_refuses_another() -> None:
    reg: Registry[object] = Registry("thing")
    reg.register("dumps", "json:dumps")
    import json

    reg.register("dumps", json.dumps)  # json's own registration of what the entry point named
    assert reg.get("dumps") is json.dumps
    reg.register("loads", "json:loads")
    with pytest.raises(ValueError, match="thing 'loads' is already registered"):
        reg.register("loads", json.dumps)


def test_the_executors_register_over_their_lazy_entries() -> None:
    from sim.sweep.local import LocalExecutor

    assert EXECUTORS.get("local") is LocalExecutor


def test_an_entry_can_be_removed_and_an_unknown_name_is_refused_in_the_one_wording() -> None:
    reg: Registry[int] = Registry("widget")
    reg.register("a", 1)
    reg.register("b", 2)
    reg.remove("a")
    assert reg.names() == ("b",) and "a" not in reg
    with pytest.raises(ParameterError, match=r"widget: must be one of b \(got 'a'\)"):
        reg.remove("a")
