"""What every bench part shares: the scenario, the swarm planners, progress ticks, CPU count."""

from __future__ import annotations

import os
from collections.abc import Callable

import mujoco

from epso.planners import PLANNERS
from epso.planners.pso.planners import PsoPlanner
from sim.scene.build import DEFAULT_TIMESTEP
from sim.trial.settings import TrialSettings

Tick = Callable[[], None]
"""Called once per finished repeat (progress bars)."""

SCENARIO = "thesis-env1"
PSO_PLANNERS = tuple(name for name, cls in PLANNERS.items() if issubclass(cls, PsoPlanner))
"""The swarm planners the planning figures cover (the OMPL baselines are not the swarm's speed)."""
PLANNING_SHARE_GOAL = 0.05
"""Planning at most 5 % of a thesis-env1 trial's wall time (plan + drive), for every swarm planner."""
SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
CONTROL_SUBSTEPS = max(1, round(1.0 / (TrialSettings().control_rate_hz * DEFAULT_TIMESTEP)))
"""mj_step calls per control tick at the default step and control rate (rays on the last of them)."""


def tick_once(tick: Tick | None) -> None:
    """Advance the progress bar by one repeat, if there is one."""
    if tick is not None:
        tick()


def cpu_count() -> int:
    """CPUs this process may run on (the affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1
