"""How a timed plan is executed: the registry of executors (``--execution adg|clock``) and injected delays.

* ``adg`` (default for timed plans): the action dependency graph of Hönig et al. (2019); robots
  wait at cell boundaries for the robots scheduled before them (sim.execution.adg). Collision-free
  under any delays as long as the robots stay on their paths.
* ``clock``: today's timed tracking against an absolute clock (sim.control.timed): fast, but a
  robot that falls behind is not waited for.

An executor is a factory ``make(pursuit, tracks, dt, context) -> (tracker, parameters)`` registered in
``EXECUTIONS``; the tracker is a trial-loop stage (sim.trial.loop.Tracker's calls). ``--delays P,S``:
at each action every robot stalls S seconds with probability P, drawn from the trial seed.
"""

from __future__ import annotations

from epso.registry import Registry
from sim.execution.context import Delays, ExecutionContext, FinishedSleep, parse_delays, skip_rangefinders

EXECUTIONS: Registry = Registry("execution")
EXECUTIONS.register("adg", "sim.execution.timed:make_adg")
EXECUTIONS.register("clock", "sim.execution.timed:make_clock")

__all__ = ["EXECUTIONS", "Delays", "ExecutionContext", "FinishedSleep", "parse_delays", "skip_rangefinders"]
