"""Guards of vibration/layer_design.py for the survivors of its first mutation run (docs/testing.md,
"m19-directive"): the one-sided spectrum's edge bins, a non-default parameter set and weighting
reaching every a_w, a target met exactly, and the reason naming the worse of two targets.

Independent sources: closed forms of records made of single DFT bins (a cosine at bin 1, the
alternating Nyquist sequence, a mean), whose r.m.s. through ``T`` is ``sqrt(sum |T(f)|^2 A^2 / 2)``
(``A^2`` for the Nyquist bin and the mean) with ``T`` from one-frequency ``frequency_response``
calls; the weighting's own ratio ``|W_d(f)| / |W_k(f)|`` on a pure sine; ``exposure()`` of the
set asked for.
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.model import add_layer
from biodyn.vibration.exposure import AccelerationRecord, exposure
from biodyn.vibration.frequency import frequency_response
from biodyn.vibration.layer_design import design_layer, weighted_rms_spectral
from biodyn.vibration.weighting import frequency_weighting

SMALL = (3, 2, 2)


def _abs_t(model, f, p):
    """|T| at the frequencies ``f`` for one set, one call per frequency (not a batch)."""
    return np.array(
        [np.abs(np.asarray(frequency_response(model, np.array([x]), p).transmissibility))[0]
         for x in f]
    )  # fmt: skip


@pytest.mark.parametrize("n", [64, 65])
def test_edge_bins_by_their_closed_form(n):
    """A mean, a cosine at bin 1 and (even n) the alternating Nyquist sequence: the unweighted
    r.m.s. through T is sqrt(m^2 + |T(f1)|^2 a^2 / 2 + |T(fN)|^2 b^2). The grid's ends are the
    first and last bins, so T is exact there (the interpolation weight is 0 or 1)."""
    fas7 = biodyn.models.fas7()
    p = fas7.parameters("beta")
    fs = 64.0
    t = np.arange(n) / fs
    f1 = fs / n
    m, a, b = 0.3, 1.0, 0.8
    x = m + a * np.cos(2 * np.pi * f1 * t)
    if n % 2 == 0:
        x = x + b * (-1.0) ** np.arange(n)
    got = weighted_rms_spectral(fas7, AccelerationRecord.from_array(x, fs), p, "none")[0]
    t1 = _abs_t(fas7, [f1], p)[0]
    want2 = m**2 + t1**2 * a**2 / 2
    if n % 2 == 0:
        want2 = want2 + _abs_t(fas7, [fs / 2], p)[0] ** 2 * b**2
    np.testing.assert_allclose(got, np.sqrt(want2), rtol=1e-9)


@pytest.mark.parametrize("n", [1024, 1025])
def test_the_highest_bin_below_nyquist_counts_twice(n):
    """A cosine at the last bin below Nyquist: a_w = |T(f)| A / sqrt 2. The bin lies inside the
    grid, where |T|^2 is interpolated in log f (512 log-spaced points over 1/16-32 Hz: 1.2 %
    steps, 1e-3 allowed); counted once it would be 29 % low."""
    fas7 = biodyn.models.fas7()
    p = fas7.parameters("beta")
    fs = 64.0
    top = (n - 1) // 2 * fs / n
    x = 0.6 * np.cos(2 * np.pi * top * np.arange(n) / fs)
    got = weighted_rms_spectral(fas7, AccelerationRecord.from_array(x, fs), p, "none")[0]
    np.testing.assert_allclose(got, _abs_t(fas7, [top], p)[0] * 0.6 / np.sqrt(2), rtol=1e-3)


def test_a_bin_inside_the_grid_is_interpolated_within_its_bound():
    """A cosine at bin 7 of 64: |T|^2 interpolated in log f between grid points 1.3 % apart at
    most (600 log-spaced over 1-32 Hz: 0.6 % steps): |T|^2 of fas7 changes by less than 1 % over
    such a step below its resonances (the second route, one frequency: exact)."""
    fas7 = biodyn.models.fas7()
    p = fas7.parameters("alpha")
    fs, n = 64.0, 64
    t = np.arange(n) / fs
    x = np.cos(2 * np.pi * 7.0 * t)
    got = weighted_rms_spectral(fas7, AccelerationRecord.from_array(x, fs), p, "none")[0]
    np.testing.assert_allclose(got, _abs_t(fas7, [7.0], p)[0] / np.sqrt(2), rtol=1e-3)


def _sine(f0, amp, fs=1000.0, cycles=64, source="sine record"):
    n = round(cycles * fs / f0)
    t = np.arange(n) / fs
    return AccelerationRecord(t, amp * np.sin(2 * np.pi * f0 * t), fs, source)


def test_the_set_and_the_weighting_asked_for_reach_every_a_w():
    """design_layer(params="beta", weighting="Wd") on a 16 Hz sine: every candidate's a_w is
    |T W_d| A / sqrt 2 of that candidate with beta (not alpha, the default; not W_k: the ratio
    to the W_k design is |W_d(16)| / |W_k(16)| on every row), the values without and with the
    layer those of exposure() with beta and W_d, and the result says W_d and the record."""
    fas7 = biodyn.models.fas7()
    rec = _sine(16.0, 1.0, source="my sine")
    beta = fas7.parameters("beta")
    res = design_layer(fas7, rec, {"toes": 0.02}, "beta", weighting="Wd", grid=SMALL)
    wk = design_layer(fas7, rec, {"toes": 0.02}, "beta", grid=SMALL)
    ratio = abs(frequency_weighting("Wd", np.array([16.0]))[0]) / abs(
        frequency_weighting("Wk", np.array([16.0]))[0]
    )
    assert abs(ratio - 1) > 0.3  # the weightings differ at 16 Hz
    np.testing.assert_allclose(res.grid[:, 3:] / wk.grid[:, 3:], ratio, rtol=1e-9)
    i = 5
    k, c, m = res.grid[i, :3]
    lm = add_layer(fas7, stiffness=k, damping=c, mass=m)
    wd16 = abs(frequency_weighting("Wd", np.array([16.0]))[0])
    want = wd16 * _abs_t(lm, [16.0], np.concatenate([beta, [k, c]]))[0] / np.sqrt(2)
    np.testing.assert_allclose(res.grid[i, 3:], want, rtol=2e-3)  # the |T|^2 grid's interpolation
    np.testing.assert_allclose(
        res.rms_without_ms2, exposure(fas7, rec, beta, weighting="Wd").rms_ms2[1:], rtol=1e-12
    )
    assert not res.met_without_layer
    lm = add_layer(fas7, stiffness=res.stiffness_n_m, damping=res.damping_ns_m, mass=res.mass_kg)
    p = np.concatenate([beta, [res.stiffness_n_m, res.damping_ns_m]])
    np.testing.assert_allclose(
        res.rms_with_ms2, exposure(lm, rec, p, weighting="Wd").rms_ms2[1:], rtol=1e-12
    )
    assert res.weighting == "Wd" and res.record_source == "my sine"
    assert res.to_dict()["weighting"] == "Wd" and res.to_dict()["record"] == "my sine"


def test_a_target_met_exactly_is_met():
    """A target equal to the lowest toes a_w of the grid: that candidate's margin is exactly 1
    (x / x), the Directive-style "<=" of the targets: met, by that candidate."""
    fas7 = biodyn.models.fas7()
    rec = _sine(16.0, 1.0)
    first = design_layer(fas7, rec, {"toes": 10.0}, grid=SMALL)
    col = 3 + first.locations.index("toes")
    i = int(np.argmin(first.grid[:, col]))
    target = float(first.grid[i, col])
    assert target < first.rms_without_ms2[first.locations.index("toes")]  # a layer is needed
    res = design_layer(fas7, rec, {"toes": target}, grid=SMALL)
    assert res.met and not res.met_without_layer and res.reason == ""
    assert res.weighting == "Wk"  # the default, as the standard spells it
    assert (res.stiffness_n_m, res.damping_ns_m, res.mass_kg) == tuple(first.grid[i, :3])
    # just below it: not met, the same candidate the nearest
    res = design_layer(fas7, rec, {"toes": target * (1 - 1e-9)}, grid=SMALL)
    assert not res.met and (res.stiffness_n_m, res.damping_ns_m) == tuple(first.grid[i, :2])


@pytest.mark.parametrize(
    "targets", [{"toes": 0.05, "midfoot": 0.01}, {"toes": 0.05, "rearfoot": 0.05}]
)
def test_the_reason_names_the_worse_of_two_targets(targets):
    """Two targets no layer meets: the reason names the target the best candidate misses most
    (the smallest target / value), with that target's value and the candidate's a_w there. With
    equal targets the worse is the location of the larger a_w (the second case: not the smaller)."""
    fas7 = biodyn.models.fas7()
    rec = _sine(16.0, 1.0)
    res = design_layer(fas7, rec, targets, grid=SMALL)
    names = list(targets)
    cols = [3 + res.locations.index(n) for n in names]
    tv = np.array(list(targets.values()))
    ratio = tv / res.grid[:, cols]
    best = int(np.argmax(ratio.min(axis=1)))
    worse = int(np.argmin(ratio[best]))
    value = res.grid[best, cols[worse]]
    assert not res.met
    assert res.reason == (
        "no passive layer in K 10000-1e+07 N/m, C 10-5000 N s/m, M 0.05-5 kg brings "
        f"{names[worse]} to {tv[worse]:g} m/s2; the best reaches {value:.4g} m/s2 "
        f"({1 / ratio[best].min():.2f}x the target): the record's weighted content below the "
        "layer's resonance passes unattenuated"
    )
    # and the other order of the targets names the same location
    res2 = design_layer(fas7, rec, dict(reversed(list(targets.items()))), grid=SMALL)
    assert res2.reason == res.reason


def _front(v):
    """Rows of v not dominated by another (all columns minimized), by brute force."""
    return {i for i in range(len(v)) if not np.any(np.all(v <= v[i], 1) & np.any(v < v[i], 1))}


def test_front_of_two_targets_by_brute_force():
    """Two targets: the front of their two columns, on bounds and a record where it has two
    members (so a front of one column, or of the first target against the highest other
    location, would not be it)."""
    from biodyn.vibration.exposure import synthetic_plate_record

    fas7 = biodyn.models.fas7()
    rec = synthetic_plate_record(duration_s=2.0, seed=3)
    bounds = {"K": (3e4, 3e6), "C": (20.0, 2000.0), "M": (0.1, 1.0)}
    two = design_layer(fas7, rec, {"toes": 0.05, "rearfoot": 0.05}, grid=(4, 3, 2), bounds=bounds)
    cols = [3 + two.locations.index("toes"), 3 + two.locations.index("rearfoot")]
    want = _front(two.grid[:, cols])
    assert len(want) == 2 and set(two.pareto.tolist()) == want
    it, others = cols[0], [3 + j for j, n in enumerate(two.locations) if n != "toes"]
    assert _front(np.column_stack([two.grid[:, it], two.grid[:, others].max(axis=1)])) != want


def _hand_made(n_front, n_rows=40):
    """A LayerDesign built by hand (no search): n_rows candidates, the first n_front the front."""
    from biodyn.vibration.layer_design import LayerDesign

    locs = ("rearfoot", "toes")
    i = np.arange(n_rows, dtype=float)
    grid = np.column_stack(
        [1e4 * (1 + i), 10 + i, np.full(n_rows, 0.5), 0.1 + i / 100, 1 - i / 100]
    )
    return LayerDesign(
        targets={"toes": 0.5}, met=True, met_without_layer=False, stiffness_n_m=2e4,
        damping_ns_m=11.0, mass_kg=0.5, locations=locs, rms_without_ms2=np.array([1.0, 2.0]),
        rms_with_ms2=np.array([0.5, 0.5]), transmission_factor=np.array([0.5, 0.25]), grid=grid,
        pareto=np.arange(n_front), weighting="Wk", record_source="hand",
    )  # fmt: skip


@pytest.mark.parametrize(("n_front", "step"), [(1, 1), (5, 1), (23, 1), (24, 2), (36, 3)])
def test_the_trade_off_table_shows_every_front_row_up_to_23_then_about_12(n_front, step):
    """Every row of a front of up to 23 members; above, every (size // 12)-th: 12 to 23 rows."""
    res = _hand_made(n_front)
    lines = res.summary().splitlines()
    i = lines.index("trade-off (Pareto front of the grid; a_w m/s2 by Parseval):")
    rows = lines[i + 2 :]
    want = list(range(0, n_front, step))
    assert len(rows) == len(want)
    for line, j in zip(rows, want, strict=True):
        r = res.grid[j]
        assert line == f"{r[0]:<11.3g} {r[1]:<9.3g} {r[2]:<6.3g} {r[3]:9.4f} {r[4]:9.4f}"


@pytest.mark.parametrize(("source", "title"), [("hand", "layer design, Wk"),
                                               ("a Synthetic one", "layer design, Wk (SYNTHETIC record)")])  # fmt: skip
def test_the_figure_as_a_reader_sees_it(source, title):
    """The grey candidates under the front, drawn with markers joined in order of the target's
    a_w (whatever the order of ``pareto``), the target as a dashed black line, the legend's three
    entries, and the title saying the weighting and (only then) a SYNTHETIC record."""
    from dataclasses import replace

    import matplotlib.colors
    import matplotlib.pyplot as plt

    res = replace(_hand_made(5), pareto=np.array([4, 1, 3, 0, 2]), record_source=source)
    (ax,) = res.plot().axes
    assert ax.get_title() == title and ax.title.get_fontsize() == 9
    sc = ax.collections[0]
    np.testing.assert_array_equal(sc.get_offsets()[:, 0], res.grid[:, 4])
    np.testing.assert_array_equal(sc.get_offsets()[:, 1], res.grid[:, 3])  # the other location
    np.testing.assert_array_equal(sc.get_sizes(), [8])
    np.testing.assert_allclose(sc.get_facecolors()[0], matplotlib.colors.to_rgba("0.7"))
    front, target = ax.get_lines()
    np.testing.assert_array_equal(front.get_xdata(), res.grid[[4, 3, 2, 1, 0], 4])  # toes ascending
    assert (front.get_marker(), front.get_linestyle(), front.get_markersize()) == ("o", "-", 4)
    assert target.get_xdata()[0] == 0.5 and target.get_linestyle() == "--"
    assert target.get_color() == "k" and target.get_linewidth() == 0.8
    leg = ax.get_legend()
    texts = [t.get_text() for t in leg.get_texts()]
    assert texts == ["candidate layers", "Pareto front", "target toes"]
    assert all(t.get_fontsize() == 8 for t in leg.get_texts())
    plt.close("all")


def test_tables_round_trip_every_field_and_name_the_result():
    """from_pandas(to_pandas()) gives back the values without and with the layer (not only the
    factor), a table without attrs is refused with the message in full, and the Dataset names its
    result kind."""
    pytest.importorskip("pandas")
    from biodyn.errors import BiodynError
    from biodyn.vibration.layer_design import LayerDesign

    res = _hand_made(5)
    df = res.to_pandas()
    back = LayerDesign.from_pandas(df)
    np.testing.assert_array_equal(back.rms_without_ms2, [1.0, 2.0])
    np.testing.assert_array_equal(back.rms_with_ms2, [0.5, 0.5])
    np.testing.assert_array_equal(back.transmission_factor, [0.5, 0.25])
    df.attrs.clear()
    with pytest.raises(BiodynError) as e:
        LayerDesign.from_pandas(df)
    assert str(e.value) == "LayerDesign.from_pandas needs the table's attrs (targets, layer)"
    pytest.importorskip("xarray")
    ds = res.to_xarray()
    assert ds.attrs["biodyn_result"] == "LayerDesign"
    assert list(ds.dims) == ["candidate"]


def test_round_trip_of_the_words_and_flags():
    """The weighting, the reason and 'met without a layer' come back from the table."""
    pytest.importorskip("pandas")
    from dataclasses import replace

    from biodyn.vibration.layer_design import LayerDesign

    res = replace(_hand_made(3), weighting="Wd", reason="why not", met_without_layer=True)
    back = LayerDesign.from_pandas(res.to_pandas())
    assert (back.weighting, back.reason, back.met_without_layer) == ("Wd", "why not", True)


def test_a_one_point_grid_is_the_lower_bounds():
    """grid=(1, 1, 1): the only candidate is K, C, M at their lower bounds (np.geomspace of one
    point), and its a_w is that layer's, by the same Parseval route."""
    fas7 = biodyn.models.fas7()
    rec = _sine(16.0, 1.0)
    res = design_layer(fas7, rec, {"toes": 0.01}, grid=(1, 1, 1),
                       bounds={"K": (2e4, 1e6), "C": (50.0, 500.0), "M": (0.2, 2.0)})  # fmt: skip
    np.testing.assert_array_equal(res.grid[:, :3], [[2e4, 50.0, 0.2]])
    lm = add_layer(fas7, stiffness=2e4, damping=50.0, mass=0.2)
    p = np.concatenate([fas7.parameters("alpha"), [2e4, 50.0]])
    np.testing.assert_allclose(res.grid[0, 3:], weighted_rms_spectral(lm, rec, p)[0], rtol=1e-12)


def test_no_target_refused_in_full():
    from biodyn.errors import BiodynError

    with pytest.raises(BiodynError) as e:
        design_layer(biodyn.models.fas7(), _sine(16.0, 1.0), {}, grid=(1, 1, 1))
    assert str(e.value) == "give at least one target, e.g. toes=0.5"


def test_front_of_one_target_against_the_highest_other_by_brute_force():
    """One target: the front of it and the highest other location, on bounds and a record where
    that front has three members and the target column alone one (so a front of the target alone,
    or of the target against itself, would not be it)."""
    from biodyn.vibration.exposure import synthetic_plate_record

    fas7 = biodyn.models.fas7()
    rec = synthetic_plate_record(duration_s=2.0, seed=3)
    bounds = {"K": (3e4, 3e6), "C": (20.0, 2000.0), "M": (0.1, 1.0)}
    one = design_layer(fas7, rec, {"rearfoot": 0.05}, grid=(4, 3, 2), bounds=bounds)
    it = 3 + one.locations.index("rearfoot")
    others = [3 + j for j, n in enumerate(one.locations) if n != "rearfoot"]
    want = _front(np.column_stack([one.grid[:, it], one.grid[:, others].max(axis=1)]))
    assert len(want) == 3 and len(_front(one.grid[:, [it]])) == 1
    assert set(one.pareto.tolist()) == want
