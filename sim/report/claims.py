"""The claim file schema (``models/claims/*.yaml``): claims as data, validated with pydantic.

A claim file is a YAML list. Each claim says the candidate planner beats the baseline on one
metric (lower or higher is better), tested per scenario and/or robot, with an equivalence
margin under which a difference is called trivial. Bad files raise InputError naming the
file, the claim's index and the field.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from epso.errors import InputError
from epso.files import read_yaml
from sim.report.metrics import BY_NAME, LAYERS


class Margin(BaseModel):
    """Equivalence margin: a difference smaller than this is 'trivial'. Exactly one of the two."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    relative: float | None = Field(default=None, ge=0, le=1)
    absolute: float | None = Field(default=None, ge=0)
    reason: str = ""
    """Why the margin has this size (the smallest difference that matters, and to whom)."""

    @model_validator(mode="after")
    def _one(self) -> Margin:
        """Exactly one kind of margin."""
        if (self.relative is None) == (self.absolute is None):
            raise ValueError("give exactly one of relative, absolute")
        return self

    def of(self, baseline_mean: float) -> float:
        """The margin in the metric's unit for a baseline mean."""
        return self.absolute if self.absolute is not None else self.relative * abs(baseline_mean)


DESIGNS = ("shared", "independent")
"""How epso's waypoints relate to mpso's: the same swarm (``shared``) or its own (``independent``)."""


class ByConstruction(BaseModel):
    """Where geometry decides a claim's outcome: the designs it applies to and the reason."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    designs: tuple[Literal["shared", "independent"], ...] = Field(min_length=1)
    reason: str = Field(min_length=1)


class Claim(BaseModel):
    """One claim: candidate beats baseline on metric, per scenario/robot, beyond a margin."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    id: str
    kind: Literal["compare", "trend", "setting", "safety"] = "compare"
    """compare: candidate vs baseline planner; trend: one planner's metric against a swept parameter;
    setting: one planner under two parameter settings; safety: no contact of the metric's kind at all."""
    candidate: str
    baseline: str = ""
    metric: str
    better: Literal["lower", "higher"] = "lower"
    per: tuple[Literal["scenario", "robot"], ...] = ("scenario", "robot")
    margin: Margin | None = None
    layers: tuple[Literal["planned", "kinematic", "physics"], ...] | None = None
    scenarios: tuple[str, ...] | None = None
    """Only these scenario labels (default: every scenario both planners ran)."""
    block: str | None = None
    """Only trials of this sweep block (default: every block)."""
    statement: str = ""
    """The claim in words, with where the thesis makes it."""
    quote: str = ""
    """The thesis' own sentence the claim tests, verbatim."""
    by_construction: ByConstruction | None = None
    """Designs under which the outcome follows from geometry: verdict ``by construction``, not ``holds``."""
    parameter: str | None = None
    """trend: the swept ``planner.K`` parameter."""
    expect: Literal["increasing", "decreasing", "flat"] | None = None
    """trend: the metric's change over the parameter's range (flat: within ± the margin)."""
    values: tuple[float, ...] | None = None
    """trend: only these parameter values (e.g. Table 4.2's 100 and 200 points)."""
    where: dict[str, float | bool | str] = Field(default_factory=dict)
    """trend / setting: only cells whose parameters include these (e.g. ``planner.c1_start: 2.0``)."""
    candidate_params: dict[str, float | bool | str] | None = None
    baseline_params: dict[str, float | bool | str] | None = None
    """setting: the parameters of the candidate's and the baseline's cells (both of planner ``candidate``)."""
    max_rate: float = Field(default=0.2, gt=0, le=1)
    """safety: holds when no contact is seen and the 95 % upper bound of the contact rate is under this."""

    @field_validator("id")
    @classmethod
    def _id(cls, v: str) -> str:
        """Ids are slugs, like scenario and sweep names."""
        if not re.fullmatch(r"[a-z0-9][a-z0-9-]*", v):
            raise ValueError(f"must match [a-z0-9-]+ (got {v!r})")
        return v

    @field_validator("metric")
    @classmethod
    def _metric(cls, v: str) -> str:
        """The metric is one the report knows."""
        if v not in BY_NAME:
            raise ValueError(f"unknown metric {v!r} (known: {', '.join(BY_NAME)})")
        return v

    @model_validator(mode="after")
    def _check(self) -> Claim:
        """Two different planners (compare); what each kind needs; layers where the metric exists."""
        if self.kind == "compare" and (not self.baseline or self.candidate == self.baseline):
            raise ValueError("candidate and baseline are the same planner" if self.baseline else
                             "baseline: a compare claim needs a baseline planner")
        if self.kind == "trend" and (self.parameter is None or self.expect is None):
            raise ValueError("a trend claim needs parameter and expect")
        if self.kind == "setting" and (self.candidate_params is None or self.baseline_params is None):
            raise ValueError("a setting claim needs candidate_params and baseline_params")
        if self.kind == "safety" and self.metric not in ("robot_contacts", "shelf_contacts"):
            raise ValueError("a safety claim's metric is robot_contacts or shelf_contacts")
        bad = set(self.layers or ()) - set(BY_NAME[self.metric].layers())
        if bad:
            raise ValueError(f"layers: {self.metric} does not exist in {sorted(bad)}")
        return self

    def margin_of(self, baseline_mean: float) -> float:
        """This claim's margin, or the metric's default margin, in the metric's unit."""
        m = self.margin
        if m is None:
            met = BY_NAME[self.metric]
            m = Margin(relative=met.margin_relative) if met.margin_relative is not None \
                else Margin(absolute=met.margin_absolute)
        return m.of(baseline_mean)

    def in_layers(self) -> tuple[str, ...]:
        """The layers this claim is tested in (in LAYERS order)."""
        want = self.layers or BY_NAME[self.metric].layers()
        return tuple(x for x in LAYERS if x in want)


def load_claims(path: str | Path) -> tuple[Claim, ...]:
    """Validated claims of a claim file; InputError ``file: [i].field: what`` on a bad one."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such claim file")
    data = read_yaml(p, InputError, "claim file", mapping=False)
    if not isinstance(data, list) or not data:
        raise InputError(f"{p}: top level: expected a non-empty list of claims")
    claims = []
    for i, item in enumerate(data):
        try:
            claims.append(Claim.model_validate(item))
        except ValidationError as e:
            err = e.errors()[0]
            loc = ".".join(str(x) for x in err["loc"])
            field = f"[{i}].{loc}" if loc else f"[{i}]"
            raise InputError(f"{p}: {field}: {err['msg']}") from None
    ids = [c.id for c in claims]
    dup = sorted({x for x in ids if ids.count(x) > 1})
    if dup:
        raise InputError(f"{p}: id: duplicate claim ids {dup}")
    return tuple(claims)
