"""The avoidance stage reproduces its recorded ticks (tests/data/*_ticks.npz,
scripts/fixtures/record_avoidance_ticks.py).

Every recorded call of ``YieldAvoidance.step`` and ``ThesisAvoidance.step`` on real trials (the
thesis maps with three planners, head-on swap, x-crossing, the narrow-corridor reverse-out, the
corridor deadlock, 16 robots crossing) is replayed: speeds and offsets within 1e-12 m or m/s (the
compiled kernel calls libm where numpy called SVML: an ulp, never more), discrete state identical.
"""

from __future__ import annotations

import numpy as np
import pytest
from avoidance_ticks import STATE_FIELDS, load, ticks

MONITOR_FLAGS = ("active", "giving_way")
"""Set by each mode's step for the monitor; checked against the rule the monitor used to apply."""

CONTINUOUS = ("hold", "offset", "escape_left", "side", "turn_dir")
TOL = 1e-12


def replay(mode: str) -> tuple[float, int, int]:
    """Replay every tick; the largest continuous deviation, ticks replayed, interacting ticks among them."""
    worst, n, inter = 0.0, 0, 0
    for m, t in ticks(mode):
        if t.rng is not None:
            m.rng.bit_generator.state = t.rng
        v, w, new = m.step(*t.args)
        n, inter = n + 1, inter + (not t.cheap)
        for name, got, want in (("v", v, t.v_out), ("omega", w, t.omega_out),
                                *((f, getattr(new, f), t.out[f]) for f in (*STATE_FIELDS, *MONITOR_FLAGS))):
            got = np.asarray(got)
            where = f"{t.case} tick {t.index} {name}"
            if name in ("v", "omega") or name in CONTINUOUS:
                dev = float(np.max(np.abs(got - want), initial=0.0))
                assert dev <= TOL, f"{where}: {got} != {want}"
                worst = max(worst, dev)
            else:
                assert np.array_equal(got, want), f"{where}: {got} != {want}"
    return worst, n, inter


@pytest.mark.parametrize("mode", ["yield", "thesis"])
def test_mode_reproduces_its_recorded_ticks(mode: str) -> None:
    worst, n, inter = replay(mode)
    z = load(mode)
    assert n == len(z["tick_case"]) and inter >= 0.8 * n and worst <= TOL


def test_the_yield_fixtures_cover_the_rare_branches() -> None:
    z = load("yield")
    sq = z["out_squeeze"]
    assert all(np.count_nonzero(sq == k) >= 2 for k in (1, 2, 3))  # reverse out, step aside, wait aside
    assert np.count_nonzero(z["out_stopped"]) >= 20 and np.count_nonzero(z["v_out"] < 0) >= 50
    # 2, 3 and 16 robots; offsets 99 since the re-record for issue 23 item 13
    assert np.count_nonzero(z["out_offset"]) >= 95 and len(set(z["tick_rows"])) == 3


def test_compiled_map_distance_is_epso_geometry_bit_for_bit() -> None:
    from epso.geometry import signed_distance
    from sim.avoidance.room import MapField, map_distance

    z = load("yield")
    rng = np.random.default_rng(3)
    boxes, circles = z["boxes"][: z["box_start"][1]], np.array([[49.5, 50.5, 5.0], [20.0, 70.0, 2.5]])
    field = MapField(boxes, circles)
    pts = rng.uniform(0.0, 100.0, (2000, 2))
    got = np.array([map_distance(x, y, field.centre, field.half, field.circles) for x, y in pts])
    assert np.array_equal(got, signed_distance(pts, boxes, circles))
