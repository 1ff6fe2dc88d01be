"""Figures: a measured value beside its in-process baseline, their ratio and the goal on it."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from sim.bench.common import PLANNING_SHARE_GOAL, PSO_PLANNERS


@dataclass(frozen=True)
class Figure:
    """One printed figure: a measured value, the in-process baseline it is judged against, and value / baseline."""

    name: str
    value: float
    unit: str
    baseline: float
    baseline_name: str
    ratio: float
    goal: str = ""
    """'>= X' or '<= X' on the ratio; empty when the figure has no goal."""
    met: bool | None = None
    note: str = ""
    """Caveat printed beside the figure, e.g. 'within noise' for a difference of timings."""


def figure(
    name: str, value: float, unit: str, baseline: float, baseline_name: str,
    at_least: float | None = None, at_most: float | None = None,
) -> Figure:
    """A Figure with its ratio and, when a goal bound is given, whether the ratio meets it."""
    ratio = float(value) / float(baseline)
    goal, met = "", None
    if at_least is not None:
        goal, met = f">= {at_least:g}", ratio >= at_least
    elif at_most is not None:
        goal, met = f"<= {at_most:g}", ratio <= at_most
    return Figure(name, float(value), unit, float(baseline), baseline_name, ratio, goal, met)


def planning_figures(plans: dict[str, dict[str, float]], swarm: dict[str, float]) -> list[Figure]:
    """Vectorised vs per-particle loop (goal >= 50x), plan time per planner vs mpso, evals/s vs the loop."""
    loop = swarm["loop_evals_per_s"]
    out = [figure("swarm search", swarm["vectorised_evals_per_s"], "evals/s", loop, "per-particle loop",
                  at_least=50.0)]
    for name in PSO_PLANNERS:
        out.append(figure(f"plan time {name}", plans[name]["mean_s"], "s", plans["mpso"]["mean_s"], "mpso"))
    for name in PSO_PLANNERS:
        out.append(figure(f"fitness evals {name}", plans[name]["evals_per_s"], "evals/s", loop, "per-particle oracle"))
    return out


def planning_share_figures(plans: dict[str, dict[str, float]], trial: dict[str, Any]) -> list[Figure]:
    """Each swarm planner's plan time against a whole thesis-env1 trial (its plan + the trial's drive), goal <= 5 %."""
    drive = trial["wall_s"]
    return [figure(f"planning share {name}", plans[name]["mean_s"], "s", plans[name]["mean_s"] + drive,
                   f"plan + {trial['planner']} trial wall", at_most=PLANNING_SHARE_GOAL) for name in PSO_PLANNERS]


def physics_figures(phys: dict[str, Any]) -> list[Figure]:
    """mj_step rates (per CPU second) with rangefinders, against the same scene without them."""
    base = phys["without_rays"]["steps_per_cpu_s"]
    every = next(k for k in phys if k.startswith("rays_every_"))
    n = every.removeprefix("rays_every_")
    return [
        figure("mj_step, rays every step", phys["with_rays"]["steps_per_cpu_s"], "steps/s", base, "no rangefinders"),
        figure(f"mj_step, rays every {n} steps", phys[every]["steps_per_cpu_s"], "steps/s", base, "no rangefinders"),
    ]


def trial_figures(t: dict[str, Any]) -> list[Figure]:
    """Loop rate vs raw mj_step of the same model (goal >= 0.8 against rays at the control rate), wall time."""
    loop, n = t["loop_steps_per_cpu_s"], t["substeps"]
    raw_wall = t["raw_control_rate_per_wall_s"]
    timestep = t["sim_time_s"] / t["sim_steps"]
    return [
        figure("trial loop", loop, "steps/s", t["raw_control_rate_per_cpu_s"], f"same controls, rays every {n}",
               at_least=0.8),
        figure("trial loop", loop, "steps/s", t["raw_sensors_per_cpu_s"], "raw mj_step, rays every step"),
        figure("trial loop", loop, "steps/s", t["raw_physics_per_cpu_s"], "raw mj_step, no sensors"),
        figure("wall time per trial", t["wall_s"], "s", t["sim_steps"] / raw_wall, "raw mj_step, same steps"),
        figure("sim time per wall time", t["sim_time_s"] / t["wall_s"], "sim-s/s", raw_wall * timestep,
               "raw mj_step"),
    ]


PAYLOAD_FLOATS = 12
"""Per robot and recorded step: position (3), quaternion (4) and five metrics: the file-size baseline
(the bare per-step data as float32; rays, static geometry, the blueprint and the format come on top)."""


def recording_figures(r: dict[str, Any]) -> list[Figure]:
    """Recorded trial's wall time vs no recorder (goal <= 1.1), file size vs the raw float32 per-step payload."""
    payload = r["recorded_steps"] * r["robots"] * PAYLOAD_FLOATS * 4
    return [
        figure("trial wall, recording", r["wall_s"]["record"], "s", r["wall_s"]["none"], "no recorder",
               at_most=1.1),
        figure("trial wall, NullObserver", r["wall_s"]["null"], "s", r["wall_s"]["none"], "no observer"),
        figure("file size", r["file_bytes"], "B", max(payload, 1), "float32 pose+metrics"),
    ]



def speed_figures(sp: dict[str, Any]) -> list[Figure]:
    """Issue 12's goals: loop vs raw (>= 0.85 at 3, >= 0.95 at 16 robots), physics per robot and tick,
    sim-s per CPU-s of MuJoCo and the twin, 2 workers vs 1 (>= 1.7), validate start-up (<= 0.3 s)."""
    from sim.bench.speed import LOOP_GOALS, STARTUP_GOAL_S, TWIN_GOAL, WORKER_GOAL

    loop, out = sp["loop"], []
    for n, r in loop.items():
        out.append(figure(f"loop vs raw, {n} robots", r["loop_steps_per_cpu_s"], "steps/s", r["raw_steps_per_cpu_s"],
                          "same controls, raw mj_step", at_least=LOOP_GOALS.get(int(n))))
    for n, r in sp.get("loop_previous_step", {}).items():
        out.append(figure(f"loop vs raw, {n}, at 2 ms", r["loop_steps_per_cpu_s"], "steps/s", r["raw_steps_per_cpu_s"],
                          "same controls, raw mj_step"))
    for n, r in loop.items():
        per_tick = 1e6 * r["substeps"] / r["raw_steps_per_cpu_s"]
        f = figure(f"loop Python per tick, {n}", r["loop_python_us_per_tick"], "us", per_tick, "raw physics per tick")
        noise = r.get("loop_python_us_per_tick_noise")
        if r.get("loop_python_us_per_tick_within_noise"):
            f = replace(f, note=f"within noise (±{noise:.3g} us over rounds)" if noise is not None else "within noise")
        out.append(f)
    one = loop["1"]["physics_us_per_robot_tick"]
    for n, r in loop.items():
        out.append(figure(f"physics per robot-tick, {n}", r["physics_us_per_robot_tick"], "us", one, "1 robot"))
    three = loop["3"]
    out.append(figure("sim-s per CPU-s, mujoco 3", three["sim_s_per_cpu_s"], "sim-s/s", three["raw_sim_s_per_cpu_s"],
                      "raw mj_step"))
    out.append(figure("sim-s per CPU-s, twin 3", sp["twin"]["sim_s_per_cpu_s"], "sim-s/s", three["sim_s_per_cpu_s"],
                      "mujoco loop", at_least=TWIN_GOAL))
    for dyn, r in sp.get("fused", {}).items():
        out.append(figure(f"fused tick vs plain loop, {dyn} 3", r["plain_loop_cpu_s"], "s", r["fused_loop_cpu_s"],
                          "fused loop CPU"))
    w = sp["workers"]
    if w is not None:
        out.append(figure("2 workers vs 1", w["wall_1_s"], "s", w["wall_2_s"], "2-worker wall", at_least=WORKER_GOAL))
    st = sp["startup"]
    value = st["validate_cpu_s"]
    out.append(figure("validate start-up (CPU)", value, "s", 1.0, "1 s (goal in seconds)", at_most=STARTUP_GOAL_S))
    out.append(figure("validate vs bare python", value, "s", st["python_pass_cpu_s"], "python -c pass"))
    return out
