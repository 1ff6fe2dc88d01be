"""The one registry every extensible kind uses: planners, families, avoidance, backends, ...

A ``Registry`` maps names to objects (classes, factories) in registration order. Entries may be
lazy, ``"package.module:attr"`` strings imported on first ``get`` (as Gymnasium's
``register(id, entry_point=...)``), so listing names never imports heavy optional code. One
wording for every unknown name: ``<kind>: must be one of a, b, c (got 'x')``. Imports only
epso.errors.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Generic, TypeVar

from epso.errors import ParameterError

T = TypeVar("T")


class Registry(Generic[T]):
    """Named entries of one kind; ``kind`` names it in errors (``planner``, ``avoidance``)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._entries: dict[str, T | str] = {}

    def register(self, name: str, entry: T | str | None = None) -> Any:
        """Add ``entry`` under ``name`` (or, with no entry, return a decorator that adds it).

        A name taken by a different entry is refused (ValueError): two modules claiming one
        name is a programming error, not a user's. A lazy entry is replaced by the object it names
        when that object's module registers it on import.
        """
        if entry is None:
            def add(obj: T) -> T:
                self.register(name, obj)
                return obj

            return add
        old = self._entries.get(name)
        if old is not None and old is not entry and not _names(old, entry):
            raise ValueError(f"{self.kind} {name!r} is already registered ({_describe(old)})")
        self._entries[name] = entry
        return entry

    def remove(self, name: str) -> None:
        """Take ``name`` out again (a plugin registered for a while: a notebook, a test module)."""
        self._entries.pop(self.check(name))

    def names(self) -> tuple[str, ...]:
        """Registered names, in registration order (lazy entries are not imported)."""
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __getitem__(self, name: str) -> T:
        return self.get(name)

    def check(self, name: str, where: str | None = None) -> str:
        """``name`` if registered, else ParameterError with the one wording (``where`` replaces the kind
        at the front: a file's field, ``blocks[0].planners[1]``, or a flag, ``--executor``)."""
        if name not in self._entries:
            raise unknown_name(where or self.kind, name, self._entries)
        return name

    def get(self, name: str) -> T:
        """The entry called ``name`` (a lazy one is imported now and cached)."""
        entry = self._entries[self.check(name)]
        if isinstance(entry, str):
            entry = _load(entry)
            self._entries[name] = entry
        return entry

    def items(self) -> list[tuple[str, T]]:
        """(name, entry) pairs with every lazy entry loaded."""
        return [(name, self.get(name)) for name in self._entries]


def unknown_name(where: str, name: object, choices: Iterable[str]) -> ParameterError:
    """The one wording of a name that is not among ``choices``: ``where: must be one of a, b (got 'x')``."""
    return ParameterError(f"{where}: must be one of {', '.join(choices)} (got {name!r})")


def _load(entry_point: str) -> Any:
    """Import ``"package.module:attr"`` (``"package.module:"``, no attribute: the module itself)."""
    module, _, attr = entry_point.partition(":")
    obj: Any = importlib.import_module(module)
    for part in attr.split(".") if attr else ():
        obj = getattr(obj, part)
    return obj


def _names(lazy: Any, obj: Any) -> bool:
    """True when ``lazy`` is the ``"module:attr"`` entry point of ``obj`` (the module registering what it named)."""
    where = f"{getattr(obj, '__module__', '')}:{getattr(obj, '__qualname__', '')}"
    return isinstance(lazy, str) and lazy == where


def _describe(entry: Any) -> str:
    return entry if isinstance(entry, str) else getattr(entry, "__qualname__", repr(entry))


Factory = Callable[..., Any]
"""The usual entry type: a class or a function building one thing."""
