"""Mutation guards of biodyn.vibration.exposure (issue 24): short synthetic records whose exposure
values are known in closed form, and the result object's layouts against what they document.

Closed forms (ISO 2631-1:1997 6.1-6.3, rectangle rule over whole periods, which is exact for a
sampled sine with more than four samples per period):

- a sine of amplitude ``A``: ``a_w = g A / sqrt 2`` with ``g = |W(f)|`` (1 unweighted), crest factor
  ``sqrt 2`` when a sample falls on the crest, ``VDV = g A (3 T / 8)^(1/4)`` (``mean sin^4 = 3/8``);
- a burst of ``T_b`` seconds in silence, window ``tau >= T_b``: ``MTVV = g A / sqrt 2 sqrt(T_b / tau)``;
- ``A(8) = a_w sqrt(T_e / 8 h)`` and ``VDV_e = VDV (T_e / T)^(1/4)``.

Every input is built inside its test (mutmut credits only the first test of a module fixture).
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError, DataFileError
from biodyn.vibration import exposure as ex
from biodyn.vibration.weighting import frequency_weighting


def _sine(amp=2.0, f=5.0, fs=200.0, seconds=2.0, phase=0.0):
    t = np.arange(round(seconds * fs)) / fs
    return t, amp * np.sin(2 * np.pi * f * t + phase)


# ---------------------------------------------------------------- metrics
def test_metrics_of_a_sine_along_either_axis():
    _, x = _sine()  # 40 samples per period: a sample on every crest
    two = np.stack([x, 3 * x])  # (2, n): channels along axis 0, time along axis 1
    a = 2.0
    np.testing.assert_allclose(ex.rms(two, axis=1), [a / np.sqrt(2), 3 * a / np.sqrt(2)], 1e-12)
    np.testing.assert_allclose(ex.rms(two.T), [a / np.sqrt(2), 3 * a / np.sqrt(2)], rtol=1e-12)
    vdv = a * (3 * 2.0 / 8) ** 0.25
    np.testing.assert_allclose(ex.vdv(two, 200.0, axis=1), [vdv, 3 * vdv], rtol=1e-12)
    np.testing.assert_allclose(ex.vdv(two.T, 200.0), [vdv, 3 * vdv], rtol=1e-12)
    np.testing.assert_allclose(ex.crest_factor(two, axis=1), [np.sqrt(2)] * 2, rtol=1e-12)
    np.testing.assert_allclose(ex.crest_factor(two.T), [np.sqrt(2)] * 2, rtol=1e-12)
    # a negative crest counts as much as a positive one; silence has crest factor 0 (no 0/0)
    spike = np.zeros(100)
    spike[10] = -5.0
    assert ex.crest_factor(spike) == pytest.approx(5.0 / np.sqrt(25.0 / 100))
    assert ex.crest_factor(np.zeros(8)) == 0.0
    np.testing.assert_array_equal(ex.crest_factor(np.zeros((8, 2))), [0.0, 0.0])
    assert ex.rms([3.0, -3.0]) == 3.0


def test_running_rms_of_a_burst_and_its_window():
    fs, amp = 1000.0, 2.0
    t = np.arange(3000) / fs
    burst = np.where((t >= 1.0) & (t < 1.5), amp * np.sin(2 * np.pi * 20.0 * t), 0.0)
    run = ex.running_rms(burst, fs)  # tau = 1 s: 1000 samples, n - N + 1 values
    assert run.shape == (2001,)
    assert run.max() == pytest.approx(amp / 2, rel=1e-9)  # sqrt(A^2 / 2 * 0.5 s / 1 s)
    assert run[0] == 0.0 and run[-1] == 0.0  # [0, 1) s and [2, 3) s hold no burst
    # the first value is the window ending at the 1000th sample, the last one ends the record
    assert ex.running_rms(np.r_[np.ones(1000), np.zeros(10)], fs)[0] == pytest.approx(1.0)
    assert ex.running_rms(np.r_[np.zeros(10), np.ones(1000)], fs)[-1] == pytest.approx(1.0)
    assert ex.running_rms(burst, fs, tau_s=0.25).max() == pytest.approx(amp / np.sqrt(2), 1e-9)
    assert ex.running_rms(burst, fs, tau_s=2.0).max() == pytest.approx(amp / np.sqrt(8), 1e-9)
    # along another axis, and a window of exactly the record: one value
    both = np.stack([burst, 2 * burst])
    got = ex.running_rms(both, fs, axis=1)
    assert got.shape == (2, 2001)
    np.testing.assert_allclose(got.max(axis=1), [amp / 2, amp], rtol=1e-9)
    assert ex.running_rms(np.full(1000, 3.0), fs).tolist() == pytest.approx([3.0])


def test_running_rms_refuses_a_window_it_cannot_form():
    with pytest.raises(BiodynError) as exc:
        ex.running_rms(np.ones(100), 1000.0, tau_s=0.0004)
    assert str(exc.value) == "running r.m.s. window of 0.0004 s is shorter than one sample"
    ex.running_rms(np.ones(100), 1000.0, tau_s=0.0006)  # rounds to one sample: allowed
    with pytest.raises(BiodynError) as exc:
        ex.running_rms(np.ones(999), 1000.0)
    assert str(exc.value) == ("the record (0.999 s) is shorter than the running r.m.s. window "
                              "(1 s); give a longer record")  # fmt: skip
    assert ex.running_rms(np.ones(1000), 1000.0).shape == (1,)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_daily_exposure_closed_form_and_refusals(bad):
    np.testing.assert_allclose(ex.daily_exposure([1.0, 2.0], 2.0), [0.5, 1.0], rtol=1e-15)
    assert ex.daily_exposure(0.8, 8.0) == pytest.approx(0.8)
    assert ex.daily_exposure(1.0, 32.0) == pytest.approx(2.0)
    assert ex.daily_exposure(1.0, 0.5) == pytest.approx(0.25)  # half an hour
    with pytest.raises(BiodynError) as exc:
        ex.daily_exposure(1.0, bad)
    assert str(exc.value) == f"exposure duration must be a positive number of hours; got {bad!r}"


# ---------------------------------------------------------------- the exposure of a model
def _fas7():
    return biodyn.models.fas7()


def test_plate_values_of_a_sine_in_closed_form():
    fs, f, amp, seconds = 400.0, 8.0, 1.5, 4.0
    _, x = _sine(amp, f, fs, seconds, phase=np.pi / 2)  # a sample on the crest at t = 0
    rec = ex.AccelerationRecord.from_array(x, fs)
    g = abs(complex(frequency_weighting("Wk", f)))
    res = ex.exposure(_fas7(), rec, "beta", duration_h=2.0)  # Wk and fft by default
    assert res.weighting == "Wk" and res.method == "fft" and res.locations[0] == "plate"
    assert res.rms_ms2[0] == pytest.approx(g * amp / np.sqrt(2), rel=1e-9)
    assert res.mtvv_ms2[0] == pytest.approx(g * amp / np.sqrt(2), rel=1e-9)
    assert res.vdv_ms175[0] == pytest.approx(g * amp * (3 * seconds / 8) ** 0.25, rel=1e-9)
    # the weighting's phase moves the crest between samples: 50 samples per period put the
    # highest sample within pi / 50 of it, so sqrt 2 cos(pi / 50) <= crest <= sqrt 2
    assert np.sqrt(2) * np.cos(np.pi / 50) <= res.crest_factor[0] <= np.sqrt(2) * (1 + 1e-12)
    assert res.a8_ms2[0] == pytest.approx(g * amp / np.sqrt(2) / 2, rel=1e-9)
    vdv_e = g * amp * (3 * seconds / 8) ** 0.25 * (2.0 * 3600 / seconds) ** 0.25
    assert res.vdv_exposure_ms175[0] == pytest.approx(vdv_e, rel=1e-9)
    assert res.exposure_duration_h == 2.0 and res.duration_s == pytest.approx(seconds)
    np.testing.assert_allclose(res.a8_ms2, res.rms_ms2 / 2, rtol=1e-12)
    np.testing.assert_array_equal(res.time_s, rec.time_s)
    assert res.weighted_ms2.shape == (x.size, len(res.locations))
    assert res.rms_ms2[0] == pytest.approx(ex.rms(res.weighted_ms2[:, 0]), rel=1e-12)
    # unweighted: the sine itself, by any spelling of "none"
    for name in ("none", "unweighted", "None", "UNWEIGHTED"):
        raw = ex.exposure(_fas7(), x, "beta", fs_hz=fs, weighting=name)
        assert raw.weighting == "none" and raw.method == "none"
        assert raw.rms_ms2[0] == pytest.approx(amp / np.sqrt(2), rel=1e-12)
        assert raw.a8_ms2 is None and raw.vdv_exposure_ms175 is None
    # a weighting by any accepted spelling is stored under its name; the filter is the meter's
    assert ex.exposure(_fas7(), rec, "beta", weighting="w_k").weighting == "Wk"
    filt = ex.exposure(_fas7(), rec, "beta", method="filter")
    assert filt.method == "filter"
    assert filt.rms_ms2[0] == pytest.approx(g * amp / np.sqrt(2), rel=0.03)  # start transient


def test_mtvv_window_is_passed_through():
    fs = 400.0
    t = np.arange(round(4 * fs)) / fs
    burst = np.where((t >= 1.0) & (t < 1.5), 2.0 * np.sin(2 * np.pi * 10.0 * t), 0.0)
    one = ex.exposure(_fas7(), burst, "alpha", fs_hz=fs, weighting="none")
    two = ex.exposure(_fas7(), burst, "alpha", fs_hz=fs, weighting="none", tau_s=2.0)
    assert one.mtvv_ms2[0] == pytest.approx(1.0, rel=1e-9)  # A / 2 for a 0.5 s burst, tau 1 s
    assert two.mtvv_ms2[0] == pytest.approx(2.0 / np.sqrt(8), rel=1e-9)


def test_locations_follow_the_transmissibility_in_steady_state():
    # 10 s of a 10 Hz sine: after the start transient the foot locations move with |T(10 Hz)|
    fs, f = 500.0, 10.0
    _, x = _sine(1.0, f, fs, 10.0)
    model = _fas7()
    resp = ex.foot_acceleration(model, x, "alpha", fs_hz=fs)
    t = abs(biodyn.frequency_response(model, [f], "alpha").transmissibility[0])
    tail = resp.acceleration_ms2[-int(2 * fs) :, 1:]  # the last 2 s (20 periods)
    np.testing.assert_allclose(ex.rms(tail), t / np.sqrt(2), rtol=2e-3)
    assert resp.locations == ("plate", *model.output_names)
    np.testing.assert_array_equal(resp.acceleration_ms2[:, 0], x)
    assert resp.fs_hz == fs and resp.model_name == "fas7"
    one = ex.foot_acceleration(model, x, "alpha", fs_hz=fs, oversample=1)
    np.testing.assert_array_equal(one.acceleration_ms2[:, 0], x)
    # the plain hold on the record's samples: within its sinc^2 error at 10 Hz / 500 Hz
    np.testing.assert_allclose(ex.rms(one.acceleration_ms2[-1000:, 1:]), t / np.sqrt(2),
                               rtol=2e-3)  # fmt: skip
    sub = ex.foot_acceleration(model, x, "alpha", fs_hz=fs, locations=("toes", "rearfoot"))
    assert sub.locations == ("plate", "toes", "rearfoot")
    np.testing.assert_allclose(sub.location("toes"), resp.location("toes"), rtol=1e-10, atol=1e-12)
    with pytest.raises(BiodynError) as exc:
        resp.location("knee")
    assert str(exc.value) == f"unknown location 'knee'; known: {', '.join(resp.locations)}"


@pytest.mark.parametrize("bad", [0, -1, 2.0, "4", None])
def test_oversample_must_be_a_positive_integer(bad):
    with pytest.raises(BiodynError) as exc:
        ex.foot_acceleration(_fas7(), np.zeros(50), "alpha", fs_hz=100.0, oversample=bad)
    assert str(exc.value) == f"oversample must be a positive integer; got {bad!r}"


def test_a_model_without_one_plate_and_outputs_is_refused():
    walk = biodyn.models.get("walk7")
    with pytest.raises(BiodynError) as exc:
        ex.foot_acceleration(walk, np.zeros(50), fs_hz=100.0)
    assert str(exc.value) == (
        f"model walk7 is not a base-excited model with measurement points (it has "
        f"{len(walk.base_names)} bases and {len(walk.outputs)} outputs); exposure needs one "
        "vibrating plate and outputs, as fas7"
    )
    with pytest.raises(BiodynError) as exc:
        ex.exposure(_fas7(), np.zeros(50))
    assert str(exc.value) == "give fs_hz (sample rate) with an acceleration array"


def test_non_finite_values_name_the_unit():
    # 1e200 m/s^2 (a unit error): its square overflows, the running sums give inf - inf; the
    # crest factor max / r.m.s. stays finite (0). Warnings are errors in this suite, so the
    # overflow and the invalid subtraction must happen under errstate, not leak out as warnings.
    x = np.full(2000, 1e200)
    x[::2] = -1e200
    for weighting in ("none", "Wk"):
        with pytest.raises(DataFileError) as exc:
            ex.exposure(_fas7(), x, "alpha", fs_hz=1000.0, weighting=weighting)
        assert str(exc.value) == (
            "the exposure values (rms_ms2, mtvv_ms2, vdv_ms175) are not finite: the record "
            "reaches 1e+200 m/s^2, beyond what double precision can square; check the unit of "
            "the acceleration (m/s^2) and the channel"
        )


def test_running_rms_of_a_quiet_tail_after_a_loud_start_is_never_nan():
    # a quiet tail after a loud start: its window sums are differences of running sums far
    # larger than themselves (pure rounding); the running r.m.s. must stay finite and >= 0
    x = np.r_[np.full(1000, 1e4), np.full(3000, 1e-4)]
    run = ex.running_rms(x, 1000.0)
    assert np.all(np.isfinite(run)) and np.all(run >= 0.0)
    assert run[0] == pytest.approx(1e4, rel=1e-12)


def _held(model, f, fs, n_alias=200):
    """|sum_m H(f + m fs) sinc^2((f + m fs) / fs)|: the first-order hold's exact response to a
    sampled sine at rate ``fs`` (module docstring), ``H(-x) = conj H(x)``."""
    g = f + fs * np.arange(-n_alias, n_alias + 1)
    uniq, inv = np.unique(np.abs(g), return_inverse=True)
    t = biodyn.frequency_response(model, uniq, "alpha").transmissibility[inv]
    t = np.where((g < 0)[:, None], t.conj(), t)
    return np.abs((t * np.sinc(g / fs)[:, None] ** 2).sum(axis=0))


def test_oversample_is_the_hold_at_the_interpolated_rate():
    # 20 Hz sampled at 200 Hz: the hold on the record's samples is exact (rounding only); after
    # interpolation by k it is the hold at k fs, up to resample_poly's filter (measured 2e-4)
    fs, f = 200.0, 20.0
    _, x = _sine(1.0, f, fs, 6.0)
    model = _fas7()
    for k, rtol in ((1, 1e-6), (2, 1e-3), (8, 1e-3)):
        r = ex.foot_acceleration(model, x, "alpha", fs_hz=fs, oversample=k)
        assert r.acceleration_ms2.shape == (x.size, 1 + len(model.output_names))
        np.testing.assert_array_equal(r.acceleration_ms2[:, 0], x)
        amp = ex.rms(r.acceleration_ms2[-400:, 1:]) * np.sqrt(2)
        np.testing.assert_allclose(amp, _held(model, f, k * fs), rtol=rtol, err_msg=str(k))
    # the two differ by 2 % or more at some location: the test tells them apart
    assert np.max(np.abs(_held(model, f, 2 * fs) / _held(model, f, fs) - 1)) > 0.02


def test_params_label_names_the_set():
    _, x = _sine(1.0, 10.0, 200.0, 1.0)
    m = _fas7()
    assert ex.exposure(m, x, "beta", fs_hz=200.0).params_label == "beta"
    assert ex.exposure(m, x, fs_hz=200.0).params_label == m.default_set
    assert ex.exposure(m, x, np.asarray(m.parameters("beta")), fs_hz=200.0).params_label == "custom"
    assert ex.exposure(m, x, "beta", fs_hz=200.0, params_label="mine").params_label == "mine"
    r = ex.exposure(m, x, "beta", fs_hz=200.0)
    assert r.model_name == "fas7" and r.record_source == ex._as_record(x, 200.0).source


def test_recurrence_routes_agree_with_the_loop_written_out():
    # a defective (Jordan) Ad: no eigenvector basis, so "auto" must take the loop
    ad = np.array([[0.9, 1.0], [0.0, 0.9]])
    bd = np.array([0.0, 1.0])
    cd = np.array([[1.0, 0.0], [0.0, 2.0]])
    dd = np.array([0.5, 0.0])
    u = np.random.default_rng(1).normal(size=60)
    x, want = np.zeros(2), []
    for uk in u:
        want.append(cd @ x + dd * uk)
        x = ad @ x + bd * uk
    want = np.array(want)
    np.testing.assert_allclose(ex._recurrence(ad, bd, cd, dd, u), want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ex._recurrence(ad, bd, cd, dd, u, method="loop"), want, 1e-12,
                               1e-12)  # fmt: skip
    # a diagonalizable Ad: the modal route gives the same numbers
    ad2 = np.array([[0.5, 0.2], [-0.1, 0.7]])
    x, want2 = np.zeros(2), []
    for uk in u:
        want2.append(cd @ x + dd * uk)
        x = ad2 @ x + bd * uk
    for method in ("auto", "modal"):
        got = ex._recurrence(ad2, bd, cd, dd, u, method=method)
        np.testing.assert_allclose(got, np.array(want2), rtol=1e-10, atol=1e-12)
    with pytest.raises(BiodynError) as exc:
        ex._recurrence(ad, bd, cd, dd, u, method="exact")
    assert str(exc.value) == "method must be 'auto', 'modal' or 'loop'; got 'exact'"


def test_recurrence_route_is_the_documented_one(monkeypatch):
    # "modal": one compiled recursion (lfilter) per state, forced even for a defective Ad;
    # "loop": none; "auto": modal unless the eigenvectors are ill conditioned (the Jordan block)
    import scipy.signal

    calls = []
    real = scipy.signal.lfilter
    monkeypatch.setattr(scipy.signal, "lfilter", lambda *a, **k: calls.append(1) or real(*a, **k))
    jordan = np.array([[0.9, 1.0], [0.0, 0.9]])
    diag = np.array([[0.5, 0.2], [-0.1, 0.7]])
    bd, cd, dd = np.array([0.0, 1.0]), np.eye(2), np.zeros(2)
    u = np.ones(20)
    for ad, method, n in [(jordan, "loop", 0), (diag, "loop", 0), (jordan, "modal", 2),
                          (diag, "modal", 2), (jordan, "auto", 0), (diag, "auto", 2)]:  # fmt: skip
        calls.clear()
        ex._recurrence(ad, bd, cd, dd, u, method=method)
        assert len(calls) == n, (method, ad.tolist())
    calls.clear()
    ex._recurrence(diag, bd, cd, dd, u)  # the default is "auto"
    assert len(calls) == 2


# ---------------------------------------------------------------- records
def test_synthetic_record_is_noise_plus_the_documented_tones():
    rec = ex.synthetic_plate_record(duration_s=4.0, fs_hz=500.0, seed=3)
    n = 2000
    assert rec.fs_hz == 500.0 and rec.time_s.shape == (n,) and rec.acceleration_ms2.shape == (n,)
    np.testing.assert_allclose(rec.time_s, np.arange(n) / 500.0, rtol=0, atol=1e-15)
    t = rec.time_s
    envelope = 0.5 * (1 - np.cos(2 * np.pi * 0.5 * t))  # on/off bursts at 0.5 Hz
    tone = envelope * (1.5 * np.sin(2 * np.pi * 40 * t) + 0.5 * np.sin(2 * np.pi * 80 * t + 0.3))
    noise = rec.acceleration_ms2 - tone
    assert ex.rms(noise) == pytest.approx(1.0, rel=1e-12)  # scaled to 1.0 m/s^2 r.m.s.
    spec = np.abs(np.fft.rfft(noise)) ** 2
    f = np.fft.rfftfreq(n, 1 / 500.0)
    # band-passed to 5-200 Hz (4th order, zero phase: 48 dB per octave beyond the corners)
    assert spec[(f < 2.5) | (f > 235.0)].sum() < 0.01 * spec.sum()
    assert spec[(f > 10.0) & (f < 150.0)].sum() > 0.6 * spec.sum()
    assert rec.source == ("SYNTHETIC plate acceleration (not measured): biodyn.vibration.exposure."
                          "synthetic_plate_record(duration_s=4, fs_hz=500, seed=3)")  # fmt: skip
    again = ex.synthetic_plate_record(duration_s=4.0, fs_hz=500.0, seed=3)
    np.testing.assert_array_equal(again.acceleration_ms2, rec.acceleration_ms2)
    other = ex.synthetic_plate_record(duration_s=4.0, fs_hz=500.0, seed=4)
    assert not np.allclose(other.acceleration_ms2, rec.acceleration_ms2)
    default = ex.synthetic_plate_record()
    assert default.acceleration_ms2.size == 10_000 and default.fs_hz == 1000.0
    assert default.source.endswith("(duration_s=10, fs_hz=1000, seed=2020)")


def test_write_acceleration_text_and_round_trip(tmp_path):
    t = np.arange(4) / 100.0
    rec = ex.AccelerationRecord(t, np.array([0.0, 1.25, -2.5, 1 / 3]), 100.0, "test")
    p = tmp_path / "a.csv"
    ex.write_acceleration(p, rec, header="line one\n\nline two")
    assert p.read_text(encoding="utf-8") == (
        "# line one\n# line two\ntime_s,acceleration_ms2\n0.000000,0\n0.010000,1.25\n"
        "0.020000,-2.5\n0.030000,0.333333\n"
    )
    back = ex.read_acceleration(p)
    np.testing.assert_allclose(back.acceleration_ms2, rec.acceleration_ms2, atol=1e-6)
    ex.write_acceleration(p, rec)
    assert p.read_text(encoding="utf-8").startswith("time_s,acceleration_ms2\n0.000000,0\n")
    from biodyn.errors import OutputError

    bad = tmp_path / "none" / "a.csv"
    with pytest.raises(OutputError) as exc:
        ex.write_acceleration(bad, rec)
    assert str(exc.value).startswith(f"acceleration file {bad}: ")


def test_example_record_is_the_shipped_file():
    from biodyn.data import data_path

    rec = ex.example_record()
    assert rec.source == "SYNTHETIC example record biodyn/data/plate_acceleration_synthetic.csv"
    assert ex.EXAMPLE_FILE == "plate_acceleration_synthetic.csv"
    raw = ex.read_acceleration(data_path(ex.EXAMPLE_FILE))
    np.testing.assert_array_equal(rec.acceleration_ms2, raw.acceleration_ms2)
    assert rec.sha256 == raw.sha256


# ---------------------------------------------------------------- the result object
def _result(daily=True, plate=1.0, source="data/rec_synthetic.csv: made here"):
    """A result built by hand: plate, heel and toes, numbers chosen to read back."""
    locs = ("plate", "heel", "toes")
    return ex.ExposureResult(
        weighting="Wk",
        method="fft",
        locations=locs,
        rms_ms2=np.array([plate, 0.5, 2.0]),
        mtvv_ms2=np.array([1.5, 0.75, 3.0]),
        vdv_ms175=np.array([2.0, 1.0, 4.0]),
        crest_factor=np.array([1.25, 2.5, 3.75]),
        duration_s=4.0,
        exposure_duration_h=2.0 if daily else None,
        a8_ms2=np.array([plate, 0.5, 2.0]) / 2 if daily else None,
        vdv_exposure_ms175=np.array([20.0, 10.0, 40.0]) if daily else None,
        time_s=np.arange(3) / 10.0,
        weighted_ms2=np.zeros((3, 3)),
        model_name="fas7",
        params_label="beta",
        record_source=source,
    )


def test_to_dict_is_the_documented_json_layout():
    d = _result().to_dict()
    assert list(d) == ["weighting", "method", "model", "params", "record", "duration_s",
                       "exposure_duration_h", "plate", "locations"]  # fmt: skip
    assert (d["weighting"], d["method"], d["model"], d["params"]) == ("Wk", "fft", "fas7", "beta")
    assert d["record"] == "data/rec_synthetic.csv: made here"
    assert d["duration_s"] == 4.0 and d["exposure_duration_h"] == 2.0
    assert d["plate"] == {"rms_ms2": 1.0, "vdv_ms175": 2.0, "mtvv_ms2": 1.5, "crest_factor": 1.25,
                          "rms_over_plate": 1.0, "a8_ms2": 0.5, "vdv_exposure_ms175": 20.0}  # fmt: skip
    assert list(d["locations"]) == ["heel", "toes"]
    assert d["locations"]["toes"] == {"rms_ms2": 2.0, "vdv_ms175": 4.0, "mtvv_ms2": 3.0,
                                      "crest_factor": 3.75, "rms_over_plate": 2.0,
                                      "a8_ms2": 1.0, "vdv_exposure_ms175": 40.0}  # fmt: skip
    plain = _result(daily=False).to_dict()
    assert "a8_ms2" not in plain["plate"] and plain["exposure_duration_h"] is None
    # a silent plate: the ratio is 0, not a division by zero
    assert _result(plate=0.0).to_dict()["locations"]["heel"]["rms_over_plate"] == 0.0
    assert all(type(v) is float for v in d["plate"].values())


def test_summary_repr_and_rows_read_the_numbers():
    r = _result()
    lines = r.summary().splitlines()
    assert lines[0] == "exposure of fas7 (beta) to data/rec_synthetic.csv: made here"
    assert lines[1] == "weighting Wk (fft), record 4 s, daily exposure 2 h"
    assert lines[2] == ("location        a_w m/s2   MTVV m/s2  VDV m/s1.75  crest  a_w/plate"
                        "   A(8) m/s2")  # fmt: skip
    assert lines[4] == (f"{'heel':<14s} {0.5:10.4g} {0.75:11.4g} {1.0:12.4g} {2.5:6.2f} "
                        f"{0.5:10.3f} {0.25:11.4g}")  # fmt: skip
    assert len(lines) == 6 and lines[5].startswith("toes ")
    plain = _result(daily=False).summary().splitlines()
    assert plain[1] == "weighting Wk (fft), record 4 s" and not plain[2].endswith("A(8) m/s2")
    assert plain[3] == (f"{'plate':<14s} {1.0:10.4g} {1.5:11.4g} {2.0:12.4g} {1.25:6.2f} "
                        f"{1.0:10.3f}")  # fmt: skip
    # the highest location other than the plate
    assert repr(r) == "<ExposureResult fas7 Wk: plate a_w 1 m/s2, highest toes 2 m/s2>"
    one = ex.ExposureResult(**{**vars(_result(daily=False)), "locations": ("plate",),
                               "rms_ms2": np.array([0.3])})  # fmt: skip
    assert repr(one) == "<ExposureResult fas7 Wk: plate a_w 0.3 m/s2, highest plate 0.3 m/s2>"
    two = ex.ExposureResult(**{**vars(_result(daily=False)), "locations": ("plate", "heel"),
                               "rms_ms2": np.array([0.3, 0.2])})  # fmt: skip
    assert repr(two) == "<ExposureResult fas7 Wk: plate a_w 0.3 m/s2, highest heel 0.2 m/s2>"
    assert r._title() == "ExposureResult fas7 beta (Wk)"
    rows = r._summary_rows()
    assert rows[0] == ("record", "data/rec_synthetic.csv: made here (4 s)")
    assert rows[2] == ("heel", "a_w 0.5 m/s2, MTVV 0.75 m/s2, VDV 1 m/s1.75, A(8) 0.25 m/s2")
    assert _result(daily=False)._summary_rows()[3] == (
        "toes",
        "a_w 2 m/s2, MTVV 3 m/s2, VDV 4 m/s1.75",
    )


def test_table_round_trip_keeps_values_and_attrs():
    pytest.importorskip("pandas")
    for daily in (True, False):
        r = _result(daily=daily)
        df = r.to_pandas()
        assert list(df.columns) == ["location", "rms_ms2", "mtvv_ms2", "vdv_ms175",
                                    "crest_factor", "a8_ms2", "vdv_exposure_ms175"]  # fmt: skip
        assert df["location"].tolist() == ["plate", "heel", "toes"]
        assert df.attrs == {"weighting": "Wk", "method": "fft", "duration_s": 4.0,
                            "exposure_duration_h": 2.0 if daily else None, "model_name": "fas7",
                            "params_label": "beta",
                            "record_source": "data/rec_synthetic.csv: made here"}  # fmt: skip
        assert all(df[c].dtype == np.float64 for c in df.columns[1:])
        if not daily:
            assert df["a8_ms2"].isna().all() and df["vdv_exposure_ms175"].isna().all()
        back = ex.ExposureResult.from_pandas(df)
        for name in ("rms_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor"):
            np.testing.assert_array_equal(getattr(back, name), getattr(r, name))
        if daily:
            np.testing.assert_array_equal(back.a8_ms2, r.a8_ms2)
            np.testing.assert_array_equal(back.vdv_exposure_ms175, r.vdv_exposure_ms175)
        else:
            assert back.a8_ms2 is None and back.vdv_exposure_ms175 is None
        assert back.to_dict() == r.to_dict()
        assert back.time_s.shape == (0,) and back.weighted_ms2.shape == (0, 3)
    # a table without attrs: empty provenance, NaN duration
    df = _result().to_pandas()
    df.attrs.clear()
    bare = ex.ExposureResult.from_pandas(df)
    assert (bare.weighting, bare.method, bare.model_name, bare.params_label, bare.record_source) \
        == ("", "", "", "", "")  # fmt: skip
    assert np.isnan(bare.duration_s) and bare.a8_ms2 is None


def test_plot_title_names_the_record_and_says_synthetic():
    import matplotlib.pyplot as plt

    p = _result().plot()
    ax = p.ax
    assert ax.get_title() == "fas7 beta: exposure to rec_synthetic.csv (SYNTHETIC record)"
    assert ax.get_ylabel() == "Wk-weighted acceleration (m/s$^2$)"
    bars = {c.get_label(): [b.get_height() for b in c.patches] for c in ax.containers}
    assert bars == {"$a_w$ (r.m.s.)": [1.0, 0.5, 2.0], "MTVV (1 s)": [1.5, 0.75, 3.0]}
    widths = [b.get_width() for c in ax.containers for b in c.patches]
    centres = [[b.get_x() + b.get_width() / 2 for b in c.patches] for c in ax.containers]
    np.testing.assert_allclose(widths, 0.4, rtol=1e-12)
    np.testing.assert_allclose(centres, [[-0.2, 0.8, 1.8], [0.2, 1.2, 2.2]], atol=1e-12)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["plate", "heel", "toes"]
    assert p.figure.get_size_inches().tolist() == [7.0, 3.6]
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    assert isinstance(p.figure.get_layout_engine(), ConstrainedLayoutEngine)
    assert ax.get_legend().get_texts()[0].get_fontsize() == 8
    assert ax.title.get_fontsize() == 9
    plt.close(p.figure)
    measured = _result(source="/data/plate.csv")
    p = measured.plot(label="run")
    assert p.ax.get_title() == "fas7 run: exposure to plate.csv"
    plt.close(p.figure)
    p = _result(source="").plot()
    assert p.ax.get_title() == "fas7 beta: exposure to record"
    plt.close(p.figure)


def test_compare_names_the_sets():
    import matplotlib.pyplot as plt

    a, b = _result(), _result(plate=2.0)
    named = a._named_sets(b)
    assert [n for n, _ in named] == ["beta", "beta"] and named[1][1] is b
    unlabelled = ex.ExposureResult(**{**vars(b), "params_label": ""})
    assert [n for n, _ in unlabelled._named_sets([a, unlabelled])] == ["model", "beta", "set 2"]
    assert [n for n, _ in a._named_sets({"soft": b, 3: b})] == ["beta", "soft", "3"]
    with pytest.raises(BiodynError) as exc:
        a._named_sets([b, 1.0])
    assert str(exc.value) == "compare takes ExposureResult objects; got float"
    p = a.plot(compare={"soft": b}, label="x", hatch="//")
    assert len(p.axes) == 2
    patches = [b for ax in p.axes for c in ax.containers for b in c.patches]
    assert patches and all(b.get_hatch() == "//" for b in patches)
    plt.close(p.figure)
    fig, (ax, _other) = plt.subplots(1, 2)
    p = a.plot(ax=ax, compare=[b])
    assert p.axes == (ax,)  # the Axes given, not every Axes of its figure
    plt.close(fig)


def test_histories_and_values_as_tables():
    pytest.importorskip("pandas")
    xr = pytest.importorskip("xarray")
    x = np.sin(2 * np.pi * 5.0 * np.arange(200) / 100.0)
    r = ex.foot_acceleration(_fas7(), x, "alpha", fs_hz=100.0, locations=("toes",))
    df = r.to_pandas()
    assert df.columns.tolist() == ["time_s", "plate_ms2", "toes_ms2"]
    np.testing.assert_array_equal(df["plate_ms2"], x)
    np.testing.assert_array_equal(df["toes_ms2"], r.location("toes"))
    ds = r.to_xarray()
    assert isinstance(ds, xr.Dataset) and ds["acceleration"].dims == ("time", "location")
    np.testing.assert_array_equal(ds["acceleration"].sel(location="toes"), r.location("toes"))
    e = ex.exposure(_fas7(), x, "alpha", fs_hz=100.0, weighting="none")
    ds = e.to_xarray()
    np.testing.assert_array_equal(ds["rms_ms2"], e.rms_ms2)
    assert ds["rms_ms2"].sel(location="plate") == pytest.approx(1 / np.sqrt(2), rel=1e-12)
    np.testing.assert_array_equal(ds["weighted_acceleration"], e.weighted_ms2)
