"""``monte_carlo`` over several parameter sets: one study per set, by name, the same draws.

The independent source for each set is the one-set call itself: ``mc["beta"]`` must be what
``monte_carlo(model, "beta", ...)`` gives with the same seed, to the last bit.
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError, ParameterError
from biodyn.uncertainty.mc_sets import MonteCarloSets

M = biodyn.models.fas7()
F = [5.0, 20.0, 60.0]
RUN = {"n": 24, "sd": 0.1, "seed": 7, "frequencies_hz": F}


@pytest.fixture(scope="module")
def both():
    return biodyn.monte_carlo(M, ["alpha", "beta"], keep_responses=True, **RUN)


def test_each_set_is_the_one_set_study(both):
    assert isinstance(both, MonteCarloSets) and both.set_names == ("alpha", "beta")
    for name in both.set_names:
        alone = biodyn.monte_carlo(M, name, label=name, keep_responses=True, **RUN)
        mc = both[name]
        assert mc.label == name and mc.to_dict() == alone.to_dict()
        np.testing.assert_array_equal(mc.transmissibility, alone.transmissibility)
        np.testing.assert_array_equal(
            mc.cov["as_printed"].t_modulus, alone.cov["as_printed"].t_modulus
        )
    assert both.sel(set="beta") is both[1] and [n for n, _ in both.items()] == ["alpha", "beta"]


def test_the_sets_share_their_relative_draws(both):
    """Same seed: each varied parameter is multiplied by the same factor in both studies."""
    a, b = both["alpha"], both["beta"]
    idx = [M.parameter_names.index(n) for n in a.varied]
    ra = a.draws[:, idx] / a.nominal[idx]
    rb = b.draws[:, idx] / b.nominal[idx]
    np.testing.assert_allclose(ra, rb, rtol=1e-12)


def test_names_from_a_mapping_parameters_and_arrays():
    p = M.parameters("alpha").replace(k_e=2.0e4)
    r = biodyn.monte_carlo(M, {"mine": p, "ref": "alpha"}, **RUN)
    assert r.set_names == ("mine", "ref")
    assert r["mine"].nominal[M.parameter_names.index("k_e")] == 2.0e4
    arr = np.stack([M.parameters("alpha"), M.parameters("beta")])
    assert biodyn.monte_carlo(M, arr, **RUN).set_names == ("0", "1")
    assert biodyn.monte_carlo(M, [p, "beta"], **RUN).set_names == ("alpha*", "beta")
    # a list of numbers is still one vector
    one = biodyn.monte_carlo(M, list(M.parameters("beta")), **RUN)
    assert type(one).__name__ == "MonteCarloResult"


def test_misuse_is_named():
    with pytest.raises(ParameterError, match="label names one set"):
        biodyn.monte_carlo(M, ["alpha", "beta"], label="x", **RUN)
    with pytest.raises(BiodynError, match="no parameter set named 'gamma'"):
        biodyn.monte_carlo(M, ["alpha", "beta"], **RUN)["gamma"]
    with pytest.raises(BiodynError, match="index the batch first"):
        biodyn.monte_carlo(M, ["alpha", "beta"], **RUN).to_dict()


def test_labelled_arrays_and_tables_by_set(both):
    ds = both.to_xarray()
    assert list(ds.set.values) == ["alpha", "beta"]
    np.testing.assert_array_equal(
        ds.t_modulus_mean.sel(set="beta").values, both["beta"].t_spread.modulus_mean
    )
    df = both.to_pandas()
    assert list(dict.fromkeys(df["nominal_set"])) == ["alpha", "beta"]
    back = MonteCarloSets.from_pandas(df)
    np.testing.assert_array_equal(back["beta"].transmissibility, both["beta"].transmissibility)


def test_a_location_given_as_a_str_is_one_location():
    r = biodyn.monte_carlo(M, "alpha", locations="toes", **RUN)
    assert r.locations == ("toes",)


def test_plot_overlays_the_sets(both):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.close("all")
    fig, ax = plt.subplots()
    assert both.plot(ax=ax).figure is fig and plt.get_fignums() == [fig.number]
    # every set's nominal |T| is on the axis (compared with the one-set study's own numbers)
    ys = [np.asarray(line.get_ydata()) for line in ax.lines]
    for name in both.set_names:
        want = np.abs(both[name].nominal_transmissibility[:, 0])
        assert any(y.shape == want.shape and np.array_equal(y, want) for y in ys), name
    labels = " ".join(line.get_label() for line in ax.lines)
    assert "alpha" in labels and "beta" in labels
    big = both.plot()
    assert big is not fig and len(big.axes) > 0
    plt.close("all")


def test_indexing_by_slices_lists_and_negative_positions(both):
    first = both[0:1]
    assert isinstance(first, MonteCarloSets) and first.set_names == ("alpha",)
    assert first[0] is both["alpha"]
    swapped = both[["beta", "alpha"]]
    assert swapped.set_names == ("beta", "alpha") and swapped[0] is both["beta"]
    assert both[-1] is both["beta"] and len(both) == 2
    with pytest.raises(BiodynError, match="one name per study; got 0 studies and 0 names"):
        MonteCarloSets((), ())
    with pytest.raises(BiodynError, match="got 2 studies and 1 names"):
        MonteCarloSets(both.results, ("alpha",))
    with pytest.raises(BiodynError, match=r"index the batch first: mc\[0\] or mc\['alpha'\]"):
        both.to_dict()


def test_summary_states_each_sets_cov(both):
    text = both.summary()
    assert text.splitlines()[0] == "MonteCarloSets fas7"
    for name in both.set_names:
        m, s = both[name].cov["sd_over_mean"].overall("modulus")
        row = f"{both[name].n} draws, COV of |T| (SD/mean) {m:.3g} +/- {s:.3g}"
        assert any(line.split() == [name, *row.split()] for line in text.splitlines()), name
    assert "alpha, beta" in repr(both) and both.model_name == "fas7"


def test_table_is_each_studys_table_and_comes_back_equal(both):
    import pandas as pd

    df = both.to_pandas()
    assert df.columns[0] == "nominal_set"
    assert df.attrs["set_names"] == ["alpha", "beta"] and df.attrs["result"] == "MonteCarloSets"
    beta = both["beta"].to_pandas()
    part = df[df["nominal_set"] == "beta"].drop(columns="nominal_set").reset_index(drop=True)
    pd.testing.assert_frame_equal(part, beta, check_exact=True)
    assert df.attrs["studies"]["beta"] == beta.attrs
    back = MonteCarloSets.from_pandas(df)
    assert back == both and back.set_names == both.set_names
    df.attrs.clear()
    with pytest.raises(BiodynError, match="from_pandas needs the attrs"):
        MonteCarloSets.from_pandas(df)


def test_dataset_keeps_shared_attrs_only(both):
    ds = both.to_xarray()
    assert ds.attrs["biodyn_result"] == "MonteCarloSets" and ds.attrs["model_name"] == "fas7"
    assert "label" not in ds.attrs  # alpha's and beta's differ: the set coordinate says it
    assert ds.sizes["set"] == 2 and ds.attrs["n_draws"] == both["alpha"].n
    np.testing.assert_array_equal(
        ds.sample_transmissibility.sel(set="alpha").values, both["alpha"].sample_transmissibility
    )


def test_plot_passes_its_keywords(both):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _fig, ax = plt.subplots()
    both.plot(ax=ax, log_frequency=True)
    assert ax.get_xscale() == "log"
    assert ax.get_title() == "fas7: nominal of alpha, beta"
    big = both.plot(log_frequency=True)
    assert all(a.get_xscale() == "log" for a in big.axes if a.lines)
    plt.close("all")
