"""Read back the avoidance fixtures of scripts/fixtures/record_avoidance_ticks.py (tests/data/{yield,thesis}_ticks.npz).

Each recorded tick is replayed through the registered mode as the trial calls it: a mode built
from the case's parameters, ray fan and map, the recorded state and readings in, and the
recorded (v, omega, state) out to compare with.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from sim.avoidance import AvoidanceMode, AvoidanceParams, AvoidanceState, RayGeometry, make_avoidance
from sim.avoidance.common import TRACK

DATA = Path(__file__).resolve().parents[1] / "data"
STATE_FIELDS = ("yielding", "partner", "hold", "side", "offset", "phase", "turn_dir", "escape_left", "stopped",
                "squeeze")


@dataclass(frozen=True, eq=False)
class Tick:
    """One recorded call of ``step``: its case, arguments, and what it returned."""

    case: str
    index: int
    cheap: bool
    rng: dict[str, Any] | None
    args: tuple
    v_out: np.ndarray
    omega_out: np.ndarray
    out: dict[str, np.ndarray]


@lru_cache(maxsize=2)
def load(mode: str) -> dict[str, np.ndarray]:
    """The fixture file's arrays (``mode`` is yield or thesis)."""
    with np.load(DATA / f"{mode}_ticks.npz") as z:
        return {k: z[k] for k in z.files}


def build(mode: str, case: int) -> AvoidanceMode:
    """The mode of recorded case ``case``, built and attached as the trial did."""
    z = load(mode)
    params = AvoidanceParams(**json.loads(str(z["params"][case])))
    rays = RayGeometry(z["angles"][case], z["sectors"][case], float(z["mount"][case]))
    m = make_avoidance(params, rays, np.random.default_rng(0))
    b, c = z["box_start"], z["circle_start"]
    m.attach(z["boxes"][b[case]:b[case + 1]], z["circles"][c[case]:c[case + 1]], 1.0)
    return m


def monitor_flags(fields: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``active`` and ``giving_way`` by the rule the monitor applied before the modes set them (the
    fixtures predate the two fields): the oracle the modes' own values are checked against."""
    active = fields["yielding"] | (fields["phase"] != TRACK) | fields["stopped"]
    return {"active": active, "giving_way": fields["squeeze"] > 0}


def ticks(mode: str) -> Iterator[tuple[AvoidanceMode, Tick]]:
    """Every recorded tick with the mode it is replayed through (one mode per case)."""
    z = load(mode)
    modes: dict[int, AvoidanceMode] = {}
    for t, case in enumerate(z["tick_case"]):
        case = int(case)
        if case not in modes:
            modes[case] = build(mode, case)
        a = int(z["tick_start"][t])
        rows = slice(a, a + int(z["tick_rows"][t]))
        given = {f: z[f"in_{f}"][rows].copy() for f in STATE_FIELDS}
        state = AvoidanceState(**given, **monitor_flags(given))
        args = (state, z["distances"][rows].copy(), z["poses"][rows].copy(), z["v"][rows].copy(),
                z["omega"][rows].copy(), float(z["dt"][t]), z["done"][rows].copy())
        rng = json.loads(str(z["rng"][t])) if "rng" in z else None
        yield modes[case], Tick(str(z["cases"][case]), t, bool(z["cheap"][t]), rng, args, z["v_out"][rows],
                                z["omega_out"][rows], _out(z, rows))


def _out(z: Any, rows: slice) -> dict[str, np.ndarray]:
    """A tick's recorded output state, with the monitor's flags by the old rule."""
    out = {f: z[f"out_{f}"][rows] for f in STATE_FIELDS}
    return {**out, **monitor_flags(out)}
