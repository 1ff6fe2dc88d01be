"""Twin vs MuJoCo wheel energy on the thesis maps: the figures of docs/trials.md "Energy".

    python scripts/studies/twin_energy.py [thesis-env1 thesis-env2 thesis-env3]

For mpso and epso, plan seed 0, yield avoidance: each robot's ``energy_j`` under the kinematic
twin (drive model) and under MuJoCo, and their ratio. About 30 s of CPU per map.
"""

from __future__ import annotations

import argparse
import sys

from epso.planners import plan
from sim.trial import run_settings, run_trial


def main(envs: list[str]) -> int:
    """Print one line per map and planner."""
    for env in envs or ["thesis-env1", "thesis-env2", "thesis-env3"]:
        for planner in ("mpso", "epso"):
            p = plan(env, planner, 0)
            twin, physics = (run_trial(env, planner, 0, settings=run_settings(dynamics=d),
                                       plan=p) for d in ("kinematic", "mujoco"))
            ratios = [k.energy_j / m.energy_j for k, m in zip(twin.robots, physics.robots, strict=True)]
            print(f"{env} {planner}: twin {[round(r.energy_j) for r in twin.robots]} J, "
                  f"MuJoCo {[round(r.energy_j) for r in physics.robots]} J, ratio "
                  f"{' '.join(f'{x:.2f}' for x in ratios)}")
    return 0


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("maps", nargs="*", help="scenario names (default: the three thesis maps)")
    sys.exit(main(ap.parse_args().maps))
