"""The planner registry: a planner is a class registered by name, with its own frozen config.

Adding a planner is one module::

    @register_planner("straight")
    class Straight(Planner):
        description = "a straight line to the goal"
        Config = StraightConfig            # a frozen dataclass of epso.params.param fields

        def solve(self, scenario, seed): ...   # -> PlannerOutput

``default_config()`` returns the class's defaults (mujoco_playground style); ``plan()``
applies the scenario's ``planner:`` block and the caller's overrides to it, validated by
epso.params (one place, one style).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

from epso.params import flat_dict
from epso.planners.result import RobotPlan
from epso.registry import Registry
from epso.scenario.model import Scenario


@dataclass(frozen=True)
class PlannerOutput:
    """What a planner's ``solve`` returns: one RobotPlan per robot (scenario order) and its work."""

    robots: tuple[RobotPlan, ...]
    evaluations: int = 0
    """Fitness evaluations (swarms) or collision checks (sampling planners), for benchmarks."""


class Planner(ABC):
    """A planner for every robot of a scenario, configured by a frozen ``Config`` dataclass."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    Config: ClassVar[type]

    def __init__(self, config: Any = None) -> None:
        self.config = self.default_config() if config is None else config

    @classmethod
    def default_config(cls) -> Any:
        """This planner's defaults (a fresh frozen Config instance)."""
        return cls.Config()

    def parameters(self) -> dict[str, Any]:
        """The parameters in force as one flat dict (the plan JSON's ``parameters``)."""
        return flat_dict(self.config)

    def prepare_map(self, scenario: Scenario) -> None:
        """Build the one-time map set-up a plan on ``scenario`` needs (grids, distance fields), cached in the
        process; ``plan`` times it as ``setup_time_s``, apart from the planner's own ``planning_time_s``."""
        return None  # a planner without map data to build

    @abstractmethod
    def solve(self, scenario: Scenario, seed: int) -> PlannerOutput:
        """Plan every robot of ``scenario``; all randomness from a Generator seeded with ``seed``."""


PLANNERS: Registry[type[Planner]] = Registry("planner")
"""Registered planner classes by name, in registration order."""


def register_planner(name: str) -> Callable[[type[Planner]], type[Planner]]:
    """Class decorator: register a Planner subclass under ``name`` (refuses a name taken by another class)."""

    def add(cls: type[Planner]) -> type[Planner]:
        PLANNERS.register(name, cls)
        cls.name = name
        return cls

    return add


planner_names = PLANNERS.names
"""Names of every registered planner, in registration order (the registry's own listing)."""
get_planner = PLANNERS.get
"""The planner class called ``name``; ParameterError in the registry's one wording otherwise."""
planner_spec = get_planner
"""Older name of ``get_planner`` (sim's CLI checks planner names with it)."""
