"""What a video costs: one trial with and without ``VideoRecorder``, in the same process.

Prints the MP4's size and frame count, wall time per rendered frame, and the ratio of the
trial's wall time with video to without (the same scenario, planner, seed and time limit).

Usage: python scripts/tools/bench_video.py [--scenario thesis-env1] [--planner epso] [--seed 1]
       [--time-limit 10] [--fps 30] [--width 960] [--camera top] [--out trial.mp4] [--json]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path


def main() -> None:
    """Time the trial plain, then with video; print the figures."""
    from sim.trial import run_settings, run_trial
    from sim.viz.video import VideoRecorder

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="thesis-env1")
    p.add_argument("--planner", default="epso")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--time-limit", type=float, default=10.0)
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--width", type=int, default=960)
    p.add_argument("--camera", default="top")
    p.add_argument("--out", default=None, help="keep the MP4 here (default: a temporary file)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    out = Path(a.out) if a.out else Path(tempfile.mkdtemp()) / "trial.mp4"
    t0 = time.perf_counter()
    plain = run_trial(a.scenario, a.planner, a.seed, settings=run_settings(time_limit_s=a.time_limit))
    t1 = time.perf_counter()
    video = VideoRecorder(out, camera=a.camera, fps=a.fps, width=a.width)
    run_trial(a.scenario, a.planner, a.seed, settings=run_settings(time_limit_s=a.time_limit), observer=video)
    t2 = time.perf_counter()
    ticks = round(plain.sim_time_s * 25) + 1
    wall_plain, wall_video = t1 - t0, t2 - t1
    figures = {
        "video": str(out), "bytes": out.stat().st_size, "frames": video.frames, "renders": video.renders,
        "sim_time_s": plain.sim_time_s, "wall_plain_s": wall_plain, "wall_video_s": wall_video,
        "wall_ratio_video_vs_plain": wall_video / wall_plain,
        "render_ms_per_frame": 1000 * video.render_s / max(1, video.renders),
        "encode_ms_per_frame": 1000 * video.encode_s / max(1, video.frames),
        "plain_trial_ms_per_tick": 1000 * wall_plain / ticks,
    }  # fmt: skip
    figures["render_per_frame_vs_trial_per_tick"] = figures["render_ms_per_frame"] / figures["plain_trial_ms_per_tick"]
    if a.json:
        print(json.dumps(figures, indent=2))
        return
    for k, v in figures.items():
        print(f"{k:36s} {v:.3f}" if isinstance(v, float) else f"{k:36s} {v}")


if __name__ == "__main__":
    main()
