"""Cached kernels loaded without numba's whole start-up: a fresh trial skips about 0.5 s of CPU.

Before it reads a kernel from its cache, numba's ``FunctionCache.load_overload`` refreshes the CPU
target: it imports every lowering module numba has (``numba.np.arraymath`` probes BLAS by importing
scipy.linalg), installs their registries and rebuilds the typing tables, 0.45-0.6 s of a fresh
process. A cached kernel is machine code: loading it needs numba's runtime (NRT) and the modules its
environments name (numba imports those itself while unpickling), never the lowering or typing
tables. ``install`` makes a cache load do only that. A miss still compiles as before, and numba's
compiler refreshes the target itself first (``numba.core.compiler.CompilerBase``), so a process that
loads some kernels and compiles others gets both right. With a numba that lacks the internals used
here, nothing is patched (numba's own path runs).

``install`` runs from ``sim/__init__`` before numba is imported: it patches at once when numba is
already loaded, else when ``numba.core.caching`` is first imported (a one-shot import hook).
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import os
import sys
from typing import Any

CACHING = "numba.core.caching"
MARK = "_epso_light"
"""Set on the patched method, so a second install is a no-op."""


def _light_load(heavy: Any) -> Any:
    """``FunctionCache.load_overload`` with the target's refresh replaced by the runtime's start."""
    from numba.core.runtime import rtsys

    def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        """Load and rebuild the cached overload of ``sig`` (None on a miss: the dispatcher compiles)."""
        rtsys.initialize(target_context)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload.__doc__ = heavy.__doc__
    setattr(load_overload, MARK, True)
    return load_overload


def patch(caching: Any) -> bool:
    """Patch ``caching.FunctionCache`` (the numba.core.caching module); False when its internals differ."""
    cls = getattr(caching, "FunctionCache", None)
    heavy = getattr(cls, "load_overload", None)
    if heavy is None or getattr(heavy, MARK, False):
        return heavy is not None
    needed = ("_load_overload", "_guard_against_spurious_io_errors")
    try:
        from numba.core.runtime import rtsys
    except ImportError:
        return False
    if not all(hasattr(cls, n) for n in needed) or not hasattr(rtsys, "initialize"):
        return False
    cls.load_overload = _light_load(heavy)
    return True


class _ThenPatch(importlib.abc.Loader):
    """numba.core.caching's own loader, then ``patch`` on the executed module (other calls go to it)."""

    def __init__(self, loader: Any) -> None:
        self.loader = loader

    def create_module(self, spec: Any) -> Any:
        """As the wrapped loader does."""
        return self.loader.create_module(spec)

    def exec_module(self, module: Any) -> None:
        """Execute the module, then patch it."""
        self.loader.exec_module(module)
        patch(module)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.loader, name)


class _PatchOnImport(importlib.abc.MetaPathFinder):
    """Finds nothing itself: hands out numba.core.caching's normal spec with a loader that patches it."""

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> Any:
        """The spec of numba.core.caching, its loader wrapped (once: the hook then leaves sys.meta_path)."""
        if name != CACHING:
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.loader is not None and hasattr(spec.loader, "exec_module"):
            spec.loader = _ThenPatch(spec.loader)
        return spec


OFF = "EPSO_NUMBA_LIGHT_LOAD"
"""Set to 0 to keep numba's own cache load (a process that imports sim but wants numba untouched)."""


def install() -> None:
    """Light cache loads from now on (patched now if numba is loaded, else when it is imported);
    nothing when ``EPSO_NUMBA_LIGHT_LOAD=0``."""
    if os.environ.get(OFF, "1") == "0":
        return
    caching = sys.modules.get(CACHING)
    if caching is not None:
        patch(caching)
    elif not any(isinstance(f, _PatchOnImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _PatchOnImport())
