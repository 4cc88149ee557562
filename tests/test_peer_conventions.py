"""The "Peer conventions" table of docs/comparing.md runs, row by row.

The table (issue 20's "Must show") has one row per peer library (python-control, lmfit, SALib,
pandas, xarray) and columns convention | before | after. Each *after* cell is one code span;
this test reads the section from the page, runs its setup block, then each cell, and checks what
the cell gives against a second source: python-control's own evaluation of the state-space model
(``biodyn.to_control``), the bounds and sources of the model file's set, the documented factor
range ``nominal * (1 +- spread)`` of a sensitivity study (and SALib's own sampler on the
``problem``), and the response's complex values read directly. A row whose optional library is
missing is skipped; a row with no check here fails (so the table and the test stay in step).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "comparing.md"
LIBRARIES = ("python-control", "lmfit", "SALib", "pandas", "xarray")
MODULE = {"python-control": "control", "lmfit": "lmfit", "SALib": "SALib", "pandas": "pandas",
          "xarray": "xarray"}  # fmt: skip


def _section() -> str:
    text = PAGE.read_text(encoding="utf-8")
    start = text.index("## Peer conventions")
    end = text.find("\n## ", start + 5)
    return text[start : end if end != -1 else None]


def _setup() -> str:
    return re.search(r"```python\n(.*?)```", _section(), re.S).group(1)


def _rows() -> dict[str, tuple[str, str, str]]:
    rows = {}
    for line in _section().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if len(cells) != 3 or not cells[0].startswith("**"):
            continue
        lib = re.match(r"\*\*(.+?)\*\*", cells[0]).group(1)
        rows[lib] = (cells[0], cells[1], cells[2])
    return rows


def test_the_table_has_the_five_peers_and_three_columns():
    assert "| convention | before | after |" in _section()
    assert tuple(_rows()) == LIBRARIES
    for lib, (_, before, after) in _rows().items():
        assert len(before) > 20 and before != after, lib  # what a user had to do, in words
        assert re.fullmatch(r"`[^`]+`", after), lib  # one real call


def _check_control(ns):
    control = pytest.importorskip("control")
    frd, f, model = ns["frd"], ns["f"], ns["model"]
    assert isinstance(frd, control.FrequencyResponseData)
    np.testing.assert_allclose(frd.omega, 2 * np.pi * f, rtol=1e-15)
    # python-control's own evaluation of the state-space model: toes / plate acceleration
    sys = ns["biodyn"].to_control(model, "beta")
    h = sys(2j * np.pi * f)  # (outputs, inputs, frequencies)
    names = list(sys.output_labels)
    toes = h[names.index("toes_acceleration"), 0] / h[names.index("plate_acceleration"), 0]
    np.testing.assert_allclose(np.asarray(frd.frdata)[0, 0], toes, rtol=1e-9)


def _check_lmfit(ns):
    lmfit = pytest.importorskip("lmfit")
    lm, back, p, model = ns["lm"], ns["back"], ns["p"], ns["model"]
    assert isinstance(lm, lmfit.Parameters) and list(lm) == list(model.parameter_names)
    for spec in model.parameter_specs:  # the model file's bounds and vary
        assert (lm[spec.name].min, lm[spec.name].max) == (spec.lower, spec.upper)
        assert lm[spec.name].vary == spec.vary
    assert back["k_e"] == 2.0e4 and back.source_of("k_e") == "lmfit"
    assert back.source_of("c_e") == p.source_of("c_e") and back["c_e"] == p["c_e"]
    np.testing.assert_array_equal(np.delete(back, 4), np.delete(p, 4))  # k_e is the fifth
    assert model.parameter_names[4] == "k_e"


def _check_salib(ns):
    pytest.importorskip("SALib")
    from SALib.sample import sobol as sobol_sample

    problem, p = ns["problem"], ns["p"]
    assert problem["num_vars"] == 2 and problem["names"] == ["k_e", "c_e"]
    # the documented factor range: nominal * (1 +- 0.2)
    want = [[0.8 * p["k_e"], 1.2 * p["k_e"]], [0.8 * p["c_e"], 1.2 * p["c_e"]]]
    np.testing.assert_allclose(problem["bounds"], want, rtol=1e-12)
    x = sobol_sample.sample(problem, 8, seed=1)  # SALib itself takes the dict
    assert x.shape == (8 * (2 * 2 + 2), 2)
    assert np.all(x >= np.array(want)[:, 0]) and np.all(x <= np.array(want)[:, 1])


def _check_pandas(ns):
    pytest.importorskip("pandas")
    wide, resp = ns["wide"], ns["resp"]
    assert list(wide.columns) == ["alpha", "beta"]
    np.testing.assert_array_equal(wide.index.to_numpy(), ns["f"])
    for name in ("alpha", "beta"):
        np.testing.assert_allclose(wide[name], np.abs(resp[name].location("toes")), rtol=1e-12)


def _check_xarray(ns):
    pytest.importorskip("xarray")
    t, resp = ns["t"], ns["resp"]
    assert np.iscomplexobj(t.values)  # complex kept, not split
    np.testing.assert_array_equal(t.values, resp["beta"].location("toes"))
    ds = resp.to_xarray()
    assert list(ds["set"].values) == ["alpha", "beta"]  # names kept
    assert list(ds["location"].values) == list(resp.locations)  # model order, not sorted


CHECKS = {"python-control": _check_control, "lmfit": _check_lmfit, "SALib": _check_salib,
          "pandas": _check_pandas, "xarray": _check_xarray}  # fmt: skip


@pytest.mark.parametrize("lib", LIBRARIES)
def test_each_after_cell_runs_and_gives_what_it_says(lib):
    pytest.importorskip(MODULE[lib])
    _, _, after = _rows()[lib]
    ns: dict = {}
    exec(_setup(), ns)  # the documentation's own code
    exec(after.strip("`"), ns)
    CHECKS[lib](ns)
