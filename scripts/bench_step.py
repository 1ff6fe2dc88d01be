"""Raw ``mj_step`` rate of a scenario's scene, with and without the rangefinders.

Usage: python scripts/bench_step.py [SCENARIO] [--steps N] [--repeats K] [--timestep S] [--json]

Every robot drives straight at cruise speed (wheels under load, floor contacts active). The
two variants are timed interleaved in one process and the median of the repeats is reported,
so background load on a shared machine affects both alike; rates per CPU second (this
process's own time) are also given, as they are steadier than wall time on a busy machine.
The measuring lives in sim.bench (also run by ``epso-sim bench``); this prints it.
"""

from __future__ import annotations

import argparse
import json

from sim.bench import bench_physics
from sim.scene import DEFAULT_TIMESTEP


def _rounded(out: dict) -> dict:
    """The figures at the precision this script has always printed."""
    out = {k: v for k, v in out.items() if k not in ("steps", "repeats")}
    for k, r in out.items():
        if isinstance(r, dict):
            out[k] = {
                "rangefinders": r["rangefinders"],
                "steps_per_s": round(r["steps_per_s"]),
                "sim_s_per_wall_s": round(r["sim_s_per_wall_s"], 1),
                "steps_per_cpu_s": round(r["steps_per_cpu_s"]),
                "us_per_step_cpu": round(r["us_per_step_cpu"], 1),
            }
    out["rays_cost_fraction"] = round(out["rays_cost_fraction"], 3)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="thesis-env1")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP)
    ap.add_argument("--ray-every", type=int, default=10, help="steps per ray update in the third variant")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    out = _rounded(bench_physics(args.scenario, args.steps, args.repeats, args.timestep, args.ray_every))
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"{out['scenario']}: {out['robots']} robots, timestep {args.timestep:g} s, mujoco {out['mujoco']}, "
          f"median of {args.repeats} x {args.steps} steps")
    for k in ("with_rays", "without_rays", f"rays_every_{args.ray_every}"):
        r = out[k]
        print(f"  {k:<14} {r['rangefinders']:>3} rangefinders: {r['steps_per_s']:>8} steps/s  "
              f"{r['sim_s_per_wall_s']:>7} sim-s/wall-s  (CPU time: {r['steps_per_cpu_s']:>6} steps/s, "
              f"{r['us_per_step_cpu']:>5} us/step)")
    print(f"  rangefinders cost {100 * out['rays_cost_fraction']:.1f}% of the step rate (CPU time)")


if __name__ == "__main__":
    main()
