"""``epso-sim scene``: write the scenario's MuJoCo scene as MJCF that stock MuJoCo loads."""

from __future__ import annotations

import argparse
import sys

from epso.errors import InputError
from sim.cli.args import EXIT_OK, add_scenario, check_output_file, positive_float


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``scene`` subcommand."""
    p = sub.add_parser(
        "scene",
        help="write the scenario's MuJoCo scene as MJCF",
        description="Write MJCF that stock MuJoCo loads (python -m mujoco.viewer --mjcf scene.xml).",
    )
    add_scenario(p)
    p.add_argument("-o", "--out", required=True, metavar="SCENE.xml", help="output file ('-' for stdout)")
    p.add_argument("--no-rays", action="store_true", help="leave out the rangefinders")
    p.add_argument("--timestep", type=positive_float, default=None,
                   help="physics step in s (default 0.004, at most 0.005)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build the scene and write its XML (or print it for ``-o -``)."""
    out = None if args.out == "-" else check_output_file(args.out, "--out")

    from sim.scene.build import DEFAULT_TIMESTEP, build_scene

    timestep = DEFAULT_TIMESTEP if args.timestep is None else args.timestep
    scene = build_scene(args.scenario, with_rays=not args.no_rays, timestep=timestep)
    xml = scene.to_xml()
    if out is None:
        sys.stdout.write(xml)
        return EXIT_OK
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(xml, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{out}: cannot write ({exc.strerror})") from None
    m = scene.model
    print(f"wrote {out}: {m.nbody} bodies, {m.ngeom} geoms, {len(scene.index.robot_names)} robots, "
          f"{m.nsensor} rangefinders, timestep {m.opt.timestep:g} s")
    print(f"view it: python -m mujoco.viewer --mjcf {out}")
    return EXIT_OK
