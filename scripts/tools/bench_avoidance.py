"""Time the avoidance stage on its recorded ticks (tests/data/*_ticks.npz): this tree against a baseline commit.

    python scripts/tools/bench_avoidance.py [--baseline REF] [--mode yield|thesis] [--calls 300]

The baseline's sim/avoidance package (and epso/geometry.py) are read from git at REF and imported
as a separate package in the same process, so both implementations step the very same inputs:
µs per ``step()`` call, the median over ticks of each tick's median, split by robot count and by
cheap-path ticks (nothing near) versus interacting ones. Also checks both return the same numbers.
"""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "helpers"))


def load_baseline(ref: str, where: Path) -> Any:
    """The sim.avoidance package as it was at ``ref``, importable as ``old_avoidance``."""
    pkg = where / "old_avoidance"
    pkg.mkdir()
    names = subprocess.run(["git", "-C", str(ROOT), "ls-tree", "--name-only", f"{ref}:sim/avoidance"],
                           capture_output=True, text=True, check=True).stdout.split()
    files = {n: f"sim/avoidance/{n}" for n in names if n.endswith(".py")}
    files["old_geometry.py"] = "epso/geometry.py"
    for name, path in files.items():
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{ref}:{path}"], capture_output=True, text=True,
                             check=True).stdout
        src = src.replace("sim.avoidance", "old_avoidance").replace("epso.geometry", "old_avoidance.old_geometry")
        (pkg / name).write_text(src)
    sys.path.insert(0, str(where))
    return importlib.import_module("old_avoidance")


def per_call_us(mode: Any, args: tuple, calls: int, rng: dict | None) -> float:
    """Median µs of one ``mode.step(*args)`` (5 batches of ``calls``)."""
    best = []
    for _ in range(5):
        if rng is not None:
            mode.rng.bit_generator.state = rng
        t0 = time.perf_counter()
        for _ in range(calls):
            mode.step(*args)
        best.append((time.perf_counter() - t0) / calls * 1e6)
    return float(np.median(best))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="HEAD", help="git ref of the implementation to compare with")
    ap.add_argument("--mode", default="yield", choices=["yield", "thesis"])
    ap.add_argument("--calls", type=int, default=300)
    args = ap.parse_args(argv)
    import avoidance_ticks as at

    with tempfile.TemporaryDirectory() as tmp:
        old = load_baseline(args.baseline, Path(tmp))
        z = at.load(args.mode)
        olds: dict[int, Any] = {}
        groups: dict[tuple[int, bool], list[tuple[float, float]]] = {}
        for new_mode, t in at.ticks(args.mode):
            case = int(z["tick_case"][t.index])
            if case not in olds:
                m = new_mode
                olds[case] = old.make_avoidance(old.AvoidanceParams(**vars(m.params)), old.RayGeometry(
                    m.rays.angles, m.rays.sectors, m.rays.mount_radius), np.random.default_rng(0))
                b, c = z["box_start"], z["circle_start"]
                olds[case].attach(z["boxes"][b[case]:b[case + 1]], z["circles"][c[case]:c[case + 1]], 1.0)
            om = olds[case]
            st = old.AvoidanceState(**{f: getattr(t.args[0], f) for f in at.STATE_FIELDS
                                       if f in old.AvoidanceState.__dataclass_fields__})
            old_args = (st, *t.args[1:])
            for mm in (new_mode, om):
                if t.rng is not None:
                    mm.rng.bit_generator.state = t.rng
            a, b_ = new_mode.step(*t.args), om.step(*old_args)
            assert np.allclose(a[0], b_[0], atol=1e-12) and np.allclose(a[1], b_[1], atol=1e-12), t.case
            key = (len(t.v_out), t.cheap)
            groups.setdefault(key, []).append((per_call_us(om, old_args, args.calls, t.rng),
                                               per_call_us(new_mode, t.args, args.calls, t.rng)))
    print(f"{args.mode} step(), µs per call (median over ticks), baseline {args.baseline} vs this tree")
    for (robots, cheap), vals in sorted(groups.items()):
        o, n = np.median([v[0] for v in vals]), np.median([v[1] for v in vals])
        print(f"  {robots:2d} robots, {'cheap      ' if cheap else 'interacting'}: {len(vals):3d} ticks  "
              f"before {o:7.1f}  after {n:6.1f}  ({o / n:5.1f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
