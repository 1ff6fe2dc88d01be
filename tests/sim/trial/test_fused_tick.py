"""The fused tick (sim.trial.fused) runs the plain loop's ticks: every recorded tick identical.

Each case builds the same trial's stages twice (sim.trial.run.trial_stages), runs the plain loop
(sim.trial.loop.run_loop with ``fused=False``, the reference) on one and the fused tick on the
other, and compares what the plain code recorded with what the fused code did, exactly: the wheel
commands of every tick (through a control hook: one compiled tick per call), or without a hook
(many ticks per call) the per-tick buffers, then the events, touch counts, energy, steps, final
poses and the stages' state. Cases cover shelves and walls, robot-robot pushing, yielding, stuck
robots, both backends, ``none`` and ``yield``, NaN commands (unstable, refused).
"""

from __future__ import annotations

import golden_results as gr
import numpy as np
import pytest
import yaml

from epso.paths import ROOT
from epso.scenario import scenario_from_dict
from sim.trial import run_settings
from sim.trial.fused import fused_tick
from sim.trial.loop import run_loop
from sim.trial.run import trial_stages

CASES = {
    "swap-yield-mujoco": (gr.SWAP, gr.SWAP_PATHS, "mujoco", "yield", 14.0, None),
    "swap-none-mujoco": (gr.SWAP, gr.SWAP_PATHS, "mujoco", "none", 10.0, None),
    "wall-none-mujoco": (gr.WALL, gr.WALL_PATHS, "mujoco", "none", 5.0, None),
    "wall-yield-kinematic": (gr.WALL, gr.WALL_PATHS, "kinematic", "yield", 10.0, None),
    "swap-none-kinematic": (gr.SWAP, gr.SWAP_PATHS, "kinematic", "none", 12.0, None),
    "cross-yield-kinematic": (gr.CROSS, gr.CROSS_PATHS, "kinematic", "yield", 30.0, None),
    "nan-mujoco": (gr.EASY, None, "mujoco", "yield", 4.0, "nan-first-wheel"),
    "nan-kinematic": (gr.EASY, None, "kinematic", "yield", 4.0, "nan-all"),
}


def _run(case: str, fused: bool, hooked: bool) -> tuple:
    """The case's trial through run_loop (plain or fused, with a recording hook or none): (end, stages, wheels)."""
    spec, paths, dynamics, avoidance, limit, hook_name = CASES[case]
    scenario = scenario_from_dict(spec)
    if paths is None:
        paths = [np.array([r.start, r.goal], float) for r in scenario.robots]
    settings = run_settings(dynamics=dynamics, avoidance=avoidance, time_limit_s=limit, stuck_time_s=3.0)
    _, st = trial_stages(scenario, "straight", 0, settings=settings, plan=[np.asarray(p, float) for p in paths])
    assert (fused_tick(st.backend, st.track, st.avoid, st.monitor, st.feed, st.real) is not None) is True
    wheels: list[np.ndarray] = []
    inject = gr.HOOKS.get(hook_name)

    def hook(t: float, w: np.ndarray) -> None:
        """The case's NaN injection if any, then record the tick's commands."""
        if inject is not None:
            inject(t, w)
        wheels.append(w.copy())

    end = run_loop(st.backend, st.track, st.avoid, st.monitor, st.feed, hook if hooked or inject else None, None,
                   limit, st.real, fused=fused)
    return end, st, np.array(wheels)


def _state(end, st) -> dict:  # noqa: ANN001
    """Everything the run left that a result is built from."""
    m, b = st.monitor, st.backend
    buf = m.buffers
    av, tr = st.avoid.state, st.track.state
    return {
        "positions": buf.positions[: buf.count], "cross_track": buf.cross_track[: buf.count],
        "yaw": buf.yaw[: buf.count], "speed": buf.speed[: buf.count], "events": m.events,
        "touches": m.touches.events, "last_touch": m.touches.last_touch, "energy": b.energy(), "steps": b.steps,
        "sim_time": b.sim_time, "pose": end.pose, "arrived": end.arrived, "reached": m.reached, "stuck": m.stuck,
        "time_to_goal": m.time_to_goal, "stuck_reason": m.stuck_reason, "failure": m.failure,
        "first_contact": m.first_contact, "progress": tr.progress, "v_cmd": tr.v_cmd, "rotating": tr.rotating,
        "offset": av.offset, "yielding": av.yielding, "squeeze": av.squeeze, "stopped": av.stopped,
    }


def _equal(a, b) -> bool:  # noqa: ANN001
    """Exactly equal arrays (NaN where NaN) or values."""
    if not isinstance(a, np.ndarray):
        return a == b
    return np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


def _same(a: dict, b: dict) -> list[str]:
    """Keys whose values differ."""
    return [k for k in a if not _equal(a[k], b[k])]


@pytest.mark.parametrize("case", sorted(CASES))
def test_fused_tick_replays_the_plain_ticks(case: str) -> None:
    """Plain with a hook is the record; fused with a hook (a call per tick) and without (many) replay it."""
    plain_end, plain, plain_wheels = _run(case, fused=False, hooked=True)
    fused_end, fused, fused_wheels = _run(case, fused=True, hooked=True)
    assert plain_wheels.shape == fused_wheels.shape and _equal(plain_wheels, fused_wheels)
    expected = _state(plain_end, plain)
    assert not _same(expected, _state(fused_end, fused))
    end, free, _ = _run(case, fused=True, hooked=False)  # no hook: many ticks per compiled call
    assert not _same(expected, _state(end, free))


def test_the_cases_reach_what_they_are_for() -> None:
    """The fixture is not vacuous: contacts of both kinds, a stuck robot, a yield, NaN ends."""
    got = {case: _state(*_run(case, fused=True, hooked=False)[:2]) for case in CASES}
    assert got["swap-none-mujoco"]["touches"][:, 1].sum() > 0
    assert got["wall-none-mujoco"]["touches"][:, 0].sum() > 0
    assert got["swap-none-kinematic"]["touches"][:, 1].sum() > 0
    assert got["wall-yield-kinematic"]["stuck"].any() and got["cross-yield-kinematic"]["stuck"].any()
    assert any(e["kind"] == "avoid_on" for ev in got["swap-yield-mujoco"]["events"] for e in ev)
    assert got["nan-mujoco"]["failure"] and got["nan-kinematic"]["failure"]


def test_stages_without_a_kernel_take_the_plain_loop() -> None:
    """thesis (the trial's RNG each tick) and orca have no compiled step: fused_tick declines."""
    for avoidance in ("thesis", "orca"):
        _, st = trial_stages(scenario_from_dict(gr.SWAP), "straight", 0,
                             settings=run_settings(avoidance=avoidance, time_limit_s=1.0),
                             plan=[np.asarray(p, float) for p in gr.SWAP_PATHS])
        assert fused_tick(st.backend, st.track, st.avoid, st.monitor, st.feed, st.real) is None


CORRIDORS = {  # issue 23 item 13: the L's reverse round the corner, the T's drive on to the stem (SQ_AHEAD)
    "corridor-l-bay-outer.yaml": [[(2.5, 4.5), (19.5, 4.5), (19.5, 17.5)], [(19.5, 17.5), (19.5, 4.5), (2.5, 4.5)]],
    "corridor-t-stem.yaml": [[(2.5, 4.5), (27.5, 4.5)], [(27.5, 4.5), (2.5, 4.5)]],
}


def _corridor(name: str, fused: bool) -> tuple:
    """The corridor's yield trial (kinematic, the give-up at its default 20 s) plain or fused: (end, stages, the
    narrow-passage phases robot-b went through, in the plain run: the fused one's state is not seen per tick)."""
    scenario = scenario_from_dict(yaml.safe_load((ROOT / "tests" / "data" / name).read_text()))
    settings = run_settings(dynamics="kinematic", avoidance="yield", time_limit_s=90.0)
    _, st = trial_stages(scenario, "straight", 0, settings=settings,
                         plan=[np.asarray(p, float) for p in CORRIDORS[name]])
    phases: set[int] = set()
    if not fused:
        step = st.avoid.mode.step

        def seen(*args):  # noqa: ANN002, ANN202
            out = step(*args)
            phases.add(int(out[2].squeeze[1]))
            return out

        st.avoid.mode.step = seen
    end = run_loop(st.backend, st.track, st.avoid, st.monitor, st.feed, None, None, 90.0, st.real, fused=fused)
    return end, st, phases


@pytest.mark.parametrize("name", sorted(CORRIDORS))
def test_fused_tick_replays_the_narrow_passage_phases(name: str) -> None:
    """The reverse round a corner and the drive on to a passing place ahead: the fused run is the plain one,
    and both robots arrive, robot-b having reversed (1) or driven on (4), stepped aside (2) and waited (3)."""
    plain_end, plain, phases = _corridor(name, fused=False)
    fused_end, fused, _ = _corridor(name, fused=True)
    expected = _state(plain_end, plain)
    assert not _same(expected, _state(fused_end, fused))
    assert expected["reached"].all() and not expected["stuck"].any()
    assert phases == ({0, 1, 2, 3} if "-l-" in name else {0, 2, 3, 4})
