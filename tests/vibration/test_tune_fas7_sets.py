"""The tuner's constraints at the shipped fas7 sets are what docs/models/fas7.md says (no re-tune).

``tools/tune_fas7_sets.py --from-previous --project 30 --drop ... --write`` regenerates the
parameter-set block of ``fas7.toml`` (docs/models/fas7.md, "Parameter sets"). Re-running it takes
about 20 s and is not done here; these tests evaluate the tool's own constraints at the shipped
sets instead: every constraint the documented command keeps holds (total violation 0, so the
command started from the shipped sets would not move them), each within the rounding of the
4-digit values of its clearance; the constraints it leaves out or cannot keep are exactly the
documented conflicts; the decision variables map back onto the shipped values; and the tool's
output for the shipped values is the shipped block.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import biodyn

ROOT = Path(__file__).resolve().parents[2]
#: the --drop options of the documented command (docs/models/fas7.md)
RECIPE_DROPS = ("alpha: k_a x1.5", "beta > alpha", "alpha > beta", "alpha: substitution")


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location(
        "tune_fas7_sets", ROOT / "tools" / "tune_fas7_sets.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["tune_fas7_sets"] = mod
    spec.loader.exec_module(mod)
    yield mod
    sys.modules.pop("tune_fas7_sets", None)


@pytest.fixture(scope="module")
def joint(tool):
    model = biodyn.models.fas7()
    j = tool.Joint(model)
    return j, tool.shipped_start(j, model)


def test_decision_variables_map_back_onto_the_shipped_values(tool, joint):
    j, x = joint
    model = biodyn.models.fas7()
    beta, alpha = j.full(x)
    # loss factors and damping ratios round-trip through log10, but the 4-digit values of the
    # dampings the projection left on a bound of their decision variable (the loss factors are
    # searched 2 % inside their ranges) can round to just outside it, where full() clips: c_b
    # 78.96 -> 78.9686, 1.5e-4 relative at most; everything else to 1e-9
    for got, name in ((beta, "beta"), (alpha, "alpha")):
        want = model.parameters(name)
        assert got == pytest.approx(want, rel=2e-4)
        assert np.sum(np.abs(got / want - 1) > 1e-9) <= 6


def test_the_tool_writes_the_shipped_block(tool):
    model = biodyn.models.fas7()
    text = (ROOT / "src" / "biodyn" / "model" / "builtin" / "fas7.toml").read_text()
    shipped = re.search(r"# PARAMETER_SETS_BEGIN.*# PARAMETER_SETS_END", text, flags=re.S).group(0)
    assert tool.sets_block(model, model.parameters("alpha"), model.parameters("beta")) == shipped


def test_every_constraint_the_command_keeps_holds_with_its_clearance(tool, joint, monkeypatch):
    j, x = joint
    monkeypatch.setattr(tool, "DROPPED", list(RECIPE_DROPS))
    for stage, xs in ((j.beta, x[: j.nb]), (j.alpha, x[j.nb :])):
        names, g = tool._kept_rows(stage, xs[None])
        assert float(tool._violation(stage, xs[None])[0]) == 0.0, stage.which
        clear = np.array([tool.PROJECT_CLEAR.get(n, tool.PROJECT_DEFAULT) for n in names])
        # the projection ends on clearance + 1e-8; rounding to 4 digits (5e-5 relative per value)
        # moves a constraint by at most 4e-4 here (measured: c_a's effect, -3.9e-4)
        short = g[:, 0] - clear
        assert short.min() > -5e-4, [(n, s) for n, s in zip(names, short, strict=True) if s < -5e-4]
    # the documented fix of k18-sets: beta's midfoot peak at least 2 % (log) inside its band
    names, g = j.beta.constraint_rows(x[: j.nb][None])
    assert g[names.index("midfoot peak above band low"), 0] >= 0.0015 - 5e-4


def test_the_violated_constraints_are_the_documented_conflicts(tool, joint):
    j, x = joint
    names, g = j.constraint_rows(x)
    bad = {n for n, v in zip(names, g[:, 0], strict=True) if v < 0}
    assert bad == {
        # R10, R11 (catalogue, "Conflicts" 8): in the objective, not a constraint
        "beta: COV mod > 1.1 COV phase",
        "alpha: COV mod > 1.1 COV phase",
        # I1 alpha (5): k_a dropped by the command, k_h and c_h reported (ALPHA_REPORTED)
        "alpha: k_a x1.5 moves an output by 0.02 rms",
        "alpha: k_h x1.5 moves an output by 0.02 rms",
        "alpha: c_h x1.5 moves an output by 0.02 rms",
        # R2, R3, D9 (1) and R3' (2): dropped by the command
        *(f"alpha: {n} beta > alpha" for n in ("k_b", "k_c", "k_d", "c_b", "c_c", "c_d")),
        "alpha: c_e alpha > beta",
    }
