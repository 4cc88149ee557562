"""The API reference builds from the docstrings with warnings as errors (mkdocs --strict)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_mkdocs_build_strict(tmp_path):
    if shutil.which("mkdocs") is None and not _has_module("mkdocs"):
        pytest.fail("mkdocs is not installed: pip install '.[docs]' (.ci/run does)")
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
         "-d", str(tmp_path / "site")],
        capture_output=True, text=True, timeout=300, check=False, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    page = (tmp_path / "site" / "api" / "models" / "index.html").read_text(encoding="utf-8")
    # the docstrings made it in (not just the headings)
    assert "A copy with some values changed by name" in page
    exposure = (tmp_path / "site" / "api" / "exposure" / "index.html").read_text(encoding="utf-8")
    assert "frequency_weighting" in exposure and "vibration dose value" in exposure.lower()
    figures = (tmp_path / "site" / "api" / "figures" / "index.html").read_text(encoding="utf-8")
    assert "plot_power_stacked" in figures and "percent of the gait cycle" in figures


def _has_module(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None
