"""The dependency versions a result depends on, and how the installed set compares with the lock.

Results move by ulps when mujoco, numpy, numba, scipy or ompl change, so every result JSON, plan
JSON, store row and report records them (``dependency_versions``), and ``reproduce`` says when
the installed set differs from ``requirements.lock`` (``lock_differences``). Read from package
metadata: nothing here imports mujoco (epso never does).
"""

from __future__ import annotations

import platform
import re
from functools import lru_cache
from importlib import metadata
from pathlib import Path

RESULT_DEPENDENCIES = ("mujoco", "numpy", "numba", "scipy", "ompl")
"""The packages whose versions change numbers in results (physics, arithmetic, kernels, planners)."""
LOCK_FILE = Path(__file__).resolve().parents[1] / "requirements.lock"
"""The lock beside the project's pyproject (present in a checkout; absent in a wheel install)."""
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)")


def installed_version(name: str) -> str | None:
    """The installed distribution's version, or None when it is not installed."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


@lru_cache(maxsize=1)
def dependency_versions() -> dict[str, str]:
    """{"python", "epso-sim", mujoco, numpy, numba, scipy, ompl}: this process's set ("absent" if missing)."""
    out = {"python": platform.python_version(), "epso-sim": installed_version("epso-sim") or "unknown"}
    for name in RESULT_DEPENDENCIES:
        out[name] = installed_version(name) or "absent"
    return out


def read_lock(path: Path = LOCK_FILE) -> dict[str, str]:
    """Pinned versions of a lock file (``name==version`` lines), names normalised to lower-case with '-'."""
    pins = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _PIN.match(line.strip())
        if m:
            pins[_normal(m.group(1))] = m.group(2)
    return pins


def lock_differences(path: Path = LOCK_FILE) -> list[str] | None:
    """``"numpy 2.4.6 (lock 2.4.5)"`` for each result dependency that differs from the lock; None without a lock."""
    if not path.is_file():
        return None
    pins = read_lock(path)
    current = dependency_versions()
    return [f"{name} {current[name]} (lock {pins[name]})" for name in RESULT_DEPENDENCIES
            if name in pins and current[name] != pins[name]]


def describe(versions: dict[str, str]) -> str:
    """One line naming a version set: ``mujoco 4.2.0, numpy 2.4.6, ...``."""
    return ", ".join(f"{k} {v}" for k, v in versions.items() if k != "epso-sim")


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()
