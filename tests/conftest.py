"""Shared pytest setup: the tests' helper modules on the path, headless rendering and the golden switches."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

HELPERS = Path(__file__).resolve().parent / "helpers"
"""Modules the tests share (golden_results, cliutil, sweeputil, report_store, avoidance_ticks): imported by name."""
if str(HELPERS) not in sys.path:
    sys.path.insert(0, str(HELPERS))

# MuJoCo picks its GL backend when it is first imported: choose EGL before any test imports it.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--update-goldens",
        action="store_true",
        default=False,
        help="rewrite the reference images in tests/golden/ from the current renders",
    )
    parser.addoption(
        "--exact-goldens",
        action="store_true",
        default=False,
        help="result goldens must be byte-identical (for refactors that promise it); also EPSO_EXACT_GOLDENS=1",
    )


@pytest.fixture
def update_goldens(request: pytest.FixtureRequest) -> bool:
    """True when the run was asked to rewrite golden images (never done otherwise)."""
    return bool(request.config.getoption("--update-goldens"))


@pytest.fixture
def exact_goldens(request: pytest.FixtureRequest) -> bool:
    """True when result goldens must match byte for byte (--exact-goldens or EPSO_EXACT_GOLDENS=1)."""
    return bool(request.config.getoption("--exact-goldens")) or os.environ.get("EPSO_EXACT_GOLDENS") == "1"
