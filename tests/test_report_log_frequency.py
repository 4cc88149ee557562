"""The report's response and layer figures: logarithmic frequency axes (issue 20: "the apparent
mass on a 0-200 Hz linear axis"), read back from the figures the sections build.

The bands come from the paper (Chadefaux et al. 2020): the apparent mass fitted between 2 and
20 Hz on data measured over a 1-30 Hz sweep (Tarabini et al. 2013), the transmissibility
between 10 and 100 Hz. The figures are caught before ``_figure`` turns them into PNGs.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from biodyn import report_sections as rs
from biodyn.report import ReportConfig, _study

LAYER = (2e5, 300.0, 0.5)


def _caught(monkeypatch, section, cfg):
    """The figures ``section`` builds for the study of ``cfg`` (in order), and the study."""
    figs = []
    monkeypatch.setattr(rs, "_figure", lambda fig, alt: figs.append(getattr(fig, "figure", fig)))
    st = _study(cfg, "test")
    section(st)
    return figs, st


def _columns(fig):
    """The response figure's axes by column: 5 transmissibility columns then the apparent mass
    (the grid is 2 rows x 6 columns, row-major)."""
    axes = np.array(fig.axes).reshape(2, -1)
    assert axes.shape == (2, 6)
    return axes[:, :5].ravel(), axes[:, 5]


@pytest.mark.parametrize("params", [("alpha", "beta"), ("alpha",)])
def test_default_grid_log_axes_and_the_apparent_mass_band(monkeypatch, params):
    cfg = ReportConfig(model="fas7", params=params)  # the default grid, 1-200 Hz step 1
    (fig,), st = _caught(monkeypatch, rs._responses_section, cfg)
    trans, am = _columns(fig)
    assert all(a.get_xscale() == "log" for a in fig.axes)
    for a in trans:  # the whole grid, so the paper's 10-100 Hz sits inside with room
        lo, hi = a.get_xlim()
        assert lo <= 1.0 and hi >= 200.0
        assert hi / lo < 2 * 200.0  # autoscaled to the data, not a default decade range
    for a in am:  # the apparent mass over the grid's start to 30 Hz, the measured sweep's end
        assert a.get_xlim() == pytest.approx((1.0, 30.0), rel=1e-12)
        assert a.get_xlim()[0] < 2.0 and a.get_xlim()[1] > 20.0  # holds the paper's 2-20 Hz
    # every set drawn in every panel, on the grid's frequencies
    for a in fig.axes:
        lines = [ln for ln in a.get_lines() if len(ln.get_xdata()) > 2]
        assert len(lines) == len(params)
        for ln in lines:
            np.testing.assert_array_equal(ln.get_xdata(), st.f)
    plt.close(fig)


def test_a_grid_from_0_hz_leaves_0_out_and_starts_at_the_first_positive(monkeypatch):
    cfg = ReportConfig(model="fas7", params=("alpha", "beta"), frequency=(0.0, 50.0, 0.5))
    (fig,), st = _caught(monkeypatch, rs._responses_section, cfg)
    am = _columns(fig)[1]
    for a in am:
        assert a.get_xlim() == pytest.approx((0.5, 30.0), rel=1e-12)
    for a in fig.axes:
        for ln in a.get_lines():
            x = np.asarray(ln.get_xdata(), dtype=float)
            if x.size > 2:
                assert x.min() == 0.5 and x.max() == 50.0 and x.size == st.f.size - 1
    plt.close(fig)


def test_a_short_or_a_high_grid(monkeypatch):
    # ending below 30 Hz: the apparent mass up to the grid's end
    cfg = ReportConfig(model="fas7", params=("beta",), frequency=(2.0, 20.0, 0.5))
    (fig,), _ = _caught(monkeypatch, rs._responses_section, cfg)
    for a in _columns(fig)[1]:
        assert a.get_xlim() == pytest.approx((2.0, 20.0), rel=1e-12)
    plt.close(fig)
    # starting at or above 30 Hz: no band to show (not a 30-30 Hz panel), the apparent mass
    # autoscaled like the others
    for start in (30.0, 40.0):
        cfg = ReportConfig(model="fas7", params=("beta",), frequency=(start, 200.0, 2.0))
        (fig,), _ = _caught(monkeypatch, rs._responses_section, cfg)
        for a in fig.axes:
            lo, hi = a.get_xlim()
            assert a.get_xscale() == "log" and lo <= start and hi >= 200.0
        plt.close(fig)


def test_the_layer_figure_is_on_log_axes_with_both_curves(monkeypatch):
    cfg = ReportConfig(model="fas7", params=("alpha", "beta"), frequency=(0.0, 200.0, 1.0),
                       layer=LAYER)  # fmt: skip
    figs, st = _caught(monkeypatch, rs._layer_section, cfg)
    drawing, fig = figs  # the model on the mat, then the with/without figure
    assert [a.get_xscale() for a in drawing.axes] == ["linear"]  # a drawing in metres
    assert [a.get_xscale() for a in fig.axes] == ["log", "log"]
    for a in fig.axes:
        lo, hi = a.get_xlim()
        assert 0.0 < lo <= 1.0 and hi >= 200.0
        lines = a.get_lines()
        assert len(lines) == 2 * 5  # without and with, per location
        for ln in lines:
            np.testing.assert_array_equal(ln.get_xdata(), st.f[1:])  # 0 Hz left out
    plt.close(drawing)
    plt.close(fig)


def test_plot_with_and_without_stays_linear_by_default():
    """The plot function's default is unchanged (an additive keyword): linear, 0 Hz kept."""
    import biodyn
    from biodyn.plots.vibration import plot_with_and_without

    m = biodyn.models.fas7()
    f = np.arange(0.0, 51.0)
    r = biodyn.frequency_response(m, f, "alpha")
    fig = plot_with_and_without([("alpha", r, r)], m.name)
    (ax,) = fig.axes
    assert ax.get_xscale() == "linear"
    assert all(ln.get_xdata()[0] == 0.0 for ln in ax.get_lines())
    plt.close(fig)
