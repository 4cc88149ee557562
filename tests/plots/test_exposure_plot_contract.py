"""``ExposureResult.plot`` follows the plotting contract of the other results.

``.plot(ax=None, *, label="", compare=None, **style)``: ``label`` prefixes the bar labels,
``compare=[...]`` (or a mapping name -> result) puts named sets side by side on one y-scale,
``style`` goes to the bars, and a :class:`biodyn.plots.handle.Plot` comes back with and without
``ax``. The checks read the bars back (their heights, positions, labels and colours) and compare
them with the results' own arrays and with a second computation of a_w (the r.m.s. of the
weighted history the result keeps, through NumPy).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError
from biodyn.plots.handle import Plot

M = biodyn.models.fas7()
MAT = biodyn.model.add_layer(M, stiffness=2.0e5, damping=400.0, mass=0.3, name="mat")
REC = biodyn.vibration.exposure.example_record()
ALPHA = biodyn.exposure(M, REC, "alpha")
BETA = biodyn.exposure(M, REC, "beta")


def _bars(ax):
    """``label -> (x centres, heights)`` of every labelled bar container of ``ax``."""
    out = {}
    for c in ax.containers:
        xs = np.array([p.get_x() + p.get_width() / 2 for p in c.patches])
        hs = np.array([p.get_height() for p in c.patches])
        out[c.get_label()] = (xs, hs)
    return out


def test_one_set_bars_are_the_values_and_label_prefixes_them():
    # a_w is the r.m.s. of the weighted history (ISO 2631-1 eq. 1), computed again here
    rms = np.sqrt(np.mean(ALPHA.weighted_ms2**2, axis=0))
    np.testing.assert_allclose(ALPHA.rms_ms2, rms, rtol=1e-9)
    for with_ax in (False, True):
        _fig, ax = plt.subplots() if with_ax else (None, None)
        p = ALPHA.plot(ax=ax, label="mine", hatch="//", alpha=0.5)
        assert isinstance(p, Plot) and (not with_ax or p.axes == (ax,))
        bars = _bars(p.ax)
        assert sorted(bars) == ["mine $a_w$ (r.m.s.)", "mine MTVV (1 s)"]
        xs, hs = bars["mine $a_w$ (r.m.s.)"]
        np.testing.assert_allclose(hs, rms, rtol=1e-9)
        np.testing.assert_allclose(xs, np.arange(6) - 0.2, atol=1e-12)
        np.testing.assert_allclose(bars["mine MTVV (1 s)"][1], ALPHA.mtvv_ms2, rtol=1e-12)
        # MTVV >= a_w at every location (the running 1 s r.m.s. peaks above the mean square)
        assert np.all(bars["mine MTVV (1 s)"][1] >= hs)
        patch = p.ax.containers[0].patches[0]
        assert patch.get_hatch() == "//" and patch.get_alpha() == 0.5
        assert [t.get_text() for t in p.ax.get_xticklabels()] == list(ALPHA.locations)
        assert p.ax.get_title().startswith("fas7 mine: exposure to ")
        assert [t.get_text() for t in p.ax.get_legend().get_texts()] == [
            "mine $a_w$ (r.m.s.)",
            "mine MTVV (1 s)",
        ]
        plt.close(p.figure)


def test_without_label_the_bars_and_title_are_as_before():
    p = ALPHA.plot()
    assert sorted(_bars(p.ax)) == ["$a_w$ (r.m.s.)", "MTVV (1 s)"]
    assert p.ax.get_title().startswith("fas7 alpha: exposure to ")
    plt.close(p.figure)


def test_compare_overlays_named_sets_on_one_y_scale():
    mat = biodyn.exposure(MAT, REC, "alpha", params_label="alpha on mat")
    p = ALPHA.plot(compare={"beta": BETA, "alpha on mat": mat}, label="run 1")
    assert isinstance(p, Plot) and len(p.axes) == 2
    names = ["alpha", "beta", "alpha on mat"]
    results = [ALPHA, BETA, mat]
    for a, key in zip(p.axes, ("rms_ms2", "mtvv_ms2"), strict=True):
        bars = _bars(a)
        assert list(bars) == [f"run 1 {n}" for n in names]
        width = 0.8 / 3
        for k, (n, r) in enumerate(zip(names, results, strict=True)):
            xs, hs = bars[f"run 1 {n}"]
            np.testing.assert_allclose(hs, getattr(r, key), rtol=1e-12)
            np.testing.assert_allclose(xs, np.arange(6) + (k - 1) * width, atol=1e-12)
        # one colour per set, the same in both panels
        assert [c.patches[0].get_facecolor() for c in a.containers] == [
            c.patches[0].get_facecolor() for c in p.axes[0].containers
        ]
    # one y-scale: both panels share it, and it holds the largest bar of any set
    assert p.axes[0].get_ylim() == p.axes[1].get_ylim()
    top = max(float(np.max(r.mtvv_ms2)) for r in results)
    assert p.axes[0].get_ylim()[1] >= top
    plt.close(p.figure)


def test_compare_list_names_each_result_by_its_params_label_and_takes_an_ax():
    fig, ax = plt.subplots()
    p = ALPHA.plot(ax=ax, compare=[BETA])
    assert p.axes == (ax,) and p.figure is fig
    bars = _bars(ax)
    assert list(bars) == ["alpha", "beta"]  # a_w only on one Axes
    np.testing.assert_allclose(bars["beta"][1], BETA.rms_ms2, rtol=1e-12)
    plt.close(fig)
    p = ALPHA.plot(compare=BETA)  # one result, not in a list
    assert list(_bars(p.axes[0])) == ["alpha", "beta"]
    plt.close(p.figure)


def test_compare_refuses_what_is_not_an_exposure_result():
    with pytest.raises(BiodynError, match="compare takes ExposureResult objects; got str"):
        ALPHA.plot(compare=["beta"])
    other = biodyn.exposure(M, REC, "alpha", weighting="Wh")
    with pytest.raises(BiodynError, match="weighted Wh; expected"):
        ALPHA.plot(compare=[other])
    plt.close("all")
