"""``epso-sim render``: an offscreen PNG snapshot of the scene, or an MP4 video of a trial."""

from __future__ import annotations

import argparse

from epso.errors import InputError
from sim.cli.args import (
    EXIT_OK,
    IMAGE_SIDE_HELP,
    IMAGE_SUFFIXES,
    PLANNERS_HELP,
    add_scenario,
    add_seed,
    check_output_file,
    image_side,
    positive_float,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``render`` subcommand."""
    p = sub.add_parser(
        "render",
        help="offscreen PNG snapshot of the scene, or an MP4 video of a trial",
        description="Render the scene offscreen (headless: MUJOCO_GL=egl unless a display is set). "
        "-o writes a PNG snapshot (with --planner the planned paths and goals are drawn in; top views "
        "get robot labels and a scale bar). --video runs the planner's trial and writes an H.264 MP4 "
        "of it, rendered while it runs.",
    )
    add_scenario(p)
    p.add_argument("-o", "--out", metavar="SNAP.png", help="output PNG snapshot")
    p.add_argument("--video", metavar="TRIAL.mp4", help="run the trial (needs --planner) and write an MP4 video")
    p.add_argument("--camera", default="top", metavar="top|perspective|follow:ROBOT",
                   help="top: orthographic, whole world; perspective: from above the south wall; "
                   "follow:ROBOT: tracks that robot from behind and above, along its heading (default top)")
    p.add_argument("--width", type=image_side, default=None,
                   help=IMAGE_SIDE_HELP + " (default 1280 for a PNG, 960 for a video)")
    p.add_argument("--height", type=image_side, default=None,
                   help=IMAGE_SIDE_HELP + " (default: the world's aspect for the top camera, else 3:4 of the width)")
    p.add_argument("--planner", help="overlay this planner's paths; the trial's for --video (" + PLANNERS_HELP + ")")
    add_seed(p, default=None, help="planner seed (default 0; needs --planner)")
    p.add_argument("--time", type=float, default=None, metavar="T",
                   help="snapshot: simulate T s with every wheel held still first (no controller: the robots "
                   "stand at their starts); default: render the start poses")
    p.add_argument("--fps", type=positive_float, default=30.0, help="video frames per second (default 30)")
    p.add_argument("--speed", type=positive_float, default=1.0,
                   help="video: sim seconds per video second (default 1, real time)")
    p.add_argument("--time-limit", type=positive_float, default=None, metavar="S",
                   help="video: end the trial after S sim seconds (default: the trial's own limit)")
    p.add_argument("--dynamics", default="mujoco", metavar="NAME",
                   help="video: mujoco (default) or kinematic (the ideal unicycle twin); any registered with "
                   "sim.backends.register_backend")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check every output first; then plan if asked, write the snapshot and/or the video."""
    from epso.scenario.model import load_scenario

    if not args.out and not args.video:
        raise InputError("-o/--out or --video: give a PNG snapshot path, a video path, or both")
    if args.seed is not None and not args.planner:
        raise InputError("--seed: needs --planner (the seed is the planner's)")
    if args.video and not args.planner:
        raise InputError("--video: needs --planner (the video shows that planner's trial)")
    if args.out:
        check_output_file(args.out, "-o/--out", IMAGE_SUFFIXES)
    if args.video:
        check_output_file(args.video, "--video", (".mp4",))
        from sim.trial import run_settings

        args.settings = run_settings(dynamics=args.dynamics, time_limit_s=args.time_limit)  # fails before planning
    s = load_scenario(args.scenario)
    from sim.viz.renderer import parse_camera

    parse_camera(args.camera, s)  # a bad camera fails before planning
    seed = 0 if args.seed is None else args.seed
    if args.out:
        _snapshot(args, s, seed)
    if args.video:
        _video(args, s, seed)
    return EXIT_OK


def _snapshot(args: argparse.Namespace, s, seed: int) -> None:  # noqa: ANN001
    from sim.viz.renderer import DEFAULT_WIDTH, render_snapshot

    paths = None
    if args.planner:
        from epso.planners import plan

        paths = {r.name: r.path for r in plan(s, args.planner, seed).robots}
    try:
        out = render_snapshot(s, args.out, camera=args.camera, width=args.width or DEFAULT_WIDTH, height=args.height,
                              paths=paths, time=args.time)  # fmt: skip
    except OSError as exc:
        raise InputError(f"{args.out}: cannot write ({exc.strerror})") from None
    from sim.viz.renderer import load_png

    h, w = load_png(out).shape[:2]
    what = f", paths of {args.planner} seed {seed}" if paths else ""
    print(f"wrote {out}: {w}x{h}, {args.camera} camera{what}")


def _video(args: argparse.Namespace, s, seed: int) -> None:  # noqa: ANN001
    from pathlib import Path

    from sim.cli.progress import sim_time_bar
    from sim.trial import run_trial
    from sim.viz.video import DEFAULT_VIDEO_WIDTH, VideoRecorder

    video = VideoRecorder(args.video, camera=args.camera, fps=args.fps, width=args.width or DEFAULT_VIDEO_WIDTH,
                          height=args.height, speed=args.speed)  # fmt: skip
    with sim_time_bar(f"{args.planner} seed {seed} (video)", lines=True) as progress:
        result = run_trial(s, args.planner, seed,
                           settings=args.settings, observer=video,
                           progress=progress)  # fmt: skip
    if video.frames == 0:
        raise InputError(f"--video: the trial rendered no frame ({result.status}: {result.message})")
    size = Path(args.video).stat().st_size
    per_frame = 1000 * video.render_s / max(1, video.renders)
    print(f"wrote {args.video}: {video.frames} frames at {args.fps:g} fps ({video.frames / args.fps:.1f} s), "
          f"{size / 1e6:.2f} MB, {args.camera} camera; trial {result.status} after {result.sim_time_s:.1f} sim s; "
          f"render {per_frame:.1f} ms/frame")  # fmt: skip
