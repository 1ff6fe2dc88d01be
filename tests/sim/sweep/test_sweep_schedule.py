"""The driver's schedule: heavy groups first whatever the file's order, and a worker's next group is
submitted before the driver commits the outcomes it just got (real workers, real trials, real store)."""

from __future__ import annotations

from sweeputil import write_sweep

from sim.sweep.executor import ExecutorOptions
from sim.sweep.expand import expand, group_trials
from sim.sweep.local import LocalExecutor
from sim.sweep.runner import _drive, _Stop, run_sweep
from sim.sweep.schema import load_sweep
from sim.sweep.store import read_trials

TWO_BLOCKS = """\
name: schedule
blocks:
  - name: light
    scenarios: ["{scenario}"]
    planners: [mpso]
    seeds: 3
    dynamics: [plan]
    params: {planner.swarm_size: 20}
  - name: heavy
    scenarios: ["{scenario}"]
    planners: [mpso]
    seeds: 2
    dynamics: [kinematic, mujoco]
    params: {planner.swarm_size: 20, trial.time_limit: 60}
"""


def test_groups_with_mujoco_trials_run_before_plan_only_ones_listed_first(tmp_path):
    trials = expand(load_sweep(write_sweep(tmp_path, TWO_BLOCKS)))
    assert [t.spec["block"] for t in trials[:3]] == ["light"] * 3  # the file's order
    summary = run_sweep(trials, tmp_path / "out", sweep_name="schedule", options=ExecutorOptions(workers=1),
                        progress=False)
    assert summary.complete and summary.stored == 7
    started = sorted(read_trials(tmp_path / "out"), key=lambda t: t.started_at)
    assert [t.spec["block"] for t in started] == ["heavy"] * 4 + ["light"] * 3
    assert [t.spec["dynamics"] for t in started[:4]] == ["kinematic", "mujoco"] * 2  # a group's plan, then its runs


class _Logged(LocalExecutor):
    """The local pool, noting each submit in a shared log."""

    def __init__(self, options: ExecutorOptions, log: list[str]) -> None:
        super().__init__(options)
        self.log = log

    def submit(self, group):
        self.log.append(f"submit {group[0].spec['seed']}")
        super().submit(group)


def test_the_pool_keeps_a_group_queued_per_worker_and_refills_before_committing(tmp_path):
    trials = expand(load_sweep(write_sweep(tmp_path, TWO_BLOCKS.split("  - name: heavy")[0])))
    groups = group_trials(trials)
    log: list[str] = []
    ex = _Logged(ExecutorOptions(workers=1), log)
    assert (ex.slots, ex.depth) == (1, 2)
    try:
        with _Stop(lambda msg: None) as stop:
            assert _drive(ex, groups, stop, lambda o, t: log.append(f"store {t.spec['seed']}")) is None
    finally:
        ex.close()
    # two groups submitted before anything finished, the freed place refilled before the first commit
    assert log[:3] == ["submit 0", "submit 1", "submit 2"]
    assert sorted(log[3:]) == ["store 0", "store 1", "store 2"]
