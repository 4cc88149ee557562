"""``tools/tune_fas7_sets.py --alpha-only``: the trade-off candidates of the claims catalogue.

docs/models/fas7_claims.md, "Conflicts and trade-offs": the candidates are the shipped alpha
projected against the shipped beta, which stays as it is. The projection itself takes minutes
and is not run here; with no step the tool must hand back the shipped alpha (its values in
``fas7.toml``) and name, on stderr, the constraints the shipped alpha violates among those kept:
the orderings against beta when only the documented command's other drops are given.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

import biodyn

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    spec = importlib.util.spec_from_file_location(
        "tune_fas7_sets_alpha_only", ROOT / "tools" / "tune_fas7_sets.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # as test_tune_fas7_sets.py: the tool's classes need a module
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.modules.pop(spec.name, None)
    return mod


def test_alpha_only_without_steps_is_the_shipped_alpha_against_the_shipped_beta(
    monkeypatch, capsys
):
    tool = _tool()
    model = biodyn.models.fas7()
    # the "orderings" candidate's drops: the orderings against beta stay in
    monkeypatch.setattr(tool, "DROPPED", ["alpha: k_a x1.5", "alpha > beta", "alpha: substitution"])
    seen = []
    real = tool.project

    def project(stage, x0, steps, clear, **kw):
        seen.append((stage.which, stage.beta_p.copy(), steps))
        return real(stage, x0, steps, clear, **kw)

    monkeypatch.setattr(tool, "project", project)
    p = tool.alpha_candidate(model, 0)
    # the 4-digit shipped values through the decision variables (see test_tune_fas7_sets.py)
    assert p == pytest.approx(model.parameters("alpha"), rel=2e-4)
    assert len(seen) == 1 and seen[0][0] == "alpha" and seen[0][2] == 0
    assert seen[0][1] == pytest.approx(model.parameters("beta"), rel=0)
    err = capsys.readouterr().err.strip().splitlines()[-1]
    bad = {item.split(" (")[0] for item in err.removeprefix("VIOLATED: ").split(", ")}
    # the catalogue's R2, R3, D9 for the shipped alpha (k_d equal to beta's, 3 % short)
    assert bad == {f"{n} beta > alpha" for n in ("k_b", "k_c", "k_d", "c_b", "c_c", "c_d")}
