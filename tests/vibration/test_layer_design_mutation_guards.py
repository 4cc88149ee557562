"""Guards of vibration/layer_design.py: Parseval against the inverse FFT, the Pareto front by hand,
the choice by brute force over the reported grid, the refusals, and the result's layouts."""

from __future__ import annotations

import numpy as np
import pytest
from tests.vibration import test_layer_design

from biodyn.errors import BiodynError
from biodyn.model import add_layer
from biodyn.vibration.exposure import AccelerationRecord, exposure
from biodyn.vibration.frequency import frequency_response
from biodyn.vibration.layer_design import (
    DEFAULT_BOUNDS,
    LayerDesign,
    _pareto,
    design_layer,
    weighted_rms_spectral,
)
from biodyn.vibration.weighting import frequency_weighting

# the model and the record: test_layer_design's fixtures (shared, not copied)
fas7, record = test_layer_design.fas7, test_layer_design.record

SMALL = (3, 2, 2)


def _rms_by_inverse_fft(model, rec, p, weighting):
    """Second route: T W A on every bin (T exact there, no grid), back to time, r.m.s. of it."""
    a = rec.acceleration_ms2
    n = a.size
    spec = np.fft.rfft(a)
    f = np.fft.rfftfreq(n, 1.0 / rec.fs_hz)
    t = np.ones((f.size, len(model.output_names)), dtype=complex)  # T(0) = 1 (static)
    t[1:] = np.asarray(frequency_response(model, f[1:], p).transmissibility)
    w = np.ones(f.size) if weighting == "none" else np.abs(frequency_weighting(weighting, f))
    y = np.fft.irfft(t * (w * spec)[:, None], n, axis=0)
    return np.sqrt(np.mean(y**2, axis=0))


@pytest.mark.parametrize("n", [401, 400])  # odd and even: the Nyquist bin counted once
def test_parseval_equals_the_inverse_fft_r_m_s(fas7, n):
    # 40 Hz: the Nyquist bin (20 Hz) carries power through the model; a mean (DC) passes with
    # T(0) = 1 unweighted; a fine grid (n_grid above the bins) so the interpolation is < 1e-4
    rng = np.random.default_rng(3)
    rec = AccelerationRecord.from_array(0.7 + rng.standard_normal(n), 40.0)
    lm = add_layer(fas7, stiffness=5e4, damping=200.0, mass=0.5)
    p = np.stack([lm.parameters("alpha"), lm.parameters("beta")])
    got = weighted_rms_spectral(lm, rec, p, "none", n_grid=4000)
    assert got.shape == (2, len(lm.output_names))
    for i in range(2):
        np.testing.assert_allclose(got[i], _rms_by_inverse_fft(lm, rec, p[i], "none"), rtol=2e-3)
    got = weighted_rms_spectral(lm, rec, p[0], "Wk", n_grid=4000)
    np.testing.assert_allclose(got[0], _rms_by_inverse_fft(lm, rec, p[0], "Wk"), rtol=2e-3)


def test_pareto_front_by_hand():
    v = np.array([[1.0, 2.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0], [0.5, 3.0], [3.0, 3.0]])
    # (2, 2) is dominated by (1, 2); (3, 3) by all; equal rows do not dominate each other
    np.testing.assert_array_equal(_pareto(v), [0, 1, 3, 4])
    np.testing.assert_array_equal(_pareto(np.array([[1.0], [1.0], [2.0]])), [0, 1])


def test_default_bounds():
    assert DEFAULT_BOUNDS == {"K": (1e4, 1e7), "C": (10.0, 5e3), "M": (0.05, 5.0)}


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"bounds": {"Q": (1.0, 2.0)}}, "bounds take K, C and M; got 'Q'"),
        ({"bounds": {"K": (0.0, 1e5)}}, r"bound K must be 0 < low <= high; got 0\.\.100000"),
        ({"bounds": {"C": (5.0, 1.0)}}, r"bound C must be 0 < low <= high; got 5\.\.1"),
        ({"bounds": {"M": (0.1, np.inf)}}, "bound M must be"),
        ({"bounds": {"M": (np.nan, 1.0)}}, "bound M must be"),
    ],
)
def test_bounds_refused(fas7, record, kw, match):
    with pytest.raises(BiodynError, match=match):
        design_layer(fas7, record, {"toes": 0.3}, grid=SMALL, **kw)


@pytest.mark.parametrize(
    ("targets", "match"),
    [
        ({"heel": 0.3}, "unknown target location 'heel'; known: rearfoot, midfoot, forefoot"),
        ({"toes": 0.0}, r"target toes must be a positive a_w in m/s\^2; got 0\.0"),
        ({"toes": -1.0}, "target toes must be a positive"),
        ({"toes": float("nan")}, "target toes must be a positive"),
        ({}, "give at least one target, e.g. toes=0.5"),
    ],
)
def test_targets_refused(fas7, record, targets, match):
    with pytest.raises(BiodynError, match=match):
        design_layer(fas7, record, targets, grid=SMALL)


def test_equal_bounds_and_a_target_equal_to_the_value_without_a_layer(fas7, record):
    without = exposure(fas7, record).rms_ms2[1:]
    toes = fas7.output_names.index("toes")
    # a target equal to the a_w without a layer is met (<=); one bound with low == high
    res = design_layer(fas7, record, {"toes": float(without[toes])}, grid=SMALL,
                       bounds={"K": (1e5, 1e5)})  # fmt: skip
    assert res.met_without_layer and res.met
    assert np.isnan(res.damping_ns_m) and np.isnan(res.mass_kg)
    np.testing.assert_array_equal(res.rms_with_ms2, without)
    np.testing.assert_array_equal(res.grid[:, 0], 1e5)


@pytest.fixture(scope="module")
def two(fas7, record):
    return design_layer(fas7, record, {"toes": 0.35, "midfoot": 0.5}, grid=(4, 3, 2))


def test_the_grid_and_the_choice_by_brute_force(fas7, record, two):
    res = two
    # the default bounds, log-spaced: K 1e4, 1e5, 1e6, 1e7; C 10, sqrt(10 * 5000), 5000; M 0.05, 5
    assert res.grid.shape == (4 * 3 * 2, 3 + 5)
    np.testing.assert_allclose(np.unique(res.grid[:, 0]), [1e4, 1e5, 1e6, 1e7], rtol=1e-12)
    np.testing.assert_allclose(np.unique(res.grid[:, 1]), [10.0, np.sqrt(5e4), 5e3], rtol=1e-12)
    np.testing.assert_allclose(np.unique(res.grid[:, 2]), [0.05, 5.0], rtol=1e-12)
    # every row's a_w is that of its own layer (Parseval of the same record)
    i = 7
    k, c, m = res.grid[i, :3]
    lm = add_layer(fas7, stiffness=k, damping=c, mass=m)
    p = np.concatenate([fas7.parameters("alpha"), [k, c]])
    np.testing.assert_allclose(res.grid[i, 3:], weighted_rms_spectral(lm, record, p)[0], rtol=1e-9)
    cols = [3 + res.locations.index("toes"), 3 + res.locations.index("midfoot")]
    margin = np.min(np.array([0.35, 0.5]) / res.grid[:, cols], axis=1)
    best = res.grid[np.argmax(margin)]
    assert (res.stiffness_n_m, res.damping_ns_m, res.mass_kg) == tuple(best[:3])
    assert res.met is bool(margin.max() >= 1.0) and res.reason == ""
    # with the layer: the time-domain exposure of the chosen layer
    lm = add_layer(fas7, stiffness=best[0], damping=best[1], mass=best[2])
    want = exposure(lm, record, np.concatenate([fas7.parameters("alpha"), best[:2]])).rms_ms2[1:]
    np.testing.assert_allclose(res.rms_with_ms2, want, rtol=1e-12)
    np.testing.assert_allclose(res.transmission_factor, want / res.rms_without_ms2, rtol=1e-12)


def test_one_target_front_is_against_the_highest_other_location(fas7, record):
    res = design_layer(fas7, record, {"toes": 0.01}, grid=SMALL)
    it = 3 + res.locations.index("toes")
    others = [3 + j for j, n in enumerate(res.locations) if n != "toes"]
    v = np.column_stack([res.grid[:, it], res.grid[:, others].max(axis=1)])
    front = {i for i in range(len(v)) if not np.any(np.all(v <= v[i], 1) & np.any(v < v[i], 1))}
    assert set(res.pareto.tolist()) == front
    # the reason, figure by figure: the bounds, the target, the best a_w and its ratio
    best = res.grid[:, it].min()
    assert res.reason == (
        "no passive layer in K 10000-1e+07 N/m, C 10-5000 N s/m, M 0.05-5 kg brings toes to "
        f"0.01 m/s2; the best reaches {best:.4g} m/s2 ({best / 0.01:.2f}x the target): the "
        "record's weighted content below the layer's resonance passes unattenuated"
    )
    assert not res.met
    text = res.summary()
    assert f"not met: {res.reason}" in text
    assert f"nearest: K = {res.stiffness_n_m:.4g} N/m" in text
    assert repr(res).startswith("<LayerDesign toes<=0.01: not met, K ")


def test_layouts(two, tmp_path):
    res = two
    d = res.to_dict()
    assert d["targets_ms2"] == {"toes": 0.35, "midfoot": 0.5} and d["weighting"] == "Wk"
    assert d["record"] == res.record_source and d["met"] is True
    assert d["met_without_layer"] is False and d["reason"] == ""
    assert d["layer"] == {"stiffness_n_m": res.stiffness_n_m, "damping_ns_m": res.damping_ns_m,
                          "mass_kg": res.mass_kg}  # fmt: skip
    for key, arr in (("rms_without_ms2", res.rms_without_ms2), ("rms_with_ms2", res.rms_with_ms2),
                     ("transmission_factor", res.transmission_factor)):  # fmt: skip
        assert d[key] == dict(zip(res.locations, arr.tolist(), strict=True))
    i = int(res.pareto[0])
    row = {"stiffness_n_m": res.grid[i, 0], "damping_ns_m": res.grid[i, 1],
           "mass_kg": res.grid[i, 2]} | {f"{n}_ms2": res.grid[i, 3 + j]
                                          for j, n in enumerate(res.locations)}  # fmt: skip
    assert d["pareto"][0] == row and len(d["pareto"]) == res.pareto.size
    text = res.summary().splitlines()
    assert (
        text[0]
        == f"layer design for toes <= 0.35, midfoot <= 0.5 m/s2 (Wk a_w) on {res.record_source}"
    )
    assert text[1].startswith(f"met by K = {res.stiffness_n_m:.4g} N/m, C = {res.damping_ns_m:.4g}")
    j = res.locations.index("toes")
    assert text[3 + j] == (
        f"{'toes':<14s} {res.rms_without_ms2[j]:11.4g} {res.rms_with_ms2[j]:9.4g} "
        f"{res.transmission_factor[j]:20.3f}"
    )
    assert repr(res) == (
        f"<LayerDesign toes<=0.35,midfoot<=0.5: met, K {res.stiffness_n_m:.3g} N/m, "
        f"C {res.damping_ns_m:.3g} N s/m, M {res.mass_kg:.3g} kg>"
    )
    assert res._title() == "LayerDesign (Wk)"
    rows = dict(res._summary_rows())
    assert rows["met"] == "True" and rows["record"] == res.record_source
    assert rows["toes"] == (
        f"a_w {res.rms_without_ms2[j]:.4g} -> {res.rms_with_ms2[j]:.4g} m/s2 "
        f"(factor {res.transmission_factor[j]:.3f})"
    )


def test_pandas_round_trip_and_xarray(two):
    pytest.importorskip("pandas")
    res = two
    df = res.to_pandas()
    assert list(df.columns[:3]) == ["stiffness_n_m", "damping_ns_m", "mass_kg"]
    np.testing.assert_array_equal(df["toes_ms2"], res.grid[:, 3 + res.locations.index("toes")])
    assert df["pareto"].sum() == res.pareto.size
    back = LayerDesign.from_pandas(df)
    np.testing.assert_array_equal(back.grid, res.grid)
    np.testing.assert_array_equal(back.pareto, res.pareto)
    np.testing.assert_allclose(back.transmission_factor, res.transmission_factor, rtol=1e-12)
    for name in ("targets", "met", "met_without_layer", "stiffness_n_m", "damping_ns_m",
                 "mass_kg", "locations", "weighting", "record_source", "reason"):  # fmt: skip
        assert getattr(back, name) == getattr(res, name), name
    df.attrs.pop("targets")
    with pytest.raises(BiodynError, match=r"attrs \(targets, layer\)"):
        LayerDesign.from_pandas(df)
    pytest.importorskip("xarray")
    ds = res.to_xarray()
    np.testing.assert_array_equal(ds["candidate"].values, np.arange(res.grid.shape[0]))
    np.testing.assert_array_equal(ds["pareto"].values.nonzero()[0], res.pareto)


def test_plot_axes(two):
    import matplotlib.pyplot as plt

    res = two
    h = res.plot()
    (ax,) = h.axes
    assert ax.get_xlabel() == "toes a_w (m/s$^2$)" and ax.get_ylabel() == "midfoot a_w (m/s$^2$)"
    assert ax.get_title() == "layer design, Wk (SYNTHETIC record)"
    line = ax.get_lines()[0]
    order = res.pareto[np.argsort(res.grid[res.pareto, 3 + res.locations.index("toes")])]
    np.testing.assert_array_equal(
        line.get_xdata(), res.grid[order, 3 + res.locations.index("toes")]
    )
    np.testing.assert_array_equal(
        line.get_ydata(), res.grid[order, 3 + res.locations.index("midfoot")]
    )
    assert ax.get_lines()[1].get_xdata()[0] == 0.35  # the target's line
    plt.close("all")


def test_summary_trade_off_table_line_by_line(two):
    res = two
    lines = res.summary().splitlines()
    i = lines.index("trade-off (Pareto front of the grid; a_w m/s2 by Parseval):")
    assert (
        lines[i - 1] == ""
        and lines[2] == "location        a_w without  a_w with  transmission factor"
    )
    assert lines[i + 1] == "K N/m       C N s/m   M kg   " + " ".join(
        f"{n:>9s}" for n in res.locations
    )
    # every row of the front when it has fewer than 24 members (a step of size // 12 otherwise)
    step = max(1, res.pareto.size // 12)
    rows = res.pareto[::step]
    assert len(lines) == i + 2 + rows.size
    for line, j in zip(lines[i + 2 :], rows, strict=True):
        r = res.grid[j]
        assert line == f"{r[0]:<11.3g} {r[1]:<9.3g} {r[2]:<6.3g} " + " ".join(
            f"{v:9.4f}" for v in r[3:]
        )


def test_met_without_a_layer_in_words(fas7, record):
    res = design_layer(fas7, record, {"toes": 10.0}, grid=(2, 2, 2))
    assert res.summary().splitlines()[1] == "every target is already met without a layer"
    assert repr(res).startswith("<LayerDesign toes<=10: met without a layer, K nan N/m")


def test_plot_one_target_against_the_highest_other_location(fas7, record):
    import matplotlib.pyplot as plt
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    res = design_layer(fas7, record, {"toes": 0.01}, grid=(3, 2, 2))
    (ax,) = res.plot().axes
    assert tuple(ax.figure.get_size_inches()) == (6.0, 4.0)
    assert isinstance(ax.figure.get_layout_engine(), ConstrainedLayoutEngine)
    assert ax.get_ylabel() == "highest other location a_w (m/s$^2$)"
    it = 3 + res.locations.index("toes")
    others = [3 + j for j, n in enumerate(res.locations) if n != "toes"]
    order = res.pareto[np.argsort(res.grid[res.pareto, it])]
    line = ax.get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), res.grid[order, it])
    np.testing.assert_array_equal(line.get_ydata(), res.grid[np.ix_(order, others)].max(axis=1))
    np.testing.assert_array_equal(
        ax.collections[0].get_offsets()[:, 1], res.grid[:, others].max(axis=1)
    )
    plt.close("all")
