"""Guards of walking/baselines.py on hand-built records (no walk7 fit, milliseconds).

The record is stride k's force A_k sin^2(pi phase), 100 samples a stride on phases j/100
(nodes of the baselines' 501-point phase grid, so the interpolation is exact). Over a whole
stride sum(s) = N/2 and sum(s^2) = 3N/8 for s = sin^2(pi j/N), so the sum of squares about the
mean is A^2 N/8 and a prediction B s has R^2 = 1 - 3 (A - B)^2 / A^2.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking import baselines as bl

PERIOD = 0.5
AMPS = np.array([100.0, 110.0, 95.0, 120.0])


def _record(amps=AMPS, period=PERIOD, n=100):
    t = np.arange(len(amps) * n + 1) / (n / period)
    k = np.minimum((t // period).astype(int), len(amps) - 1)
    phase = t / period - k
    f = amps[k] * np.sin(np.pi * phase) ** 2
    windows = {i: SimpleNamespace(start=i * period, period=period) for i in range(len(amps))}
    return t, f, windows


def _r2_closed(a, b):
    return 1.0 - 3.0 * (a - b) ** 2 / a**2


def test_r2_by_hand():
    assert bl._r2(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 4.0])) == pytest.approx(0.5)
    assert bl._r2(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 3.0])) == 1.0
    assert np.isnan(bl._r2(np.array([2.0, 2.0]), np.array([1.0, 3.0])))


def test_periodic_record_is_predicted_exactly():
    t, f, w = _record(amps=np.full(4, 80.0))
    r = bl.next_stride_baselines(t, f, w, [0, 1, 2])
    np.testing.assert_allclose(r["repeat_last_stride"], 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["mean_stride"], 1.0, rtol=0, atol=1e-12)


def test_repeat_and_mean_stride_r2_closed_form():
    t, f, w = _record()
    pairs = [0, 1, 2]
    r = bl.next_stride_baselines(t, f, w, pairs)
    rep = [_r2_closed(AMPS[k + 1], AMPS[k]) for k in pairs]
    mean = [_r2_closed(AMPS[k + 1], (AMPS.sum() - AMPS[k + 1]) / 3) for k in pairs]
    np.testing.assert_allclose(r["repeat_last_stride"], rep, rtol=0, atol=1e-10)
    np.testing.assert_allclose(r["mean_stride"], mean, rtol=0, atol=1e-10)
    assert set(r) == {"repeat_last_stride", "mean_stride"}
    # pairs in any order, each on its own
    r2 = bl.next_stride_baselines(t, f, w, [2, 0])
    np.testing.assert_allclose(r2["repeat_last_stride"], [rep[2], rep[0]], rtol=0, atol=1e-10)


def test_two_strides_mean_is_the_other_stride():
    t, f, w = _record(amps=np.array([100.0, 130.0]))
    r = bl.next_stride_baselines(t, f, w, [0])
    expected = _r2_closed(130.0, 100.0)
    np.testing.assert_allclose(r["repeat_last_stride"], [expected], rtol=0, atol=1e-10)
    np.testing.assert_allclose(r["mean_stride"], [expected], rtol=0, atol=1e-10)


def test_no_windows_or_no_pairs_give_empty_arrays():
    t, f, w = _record()
    for windows, pairs in (({}, [0]), (w, [])):
        r = bl.next_stride_baselines(t, f, windows, pairs)
        assert set(r) == {"repeat_last_stride", "mean_stride"}
        assert r["repeat_last_stride"].shape == (0,) and r["mean_stride"].shape == (0,)


def test_stride_phase_curve_ends_on_a_sample_or_interpolated():
    t = np.arange(201) / 100.0
    f = 3.0 * t + 1.0  # linear: the interpolated end is exact
    ph, y = bl.stride_phase_curve(t, f, 0.5, 1.0)
    np.testing.assert_allclose(ph, np.arange(101) / 100.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(y, 3.0 * (0.5 + ph) + 1.0, rtol=0, atol=1e-12)
    # period 0.955: the next heel strike 1.455 s falls between samples: appended at phase 1
    ph, y = bl.stride_phase_curve(t, f, 0.5, 0.955)
    assert ph.size == 97 and ph[-1] == 1.0
    np.testing.assert_allclose(ph[:-1], np.arange(96) / 95.5, rtol=0, atol=1e-12)
    assert y[0] == pytest.approx(2.5, abs=1e-12)
    assert y[-1] == pytest.approx(3.0 * 1.455 + 1.0, abs=1e-12)
    assert y[-2] == pytest.approx(3.0 * 1.45 + 1.0, abs=1e-12)


def test_summary_empty():
    s = bl.baseline_summary(
        np.empty(0), {"repeat_last_stride": np.empty(0), "mean_stride": np.empty(0)}
    )
    assert s == {
        "repeat_last_stride_r2": None,
        "mean_stride_r2": None,
        "model_next_stride_r2": None,
        "n_pairs": 0,
        "verdict": "no next stride to predict: no baseline",
    }


def test_summary_medians_fractions_and_verdict():
    model = np.array([0.90, 0.80, 0.99, 0.70])  # median 0.85
    rep = np.array([0.95, 0.60, 0.50, 0.75])  # median 0.675: model beats it
    mean = np.array([0.95, 0.85, 0.98, 0.90])  # median 0.925: model does not
    s = bl.baseline_summary(model, {"repeat_last_stride": rep, "mean_stride": mean})
    assert s["model_next_stride_r2"] == pytest.approx(0.85)
    assert s["repeat_last_stride_r2"] == pytest.approx(0.675)
    assert s["mean_stride_r2"] == pytest.approx(0.925)
    assert s["model_beats_repeat_fraction"] == 0.5
    assert s["model_beats_mean_fraction"] == 0.25
    assert s["n_pairs"] == 4 and type(s["n_pairs"]) is int
    assert s["verdict"] == (
        "the model (0.8500) beats repeating the last stride (0.6750) and does NOT beat the mean "
        "stride (0.9250) (ties: within 0.0005 of R^2); it is better on 50% and 25% of the "
        "stride pairs"
    )


_B = 0.5
_T = bl.TIE_R2


@pytest.mark.parametrize(
    ("m", "word"),
    [(_B + 1.2 * _T, "beats"), (_B + _T, "ties with"), (_B + 0.8 * _T, "ties with"),
     (_B, "ties with"), (_B - 0.8 * _T, "ties with"), (_B - _T, "ties with"),
     (_B - 1.2 * _T, "does NOT beat")],
)  # fmt: skip
def test_summary_tie_band(m, word):
    # beyond b + 0.0005 beats, within +-0.0005 (ends included) ties, below b - 0.0005 not
    assert bl.TIE_R2 == 0.0005
    rep, mean = np.array([_B]), np.array([_B])
    s = bl.baseline_summary(np.array([m]), {"repeat_last_stride": rep, "mean_stride": mean})
    assert s["verdict"].startswith(f"the model ({m:.4f}) {word} repeating the last stride")
    assert f" and {word} the mean stride" in s["verdict"]


def test_summary_fractions_count_strict_wins_only():
    # "better on": a pair where the model equals the baseline is not a win
    model = np.array([0.9, 0.8, 0.7, 0.6])
    rep = np.array([0.9, 0.7, 0.8, 0.6])  # one strict win, two ties
    mean = np.array([0.5, 0.8, 0.7, 0.9])  # one strict win, two ties
    s = bl.baseline_summary(model, {"repeat_last_stride": rep, "mean_stride": mean})
    assert s["model_beats_repeat_fraction"] == 0.25
    assert s["model_beats_mean_fraction"] == 0.25
    assert s["verdict"].endswith("it is better on 25% and 25% of the stride pairs")
