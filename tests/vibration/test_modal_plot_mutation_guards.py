"""``ModalResult.plot`` and ``to_xarray`` against their docstrings (p24-core).

``plot(compare=...)`` hands the named sets to ``plot_modes_compare`` (replaced here by a
recorder): this result first, named by its label (``"model"`` without one), then the others by
their mapping key, their label, or ``"set <i>"``; ``label`` becomes the prefix, ``log_frequency``
and the style are passed on, and the returned Plot is on the given Axes. Without ``compare``: a
7 x 3.6 inch constrained figure of bars of width ``0.8 / n_modes``. ``to_xarray``: the arrays
under their documented names, dimensions and units, with 1-based mode numbers. The numbers
come from a hand-built result (the 2-DOF values are arbitrary; the routing is checked).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn.plots.vibration as pv
from biodyn.errors import BiodynError
from biodyn.vibration.modal import ModalResult


def result(label: str, scale: float = 1.0, n_modes: int = 2) -> ModalResult:
    poles = np.array([-1 + 30j, -1 - 30j, -2 + 60j, -2 - 60j, -5.0])[: 2 * n_modes + 1]
    return ModalResult(
        coordinates=("y1", "y2"),
        natural_frequencies_hz=scale * np.array([4.0, 9.0])[:n_modes],
        mode_shapes=np.array([[1.0, -0.5], [0.4, 1.0]])[:, :n_modes],
        damped_natural_frequencies_hz=scale * np.array([3.9, 8.9])[:n_modes],
        damping_ratios=np.array([0.05, 0.03])[:n_modes],
        real_poles=np.array([-5.0]),
        poles=poles,
        model_name="chain",
        label=label,
    )


@pytest.fixture
def calls(monkeypatch):
    seen = []

    def compare(curves, **kw):
        seen.append((curves, kw))
        return plt.figure()

    monkeypatch.setattr(pv, "plot_modes_compare", compare)
    yield seen
    plt.close("all")


def test_compare_names_the_sets_and_passes_the_options(calls):
    a, b, c = result("alpha"), result("beta", 2.0), result("", 3.0)
    a.plot(compare=[b, c], label="fit", lw=2.0)
    ((curves, kw),) = calls
    assert [(n, r) for n, r in curves] == [("alpha", a), ("beta", b), ("set 2", c)]
    assert kw == {"ax": None, "prefix": "fit ", "log_frequency": False, "lw": 2.0}
    calls.clear()
    result("").plot(compare={"B": b}, log_frequency=True)
    ((curves, kw),) = calls
    assert [n for n, _ in curves] == ["model", "B"]
    assert kw["log_frequency"] is True and kw["prefix"] == ""
    calls.clear()
    a.plot(compare=b)
    ((curves, _),) = calls
    assert [n for n, _ in curves] == ["alpha", "beta"]
    with pytest.raises(BiodynError) as info:
        a.plot(compare=[b, "gamma"])
    assert str(info.value) == "compare takes ModalResult objects; got str"


def test_compare_on_a_given_axis_returns_that_axis(calls):
    fig, ax = plt.subplots()
    out = result("alpha").plot(ax, compare=[result("beta")])
    ((_, kw),) = calls
    assert kw["ax"] is ax
    assert list(out.axes) == [ax] and out.figure is fig


def test_bars_figure_size_layout_and_width():
    r = result("alpha")
    out = r.plot()
    fig = out.figure
    try:
        np.testing.assert_allclose(fig.get_size_inches(), [7.0, 3.6], rtol=1e-12)
        assert fig.get_layout_engine().__class__.__name__ == "ConstrainedLayoutEngine"
        bars = list(out.axes[0].patches)
        assert len(bars) == 4  # 2 coordinates x 2 modes
        np.testing.assert_allclose([p.get_width() for p in bars], 0.4, rtol=1e-12)
        ax = out.axes[0]
        assert ax.get_title() == "chain alpha: undamped modes" and ax.title.get_fontsize() == 9
        (zero,) = ax.get_lines()  # the zero line: black, 0.6 pt
        assert zero.get_color() == "k" and zero.get_linewidth() == 0.6
        np.testing.assert_array_equal(zero.get_ydata(), [0, 0])
        legend = ax.get_legend()
        assert legend._ncols == 4 and legend.get_texts()[0].get_fontsize() == 7
        assert [t.get_text() for t in legend.get_texts()] == ["4 Hz", "9 Hz"]
    finally:
        plt.close(fig)
    styled = r.plot(color="red")
    try:
        assert {p.get_facecolor() for p in styled.axes[0].patches} == {(1.0, 0.0, 0.0, 1.0)}
    finally:
        plt.close(styled.figure)
    one = result("alpha", n_modes=1).plot()
    try:
        np.testing.assert_allclose([p.get_width() for p in one.axes[0].patches], 0.8, rtol=1e-12)
    finally:
        plt.close(one.figure)


def test_to_xarray_names_dims_units():
    pytest.importorskip("xarray")
    r = result("alpha")
    ds = r.to_xarray()
    assert ds.natural_frequency.dims == ("mode",) and list(ds.mode.values) == [1, 2]
    np.testing.assert_array_equal(ds.natural_frequency.values, [4.0, 9.0])
    assert ds.natural_frequency.attrs["units"] == "Hz"
    assert ds.mode_shape.dims == ("coordinate", "mode") and ds.mode_shape.attrs["units"] == "1"
    assert list(ds.coordinate.values) == ["y1", "y2"]
    np.testing.assert_array_equal(ds.mode_shape.values, r.mode_shapes)
    assert ds.damped_natural_frequency.dims == ("damped_mode",)
    assert list(ds.damped_mode.values) == [1, 2]
    np.testing.assert_array_equal(ds.damped_natural_frequency.values, [3.9, 8.9])
    assert ds.damped_natural_frequency.attrs["units"] == "Hz"
    np.testing.assert_array_equal(ds.damping_ratio.values, [0.05, 0.03])
    assert ds.damping_ratio.attrs["units"] == "1" and ds.damping_ratio.dims == ("damped_mode",)
    assert ds.pole.dims == ("pole_index",) and list(ds.pole_index.values) == [0, 1, 2, 3, 4]
    np.testing.assert_array_equal(ds.pole.values, r.poles)
    assert ds.pole.attrs["units"] == "1/s" and ds.real_pole.attrs["units"] == "1/s"
    assert ds.real_pole.dims == ("real_pole_index",) and list(ds.real_pole_index.values) == [0]
    np.testing.assert_array_equal(ds.real_pole.values, [-5.0])
    assert ds.attrs["model_name"] == "chain" and ds.attrs["set_name"] == "alpha"
    assert ds.attrs["biodyn_result"] == "ModalResult"
    for name in ("mode", "damped_mode", "pole_index", "real_pole_index"):
        assert name in ds.coords and ds.coords[name].attrs.get("units", "") == "", name


def test_summary_rows_list_every_mode():
    r = result("alpha")
    r = ModalResult(
        r.coordinates, r.natural_frequencies_hz, r.mode_shapes, r.damped_natural_frequencies_hz,
        r.damping_ratios, np.array([-5.0, -0.5]), r.poles, r.model_name, r.label,
    )  # fmt: skip
    # time constants tau = -1 / p: 0.2 s and 2 s
    assert r._summary_rows() == [
        ("undamped natural frequencies (Hz)", "4, 9"),
        ("damped modes, Hz (damping ratio)", "3.9 (0.05), 8.9 (0.03)"),
        ("overdamped / relaxation time constants (s)", "0.2, 2"),
    ]
