"""Expansion of a sweep into trials, each with a stable key.

A trial's spec is the results-store contract's JSON object; its key is the sha256 of the
canonical JSON of the spec, the scenario file's text hash and the project version, so the
same trial gets the same key on any machine and a changed scenario file or release gets new
keys. Order is deterministic: block, scenario, planner, parameters, avoidance, coordination,
seed, dynamics (innermost, so trials that share a plan are adjacent and run as one group).
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from epso import __version__
from epso.scenario.model import builtin_scenarios, resolve_scenario_path
from sim.sweep.schema import MAX_TRIALS, BlockModel, Sweep, SweepError


@dataclass(frozen=True)
class Trial:
    """One trial to run: its key, its spec (store contract), what a worker needs to rebuild it."""

    key: str
    spec: Mapping[str, Any]
    scenario_text: str | None
    """The scenario file's YAML for path scenarios (shipped to remote workers); None otherwise."""
    record: str = "none"
    """The block's record mode: none, failures or all."""

    @property
    def plan_group(self) -> str:
        """Trials with the same plan group share one plan (they differ only in dynamics, trial.K or realism.K)."""
        spec = {k: v for k, v in self.spec.items() if k not in ("dynamics", "record")}
        spec["params"] = {k: v for k, v in spec["params"].items() if not k.startswith(("trial.", "realism."))}
        return canonical_json(spec)

    def label(self) -> str:
        """Short human description (dry runs, progress)."""
        s = self.spec
        where = s["scenario"] or f"{s['family']}#{s['floor_seed']}"
        params = " ".join(f"{k}={v}" for k, v in s["params"].items())
        text = f"{s['block']}: {where} {s['planner']} seed={s['seed']} {s['dynamics']} {s['avoidance']} {params}"
        return text.rstrip()


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no spaces: the form keys are hashed from."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def trial_key(spec: Mapping[str, Any], scenario_sha256: str | None, version: str = __version__) -> str:
    """sha256 of the spec, the scenario text's hash and the project version."""
    material = canonical_json({"spec": spec, "scenario_sha256": scenario_sha256, "version": version})
    return hashlib.sha256(material.encode("utf-8")).hexdigest()


def expand(sweep: Sweep) -> list[Trial]:
    """All trials of the sweep in run order; SweepError when a key repeats or there are too many."""
    trials: list[Trial] = []
    seen: dict[str, str] = {}
    for block in sweep.blocks:
        for t in _block_trials(block):
            if t.key in seen:
                raise SweepError(f"{sweep.source}: blocks: the same trial twice in block {t.spec['block']!r} "
                                 f"({t.label()}); remove the repeated value")
            seen[t.key] = t.spec["block"]
            trials.append(t)
            if len(trials) > MAX_TRIALS:
                raise SweepError(f"{sweep.source}: blocks: more than {MAX_TRIALS} trials")
    return trials


def _block_trials(b: BlockModel) -> Iterator[Trial]:
    """Every trial of one block, in run order."""
    for where in _floors(b):
        for planner in b.planners:
            for params in param_sets(b):
                combos = itertools.product(b.avoidance, b.coordination, _seeds(b), b.dynamics)
                for avoidance, coordination, seed, dynamics in combos:
                    spec = {
                        **where["spec"],
                        "planner": planner,
                        "seed": seed,
                        "dynamics": dynamics,
                        "avoidance": avoidance,
                        "coordination": coordination,
                        "params": params,
                        "record": b.record != "none",
                        "block": b.name,
                    }
                    key = trial_key(spec, where["sha"])
                    yield Trial(key, spec, where["text"], b.record)


def _seeds(b: BlockModel) -> range:
    """The block's planner seeds."""
    return range(b.seeds.start, b.seeds.start + b.seeds.count)


def _floors(b: BlockModel) -> list[dict[str, Any]]:
    """Each scenario or generated floor of a block: its spec part, text hash and shipped text."""
    out = []
    for name in b.scenarios:
        path = resolve_scenario_path(name)
        raw = path.read_bytes()
        builtin = builtin_scenarios().get(name) == path
        spec = {"scenario": name, "family": None, "family_params": {}, "floor_seed": None}
        out.append({"spec": spec, "sha": hashlib.sha256(raw).hexdigest(),
                    "text": None if builtin else raw.decode("utf-8")})
    for f in b.families:
        for seed in range(f.floor_seeds.start, f.floor_seeds.start + f.floor_seeds.count):
            spec = {"scenario": None, "family": f.family, "family_params": dict(f.params), "floor_seed": seed}
            out.append({"spec": spec, "sha": None, "text": None})
    return out


def param_sets(b: BlockModel) -> list[dict[str, Any]]:
    """Fixed params, then each case, then the grid's cross product: one dict per combination."""
    keys = list(b.grid)
    grid = [dict(zip(keys, values, strict=True)) for values in itertools.product(*(b.grid[k] for k in keys))]
    cases = [dict(c) for c in b.cases] or [{}]
    return [{**b.params, **case, **g} for case in cases for g in grid]


def group_trials(trials: Sequence[Trial]) -> list[list[Trial]]:
    """Adjacent trials sharing a plan, as groups (one executor task each)."""
    groups: list[list[Trial]] = []
    for t in trials:
        if groups and groups[-1][0].plan_group == t.plan_group:
            groups[-1].append(t)
        else:
            groups.append([t])
    return groups
