"""The hook through which a running trial reports what happens (recorders, progress, tests).

The trial loop calls these methods with numpy arrays it already has, so an observer costs
no extra MuJoCo queries. ``sim.recording`` implements it for rerun; ``NullObserver`` does nothing.
All arrays are per robot in scenario order; positions are world metres, quaternions are
MuJoCo's (w, x, y, z).

``on_attach(backend)``: the trial calls it once, right after ``on_start``, with its physics
backend (sim.backends). An observer that subclasses ``TrialObserver`` inherits a no-op for
every hook it does not define (``on_attach`` included). ``backend.model`` and
``backend.data`` are the MuJoCo model and data that hold the robots' current poses at every
later call (under the kinematic twin too: it places its poses there), so an observer can
render frames (mujoco.Renderer) from them in ``on_step``. Read them; never step or edit them.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np


class TrialObserver(Protocol):
    """What a trial tells the outside world, in the order it happens."""

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        """Once, after planning and scene building: static geometry and the planned paths.

        ``scenario`` is an ``epso.scenario.model.Scenario``; ``plans`` the planner's result
        (``epso.planners.Plan``) or None when planning failed.
        """

    def on_attach(self, backend: Any) -> None:
        """Once, right after ``on_start``: the physics backend whose MuJoCo model and data hold the poses."""

    def on_step(
        self,
        step: int,
        sim_time: float,
        positions: np.ndarray,
        quaternions: np.ndarray,
        metrics: dict[str, np.ndarray],
    ) -> None:
        """Every logged physics step: positions (R, 3), quaternions wxyz (R, 4), and named
        per-robot scalars (R,) such as speed, tracking_error, clearance, wheel_speed_left/right."""

    def on_rays(
        self, step: int, sim_time: float, origins: np.ndarray, directions: np.ndarray, distances: np.ndarray
    ) -> None:
        """Every control tick: ray origins and unit directions (R, K, 3) and distances (R, K),
        where a distance < 0 means nothing within range."""

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        """Something happened: goal reached, avoidance on/off, contact, status."""

    def on_finish(self, result: Any) -> None:
        """Once, always (also after an exception): the TrialResult, or None if the trial raised."""


class NullObserver(TrialObserver):
    """An observer that ignores everything (the default)."""

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        pass

    def on_attach(self, backend: Any) -> None:
        pass

    def on_step(self, step, sim_time, positions, quaternions, metrics) -> None:  # noqa: ANN001
        pass

    def on_rays(self, step, sim_time, origins, directions, distances) -> None:  # noqa: ANN001
        pass

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        pass

    def on_finish(self, result: Any) -> None:
        pass


class Observers(TrialObserver):
    """Several observers heard as one (``trial --record`` and ``--mcap`` together), in the order given.

    ``on_finish`` reaches every observer even when one raises (each finalises its file); the first
    error is raised after all were told.
    """

    def __init__(self, *observers: Any) -> None:
        self.observers = [o for o in observers if o is not None]

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        for o in self.observers:
            o.on_start(scenario, plans, parameters)

    def on_attach(self, backend: Any) -> None:
        for o in self.observers:
            o.on_attach(backend)

    def on_step(self, step, sim_time, positions, quaternions, metrics) -> None:  # noqa: ANN001
        for o in self.observers:
            o.on_step(step, sim_time, positions, quaternions, metrics)

    def on_rays(self, step, sim_time, origins, directions, distances) -> None:  # noqa: ANN001
        for o in self.observers:
            o.on_rays(step, sim_time, origins, directions, distances)

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        for o in self.observers:
            o.on_event(step, sim_time, text, level)

    def on_realism(self, step: int, sim_time: float, estimate: np.ndarray, actor_pos: np.ndarray,
                   actor_yaw: np.ndarray) -> None:
        """A realism trial's extras (sim.trial.feed), to the observers that take them (the .rrd and the MCAP)."""
        for o in self.observers:
            fn = getattr(o, "on_realism", None)
            if fn is not None:
                fn(step, sim_time, estimate, actor_pos, actor_yaw)

    def on_finish(self, result: Any) -> None:
        error: BaseException | None = None
        for o in self.observers:
            try:
                o.on_finish(result)
            except Exception as exc:  # noqa: BLE001 (re-raised below, after every observer finalised)
                error = error or exc
        if error is not None:
            raise error
