"""One physics trial: plan, build the scene, drive every robot along its path, measure.

``run_trial(scenario, planner, seed, settings=run_settings(...), observer=..., plan=...)`` plans
(or takes a plan or explicit paths), builds the
scene and a physics backend (sim.backends: ``mujoco`` or the ``kinematic`` twin) and runs
the control loop at ``control_rate_hz`` until every robot is done, the time limit passes, a
robot is stuck or the physics goes unstable. Those outcomes are statuses of the
``TrialResult``, never exceptions.

Owns: ``result`` (RobotResult, TrialResult, write_result), ``settings`` (TrialSettings, RunSettings
and their checks), ``tracks`` (what each robot tracks), ``loop`` (the tick: observe -> track ->
avoid -> monitor -> observer -> advance), ``monitor`` (goals, progress, stuck, touches,
status), ``feed`` (the observer stage), ``metrics`` (per-robot numbers from the buffers),
``outcome`` (the status rules), ``tables`` (the CLI's text table), ``run`` (run_trial), ``observer`` (the
TrialObserver protocol). May import epso, sim.backends, sim.avoidance, sim.control, sim.scene; never sim.cli,
sim.recording or sim.viz.
"""

from sim.trial.loop import ControlHook
from sim.trial.result import (
    EVENT_KINDS,
    ROBOT_STATUSES,
    SCHEMA,
    STATUSES,
    RobotResult,
    TrialResult,
    load_result,
    write_result,
)
from sim.trial.run import run_trial
from sim.trial.settings import MAX_TIME_LIMIT_S, RunSettings, TrialSettings, run_settings
from sim.trial.tables import results_table

__all__ = [
    "EVENT_KINDS", "MAX_TIME_LIMIT_S", "ROBOT_STATUSES", "SCHEMA", "STATUSES", "ControlHook", "RobotResult",
    "RunSettings", "TrialResult", "TrialSettings", "load_result", "results_table", "run_settings", "run_trial",
    "write_result",
]
