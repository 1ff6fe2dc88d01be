"""The navigation benchmarks' standard per-robot metrics of every trial: SPL, the BARN score,
integrated jerk, minimum time-to-collision and time within a proximity distance of another robot.

Definitions (docs/trials.md "Standard navigation metrics", with sources): SPL, Anderson et al.
2018; the BARN score, the BARN Challenge (Xiao et al. 2022, its evaluator's
``1_success * OT / clip(AT, 2 OT, 8 OT)``); integrated jerk as Nav2's controller benchmark; TTC
under constant velocity. The formulas live in sim.trial.nav_metrics (shared with the realism
trials); this module applies them to the monitor's per-tick buffers and to the any-angle optimum
of epso.maps.shortest (a visibility graph, cached per floor: sweeps run many seeds on one floor).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

import sim.trial.nav_metrics as nm
from sim.trial.metrics import TrialBuffers

PROXIMITY_GAP_M = 0.5
"""Surface gap to another robot under which the time counts as "within proximity" (ISO 13482's 0.5 m
personal-space figure, the same as nav_metrics.PERSON_NEAR_M for people)."""
BARN_LOW, BARN_HIGH = 2.0, 8.0
"""The BARN evaluator clips the actual time to [2, 8] x the optimal time: a score in {0} u [1/8, 1/2]."""


@dataclass(frozen=True)
class StandardMetrics:
    """Per robot (R,) arrays, as they go into the result JSON."""

    optimal_length_m: np.ndarray
    spl: np.ndarray
    barn_score: np.ndarray
    jerk_linear: np.ndarray
    jerk_angular: np.ndarray
    min_ttc_s: np.ndarray
    proximity_time_s: np.ndarray

    def robot(self, i: int) -> dict[str, float]:
        """Robot ``i``'s values, rounded to 1e-6, as RobotResult keywords."""
        return {k: round(float(getattr(self, k)[i]), 6) for k in self.__dataclass_fields__}


_GRAPHS: dict[tuple[str, float], Any] = {}
"""Visibility graphs already built in this process, by floor and clearance (sweeps reuse floors)."""
CACHE_SIZE = 64


_LENGTHS: dict[tuple[int, float], tuple[Any, np.ndarray]] = {}
"""The last scenarios' optimal lengths by scenario object (kept alive with them, so an id is not reused):
a sweep worker drives one Scenario object many times (sim.sweep.worker.parsed_scenario)."""


def optimal_lengths(scenario: Any, radius: float) -> np.ndarray:
    """(R,) shortest free length of each robot, start to goal, for its disc (epso.maps.shortest), graphs
    cached by floor and the lengths by scenario object (a copy each call: the caller may edit it)."""
    memo = (id(scenario), float(radius))
    hit = _LENGTHS.get(memo)
    if hit is None or hit[0] is not scenario:
        if len(_LENGTHS) >= CACHE_SIZE:
            _LENGTHS.clear()
        hit = _LENGTHS[memo] = (scenario, _optimal_lengths(scenario, radius))
    return hit[1].copy()


def _optimal_lengths(scenario: Any, radius: float) -> np.ndarray:
    """``optimal_lengths`` computed: the visibility graph of the floor (cached) searched per robot."""
    from epso.maps.shortest import VisibilityGraph, shortest_free_length

    key = (_floor_key(scenario), float(radius))
    if key not in _GRAPHS:
        if len(_GRAPHS) >= CACHE_SIZE:
            _GRAPHS.clear()
        _GRAPHS[key] = VisibilityGraph(scenario, float(radius))
    return np.array([shortest_free_length(scenario, r.start, r.goal, radius, _GRAPHS[key]) for r in scenario.robots])


def _floor_key(scenario: Any) -> str:
    """A key naming the floor's free space: its world and obstacles (the robots do not change it)."""
    from epso.scenario import scenario_to_dict

    d = scenario_to_dict(scenario)
    return json.dumps({"world": d.get("world"), "obstacles": d.get("obstacles")}, sort_keys=True, default=str)


def standard_metrics(  # noqa: PLR0913
    scenario: Any, buffers: TrialBuffers, dt: float, radius: float, max_speed: float, success: np.ndarray,
    time_to_goal: np.ndarray, executed_length: np.ndarray,
) -> StandardMetrics:
    """Every standard metric of one trial from the monitor's buffers (positions, yaw, speed per tick)."""
    n = buffers.count
    pos, yaw, speed = buffers.positions[:n], buffers.yaw[:n], buffers.speed[:n]
    opt = optimal_lengths(scenario, radius)
    spl = nm.spl(success, opt, executed_length)
    ot = opt / max_speed
    at = np.where(np.isfinite(time_to_goal), time_to_goal, np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        barn = np.where(success & np.isfinite(at), ot / np.clip(at, BARN_LOW * ot, BARN_HIGH * ot), 0.0)
    jl, ja = nm.integrated_jerk(speed, yaw, dt)
    ttc, near = _pairwise(pos, radius, dt)
    return StandardMetrics(opt, spl, barn, jl, ja, ttc, near)


def _pairwise(pos: np.ndarray, radius: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Least time-to-collision and time near another robot (R,): one compiled sweep over ticks and
    pairs (sim.trial.pair_kernel) making each tick's velocities as nav_metrics.velocities does."""
    from sim.trial.pair_kernel import ttc_near_sweep

    ttc, near = ttc_near_sweep(np.ascontiguousarray(pos, dtype=float), float(dt), float(radius), PROXIMITY_GAP_M,
                               nm.TTC_HORIZON_S)
    return ttc, near * dt  # tick counts (exact), times dt once
