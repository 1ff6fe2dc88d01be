"""Pictures of scenes and trials: offscreen renders, the marks drawn on them, labels, videos, figures.

Owns: ``renderer`` (PNG snapshots and video frames of a scene, ``SceneRenderer``), ``marks``
(planned paths, goals and top-view discs as scene geoms), ``annotate`` (robot labels and a scale
bar on a top view, Pillow), ``video`` (the H.264 MP4 ``VideoRecorder`` observer) and
``trial_figure`` (matplotlib: planned beside driven paths, without rerun). May import
sim.scene, sim.trial.observer, epso.scenario, epso.palette, epso.errors, mujoco, Pillow, imageio
and matplotlib; nothing of sim imports sim.viz but the CLI, the report's overlay and the bench.

The names below are re-exported lazily (PEP 562), so a report that draws a trial figure does
not load MuJoCo and an OpenGL context it does not use.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "SceneRenderer": "renderer", "render_image": "renderer", "render_snapshot": "renderer", "save_png": "renderer",
    "load_png": "renderer", "parse_camera": "renderer", "annotate_top_view": "annotate", "VideoRecorder": "video",
    "Mp4Writer": "video", "draw_trial": "trial_figure", "plot_trial": "trial_figure",
    "tracks_from_result": "trial_figure",
}  # fmt: skip
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """``from sim.viz import render_snapshot``: import the owning module on first use."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'sim.viz' has no attribute {name!r}")
    return getattr(importlib.import_module(f"sim.viz.{_EXPORTS[name]}"), name)
