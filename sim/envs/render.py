"""The environments' ``render()``: a top-view RGB image of the episode's scene as it is now.

``EnvRenderer`` keeps a render-only copy of the floor's MuJoCo scene (no rays) and a
sim.viz.renderer.SceneRenderer for it, built on the first render and again when an episode
is on another floor. Each frame poses the copy's robots like the fleet's current observation
(``Observation.qpos``, which both backends fill) and draws the followers' planned paths and every
goal in the robots' colours, so it works for MuJoCo and the kinematic twin alike and never touches the
physics. ``render_mode="rgb_array"`` is the one mode (headless: EGL). ``FleetRendering`` is the
``render()`` both the Gymnasium and the PettingZoo env inherit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from epso.errors import ParameterError

RENDER_MODES = ("rgb_array",)


def check_render_mode(render_mode: str | None) -> str | None:
    """``render_mode`` as given when it is None or a supported mode; else a ParameterError."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ParameterError(f"env.render_mode: must be one of {', '.join(RENDER_MODES)} or None "
                             f"(got {render_mode!r})")
    return render_mode


class EnvRenderer:
    """Renders a Fleet's episode from the top camera at ``width`` pixels (height fitted to the floor)."""

    def __init__(self, width: int) -> None:
        self.width = width
        self._renderer: Any = None
        self._floor: Any = None

    def render(self, fleet: Any) -> np.ndarray:
        """(H, W, 3) uint8 image of the fleet's robots where they are now, with paths and goals."""
        from sim.viz.marks import check_paths, extra_geoms
        from sim.viz.renderer import pose_data

        if self._floor is not fleet.scenario or self._renderer is None:
            self._build(fleet)
        elif self._paths_of is not fleet.paths:  # same floor, new episode: other plans, maybe other learners
            paths = check_paths(fleet.scenario, _drawn_paths(fleet))
            if extra_geoms(fleet.scenario, paths) <= self._room:
                self._renderer.paths, self._paths_of = paths, fleet.paths
            else:
                self._build(fleet)
        q = fleet.obs.qpos
        pose_data(self._scene, self._data, q[:, :3], q[:, 3:7])
        return self._renderer.render(self._data)

    def _build(self, fleet: Any) -> None:
        """The scene copy and renderer of the fleet's floor (its followers' paths drawn)."""
        from sim.scene.build import build_scene
        from sim.viz.marks import extra_geoms
        from sim.viz.renderer import SceneRenderer, fitted_height

        self.close()
        scenario = self._floor = fleet.scenario
        self._scene = build_scene(scenario, with_rays=False)
        self._data = self._scene.make_data()
        height = fitted_height(scenario, "top", self.width)
        self._renderer = SceneRenderer(self._scene, self.width, height, camera="top", paths=_drawn_paths(fleet),
                                       goals=True)
        self._paths_of, self._room = fleet.paths, extra_geoms(scenario, self._renderer.paths)

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class FleetRendering:
    """``render()`` for an env that has ``render_mode``, ``fleet`` and ``_renderer`` (the single-robot and
    the parallel env: one copy of it; each env's ``close`` frees the renderer)."""

    render_mode: str | None
    fleet: Any
    _renderer: EnvRenderer

    def render(self) -> np.ndarray | None:
        """The top view now, (H, W, 3) uint8, every robot in its colour, under ``render_mode="rgb_array"``;
        None without a render mode."""
        if self.render_mode is None:
            return None
        return self._renderer.render(self.fleet)


def _drawn_paths(fleet: Any) -> dict[str, np.ndarray]:
    """The followers' planned paths by robot name (a learner's "path" is only the line to its goal)."""
    learners = set(np.asarray(fleet.learners).tolist())
    return {r.name: p for i, (r, p) in enumerate(zip(fleet.scenario.robots, fleet.paths, strict=True))
            if len(p) > 1 and i not in learners}
