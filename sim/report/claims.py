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

    @model_validator(mode="after")
    def _one(self) -> Margin:
        """Exactly one kind of margin."""
        if (self.relative is None) == (self.absolute is None):
            raise ValueError("give exactly one of relative, absolute")
        return self

    def of(self, baseline_mean: float) -> float:
        """The margin in the metric's unit for a baseline mean."""
        return self.absolute if self.absolute is not None else self.relative * abs(baseline_mean)


class Claim(BaseModel):
    """One claim: candidate beats baseline on metric, per scenario/robot, beyond a margin."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    id: str
    candidate: str
    baseline: str
    metric: str
    better: Literal["lower", "higher"]
    per: tuple[Literal["scenario", "robot"], ...] = ("scenario", "robot")
    margin: Margin | None = None
    layers: tuple[Literal["planned", "kinematic", "physics"], ...] | None = None
    scenarios: tuple[str, ...] | None = None
    """Only these scenario labels (default: every scenario both planners ran)."""
    block: str | None = None
    """Only trials of this sweep block (default: every block)."""
    statement: str = ""
    """The claim in words, with where the thesis makes it."""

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
        """Two different planners; layers where the metric exists."""
        if self.candidate == self.baseline:
            raise ValueError("candidate and baseline are the same planner")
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
