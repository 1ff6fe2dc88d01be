"""Sweep files: the YAML schema (pydantic), its checks against the registries, and the loaded value.

A sweep file names a study and lists blocks; each block crosses scenarios (built-in names,
paths, generated families with floor seeds) with planners, seeds, dynamics, avoidance modes,
coordination modes and a grid of planner and trial parameters. Errors name the file and the
field (``blocks[1].planners[2]: ...``) in one line, like scenario errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from epso.errors import InputError, ParameterError
from epso.scenario.model import NAME_PATTERN, describe_validation_error, resolve_scenario_path

MAX_SEEDS = 100_000
MAX_TRIALS = 1_000_000
TRIAL_PARAMS = ("time_limit", "control_rate_hz", "stuck_time_s")
"""``trial.K`` keys a grid may set: the run_trial keyword arguments that change a result."""
PLAN_ONLY = "plan"
"""The ``dynamics`` value that plans only (no driving): the thesis' parameter studies are planning figures."""


class SweepError(InputError):
    """A sweep file that does not load or does not pass the checks."""


class _Strict(BaseModel):
    """Base model: unknown keys rejected, NaN and infinity rejected, values frozen."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class SeedRange(_Strict):
    """``{start: 0, count: 5}``: seeds start .. start + count - 1."""

    start: int = Field(default=0, ge=0, le=2**32 - 1)
    count: int = Field(ge=1, le=MAX_SEEDS)


class FamilyModel(_Strict):
    """Generated floors: ``epso.generate.generate(family, floor_seed, **params)`` per floor seed."""

    family: str
    floor_seeds: SeedRange
    params: dict[str, Any] = Field(default_factory=dict)

    @field_validator("floor_seeds", mode="before")
    @classmethod
    def _count_or_range(cls, v: Any) -> Any:
        """``floor_seeds: 5`` means ``{count: 5}``."""
        return {"count": v} if isinstance(v, int) and not isinstance(v, bool) else v


class BlockModel(_Strict):
    """One block of a sweep: a cross product of everything listed."""

    name: str = Field(pattern=NAME_PATTERN)
    description: str | None = None
    scenarios: list[str] = Field(default_factory=list)
    families: list[FamilyModel] = Field(default_factory=list)
    planners: list[str] = Field(min_length=1)
    optional_planners: list[str] = Field(default_factory=list)
    """Included only when registered (e.g. OMPL baselines on a machine without OMPL)."""
    seeds: SeedRange
    dynamics: list[str] = Field(default=["mujoco"], min_length=1)
    """Registered physics backends (mujoco, kinematic) or ``plan`` (plan only)."""
    avoidance: list[str] = Field(default=["yield"], min_length=1)
    coordination: list[Literal["none", "priority"]] = Field(default=["none"], min_length=1)
    params: dict[str, Any] = Field(default_factory=dict)
    """Fixed ``planner.K`` / ``trial.K`` values for every trial of the block."""
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    """Each key's values are crossed with every other key's."""
    cases: list[dict[str, Any]] = Field(default_factory=list)
    """Parameter sets taken as a whole (e.g. Table 4.3's c1/c2/w pairs), crossed with the grid."""
    record: Literal["none", "failures", "all"] = "none"
    runs: bool = True
    """Whether ``reproduce --runs N`` replaces this block's seed count."""

    @field_validator("seeds", mode="before")
    @classmethod
    def _count_or_range(cls, v: Any) -> Any:
        """``seeds: 5`` means ``{count: 5}``."""
        return {"count": v} if isinstance(v, int) and not isinstance(v, bool) else v


class SweepModel(_Strict):
    """The whole sweep file."""

    name: str = Field(pattern=NAME_PATTERN)
    description: str | None = None
    include: list[str] = Field(default_factory=list)
    """Other sweep files (relative to this one) whose blocks join this sweep."""
    blocks: list[BlockModel] = Field(default_factory=list)


@dataclass(frozen=True)
class Sweep:
    """A loaded, checked sweep: its name, its blocks (includes resolved), the source text."""

    name: str
    description: str | None
    blocks: tuple[BlockModel, ...]
    source: Path | None
    text: str
    skipped_planners: tuple[str, ...] = ()
    """Optional planners left out because they are not registered here."""

    def with_runs(self, runs: int) -> Sweep:
        """The same sweep with ``runs`` seeds (0 .. runs - 1) in every block that allows it."""
        blocks = tuple(
            b.model_copy(update={"seeds": SeedRange(start=0, count=runs)}) if b.runs else b for b in self.blocks
        )
        return Sweep(self.name, self.description, blocks, self.source, self.text, self.skipped_planners)


def merge_sweeps(base: Sweep, extra: Sweep) -> Sweep:
    """``base`` with ``extra``'s blocks appended (``reproduce --with-generated``)."""
    blocks = [*base.blocks, *extra.blocks]
    _check_unique_blocks(blocks, str(extra.source))
    skipped = tuple(dict.fromkeys([*base.skipped_planners, *extra.skipped_planners]))
    text = f"{base.text}\n# --- merged: {extra.source}\n{extra.text}"
    return Sweep(base.name, base.description, tuple(blocks), base.source, text, skipped)


def load_sweep(path: str | Path, _seen: tuple[Path, ...] = ()) -> Sweep:
    """Load and check a sweep file; SweepError (one line naming file and field) otherwise."""
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{where}: cannot read sweep file ({exc.__class__.__name__})") from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise SweepError(f"{where}: malformed YAML{at}: {getattr(exc, 'problem', None) or exc}") from None
    if not isinstance(raw, dict):
        raise SweepError(f"{where}: expected a mapping at the top level, got {type(raw).__name__}")
    try:
        model = SweepModel.model_validate(raw)
    except ValidationError as exc:
        raise SweepError(f"{where}: {describe_validation_error(exc)}") from None
    blocks, skipped = list(model.blocks), []
    for i, b in enumerate(blocks):
        skipped += _check_block(b, f"{where}: blocks[{i}]")
    for j, inc in enumerate(model.include):
        inc_path = (path.parent / inc).resolve()
        if inc_path in _seen or inc_path == path.resolve():
            raise SweepError(f"{where}: include[{j}]: includes itself ({inc})")
        if not inc_path.is_file():
            raise SweepError(f"{where}: include[{j}]: sweep file not found ({inc})")
        sub = load_sweep(inc_path, (*_seen, path.resolve()))
        blocks += sub.blocks
        skipped += sub.skipped_planners
    _check_unique_blocks(blocks, where)
    blocks = [b.model_copy(update={"planners": _with_optional(b)}) for b in blocks]
    return Sweep(model.name, model.description, tuple(blocks), path, text, tuple(dict.fromkeys(skipped)))


def _check_unique_blocks(blocks: list[BlockModel], where: str) -> None:
    """Block names must be unique across the sweep and its includes."""
    seen: set[str] = set()
    for i, b in enumerate(blocks):
        if b.name in seen:
            raise SweepError(f"{where}: blocks[{i}].name: duplicate block name (got {b.name!r})")
        seen.add(b.name)


def _with_optional(b: BlockModel) -> list[str]:
    """The block's planners plus its optional planners that are registered here."""
    known = set(registered_planners())
    return list(dict.fromkeys([*b.planners, *(p for p in b.optional_planners if p in known)]))


def _check_block(b: BlockModel, where: str) -> list[str]:
    """Registry and parameter checks pydantic cannot do; returns the optional planners skipped."""
    if not b.scenarios and not b.families:
        raise SweepError(f"{where}.scenarios: give at least one scenario or family")
    for i, s in enumerate(b.scenarios):
        try:
            resolve_scenario_path(s)
        except InputError as exc:
            raise SweepError(f"{where}.scenarios[{i}]: {exc}") from None
    _check_families(b, where)
    known = registered_planners()
    for i, p in enumerate(b.planners):
        if p not in known:
            raise SweepError(f"{where}.planners[{i}]: unknown planner {p!r} (registered: {', '.join(known)})")
    known_dynamics = (*backend_names(), PLAN_ONLY)
    for i, d in enumerate(b.dynamics):
        if d not in known_dynamics:
            raise SweepError(f"{where}.dynamics[{i}]: unknown dynamics {d!r} (known: {', '.join(known_dynamics)})")
    modes = avoidance_modes()
    for i, a in enumerate(b.avoidance):
        if a not in modes:
            raise SweepError(f"{where}.avoidance[{i}]: unknown avoidance mode {a!r} (known: {', '.join(modes)})")
    _check_params(b, where)
    return [p for p in b.optional_planners if p not in known]


def _check_families(b: BlockModel, where: str) -> None:
    """Generated families exist and their parameters are valid."""
    if not b.families:
        return
    names = family_names()
    for i, f in enumerate(b.families):
        if names is None:
            raise SweepError(f"{where}.families[{i}].family: generated floors need epso.generate (not installed)")
        if f.family not in names:
            raise SweepError(f"{where}.families[{i}].family: unknown family {f.family!r} (known: {', '.join(names)})")
        from epso.generate import make_config

        try:
            make_config(f.family, f.params)
        except ParameterError as exc:
            raise SweepError(f"{where}.families[{i}].params: {exc}") from None


def _check_params(b: BlockModel, where: str) -> None:
    """Every ``planner.K`` / ``trial.K`` in params, grid and cases is known and in range for each planner."""
    planners = [p for p in [*b.planners, *b.optional_planners] if p in registered_planners()]
    for key, value in b.params.items():
        check_param(key, value, f"{where}.params.{key}", planners)
    for key, values in b.grid.items():
        if not values:
            raise SweepError(f"{where}.grid.{key}: give at least one value")
        for i, value in enumerate(values):
            check_param(key, value, f"{where}.grid.{key}[{i}]", planners)
    for j, case in enumerate(b.cases):
        for key, value in case.items():
            check_param(key, value, f"{where}.cases[{j}].{key}", planners)


def check_param(key: str, value: Any, where: str, planners: list[str]) -> None:
    """One ``planner.K`` (valid for every planner of the block), ``realism.K`` (sim.realism: ``preset``,
    ``localisation`` or a realism parameter) or ``trial.K`` value; SweepError otherwise."""
    from epso.params import with_overrides
    from epso.planners import get_planner

    kind, _, name = key.partition(".")
    if kind == "planner" and name:
        for p in planners:
            try:
                with_overrides(get_planner(p).default_config(), {name: value})
            except ParameterError as exc:
                raise SweepError(f"{where}: planner {p}: {str(exc).partition(': ')[2]}") from None
    elif kind == "realism" and name:
        from sim.realism.config import check_realism_param

        try:
            check_realism_param(name, value)
        except ParameterError as exc:
            raise SweepError(f"{where}: {exc}") from None
    elif kind == "trial" and name in TRIAL_PARAMS:
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise SweepError(f"{where}: must be a positive number (got {value!r})")
    else:
        raise SweepError(f"{where}: unknown parameter (use planner.K, realism.K or trial.K with K in "
                         f"{', '.join(TRIAL_PARAMS)})")


def registered_planners() -> tuple[str, ...]:
    """Names in the planner registry (``planner_names()`` once the registry has it)."""
    from epso.planners import planner_names

    return tuple(planner_names())


def avoidance_modes() -> tuple[str, ...]:
    """Names of the registered avoidance modes."""
    from sim.avoidance import avoidance_names

    return tuple(avoidance_names())


def backend_names() -> tuple[str, ...]:
    """Names of the registered physics backends (the ``dynamics`` a trial can be driven with)."""
    from sim.backends import backend_names as names

    return tuple(names())


def family_names() -> tuple[str, ...] | None:
    """Generated scenario families, or None while epso.generate is not there."""
    try:
        from epso.generate import family_names as names
    except ImportError:
        return None
    return tuple(names())
