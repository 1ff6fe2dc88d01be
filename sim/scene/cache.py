"""Compiled scenes kept per process: a trial gets a copy of its scenario's model instead of a fresh compile.

A sweep worker runs one scenario many times (every planner, seed and dynamics); building and
compiling its MjSpec costs about 5 ms a trial, copying the compiled MjModel about 0.3 ms.
``trial_scene`` returns a Scene whose ``model`` is the trial's own copy (trials may edit it:
``skip_rangefinders``, sim.realism's variation) and whose spec and index are shared read-only
with the other trials of that scene (nothing changes them after the build). The copy is MuJoCo's
``mj_copyModel``: byte for byte the model a fresh build compiles, so results do not change.

Entries are keyed by the Scenario object itself (it holds dicts, so it is not hashable): the cache
keeps the scenario alive with its scene, so an id is never reused while its entry exists. A sweep
worker gets one Scenario object per floor (sim.sweep.worker.parsed_scenario); a caller that loads
the scenario anew each time simply misses and builds.
"""

from __future__ import annotations

import copy
from collections import OrderedDict
from dataclasses import replace

from epso.scenario.model import Scenario
from sim.scene.build import DEFAULT_TIMESTEP, Scene, build_scene

CACHE_SIZE = 8
"""Scenes kept: a sweep's worker cycles through a few floors; a 500-robot model is some MB."""

_SCENES: OrderedDict[tuple, tuple[Scenario, Scene]] = OrderedDict()


def trial_scene(scenario: Scenario, *, timestep: float = DEFAULT_TIMESTEP, gyro: bool = False,
                lidar_rays: int = 0) -> Scene:
    """``build_scene(scenario, timestep=..., gyro=..., lidar_rays=...)`` with a model of the trial's own,
    copied from the one compiled the first time this process asked for that scenario and options."""
    key = (id(scenario), float(timestep), bool(gyro), int(lidar_rays))
    hit = _SCENES.get(key)
    if hit is None or hit[0] is not scenario:
        scene = build_scene(scenario, timestep=timestep, gyro=gyro, lidar_rays=lidar_rays)
        _SCENES[key] = (scenario, scene)
        if len(_SCENES) > CACHE_SIZE:
            _SCENES.popitem(last=False)
        hit = _SCENES[key]
    _SCENES.move_to_end(key)
    return replace(hit[1], model=copy.copy(hit[1].model))


def clear_scenes() -> None:
    """Forget every kept scene (frees their models)."""
    _SCENES.clear()
