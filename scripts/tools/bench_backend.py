"""The MuJoCo backend's own per-tick cost: advance() against raw mj_step of the same steps, and observe().

    python scripts/tools/bench_backend.py [--scenario thesis-env1] [--ticks 25] [--repeats 200]

Two MjData of the same scene drive every robot straight at cruise speed: one through
MujocoBackend.advance (far ticks: nothing is near at the start), one through a plain Python
loop of ``substeps`` mujoco.mj_step calls with the rangefinders only on the last (the same
physics work). Batches of ``ticks`` ticks alternate, each from the start pose; medians of CPU time per tick. The
difference is the backend's Python overhead per tick; observe() and ContactGate.near are
timed alone (µs per call, median of batches). ``--near`` forces every tick near (the contact
list read after every substep), the case of robots close to shelves or each other.
``--first-call`` times only the first observe and far and near advance (numba's compile, or
its cache load: delete sim/**/__pycache__/*.nbi|*.nbc first for a cold run). ``--in-trial R``
times observe and advance inside a real trial instead (the caches as the loop leaves them).
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import numpy as np

from epso.scenario import load_scenario
from sim.backends import StaticField
from sim.backends.mujoco import MujocoBackend
from sim.scene import build_scene
from sim.trial.settings import TrialSettings

T_START = time.perf_counter()  # the imports above are left out; --first-call times the rest


def _raw_ticks(m: mujoco.MjModel, d: mujoco.MjData, ticks: int, substeps: int) -> float:
    """CPU seconds of ``ticks`` ticks of raw mj_step (sensors on the last substep only)."""
    flags = int(m.opt.disableflags)
    off = flags | int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    step, opt = mujoco.mj_step, m.opt
    c0 = time.process_time()
    for _ in range(ticks):
        opt.disableflags = off
        for _ in range(substeps - 1):
            step(m, d)
        opt.disableflags = flags
        step(m, d)
    return time.process_time() - c0


def _timed(f, n: int) -> float:
    """CPU seconds of n calls of f()."""
    c0 = time.process_time()
    for _ in range(n):
        f()
    return time.process_time() - c0


def in_trial(robots: int) -> int:
    """Median CPU µs of observe() and advance() inside a 20 sim-s straight-path trial (caches as
    the loop leaves them, unlike the back-to-back calls above); the second of two trials."""
    import dataclasses

    from sim.trial import run_settings, run_trial

    times: dict[str, list[float]] = {"observe": [], "advance": []}
    for name in times:
        orig = getattr(MujocoBackend, name)

        def timed(self, *a, _orig=orig, _name=name):  # noqa: ANN001, ANN002, ANN202
            c0 = time.process_time()
            out = _orig(self, *a)
            times[_name].append(time.process_time() - c0)
            return out

        setattr(MujocoBackend, name, timed)
    full = load_scenario("crossing-16")
    s = dataclasses.replace(full, robots=full.robots[:robots])
    paths = [np.array([r.start, r.goal], float) for r in s.robots]
    for _ in range(2):
        for v in times.values():
            v.clear()
        run_trial(s, "straight", 0, settings=run_settings(time_limit_s=20.0), plan=paths)
    print(f"crossing-16 first {robots}, in a trial: observe {statistics.median(times['observe']) * 1e6:.1f} us, "
          f"advance {statistics.median(times['advance']) * 1e6:.1f} us (median CPU per call)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="thesis-env1")
    ap.add_argument("--ticks", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=300)
    ap.add_argument("--near", action="store_true", help="every tick near (the gate forced on)")
    ap.add_argument("--first-call", action="store_true",
                    help="only time the imports and the first observe/advance (numba compiles or loads its cache)")
    ap.add_argument("--in-trial", type=int, default=0, metavar="R",
                    help="instead: observe/advance inside a trial of crossing-16's first R robots")
    args = ap.parse_args(argv)
    if args.in_trial:
        return in_trial(args.in_trial)
    s = load_scenario(args.scenario)
    scene = build_scene(s, timestep=TrialSettings.timestep_s)
    substeps = max(1, int(round(1.0 / (25.0 * scene.model.opt.timestep))))
    b = MujocoBackend(scene, StaticField(s), substeps)
    if args.near:
        b.gate.near = lambda pose, clearance=None: True
    raw_d = scene.make_data()
    n = b.n_robots
    wheels = scene.index.geometry.wheel_speeds(np.full(n, s.robot.cruise_speed), np.zeros(n))
    scene.index.set_wheel_speeds(raw_d, wheels)

    def no_touch(flags: np.ndarray, t: float) -> np.ndarray:
        return np.zeros_like(flags)

    if args.first_call:
        t0 = time.perf_counter()
        b.observe()
        b.advance(wheels, no_touch)
        b.gate.near = lambda pose, clearance=None: True
        b.advance(wheels, no_touch)
        print(f"scene {t0 - T_START:.2f} s, first observe + far + near tick {time.perf_counter() - t0:.2f} s")
        return 0
    start = scene.make_data()
    b.observe()
    adv, raw, near = [], [], 0
    for _ in range(args.repeats):
        for d in (b.data, raw_d):  # back to the start pose each batch: the robots stay far from everything
            mujoco.mj_copyData(d, scene.model, start)
        b.view.ctrl.put(b.act_flat, wheels)
        scene.index.set_wheel_speeds(raw_d, wheels)
        c0 = time.process_time()
        for _ in range(args.ticks):
            near += b.advance(wheels, no_touch) is not None
        adv.append((time.process_time() - c0) / args.ticks)
        raw.append(_raw_ticks(scene.model, raw_d, args.ticks, substeps) / args.ticks)
    obs = [_timed(b.observe, 200) / 200 for _ in range(50)]
    pose = b.observe().pose
    gate = [_timed(lambda: b.gate.near(pose), 200) / 200 for _ in range(50)]
    a, r = statistics.median(adv), statistics.median(raw)
    print(f"{args.scenario}: {n} robots, {substeps} substeps, {args.repeats} x {args.ticks} ticks, {near} near")
    print(f"advance {a * 1e6:.1f} us/tick, raw mj_step {r * 1e6:.1f} us/tick, "
          f"overhead {(a - r) * 1e6:.1f} us/tick, raw/advance {r / a:.3f}")
    print(f"observe {statistics.median(obs) * 1e6:.2f} us/call, gate.near {statistics.median(gate) * 1e6:.2f} us/call")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
