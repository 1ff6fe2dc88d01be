"""Trial figures: the loop's steps per CPU second against raw mj_step on the same model.

The goal's baseline is the same work: the trial's own wheel commands replayed through mj_step
(sim.bench.physics.replay, rays on each tick's last substep); the other two rates drive every
robot straight from its start (rays every step, and no sensors) as context.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from epso.planners import plan
from epso.scenario.model import load_scenario
from sim.bench.common import SCENARIO, Tick, tick_once
from sim.bench.physics import replay, step_rate

if TYPE_CHECKING:
    from sim.trial.settings import RunSettings


@dataclass(frozen=True)
class TrialRepeat:
    """One trial and the raw mj_step rates of the same model measured around it (rates per CPU second)."""

    status: str
    control_rate_hz: float
    substeps: int
    sim_steps: int
    sim_time_s: float
    loop_steps_per_cpu_s: float
    raw_sensors_per_cpu_s: float
    """Rangefinders on every step: the model as built."""
    raw_control_rate_per_cpu_s: float
    """The trial's wheel commands replayed, rangefinders on the last substep of each tick: the loop's work."""
    raw_physics_per_cpu_s: float
    """Sensors off: the physics-only floor."""
    raw_control_rate_per_wall_s: float
    wall_s: float
    """Planning + scene building + stepping loop, wall-clock."""
    planning_s: float
    loop_wall_s: float


def trial_repeat(
    scenario: Any, plan_: Any, scene: Any, raw_steps: int, settings: RunSettings | None = None
) -> TrialRepeat:
    """Run ``plan_`` once with sim.trial.run_trial (``settings``: a RunSettings, None: the defaults),
    timing raw mj_step on ``scene`` (the same model) around it."""
    from sim.trial import run_trial

    raw_s = step_rate(scene, raw_steps, 1)
    wheels: list[Any] = []
    t0 = time.perf_counter()
    result = run_trial(scenario, plan_.planner, plan_.seed, settings=settings, plan=plan_,
                       control_hook=lambda _t, w: wheels.append(w.copy()))
    wall = time.perf_counter() - t0 + plan_.planning_time_s
    hz = float(result.parameters["trial"]["control_rate_hz"])
    substeps = max(1, int(round(1.0 / (hz * scene.model.opt.timestep))))
    same = replay(scene, wheels[: result.sim_steps // substeps], substeps)
    raw_p = step_rate(scene, raw_steps, 0)
    return TrialRepeat(
        status=result.status, control_rate_hz=hz, substeps=substeps, sim_steps=result.sim_steps,
        sim_time_s=result.sim_time_s, loop_steps_per_cpu_s=result.sim_steps / max(result.loop_cpu_s, 1e-9),
        raw_sensors_per_cpu_s=raw_s.cpu, raw_physics_per_cpu_s=raw_p.cpu,
        raw_control_rate_per_cpu_s=same.steps / max(same.cpu_s, 1e-9),
        raw_control_rate_per_wall_s=same.steps / max(same.wall_s, 1e-9), wall_s=wall, planning_s=plan_.planning_time_s,
        loop_wall_s=result.loop_wall_s,
    )


def trial_medians(rows: list[TrialRepeat]) -> dict[str, Any]:
    """Field-wise medians of the repeats (status and step counts from the last one)."""
    last = rows[-1]
    out: dict[str, Any] = {"status": last.status, "control_rate_hz": last.control_rate_hz,
                           "substeps": last.substeps, "sim_steps": last.sim_steps, "repeats": len(rows)}
    for name in TrialRepeat.__dataclass_fields__:
        if name not in out:
            out[name] = statistics.median(getattr(r, name) for r in rows)
    return out


def bench_trial(
    scenario: str = SCENARIO,
    planner: str = "epso-safe",
    seed: int = 0,
    repeats: int = 3,
    raw_steps: int = 20000,
    time_limit: float | None = None,
    tick: Tick | None = None,
) -> dict[str, Any]:
    """Medians of ``repeats`` trials of one plan against raw mj_step on the same compiled model."""
    from sim.scene.build import build_scene
    from sim.trial.settings import run_settings

    s = load_scenario(scenario)
    p = plan(s, planner, seed)
    scene = build_scene(s)
    rows = []
    for _ in range(repeats):
        rows.append(trial_repeat(s, p, scene, raw_steps, run_settings(time_limit_s=time_limit)))
        tick_once(tick)
    out = trial_medians(rows)
    out.update(scenario=s.name, planner=planner, seed=seed, raw_steps=raw_steps, time_limit_s=time_limit)
    return out

