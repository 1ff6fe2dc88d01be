"""Path tracking: what each robot does to follow its path, one compiled call per tick for all robots.

Owns: ``pursuit`` (pure pursuit: PursuitParams, the packed paths, the controller state and step),
``pursuit_kernel`` (its numba kernels), ``timed`` (pure pursuit held to a coordinated plan's
timing) and ``tracker`` (the ``Tracker`` stage the trial loop calls, and the choice between
pure and timed tracking). May import numpy, numba, epso.params and epso.geometry only: no MuJoCo (the loop
feeds poses it read), nothing of sim.trial.
"""

from sim.control.pursuit import (
    Command,
    ControllerState,
    PathSet,
    PursuitParams,
    initial_state,
    pack_paths,
    pursuit_step,
    reacquire,
)
from sim.control.timed import TimedTracker, TimingParams
from sim.control.tracker import PursuitTracker, Tracker, make_tracker

__all__ = [
    "Command", "ControllerState", "PathSet", "PursuitParams", "PursuitTracker", "TimedTracker", "TimingParams",
    "Tracker", "initial_state", "make_tracker", "pack_paths", "pursuit_step", "reacquire",
]  # fmt: skip
