"""Scenarios: the YAML file format, its checks, the loaded immutable ``Scenario`` and its dump.

Owns: ``schema`` (the pydantic models and the limits of a scenario file), ``model`` (the frozen
Scenario value, ``load_scenario`` / ``parse_scenario`` / ``scenario_from_dict``, the built-in
scenarios), ``dump`` (a Scenario back to ordinary YAML). May import epso.errors, epso.geometry,
epso.paths, numpy, pyyaml and pydantic only: every other room of epso reads scenarios, so this
one reads none of them.

    from epso.scenario import load_scenario
    s = load_scenario("thesis-env1")          # a built-in name or a path
"""

from epso.scenario.dump import dump_scenario, obstacle_to_dict, robot_to_dict, scenario_to_dict
from epso.scenario.model import (
    MAX_OBSTACLES,
    MAX_ROBOTS,
    MAX_WORLD_M,
    NAME_PATTERN,
    Box,
    Circle,
    Obstacle,
    RobotConfig,
    RobotSpec,
    Scenario,
    World,
    box_signed_distance,
    builtin_scenarios,
    circle_signed_distance,
    load_scenario,
    parse_scenario,
    resolve_scenario_path,
    scenario_from_dict,
    scenario_summary,
    signed_distance,
    wall_boxes,
)

__all__ = [
    "MAX_OBSTACLES", "MAX_ROBOTS", "MAX_WORLD_M", "NAME_PATTERN", "Box", "Circle", "Obstacle", "RobotConfig",
    "RobotSpec", "Scenario", "World", "box_signed_distance", "builtin_scenarios", "circle_signed_distance",
    "dump_scenario", "load_scenario", "obstacle_to_dict", "parse_scenario", "resolve_scenario_path", "robot_to_dict",
    "scenario_from_dict", "scenario_to_dict", "scenario_summary", "signed_distance", "wall_boxes",
]  # fmt: skip
