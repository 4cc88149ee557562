"""biodyn.walking.harmonics_choice by hand: the criterion on records of known Fourier content.

Independent sources: Parseval (a cosine of amplitude A holds A^2 / 2 of mean-square power), the
sample variance of strides built with known differences, and residuals worked out here.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking.harmonics_choice import choose_harmonics, heel_strike_residual


def _record(amps, diffs, period=0.5, per_stride=1024):
    """Strides of ``period`` s sampled at ``per_stride`` samples (on the criterion's 1024-point
    phase grid when 1024): mean curve sum A_h cos(2 pi h phase), stride k adds
    diffs[k] cos(2 pi 2 phase)."""
    dt = period / per_stride
    n = len(diffs)
    t = np.arange(n * per_stride + 1) * dt
    k = np.minimum((t // period).astype(int), n - 1)
    ph = (t - k * period) / period
    f = sum(a * np.cos(2 * np.pi * h * ph) for h, a in amps.items())
    f = f + np.asarray(diffs)[k] * np.cos(4 * np.pi * ph)
    wins = [SimpleNamespace(start=i * period, period=period) for i in range(n)]
    return t, f, wins


def test_the_smallest_n_within_the_stride_sd():
    # harmonics 3 (100 N), 10 (10 N), 14 (2 N); three strides differing by -s, 0, +s on the
    # 2nd harmonic: SD RMS = s / sqrt(2) = 3 N; truncation RMS at N = 3..9: sqrt((100 + 4) / 2)
    # = 7.2 N, at N = 10..13: sqrt(2) = 1.41 N, so N = 10
    s = 3.0 * np.sqrt(2.0)
    t, f, wins = _record({3: 100.0, 10: 10.0, 14: 2.0}, [-s, 0.0, s])
    n, info = choose_harmonics(t, f, wins)
    assert n == 10
    assert info["stride_sd_rms_n"] == pytest.approx(3.0, rel=1e-9)
    assert info["truncation_rms_n"] == pytest.approx(np.sqrt(2.0), rel=1e-9)
    assert info["sampling_hz"] == pytest.approx(2048.0)
    assert info["max_allowed"] == 40 and info["stride_sd_source"] == "strides"
    assert info == {
        "n_harmonics": 10,
        "criterion": "smallest N whose truncated Fourier series of the mean stride leaves a "
        "residual RMS no larger than the stride-to-stride SD (RMS over the cycle)",
        "stride_sd_rms_n": info["stride_sd_rms_n"],
        "stride_sd_source": "strides",
        "truncation_rms_n": info["truncation_rms_n"],
        "max_allowed": 40,
        "sampling_hz": info["sampling_hz"],
    }


def test_two_strides_have_an_sd():
    # two strides differing by -s, +s: sample variance 2 s^2 cos^2, SD RMS = s
    t, f, wins = _record({3: 100.0, 10: 10.0}, [-5.0, 5.0])
    n, info = choose_harmonics(t, f, wins)
    assert info["stride_sd_rms_n"] == pytest.approx(5.0, rel=1e-9)
    assert info["stride_sd_source"] == "strides"
    assert n == 10  # N = 3..9 leave 7.07 N > 5; N = 10 leaves 0
    one = choose_harmonics(*_record({3: 100.0}, [0.0]))[1]
    assert one["stride_sd_source"] == "none: one stride, so the cap"
    assert one["stride_sd_rms_n"] == 0.0 and one["n_harmonics"] == 40


def test_a_harmonic_just_below_the_cap_is_chosen():
    # the 39th harmonic is the last one with power: N = 39, one below the cap of 40
    t, f, wins = _record({3: 100.0, 39: 10.0}, [-1.0, 0.0, 1.0])
    assert choose_harmonics(t, f, wins)[0] == 39


def test_the_cap_of_samples_per_stride():
    # 120 samples a stride: at most 120 // 6 = 20 harmonics
    t, f, wins = _record({3: 100.0, 30: 10.0}, [-1.0, 0.0, 1.0], per_stride=120)
    n, info = choose_harmonics(t, f, wins)
    assert info["max_allowed"] == 20 and n == 20
    # 5 samples a stride: the cap is 0 samples / 6, raised to 1 harmonic
    t, f, wins = _record({1: 100.0}, [-1.0, 0.0, 1.0], per_stride=5)
    n, info = choose_harmonics(t, f, wins)
    assert info["max_allowed"] == 1 and n == 1


def test_the_phase_is_time_over_the_period():
    # a period of 0.5 s: phase = (t - start) / period; the first sample of each stride counts
    t, f, wins = _record({5: 80.0}, [-2.0, 0.0, 2.0], period=0.5)
    info = choose_harmonics(t, f, wins)[1]
    assert info["stride_sd_rms_n"] == pytest.approx(2.0 / np.sqrt(2.0), rel=1e-9)
    assert info["truncation_rms_n"] == pytest.approx(0.0, abs=1e-9)


def _fit(outputs, tau, y, fitted):
    data = SimpleNamespace(outputs=np.asarray(outputs), tau=np.asarray(tau), y=np.asarray(y))
    return SimpleNamespace(data=data, fitted=np.asarray(fitted, dtype=float))


def test_heel_strike_residual_by_hand():
    # T1 samples at 0 and 20 ms are in the 50 ms window (residuals 3 and -4); 50 ms is not,
    # nor T2's sample at 10 ms, nor 0.3 s
    fit = _fit(
        [0, 0, 0, 1, 0], [0.0, 0.02, 0.05, 0.01, 0.3], [10, 20, 30, 40, 50], [7, 24, 0, 0, 0]
    )
    other = _fit([0], [0.01], [100.0], [90.0])  # residual 10
    out = heel_strike_residual([fit, other])
    assert out == {
        "heel_strike_residual_rms_n": pytest.approx(np.sqrt((9 + 16 + 100) / 3)),
        "heel_strike_residual_max_n": 10.0,
    }
    assert heel_strike_residual([fit])["heel_strike_residual_max_n"] == 4.0


def test_no_sample_in_the_window():
    for fits in ([], [_fit([0], [0.2], [1.0], [0.0])]):
        out = heel_strike_residual(fits)
        assert set(out) == {"heel_strike_residual_rms_n", "heel_strike_residual_max_n"}
        assert np.isnan(out["heel_strike_residual_rms_n"])
        assert out["heel_strike_residual_max_n"] == 0.0
    single = heel_strike_residual([_fit([0], [0.0], [5.0], [2.0])])
    assert single == {"heel_strike_residual_rms_n": 3.0, "heel_strike_residual_max_n": 3.0}
