"""Guards of ``biodyn.io.grf`` (issue 24: mutation score of the force-record reader).

Every file here is written by hand in ``tmp_path`` with known times and forces, so each value
read back, each line number and each one-line message is known exactly; the rules are those of
the module's docstrings and docs/records.md (columns from 1 or by name, times strictly
increasing, 10 Hz-100 kHz, the uniform-sampling rule, N/kN/lbf/BW, the sign and unit checks).
The unit factors are the definitions (1 lbf = 4.4482216152605 N exactly, 1 kN = 1000 N).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io import grf as G
from biodyn.io.grf import GroundForceRecord, read_grf


def _write(tmp_path: Path, text: str, name: str = "g.csv") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _csv(t, f, head: str = "t,fz\n", fmt: str = "{:.3f},{:.1f}\n") -> str:
    return head + "".join(fmt.format(a, b) for a, b in zip(t, f, strict=True))


T10 = np.arange(10) * 0.01
F10 = 500.0 + 10.0 * np.arange(10)


# -- the record ----------------------------------------------------------------------------------


def test_duration_and_rate_closed_form():
    rec = GroundForceRecord(np.array([1.0, 1.25, 1.5, 1.75, 2.0]), np.ones(5))
    assert rec.duration == 1.0
    assert rec.sample_rate_hz == 4.0


def test_uneven_sampling_judged_from_the_printed_times_when_none_given():
    # times of 4 decimals: one unit (1e-4 s) of jitter is printing, not unevenness
    t = np.array([0.0, 0.01, 0.0201, 0.03, 0.04])
    rec = GroundForceRecord(t, np.ones(5))
    assert rec.time_precision_s is None
    assert rec.uneven_sampling is None
    # the same intervals with a stated precision of 1e-2 s: the relative rule alone refuses
    assert GroundForceRecord(t, np.ones(5), time_precision_s=1e-2).uneven_sampling is not None
    # 5e-4 s off with 4 decimals: uneven
    t2 = np.array([0.0, 0.01, 0.0205, 0.03, 0.04])
    msg = GroundForceRecord(t2, np.ones(5)).uneven_sampling
    assert msg is not None and "printed precision of 0.0001 s" in msg


def test_window_is_closed_and_keeps_both_feet():
    t = np.arange(6) * 0.5
    rec = GroundForceRecord(t, 10.0 * t, "x", force_left=20.0 * t)
    w = rec.window(0.5, 1.5)
    np.testing.assert_array_equal(w.t, [0.5, 1.0, 1.5])
    np.testing.assert_array_equal(w.force, [5.0, 10.0, 15.0])
    np.testing.assert_array_equal(w.force_left, [10.0, 20.0, 30.0])
    assert w.source == "x"
    assert rec.window(0.4, 1.1).t.tolist() == [0.5, 1.0]
    assert GroundForceRecord(t, t).window(0.0, 0.5).force_left is None


def test_window_errors():
    rec = GroundForceRecord(np.arange(6) * 0.5, np.ones(6))
    with pytest.raises(DataFileError) as exc:
        rec.window(1.0, 1.0)
    assert str(exc.value) == "window end 1.0 must be greater than its start 1.0"
    with pytest.raises(DataFileError) as exc:
        rec.window(0.6, 1.2)
    assert str(exc.value) == (
        "window [0.6, 1.2] s holds fewer than two samples of the record (0 to 2.5 s); "
        "choose times inside it"
    )


def test_scaled_both_feet():
    rec = GroundForceRecord(np.arange(3.0), np.array([1.0, 2.0, 3.0]), force_left=np.ones(3))
    s = rec.scaled(2.5)
    np.testing.assert_array_equal(s.force, [2.5, 5.0, 7.5])
    np.testing.assert_array_equal(s.force_left, [2.5, 2.5, 2.5])
    assert GroundForceRecord(np.arange(3.0), np.ones(3)).scaled(2.0).force_left is None


# -- argument checks -------------------------------------------------------------------------------


def test_bad_time_unit(tmp_path):
    p = _write(tmp_path, _csv(T10, F10))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, time_unit="min")
    assert str(exc.value) == "time_unit must be 's' or 'ms'; got 'min'"


@pytest.mark.parametrize("label", ["time_column", "force_column", "left_force_column"])
@pytest.mark.parametrize("c", [0, -2, np.int64(0)])
def test_column_below_one(tmp_path, label, c):
    p = _write(tmp_path, _csv(T10, F10))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, **{label: c})
    assert str(exc.value) == (
        f"{label} = {c}: columns are 1-based, counted from 1 as on the command line "
        "(--time-column 1 is the first column); give 1 or more"
    )


@pytest.mark.parametrize("label", ["time_column", "force_column", "left_force_column"])
@pytest.mark.parametrize("c", [True, 2.0, [2]])
def test_column_of_the_wrong_type(tmp_path, label, c):
    p = _write(tmp_path, _csv(T10, F10))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, **{label: c})
    assert str(exc.value) == f"{label} must be a whole column number counted from 1; got {c!r}"


def test_numpy_integer_columns(tmp_path):
    p = _write(tmp_path, _csv(T10, F10, "t,a,fz\n", "{:.3f},1,{:.1f}\n"))
    rec = read_grf(p, time_column=np.int64(1), force_column=np.int32(3))
    np.testing.assert_allclose(rec.force, F10)
    p2 = _write(
        tmp_path, "".join(f"{a:.3f},1,{b:.1f},7\n" for a, b in zip(T10, F10, strict=True)), "l.csv"
    )
    rec = read_grf(p2, force_column=3, left_force_column=np.int64(4))
    np.testing.assert_array_equal(rec.force_left, np.full(10, 7.0))


def test_missing_file_and_folder(tmp_path):
    for p in (tmp_path / "nope.csv", tmp_path):
        with pytest.raises(DataFileError) as exc:
            read_grf(p)
        assert str(exc.value) == f"force file {p} does not exist; give the path of a CSV file"


def test_not_utf8(tmp_path):
    p = tmp_path / "g.csv"
    p.write_bytes(b"t,fz\n0.0,\xff1\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == f"force file {p} is not UTF-8 text (invalid start byte)"


def test_utf8_bom_is_dropped(tmp_path):
    p = tmp_path / "g.csv"
    p.write_bytes(b"\xef\xbb\xbf" + _csv(T10, F10, "time,fz\n").encode())
    rec = read_grf(p, time_column="time", force_column="fz")
    np.testing.assert_allclose(rec.t, T10)


def test_bad_delimiter(tmp_path):
    p = _write(tmp_path, _csv(T10, F10))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, delimiter="|")
    assert str(exc.value) == (
        "delimiter must be ',', ';', a tab, None (whitespace) or 'auto'; got '|'"
    )
    for d in (None, ",", ";", "\t"):
        text = _csv(T10, F10, "t fz\n", "{:.3f} {:.1f}\n").replace(" ", d or "  ")
        rec = read_grf(_write(tmp_path, text, "d.csv"), delimiter=d)
        np.testing.assert_allclose(rec.force, F10)


def test_header_false_and_true(tmp_path):
    p = _write(tmp_path, _csv(T10, F10, "time,fz\n"))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, header=False)
    assert str(exc.value) == f"{p}: header=False but the first row is not numbers: ['time', 'fz']"
    # header=True on an all-number file: the first row is taken as the names
    q = _write(tmp_path, _csv(T10, F10, "-0.01,8\n"), "n.csv")
    rec = read_grf(q, header=True)
    assert rec.t.size == 10 and rec.t[0] == 0.0
    assert read_grf(q).t.size == 11  # detected: no header, the first row is data
    assert read_grf(q, header=False).t.size == 11


def test_distinct_columns(tmp_path):
    p = _write(tmp_path, _csv(T10, F10))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, time_column=2, force_column="fz")
    assert str(exc.value) == "time_column (2), force_column (2) must be distinct columns"
    with pytest.raises(DataFileError) as exc:
        read_grf(p, left_force_column=2)
    assert str(exc.value) == (
        "time_column (1), force_column (2), left_force_column (2) must be distinct columns"
    )


def test_empty_and_one_row_files(tmp_path):
    p = _write(tmp_path, "\n\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == f"force file {p} is empty; it needs time and force columns"
    q = _write(tmp_path, "t,fz\n0.0,1.0\n", "one.csv")
    with pytest.raises(DataFileError) as exc:
        read_grf(q)
    assert str(exc.value) == f"force file {q} has 1 data row(s); need a time series"
    # a names row alone, with header=True: no data row
    r = _write(tmp_path, "t,fz\n", "h.csv")
    with pytest.raises(DataFileError) as exc:
        read_grf(r, header=True)
    assert str(exc.value) == f"force file {r} has 0 data row(s); need a time series"


# -- OpenSim defaults ------------------------------------------------------------------------------


def _mot(tmp_path, names, rows):
    head = "grf.mot\nversion=1\nnRows=10\nnColumns=4\nendheader\n"
    body = "\t".join(names) + "\n" + "".join("\t".join(f"{x:g}" for x in r) + "\n" for r in rows)
    return _write(tmp_path, head + body, "grf.mot")


def test_opensim_vertical_columns_by_default(tmp_path):
    rows = [(t, 5.0, 600 + i, 300 + i) for i, t in enumerate(T10)]
    p = _mot(tmp_path, ["time", "ground_force_vx", "ground_force_vy", "1_ground_force_vy"], rows)
    rec = read_grf(p)
    np.testing.assert_array_equal(rec.force, 600.0 + np.arange(10))
    np.testing.assert_array_equal(rec.force_left, 300.0 + np.arange(10))
    # a given left column is kept
    rec = read_grf(p, left_force_column=2)
    np.testing.assert_array_equal(rec.force_left, np.full(10, 5.0))
    # a given force column: no left foot added
    assert read_grf(p, force_column="1_ground_force_vy").force_left is None
    # the right foot only: no left
    q = _mot(tmp_path, ["time", "ground_force_vx", "ground_force_vy"], [r[:3] for r in rows])
    rec = read_grf(q)
    assert rec.force_left is None
    np.testing.assert_array_equal(rec.force, 600.0 + np.arange(10))
    # the left foot only: column 2 (no right column to default to)
    s = _mot(tmp_path, ["time", "ground_force_vx", "1_ground_force_vy"], [r[:3] for r in rows])
    rec = read_grf(s)
    assert rec.force_left is None
    np.testing.assert_array_equal(rec.force, np.full(10, 5.0))


# -- cells and times -------------------------------------------------------------------------------


def test_too_few_cells_message(tmp_path):
    p = _write(tmp_path, "t,a,fz\n0.0,1,500\n0.01,1\n0.02,1,510\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p, force_column=3)
    assert str(exc.value) == (
        f"{p}:3: 2 column(s), need at least 3 (time in column 1, force in column 3); "
        "check the delimiter"
    )


def test_non_number_messages(tmp_path):
    p = _write(tmp_path, "t,fz,left\n0.0,500,1\n0.01,5x0,2\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == f"{p}:3: force cell '5x0' (column 2, fz) is not a number"
    q = _write(tmp_path, "t,fz,left\n0.0,500,1\n0.01,500,a\n", "l.csv")
    with pytest.raises(DataFileError) as exc:
        read_grf(q, left_force_column=3)
    assert str(exc.value) == f"{q}:3: left force cell 'a' (column 3, left) is not a number"
    r = _write(tmp_path, "0.0,500\n0.0x,500\n", "n.csv")
    with pytest.raises(DataFileError) as exc:
        read_grf(r, header=False)
    assert str(exc.value) == f"{r}:2: time cell '0.0x' (column 1) is not a number"


def test_nan_message(tmp_path):
    p = _write(tmp_path, "t,fz\n0.0,500\n0.01,nan\n0.02,510\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == (
        f"{p}:3: force cell 'nan' (column 2) is NaN or infinite; remove or fill the gap"
    )
    q = _write(tmp_path, "t,fz\n0.0,500\n0.01,-inf\n", "i.csv")
    with pytest.raises(DataFileError, match="'-inf' \\(column 2\\) is NaN or infinite"):
        read_grf(q)


def test_times_must_increase(tmp_path):
    p = _write(tmp_path, "t,fz\n0.0,1\n0.01,2\n0.02,3\n0.02,4\n0.03,5\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == (
        f"{p}:5: time 0.02 s does not increase on the previous row's 0.02 s; times must be "
        "strictly increasing (time going backwards?)"
    )
    q = _write(tmp_path, "t,fz\n0.0,1\n0.01,2\n0.005,3\n", "b.csv")
    with pytest.raises(DataFileError, match=r"b.csv:4: time 0.005 s does not increase on the "):
        read_grf(q)


def test_rate_limits_and_their_guess(tmp_path):
    # 10 ms steps written in ms and read as s: 0.1 Hz, and 100 Hz in ms: milliseconds
    p = _write(tmp_path, _csv(np.arange(10) * 10.0, F10, fmt="{:.0f},{:.1f}\n"))
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == (
        f"{p}: the time column implies a sampling rate of 0.1 Hz, outside 10 Hz-100 kHz: it "
        "looks like milliseconds read as seconds: give time_unit='ms' (--time-unit ms) or "
        "convert the column to seconds"
    )
    rec = read_grf(p, time_unit="ms")
    np.testing.assert_allclose(rec.t, T10, rtol=0, atol=1e-15)
    assert rec.time_precision_s == pytest.approx(1e-3, rel=1e-12)  # whole ms
    # 1 s steps: 1 Hz, and 1 kHz in ms would be fine, so milliseconds again
    q = _write(tmp_path, _csv(np.arange(10.0), F10, fmt="{:.0f},{:.1f}\n"), "s.csv")
    with pytest.raises(DataFileError, match=r"1 Hz, outside .* milliseconds read as seconds"):
        read_grf(q)
    # 100 s steps: 0.01 Hz, and 10 Hz in ms: still the milliseconds guess (the limit is in)
    q2 = _write(tmp_path, _csv(np.arange(10) * 100.0, F10, fmt="{:.0f},{:.1f}\n"), "c.csv")
    with pytest.raises(DataFileError, match=r"0\.01 Hz, outside .* milliseconds read as"):
        read_grf(q2)
    # 1000 s steps: even in ms it is 1 Hz: the other guess
    r = _write(tmp_path, _csv(np.arange(10) * 1000.0, F10, fmt="{:.0f},{:.1f}\n"), "k.csv")
    with pytest.raises(DataFileError) as exc:
        read_grf(r)
    assert str(exc.value) == (
        f"{r}: the time column implies a sampling rate of 0.001 Hz, outside 10 Hz-100 kHz: it "
        "looks like a time column in the wrong unit, or not the time column (--time-column)"
    )
    # already in ms and too slow: not "milliseconds read as seconds"
    with pytest.raises(DataFileError, match=r": .* of 1 Hz, outside .* in the wrong unit"):
        read_grf(r, time_unit="ms")
    assert read_grf(q2, time_unit="ms").sample_rate_hz == pytest.approx(10.0)
    # too fast: 1 us steps, 1 MHz
    u = _write(tmp_path, _csv(np.arange(10) * 1e-6, F10, fmt="{:.6f},{:.1f}\n"), "u.csv")
    with pytest.raises(DataFileError, match=r"1e\+06 Hz, outside 10 Hz-100 kHz: .* wrong unit"):
        read_grf(u)
    # the limits themselves are in: 10 Hz and 100 kHz
    assert read_grf(_write(tmp_path, _csv(T10 * 10, F10), "10.csv")).sample_rate_hz == 10.0


def test_rate_from_the_median_interval(tmp_path):
    # one long gap among 100 Hz samples: the median says 100 Hz (the mean would say 50 Hz,
    # the check would pass either way, but the refusal then names the gap)
    t = np.concatenate([np.arange(10) * 0.01, 0.5 + np.arange(10) * 0.01])
    p = _write(tmp_path, _csv(t, np.full(20, 500.0)))
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value).startswith(f"{p}:12: samples are not uniformly spaced")
    assert "the worst interval is 0.41 s, from 0.09 to 0.5 s" in str(exc.value)


def test_precision_of_the_time_column(tmp_path):
    p = _write(tmp_path, _csv(T10, F10, fmt="{:.4f},{:.1f}\n"))
    assert read_grf(p).time_precision_s == pytest.approx(1e-4, rel=1e-12)
    # the most decimals of any row counts
    text = "t,fz\n0.00,1\n0.010,2\n0.02,3\n0.03,4\n"
    assert read_grf(_write(tmp_path, text, "m.csv")).time_precision_s == pytest.approx(1e-3)
    # the time column's decimals, not the force's
    text = "fz,t\n1.12345,0.00\n2.12345,0.01\n3.12345,0.02\n"
    rec = read_grf(_write(tmp_path, text, "r.csv"), time_column=2, force_column=1)
    assert rec.time_precision_s == pytest.approx(1e-2, rel=1e-12)


# -- the uniform clock -----------------------------------------------------------------------------


def test_jittered_stamps_read_on_their_clock(tmp_path):
    # 100 Hz stamps each late by 0 or 2 ms (a fifth of a step), written to the ms
    k = np.arange(40)
    late = np.where(k % 3 == 1, 0.002, 0.0)
    t = k * 0.01 + late
    p = _write(tmp_path, _csv(t, 500 + k, fmt="{:.3f},{:.1f}\n"))
    rec = read_grf(p)
    # the least-squares clock through the stamps (numpy's own fit, a second method)
    h, t0 = np.polyfit(k, np.round(t, 3), 1)
    np.testing.assert_allclose(rec.t, t0 + h * k, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(rec.force, 500.0 + k)
    dev = np.max(np.abs(np.round(t, 3) - (t0 + h * k)))
    assert rec.conversions == (
        f"time stamps jitter about a uniform {1 / h:.6g} Hz clock (intervals 8 to 12 ms, "
        f"every stamp within {dev * 1e3:.3g} ms of its slot, less than a quarter step): the "
        "samples are read on that clock, unchanged",
    )


def test_uneven_stamps_refused_naming_the_worst_interval(tmp_path):
    t = np.concatenate([np.arange(20) * 0.01, 0.2 + 0.02 + np.arange(20) * 0.01])
    p = _write(tmp_path, _csv(t, np.full(40, 500.0)))
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value) == (
        f"{p}:22: samples are not uniformly spaced (intervals 0.01 to 0.03 s for 0.0105128 s, "
        "beyond the time column's printed precision of 0.001 s): the worst interval is 0.03 s, "
        "from 0.19 to 0.22 s, and the stamps are not one uniform clock (gaps or a change of "
        "rate); resample the record onto a uniform grid by linear interpolation with "
        "--resample HZ (read_grf(..., resample=HZ))"
    )
    rec = read_grf(p, resample=100.0)
    assert rec.resample_hz == 100.0
    np.testing.assert_allclose(rec.t, np.arange(42) * 0.01, atol=1e-12)  # 0 to 0.41 s


# -- resampling ------------------------------------------------------------------------------------


def test_resample_by_linear_interpolation():
    t = np.array([0.0, 0.1, 0.3, 0.4])
    f = np.array([0.0, 10.0, 30.0, 20.0])
    rec = GroundForceRecord(t, f, "r", force_left=2 * f, time_precision_s=0.1)
    out = G.resample_record(rec, 20.0)
    np.testing.assert_allclose(out.t, np.arange(9) * 0.05, atol=1e-15)
    np.testing.assert_allclose(out.force, [0, 5, 10, 15, 20, 25, 30, 25, 20], atol=1e-12)
    np.testing.assert_allclose(out.force_left, 2 * out.force, atol=1e-12)
    assert out.time_precision_s is None
    assert out.resample_hz == 20.0
    assert out.conversions == (
        "resampled to 20 Hz by linear interpolation (intervals 0.1 to 0.2 s in the file)",
    )
    assert G.resample_record(GroundForceRecord(t, f), 20).force_left is None


def test_resample_grid_reaches_the_last_sample():
    # duration 0.3 s at 10 Hz: 0.3 * 10 is 2.9999999999999996 in floating point; the grid
    # still ends on the last sample (4 points)
    rec = GroundForceRecord(np.array([0.0, 0.1, 0.2, 0.3]), np.arange(4.0))
    out = G.resample_record(rec, 10.0)
    assert out.t.size == 4
    # and never beyond it
    out = G.resample_record(GroundForceRecord(np.array([0.0, 0.1, 0.2, 0.35]), np.ones(4)), 10.0)
    assert out.t.size == 4 and out.t[-1] <= 0.35


@pytest.mark.parametrize("bad", [9.99, 100_000.01, float("nan"), float("inf"), True, "20", None])
def test_resample_rate_refused(bad):
    rec = GroundForceRecord(np.arange(10) * 0.1, np.ones(10))
    with pytest.raises(DataFileError) as exc:
        G.resample_record(rec, bad)
    assert str(exc.value) == (
        f"resample must be a rate in Hz within 10-100000 (--resample HZ); got {bad!r}"
    )


def test_resample_limits_and_aliasing():
    rec = GroundForceRecord(np.arange(11) * 0.1, np.ones(11))  # 10 Hz
    assert G.resample_record(rec, 10).t.size == 11
    fast = GroundForceRecord(np.arange(101) * 1e-5, np.ones(101))  # 100 kHz
    assert G.resample_record(fast, 100_000).t.size == 101
    assert G.resample_record(fast, 50_000).t.size == 51  # exactly half: allowed
    with pytest.raises(DataFileError) as exc:
        G.resample_record(fast, 49_999)
    assert str(exc.value) == (
        "resample 49999 Hz is below half the record's rate (1e+05 Hz): linear interpolation "
        "that far down aliases the force; give a rate near the record's own"
    )


# -- units -----------------------------------------------------------------------------------------


def test_units_to_newtons():
    rec = GroundForceRecord(np.arange(3.0), np.array([1.0, 2.0, 0.5]), force_left=np.ones(3))
    assert G.to_newtons(rec, "N") is rec
    np.testing.assert_allclose(G.to_newtons(rec, "kN").force, [1000.0, 2000.0, 500.0])
    np.testing.assert_allclose(G.to_newtons(rec, "kN").force_left, [1000.0] * 3)
    np.testing.assert_allclose(
        G.to_newtons(rec, "lbf").force, [4.4482216152605, 8.896443230521, 2.22411080763025]
    )
    np.testing.assert_allclose(G.to_newtons(rec, "BW", 700.0).force, [700.0, 1400.0, 350.0])
    assert G.FORCE_UNITS == {"N": 1.0, "kN": 1000.0, "lbf": 4.4482216152605}


@pytest.mark.parametrize("bw", [None, 0.0, -700.0, float("nan"), float("inf")])
def test_body_weights_need_a_body_weight(bw):
    rec = GroundForceRecord(np.arange(3.0), np.ones(3))
    with pytest.raises(DataFileError) as exc:
        G.to_newtons(rec, "BW", bw)
    assert str(exc.value) == (
        "forces in body weights (--force-unit BW) need the body mass: give --body-mass KG or "
        "--body-mass model"
    )


def test_unknown_unit():
    rec = GroundForceRecord(np.arange(3.0), np.ones(3))
    for u in ("n", "kgf", "bw"):
        with pytest.raises(DataFileError) as exc:
            G.to_newtons(rec, u, 700.0)
        assert (
            str(exc.value) == f"force unit {u!r} is not known; use one of N, kN, BW (--force-unit)"
        )


# -- the force signal ------------------------------------------------------------------------------


def _rec(f, left=None, source="trial.csv"):
    f = np.asarray(f, dtype=float)
    return GroundForceRecord(np.arange(f.size) * 0.01, f, source, left)


def test_constant_force_refused():
    with pytest.raises(DataFileError) as exc:
        G.check_force_signal(_rec(np.full(20, 700.0)))
    assert str(exc.value) == (
        "trial.csv: the force is constant (700 N): no foot contact can be found; check the "
        "force column"
    )
    with pytest.raises(DataFileError) as exc:
        G.check_force_signal(_rec(np.zeros(20), source=""), what="plate force", unit="kN")
    assert str(exc.value) == (
        "the plate force is constant (0 kN): no foot contact can be found; check the force column"
    )
    # a change of one part in 1e8 of 700 N is a signal (the bound is 1e-9 of the largest)
    f = np.full(20, 700.0)
    f[3] += 700e-8
    G.check_force_signal(_rec(f))
    # negative constant too
    with pytest.raises(DataFileError, match="is constant \\(-700 N\\)"):
        G.check_force_signal(_rec(np.full(20, -700.0)))
    # a tiny signal near zero is judged against 1 (not against its own size)
    with pytest.raises(DataFileError, match="is constant"):
        G.check_force_signal(_rec(np.r_[np.zeros(19), 1e-10]))


def test_mostly_negative_force_refused():
    f = -np.r_[np.zeros(50), np.full(50, 700.0)]
    with pytest.raises(DataFileError) as exc:
        G.check_force_signal(_rec(f))
    assert str(exc.value) == (
        "trial.csv: the force is mostly negative (down to -700 N): a vertical ground reaction "
        "force is upward positive; flip its sign with --invert-force"
    )
    # the left foot is named so
    good = np.r_[np.zeros(50), np.full(50, 700.0)]
    with pytest.raises(DataFileError) as exc:
        G.check_force_signal(_rec(good, left=f, source=""))
    assert str(exc.value).startswith("the left force is mostly negative (down to -700 N)")
    # negative excursion twice the positive one: not yet "mostly negative"
    g = np.r_[np.full(10, -200.0), np.zeros(80), np.full(10, 100.0)]
    G.check_force_signal(_rec(g, source=""), unit="kN")
    # beyond twice: refused
    g2 = np.r_[np.full(10, -201.0), np.zeros(80), np.full(10, 100.0)]
    with pytest.raises(DataFileError, match="mostly negative"):
        G.check_force_signal(_rec(g2), unit="kN")
    # nothing positive at all, small negative values: mostly negative
    with pytest.raises(DataFileError, match="mostly negative"):
        G.check_force_signal(_rec(np.linspace(-5.0, -1.0, 100)), unit="kN")


def test_too_small_for_newtons():
    f = np.r_[np.zeros(50), np.full(50, 0.7)]
    with pytest.raises(DataFileError) as exc:
        G.check_force_signal(_rec(f))
    assert str(exc.value) == (
        "trial.csv: the force peaks at 0.7, too small for newtons (a walking adult loads a "
        "foot with 500-1,500 N): it looks like kilonewtons or body weights; declare the unit "
        "with --force-unit kN or --force-unit BW"
    )
    G.check_force_signal(_rec(f), unit="kN")
    G.check_force_signal(_rec(np.r_[np.zeros(50), np.full(50, 20.0)]))  # 20 N: accepted
    with pytest.raises(DataFileError, match=r"left force peaks at 19\.9"):
        G.check_force_signal(
            _rec(
                np.r_[np.zeros(50), np.full(50, 700.0)], left=np.r_[np.zeros(50), np.full(50, 19.9)]
            )
        )


# -- the two-plate trial -------------------------------------------------------------------------------


def test_two_plate_trial_by_hand():
    # contacts [0, 0.6], [1, 1.6], [2, 2.6], [3, 3.6] of a 1 s stride, 100 Hz; the force is
    # the time itself inside a contact (so every sample says where it came from), 0 outside
    t = np.round(np.arange(0, 4.0, 0.01), 10)
    inside = (t % 1.0) <= 0.6 + 1e-9
    f = np.where(inside, 100.0 + t, 0.0)
    rec = GroundForceRecord(t, f, "tm.csv")
    hs = np.array([0.0, 1.0, 2.0, 3.0])
    to = np.array([0.6, 1.6, 2.6, 3.6])
    out = G.two_plate_trial(rec, hs, to, 1, pad_s=0.2)
    # stride 1 s, half 0.5 s: stance 2 is moved back by 2 - (1 + 0.5) = 0.5 s
    assert out.source == "tm.csv (two-plate trial, stance 1)"
    assert out.t[0] == pytest.approx(0.8) and out.t[-1] == pytest.approx(2.6 - 0.5 + 0.2)
    # right plate: stance 1 up to half way to the next heel strike (1.8 s), then 0
    right_expected = np.where(out.t < 1.8, f[(t >= 0.8 - 1e-9) & (t <= 2.3 + 1e-9)], 0.0)
    np.testing.assert_allclose(out.force, right_expected)
    # left plate: the record at t + 0.5 between 1.8 and 2.8 s of the shifted time
    ts = out.t + 0.5
    expected_left = np.where((ts >= 1.8) & (ts < 2.8), np.interp(ts, t, f), 0.0)
    np.testing.assert_allclose(out.force_left, expected_left, atol=1e-9)
    # the left foot's heel strike, at 1.5 s, reads the record's 2.0 s: 102 N
    i = int(np.argmin(np.abs(out.t - 1.5)))
    assert out.force_left[i] == pytest.approx(102.0)
    assert out.force_left[np.argmin(np.abs(out.t - 1.25))] == 0.0


def test_two_plate_trial_needs_three_heel_strikes():
    rec = GroundForceRecord(np.arange(100) * 0.01, np.ones(100))
    hs = np.array([0.0, 1.0, 2.0])
    to = np.array([0.6, 1.6, np.nan])
    assert G.two_plate_trial(rec, hs, to, 0).t.size > 0
    for k, h, o in (
        (1, hs, to),
        (-1, hs, to),
        (0, hs[:2], to[:2]),
        (0, hs, np.array([0.6, np.nan, np.nan])),
    ):
        with pytest.raises(DataFileError) as exc:
            G.two_plate_trial(rec, h, o, k)
        assert str(exc.value) == f"stance {k} needs two complete stances and a third heel strike"


# -- edges found by the first mutation run -----------------------------------------------------------


def test_a_given_delimiter_is_used(tmp_path):
    # a tab-separated file whose third column holds commas: detection would take the comma
    # (it is on every data line), the given tab reads it right
    text = "t\tfz\tnote\n" + "".join(
        f"{a:.3f}\t{b:.1f}\ta,b\n" for a, b in zip(T10, F10, strict=True)
    )
    p = _write(tmp_path, text, "tab.txt")
    with pytest.raises(DataFileError):
        read_grf(p)
    rec = read_grf(p, delimiter="\t")
    np.testing.assert_allclose(rec.force, F10)


def test_header_false_message_shows_four_names(tmp_path):
    p = _write(tmp_path, "a,b,c,d,e\n0,1,2,3,4\n0.01,1,2,3,4\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p, header=False)
    assert str(exc.value) == (
        f"{p}: header=False but the first row is not numbers: ['a', 'b', 'c', 'd']"
    )


@pytest.mark.parametrize("label", ["time_column", "force_column", "left_force_column"])
def test_unknown_column_names_are_named_with_their_option(tmp_path, label):
    p = _write(tmp_path, _csv(T10, F10, "time,fz\n"))
    with pytest.raises(DataFileError) as exc:
        read_grf(p, **{label: "nope"})
    assert str(exc.value) == f"{p}: no column named 'nope' ({label}); the file's columns: time, fz"
    q = _write(tmp_path, _csv(T10, F10, ""), "bare.csv")
    with pytest.raises(DataFileError) as exc:
        read_grf(q, **{label: "fz"})
    assert str(exc.value) == (
        f"{q}: {label} 'fz' is a name but the file has no header row of names; give the "
        "column's number (counted from 1)"
    )


def test_non_number_beyond_the_named_columns(tmp_path):
    # two names over three columns: the third column's cell is named by its number only
    p = _write(tmp_path, "t,fz\n0.0,500,1\n0.01,510,x\n")
    with pytest.raises(DataFileError) as exc:
        read_grf(p, left_force_column=3)
    assert str(exc.value) == f"{p}:3: left force cell 'x' (column 3) is not a number"


def test_worst_interval_judged_against_the_mean_step(tmp_path):
    # 100 Hz with one interval short by 5 ms (ending on line 13) and one long by 4.9 ms (line 33): the
    # short one departs most from the mean step (about 10 ms); against a step shrunk by
    # 2/(n-1) it would be the long one
    dt = np.full(39, 0.01)
    dt[10] = 0.005
    dt[30] = 0.0149
    t = np.r_[0.0, np.cumsum(dt)]
    p = _write(tmp_path, _csv(t, np.full(40, 500.0), fmt="{:.4f},{:.1f}\n"))
    with pytest.raises(DataFileError) as exc:
        read_grf(p)
    assert str(exc.value).startswith(f"{p}:13: samples are not uniformly spaced")
    assert "the worst interval is 0.005 s, from 0.1 to 0.105 s" in str(exc.value)


def test_milliseconds_guess_stops_at_ten_hertz_in_ms(tmp_path):
    # steps of 100.05 s: 0.009995 Hz, and 9.995 Hz in ms: below 10 Hz even in ms, so not the
    # milliseconds guess
    p = _write(tmp_path, _csv(np.arange(10) * 100.05, F10, fmt="{:.2f},{:.1f}\n"))
    with pytest.raises(DataFileError, match=r"0\.009995 Hz, outside .* in the wrong unit"):
        read_grf(p)


def test_nearly_constant_force_is_constant():
    # a 700 N column with a wiggle of 1e-7 N (rounding of a constant): within 1e-9 of its
    # size, so constant
    f = np.full(20, 700.0)
    f[4] += 1e-7
    with pytest.raises(DataFileError, match=r"the force is constant \(700 N\)"):
        G.check_force_signal(_rec(f))


def test_mostly_negative_by_the_first_and_ninety_ninth_percentiles():
    # an inverted plate with one positive spike (an artefact): the 99th percentile, not the
    # peak, is its positive excursion (201 values: the 99th percentile is the 199th sorted)
    f = np.r_[np.full(150, -700.0), np.zeros(50), 900.0]
    assert np.percentile(f, 99) == 0.0
    with pytest.raises(DataFileError, match="mostly negative"):
        G.check_force_signal(_rec(f))
    # two deep values among 101 make the 1st percentile (the 2nd sorted value), not the 2nd
    g = np.r_[np.full(2, -250.0), np.zeros(97), np.full(2, 100.0)]
    with pytest.raises(DataFileError, match="mostly negative"):
        G.check_force_signal(_rec(g), unit="kN")


def test_mostly_negative_in_small_units():
    # a kN record, inverted: -1.5 against +0.5 is mostly negative whatever the unit
    f = np.r_[np.full(60, -1.5), np.zeros(20), np.full(21, 0.5)]
    with pytest.raises(DataFileError, match=r"mostly negative \(down to -1\.5 kN\)"):
        G.check_force_signal(_rec(f), unit="kN")


def test_two_plate_trial_of_a_1_2_s_stride_with_a_long_pad():
    # contacts [0.2, 0.9] + 1.2 k s (stance 0.7 s, swing 0.5 s), 1 kHz; force = 100 + time
    t = np.round(np.arange(0, 6.0, 0.001), 9)
    inside = ((t - 0.2) % 1.2) <= 0.7 + 1e-9
    f = np.where(inside & (t >= 0.2), 100.0 + t, 0.0)
    rec = GroundForceRecord(t, f, "tm.csv")
    hs = 0.2 + 1.2 * np.arange(5)
    to = hs + 0.7
    out = G.two_plate_trial(rec, hs, to, 1, pad_s=0.7)
    # half a stride is 0.6 s: stance 2 (heel strike 2.6 s) moves back by 2.6 - 2.0 = 0.6 s
    shift = 0.6
    assert out.t[0] == pytest.approx(hs[1] - 0.7, abs=1e-9)
    assert out.t[-1] == pytest.approx(to[2] - shift + 0.7, abs=1e-3)
    ts = out.t + shift
    # the left plate reads stance 2 only: zero from half way to stance 3 (3.55 s) on, although
    # the pad (longer than the 0.5 s swing) reaches into stance 3, which starts at 3.8 s
    assert ts[-1] > hs[3] + 0.1
    assert np.interp(ts[-1], t, f) > 100.0
    expected = np.where((ts >= 0.5 * (to[1] + hs[2])) & (ts < 0.5 * (to[2] + hs[3])),
                        np.interp(ts, t, f), 0.0)  # fmt: skip
    np.testing.assert_allclose(out.force_left, expected, atol=1e-9)
    assert np.all(out.force_left[ts >= 0.5 * (to[2] + hs[3])] == 0.0)
    # the default pad is 0.2 s
    assert G.two_plate_trial(rec, hs, to, 1).t[0] == pytest.approx(hs[1] - 0.2, abs=1e-9)
