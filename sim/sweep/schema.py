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

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from epso.errors import InputError, ParameterError
from epso.files import parse_yaml, read_text
from epso.registry import Registry, unknown_name
from epso.scenario.model import NAME_PATTERN, describe_validation_error, resolve_scenario_path

MAX_SEEDS = 100_000
MAX_TRIALS = 1_000_000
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
    text = read_text(path, SweepError, "sweep file")
    raw = parse_yaml(text, where, SweepError)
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
    from epso.planners import PLANNERS

    return list(dict.fromkeys([*b.planners, *(p for p in b.optional_planners if p in PLANNERS)]))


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
    from epso.planners import PLANNERS
    from sim.avoidance import MODES
    from sim.backends import BACKENDS

    for i, p in enumerate(b.planners):
        _known(PLANNERS, p, f"{where}.planners[{i}]")
    for i, d in enumerate(b.dynamics):
        if d != PLAN_ONLY and d not in BACKENDS:
            raise SweepError(str(unknown_name(f"{where}.dynamics[{i}]", d, (*BACKENDS.names(), PLAN_ONLY))))
    for i, a in enumerate(b.avoidance):
        _known(MODES, a, f"{where}.avoidance[{i}]")
    _check_params(b, where)
    return [p for p in b.optional_planners if p not in PLANNERS]


def _check_families(b: BlockModel, where: str) -> None:
    """Generated families exist and their parameters are valid."""
    if not b.families:
        return
    from epso.generate import FAMILIES, make_config

    for i, f in enumerate(b.families):
        _known(FAMILIES, f.family, f"{where}.families[{i}].family")
        try:
            make_config(f.family, f.params)
        except ParameterError as exc:
            raise SweepError(f"{where}.families[{i}].params: {exc}") from None


def _check_params(b: BlockModel, where: str) -> None:
    """Every ``planner.K`` / ``trial.K`` in params, grid and cases is known and in range for each planner."""
    from epso.planners import PLANNERS

    planners = [p for p in [*b.planners, *b.optional_planners] if p in PLANNERS]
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
    else:  # trial.K (or a key of neither kind, which the trial side refuses with the list of K)
        from sim.trial.settings import check_trial_param

        try:
            check_trial_param(name if kind == "trial" else key, value, where)
        except ParameterError as exc:
            raise SweepError(str(exc)) from None


def _known(registry: Registry, name: str, where: str) -> None:
    """SweepError in the registry's one wording when ``name`` is not registered."""
    try:
        registry.check(name, where)
    except ParameterError as exc:
        raise SweepError(str(exc)) from None
