"""Rerun recordings (.rrd) of trials and plans, in the entity layout of docs/recording.md.

Owns: the static scene (``scene``), the plan and plan-only recordings (``plan``), the viewer
layout (``blueprint``), the step and ray buffers (``buffers``), the trial recorder
(``recorder``), the atomic ``.partial`` -> final file writer (``writer``), names and ids
(``names``), colours and mark sizes (``style``), property values (``values``).
May import: rerun, numpy, ``epso`` (scenario, palette, errors); not MuJoCo, not the trial.
"""

from sim.recording.blueprint import plan_blueprint, trial_blueprint
from sim.recording.names import APPLICATION_ID, PARTIAL_SUFFIX, check_recording_path, trial_recording_id
from sim.recording.plan import record_plan
from sim.recording.recorder import DEFAULT_FLUSH_EVERY, METRICS, TrialRecorder
from sim.recording.style import robot_color

__all__ = [
    "APPLICATION_ID",
    "DEFAULT_FLUSH_EVERY",
    "METRICS",
    "PARTIAL_SUFFIX",
    "TrialRecorder",
    "check_recording_path",
    "plan_blueprint",
    "record_plan",
    "robot_color",
    "trial_blueprint",
    "trial_recording_id",
]
