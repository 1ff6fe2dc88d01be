"""Record the numpy particle filter's ticks into tests/data/amcl_ticks.npz.

Replayed by tests/sim/estimation/test_amcl_ticks.py, which holds the compiled ``amcl``
(sim.estimation.amcl_kernel) to them.

    python scripts/record_amcl_ticks.py [--out tests/data/amcl_ticks.npz] [--seconds 6]

Runs thesis-env1 at nominal realism on straight start-goal paths with amcl
(sim.bench.estimators.record_inputs: every tick's encoder increments, gyro, rangefinder and
scanner readings), then feeds them to sim.estimation.amcl.PlainAmcl from a seeded generator and
keeps, per tick, its estimate and which robots it corrected and resampled, and at the end its
particles and log weights. The estimator context (calibration, ray fans, noise) is stored too.
Re-record only when the filter's behaviour is meant to change.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sim.bench.estimators import record_inputs  # noqa: E402
from sim.estimation.amcl import PlainAmcl  # noqa: E402

SEED = 1
"""Seed of the replayed filter's generator (the test replays from the same)."""


class Counting(PlainAmcl):
    """The numpy filter noting, per tick, which robots it corrected and which it resampled."""

    def _sense(self, r: int, rays: np.ndarray) -> None:
        super()._sense(r, rays)
        self.sensed[r] = True
        self.resampled[r] = bool(np.all(self.logw[r] == 0.0))


def record(seconds: float) -> dict[str, np.ndarray]:
    """The fixture's arrays: inputs, context and the numpy filter's outputs over ``seconds`` of a trial."""
    ctx, ticks = record_inputs(time_limit=seconds)
    est = Counting(dataclasses.replace(ctx, rng=np.random.default_rng(SEED)))
    estimate, sensed, resampled = [], [], []
    for m in ticks:
        est.sensed, est.resampled = np.zeros(len(ctx.start), bool), np.zeros(len(ctx.start), bool)
        estimate.append(est.update(m))
        sensed.append(est.sensed)
        resampled.append(est.resampled)
    noise = sorted(ctx.noise.items())
    return {
        "scenario": np.array(ctx.scenario.name), "seed": np.array(SEED),
        "dt": np.array([m.dt for m in ticks]), "wheel_delta": np.array([m.wheel_delta for m in ticks]),
        "gyro": np.array([m.gyro for m in ticks]), "rays": np.array([m.rays for m in ticks]),
        "scan": np.array([m.scan for m in ticks]), "truth": np.array([m.truth for m in ticks]),
        "start": ctx.start, "wheel_radius": ctx.wheel_radius, "track": ctx.track,
        "robot_radius": np.array(ctx.robot_radius), "ray_angle": ctx.ray_angle, "ray_range": np.array(ctx.ray_range),
        "scan_angle": ctx.scan_angle, "scan_range": np.array(ctx.scan_range),
        "noise_keys": np.array([k for k, _ in noise]), "noise_values": np.array([v for _, v in noise]),
        "estimate": np.array(estimate), "sensed": np.array(sensed), "resampled": np.array(resampled),
        "particles": est.p, "logw": est.logw,
    }


def main() -> int:
    """Record and write the fixture."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "tests" / "data" / "amcl_ticks.npz")
    ap.add_argument("--seconds", type=float, default=6.0, help="sim seconds of the recorded trial")
    args = ap.parse_args()
    data = record(args.seconds)
    np.savez_compressed(args.out, **data)
    print(f"{args.out}: {len(data['dt'])} ticks, {int(data['sensed'].sum())} corrections, "
          f"{int(data['resampled'].sum())} resamples")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
