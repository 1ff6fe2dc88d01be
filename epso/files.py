"""Reading the user's YAML files: safe YAML only, and one wording for a file that does not read.

``read_yaml(path, error)`` and ``parse_yaml(text, where, error)`` are the one home of the
checks every file format shares (scenarios, sweeps, claims): the file reads as UTF-8, the text
is well-formed YAML (``where: malformed YAML at line L, column C: problem``) and, with
``mapping=True``, its top level is a mapping. ``error`` is the InputError subclass of the
format (ScenarioError, SweepError), so the CLI prints one line and exits 2. Imports pyyaml and
epso.errors only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from epso.errors import InputError


def read_text(path: str | Path, error: type[InputError] = InputError, what: str = "file") -> str:
    """The file's UTF-8 text; ``error`` naming the file when it cannot be read."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read {what} ({exc.__class__.__name__})") from None


def parse_yaml(text: str, where: str, error: type[InputError] = InputError, *, mapping: bool = True) -> Any:
    """Safe-load YAML ``text``; ``error`` at ``where`` for malformed YAML (or a top level that is not a mapping)."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(f"{where}: malformed YAML{at}: {problem}") from None
    if mapping and not isinstance(raw, dict):
        raise error(f"{where}: expected a mapping at the top level, got {type(raw).__name__}")
    return raw


def read_yaml(path: str | Path, error: type[InputError] = InputError, what: str = "file", *,
              mapping: bool = True) -> Any:
    """The file's YAML value (safe YAML), with ``error`` in the one wording when it does not read."""
    return parse_yaml(read_text(path, error, what), str(path), error, mapping=mapping)
