"""What the local executor's forkserver imports before it forks any worker: the trial stack, warmed.

Importing this module imports sim.sweep.worker (planners, sim.trial) and then plans and drives
a one-second trial on a small floor with each dynamics, so the modules the trial loads lazily
(scipy parts, MuJoCo's model compiler, the backends) and the compiled per-tick kernels (numba:
loading them costs a fresh process about half a second) are loaded once in the forkserver and
every worker starts warm. The two robots start within sensing range of each other, so the
avoidance's interacting path runs too. A failure here only costs the warm start, never the sweep.
"""

from __future__ import annotations

WARM_FLOOR = """\
name: warm-up
world: {width: 20, height: 12}
obstacles:
  - {kind: box, name: shelf, min: [9, 4], max: [11, 8]}
robots:
  - {name: r1, start: [3, 3], goal: [17, 9]}
  - {name: r2, start: [3, 7], goal: [17, 3]}
"""


def warm_up() -> None:
    """Plan and drive one short trial per dynamics and make its JSON dict (thrown away): the dict's
    dependency versions are read from the installed metadata once (0.1 s), here instead of in each worker."""
    from epso.planners import plan
    from epso.scenario.model import parse_scenario
    from sim.trial import run_settings, run_trial

    scenario = parse_scenario(WARM_FLOOR, source="<warm-up>")
    p = plan(scenario, "mpso", 0, swarm_size=5)
    for dynamics in ("kinematic", "mujoco"):
        run_trial(scenario, "mpso", 0, settings=run_settings(dynamics=dynamics, time_limit_s=1.0), plan=p).to_dict()


def _die_with_driver() -> None:
    """In the forkserver (the sweep driver's direct child): SIGKILL when the driver exits, even by kill -9."""
    import os

    from sim.sweep.forkserver import DRIVER_ENV, die_with_parent

    driver = os.environ.get(DRIVER_ENV, "")
    if driver.isdigit() and int(driver) == os.getppid():
        die_with_parent(int(driver))


_die_with_driver()
try:
    warm_up()
except Exception:  # noqa: BLE001,S110 - a cold worker is slower, not wrong
    pass
