"""``python -m biodyn`` runs the same command line as the ``biodyn`` script."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    env = os.environ | {"PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-m", "biodyn", *args], capture_output=True, text=True, env=env,
        timeout=120, check=False,
    )  # fmt: skip


def test_python_m_biodyn_is_the_cli(capsys):
    from biodyn import __version__
    from biodyn.cli import main

    r = _run("--version")
    assert r.returncode == 0, r.stderr
    assert __version__ in r.stdout
    # a usage error: the same one line and exit status 2 as the script's
    r = _run("modes", "no-such-model")
    assert r.returncode == 2
    assert r.stderr.splitlines()[-1].startswith("biodyn: error: ")
    assert main(["modes", "no-such-model"]) == 2
    assert capsys.readouterr().err.splitlines()[-1] == r.stderr.splitlines()[-1]
