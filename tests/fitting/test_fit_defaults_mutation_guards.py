"""``fit``'s documented defaults and what its body passes on, with the stages spied (p24-core).

mutmut 3 never mutated ``fit`` (decorated twice). Its defaults are the docstring's and the
paper's settings: weights ``"alpha"`` (``w_am = 0, w_T = 1``), seed 0, ``popsize`` 4,
``maxiter`` 300, ``tol`` 1e-3, ``spread`` 0.3 decades, ``explore`` 0.2, ``currenttobest1bin``,
``recombination`` 0.9, refinement and escape on, ``ls_max_nfev`` 60, ``determined_factor`` 2,
``objective="printed"``, ``intervals="linear"``, ``profile_points`` 5, no resume, no progress.
The stages are replaced by recorders that stop the call, so no search runs.
"""

from __future__ import annotations

from importlib import resources

import numpy as np
import pytest

from biodyn.fitting import identification as ident
from biodyn.model import load_model
from biodyn.models import builtin_path


class Stop(Exception):
    pass


def data_path():
    return str(resources.files("biodyn.data").joinpath("fas7_synthetic_beta.csv"))


def test_defaults_reach_the_set_up(monkeypatch):
    seen = {}

    def set_up(model, data, weights, objective, free, start, search, after):
        seen.update(weights=weights, objective=objective, free=free, start=start,
                    search=search, after=after)  # fmt: skip
        raise Stop

    monkeypatch.setattr(ident, "_set_up", set_up)
    with pytest.raises(Stop):
        ident.fit(load_model(builtin_path("fas7")), data_path())
    assert seen["weights"] == "alpha" and seen["objective"] == "printed"
    assert seen["free"] is None and seen["start"] is None
    assert seen["search"] == ident.SearchOptions(4, 300, 1e-3, 0.3, 0.2, "currenttobest1bin", 0.9)
    assert seen["after"] == ident._RefineOptions(True, True, 60, 2.0, "linear", 5)
    seen.clear()
    with pytest.raises(Stop):
        ident.fit(load_model(builtin_path("fas7")), data_path(), free=("k_e", "c_e"),
                  escape=False, profile_points=3)  # fmt: skip
    assert seen["free"] == ("k_e", "c_e")
    assert seen["after"] == ident._RefineOptions(True, False, 60, 2.0, "linear", 3)


def test_seed_resume_progress_and_the_fingerprint_reach_the_search(monkeypatch):
    seen = {}
    real_fp = ident._fingerprint

    def fingerprint(model, fdata, weights, free, settings):
        seen["settings"] = settings
        return real_fp(model, fdata, weights, free, settings)

    def search(problem, lo, hi, x0, opts, **kw):
        seen.update(kw)
        raise Stop

    monkeypatch.setattr(ident, "_fingerprint", fingerprint)
    monkeypatch.setattr(ident, "global_search", search)
    with pytest.raises(Stop):
        ident.fit(load_model(builtin_path("fas7")), data_path())
    assert seen["seed"] == 0 and seen["resume"] is False and seen["progress"] is False
    assert seen["checkpoint"] is None
    opts = ident.SearchOptions(4, 300, 1e-3, 0.3, 0.2, "currenttobest1bin", 0.9)
    start = load_model(builtin_path("fas7")).parameters(None)
    want = opts.settings(0, np.asarray(start, dtype=float), "printed")
    assert seen["settings"].keys() == want.keys()
    for k, v in want.items():
        assert np.array_equal(seen["settings"][k], v), k
