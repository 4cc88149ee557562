"""Guards of vibration/directive.py against the Directive 2002/44/EC's and ISO 2631-1's numbers.

The action and limit values (Article 3: whole-body 0.5 / 1.15 m/s^2 A(8), 9.1 / 21 m/s^1.75 VDV;
hand-arm 2.5 / 5 m/s^2), the multiplying factors (Annex B, ISO 2631-1 7.2.3: 1.4, 1.4, 1), the rule
"exceeds" (a value equal to the action value does not exceed it), and the closed forms of a weighted
sine: a_w = |W(f)| A / sqrt 2, VDV = |W| A (3 T / 8)^(1/4) over whole periods,
A(8) = a_w (T_e / 8 h)^(1/2), VDV of the day = VDV (T_e / T)^(1/4).
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError
from biodyn.vibration.directive import (
    HAND_ARM,
    K_HEALTH,
    WHOLE_BODY,
    TriaxialExposure,
    directive_verdict,
    exposure_axes,
)
from biodyn.vibration.weighting import frequency_weighting

FS = 1000.0


def test_the_directives_values_and_factors():
    # Directive 2002/44/EC Article 3 and Annex B; ISO 2631-1:1997 7.2.3
    assert WHOLE_BODY == {"a8_action": 0.5, "a8_limit": 1.15, "vdv_action": 9.1, "vdv_limit": 21.0}
    assert HAND_ARM == {"a8_action": 2.5, "a8_limit": 5.0}
    assert K_HEALTH == {"x": 1.4, "y": 1.4, "z": 1.0}


@pytest.mark.parametrize(
    ("a8", "vdv", "action", "limit"),
    [
        (0.5, 1.0, False, False),  # equal to the action value: does not exceed it
        (0.5000001, 1.0, True, False),
        (1.15, 1.0, True, False),  # equal to the limit value
        (1.1500001, 1.0, True, True),
        (0.1, 9.1, False, False),
        (0.1, 9.1000001, True, False),
        (0.1, 21.0, True, False),
        (0.1, 21.000001, True, True),
    ],
)
def test_whole_body_verdict_at_each_value(a8, vdv, action, limit):
    # z carries k = 1, so the daily values are the given ones exactly; each measure alone
    v = directive_verdict({"z": a8}, {"z": vdv})
    assert v["a8_ms2"] == a8 and v["vdv_ms175"] == vdv
    assert v["exceeds_action"] is action and v["exceeds_limit"] is limit
    assert v["basis"] == "z (k=1)"


@pytest.mark.parametrize(
    ("a", "action", "limit"),
    [((1.5, 2.0), False, False),  # sqrt(1.5^2 + 2^2) = 2.5: equal to the action value
     ((1.5, 2.1), True, False), ((3.0, 4.0), True, False),  # 5: equal to the limit value
     ((3.0, 4.0001), True, True)],
)  # fmt: skip
def test_hand_arm_verdict_is_the_vector_sum_against_2_5_and_5(a, action, limit):
    v = directive_verdict({"x": a[0], "y": a[1]}, {"x": 99.0, "y": 99.0}, hand_arm=True)
    assert v["a8_ms2"] == pytest.approx(np.hypot(*a), rel=1e-15)
    assert v["exceeds_action"] is action and v["exceeds_limit"] is limit
    assert v["vdv_ms175"] is None  # no VDV for hand-arm: the 99 VDV never counts
    assert v["basis"] == "a_hv, vector sum of x, y (W_h)"


def test_the_dominant_axis_carries_its_k_factor():
    # 1.4 * 0.4 = 0.56 > 0.5 for y (the highest k a_w), though z = 0.5 is larger unweighted
    v = directive_verdict({"x": 0.1, "y": 0.4, "z": 0.5}, {"x": 1.0, "y": 2.0, "z": 7.0})
    assert v["basis"] == "y (k=1.4) for A(8), z (k=1) for VDV"
    assert v["a8_ms2"] == pytest.approx(1.4 * 0.4, rel=1e-15)
    assert v["vdv_ms175"] == pytest.approx(7.0, rel=1e-15)
    assert v["exceeds_action"] is True and v["exceeds_limit"] is False
    # VDV dominated by x through k: 1.4 * 7 = 9.8 > 9.1 (action), z's 9.0 alone would not
    v = directive_verdict({"x": 0.1, "z": 0.3}, {"x": 7.0, "z": 9.0})
    assert v["basis"] == "z (k=1) for A(8), x (k=1.4) for VDV"
    assert v["vdv_ms175"] == pytest.approx(9.8, rel=1e-15) and v["exceeds_action"] is True
    # 1.4 * 16 = 22.4 > 21: over the limit through the k factor only
    v = directive_verdict({"y": 0.1}, {"y": 16.0})
    assert v["exceeds_limit"] is True and v["basis"] == "y (k=1.4)"


def _sines(axes, amp, freq, seconds):
    t = np.arange(int(seconds * FS)) / FS
    return np.column_stack([amp[a] * np.sin(2 * np.pi * freq[a] * t) for a in axes])


def _by_hand(weight, a, f, seconds, duration_h):
    h = abs(frequency_weighting(weight, f))
    rms = h * a / np.sqrt(2)
    vdv = h * a * (3 * seconds / 8) ** 0.25
    return rms, vdv, rms * np.sqrt(duration_h / 8), vdv * (duration_h * 3600 / seconds) ** 0.25


@pytest.fixture(scope="module")
def fas7():
    return biodyn.models.fas7()


@pytest.fixture
def tri(fas7):
    # columns in the order z, y, x: each axis taken from its own column; 2 h of exposure. Built
    # in every test (not once per module): mutmut runs, for a mutant, only the tests that called
    # the mutated function, and a module fixture's call counts for the first test only
    amp, freq = {"x": 0.2, "y": 0.8, "z": 0.4}, {"x": 2.0, "y": 4.0, "z": 8.0}
    x = _sines(("z", "y", "x"), amp, freq, 40.0)
    res = exposure_axes(fas7, np.array_split(x, 5), FS, axes=("z", "y", "x"), duration_h=2.0,
                        params_label="lbl", source="src.csv")  # fmt: skip
    return res, amp, freq


def test_horizontal_axes_by_the_closed_forms_of_a_sine(tri):
    res, amp, freq = tri
    assert res.axes == ("y", "x", "z") and res.hand_arm is False
    for ax in ("x", "y"):
        h = res.horizontal[ax]
        rms, vdv, a8, vdv_day = _by_hand("Wd", amp[ax], freq[ax], 40.0, 2.0)
        assert h["weighting"] == "Wd" and h["at"] == "plate"
        # the causal filter's start-up over 40 s and the bilinear map (< 0.1 % below 10 Hz): 1 %
        assert h["rms_ms2"] == pytest.approx(rms, rel=0.01), ax
        assert h["vdv_ms175"] == pytest.approx(vdv, rel=0.01), ax
        assert h["crest_factor"] >= np.sqrt(2) * 0.99, ax  # a sine's; the start-up adds peak
        # 1 s windows of whole periods give a_w, but the filter's start-up raises the first ones
        # (measured +4.3 % on x at 2 Hz): between a_w and 8 % above it
        assert rms * 0.99 <= h["mtvv_ms2"] <= rms * 1.08, ax
        # the scalings to the day are exact given the record's values
        assert h["a8_ms2"] == pytest.approx(h["rms_ms2"] * 0.5, rel=1e-12)
        assert h["a8_ms2"] == pytest.approx(a8, rel=0.01)
        assert h["vdv_exposure_ms175"] == pytest.approx(h["vdv_ms175"] * 180.0**0.25, rel=1e-12)
        assert h["vdv_exposure_ms175"] == pytest.approx(vdv_day, rel=0.01)


def test_the_verdict_and_a_v_at_every_location(tri):
    res, _amp, _freq = tri
    d = res.to_dict()
    v = res.vertical
    hx, hy = res.horizontal["x"], res.horizontal["y"]
    for i, name in enumerate(v.locations):
        loc = d["plate"] if i == 0 else d["locations"][name]
        a_v = np.sqrt((1.4 * hx["rms_ms2"]) ** 2 + (1.4 * hy["rms_ms2"]) ** 2 + v.rms_ms2[i] ** 2)
        assert loc["a_v_ms2"] == pytest.approx(a_v, rel=1e-12), name
        want = directive_verdict(
            {"x": hx["a8_ms2"], "y": hy["a8_ms2"], "z": float(v.a8_ms2[i])},
            {"x": hx["vdv_exposure_ms175"], "y": hy["vdv_exposure_ms175"],
             "z": float(v.vdv_exposure_ms175[i])},
        )  # fmt: skip
        assert loc["directive"] == want, name
    # y: 1.4 * |Wd(4)| 0.8 / sqrt 2 = 0.40 against z's |Wk(8)| 0.4 / sqrt 2 = 0.29 at the plate
    assert d["plate"]["directive"]["basis"].startswith("y (k=1.4)")
    assert d["axes"]["z"] == {"weighting": "Wk", "at": "plate and every location"}
    assert d["axes"]["x"]["weighting"] == "Wd"
    assert d["horizontal_axes"] == "measured at the plate; the model is vertical"


def test_the_vertical_provenance_and_text(tri):
    res, _amp, _freq = tri
    v = res.vertical
    assert (res.weighting, res.method) == (v.weighting, v.method) == ("Wk", "filter")
    assert res.model_name == v.model_name == "fas7"
    assert res.params_label == "lbl" and res.record_source == "src.csv"
    assert res.duration_s == pytest.approx(40.0, abs=2.5 / FS)
    assert res.exposure_duration_h == 2.0
    assert repr(res).startswith("<TriaxialExposure y,x,z <")
    assert res._title() == "TriaxialExposure fas7 lbl (y,x,z)"
    rows = dict(res._summary_rows())
    assert rows["axis x (plate)"] == f"a_w {res.horizontal['x']['rms_ms2']:.4g} m/s2"
    text = res.summary()
    assert "Directive 2002/44/EC, whole-body (highest k a_w):" in text
    assert f"axis y at the plate (Wd): a_w {res.horizontal['y']['rms_ms2']:.4g} m/s2" in text
    d = res.to_dict()
    for name in v.locations:
        loc = d["plate"] if name == v.locations[0] else d["locations"][name]
        dv = loc["directive"]
        verdict = f"{'YES' if dv['exceeds_action'] else 'no':>7s} "
        line = [s for s in text.splitlines() if s.startswith(f"{name:<14s} ")][-1]  # the verdicts
        assert f"{dv['a8_ms2']:12.4g}" in line and f"{dv['vdv_ms175']:.4g}" in line
        assert verdict in line and line.endswith(dv["basis"])


def test_pandas_and_xarray_keep_the_horizontal_axes(tri):
    pytest.importorskip("pandas")
    res, _amp, _freq = tri
    df = res.to_pandas()
    assert df.attrs["horizontal"] == res.horizontal and df.attrs["hand_arm"] is False
    back = TriaxialExposure.from_pandas(df)
    assert back.horizontal == res.horizontal and back.hand_arm is False
    np.testing.assert_allclose(back.vertical.rms_ms2, res.vertical.rms_ms2, rtol=1e-12)
    df.attrs.pop("horizontal")
    with pytest.raises(BiodynError, match=r"attrs \(horizontal\)"):
        TriaxialExposure.from_pandas(df)
    pytest.importorskip("xarray")
    ds = res.to_xarray()
    assert ds.attrs["biodyn_result"] == "TriaxialExposure" and ds.attrs["hand_arm"] is False
    assert ds.attrs["horizontal"] == res.horizontal


def test_hand_arm_weights_every_axis_wh_and_sums_them(fas7):
    amp, freq = {"x": 3.0, "y": 2.0, "z": 2.0}, {"x": 16.0, "y": 16.0, "z": 16.0}
    # W_h's filter meets ISO 8041-1 from 20 kHz: 2 s (32 periods) at 20 kHz
    t = np.arange(40000) / 20000.0
    x = np.column_stack([amp[a] * np.sin(2 * np.pi * freq[a] * t) for a in ("x", "y", "z")])
    res = exposure_axes(fas7, [x], 20000.0, weighting="Wh", duration_h=8.0)
    assert res.hand_arm is True
    d = res.to_dict()
    for ax in ("x", "y"):
        h = res.horizontal[ax]
        assert h["weighting"] == "Wh"
        rms = abs(frequency_weighting("Wh", 16.0)) * amp[ax] / np.sqrt(2)
        assert h["rms_ms2"] == pytest.approx(rms, rel=0.02), ax
        assert h["a8_ms2"] == pytest.approx(h["rms_ms2"], rel=1e-12)  # 8 h: A(8) = a_w
    dv = d["plate"]["directive"]
    a_hv = np.sqrt(res.horizontal["x"]["a8_ms2"] ** 2 + res.horizontal["y"]["a8_ms2"] ** 2
                   + res.vertical.a8_ms2[0] ** 2)  # fmt: skip
    assert dv["a8_ms2"] == pytest.approx(a_hv, rel=1e-12) and dv["vdv_ms175"] is None
    assert dv["basis"] == "a_hv, vector sum of x, y, z (W_h)"
    text = res.summary()
    assert "Directive 2002/44/EC, hand-arm (vector sum, W_h):" in text
    plate = [s for s in text.splitlines() if s.startswith("plate ")][-1]
    assert f"{'-':>12s}" in plate  # no VDV for hand-arm


def test_vertical_only_and_no_duration(fas7):
    x = _sines(("z",), {"z": 1.0}, {"z": 8.0}, 10.0)
    res = exposure_axes(fas7, [x], FS, axes=("z",))
    assert res.horizontal == {} and res.axes == ("z",)
    d = res.to_dict()
    assert "directive" not in d["plate"]
    assert d["plate"]["a_v_ms2"] == pytest.approx(res.vertical.rms_ms2[0], rel=1e-12)
    assert "give --duration-h for the Directive's daily exposure and verdicts" in res.summary()
    # with horizontal axes but no duration: no day values on them
    x = _sines(("x", "z"), {"x": 1.0, "z": 1.0}, {"x": 2.0, "z": 8.0}, 10.0)
    res = exposure_axes(fas7, [x], FS, axes=("x", "z"))
    assert "a8_ms2" not in res.horizontal["x"] and "vdv_exposure_ms175" not in res.horizontal["x"]


@pytest.mark.parametrize("axes", [("x", "x", "z"), ("z", "w"), ("x", "y")])
def test_axes_must_be_distinct_letters_with_z(fas7, axes):
    with pytest.raises(BiodynError, match="distinct letters among x, y, z and include z") as e:
        exposure_axes(fas7, [np.zeros((10, len(axes)))], FS, axes=axes)
    assert str(e.value).endswith(f"got {','.join(axes)}")


def test_plot_draws_on_the_given_axes(tri):
    import matplotlib.pyplot as plt

    res, _amp, _freq = tri
    fig, ax = plt.subplots()
    h = res.plot(ax)
    assert h.figure is fig and list(h.axes) == [ax]  # the vertical bar chart, on this ax
    assert len(ax.patches) == 2 * len(res.vertical.locations)  # a_w and MTVV per location
    plt.close("all")


def test_from_pandas_keeps_the_hand_arm_rule(fas7):
    pytest.importorskip("pandas")
    t = np.arange(40000) / 20000.0
    x = np.column_stack([np.sin(2 * np.pi * 16 * t)] * 2)
    res = exposure_axes(fas7, [x], 20000.0, axes=("x", "z"), weighting="Wh", params="beta")
    assert res.weighting == "Wh" and res.vertical.weighting == "Wh"
    df = res.to_pandas()
    assert TriaxialExposure.from_pandas(df).hand_arm is True
    df.attrs.pop("hand_arm")  # a table written before the rule was kept: whole-body
    assert TriaxialExposure.from_pandas(df).hand_arm is False
    df.attrs.pop("horizontal")
    with pytest.raises(BiodynError) as e:
        TriaxialExposure.from_pandas(df)
    assert str(e.value) == "TriaxialExposure.from_pandas needs the table's attrs (horizontal)"


def test_params_and_the_default_window_reach_the_vertical(fas7):
    # x: a 4 Hz sine of amplitude 1 with a 1 s burst of amplitude 3 (whole periods); z a sine.
    # MTVV with the default 1 s window is the burst's a_w, 3 |Wd(4)| / sqrt 2 (a 2 s window
    # would give sqrt((9 + 1) / 2) |Wd(4)| / sqrt 2); the filter's settling inside the burst: 3 %
    t = np.arange(int(12 * FS)) / FS
    ampx = np.where((t >= 6.0) & (t < 7.0), 3.0, 1.0)
    x = np.column_stack([ampx * np.sin(2 * np.pi * 4 * t), np.sin(2 * np.pi * 8 * t)])
    res = exposure_axes(fas7, [x], FS, axes=("x", "z"), params="beta", source="r.csv")
    mtvv = 3 * abs(frequency_weighting("Wd", 4.0)) / np.sqrt(2)
    assert res.horizontal["x"]["mtvv_ms2"] == pytest.approx(mtvv, rel=0.03)
    alpha = exposure_axes(fas7, [x], FS, axes=("x", "z"))
    # beta's soft tissues differ from alpha's: the vertical at the feet differs
    assert np.max(np.abs(res.vertical.rms_ms2[1:] / alpha.vertical.rms_ms2[1:] - 1)) > 0.01
    assert res.params_label == "beta" and res.record_source == "r.csv"
    assert alpha.record_source == ""


def test_a_rate_the_horizontal_filter_cannot_meet_is_refused(fas7):
    with pytest.raises(BiodynError, match="the Wd filter at 500 Hz deviates"):
        exposure_axes(fas7, [np.zeros((1000, 2))], 500.0, axes=("x", "z"))


def test_summary_lines_whole(tri):
    res, _amp, _freq = tri
    lines = res.summary().splitlines()
    i = lines.index("horizontal axes are measured at the plate; the model is vertical")
    assert (
        lines[i - 3] == "" and lines[i + 1] == "Directive 2002/44/EC, whole-body (highest k a_w):"
    )
    assert (
        lines[i + 2] == "location        a_v m/s2    A(8) m/s2  VDV m/s1.75  action  limit  basis"
    )
    d = res.to_dict()
    for j, name in enumerate(res.vertical.locations):
        loc = d["plate"] if j == 0 else d["locations"][name]
        dv = loc["directive"]
        act, lim = (
            ("YES" if dv["exceeds_action"] else "no"),
            ("YES" if dv["exceeds_limit"] else "no"),
        )
        assert lines[i + 3 + j] == (
            f"{name:<14s} {loc['a_v_ms2']:9.4g} {dv['a8_ms2']:12.4g} {dv['vdv_ms175']:>12.4g} "
            f"{act:>7s} {lim:>6s}  {dv['basis']}"
        )
    rows = res._summary_rows()
    assert rows[: len(res.vertical._summary_rows())] == res.vertical._summary_rows()


def test_summary_yes_and_no_by_the_verdict(fas7):
    # a 8 Hz vertical sine of 2.5 m/s2 peak: a_w = |Wk(8)| 2.5 / sqrt 2 = 1.83 > 1.15 at the plate
    t = np.arange(int(10 * FS)) / FS
    x = np.column_stack([2.5 * np.sin(2 * np.pi * 8 * t)])
    res = exposure_axes(fas7, [x], FS, axes=("z",), duration_h=8.0)
    plate = [s for s in res.summary().splitlines() if s.startswith("plate ")][-1]
    assert plate.split()[4:6] == ["YES", "YES"]
    res = exposure_axes(fas7, [x / 100], FS, axes=("z",), duration_h=8.0)
    plate = [s for s in res.summary().splitlines() if s.startswith("plate ")][-1]
    assert plate.split()[4:6] == ["no", "no"]
    lines = exposure_axes(fas7, [x], FS, axes=("z",)).summary().splitlines()
    assert lines[-1] == "give --duration-h for the Directive's daily exposure and verdicts"
    assert lines[-2] == "horizontal axes are measured at the plate; the model is vertical"


def test_the_window_reaches_the_vertical(fas7):
    # z at the plate: an 8 Hz sine of amplitude 1 with a 1 s burst of amplitude 3 (whole
    # periods). A 2 s window over the burst and 1 s around it: MTVV = sqrt((9 + 1) / 2) |Wk(8)|
    # / sqrt 2 (the 1 s default would give 3 |Wk(8)| / sqrt 2); the filter's settling: 3 %
    t = np.arange(int(12 * FS)) / FS
    amp = np.where((t >= 6.0) & (t < 7.0), 3.0, 1.0)
    x = np.column_stack([amp * np.sin(2 * np.pi * 8 * t)])
    res = exposure_axes(fas7, [x], FS, axes=("z",), tau_s=2.0)
    want = np.sqrt(5.0) * abs(frequency_weighting("Wk", 8.0)) / np.sqrt(2)
    assert res.vertical.mtvv_ms2[0] == pytest.approx(want, rel=0.03)
