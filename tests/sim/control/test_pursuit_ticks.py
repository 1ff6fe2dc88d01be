"""pursuit_step replays ticks recorded from real trials (scripts/fixtures/record_pursuit_ticks.py).

The fixture holds the inputs and outputs of the tracker on the thesis maps (mpso, epso,
epso-safe plans, yield avoidance), the head-on swap, the x-crossing, two robots turning in place
(backwards starts, hairpins) and a timed corridor trial. It was first recorded from the numpy
tracker, which the compiled kernel matched to 7.1e-15 (an ulp of SVML sin/cos/arctan2/hypot, in
a target point ~50 m out), and re-recorded when the segment lookup by arc length replaced s / ds
(replaying the old recording: curved plans' targets moved by up to 23 cm near a path end, where
thesis-env3 mpso no longer turns in place; the straight cases' by 1e-15 at most).
Continuous outputs must match within 1e-12 m (or rad, m/s) absolute; flags are identical.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.control.pursuit import ControllerState, PursuitParams, pack_paths, pursuit_step

DATA = Path(__file__).resolve().parents[2] / "data" / "pursuit_ticks.npz"
ATOL = 1e-12
CONTINUOUS = ("v", "omega", "cross_track", "target", "alpha", "remaining", "progress", "v_cmd")
FLAGS = ("rotating", "arrived")


def _replay() -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Every recorded tick through today's pursuit_step: (recording, replayed outputs stacked like it)."""
    d = dict(np.load(DATA))
    bounds = np.cumsum(np.concatenate([[0], d["path_len"]]))
    raw = [d["path_xy"][a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    first = np.cumsum(np.concatenate([[0], d["set_count"]]))
    sets = [pack_paths(raw[a:b], float(ds)) for a, b, ds in zip(first[:-1], first[1:], d["set_ds"], strict=True)]
    params = [PursuitParams(**dict(zip(d["param_names"].tolist(), row.tolist(), strict=True))) for row in d["params"]]
    out: dict[str, list[np.ndarray]] = {k: [] for k in CONTINUOUS + FLAGS}
    for t in range(len(d["tick_dt"])):
        ps = sets[d["tick_set"][t]]
        r = slice(d["tick_row0"][t], d["tick_row0"][t] + ps.n_robots)
        state = ControllerState(d["progress0"][r].copy(), d["rotating0"][r].copy(), d["arrived0"][r].copy(),
                                d["v_cmd0"][r].copy())
        offset = d["offset"][r].copy() if d["tick_has_offset"][t] else None
        cmd, new = pursuit_step(params[d["tick_param"][t]], ps, state, d["pose"][r].copy(), d["speed"][r].copy(),
                                float(d["tick_dt"][t]), offset)
        for k in CONTINUOUS + FLAGS:
            out[k].append(np.asarray(getattr(cmd, k) if hasattr(cmd, k) else getattr(new, k)))
    return d, {k: np.concatenate(v) for k, v in out.items()}


@pytest.fixture(scope="module")
def replay() -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    return _replay()


def test_fixture_covers_the_tracker_phases(replay):
    d, _ = replay
    assert len(d["case_names"]) >= 12 and len(d["tick_dt"]) >= 500
    assert (d["rotating"] != d["rotating0"]).sum() >= 10  # rotate-in-place enters and exits
    assert (d["arrived"] & ~d["arrived0"]).sum() >= 20  # latched arrivals
    assert (d["offset"] != 0).sum() >= 50 and (d["remaining"] < 1.5).sum() >= 100  # avoidance, approach


@pytest.mark.parametrize("key", CONTINUOUS)
def test_continuous_outputs_match_the_recording(replay, key):
    d, got = replay
    err = np.abs(got[key] - d[key])
    assert np.all(np.isfinite(got[key])) and err.max() <= ATOL, f"{key}: max |diff| {err.max():.3g}"


@pytest.mark.parametrize("key", FLAGS)
def test_flags_match_the_recording(replay, key):
    d, got = replay
    np.testing.assert_array_equal(got[key], d[key])
