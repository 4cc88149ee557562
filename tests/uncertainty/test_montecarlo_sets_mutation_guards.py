"""``MonteCarloSets`` (uncertainty/mc_sets.py): behaviours the mutation runs found untested.

- the tidy table has a plain 0..n-1 row index (``pd.concat(..., ignore_index=True)``): rows are
  addressed once each (``df.loc[i]`` is one row), as in every other biodyn table;
- each misuse message is the whole documented line (names the argument, expected vs received);
- ``from_pandas`` refuses a frame that lost *either* attr it needs, with the BiodynError line,
  not a KeyError;
- ``summary()`` lists the sets on its "parameter sets" line;
- ``plot`` returns a ``Plot`` with and without ``ax`` and ``label`` prefixes every set's lines
  (the lines compared with each set's nominal |T| computed by the one-set study).
"""

from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError
from biodyn.plots.handle import Plot
from biodyn.uncertainty.mc_sets import MonteCarloSets

M = biodyn.models.fas7()
RUN = {"n": 4, "sd": 0.1, "seed": 3, "frequencies_hz": [20.0]}


@pytest.fixture(scope="module")
def both():
    return biodyn.monte_carlo(M, ["alpha", "beta"], **RUN)


def test_the_table_has_one_index_label_per_row(both):
    df = both.to_pandas()
    n_alpha = len(both["alpha"].to_pandas())
    assert len(df) == n_alpha + len(both["beta"].to_pandas())
    np.testing.assert_array_equal(df.index.to_numpy(), np.arange(len(df)))
    assert df.index.is_unique
    assert df.loc[n_alpha, "nominal_set"] == "beta"  # the first beta row, addressed once


def test_the_messages_are_the_whole_documented_lines(both):
    with pytest.raises(BiodynError) as err:
        MonteCarloSets(both.results, ("alpha",))
    assert str(err.value) == "MonteCarloSets needs one name per study; got 2 studies and 1 names"
    with pytest.raises(BiodynError) as err:
        both.to_dict()
    assert str(err.value) == (
        "to_dict needs a single parameter set; index the batch first: mc[0] or mc['alpha']"
    )


@pytest.mark.parametrize("lost", [("studies",), ("set_names",), ("studies", "set_names")])
def test_from_pandas_refuses_a_frame_without_either_attr(both, lost):
    df = both.to_pandas()
    for key in lost:
        del df.attrs[key]
    want = (
        "MonteCarloSets.from_pandas needs the attrs MonteCarloSets.to_pandas writes "
        "(studies, set_names); keep them (DataFrame.to_pickle, biodyn.results.to_csv)"
    )
    with pytest.raises(BiodynError, match=f"^{re.escape(want)}$"):
        MonteCarloSets.from_pandas(df)


def test_summary_names_the_sets(both):
    lines = both.summary().splitlines()
    assert any(line.split() == ["parameter", "sets", "alpha,", "beta"] for line in lines)


def test_plot_returns_a_plot_and_label_prefixes_each_sets_lines(both):
    fig, ax = plt.subplots()
    p = both.plot(ax=ax, label="run 1")
    assert isinstance(p, Plot) and p.figure is fig and p.axes == (ax,)
    lines = {ln.get_label(): np.asarray(ln.get_ydata()) for ln in ax.get_lines()}
    for name in both.set_names:
        alone = biodyn.monte_carlo(M, name, **RUN)  # the one-set study, same seed
        want = np.abs(alone.nominal_transmissibility[:, 0])
        key = f"run 1 {name} {alone.locations[0]}"
        assert key in lines, sorted(lines)
        np.testing.assert_allclose(lines[key], want, rtol=1e-12)
    assert ax.get_title() == "fas7: nominal of alpha, beta"
    plt.close(fig)
    big = both.plot(label="run 1")
    assert isinstance(big, Plot) and len(big.axes) > 1
    legend = [t.get_text() for a in big.axes if a.get_legend() for t in a.get_legend().get_texts()]
    assert "run 1 nominal (alpha)" in legend and "run 1 nominal (beta)" in legend
    big.close()


def test_without_label_the_line_labels_are_the_set_names_alone(both):
    fig, ax = plt.subplots()
    both.plot(ax=ax)
    first = both["alpha"].locations[0]
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert f"alpha {first}" in labels and f"beta {first}" in labels
    assert all(lab.split()[0] in ("alpha", "beta") for lab in labels if not lab.startswith("_"))
    plt.close(fig)
    big = both.plot()
    legend = [t.get_text() for a in big.axes if a.get_legend() for t in a.get_legend().get_texts()]
    assert "nominal (alpha)" in legend and "nominal (beta)" in legend
    big.close()
