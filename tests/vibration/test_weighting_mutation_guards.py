"""Guards of ``vibration/weighting.py`` that its table tests leave open (mutation survivors).

Each test compares with a source that does not share the code under test:

- the closed-form factors of ISO 2631-1:1997 Annex A / ISO 8041:2005 clause 5.6 written out here
  term by term (``H_h``, ``H_l``, ``H_t``, ``H_s``, gain ``K``), with the parameters of ISO 2631-1
  Table A.1 / ISO 8041 Table 3 typed in again;
- scipy as a second method: ``scipy.signal.butter`` designs the prewarped bilinear band-limiting
  sections on its own (ISO 8041: Butterworth, Q = 1/sqrt 2), ``scipy.signal.sosfilt`` and an
  explicit DFT matrix the weighted records;
- ISO 8041-1:2017 Table 5 (tolerance regions and limits) and the messages the docstrings
  document, matched whole.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal

from biodyn.errors import BiodynError
from biodyn.vibration import weighting as wmod
from biodyn.vibration.weighting import (
    ISO8041_TRANSITIONS_HZ,
    WEIGHTINGS,
    Weighting,
    check_tolerances,
    digital_filter,
    frequency_weighting,
    get_weighting,
    tolerance_percent,
    weight_signal,
)

INF = math.inf
TWO_PI = 2.0 * math.pi

#: ISO 8041:2005 Table 3 (ISO 2631-1:1997 Table A.1, ISO 2631-4 for Wb, ISO 5349-1 for Wh,
#: ISO 2631-2 for Wm): f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K, typed in again from the standards'
#: tables (Wh: f1 = 10^0.8, f2 = 10^3.1, f3 = f4 = 100 / 2 pi; Wm: f1 = 10^-0.1, f3 = f4 =
#: 1 / (0.028 2 pi), the 0.028 s time constant of ISO 2631-2).
ISO_TABLE = {
    "Wb": (0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
    "Wc": (0.4, 100.0, 8.0, 8.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
    "We": (0.4, 100.0, 1.0, 1.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
    "Wf": (0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
    "Wh": (10**0.8, 10**3.1, 100 / TWO_PI, 100 / TWO_PI, 0.64, INF, 1.0, INF, 1.0, 1.0),
    "Wj": (0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wm": (
        10**-0.1,
        100.0,
        1 / (0.028 * TWO_PI),
        1 / (0.028 * TWO_PI),
        0.5,
        INF,
        1.0,
        INF,
        1.0,
        1.0,
    ),
}
FIELDS = ("f1", "f2", "f3", "f4", "q4", "f5", "q5", "f6", "q6", "gain")


def closed_form(name: str, f: np.ndarray, band_limiting: bool = True) -> np.ndarray:
    """ISO 2631-1 Annex A, term by term (``p = j 2 pi f``; an infinite corner drops its term)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = ISO_TABLE[name]
    p = 1j * TWO_PI * np.asarray(f, dtype=float)
    w1, w2, w3, w4, w5, w6 = (TWO_PI * x for x in (f1, f2, f3, f4, f5, f6))
    h = np.full(p.shape, complex(k))
    if band_limiting:
        with np.errstate(divide="ignore", invalid="ignore"):
            h = h / (1 + math.sqrt(2) * w1 / p + (w1 / p) ** 2)
        h = np.where(p == 0, 0.0, h)
        h = h / (1 + math.sqrt(2) * p / w2 + (p / w2) ** 2)
    if math.isfinite(f4):
        num = 1 + p / w3 if math.isfinite(f3) else 1.0
        h = h * num / (1 + p / (q4 * w4) + (p / w4) ** 2)
    if math.isfinite(f5):
        h = h * (1 + p / (q5 * w5) + (p / w5) ** 2) / (1 + p / (q6 * w6) + (p / w6) ** 2)
        h = h * (w5 / w6) ** 2
    return h


# ---------------------------------------------------------------------------- the table
def test_the_table_is_iso_8041_table_3_and_w_maps_each_argument_to_its_field():
    # rebuilt entry by entry with the module's own constructor helper (called here, so that a
    # wrong argument order in it is seen; the table itself is built once, at import)
    for name, values in ISO_TABLE.items():
        w = WEIGHTINGS[name]
        assert [getattr(w, f) for f in FIELDS] == pytest.approx(list(values), rel=1e-12), name
        rebuilt = wmod._w(name, *values, w.standard, w.application)
        assert rebuilt == w, name
    assert sorted(WEIGHTINGS) == sorted(ISO_TABLE)
    assert WEIGHTINGS["Wk"].standard == "ISO 2631-1:1997"
    assert WEIGHTINGS["Wb"].band_hz == (0.4, 100.0)


def test_get_weighting_passes_a_weighting_through_and_names_all_known_ones():
    custom = Weighting("Wx", 1.0, 50.0, INF, INF, 1.0, INF, 1.0, INF, 1.0, 2.0, "-", "-")
    assert get_weighting(custom) is custom
    assert get_weighting("w_K") is WEIGHTINGS["Wk"]
    with pytest.raises(BiodynError) as err:
        get_weighting("Wz")
    assert str(err.value) == (
        "unknown frequency weighting 'Wz'; known: Wb, Wc, Wd, We, Wf, Wh, Wj, Wk, Wm"
    )


# ---------------------------------------------------------------------------- analog response
@pytest.mark.parametrize("name", sorted(ISO_TABLE))
@pytest.mark.parametrize("band_limiting", [True, False])
def test_frequency_weighting_is_the_closed_form_of_iso_2631_1_annex_a(name, band_limiting):
    # 2-D input: the shape is kept; 0 Hz included (the high-pass gives exactly 0 there)
    f = np.r_[0.0, np.logspace(-2, 3.5, 47)].reshape(6, 8)
    got = frequency_weighting(name, f, band_limiting=band_limiting)
    want = closed_form(name, f, band_limiting=band_limiting)
    assert got.shape == f.shape
    # rtol 1e-10: two float evaluations of the same rational function (expanded polynomials
    # against factored terms), near 1e-13 measured; the product of four sections at most
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-300)
    if band_limiting:
        assert got[0, 0] == 0.0


def test_without_band_limiting_wk_tends_to_its_step_plateau_at_low_frequency():
    # H_t(0) = 1 and the ISO 8041 step H_s(0) = (w5 / w6)^2: Wk's plateau of about 0.5 below
    # 2 Hz; the band-limited weighting tends to 0 instead
    h = frequency_weighting("Wk", [1e-6], band_limiting=False)
    assert abs(h[0]) == pytest.approx((2.37 / 3.35) ** 2, rel=1e-9)
    assert abs(frequency_weighting("Wk", [1e-6])[0]) < 1e-11
    wb = frequency_weighting("Wb", [1e-6], band_limiting=False)
    assert abs(wb[0]) == pytest.approx(1.024 * (2.5 / 4.0) ** 2, rel=1e-9)  # ISO 2631-4: K = 1.024


@pytest.mark.parametrize("bad", [[-1.0], [1.0, np.nan], [np.inf], [-np.inf, 2.0]])
def test_frequency_weighting_refuses_negative_or_non_finite_frequencies(bad):
    with pytest.raises(BiodynError) as err:
        frequency_weighting("Wk", bad)
    assert str(err.value) == "frequencies_hz must be finite and >= 0"


# ---------------------------------------------------------------------------- digital filter
@pytest.mark.parametrize(("name", "fs"), [("Wb", 1000.0), ("Wk", 600.0), ("Wf", 20.0)])
def test_band_limiting_sections_are_scipys_prewarped_butterworth(name, fs):
    # ISO 8041: the band limits are second-order Butterworth (Q = 1/sqrt 2); scipy.signal.butter
    # prewarps its cut-off and applies the bilinear transform itself (second method)
    w = WEIGHTINGS[name]
    sos = digital_filter(name, fs)
    hp = scipy.signal.butter(2, w.f1, btype="high", fs=fs, output="sos")[0]
    lp = scipy.signal.butter(2, w.f2, btype="low", fs=fs, output="sos")[0]
    # the gain K multiplies the first section's numerator only (rtol 1e-12: float rounding)
    np.testing.assert_allclose(sos[0], np.r_[w.gain * hp[:3], hp[3:]], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sos[1], lp, rtol=1e-12, atol=1e-15)
    assert np.all(sos[:, 3] == 1.0)  # every section normalized to a0 = 1


@pytest.mark.parametrize("name", ["Wb", "Wk", "Wf", "Wj"])
def test_digital_filter_equals_the_analog_weighting_at_each_prewarped_corner(name):
    # each section is exact at its own corners; at fs = 40 f2 the whole filter still differs from
    # the analog one away from them, but the per-section responses at their corners are exact
    w = WEIGHTINGS[name]
    fs = 40.0 * w.f2
    sos = digital_filter(name, fs)
    for i, fc in enumerate((w.f1, w.f2)):
        _, hd = scipy.signal.sosfreqz(sos[i : i + 1], worN=[fc], fs=fs)
        gain = w.gain if i == 0 else 1.0
        # a Butterworth corner: |H| = 1/sqrt 2 (times the gain on the first section)
        assert abs(hd[0]) == pytest.approx(gain / math.sqrt(2), rel=1e-9)
    # the whole product at 1/20 of Nyquist: the bilinear warp error bound of test_weighting.py
    f = np.array([fs / 40.0])
    _, hd = scipy.signal.sosfreqz(sos, worN=f, fs=fs)
    err = abs(20 * np.log10(abs(hd[0] / closed_form(name, f)[0])))
    assert err <= 20 * np.log10(1 + 2 * (np.pi / 40) ** 2 / 3) + 0.005


@pytest.mark.parametrize("fs", [0.0, -100.0, np.nan, np.inf])
def test_digital_filter_refuses_a_sample_rate_that_is_not_positive_and_finite(fs):
    with pytest.raises(BiodynError) as err:
        digital_filter("Wk", fs)
    assert str(err.value) == f"sample rate must be a positive number; got {fs!r}"


def test_digital_filter_refuses_a_corner_at_045_fs_with_the_numbers():
    # Wk's highest corner is f2 = 100 Hz; 0.45 * (2000 / 9) is exactly 100.0 in floats
    fs = 2000.0 / 9.0
    assert 0.45 * fs == 100.0
    with pytest.raises(BiodynError) as err:
        digital_filter("Wk", fs)
    assert str(err.value) == (
        "weighting Wk has a corner at 100 Hz, too close to the Nyquist frequency of 111.111 Hz "
        "for a time-domain filter; resample above 222 Hz or weight in the frequency domain "
        "(method='fft')"
    )
    with pytest.raises(BiodynError) as err:
        digital_filter("Wh", 1000.0)  # f2 = 10^3.1 = 1258.9 Hz
    assert "corner at 1259 Hz" in str(err.value) and "resample above 2798 Hz" in str(err.value)
    assert digital_filter("Wk", np.nextafter(fs, np.inf)).shape == (4, 6)  # just above: accepted


# ---------------------------------------------------------------------------- weight_signal
@pytest.mark.parametrize("label", ["none", "None", "UNWEIGHTED", "unweighted"])
def test_none_returns_a_copy_of_the_record(label):
    x = np.array([[1.0, -2.0, 3.0], [0.5, 0.25, 0.0]])
    y, method = weight_signal(x, 100.0, label)
    assert method == "none"
    np.testing.assert_array_equal(y, x)
    assert y is not x and not np.shares_memory(y, x)


def test_an_unknown_method_is_refused_with_the_choices():
    with pytest.raises(BiodynError) as err:
        weight_signal(np.zeros(8), 1000.0, "Wk", method="iir")  # type: ignore[arg-type]
    assert str(err.value) == "method must be 'auto', 'filter' or 'fft'; got 'iir'"


def test_auto_switches_to_fft_exactly_when_a_corner_reaches_045_fs():
    # documented rule: "filter" when every corner is below 0.45 fs, otherwise "fft"
    fs = 2000.0 / 9.0  # 0.45 fs == 100 Hz == Wk's f2
    x = np.zeros(64)
    assert weight_signal(x, fs, "Wk")[1] == "fft"
    assert weight_signal(x, np.nextafter(fs, np.inf), "Wk")[1] == "filter"
    assert weight_signal(x, 1000.0, "Wk", method="auto")[1] == "filter"


def _dft_weighting(x: np.ndarray, fs: float, name: str) -> np.ndarray:
    """Second method: the full complex DFT by an explicit matrix, each bin k times H(f_k) for
    k <= n/2 and the conjugate for the mirrored bins; the real part of the inverse."""
    n = x.shape[-1]
    k = np.arange(n)
    dft = np.exp(-2j * np.pi * np.outer(k, k) / n)
    fk = np.minimum(k, n - k) * fs / n
    h = frequency_weighting(name, fk)
    h = np.where(k > n - k, np.conj(h), h)
    if n % 2 == 0:
        h[n // 2] = h[n // 2].real  # a real record's Nyquist bin: the real part of H there
    spec = x @ dft.T
    return np.real((spec * h) @ np.conj(dft).T / n)


@pytest.mark.parametrize("n", [63, 64])
def test_fft_route_against_an_explicit_dft_on_channels_of_odd_and_even_length(n):
    rng = np.random.default_rng(24)
    fs = 200.0
    x = rng.standard_normal((3, n))
    y, method = weight_signal(x, fs, "Wk", method="fft")
    assert method == "fft" and y.shape == x.shape
    # rtol: a direct O(n^2) DFT against the FFT, both in float64: 1e-12 of the signal scale
    np.testing.assert_allclose(y, _dft_weighting(x, fs, "Wk"), atol=1e-11 * np.abs(x).max())
    # the channels are independent: one channel alone gives its own row
    y1, _ = weight_signal(x[1], fs, "Wk", method="fft")
    np.testing.assert_allclose(y1, y[1], atol=1e-13)


def test_an_alternating_record_at_the_nyquist_frequency_is_scaled_by_re_h():
    # x_k = (-1)^k: its only frequency is fs/2; a real filter response there is Re H(fs/2)
    fs, n = 100.0, 16
    x = (-1.0) ** np.arange(n)
    y, _ = weight_signal(x, fs, "Wk", method="fft")
    np.testing.assert_allclose(y, frequency_weighting("Wk", fs / 2).real * x, rtol=1e-12)


def test_filter_route_is_scipys_sosfilt_along_the_last_axis():
    rng = np.random.default_rng(5)
    fs = 1000.0
    x = rng.standard_normal((2, 500))
    y, method = weight_signal(x, fs, "Wd", method="filter")
    assert method == "filter"
    sos = digital_filter("Wd", fs)
    for i in range(2):
        np.testing.assert_allclose(y[i], scipy.signal.sosfilt(sos, x[i]), rtol=1e-12, atol=1e-14)


# ---------------------------------------------------------------------------- ISO 8041-1 tolerances
def test_tolerance_regions_are_closed_at_all_four_transition_frequencies():
    # ISO 8041-1 Table 5 as the docstring states it: central ft2 <= f <= ft3 (+12/-11 %),
    # skirts ft1 <= f < ft2 and ft3 < f <= ft4 (+26/-21 %), tails outside (+26 %, no lower limit)
    for name, (ft1, ft2, ft3, ft4) in ISO8041_TRANSITIONS_HZ.items():
        below = np.nextafter
        f = [below(ft1, 0), ft1, below(ft2, 0), ft2, ft3, below(ft3, INF), ft4, below(ft4, INF)]
        up, lo = tolerance_percent(name, f)
        assert list(lo) == [-100, -21, -21, -11, -11, -21, -21, -100], name
        assert list(up) == [26, 26, 26, 12, 12, 26, 26, 26], name


def test_check_tolerances_returns_the_worst_deviation_at_ft4():
    # Wk at 1 kHz: the bilinear filter's largest deviation over the one-third-octave centres
    # 10^(n/10), n = -6 ... 22, is at the last one, ft4 = 10^2.2 Hz; recomputed here
    out = check_tolerances("Wk", 1000.0)
    assert set(out) == {"passes", "worst_deviation_percent", "at_hz", "reason"}
    f = 10.0 ** (np.arange(-6, 23) / 10.0)
    _, h = scipy.signal.sosfreqz(digital_filter("Wk", 1000.0), worN=f, fs=1000.0)
    dev = 100 * (np.abs(h) / np.abs(closed_form("Wk", f)) - 1)
    assert out["passes"] is True and out["reason"] == ""
    assert out["at_hz"] == pytest.approx(10**2.2, rel=1e-12)
    assert out["worst_deviation_percent"] == pytest.approx(dev[np.argmax(np.abs(dev))], rel=1e-9)
    assert out["worst_deviation_percent"] == pytest.approx(-16.66, abs=0.01)


def test_check_tolerances_names_the_first_centre_outside_and_starts_at_ft1(monkeypatch):
    # a filter 25 % low everywhere: outside the skirts' -21 % from ft1 on (inside the tails'
    # -100 % below it), so the first failing centre is ft1 = 10^-0.6 Hz itself
    real = digital_filter

    def scaled(k):
        def filt(name, fs):
            sos = real(name, fs).copy()
            sos[0, :3] *= k
            return sos

        return filt

    monkeypatch.setattr(wmod, "digital_filter", scaled(0.75))
    out = check_tolerances("Wk", 1000.0)
    assert out["passes"] is False
    assert out["reason"] == (
        "the Wk filter at 1000 Hz deviates -25.0 % from the exact weighting at 0.2512 Hz, "
        "outside ISO 8041-1's -21/+26 %"
    )
    # a filter 20 % high: inside the skirts' +26 %, so it fails first at ft2 = 10^-0.2 Hz, the
    # first centre of the central region (+12 %)
    monkeypatch.setattr(wmod, "digital_filter", scaled(1.2))
    out = check_tolerances("Wk", 1000.0)
    assert out["passes"] is False
    assert out["reason"] == (
        "the Wk filter at 1000 Hz deviates +20.0 % from the exact weighting at 0.631 Hz, "
        "outside ISO 8041-1's -11/+12 %"
    )


def test_check_tolerances_refuses_a_nyquist_at_ft4_with_the_documented_dict():
    ft4 = ISO8041_TRANSITIONS_HZ["Wh"][3]
    fs = 2.0 * ft4  # the Nyquist frequency is ft4 exactly: the upper skirt cannot be realized
    out = check_tolerances("Wh", fs)
    assert set(out) == {"passes", "worst_deviation_percent", "at_hz", "reason"}
    assert out["passes"] is False and math.isnan(out["worst_deviation_percent"])
    assert out["at_hz"] == ft4
    assert out["reason"] == (
        f"the Nyquist frequency {fs / 2:g} Hz is below ISO 8041-1's ft4 = 1995 Hz of Wh: the "
        "upper skirt cannot be realized"
    )


# ---------------------------------------------------------------------------- second round
def test_a_custom_weighting_at_one_hertz_is_a_valid_filter():
    # any positive rate is allowed once every corner is below 0.45 fs: a band of 0.01-0.2 Hz
    # (a custom Weighting, passed through get_weighting) at fs = 1 Hz; its two sections are
    # scipy's prewarped Butterworth designs
    w = Weighting("Wslow", 0.01, 0.2, INF, INF, 1.0, INF, 1.0, INF, 1.0, 1.0, "-", "-")
    sos = digital_filter(w, 1.0)
    hp = scipy.signal.butter(2, 0.01, btype="high", fs=1.0, output="sos")[0]
    lp = scipy.signal.butter(2, 0.2, btype="low", fs=1.0, output="sos")[0]
    np.testing.assert_allclose(sos, np.stack([hp, lp]), rtol=1e-12, atol=1e-15)
    # below 1 Hz the built-in weightings are refused for their corners, not for the rate
    with pytest.raises(BiodynError, match=r"^weighting Wk has a corner at 100 Hz, too close"):
        digital_filter("Wk", 0.5)


@pytest.mark.parametrize("method", ["filter", "fft"])
def test_integer_samples_give_float_results(method):
    x = np.array([0, 3, -1, 4, 1, -5, 9, 2] * 8)  # integers
    for name in ("none", "Wk"):
        y, _ = weight_signal(x, 1000.0, name, method=method)
        assert y.dtype == np.float64
    y, _ = weight_signal(x, 1000.0, "none")
    np.testing.assert_array_equal(y, x.astype(float))


def test_a_rate_above_twice_ft4_is_checked_not_refused():
    # Wk's ft4 = 158.5 Hz: fs = 400 Hz has its Nyquist frequency (200 Hz) above it, so the
    # filter is compared band by band (and fails in the upper skirt), not refused for Nyquist
    out = check_tolerances("Wk", 400.0)
    assert out["passes"] is False and math.isfinite(out["worst_deviation_percent"])
    assert out["reason"].startswith("the Wk filter at 400 Hz deviates ")
    assert "Nyquist" not in out["reason"]


@pytest.mark.parametrize(("name", "fs"), [("Wk", 1000.0), ("Wf", 100.0), ("Wh", 20000.0)])
def test_check_tolerances_evaluates_no_centre_below_ft1(monkeypatch, name, fs):
    # a filter 30 % high is outside every region's upper limit (+26 % in the tails too): the
    # first centre evaluated is the first one named, and it must be ft1 (Wk 10^-0.6, Wf 10^-1.3,
    # Wh 10^0.6 Hz: ISO 8041-1 Table 4)
    real = digital_filter

    def high(n, rate):
        sos = real(n, rate).copy()
        sos[0, :3] *= 1.3
        return sos

    monkeypatch.setattr(wmod, "digital_filter", high)
    out = check_tolerances(name, fs)
    ft1 = ISO8041_TRANSITIONS_HZ[name][0]
    assert out["reason"] == (
        f"the {name} filter at {fs:g} Hz deviates +30.0 % from the exact weighting at "
        f"{ft1:.4g} Hz, outside ISO 8041-1's -21/+26 %"
    )
