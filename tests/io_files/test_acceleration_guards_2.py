"""Text acceleration records written by hand: every refusal's message and every number in it.

Each file here is a handful of lines whose rows, rates and channels are known, so the independent
answer is the file itself: the line a refusal names is counted in the text (comments and blank
lines included), the sample rate is (n - 1) over the span of the written times, the millisecond
guess's numbers are the written interval and its inverse (and a thousand times that), and the
checksum is :mod:`hashlib`'s of the bytes. The rules are the module's documented ones
(``biodyn.io.acceleration``'s docstring, docs/exposure.md).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io.acceleration import (
    AccelerationReader,
    AccelerationRecord,
    read_acceleration,
    read_axes,
    read_c3d_channels,
    sha256_file,
)


def _file(tmp_path: Path, text: str, name: str = "rec.csv") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _refusal(p: Path, channels=None, chunk_rows: int = 1 << 16) -> str:
    with pytest.raises(DataFileError) as exc:
        with AccelerationReader(p, channels, chunk_rows=chunk_rows) as rd:
            for _ in rd.chunks():
                pass
    return str(exc.value)


def _read(
    p: Path, channels=None, chunk_rows: int = 1 << 16
) -> tuple[AccelerationReader, np.ndarray]:
    with AccelerationReader(p, channels, chunk_rows=chunk_rows) as rd:
        data = np.concatenate(list(rd.chunks()))
    return rd, data


# -- opening -----------------------------------------------------------------------------------
def test_missing_file_and_too_few_columns_and_rows(tmp_path):
    missing = tmp_path / "none.csv"
    with pytest.raises(DataFileError) as exc:
        AccelerationReader(missing)
    assert str(exc.value) == f"acceleration file {missing} does not exist"
    one = _file(tmp_path, "0.0\n0.1\n0.2\n", "one.txt")
    assert _refusal(one) == f"{one}: need at least two columns (time s, acceleration m/s^2)"
    row = _file(tmp_path, "time_s,az\n0.0,1.0\n", "row.csv")
    assert _refusal(row) == f"{row}: fewer than 2 samples"
    for text in ("", "# only a comment\n\n", "time_s,az\n# no rows\n"):
        p = _file(tmp_path, text, "empty.csv")
        assert _refusal(p) == f"{p}: no numeric rows"


def test_undecodable_bytes_are_refused_with_the_path(tmp_path):
    p = tmp_path / "latin.csv"
    p.write_bytes(b"time_s,\xe9\n0.0,1.0\n0.1,2.0\n")
    msg = _refusal(p)
    assert msg.startswith(f"cannot read acceleration file {p}: ")
    assert "utf-8" in msg and "decode" in msg


# -- delimiters and names -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("sep", "name"), [(",", "c.csv"), ("\t", "t.tsv"), (";", "s.csv"), ("  ", "w.txt")]
)
def test_each_delimiter_gives_the_written_columns(tmp_path, sep, name):
    rows = "".join(f"{k / 100:.2f}{sep}{k}{sep}{-2 * k}\n" for k in range(5))
    p = _file(tmp_path, f"time_s{sep}ax{sep}az\n" + rows, name)
    rd, data = _read(p, ["az", "ax"])
    assert rd.names == ["time_s", "ax", "az"] and rd.columns == [2, 1]
    assert rd.labels == ["az", "ax"]
    np.testing.assert_array_equal(data, [[-2 * k, k] for k in range(5)])
    assert rd.fs_hz == pytest.approx(100.0, rel=1e-12)
    assert rd.n_samples == 5


def test_a_header_of_the_wrong_length_gives_column_numbers(tmp_path):
    p = _file(tmp_path, "time_s,az,extra\n0.0,1.0\n0.01,2.0\n0.02,3.0\n")
    rd = AccelerationReader(p)
    rd.close()
    assert rd.names == ["column 1", "column 2"]
    assert rd.columns == [1]


def test_a_trailing_delimiter_is_an_empty_column_not_a_header(tmp_path):
    p = _file(tmp_path, "0.0,1.0,\n0.01,2.0,\n0.02,3.0,\n")
    rd, data = _read(p, ["2"])
    assert rd.names == ["column 1", "column 2", "column 3"]
    np.testing.assert_array_equal(data[:, 0], [1.0, 2.0, 3.0])
    assert rd.fs_hz == pytest.approx(100.0, rel=1e-12)  # 2 intervals over 0.02 s


# -- choosing channels ----------------------------------------------------------------------------
def _tri(tmp_path: Path) -> Path:
    return _file(tmp_path, "time_s,ax,AZ\n0.0,1.0,10.0\n0.01,2.0,20.0\n0.02,3.0,30.0\n")


def test_channel_choice_refusals_list_the_columns(tmp_path):
    p = _tri(tmp_path)
    listing = "1: time_s, 2: ax, 3: AZ"
    assert _refusal(p) == (
        f"{p} has 2 acceleration columns ({listing}); choose one with "
        "--channel NAME|N (channel=...), or all three axes with --axes x,y,z"
    )
    for num in ("0", "4", "-1"):
        assert _refusal(p, [num]) == (
            f"{p}: column {int(num)} does not exist; columns count from 1 ({listing})"
        )
    assert _refusal(p, ["ay"]) == f"{p} has no column 'ay'; columns are {listing}"
    for time in ("1", "time_s", "TIME_S"):
        assert _refusal(p, [time]) == (
            f"{p}: column 1 (time_s) is the time; choose an acceleration column ({listing})"
        )


def test_channels_by_name_any_case_and_by_number(tmp_path):
    p = _tri(tmp_path)
    written = {1: [1.0, 2.0, 3.0], 2: [10.0, 20.0, 30.0]}
    for chans, cols in ((["az"], [2]), ([" AZ "], [2]), (["+3", "2"], [2, 1]), ([3], [2])):
        rd, data = _read(p, chans)
        assert rd.columns == cols
        np.testing.assert_array_equal(data, np.column_stack([written[c] for c in cols]))
    # the exact name first: "az" and "AZ" both present, each picks its own column
    q = _file(tmp_path, "t,AZ,az\n0,1,7\n0.01,2,8\n", "two.csv")
    assert _read(q, ["az"])[0].columns == [2]
    assert _read(q, ["AZ"])[0].columns == [1]


# -- the time unit ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["time_ms", "ms", "t (msec)", "Millisec", "time-milliseconds"])
def test_a_millisecond_name_is_refused(tmp_path, name):
    p = _file(tmp_path, f"{name},az\n0.0,1.0\n0.001,2.0\n0.002,3.0\n")
    assert _refusal(p) == (
        f"{p}: the time column {name!r} looks like milliseconds; biodyn "
        "reads time in seconds: divide it by 1000 (and rename it time_s)"
    )


@pytest.mark.parametrize("name", ["atoms", "msx", "time_s", "items"])
def test_names_that_only_contain_ms_are_seconds(tmp_path, name):
    p = _file(tmp_path, f"{name},az\n0.0,1.0\n0.001,2.0\n0.002,3.0\n")
    rd, _ = _read(p)
    assert rd.fs_hz == pytest.approx(1000.0, rel=1e-9)


@pytest.mark.parametrize(("dt", "fs"), [("0.2", 5.0), ("0.125", 8.0), ("10", 0.1), ("2.5", 0.4)])
def test_intervals_that_mean_milliseconds_are_refused_with_the_numbers(tmp_path, dt, fs):
    step = float(dt)
    p = _file(tmp_path, "".join(f"{k * step:g},{k}\n" for k in range(4)))
    assert _refusal(p) == (
        f"{p}: the time column looks like milliseconds (intervals of "
        f"{step:g} give {fs:g} Hz if seconds, {1000 * fs:g} Hz if milliseconds); "
        "biodyn reads time in seconds: divide it by 1000"
    )


@pytest.mark.parametrize(("dt", "fs"), [("0.1", 10.0), ("20", 0.05), ("10.5", 1 / 10.5)])
def test_rates_at_the_guess_limits_are_read_as_seconds(tmp_path, dt, fs):
    # 10 Hz is not under 10 Hz; 0.05 Hz would be 50 Hz in milliseconds, below the usual 100 Hz
    p = _file(tmp_path, f"0,1\n{dt},2\n")
    rd, data = _read(p)
    assert rd.fs_hz == pytest.approx(fs, rel=1e-12)
    assert rd.fs_whole() == pytest.approx(fs, rel=1e-12)
    np.testing.assert_array_equal(data[:, 0], [1.0, 2.0])


# -- bad rows: the line counted in the file ----------------------------------------------------------
def test_text_in_numbers_and_short_rows_name_the_file_line(tmp_path):
    head = "# rig 3\n\ntime_s,ax,az\n# calibrated\n"  # lines 1-4
    rows = "0.00,1,2\n0.01,1,2\n\n0.02,1,abc\n"  # lines 5, 6, (7 blank), 8
    p = _file(tmp_path, head + rows)
    assert _refusal(p, ["az"]) == f"{p}, line 8: not a number: '0.02,abc'"
    # the same line when it falls in a later chunk (two rows per chunk: lines 5-6, then 8)
    assert _refusal(p, ["az"], chunk_rows=2) == f"{p}, line 8: not a number: '0.02,abc'"
    short = _file(tmp_path, head + "0.00,1,2\n0.01,1\n", "short.csv")
    assert _refusal(short, ["az"]) == f"{short}, line 6: has 2 columns; need 3"
    assert _refusal(short, ["az", "2"]) == f"{short}, line 6: has 2 columns; need 3"


def test_a_chunk_of_comment_lines_alone_is_not_the_end_of_the_record(tmp_path):
    # before the fix, a chunk whose lines were all comments or blank ended the record silently
    # (two samples of four read in chunks of two); every written row must be read
    p = _file(tmp_path, "time_s,az\n# lead-in\n0.00,1\n0.01,2\n# pause\n\n0.02,3\n0.03,4\n")
    for rows in (2, 3, 100):
        rd, data = _read(p, chunk_rows=rows)
        np.testing.assert_array_equal(data[:, 0], [1.0, 2.0, 3.0, 4.0])
        assert rd.n_samples == 4
        assert rd.fs_whole() == pytest.approx(100.0, rel=1e-12)
    # and the line numbers stay those of the file (line 8 holds the bad row)
    q = _file(tmp_path, "time_s,az\n0.00,1\n0.01,2\n# pause\n\n0.02,3\n0.03,4\n0.04,x\n", "q.csv")
    for rows in (2, 3, 100):
        assert _refusal(q, chunk_rows=rows) == f"{q}, line 8: not a number: '0.04,x'"


# -- the checks of each chunk ------------------------------------------------------------------------
def _rows(times, start_line=2) -> str:
    return "time_s,az\n" + "".join(f"{t},{k}\n" for k, t in enumerate(times))


@pytest.mark.parametrize("chunk", [2, 3, 100])
def test_a_repeated_time_is_refused_on_its_line(tmp_path, chunk):
    # rows on lines 2..7; the time 0.03 repeats on line 6 (the fifth row)
    p = _file(tmp_path, _rows(["0.00", "0.01", "0.02", "0.03", "0.03", "0.04"]))
    assert _refusal(p, chunk_rows=chunk) == f"{p}, line 6: time must increase; it does not"
    back = _file(tmp_path, _rows(["0.00", "0.01", "0.02", "0.01", "0.04", "0.05"]), "back.csv")
    assert _refusal(back, chunk_rows=chunk) == f"{back}, line 5: time must increase; it does not"


@pytest.mark.parametrize(("chunk", "row"), [(2, 5), (3, 4), (100, 1)])
def test_nan_is_refused_near_the_first_row_of_its_chunk(tmp_path, chunk, row):
    # the NaN is in the fifth row; the message names the first row of the chunk holding it
    text = "time_s,az\n" + "".join(f"{k / 100:.2f},{'nan' if k == 4 else k}\n" for k in range(6))
    p = _file(tmp_path, text)
    assert _refusal(p, chunk_rows=chunk) == f"{p}: NaN or infinite values near row {row}"


def test_an_uneven_interval_is_named_with_its_line_and_times(tmp_path):
    # 100 Hz to two decimals (precision 0.01 s); the interval from 0.03 (line 5) to 0.05 (line 6)
    # is twice the step. The step is that of the first chunk: 0.06 s over 5 intervals when it
    # holds the whole record, 0.01 s when it ends before the gap; in chunks of 2 and 4 the gap
    # is the first interval of a later chunk (it starts at the previous chunk's last time), in
    # chunks of 3 the second
    p = _file(tmp_path, _rows(["0.00", "0.01", "0.02", "0.03", "0.05", "0.06"]))
    for chunk, h in ((100, 0.012), (4, 0.01), (3, 0.01), (2, 0.01)):
        assert _refusal(p, chunk_rows=chunk) == (
            f"{p}, line 6: samples are not uniformly spaced (intervals 0.01 to 0.02 s for "
            f"{h:g} s, beyond the time column's printed precision of 0.01 s): the worst interval "
            "is 0.02 s, from 0.03 to 0.05 s; resample the record to a constant rate first"
        )


def test_the_precision_is_the_finest_printed_in_the_first_rows(tmp_path):
    # the first time printed "0" (no decimals) must not widen the tolerance to 1 s: the others
    # carry two decimals, so an interval of 0.015 s at a step of 0.01 s is uneven
    p = _file(tmp_path, _rows(["0", "0.01", "0.02", "0.03", "0.045", "0.055"]))
    assert _refusal(p, chunk_rows=4).startswith(f"{p}, line 6: samples are not uniformly spaced")
    # one unit of the last printed digit is rounding, not unevenness: read as 100 Hz
    q = _file(tmp_path, _rows(["0", "0.010", "0.020", "0.030", "0.041", "0.050"]), "q.csv")
    rd, data = _read(q, chunk_rows=4)
    assert data.shape == (6, 1)
    assert rd.fs_whole() == pytest.approx(100.0, rel=1e-12)


# -- the whole-record reader and the checksum ------------------------------------------------------
def test_read_acceleration_times_source_and_checksum(tmp_path):
    p = _file(tmp_path, "# t0 = 2 s\ntime_s,az\n2.00,1.5\n2.01,-1.5\n2.02,0.5\n2.03,0.25\n")
    r = read_acceleration(p)
    np.testing.assert_array_equal(r.acceleration_ms2, [1.5, -1.5, 0.5, 0.25])
    np.testing.assert_allclose(r.time_s, 2.0 + np.arange(4) / 100.0, rtol=0, atol=1e-12)
    assert r.fs_hz == pytest.approx(100.0, rel=1e-12)
    assert r.source == str(p)  # one acceleration column: the path alone
    assert r.sha256 == hashlib.sha256(p.read_bytes()).hexdigest()
    q = _file(tmp_path, "time_s,ax,az\n0.00,1,5\n0.01,2,6\n0.02,3,7\n", "tri.csv")
    for channel in ("az", 3, "3"):
        r = read_acceleration(q, channel=channel)
        np.testing.assert_array_equal(r.acceleration_ms2, [5.0, 6.0, 7.0])
        assert r.source == f"{q}:az"


def test_sha256_of_a_file_longer_than_one_block(tmp_path):
    p = tmp_path / "big.bin"
    data = np.random.default_rng(1).bytes(3 * (1 << 20) + 17)  # three 1 MiB blocks and a tail
    p.write_bytes(data)
    assert sha256_file(p) == hashlib.sha256(data).hexdigest()
    e = tmp_path / "empty.bin"
    e.write_bytes(b"")
    assert sha256_file(e) == hashlib.sha256(b"").hexdigest()


# -- C3D analog channels (files written byte by byte; ezc3d, a second reader, for the values) -------
def _c3d(tmp_path: Path, name: str = "rec.c3d", labels=None, raw=None):
    ezc3d = pytest.importorskip("ezc3d")
    from tests.io_files import test_exposure_c3d_chunks as w

    p = tmp_path / name
    old = w.LABELS
    try:
        w.LABELS = labels or old
        w.write_c3d(p, w.INTEL, raw is not None, raw=raw)
    finally:
        w.LABELS = old
    return p, ezc3d.c3d(str(p))["data"]["analogs"][0]


def test_c3d_channels_by_label_and_number_against_ezc3d(tmp_path):
    p, ref = _c3d(tmp_path, "rec.C3D")  # labels Fz, acc_z, acc_x; 53 frames of 4 at 250 Hz
    sha = hashlib.sha256(p.read_bytes()).hexdigest()
    for chans, idx in ((["acc_z"], [1]), (["3", "+2"], [2, 1]), (["1"], [0])):
        recs = read_c3d_channels(p, chans)
        assert [r.source for r in recs] == [f"{p}:{['Fz', 'acc_z', 'acc_x'][i]}" for i in idx]
        for r, i in zip(recs, idx, strict=True):
            np.testing.assert_allclose(r.acceleration_ms2, ref[i], rtol=1e-6, atol=1e-9)
            assert r.fs_hz == 1000.0 and r.sha256 == sha
            np.testing.assert_allclose(r.time_s, np.arange(53 * 4) / 1000.0, rtol=0, atol=1e-15)
    r = read_acceleration(p, channel=2)  # the suffix in capitals is a C3D file too
    np.testing.assert_allclose(r.acceleration_ms2, ref[1], rtol=1e-6, atol=1e-9)
    axes = read_axes(p, ("z", "x"))  # found by label: acc_z, acc_x
    np.testing.assert_allclose(axes["z"].acceleration_ms2, ref[1], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(axes["x"].acceleration_ms2, ref[2], rtol=1e-6, atol=1e-9)


def test_c3d_channel_refusals_list_the_channels(tmp_path):
    p, _ = _c3d(tmp_path)
    listing = "1: Fz, 2: acc_z, 3: acc_x"
    cases = [
        (None, f"C3D file {p} has analog channels {listing}; name one with --channel"),
        (
            ["4"],
            f"C3D file {p}: analog channel 4 does not exist; channels count from 1 ({listing})",
        ),
        (
            ["0"],
            f"C3D file {p}: analog channel 0 does not exist; channels count from 1 ({listing})",
        ),
        (["acc_y"], f"C3D file {p} has no analog channel 'acc_y'; has {listing}"),
    ]
    for chans, msg in cases:
        with pytest.raises(DataFileError) as exc:
            read_c3d_channels(p, chans)
        assert str(exc.value) == msg
    with pytest.raises(DataFileError) as exc:
        read_axes(p)
    assert str(exc.value) == (
        f"{p}: no column for axis y (columns: time, Fz, acc_z, acc_x); "
        "name the three with --channel X,Y,Z"
    )


def test_c3d_default_is_the_one_acc_channel(tmp_path):
    p, ref = _c3d(tmp_path, labels=["Fz", "Accel", "My"])
    r = read_acceleration(p)
    assert r.source == f"{p}:Accel"
    np.testing.assert_allclose(r.acceleration_ms2, ref[1], rtol=1e-6, atol=1e-9)


def test_c3d_channel_with_nan_is_refused(tmp_path):
    raw = np.ones((53 * 4, 3), dtype=np.float32)
    raw[7, 1] = np.nan
    p, _ = _c3d(tmp_path, raw=raw)
    assert read_c3d_channels(p, ["acc_x"])[0].acceleration_ms2.size == 53 * 4
    with pytest.raises(DataFileError) as exc:
        read_c3d_channels(p, ["acc_z"])
    assert str(exc.value) == f"C3D file {p}: channel acc_z has NaN/inf or < 2 samples"


def test_text_axes_not_found_name_the_file(tmp_path):
    p = _file(tmp_path, "time_s,ax,az\n0.00,1,5\n0.01,2,6\n0.02,3,7\n")
    with pytest.raises(DataFileError) as exc:
        read_axes(p)
    assert str(exc.value) == (
        f"{p}: no column for axis y (columns: time_s, ax, az); name the three with --channel X,Y,Z"
    )


def test_a_file_that_cannot_be_opened_is_refused_with_the_reason(tmp_path, monkeypatch):
    p = _file(tmp_path, "time_s,az\n0.00,1\n0.01,2\n")

    def denied(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "open", denied)  # root reads a mode-000 file: simulate the refusal
    with pytest.raises(DataFileError) as exc:
        AccelerationReader(p)
    assert str(exc.value) == f"cannot read acceleration file {p}: [Errno 13] Permission denied"


def test_spaces_around_the_delimiters_are_not_part_of_names_or_numbers(tmp_path):
    p = _file(tmp_path, "time_s; ax ;az\n0.00 ; 1 ; 5\n0.01; 2;6\n")
    rd, data = _read(p, ["az"])
    assert rd.names == ["time_s", "ax", "az"]
    np.testing.assert_array_equal(data[:, 0], [5.0, 6.0])
    bad = _file(tmp_path, "time_s; ax\n0.00 ; 1\n0.01; x \n", "bad.csv")
    assert _refusal(bad) == f"{bad}, line 3: not a number: '0.01,x'"


def test_record_duration_and_repr():
    rec = AccelerationRecord.from_array([0.0, 1.0, 0.0, -1.0], 100.0, source="plate")
    assert rec.duration_s == 4 / 100.0  # samples over the rate, not the span of the times
    assert repr(rec) == "AccelerationRecord(4 samples at 100 Hz, 0.04 s, source='plate')"


# -- records without a header: the first data line is read with the set-up ---------------------------
def test_headerless_records_keep_their_line_numbers_and_chunk_sizes(tmp_path):
    # lines 1..6 are rows (a comment on line 1 would shift nothing: it is skipped); the bad value
    # is on line 5; in chunks of 2 the NaN of the fifth row is in the third chunk (row 5)
    p = _file(tmp_path, "0.00,1\n0.01,2\n0.02,3\n0.03,4\n0.04,x\n0.05,6\n")
    for rows in (2, 3, 100):
        assert _refusal(p, chunk_rows=rows) == f"{p}, line 5: not a number: '0.04,x'"
    q = _file(tmp_path, "0.00,1\n0.01,2\n0.02,3\n0.03,4\n0.04,nan\n0.05,6\n", "q.csv")
    assert _refusal(q, chunk_rows=2) == f"{q}: NaN or infinite values near row 5"
    assert _refusal(q, chunk_rows=3) == f"{q}: NaN or infinite values near row 4"


def test_chunks_hold_chunk_rows_data_rows_whatever_the_comments(tmp_path):
    rows = "".join(f"{k / 100:.2f},{k}\n" for k in range(10))
    p = _file(tmp_path, "time_s,az\n# a comment\n" + rows)
    with AccelerationReader(p, chunk_rows=3) as rd:
        sizes = [c.shape[0] for c in rd.chunks()]
    assert sizes == [3, 3, 3, 1]


def test_a_tab_file_keeps_spaces_inside_names(tmp_path):
    p = _file(tmp_path, "time s\tacc z\n0.00\t1\n0.01\t2\n", "t.tsv")
    rd, data = _read(p, ["acc z"])
    assert rd.names == ["time s", "acc z"]
    np.testing.assert_array_equal(data[:, 0], [1.0, 2.0])


def test_a_name_that_is_a_number_with_letters_is_a_name(tmp_path):
    p = _tri(tmp_path)
    assert _refusal(p, ["X3"]) == f"{p} has no column 'X3'; columns are 1: time_s, 2: ax, 3: AZ"
    c3d, _ = _c3d(tmp_path)
    with pytest.raises(DataFileError) as exc:
        read_c3d_channels(c3d, ["X2"])
    assert str(exc.value) == (
        f"C3D file {c3d} has no analog channel 'X2'; has 1: Fz, 2: acc_z, 3: acc_x"
    )


def test_a_first_chunk_that_ends_before_it_starts_has_no_rate(tmp_path):
    # (n - 1) over a negative or zero span is no rate: NaN until the check refuses the record
    for times, line in ((["0.01", "0.02", "0.00"], 4), (["0.02", "0.01", "0.02"], 3)):
        p = _file(tmp_path, _rows(times))
        rd = AccelerationReader(p)
        assert np.isnan(rd.fs_hz)
        rd.close()
        assert _refusal(p) == f"{p}, line {line}: time must increase; it does not"


def test_the_millisecond_guess_needs_increasing_times(tmp_path):
    # a step back or a repeated time is refused as such, not guessed to be milliseconds
    back = _file(tmp_path, _rows(["0", "0.2", "0.4", "0.3"]))
    assert _refusal(back) == f"{back}, line 5: time must increase; it does not"
    rep = _file(tmp_path, _rows(["0", "0.2", "0.2", "0.4"]), "rep.csv")
    assert _refusal(rep) == f"{rep}, line 4: time must increase; it does not"


def test_just_under_a_hundred_hz_in_milliseconds_is_read_as_seconds(tmp_path):
    p = _file(tmp_path, "0,1\n10.005,2\n")  # 0.09995 Hz: 99.95 Hz if milliseconds, under 100
    rd, _ = _read(p)
    assert rd.fs_hz == pytest.approx(1 / 10.005, rel=1e-12)


def test_the_reader_checksum_is_that_of_the_file(tmp_path):
    p = _file(tmp_path, "time_s,az\n0.00,1\n0.01,2\n")
    with AccelerationReader(p) as rd:
        assert rd.sha256() == hashlib.sha256(p.read_bytes()).hexdigest()
