"""``epso-sim render``: an offscreen PNG snapshot of the scene, optionally with planned paths."""

from __future__ import annotations

import argparse

from epso.errors import InputError
from sim.cli.args import EXIT_OK, add_scenario, add_seed


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``render`` subcommand."""
    p = sub.add_parser(
        "render",
        help="offscreen PNG snapshot of the scene",
        description="Render the scene offscreen to PNG (headless: MUJOCO_GL=egl unless a display is set). "
        "With --planner the planned paths and goals are drawn into the scene.",
    )
    add_scenario(p)
    p.add_argument("-o", "--out", required=True, metavar="SNAP.png", help="output PNG")
    p.add_argument("--camera", choices=("top", "perspective"), default="top",
                   help="top: orthographic, whole world; perspective: from above the south wall (default top)")
    p.add_argument("--width", type=int, default=1280, help="pixels (default 1280)")
    p.add_argument("--height", type=int, default=960, help="pixels (default 960)")
    p.add_argument("--planner", help="overlay this planner's paths (mpso, epso, epso-safe)")
    add_seed(p, default=None, help="planner seed (default 0; needs --planner)")
    p.add_argument("--time", type=float, default=None, metavar="T",
                   help="simulate T s with every wheel held still first (no controller: the robots "
                   "stand at their starts); default: render the start poses")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan if asked, render and write the PNG."""
    from epso.scenario import load_scenario
    from sim.render import render_snapshot

    if args.seed is not None and not args.planner:
        raise InputError("--seed: needs --planner (the seed is the planner's)")
    s = load_scenario(args.scenario)
    paths = None
    if args.planner:
        from epso.planners import plan

        result = plan(s, args.planner, 0 if args.seed is None else args.seed)
        paths = {r.name: r.path for r in result.robots}
    try:
        out = render_snapshot(s, args.out, camera=args.camera, width=args.width, height=args.height,
                              paths=paths, time=args.time)
    except OSError as exc:
        raise InputError(f"{args.out}: cannot write ({exc.strerror})") from None
    what = f", paths of {args.planner} seed {args.seed or 0}" if paths else ""
    print(f"wrote {out}: {args.width}x{args.height}, {args.camera} camera{what}")
    return EXIT_OK
