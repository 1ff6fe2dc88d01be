"""Raw ``mj_step`` rate of a scenario's scene, with and without the rangefinders.

Usage: python scripts/bench_step.py [SCENARIO] [--steps N] [--repeats K] [--timestep S] [--json]

Every robot drives straight at cruise speed (wheels under load, floor contacts active). The
two variants are timed interleaved in one process and the median of the repeats is reported,
so background load on a shared machine affects both alike; rates per CPU second (this
process's own time) are also given, as they are steadier than wall time on a busy machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import mujoco
import numpy as np

from epso.scenario import load_scenario
from sim.scene import DEFAULT_TIMESTEP, build_scene

SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def _rate(scene, steps: int, ray_every: int = 1) -> tuple[float, float]:
    """Steps per wall-clock and per CPU second over ``steps`` steps from the start pose at cruise speed.

    ``ray_every`` > 1 computes the sensors only on every ``ray_every``-th step (the others run
    with mjDSBL_SENSOR set, which keeps the last readings): rays at a control rate.
    """
    m, d, ix = scene.model, scene.make_data(), scene.index
    n = ix.n_robots
    ix.set_wheel_speeds(d, ix.geometry.wheel_speeds(np.full(n, scene.scenario.robot.cruise_speed), np.zeros(n)))
    for _ in range(200):  # leave the start transient out of the timing
        mujoco.mj_step(m, d)
    flags = int(m.opt.disableflags)
    t0, c0 = time.perf_counter(), time.process_time()
    if ray_every == 1:
        for _ in range(steps):
            mujoco.mj_step(m, d)
    else:
        for i in range(steps):
            m.opt.disableflags = flags if i % ray_every == 0 else flags | SENSOR_OFF
            mujoco.mj_step(m, d)
        m.opt.disableflags = flags
    return steps / (time.perf_counter() - t0), steps / (time.process_time() - c0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="thesis-env1")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP)
    ap.add_argument("--ray-every", type=int, default=10, help="steps per ray update in the third variant")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    s = load_scenario(args.scenario)
    rays = build_scene(s, with_rays=True, timestep=args.timestep)
    scenes = {
        "with_rays": rays,
        "without_rays": build_scene(s, with_rays=False, timestep=args.timestep),
        f"rays_every_{args.ray_every}": rays,
    }
    every = {k: (args.ray_every if k.startswith("rays_every") else 1) for k in scenes}
    rates: dict[str, list[tuple[float, float]]] = {k: [] for k in scenes}
    for _ in range(args.repeats):
        for k, scene in scenes.items():
            rates[k].append(_rate(scene, args.steps, every[k]))
    out = {"scenario": s.name, "timestep_s": args.timestep, "robots": len(s.robots), "mujoco": mujoco.__version__}
    for k, scene in scenes.items():
        med = statistics.median(w for w, _ in rates[k])
        cpu = statistics.median(c for _, c in rates[k])
        out[k] = {
            "rangefinders": int(scene.model.nsensor),
            "steps_per_s": round(med),
            "sim_s_per_wall_s": round(med * args.timestep, 1),
            "steps_per_cpu_s": round(cpu),
            "us_per_step_cpu": round(1e6 / cpu, 1),
        }
    out["rays_cost_fraction"] = round(
        1 - out["with_rays"]["steps_per_cpu_s"] / out["without_rays"]["steps_per_cpu_s"], 3
    )
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"{s.name}: {len(s.robots)} robots, timestep {args.timestep:g} s, mujoco {mujoco.__version__}, "
          f"median of {args.repeats} x {args.steps} steps")
    for k in scenes:
        r = out[k]
        print(f"  {k:<14} {r['rangefinders']:>3} rangefinders: {r['steps_per_s']:>8} steps/s  "
              f"{r['sim_s_per_wall_s']:>7} sim-s/wall-s  (CPU time: {r['steps_per_cpu_s']:>6} steps/s, "
              f"{r['us_per_step_cpu']:>5} us/step)")
    print(f"  rangefinders cost {100 * out['rays_cost_fraction']:.1f}% of the step rate (CPU time)")


if __name__ == "__main__":
    main()
