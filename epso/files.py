"""Reading the user's YAML files: safe YAML only, limits checked before the work, and one wording
for a file that does not read.

``read_yaml(path, error)``, ``read_text`` and ``parse_yaml(text, where, error)`` are the one home
of the checks every file format shares (scenarios, sweeps, claims): the path is a regular file
(a directory, a symlink loop, a missing file are named), at most 4 MiB, UTF-8 (UTF-16 is named);
the text is well-formed YAML (``where: malformed YAML at line L, column C: problem``) whose
aliases expand to at most a million values (PyYAML shares aliased nodes, so an "alias bomb" is
cheap to parse but explodes wherever the value is walked: the composed node graph is measured
before any Python value is built), with no string over 64 KB and, with ``max_items``, no
top-level list over its cap; with ``mapping=True`` its top level is a mapping. ``error`` is the
InputError subclass of the format (ScenarioError, SweepError), so the CLI prints one line and
exits 2. Imports pyyaml and epso.errors only.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import yaml

from epso.errors import InputError

MAX_FILE_BYTES = 4 * 1024 * 1024
"""Largest YAML file read: a 10,000-obstacle scenario in block style is about 1 MB, and 4 MiB
parses in about 2 s; a 50 MB file is refused before a byte of it is parsed."""
MAX_EXPANDED_NODES = 1_000_000
"""Most YAML nodes a document may expand to with its aliases resolved (10,000 obstacles are ~130k)."""
MAX_SCALAR_CHARS = 65_536
"""Longest single string value (a description, a name)."""

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_text(path: str | Path, error: type[InputError] = InputError, what: str = "file") -> str:
    """The UTF-8 text of ``path``; a missing file, a directory, a symlink loop, an oversized or
    non-UTF-8 file is one ``error`` naming it (checked before any byte is parsed)."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise error(f"{p}: {_why_unreadable(exc, what)}") from None
    if not p.is_file():
        kind = "a directory" if p.is_dir() else "not a regular file"
        raise error(f"{p}: is {kind}, expected a {what}")
    if st.st_size > MAX_FILE_BYTES:
        raise error(f"{p}: {what} is {st.st_size / 2**20:.1f} MiB, over the {MAX_FILE_BYTES // 2**20} MiB limit")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise error(f"{p}: {_why_unreadable(exc, what)}") from None
    return decode(data, str(p), error)


def decode(data: bytes, where: str, error: type[InputError] = InputError) -> str:
    """UTF-8 text (a UTF-8 byte-order mark is dropped); UTF-16/32 and other bytes are named."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")) or (len(data) > 1 and b"\x00" in data[:2]):
        raise error(f"{where}: file is UTF-16 or UTF-32 encoded; save it as UTF-8")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{where}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); "
                    "save it as UTF-8") from None


def _why_unreadable(exc: OSError, what: str) -> str:
    """A user's words for why a path cannot be read."""
    if exc.errno == errno.ENOENT:
        return f"{what} not found"
    if exc.errno == errno.ELOOP:
        return "symbolic link loop"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "cannot read (permission denied)"
    return f"cannot read ({os.strerror(exc.errno or 0) or exc.__class__.__name__})"


def parse_yaml(text: str, where: str, error: type[InputError] = InputError, *, mapping: bool = True,
               max_items: dict[str, int] | None = None) -> Any:
    """Safe-load one YAML document within the limits; ``max_items`` caps top-level list lengths
    (``{"obstacles": 10000}``) before any value is built; with ``mapping`` the top level must be a
    mapping. Malformed YAML names line and column."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_FILE_BYTES:
        raise error(f"{where}: YAML text over the {MAX_FILE_BYTES // 2**20} MiB limit")
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise error(f"{where}: empty file, expected a YAML mapping")
        _check_limits(node, where, error, max_items or {})
        raw = loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(f"{where}: malformed YAML{at}: {problem}") from None
    except RecursionError:
        raise error(f"{where}: YAML nested too deeply") from None
    finally:
        loader.dispose()
    if mapping and not isinstance(raw, dict):
        raise error(f"{where}: expected a mapping at the top level, got {type(raw).__name__}")
    return raw


def read_yaml(path: str | Path, error: type[InputError] = InputError, what: str = "file", *,
              mapping: bool = True) -> Any:
    """The file's YAML value (safe YAML, within the limits), with ``error`` in the one wording."""
    return parse_yaml(read_text(path, error, what), str(path), error, mapping=mapping)


def _check_limits(root: yaml.Node, where: str, error: type[InputError], max_items: dict[str, int]) -> None:
    """Expanded node count, scalar lengths and top-level list lengths, without building values."""
    if isinstance(root, yaml.MappingNode):
        for key, value in root.value:
            cap = max_items.get(key.value) if isinstance(key, yaml.ScalarNode) else None
            if cap is not None and isinstance(value, yaml.SequenceNode) and len(value.value) > cap:
                raise error(f"{where}: {key.value}: at most {cap} entries (got {len(value.value)})")
    sizes: dict[int, int] = {}
    if _expanded(root, sizes, set(), where, error) > MAX_EXPANDED_NODES:
        raise error(f"{where}: YAML aliases expand to over {MAX_EXPANDED_NODES:,} values (an alias bomb?); "
                    "write the values out or use fewer aliases")


def _expanded(node: yaml.Node, sizes: dict[int, int], active: set[int], where: str,
              error: type[InputError]) -> int:
    """Nodes under ``node`` with every alias expanded (memoised: shared nodes are counted once each)."""
    key = id(node)
    if key in sizes:
        return sizes[key]
    if isinstance(node, yaml.ScalarNode):
        if len(node.value) > MAX_SCALAR_CHARS:
            line = node.start_mark.line + 1 if node.start_mark else "?"
            raise error(f"{where}: line {line}: a {len(node.value):,}-character value, over the "
                        f"{MAX_SCALAR_CHARS:,}-character limit")
        sizes[key] = 1
        return 1
    if key in active:
        raise error(f"{where}: a YAML alias refers to itself (recursive anchor)")
    active.add(key)
    children = node.value if isinstance(node, yaml.SequenceNode) else [n for kv in node.value for n in kv]
    total = 1
    for child in children:
        total += _expanded(child, sizes, active, where, error)
        if total > MAX_EXPANDED_NODES:
            break
    active.discard(key)
    sizes[key] = total
    return total
