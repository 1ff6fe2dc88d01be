"""Trial-loop speed against the raw mj_step rate of the same model, measured in one process.

    python scripts/bench_trial.py [--scenario thesis-env1] [--planner epso-safe] [--seed 0]
        [--rate 50] [--repeats 3]

Prints, per repeat and as medians: the trial loop's physics steps per second, the raw
``mj_step`` rate of the same compiled scene (a bare Python loop, rangefinders on every
step as the model is built, and with sensors disabled: the physics-only floor), their
ratios, the wall time per trial (planning + scene + loop) and sim-seconds per wall-second.
Rates are per CPU-second of this process (time.process_time), which other processes on a
busy machine disturb far less than wall time; wall figures are wall time. Measurements
alternate raw / trial so what noise remains hits both alike.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import mujoco
import numpy as np

from epso.planners import plan as make_plan
from epso.scenario import load_scenario
from sim.scene import build_scene
from sim.trial import run_trial


def raw_rate(scenario, steps: int, sensors: bool) -> float:  # noqa: ANN001
    """mj_step calls per second on the scene, robots driving straight at half speed."""
    scene = build_scene(scenario)
    m, d, ix = scene.model, scene.make_data(), scene.index
    ix.set_wheel_speeds(d, np.full((ix.n_robots, 2), 0.5 * ix.geometry.max_wheel_speed))
    if not sensors:
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    for _ in range(200):
        mujoco.mj_step(m, d)
    t0 = time.process_time()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return steps / (time.process_time() - t0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="thesis-env1")
    ap.add_argument("--planner", default="epso-safe")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rate", type=float, default=None, help="control rate (Hz); default: run_trial's")
    ap.add_argument("--dynamics", default="mujoco", choices=["mujoco", "kinematic"])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--raw-steps", type=int, default=20000)
    args = ap.parse_args(argv)

    scenario = load_scenario(args.scenario)
    plan = make_plan(scenario, args.planner, args.seed)
    extra = {} if args.rate is None else {"control_rate_hz": args.rate}
    print(f"{args.scenario} / {args.planner} / seed {args.seed}, dynamics {args.dynamics}, control rate "
          f"{args.rate or 'default'} Hz")
    rows = []
    for i in range(args.repeats):
        raw_s = raw_rate(scenario, args.raw_steps, sensors=True)
        t0 = time.perf_counter()
        result = run_trial(scenario, args.planner, args.seed, plan=plan, dynamics=args.dynamics, **extra)
        wall = time.perf_counter() - t0 + plan.planning_time_s
        raw_p = raw_rate(scenario, args.raw_steps, sensors=False)
        loop_rate = result.sim_steps / result.loop_cpu_s
        rows.append((loop_rate, raw_s, raw_p, wall, result.sim_time_s / wall, result.sim_time_s / result.loop_wall_s))
        hz = result.parameters["trial"]["control_rate_hz"]
        print(
            f"[{i}] {result.status} at {hz:g} Hz: {result.sim_steps} steps, {result.sim_time_s:.1f} sim-s; "
            f"loop {loop_rate:,.0f} steps/s; "
            f"raw mj_step {raw_s:,.0f}/s (sensors) {raw_p:,.0f}/s (no sensors); ratio {loop_rate / raw_s:.2f} / "
            f"{loop_rate / raw_p:.2f}; wall/trial {wall:.2f} s (plan {plan.planning_time_s:.2f}); "
            f"{result.sim_time_s / wall:.1f} sim-s/wall-s ({result.sim_time_s / result.loop_wall_s:.1f} in the loop)"
        )
    med = [statistics.median(c) for c in zip(*rows, strict=True)]
    print(
        f"median: loop {med[0]:,.0f} steps/s, raw {med[1]:,.0f}/s with sensors, {med[2]:,.0f}/s without; "
        f"loop/raw = {med[0] / med[1]:.2f} (model as built), {med[0] / med[2]:.2f} (physics only); "
        f"wall per trial {med[3]:.2f} s; {med[4]:.1f} sim-s per wall-s ({med[5]:.1f} in the loop)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
