"""Where the project's shipped data (robot model, scenarios, sweeps, claims, thesis reference) lives,
and the one way an output file reaches its path (``atomic_output``: partial file, fsync, rename)."""

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = ROOT / "models"
SCENARIOS_DIR = MODELS_DIR / "scenarios"
SWEEPS_DIR = MODELS_DIR / "sweeps"
CLAIMS_DIR = MODELS_DIR / "claims"
REFERENCE_DIR = ROOT / "reference"
THESIS_RESULTS = REFERENCE_DIR / "thesis-results.yaml"


@contextlib.contextmanager
def atomic_output(path: str | Path) -> Iterator[Path]:
    """Yield a hidden ``.NAME.partial`` beside ``path`` to write; on success fsync it and rename it to
    ``path``, on any error (a full disk included) delete it: ``path`` is whole or untouched."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.name}.partial")
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)  # the bytes are on the disk (or the error is raised here) before the rename
        finally:
            os.close(fd)
        os.replace(tmp, final)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
