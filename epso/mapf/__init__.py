"""MAPF on grids: MovingAI benchmark import, external plans and their checks, the action dependency
graph, and the built-in prioritized planner (registered as ``mapf-prioritized``).

Owns: grid.py (the grid of a scenario, cell <-> world), movingai.py (.map/.scen -> Scenario),
plans.py (SMART and JSON plans, checks with vertex/edge conflicts), adg.py (Hönig et al. 2019),
prioritized.py (the planner). Imports numpy, scipy and epso; never mujoco or sim.
"""

from __future__ import annotations

from epso.mapf.adg import ADG, build_adg, check_acyclic
from epso.mapf.grid import GRID_KEY, Grid, grid_of
from epso.mapf.movingai import merge_boxes, movingai_scenario, parse_map, parse_scen
from epso.mapf.plans import FORMATS, GridPlan, check_grid_plan, first_conflict, parse_smart, read_plan_file

__all__ = ["ADG", "FORMATS", "GRID_KEY", "Grid", "GridPlan", "build_adg", "check_acyclic", "check_grid_plan",
           "first_conflict", "grid_of", "merge_boxes", "movingai_scenario", "parse_map", "parse_scen",
           "parse_smart", "read_plan_file"]
