"""The compiled particle filter replays ticks recorded from the numpy one (scripts/fixtures/record_amcl_ticks.py).

The fixture holds 6 s of thesis-env1 at nominal realism (3 robots, a 72-ray scanner, straight
paths): every tick's measurements, the estimator context, and what sim.estimation.amcl.PlainAmcl
answered from a seeded generator: each tick's estimate, which robots it corrected and resampled,
and its final particles and log weights. The registered ``amcl`` (sim.estimation.amcl_kernel) must
answer the same: estimates and particles within 1e-9 m (measured 1.4e-13: libm against numpy's
SIMD functions, sums in order, the likelihood's product), the same corrections and resamples.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epso.scenario import load_scenario
from sim.estimation import ESTIMATORS, EstimatorContext, Measurements
from sim.estimation.amcl import Amcl, PlainAmcl

DATA = Path(__file__).resolve().parents[2] / "data" / "amcl_ticks.npz"
ATOL = 1e-9


def _context(d: dict) -> EstimatorContext:
    return EstimatorContext(
        start=d["start"], wheel_radius=d["wheel_radius"], track=d["track"], robot_radius=float(d["robot_radius"]),
        ray_angle=d["ray_angle"], ray_range=float(d["ray_range"]), scenario=load_scenario(str(d["scenario"])),
        rng=np.random.default_rng(int(d["seed"])),
        noise=dict(zip(d["noise_keys"].tolist(), d["noise_values"].tolist(), strict=True)),
        scan_angle=d["scan_angle"], scan_range=float(d["scan_range"]))


def _replay(factory, d: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, Amcl]:
    """Estimates (T, R, 3), corrected (T, R) and resampled (T, R) of a filter fed the recorded ticks."""
    est = factory(_context(d))
    cls = type(est)
    seen: list[tuple[int, bool]] = []

    def sense(r: int, rays: np.ndarray) -> None:
        cls._sense(est, r, rays)
        seen.append((r, bool(np.all(est.logw[r] == 0.0))))

    est._sense = sense
    out, sensed, resampled = [], [], []
    R = len(d["start"])
    for t in range(len(d["dt"])):
        seen.clear()
        out.append(est.update(Measurements(float(d["dt"][t]), d["wheel_delta"][t], d["gyro"][t], d["rays"][t],
                                           d["truth"][t], d["scan"][t])))
        s, z = np.zeros(R, bool), np.zeros(R, bool)
        for r, zero in seen:
            s[r], z[r] = True, zero
        sensed.append(s)
        resampled.append(z)
    return np.array(out), np.array(sensed), np.array(resampled), est


@pytest.fixture(scope="module")
def recorded() -> dict:
    return dict(np.load(DATA))


def test_fixture_covers_corrections_and_resampling(recorded: dict) -> None:
    d = recorded
    assert len(d["dt"]) >= 150 and d["scan"].shape[2] == 72
    assert d["sensed"].sum() >= 150 and d["resampled"].sum() >= 50  # recorded: 207 and 94
    travel = np.hypot(*(d["truth"][-1, :, :2] - d["truth"][0, :, :2]).T)
    assert (travel > 2.0).all()  # every robot drove (the motion model had work)


@pytest.mark.parametrize("factory", [ESTIMATORS.get("amcl"), PlainAmcl], ids=["compiled", "numpy"])
def test_filter_replays_the_recorded_ticks(recorded: dict, factory) -> None:
    d = recorded
    estimate, sensed, resampled, est = _replay(factory, d)
    assert (sensed == d["sensed"]).all() and (resampled == d["resampled"]).all()
    assert np.abs(estimate - d["estimate"]).max() < ATOL
    assert np.abs(est.p - d["particles"]).max() < ATOL
    assert np.abs(est.logw - d["logw"]).max() < ATOL


def test_the_registered_amcl_is_the_compiled_one() -> None:
    assert ESTIMATORS.get("amcl") is Amcl and issubclass(PlainAmcl, Amcl)
