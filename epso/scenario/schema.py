"""The scenario YAML schema (pydantic models) and how its validation errors are worded.

Kept apart from epso.scenario.model, which turns a validated model into the immutable Scenario
value and checks its geometry. Imports only pydantic.
"""

from __future__ import annotations

import reprlib
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

MAX_WORLD_M = 500.0
"""Largest world side accepted: keeps a 0.1 m raster (and its distance field) in memory."""
MAX_OBSTACLES = 10_000
MAX_ROBOTS = 1000
"""Largest fleet accepted (MAPF benchmarks run hundreds; memory grows linearly with it)."""
NAME_PATTERN = r"^[a-z0-9][a-z0-9-]*$"

Vec2 = tuple[float, float]


class _Strict(BaseModel):
    """Base model: unknown keys rejected, NaN and infinity rejected, values frozen.

    ``defer_build``: a model's validator is built when first used, so loading a scenario builds
    ScenarioModel's alone (the nested models go into its schema) instead of one per class at import."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True, defer_build=True)


class WorldModel(_Strict):
    width: float = Field(gt=0, le=MAX_WORLD_M)
    height: float = Field(gt=0, le=MAX_WORLD_M)
    walls: bool = True
    wall_thickness: float = Field(default=1.0, gt=0, le=10.0)


class BoxModel(_Strict):
    kind: Literal["box"]
    name: str | None = None
    min: Vec2
    max: Vec2
    height: float = Field(default=2.0, gt=0, le=50.0)


class CircleModel(_Strict):
    kind: Literal["circle"]
    name: str | None = None
    center: Vec2
    radius: float = Field(gt=0, le=MAX_WORLD_M)
    height: float = Field(default=2.0, gt=0, le=50.0)


class RobotEntryModel(_Strict):
    name: str = Field(pattern=NAME_PATTERN, max_length=32)
    start: Vec2
    goal: Vec2
    heading_deg: float | None = None


class RobotConfigModel(_Strict):
    """Overrides of the robot model; defaults describe the warehouse AMR of models/diffdrive.xml."""

    radius: float = Field(default=0.35, ge=0.15, le=2.0)  # smaller robots tip in MuJoCo
    wheel_radius: float = Field(default=0.1, gt=0.01, le=0.5)
    track: float = Field(default=0.5, ge=0.2, le=3.0)  # narrower tips in turns
    mass: float = Field(default=40.0, gt=0.1, le=2000.0)
    cruise_speed: float = Field(default=1.0, gt=0, le=5.0)
    max_speed: float = Field(default=1.5, gt=0, le=10.0)
    rays_per_sector: int = Field(default=5, ge=1, le=64)
    sectors: int = Field(default=3, ge=1, le=12)
    sector_deg: float = Field(default=60.0, gt=0, le=120.0)
    ray_range: float = Field(default=5.0, gt=0.1, le=100.0)


class ActorModel(_Strict):
    """One person, forklift or custom actor (epso.scenario.actors)."""

    name: str = Field(pattern=NAME_PATTERN, max_length=32)
    kind: Literal["person", "forklift", "custom"] = "person"
    path: list[Vec2] = Field(min_length=1, max_length=256)
    behaviour: Literal["waypoints", "social-force", "orca"] = "waypoints"
    loop: bool = True
    pause_s: float = Field(default=0.0, ge=0, le=3600.0)
    speed: float | None = Field(default=None, gt=0, le=10.0)
    radius: float | None = Field(default=None, gt=0, le=5.0)
    size: Vec2 | None = None

    @model_validator(mode="after")
    def _custom_has_a_body(self) -> ActorModel:
        """A custom actor brings its own speed and size (a person or forklift has defaults)."""
        if self.kind == "custom" and (self.speed is None or (self.radius is None and self.size is None)):
            raise ValueError("a custom actor needs speed and radius or size")
        if self.size is not None and not (self.size[0] > 0 and self.size[1] > 0):
            raise ValueError("size: length and width must be positive")
        return self


class ScenarioModel(_Strict):
    name: str = Field(pattern=NAME_PATTERN, max_length=64)
    description: str | None = Field(default=None, max_length=10_000)
    world: WorldModel
    # default=[] / {} rather than default_factory=list / dict: pydantic copies mutable defaults per
    # instance, and a factory makes it inspect the builtin's signature (~3 ms of every start-up)
    obstacles: list[Annotated[BoxModel | CircleModel, Field(discriminator="kind")]] = Field(
        default=[], max_length=MAX_OBSTACLES
    )
    robots: list[RobotEntryModel] = Field(min_length=1, max_length=MAX_ROBOTS)
    robot: RobotConfigModel = Field(default_factory=RobotConfigModel)
    planner: dict[str, float | int | str | bool | list[float]] = Field(default={})
    realism: dict[str, float | int | str | bool] = Field(default={})
    actors: list[ActorModel] = Field(default=[], max_length=64)


def describe_validation_error(exc: ValidationError) -> str:
    """The first pydantic error as 'field.path: message (got value)', plus a count of the rest.

    An unknown key is named first (a typo ``robotz:`` also makes ``robots`` missing, and the typo
    is the news). Public so every pydantic-validated file (scenarios, sweep files) words its errors alike."""
    lines = validation_problems(exc)
    more = f" (and {len(lines) - 1} more problem(s))" if len(lines) > 1 else ""
    return f"{lines[0]}{more}"


def validation_problems(exc: ValidationError) -> list[str]:
    """Every pydantic error as 'field.path: message (got value)', unknown keys first."""
    errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
    lines = []
    for e in errors:
        msg = "unknown key" if e["type"] == "extra_forbidden" else e["msg"]
        got_text = "" if e["type"] == "missing" else f" (got {_short(e.get('input'))})"
        lines.append(f"{_format_loc(e['loc'])}: {msg}{got_text}")
    return lines


def _format_loc(loc: tuple[Any, ...]) -> str:
    """('robots', 1, 'start') -> 'robots[1].start'; drops pydantic's union-tag segments."""
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
        elif i > 0 and isinstance(loc[i - 1], int) and part in ("box", "circle"):
            continue
        else:
            out += f".{part}" if out else str(part)
    return out or "<top level>"


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother = 3, 4, 4, 50, 50


def _short(value: Any) -> str:
    """A bounded repr: a huge or deeply nested value costs the same as a small one."""
    text = _REPR.repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
