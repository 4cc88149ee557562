"""SensitivityResult's views read back against a result built by hand (issue 24, mutation part B;
the survivors of the first run of sensitivity.py's mutants): the netCDF-ready dataset's names,
dimensions, units and attributes, the ranking of NaN indices in ``summary`` and ``_repr_html_``
(a NaN is never the most influential factor, also next to a negative estimate), the table's
markup, and ``plot(ax=)`` drawing on the given axis with the given keywords.
"""

from __future__ import annotations

import numpy as np
import pytest

from biodyn.uncertainty.sensitivity import Factor, SensitivityResult

FS = (Factor("k_a", 8.0, 12.0, (3,), 10.0), Factor("c_a", 1.0, 3.0, (4,), 2.0))
KEYS = ("S1", "S1_conf", "ST", "ST_conf")


def _result(st_first: tuple[float, float] = (0.3, 0.6)) -> SensitivityResult:
    ind = {
        "f1": {
            k: np.array(st_first) if k in ("ST", "S1") else np.array([0.01, 0.02]) for k in KEYS
        },
        "f2": {k: np.array([0.5, 0.1]) for k in KEYS},
    }
    return SensitivityResult("sobol", FS, ("f1", "f2"), ind, 8, 32, 3, np.array([1.0, 2.0]),
                             np.array([0.1, 0.2]), "fas7", "beta", 0.95)  # fmt: skip


def test_dataset_names_dimensions_units_and_attrs():
    pytest.importorskip("xarray")
    r = _result()
    ds = r.to_xarray()
    assert ds.attrs["biodyn_result"] == "SensitivityResult"
    np.testing.assert_array_equal(ds["feature_mean"].values, [1.0, 2.0])
    for name in ("feature_mean", "feature_sd"):
        assert ds[name].dims == ("feature",)
        assert ds[name].attrs.get("units", "") == ""
    for k in ("lower", "upper", "nominal"):
        assert ds[f"factor_{k}"].dims == ("factor",)
    for k, v in (("n_base", 8), ("model_name", "fas7"), ("n_evaluations", 32), ("seed", 3)):
        assert ds.attrs[k] == v
    assert ds.attrs["problem"] == {
        "num_vars": 2, "names": ["k_a", "c_a"], "bounds": [[8.0, 12.0], [1.0, 3.0]]}  # fmt: skip


def test_nan_never_ranks_first_even_next_to_a_negative_estimate():
    # Saltelli's estimators can be slightly negative; a NaN (no variance) must still rank last
    r = _result(st_first=(np.nan, -0.05))
    line = r.summary(top=1).splitlines()[1]
    assert line.endswith("c_a ST=-0.050 S1=-0.050"), line
    h = r._repr_html_()
    assert "<tr><td>f1</td><td>c_a</td><td>-0.05</td></tr>" in h


def test_html_table_markup_whole():
    h = _result()._repr_html_()
    assert h.endswith(
        "<tbody><tr><td>f1</td><td>c_a</td><td>0.6</td></tr>"
        "<tr><td>f2</td><td>k_a</td><td>0.5</td></tr></tbody></table>"
    )


def test_plot_on_an_axis_draws_there_with_the_keywords():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = _result()
    fig, ax = plt.subplots()
    try:
        h = r.plot(ax=ax)
        assert ax.images, "nothing drawn on the given axis"
        assert h.figure is fig
    finally:
        plt.close(fig)
    h = r.plot(figsize=(3.0, 2.0))  # keywords go to plt.subplots
    try:
        np.testing.assert_allclose(h.figure.get_size_inches(), (3.0, 2.0))
    finally:
        plt.close(h.figure)
