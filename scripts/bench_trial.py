"""Trial-loop speed against the raw mj_step rate of the same model, measured in one process.

    python scripts/bench_trial.py [--scenario thesis-env1] [--planner epso-safe] [--seed 0]
        [--rate 50] [--repeats 3]

Prints, per repeat and as medians: the trial loop's physics steps per second, the raw
``mj_step`` rate of the same compiled scene (a bare Python loop: rangefinders on every
step as the model is built; rangefinders on the last step of each control tick, which is
what the loop asks of MuJoCo; and with sensors disabled: the physics-only floor), their
ratios, the wall time per trial (planning + scene + loop) and sim-seconds per wall-second.
Rates are per CPU-second of this process (time.process_time), which other processes on a
busy machine disturb far less than wall time; wall figures are wall time. Measurements
alternate raw / trial so what noise remains hits both alike. The measuring lives in
sim.bench (also run by ``epso-sim bench``); this prints it.
"""

from __future__ import annotations

import argparse
import sys

from epso.planners import plan as make_plan
from epso.scenario import load_scenario
from sim.bench import trial_medians, trial_repeat
from sim.scene import build_scene
from sim.trial import run_settings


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
    settings = run_settings(dynamics=args.dynamics, control_rate_hz=args.rate)
    print(f"{args.scenario} / {args.planner} / seed {args.seed}, dynamics {args.dynamics}, control rate "
          f"{args.rate or 'default'} Hz")
    scene = build_scene(scenario)
    rows = []
    for i in range(args.repeats):
        r = trial_repeat(scenario, plan, scene, args.raw_steps, settings)
        rows.append(r)
        loop = r.loop_steps_per_cpu_s
        print(
            f"[{i}] {r.status} at {r.control_rate_hz:g} Hz: {r.sim_steps} steps, {r.sim_time_s:.1f} sim-s; "
            f"loop {loop:,.0f} steps/s; raw mj_step {r.raw_sensors_per_cpu_s:,.0f}/s (sensors) "
            f"{r.raw_control_rate_per_cpu_s:,.0f}/s (rays every {r.substeps} steps, as the loop) "
            f"{r.raw_physics_per_cpu_s:,.0f}/s (no sensors); ratio {loop / r.raw_sensors_per_cpu_s:.2f}"
            f" / {loop / r.raw_control_rate_per_cpu_s:.2f} / {loop / r.raw_physics_per_cpu_s:.2f}; "
            f"wall/trial {r.wall_s:.2f} s (plan {r.planning_s:.2f}); {r.sim_time_s / r.wall_s:.1f} sim-s/wall-s "
            f"({r.sim_time_s / r.loop_wall_s:.1f} in the loop)"
        )
    m = trial_medians(rows)
    loop = m["loop_steps_per_cpu_s"]
    print(
        f"median: loop {loop:,.0f} steps/s, raw {m['raw_sensors_per_cpu_s']:,.0f}/s with sensors, "
        f"{m['raw_control_rate_per_cpu_s']:,.0f}/s with rays every {m['substeps']} steps, "
        f"{m['raw_physics_per_cpu_s']:,.0f}/s without; loop/raw = {loop / m['raw_sensors_per_cpu_s']:.2f} "
        f"(model as built), {loop / m['raw_control_rate_per_cpu_s']:.2f} (rays at the control rate, as the loop), "
        f"{loop / m['raw_physics_per_cpu_s']:.2f} (physics only); wall per trial {m['wall_s']:.2f} s; "
        f"{m['sim_time_s'] / m['wall_s']:.1f} sim-s per wall-s ({m['sim_time_s'] / m['loop_wall_s']:.1f} in the loop)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
