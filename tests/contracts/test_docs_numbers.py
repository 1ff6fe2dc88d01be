"""Numbers in the docs come from the code: the scripts that write docs tables fail with ``--check``
when the page and the code disagree (the slower ones, scripts/studies/readings_study.py and
scripts/studies/thesis_calibration.py, have the same ``--check`` and are run by hand; docs/planners.md says so)."""

from __future__ import annotations

import importlib.util
import sys

import pytest

from epso.paths import ROOT


def _script(name: str):  # noqa: ANN202
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / "studies" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_table_4_2_in_the_docs_is_the_codes(tmp_path, monkeypatch) -> None:
    mod = _script("table_4_2")
    assert mod.main(["--check"]) == 0
    page = tmp_path / "planners.md"  # and a page that disagrees fails
    page.write_text(mod.DOC.read_text().replace("| 20 | 9/14/3 |", "| 20 | 9/14/4 |"))
    monkeypatch.setattr(mod, "DOC", page)
    assert mod.main(["--check"]) == 1
