"""Physics figures: raw mj_step rate of a scene with and without the rangefinders."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from epso.scenario.model import load_scenario
from sim.bench.common import SCENARIO, SENSOR_OFF, Tick, tick_once


@dataclass(frozen=True)
class StepRate:
    """mj_step calls per wall-clock second and per CPU second of this process."""

    wall: float
    cpu: float


def step_rate(scene: Any, steps: int, ray_every: int = 1) -> StepRate:
    """Raw mj_step rate over ``steps`` steps from the start pose, every robot driving straight at cruise speed.

    ``ray_every`` > 1 computes the sensors only on every ``ray_every``-th step (the others run
    with mjDSBL_SENSOR set, which keeps the last readings): rays at a control rate, as the
    trial loop does. ``ray_every`` = 0 never computes them (physics only).
    """
    m, d, ix = scene.model, scene.make_data(), scene.index
    n = ix.n_robots
    ix.set_wheel_speeds(d, ix.geometry.wheel_speeds(np.full(n, scene.scenario.robot.cruise_speed), np.zeros(n)))
    flags = int(m.opt.disableflags)
    if ray_every == 0:
        m.opt.disableflags = flags | SENSOR_OFF
    try:
        for _ in range(200):  # leave the start transient out of the timing
            mujoco.mj_step(m, d)
        t0, c0 = time.perf_counter(), time.process_time()
        if ray_every <= 1:
            for _ in range(steps):
                mujoco.mj_step(m, d)
        else:
            for i in range(steps):
                m.opt.disableflags = flags if i % ray_every == 0 else flags | SENSOR_OFF
                mujoco.mj_step(m, d)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        m.opt.disableflags = flags
    return StepRate(steps / wall, steps / max(cpu, 1e-9))


@dataclass(frozen=True)
class Replay:
    """A trial's wheel commands replayed open-loop: CPU and wall seconds, mj_step calls, the final (x, y) (R, 2)."""

    cpu_s: float
    wall_s: float
    steps: int
    final_xy: np.ndarray


def replay(scene: Any, wheels: list[np.ndarray], substeps: int) -> Replay:
    """Raw MuJoCo doing exactly a trial's physics: each tick's recorded wheel commands, ``substeps``
    mj_step calls in C (rangefinders on the last one only, as the backend does), no Python between.

    MuJoCo is deterministic, so the final poses equal the trial's: the caller checks that, which
    proves the baseline did the same work as the loop it is compared with.
    """
    m, d, ix = scene.model, scene.make_data(), scene.index
    act = ix.actuator.ravel()
    flags = int(m.opt.disableflags)
    quiet = flags | SENSOR_OFF
    step = mujoco.mj_step
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        for w in wheels:
            d.ctrl.put(act, w)
            if substeps > 1:
                m.opt.disableflags = quiet
                step(m, d, substeps - 1)
                m.opt.disableflags = flags
            step(m, d)
    finally:
        m.opt.disableflags = flags
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return Replay(cpu, wall, len(wheels) * substeps, d.qpos[ix.qpos_adr[:, None] + np.arange(2)].copy())


def bench_physics(
    scenario: str = SCENARIO,
    steps: int = 2000,
    repeats: int = 15,
    timestep: float | None = None,
    ray_every: int = 10,
    tick: Tick | None = None,
) -> dict[str, Any]:
    """Median raw mj_step rates with rangefinders, without them, and with rays every ``ray_every`` steps.

    The variants are timed interleaved so background load affects them alike; rates per CPU
    second are steadier than wall time on a busy machine and are what the ratios use.
    """
    from sim.scene.build import DEFAULT_TIMESTEP, build_scene

    timestep = DEFAULT_TIMESTEP if timestep is None else timestep
    s = load_scenario(scenario)
    rays = build_scene(s, with_rays=True, timestep=timestep)
    scenes = {
        "with_rays": rays,
        "without_rays": build_scene(s, with_rays=False, timestep=timestep),
        f"rays_every_{ray_every}": rays,
    }
    every = {k: (ray_every if k.startswith("rays_every") else 1) for k in scenes}
    rates: dict[str, list[StepRate]] = {k: [] for k in scenes}
    for _ in range(repeats):
        for k, scene in scenes.items():
            rates[k].append(step_rate(scene, steps, every[k]))
        tick_once(tick)
    out: dict[str, Any] = {
        "scenario": s.name, "timestep_s": timestep, "robots": len(s.robots), "mujoco": mujoco.__version__,
        "steps": steps, "repeats": repeats,
    }
    for k, scene in scenes.items():
        med = statistics.median(r.wall for r in rates[k])
        cpu = statistics.median(r.cpu for r in rates[k])
        out[k] = {
            "rangefinders": int(scene.model.nsensor),
            "steps_per_s": med,
            "sim_s_per_wall_s": med * timestep,
            "steps_per_cpu_s": cpu,
            "us_per_step_cpu": 1e6 / cpu,
        }
    out["rays_cost_fraction"] = 1 - out["with_rays"]["steps_per_cpu_s"] / out["without_rays"]["steps_per_cpu_s"]
    return out

