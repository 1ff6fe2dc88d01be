"""Record the MuJoCo backend's per-tick inputs and outputs on real trials: tests/data/backend_ticks.npz.

    python scripts/record_backend_ticks.py [--ticks 200] [--out tests/data/backend_ticks.npz]
    python scripts/record_backend_ticks.py --near-share   # share of near ticks over whole trials

The fixture pins observe() and advance() (poses, speeds, free joints, rays, the touch flags fed
to the monitor and the touches that began, the first power rows, the energy, the warning) so a
rewrite of the backend's per-tick Python (tests/sim/backends/test_backend_ticks.py replays the recorded wheel
commands on a fresh backend) must reproduce them. Cases: the thesis maps with the mpso / epso /
epso-safe plans under yield avoidance, and the contact / warning cases of tests/helpers/golden_results.py.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "helpers"))

import golden_results as gr  # noqa: E402

from sim.backends.mujoco import MujocoBackend  # noqa: E402

POWER_TICKS = 3
"""Ticks whose raw power rows (substeps x nu) are kept."""
POSE_EVERY, RAY_EVERY = 2, 5
"""Keep poses and speeds of every POSE_EVERY-th tick, rays and free joints of every RAY_EVERY-th
(the observed state is most of the file; the replay still checks every kept tick)."""
CASES = [f"{m}-{p}-s0-mujoco-yield" for m in gr.MAPS for p in gr.PLANNERS] + [
    "case-head-on-swap-none", "case-x-crossing-mujoco", "case-wall-drive-none", "case-nan-mujoco",
]

LONGER = {"case-head-on-swap-none": 260}
"""Cases recorded for more ticks than --ticks: the head-on robots touch at 7.2 s (tick 180)."""


class _Stop(Exception):
    """Raised by the recorder once enough ticks are recorded."""


class Recorder:
    """Wraps MujocoBackend.observe / advance / warning / energy on the class while a case runs."""

    def __init__(self, ticks: int | None) -> None:
        self.ticks = ticks
        self.rec: dict[str, list[Any]] = {k: [] for k in (
            "wheels", "pose", "speed", "qpos", "rays", "near", "began", "touch_t", "touch_flags", "warning")}
        self.energy: np.ndarray | None = None
        self.power: np.ndarray | None = None
        self.backend: Any = None
        self.orig = {k: getattr(MujocoBackend, k) for k in ("observe", "advance", "energy")}

    def __enter__(self) -> Recorder:
        rec, orig = self, self.orig

        def observe(b: Any) -> Any:
            rec.backend = b
            o = orig["observe"](b)
            for k in ("pose", "speed", "qpos", "rays"):
                rec.rec[k].append(np.array(getattr(o, k)))
            rec.rec["warning"].append(b.warning() or "")
            return o

        def advance(b: Any, wheels: np.ndarray, touch: Any, clearance: Any = None) -> Any:
            if rec.ticks is not None and len(rec.rec["wheels"]) >= rec.ticks:
                raise _Stop
            rec.rec["wheels"].append(np.array(wheels))

            def touch_rec(flags: np.ndarray, t: float) -> np.ndarray:
                rec.rec["touch_t"].append(t)
                rec.rec["touch_flags"].append(np.array(flags))
                return touch(flags, t)

            began = orig["advance"](b, wheels, touch_rec, clearance)
            rec.rec["near"].append(began is not None)
            rec.rec["began"].append(np.zeros((b.n_robots, 2), bool) if began is None else np.array(began))
            if len(rec.rec["wheels"]) == POWER_TICKS:
                rec.power = b.power[: POWER_TICKS * b.substeps].copy()
            return began

        def energy(b: Any) -> np.ndarray:
            e = orig["energy"](b)
            rec.energy = e.copy()
            return e

        MujocoBackend.observe, MujocoBackend.advance, MujocoBackend.energy = observe, advance, energy
        return self

    def __exit__(self, *exc: Any) -> None:
        for k, f in self.orig.items():
            setattr(MujocoBackend, k, f)

    def arrays(self, prefix: str) -> dict[str, np.ndarray]:
        """The recording as named arrays (ticks that were observed but not advanced are dropped)."""
        r = self.rec
        n = len(r["wheels"])
        if self.energy is None:
            self.energy = self.orig["energy"](self.backend)
        out = {"wheels": np.array(r["wheels"]), "near": np.array(r["near"]), "began": np.array(r["began"]),
               "pose": np.array(r["pose"][: n + 1 : POSE_EVERY]), "speed": np.array(r["speed"][: n + 1 : POSE_EVERY]),
               "qpos": np.array(r["qpos"][: n + 1 : RAY_EVERY]), "rays": np.array(r["rays"][: n + 1 : RAY_EVERY]),
               "touch_t": np.array(r["touch_t"], float), "energy": self.energy,
               "touch_flags": np.array(r["touch_flags"], bool).reshape(-1, self.backend.n_robots, 2),
               "warning": np.array(r["warning"][: n + 1]), "power": self.power}
        return {f"{prefix}/{k}": v for k, v in out.items() if v is not None}


def run(case: gr.Case, ticks: int | None) -> Recorder:
    """Run the case's trial under a recorder (stopped after ``ticks`` ticks)."""
    with Recorder(ticks) as rec:
        try:
            gr.run_case(case)
        except _Stop:
            pass
    return rec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=160)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "tests/data/backend_ticks.npz")
    ap.add_argument("--near-share", action="store_true", help="print the share of near ticks of whole trials")
    args = ap.parse_args(argv)
    cases = {c.name: c for c in gr.all_cases()}
    if args.near_share:
        total = near = 0
        for name in [f"{m}-{p}-s{s}-mujoco-yield" for m in gr.MAPS for p in gr.PLANNERS for s in gr.SEEDS]:
            r = run(cases[name], None).rec["near"]
            total, near = total + len(r), near + sum(r)
            print(f"{name}: {sum(r)}/{len(r)} near ({sum(r) / max(len(r), 1):.1%})", flush=True)
        print(f"all: {near}/{total} near ({near / total:.1%})")
        return 0
    from sim.scene import DEFAULT_TIMESTEP

    arrays: dict[str, np.ndarray] = {"cases": np.array(CASES), "timestep": np.array(DEFAULT_TIMESTEP)}
    for name in CASES:
        rec = run(cases[name], max(args.ticks, LONGER.get(name, 0)))
        arrays.update(rec.arrays(name))
        print(f"{name}: {len(rec.rec['wheels'])} ticks, {sum(rec.rec['near'])} near", flush=True)
    np.savez_compressed(args.out, **arrays)
    print(f"wrote {args.out} ({args.out.stat().st_size / 1024:.0f} KB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
