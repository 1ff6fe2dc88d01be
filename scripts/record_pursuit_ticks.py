"""Record pure-pursuit ticks from real trials into tests/data/pursuit_ticks.npz.

Replayed by tests/sim/control/test_pursuit_ticks.py.

    python scripts/record_pursuit_ticks.py [--out tests/data/pursuit_ticks.npz] [--per-case 48]

Runs the thesis maps with the mpso, epso and epso-safe plans (seed 0, MuJoCo, yield
avoidance), the head-on swap and the x-crossing of tests/helpers/golden_results.py and one
coordinated (timed) trial, wrapping ``sim.control.pursuit.pursuit_step`` where the trackers call it.
Every call's inputs (pose, speed, lateral offset, dt, state, params) and outputs (command and
new state) are kept, then per case a sample of ticks: every tick where a discrete flag changes
(rotating, arrived), ticks with a lateral offset, the first and last ticks and evenly spaced
others. The raw paths handed to ``pack_paths`` are stored too, so a test rebuilds each path
set through the real set-up. Re-record only when the tracker's behaviour is meant to change.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import astuple, fields
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "helpers"))
sys.path.insert(0, str(ROOT))

import golden_results as gr  # noqa: E402

import sim.control.pursuit as ctl  # noqa: E402
import sim.control.timed as tt  # noqa: E402
import sim.trial.coordination as coord  # noqa: E402
import sim.trial.loop as loop  # noqa: E402

ROBOT_IN = ("pose", "speed", "offset", "progress0", "rotating0", "arrived0", "v_cmd0")
ROBOT_OUT = ("v", "omega", "cross_track", "target", "alpha", "remaining", "progress", "rotating", "arrived", "v_cmd")


class Recorder:
    """Wraps pack_paths and pursuit_step in the modules that call them; keeps every call."""

    def __init__(self) -> None:
        self.raw: dict[int, tuple[list[np.ndarray], Any]] = {}  # id(PathSet) -> (raw paths, the set)
        self.calls: list[dict[str, Any]] = []

    def pack(self, paths: Any, ds: float = 0.1) -> Any:
        ps = ctl.pack_paths(paths, ds)
        self.raw[id(ps)] = ([np.array(p, dtype=float).reshape(-1, 2) for p in paths], ps)
        return ps

    def step(self, params: Any, paths: Any, state: Any, pose: Any, speed: Any, dt: float, offset: Any = None) -> Any:
        cmd, new = ctl.pursuit_step(params, paths, state, pose, speed, dt, offset)
        R = len(pose)
        self.calls.append({
            "paths": id(paths), "params": astuple(params), "dt": float(dt), "has_offset": offset is not None,
            "pose": np.array(pose, float), "speed": np.array(speed, float),
            "offset": np.zeros(R) if offset is None else np.array(offset, float),
            "progress0": state.progress.copy(), "rotating0": state.rotating.copy(),
            "arrived0": state.arrived.copy(), "v_cmd0": state.v_cmd.copy(),
            "v": cmd.v.copy(), "omega": cmd.omega.copy(), "cross_track": cmd.cross_track.copy(),
            "target": np.array(cmd.target, float), "alpha": cmd.alpha.copy(), "remaining": cmd.remaining.copy(),
            "progress": new.progress.copy(), "rotating": new.rotating.copy(), "arrived": new.arrived.copy(),
            "v_cmd": new.v_cmd.copy(),
        })
        return cmd, new

    def install(self) -> None:
        coord.pack_paths = tt.pack_paths = self.pack
        loop.pursuit_step = tt.pursuit_step = self.step


def cases() -> list[tuple[str, Any, str, dict[str, Any]]]:
    """(name, scenario, planner, run_settings keys plus explicit ``plan`` paths) of each recorded trial."""
    out: list[tuple[str, Any, str, dict[str, Any]]] = []
    for m in gr.MAPS:
        for p in gr.PLANNERS:
            out.append((f"{m}-{p}", m, p, {"avoidance": "yield"}))
    swap = [np.array(p, float) for p in gr.SWAP_PATHS]
    cross = [np.array(p, float) for p in gr.CROSS_PATHS]
    out.append(("head-on-swap-yield", gr.SWAP, "straight", {"plan": swap, "avoidance": "yield"}))
    out.append(("x-crossing", gr.CROSS, "straight", {"plan": cross}))
    timed = {"avoidance": "none", "coordination": "priority"}
    out.append(("corridor-bay-priority", "corridor-bay", "epso-safe", timed))
    return out


def pick(calls: list[dict[str, Any]], k: int) -> list[int]:
    """Up to ``k`` tick indices: flag changes and offsets first, then the first, last and evenly spaced."""
    n = len(calls)
    events = [i for i, c in enumerate(calls)
              if (c["rotating"] != c["rotating0"]).any() or (c["arrived"] != c["arrived0"]).any()]
    offsets = [i for i, c in enumerate(calls) if c["has_offset"] and np.any(c["offset"] != 0)]
    chosen = set(events[: k // 3]) | set(offsets[:: max(1, len(offsets) // (k // 4 or 1))][: k // 4])
    chosen |= {0, n - 1}
    for i in np.linspace(0, n - 1, max(k - len(chosen), 0) + 2).astype(int):
        if len(chosen) >= k:
            break
        chosen.add(int(i))
    return sorted(chosen)


def run(per_case: int) -> dict[str, np.ndarray]:
    """Run every case under the recorder; the sampled ticks as flat arrays."""
    from epso.scenario import load_scenario, scenario_from_dict
    from sim.trial import run_settings, run_trial

    rec = Recorder()
    rec.install()
    sets: list[list[np.ndarray]] = []
    set_ds: list[float] = []
    params: list[tuple] = []
    ticks: list[dict[str, Any]] = []
    case_names: list[str] = []
    tick_case: list[int] = []
    for ci, (name, scen, planner, kw) in enumerate(cases()):
        rec.calls, rec.raw = [], {}
        s = load_scenario(scen) if isinstance(scen, str) else scenario_from_dict(scen)
        call = dict(kw)
        r = run_trial(s, planner, 0, plan=call.pop("plan", None), settings=run_settings(**call))
        chosen = pick(rec.calls, per_case)
        index: dict[int, int] = {}
        for i in chosen:
            c = rec.calls[i]
            if c["paths"] not in index:
                raw, ps = rec.raw[c["paths"]]
                index[c["paths"]] = len(sets)
                sets.append(raw)
                set_ds.append(float(ps.ds))
            if c["params"] not in params:
                params.append(c["params"])
            ticks.append({**c, "set": index[c["paths"]], "param": params.index(c["params"])})
            tick_case.append(ci)
        case_names.append(name)
        print(f"{name}: {r.status}, {len(rec.calls)} ticks, kept {len(chosen)}", file=sys.stderr)
    return pack(sets, set_ds, params, ticks, case_names, tick_case)


def pack(sets: list, set_ds: list, params: list, ticks: list, case_names: list, tick_case: list) -> dict:
    """The recording as flat arrays (per-robot rows of all ticks stacked; tick_row0 indexes them)."""
    out: dict[str, np.ndarray] = {
        "path_xy": np.concatenate([p for s in sets for p in s]),
        "path_len": np.array([len(p) for s in sets for p in s]),
        "set_count": np.array([len(s) for s in sets]),
        "set_ds": np.array(set_ds),
        "params": np.array(params, float),
        "param_names": np.array([f.name for f in fields(ctl.PursuitParams)]),
        "tick_set": np.array([t["set"] for t in ticks]),
        "tick_param": np.array([t["param"] for t in ticks]),
        "tick_dt": np.array([t["dt"] for t in ticks]),
        "tick_has_offset": np.array([t["has_offset"] for t in ticks]),
        "tick_row0": np.cumsum([0] + [len(t["speed"]) for t in ticks[:-1]]),
        "tick_case": np.array(tick_case),
        "case_names": np.array(case_names),
    }
    for key in ROBOT_IN + ROBOT_OUT:
        out[key] = np.concatenate([t[key] for t in ticks])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "tests" / "data" / "pursuit_ticks.npz")
    ap.add_argument("--per-case", type=int, default=48, help="ticks kept per trial")
    args = ap.parse_args(argv)
    data = run(args.per_case)
    np.savez_compressed(args.out, **data)
    print(f"{args.out}: {len(data['tick_dt'])} ticks, {len(data['speed'])} robot rows, "
          f"{args.out.stat().st_size / 1024:.0f} KB", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
