"""Record the avoidance stage's inputs and outputs on real trials: tests/data/{yield,thesis}_ticks.npz.

    python scripts/record_avoidance_ticks.py [--out-dir tests/data]

The fixtures pin the arithmetic of ``YieldAvoidance.step`` and ``ThesisAvoidance.step`` (tests/
test_avoidance_kernel.py replays every recorded tick through the current implementation). Each
trial is run once with the mode's ``step`` wrapped; of its ticks we keep every tick where the
avoidance state changes (yielding, stopped, squeeze phase, thesis phase: the rare branches), then
evenly spaced interacting ticks, then a few cheap-path ticks (nothing near), up to a cap per trial.
The file holds flat tables (see ``pack``): per tick (case, first row, dt, ...), per robot row (readings,
pose, commands, state in and out) and per case (ray fan, map, parameters as JSON); the thesis file
adds the RNG state per tick. tests/helpers/avoidance_ticks.py reads them back tick by tick.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "helpers"))

STATE_FIELDS = ("yielding", "partner", "hold", "side", "offset", "phase", "turn_dir", "escape_left", "stopped",
                "squeeze")


def _trials(mode: str) -> list[tuple[str, dict[str, Any]]]:
    """(label, run_trial keyword arguments incl. scenario/planner/seed) of the recorded trials."""
    from golden_results import CORRIDOR, CROSS, CROSS_PATHS, SWAP, SWAP_PATHS

    from epso.planners import plan
    from epso.scenario import load_scenario, scenario_from_dict

    out = []
    for m in ("thesis-env1", "thesis-env2", "thesis-env3"):
        for p in ("mpso", "epso", "epso-safe"):
            s = load_scenario(m)
            out.append((f"{m}-{p}", {"scenario": s, "planner": p, "seed": 0, "plan": plan(s, p, 0)}))
    if mode == "thesis":
        return out
    for label, d, ps in (("head-on-swap", SWAP, SWAP_PATHS), ("x-crossing", CROSS, CROSS_PATHS)):
        out.append((label, {"scenario": scenario_from_dict(d), "planner": "straight", "seed": 0,
                            "plan": [np.asarray(q, float) for q in ps]}))
    out.append(("corridor-narrow", {"scenario": scenario_from_dict(CORRIDOR), "planner": "epso-safe", "seed": 0}))
    out.append(("corridor-deadlock", {"scenario": load_scenario("corridor-deadlock"), "planner": "epso-safe",
                                      "seed": 0, "stuck_time_s": 10.0}))
    full = load_scenario("crossing-16")
    out.append(("crossing-16", {"scenario": full, "planner": "straight", "seed": 0, "time_limit_s": 40.0,
                                "plan": [np.array([r.start, r.goal], float) for r in full.robots]}))
    return out


def _record(mode: str, kwargs: dict[str, Any]) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Run one trial with the mode's step wrapped: its static inputs and every tick's inputs/outputs."""
    from sim.avoidance.thesis import ThesisAvoidance
    from sim.avoidance.yielding import YieldAvoidance
    from sim.trial import run_settings, run_trial

    cls = YieldAvoidance if mode == "yield" else ThesisAvoidance
    ticks: list[dict[str, Any]] = []
    static: dict[str, Any] = {}
    original = cls.step
    original_attach = cls.attach

    def attach(self: Any, boxes: np.ndarray, circles: np.ndarray, cruise_speed: float) -> None:
        static.update(boxes=np.asarray(boxes, float).reshape(-1, 4), circles=np.asarray(circles, float).reshape(-1, 3),
                      angles=np.asarray(self.rays.angles, float), sectors=np.asarray(self.rays.sectors, int),
                      mount=float(self.rays.mount_radius), params=json.dumps(dataclasses.asdict(self.params)))
        original_attach(self, boxes, circles, cruise_speed)

    def step(self: Any, state: Any, distances: np.ndarray, poses: np.ndarray, v: np.ndarray, omega: np.ndarray,
             dt: float, done: np.ndarray) -> Any:
        rec = {f"in_{f}": np.array(getattr(state, f)) for f in STATE_FIELDS}
        rec.update(distances=distances.copy(), poses=poses.copy(), v=v.copy(), omega=omega.copy(), dt=dt,
                   done=np.array(done, bool))
        if mode == "thesis":
            rec["rng"] = json.dumps(self.rng.bit_generator.state)
        v_out, w_out, new = original(self, state, distances, poses, v, omega, dt, done)
        # the cheap path (nothing near) hands back its inputs themselves
        rec.update(v_out=np.array(v_out, float), omega_out=np.array(w_out, float), same=new is state,
                   cheap=new is state and v_out is v and w_out is omega)
        rec.update({f"out_{f}": np.array(getattr(new, f)) for f in STATE_FIELDS})
        ticks.append(rec)
        return v_out, w_out, new

    cls.step, cls.attach = step, attach
    try:
        call = dict(kwargs)
        where = (call.pop("scenario"), call.pop("planner"), call.pop("seed"))
        run_trial(*where, plan=call.pop("plan", None), settings=run_settings(avoidance=mode, **call))
    finally:
        cls.step, cls.attach = original, original_attach
    return static, ticks


def _changed(t: dict[str, Any]) -> bool:
    """The tick changes the avoidance state in a discrete way (a rare branch worth keeping)."""
    return any(not np.array_equal(t[f"in_{f}"], t[f"out_{f}"]) for f in ("yielding", "stopped", "squeeze", "phase"))


def select(ticks: list[dict[str, Any]], cap: int, cheap: int) -> list[int]:
    """Tick indices kept: state changes first, then evenly spaced interacting ticks, then cheap ones."""
    inter = [i for i, t in enumerate(ticks) if not t["cheap"]]
    easy = [i for i, t in enumerate(ticks) if t["cheap"]]
    keep = [i for i in inter if _changed(ticks[i])][: cap // 2]
    rest = [i for i in inter if i not in set(keep)]
    n = max(0, cap - len(keep))
    if rest and n:
        keep += [rest[int(k)] for k in np.unique(np.linspace(0, len(rest) - 1, min(n, len(rest))).round())]
    if easy:
        keep += [easy[int(k)] for k in np.unique(np.linspace(0, len(easy) - 1, min(cheap, len(easy))).round())]
    return sorted(set(keep))


ROW_FIELDS = ("distances", "poses", "v", "omega", "done", "v_out", "omega_out",
              *(f"in_{f}" for f in STATE_FIELDS), *(f"out_{f}" for f in STATE_FIELDS))
"""Per-robot rows of a tick, stacked over all kept ticks of all cases (``tick_start`` says where a tick's begin)."""


def pack(cases: list[tuple[str, dict[str, Any], list[dict[str, Any]]]], thesis: bool) -> dict[str, np.ndarray]:
    """One flat table per field (few zip entries): per-tick, per-robot-row and per-case arrays with offsets."""
    ticks = [(ci, t) for ci, (_, _, kept) in enumerate(cases) for t in kept]
    rows = np.cumsum([0] + [len(t["v"]) for _, t in ticks])
    out: dict[str, Any] = {
        "cases": [c[0] for c in cases], "params": [c[1]["params"] for c in cases],
        "mount": [c[1]["mount"] for c in cases], "angles": [c[1]["angles"] for c in cases],
        "sectors": [c[1]["sectors"] for c in cases],
        "boxes": np.concatenate([c[1]["boxes"] for c in cases]),
        "box_start": np.cumsum([0] + [len(c[1]["boxes"]) for c in cases]),
        "circles": np.concatenate([c[1]["circles"] for c in cases]),
        "circle_start": np.cumsum([0] + [len(c[1]["circles"]) for c in cases]),
        "tick_case": [ci for ci, _ in ticks], "tick_start": rows[:-1], "tick_rows": np.diff(rows),
        "dt": [t["dt"] for _, t in ticks], "same": [t["same"] for _, t in ticks],
        "cheap": [t["cheap"] for _, t in ticks],
    }
    if thesis:
        out["rng"] = [t["rng"] for _, t in ticks]
    for f in ROW_FIELDS:
        out[f] = np.concatenate([t[f] for _, t in ticks])
    return {k: np.asarray(v) for k, v in out.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", type=Path, default=ROOT / "tests" / "data")
    args = ap.parse_args(argv)
    for mode, cap, cheap in (("yield", 60, 8), ("thesis", 32, 4)):
        cases = []
        for label, kwargs in _trials(mode):
            static, ticks = _record(mode, kwargs)
            big = len(kwargs["scenario"].robots) > 3
            keep = select(ticks, cap // 2 if big else cap, cheap)
            cases.append((label, static, [ticks[j] for j in keep]))
            n_int = sum(not ticks[j]["cheap"] for j in keep)
            print(f"{mode} {label}: {len(ticks)} ticks, kept {len(keep)} ({n_int} interacting)", flush=True)
        path = args.out_dir / f"{mode}_ticks.npz"
        np.savez_compressed(path, **pack(cases, mode == "thesis"))
        print(f"wrote {path} ({path.stat().st_size // 1024} KB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
