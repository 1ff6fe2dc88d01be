"""Videos of trials: the MuJoCo scene rendered offscreen while the trial runs, written as H.264 MP4.

``VideoRecorder`` is a ``sim.trial.observer.TrialObserver``. It keeps its own copy of the scene
(no rays) and, at each frame time, poses the robots from the step the trial reports
(positions and quaternions, the same arrays a recording gets) and renders it with a
``sim.viz.renderer.SceneRenderer``; so it works for either physics backend and never touches the
trial's own MjData. Frame i shows the latest control tick at or before sim time
``i * speed / fps``: with 25 Hz control and 30 fps, about every tick is rendered and a few
frames repeat. ``Mp4Writer`` encodes through imageio-ffmpeg (its wheel ships ffmpeg) to
``PATH.partial`` and renames it to ``PATH`` when closed, so a killed run never leaves a
truncated PATH.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from epso.errors import InputError
from epso.scenario.model import load_scenario
from sim.trial.observer import TrialObserver

DEFAULT_FPS = 30.0
DEFAULT_VIDEO_WIDTH = 960
PARTIAL_SUFFIX = ".partial"
VIDEO_SLICES, VIDEO_STACKS = 12, 6
"""Tessellation of cylinders and capsules in video frames (MuJoCo's default 28 x 16)."""


def check_video_path(path: str | Path) -> Path:
    """The .mp4 path as a Path; anything else is an InputError naming it."""
    p = Path(path)
    if p.suffix.lower() != ".mp4":
        raise InputError(f"--video: {p}: must end in .mp4")
    if p.is_dir():
        raise InputError(f"--video: {p}: is a directory, expected a file path")
    return p


class Mp4Writer:
    """Frames (H, W, 3) uint8 to an H.264 MP4 (yuv420p, even sizes), atomically on close."""

    def __init__(self, path: str | Path, width: int, height: int, fps: float = DEFAULT_FPS) -> None:
        import imageio_ffmpeg

        if width % 2 or height % 2:
            raise InputError(f"video size: width and height must be even for H.264 (got {width}x{height})")
        if not 1 <= fps <= 120:
            raise InputError(f"--fps: must be 1..120 (got {fps:g})")
        self.path = check_video_path(path)
        self.partial_path = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.size, self.fps, self.frames = (width, height), float(fps), 0
        self._gen = imageio_ffmpeg.write_frames(
            str(self.partial_path), (width, height), fps=self.fps, codec="libx264", quality=7,
            macro_block_size=2, ffmpeg_log_level="error", output_params=["-f", "mp4"],
        )  # fmt: skip
        self._gen.send(None)
        self._open = True

    def write(self, frame: np.ndarray) -> None:
        """Append one frame (must be the writer's size)."""
        if frame.shape != (self.size[1], self.size[0], 3):
            raise ValueError(f"frame of shape {frame.shape}, expected {(self.size[1], self.size[0], 3)}")
        self._gen.send(np.ascontiguousarray(frame, dtype=np.uint8))
        self.frames += 1

    def close(self) -> Path:
        """Finish encoding and move the file into place (idempotent); returns its path."""
        if self._open:
            self._open = False
            try:
                self._close_encoder()
                _check_mp4(self.partial_path, self.path)
            except BaseException:
                self.partial_path.unlink(missing_ok=True)
                raise
            self.partial_path.replace(self.path)
        return self.path

    def _close_encoder(self) -> None:
        """End imageio-ffmpeg's generator and close ffmpeg's pipes, which it leaves open when ffmpeg
        has already exited (a ResourceWarning, an error under the suite's warnings-as-errors)."""
        frame = self._gen.gi_frame
        proc = frame.f_locals.get("p") if frame is not None else None
        self._gen.close()
        for pipe in (getattr(proc, "stdin", None), getattr(proc, "stdout", None)):
            if pipe is not None and not pipe.closed:
                pipe.close()

    def abort(self) -> None:
        """Stop encoding and delete the partial file."""
        if self._open:
            self._open = False
            self._close_encoder()
            self.partial_path.unlink(missing_ok=True)


def _check_mp4(partial: Path, final: Path) -> None:
    """The encoded file is whole: its top-level MP4 boxes tile the file and one is ``moov`` (ffmpeg
    writes it last; on a full disk it is missing). OSError(ENOSPC) when the disk is full, else ValueError."""
    import errno
    import os

    with partial.open("rb") as f:
        os.fsync(f.fileno())
        size, at, boxes = os.fstat(f.fileno()).st_size, 0, set()
        while at + 8 <= size:
            f.seek(at)
            head = f.read(16)
            n, kind = int.from_bytes(head[:4], "big"), head[4:8]
            n = int.from_bytes(head[8:16], "big") if n == 1 else (size - at if n == 0 else n)
            if n < 8:
                break
            boxes.add(kind)
            at += n
        free = os.fstatvfs(f.fileno())
    if b"moov" in boxes and at == size:
        return
    if free.f_bavail * free.f_frsize < 1024 * 1024:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(final))
    raise ValueError(f"{final}: the encoder left an incomplete MP4 (no moov box)")


class VideoRecorder(TrialObserver):
    """Renders a running trial to MP4; a ``TrialObserver``.

    ``camera``: ``top``, ``perspective`` or ``follow:<robot>``; ``width``/``height`` in pixels
    (height defaults to ``sim.viz.renderer.fitted_height``); ``speed``: sim seconds per video second.
    After the run, ``frames``, ``renders`` (images actually rendered), ``render_s`` and
    ``encode_s`` tell what the video cost.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        camera: str = "top",
        fps: float = DEFAULT_FPS,
        width: int = DEFAULT_VIDEO_WIDTH,
        height: int | None = None,
        speed: float = 1.0,
    ) -> None:
        self.path = check_video_path(path)
        if not 0 < speed <= 100:
            raise InputError(f"--speed: must be in (0, 100] sim seconds per video second (got {speed:g})")
        self.camera, self.fps, self.width, self.height, self.speed = camera, float(fps), width, height, speed
        self.frames = self.renders = 0
        self.render_s = self.encode_s = 0.0
        self._renderer: Any = None
        self._writer: Mp4Writer | None = None
        self._next_t = 0.0

    def on_start(self, scenario: Any, plans: Any, parameters: dict[str, Any]) -> None:
        """Build the scene copy and the renderer (planned paths and goals drawn) and open the file."""
        from sim.scene.build import build_scene
        from sim.viz.renderer import SceneRenderer, fitted_height

        scenario = load_scenario(scenario)
        self._scene = build_scene(scenario, with_rays=False)
        quality = self._scene.model.vis.quality  # this copy only: coarser round geoms, a third less per frame
        quality.numslices, quality.numstacks = VIDEO_SLICES, VIDEO_STACKS
        self._data = self._scene.make_data()
        height = self.height or fitted_height(scenario, self.camera.split(":")[0], self.width)
        paths = {r.name: np.asarray(r.path, dtype=float) for r in plans.robots} if plans is not None else None
        self._renderer = SceneRenderer(self._scene, self.width, height, camera=self.camera, paths=paths, goals=True)
        self._writer = Mp4Writer(self.path, self.width, height, self.fps)

    def on_step(self, step: int, sim_time: float, positions: np.ndarray, quaternions: np.ndarray, metrics) -> None:  # noqa: ANN001
        """At frame times: pose the scene copy like the trial and render (repeats fill the gaps)."""
        if self._writer is None or sim_time + 1e-9 < self._next_t:
            return
        t0 = time.perf_counter()
        frame = self._render(positions, quaternions)
        t1 = time.perf_counter()
        while self._next_t <= sim_time + 1e-9:
            self._writer.write(frame)
            self.frames += 1
            self._next_t = self.frames * self.speed / self.fps
        self.render_s += t1 - t0
        self.encode_s += time.perf_counter() - t1

    def _render(self, positions: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
        from sim.viz.renderer import pose_data

        pose_data(self._scene, self._data, positions, quaternions)
        self.renders += 1
        return self._renderer.render(self._data)

    def on_rays(self, step, sim_time, origins, directions, distances) -> None:  # noqa: ANN001
        """Rays are not drawn in videos."""

    def on_event(self, step: int, sim_time: float, text: str, level: str = "INFO") -> None:
        """Events are not drawn in videos."""

    def on_finish(self, result: Any) -> None:
        """Close the file (also after an exception: the frames so far are a valid video)."""
        if self._writer is not None:
            self._writer.close()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
