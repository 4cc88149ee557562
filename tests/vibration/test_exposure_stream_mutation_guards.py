"""Parts of ``biodyn.vibration.exposure_stream`` the whole-record comparisons do not reach.

Each against an independent source: the metrics of a sine and of a burst in closed form
(ISO 2631-1:1997 6.1, 6.3.1, 6.3.2: mean of sin^2 = 1/2, of sin^4 = 3/8); the recurrence of
``_SystemStream`` (modal and, for a defective matrix, the plain one) against
``scipy.signal.dlsim`` of the fine-rate system sampled at the record's samples, as its docstring
states; the refusals by the rules the module documents.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

import biodyn
from biodyn.errors import BiodynError, DataFileError
from biodyn.vibration import exposure_stream as es
from biodyn.vibration.exposure import exposure, synthetic_plate_record


@pytest.fixture(scope="module")
def fas7():
    return biodyn.models.fas7()


def _cuts(a, sizes):
    out, i = [], 0
    for s in sizes:
        out.append(a[i : i + s])
        i += s
    return [*out, a[i:]]


# ---------------------------------------------------------------- the metrics in closed form


@pytest.mark.parametrize("sizes", [[], [1, 0, 7, 250], [999, 1, 1, 3000]])
def test_metrics_of_a_sine_in_closed_form(sizes):
    # A sin(2 pi 5 t) at 1 kHz for 4 s (whole periods) and a cosine of half that amplitude:
    # a_w = A/sqrt2, MTVV over whole periods = A/sqrt2, VDV = (3/8 A^4 T)^(1/4), crest = sqrt2
    fs, amp = 1000.0, np.array([2.0, 1.0])
    t = np.arange(4000) / fs
    a = np.stack([amp[0] * np.sin(2 * np.pi * 5 * t), amp[1] * np.cos(2 * np.pi * 5 * t)], 1)
    acc = es.MetricsAccumulator(2, 1000)
    for piece in _cuts(a, sizes):
        acc.push(piece)
    v = acc.values(fs)
    assert acc.n == 4000
    np.testing.assert_allclose(v["rms_ms2"], amp / np.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(v["mtvv_ms2"], amp / np.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(v["vdv_ms175"], (3 / 8 * amp**4 * 4.0) ** 0.25, rtol=1e-12)
    np.testing.assert_allclose(v["crest_factor"], np.sqrt(2), rtol=1e-12)


@pytest.mark.parametrize("sizes", [[], [300, 2], [1] * 40, [1200, 1], [175], [7] * 60])
def test_mtvv_of_a_burst_in_closed_form(sizes):
    # zeros, a burst of 1 m/s^2 for half the window, zeros: the largest 1-s mean square is 1/2;
    # the burst lies across chunk boundaries, and the window spans more than one chunk
    fs, n_win = 100.0, 100
    a = np.zeros((400, 1))
    a[150:200] = 1.0
    a[300] = -3.0  # a lone spike: mean square 9/100 over the window, peak 3
    acc = es.MetricsAccumulator(1, n_win)
    for piece in _cuts(a, sizes):
        acc.push(piece)
    v = acc.values(fs)
    assert v["mtvv_ms2"][0] == pytest.approx(np.sqrt(0.5), rel=1e-12)
    rms = np.sqrt((50 + 9) / 400)
    assert v["rms_ms2"][0] == pytest.approx(rms, rel=1e-12)
    assert v["crest_factor"][0] == pytest.approx(3 / rms, rel=1e-12)
    assert v["vdv_ms175"][0] == pytest.approx(((50 + 81) / fs) ** 0.25, rel=1e-12)


@pytest.mark.parametrize("cut", [150, 151, 249, 250])
def test_a_burst_of_one_window_across_a_boundary(cut):
    # a burst of exactly the window's length: only the window covering all of it has mean
    # square 1; the tail carried across the cut must hold the window's last n - 1 samples
    a = np.zeros((400, 1))
    a[150:250] = 1.0
    acc = es.MetricsAccumulator(1, 100)
    acc.push(a[:cut])
    acc.push(a[cut:])
    assert acc.values(100.0)["mtvv_ms2"][0] == pytest.approx(1.0, rel=1e-12)


def test_overflow_in_a_push_does_not_warn():
    # squares beyond double precision give inf and inf - inf in the running sums: no warning
    # while pushing (the values are refused, with the reason, in values())
    import warnings

    acc = es.MetricsAccumulator(1, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        acc.push(np.array([[1e200], [1.0], [1.0]]))
    with pytest.raises(DataFileError, match="not finite"):
        acc.values(1.0)


def test_a_window_of_one_sample_is_the_peak():
    acc = es.MetricsAccumulator(1, 1)
    for piece in ([[0.5], [-2.0]], np.zeros((0, 1)), [[1.0]]):
        acc.push(np.asarray(piece, dtype=float))
    assert acc.tail.shape == (0, 1)
    assert acc.values(1.0)["mtvv_ms2"][0] == 2.0


def test_a_zero_record_has_crest_zero_and_a_short_one_is_refused():
    acc = es.MetricsAccumulator(2, 10)
    acc.push(np.zeros((10, 2)))
    v = acc.values(10.0)
    assert v["crest_factor"].tolist() == [0.0, 0.0] and v["rms_ms2"].tolist() == [0.0, 0.0]
    assert v["mtvv_ms2"].tolist() == [0.0, 0.0]
    short = es.MetricsAccumulator(1, 10)
    short.push(np.ones((9, 1)))
    with pytest.raises(BiodynError, match=r"record \(0.9 s\) is shorter than .* window \(1 s\)"):
        short.values(10.0)
    with pytest.raises(BiodynError, match=r"record \(0 s\)"):
        es.MetricsAccumulator(1, 10).values(10.0)


def test_non_finite_metrics_name_the_peak():
    acc = es.MetricsAccumulator(1, 2)
    acc.push(np.array([[1e200], [1.0]]))
    with pytest.raises(DataFileError, match=r"\(rms_ms2, mtvv_ms2, vdv_ms175\) are not finite"):
        acc.values(1.0)
    with pytest.raises(DataFileError) as e:
        acc.values(1.0)
    assert str(e.value) == (
        "the exposure values (rms_ms2, mtvv_ms2, vdv_ms175) are not finite: the record reaches "
        "1e+200 m/s^2 weighted, beyond what double precision can square; check the unit of the "
        "acceleration (m/s^2) and the channel"
    )


# ---------------------------------------------------------------- the recurrence


def _dlsim_at_records(ad, bd, cd, dd, d):
    """Fine-rate y_n = C x_n + D u_n, x_{n+1} = A x_n + B u_n; the outputs at n = up k."""
    u = d.reshape(-1)
    sys = scipy.signal.dlti(ad, bd[:, None], cd, dd[:, None], dt=1.0)
    _, y, _ = scipy.signal.dlsim(sys, u)
    return np.asarray(y).reshape(u.size, -1)[:: d.shape[1]]


@pytest.mark.parametrize("defective", [False, True])
def test_recurrence_is_the_fine_rate_system(defective):
    rng = np.random.default_rng(3)
    if defective:  # a Jordan block: no eigenbasis, the plain recurrence
        ad = np.array([[0.9, 1.0, 0.0], [0.0, 0.9, 0.0], [0.0, 0.0, -0.5]])
    else:  # a rotation (complex pair) and a real mode
        r, th = 0.95, 0.3
        ad = np.array([[r * np.cos(th), -r * np.sin(th), 0.0],
                       [r * np.sin(th), r * np.cos(th), 0.0], [0.0, 0.2, 0.6]])  # fmt: skip
    bd, cd, dd = rng.normal(size=3), rng.normal(size=(2, 3)), rng.normal(size=2)
    sy = es._SystemStream(ad, bd, cd, dd, 4)
    assert sy.modal is (not defective)
    d = rng.normal(size=(23, 4))
    want = _dlsim_at_records(ad, bd, cd, dd, d)
    got = np.concatenate([sy.respond(d[:5]), sy.respond(d[5:5]), sy.respond(d[5:])])
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)
    assert sy.respond(d[:0]).shape == (0, 2)


def test_polyphase_taps_are_resample_polys():
    # the phases interleaved are resample_poly's filter applied to an impulse
    taps, delay = es._phases(4)
    x = np.zeros(40)
    x[0] = 1.0
    ref = scipy.signal.resample_poly(x, 4, 1)
    fine = np.zeros(4 * taps[0].size + 100)
    for r, h in enumerate(taps):
        fine[r : r + 4 * h.size : 4] = h
    np.testing.assert_allclose(fine[delay : delay + 60], ref[:60], atol=1e-15)
    assert es._phases(1) == ([pytest.approx(np.ones(1))], 0)


# ---------------------------------------------------------------- refusals and labels


def test_foot_acceleration_stream_refuses_bad_input(fas7):
    for bad in (0, 2.0, -1, "4"):
        with pytest.raises(BiodynError, match="oversample must be a positive integer"):
            list(es.foot_acceleration_stream(fas7, [np.ones(10)], 1000.0, oversample=bad))
    with pytest.raises(DataFileError, match=r"^the acceleration contains NaN or infinite values$"):
        list(es.foot_acceleration_stream(fas7, [np.ones(10), [1.0, np.inf]], 1000.0))
    assert list(es.foot_acceleration_stream(fas7, [], 1000.0)) == []  # nothing in, nothing out
    # one location: the plate and that location
    out = np.concatenate(list(es.foot_acceleration_stream(fas7, [np.ones(50)], 1000.0,
                                                          locations=("toes",))))  # fmt: skip
    assert out.shape == (50, 2)
    np.testing.assert_array_equal(out[:, 0], 1.0)


def test_require_tolerances():
    es.require_tolerances("none", 100.0)  # not an ISO 8041-1 weighting: nothing to check
    es.require_tolerances("Wk", 1000.0)  # passes at 1 kHz (docs/exposure.md)
    with pytest.raises(BiodynError, match=r"ISO 8041-1 instrument must.*--method fft"):
        es.require_tolerances("Wk", 500.0)  # fails in the upper skirt at 500 Hz
    with pytest.raises(BiodynError, match="corner"):
        es.require_tolerances("Wh", 1000.0)  # Wh's 1259 Hz corner above 0.45 fs


def test_exposure_stream_refusals(fas7):
    a = [np.ones(2000)]
    for fs in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(BiodynError, match="sample rate must be a positive number"):
            es.exposure_stream(fas7, a, fs)
    with pytest.raises(BiodynError, match=r"window of 0\.0001 s is shorter than one sample"):
        es.exposure_stream(fas7, a, 1000.0, tau_s=1e-4)
    for h in (0.0, -2.0, np.nan):
        with pytest.raises(BiodynError, match="exposure duration must be a positive number"):
            es.exposure_stream(fas7, a, 1000.0, duration_h=h)
    walk7 = biodyn.models.walk7()
    with pytest.raises(BiodynError, match="not a base-excited model"):
        es.exposure_stream(walk7, a, 1000.0)
    with pytest.raises(BiodynError, match="one parameter set"):
        es.exposure_stream(fas7, a, 1000.0, np.stack([fas7._as_params(None)] * 2))


def test_exposure_stream_labels_and_a_window_of_two_seconds(fas7):
    rec = synthetic_plate_record(duration_s=5.0, seed=2)
    a, fs = rec.acceleration_ms2, rec.fs_hz
    assert es.exposure_stream(fas7, [a], fs, "beta").params_label == "beta"
    assert es.exposure_stream(fas7, [a], fs).params_label == fas7.default_set
    got = es.exposure_stream(fas7, [a], fs, fas7._as_params("beta"), source="s.csv", tau_s=2.0)
    assert got.params_label == "custom" and got.record_source == "s.csv"
    assert got.time_s.size == 0 and got.weighted_ms2.shape == (0, 6)
    assert es.exposure_stream(fas7, [a], fs, params_label="mine").params_label == "mine"
    # tau = 2 s, as the whole-record route computes it
    ref = exposure(fas7, rec, "beta", method="filter", tau_s=2.0)
    np.testing.assert_allclose(got.mtvv_ms2, ref.mtvv_ms2, rtol=1e-10)
    un = es.exposure_stream(fas7, [a], fs, weighting="Unweighted")
    assert (un.weighting, un.method) == ("none", "none")
    # 8 h a day: A(8) is a_w; the day's VDV scales with the fourth root of the time
    day = es.exposure_stream(fas7, [a], fs, duration_h=8.0)
    np.testing.assert_allclose(day.a8_ms2, day.rms_ms2, rtol=1e-15)
    np.testing.assert_allclose(day.vdv_exposure_ms175,
                               day.vdv_ms175 * (8 * 3600 / 5.0) ** 0.25, rtol=1e-12)  # fmt: skip


def test_exposure_stream_defaults_and_result_fields(fas7):
    # defaults: Wk, tau = 1 s, oversample 4, no source; the result says what it is
    rec = synthetic_plate_record(duration_s=4.0, seed=6)
    a, fs = rec.acceleration_ms2, rec.fs_hz
    got = es.exposure_stream(fas7, [a[:999], a[999:]], fs)
    ref = exposure(fas7, rec, method="filter", weighting="Wk", tau_s=1.0)
    for k in ("rms_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor"):
        np.testing.assert_allclose(getattr(got, k), getattr(ref, k), rtol=1e-10, err_msg=k)
    assert (got.weighting, got.method, got.record_source) == ("Wk", "filter", "")
    assert got.locations == ("plate", *fas7.output_names) == ref.locations
    assert got.model_name == fas7.name and got.duration_s == pytest.approx(a.size / fs)
    assert got.exposure_duration_h is None and got.a8_ms2 is None
    assert got.vdv_exposure_ms175 is None
    # half an hour and two hours a day: A(8) = a_w sqrt(T / 8 h)
    for h in (0.5, 2.0):
        day = es.exposure_stream(fas7, [a], fs, duration_h=h)
        assert day.exposure_duration_h == h
        np.testing.assert_allclose(day.a8_ms2, day.rms_ms2 * np.sqrt(h / 8), rtol=1e-14)
    # oversample 1 reaches the model: the a_w of foot_acceleration_stream's own outputs
    y = np.concatenate(list(es.foot_acceleration_stream(fas7, [a], fs, oversample=1)))
    one = es.exposure_stream(fas7, [a], fs, weighting="none", oversample=1)
    np.testing.assert_allclose(one.rms_ms2, np.sqrt(np.mean(y**2, axis=0)), rtol=1e-12)


def test_a_window_of_one_sample_at_1_hz(fas7):
    # fs = 1 Hz and tau = 1 s: a window of one sample is allowed (MTVV = peak), unweighted
    a = np.sin(np.arange(40) * 0.7)
    got = es.exposure_stream(fas7, [a], 1.0, weighting="none")
    np.testing.assert_allclose(got.mtvv_ms2, got.crest_factor * got.rms_ms2, rtol=1e-12)


def test_the_tolerance_check_runs_for_a_weighting(fas7):
    # 500 Hz misses ISO 8041-1's tolerances for Wk: refused before any work, unweighted is not
    a = np.ones(2000)
    with pytest.raises(BiodynError, match="ISO 8041-1 instrument"):
        es.exposure_stream(fas7, [a], 500.0)
    es.exposure_stream(fas7, [a], 500.0, weighting="none")


def test_vdv_draws_refusals(fas7):
    p = fas7._as_params(None)
    sets = np.array([p])
    for fs in (0.0, np.nan):
        with pytest.raises(BiodynError, match="sample rate must be a positive number"):
            es.vdv_draws(fas7, [np.ones(100)], fs, sets)
    with pytest.raises(BiodynError, match="oversample must be a positive integer"):
        es.vdv_draws(fas7, [np.ones(100)], 1000.0, sets, oversample=0)
    with pytest.raises(BiodynError, match=r"got shape \(0, 6\)"):
        es.vdv_draws(fas7, [np.ones(100)], 1000.0, np.zeros((0, 6)))
    with pytest.raises(DataFileError, match="NaN or infinite"):
        es.vdv_draws(fas7, [np.ones(100), [np.nan]], 1000.0, sets)
    with pytest.raises(DataFileError, match="VDV is not finite"):
        es.vdv_draws(fas7, [np.full(2000, 1e200)], 1000.0, sets)
    with pytest.raises(BiodynError, match="the record is empty"):
        es.vdv_draws(fas7, [np.zeros(0)], 1000.0, sets)
    with pytest.raises(BiodynError, match="the record is empty"):
        es.vdv_draws(fas7, [], 1000.0, sets)


def test_empty_pieces_are_no_samples(fas7):
    # a piece of no samples anywhere in the stream changes nothing (it was a scipy ValueError,
    # "v cannot be empty")
    rec = synthetic_plate_record(duration_s=3.0, seed=1)
    a, fs, e = rec.acceleration_ms2, rec.fs_hz, np.zeros(0)
    ref = es.exposure_stream(fas7, [a], fs)
    got = es.exposure_stream(fas7, [e, a[:100], e, e, a[100:], e], fs)
    for k in ("rms_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor"):
        np.testing.assert_allclose(getattr(got, k), getattr(ref, k), rtol=1e-12)
    p = np.array([fas7._as_params(None)])
    np.testing.assert_allclose(es.vdv_draws(fas7, [e, a[:5], e, a[5:], e], fs, p),
                               es.vdv_draws(fas7, [a], fs, p), rtol=1e-12)  # fmt: skip


@pytest.mark.parametrize("numba", ["0", "1"])
def test_vdv_draws_unweighted_is_the_fourth_power_sum(fas7, monkeypatch, numba):
    # weighting "none": VDV = (sum y^4 / fs)^(1/4) of foot_acceleration_stream's outputs
    monkeypatch.setenv("BIODYN_NO_NUMBA", numba)
    rec = synthetic_plate_record(duration_s=3.0, seed=5)
    a, fs = rec.acceleration_ms2, rec.fs_hz
    p = fas7._as_params("beta")
    y = np.concatenate(list(es.foot_acceleration_stream(fas7, [a], fs, p)))
    want = (np.sum(y[:, 1:] ** 4, axis=0) / fs) ** 0.25
    got = es.vdv_draws(fas7, [a[:7], a[7:]], fs, np.array([p, p]), weighting="none")
    np.testing.assert_allclose(got, [want, want], rtol=1e-10)


def test_a_window_of_two_samples_across_a_boundary():
    acc = es.MetricsAccumulator(1, 2)
    acc.push(np.array([[0.0], [1.0]]))
    acc.push(np.array([[1.0], [0.0]]))
    assert acc.values(1.0)["mtvv_ms2"][0] == 1.0


@pytest.mark.parametrize("up", [1, 2, 3])
def test_the_plate_column_is_the_record_and_no_chunk_is_empty(fas7, up):
    # the plate column is the record itself at any oversampling; a column-shaped chunk is read
    # as its samples; the stream yields no empty chunk while the filter's delay fills
    rec = synthetic_plate_record(duration_s=2.0, seed=4)
    a = rec.acceleration_ms2
    parts = [a[:1], a[1:3].reshape(-1, 1), a[3:]]
    out = list(es.foot_acceleration_stream(fas7, parts, rec.fs_hz, oversample=up))
    assert all(c.shape[0] > 0 for c in out)
    y = np.concatenate(out)
    np.testing.assert_array_equal(y[:, 0], a)
    flat = np.concatenate(list(es.foot_acceleration_stream(fas7, [a], rec.fs_hz, oversample=up)))
    np.testing.assert_allclose(y, flat, rtol=0, atol=1e-12 * np.abs(flat).max())


def test_every_iso_8041_weighting_is_checked(monkeypatch):
    # the nine weightings of ISO 8041-1 Table 4 are graded (a stand-in grader that fails them
    # all); any other name (none, a custom weighting) is not
    seen = []

    def failing(name, fs):
        seen.append(name)
        return {"passes": False, "reason": f"{name} misses"}

    monkeypatch.setattr(es, "check_tolerances", failing)
    monkeypatch.setattr(es, "digital_filter", lambda name, fs: None)
    nine = ("Wb", "Wc", "Wd", "We", "Wf", "Wh", "Wj", "Wk", "Wm")
    for name in nine:
        with pytest.raises(BiodynError, match=f"^{name} misses; the causal filter"):
            es.require_tolerances(name, 1000.0)
    assert tuple(seen) == nine
    es.require_tolerances("Wx", 1000.0)
    assert tuple(seen) == nine


def test_vdv_draws_options(fas7):
    # oversample 1, "Unweighted" in any case and fs = 1 Hz are accepted, as by exposure_stream
    rec = synthetic_plate_record(duration_s=2.0, seed=8)
    a, fs = rec.acceleration_ms2, rec.fs_hz
    p = fas7._as_params(None)
    got = es.vdv_draws(fas7, [a], fs, [p], weighting="Unweighted", oversample=1)
    ref = es.exposure_stream(fas7, [a], fs, p, weighting="none", oversample=1)
    np.testing.assert_allclose(got[0], ref.vdv_ms175[1:], rtol=1e-10)
    slow = np.sin(np.arange(30) * 0.4)
    got1 = es.vdv_draws(fas7, [slow], 1.0, [p], weighting="none")
    ref1 = es.exposure_stream(fas7, [slow], 1.0, p, weighting="none")
    np.testing.assert_allclose(got1[0], ref1.vdv_ms175[1:], rtol=1e-10)
    with pytest.raises(BiodynError, match="sample rate must be a positive number; got inf"):
        es.vdv_draws(fas7, [a], np.inf, [p])
