"""Plate accelerations with rounding-jittered time stamps, whole and chunk by chunk (issue 17).

A DAQ rate whose step is not a whole number of microseconds (1/12800 s = 78.125 us) written to
microseconds carries a rounding of at most 0.5 us on each stamp: every interval departs from the
step by at most 1 us (closed form). Both acceleration paths (the whole record,
:func:`~biodyn.io.acceleration.read_acceleration`, and the chunked
:class:`~biodyn.io.acceleration.AccelerationReader` that ``biodyn exposure --method filter`` and
``--axes`` stream) judge it by the one rule of :func:`biodyn.io.columns.uneven_sampling` and
must read it as the uniform record it is. The independent answer is the same record with exact
stamps (printed to 17 significant digits): the samples are identical, so the exposure values may
differ only through the rate, recovered to the printed precision.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import biodyn
from biodyn.cli import main
from biodyn.errors import DataFileError
from biodyn.io.acceleration import AccelerationReader, read_acceleration
from biodyn.vibration.exposure import exposure
from biodyn.vibration.exposure_stream import exposure_stream

RATES = [1024.0, 2048.0, 2560.0, 5120.0, 12800.0]
DURATION_S = 3.0
CHUNK = 1000  # rows per chunk: several chunks at every rate, the rate from the first one


@pytest.fixture(scope="module")
def fas7():
    return biodyn.models.fas7()


def _signal(t: np.ndarray) -> np.ndarray:
    # 8 Hz near the peak of Wk and 40 Hz on its falling side: a plate vibration of 0.7 m/s^2
    return 0.8 * np.sin(2 * np.pi * 8.0 * t) + 0.3 * np.sin(2 * np.pi * 40.0 * t + 0.4)


def _write(p: Path, t: np.ndarray, a: np.ndarray, time_fmt: str) -> Path:
    rows = "".join(f"{x:{time_fmt}},{y:.6f}\n" for x, y in zip(t, a, strict=True))
    p.write_text("time_s,az\n" + rows)
    return p


def _pair(tmp_path: Path, fs: float) -> tuple[Path, Path, np.ndarray]:
    t = np.arange(int(DURATION_S * fs)) / fs
    a = _signal(t)
    us = _write(tmp_path / "us.csv", t, a, ".6f")
    exact = _write(tmp_path / "exact.csv", t, a, ".17g")
    return us, exact, t


def _rate_bound(span_s: float) -> float:
    # each end of the span is rounded by at most 0.5 us, so the span (and the rate) is off by
    # at most 1 us over span_s, relatively
    return 1e-6 / span_s


@pytest.mark.parametrize("fs", RATES)
def test_whole_record_microsecond_stamps_read_at_the_true_rate(tmp_path, fs, fas7):
    us, exact, t = _pair(tmp_path, fs)
    dev = np.max(np.abs(np.diff(np.round(t, 6)) - 1 / fs))
    assert 0.2e-6 < dev <= 1e-6 + 1e-12  # the rounding is really there at every rate
    r_us, r_ex = read_acceleration(us), read_acceleration(exact)
    eps = _rate_bound(t[-1])
    assert r_us.fs_hz == pytest.approx(fs, rel=eps)
    assert r_ex.fs_hz == pytest.approx(fs, rel=1e-12)
    np.testing.assert_array_equal(r_us.acceleration_ms2, r_ex.acceleration_ms2)
    e_us = exposure(fas7, r_us, method="fft")
    e_ex = exposure(fas7, r_ex, method="fft")
    # a rate off by eps moves every frequency by eps: a_w changes by eps times the weighting's
    # logarithmic slope (at most 2: Wk's band limits are second order), and the duration by eps
    np.testing.assert_allclose(e_us.rms_ms2, e_ex.rms_ms2, rtol=3 * eps)
    np.testing.assert_allclose(e_us.vdv_ms175, e_ex.vdv_ms175, rtol=3 * eps)
    # and the 0.7 m/s^2 of the plate is what it reads (the 8 Hz sine's Wk r.m.s.)
    assert 0.5 < e_us.rms_ms2[0] < 0.8


@pytest.mark.parametrize("fs", RATES)
def test_chunked_microsecond_stamps_read_at_the_true_rate(tmp_path, fs, fas7):
    us, exact, t = _pair(tmp_path, fs)
    with AccelerationReader(us, chunk_rows=CHUNK) as rd_us:
        chunks = list(rd_us.chunks())
    assert len(chunks) >= 3  # really chunked
    with AccelerationReader(exact, chunk_rows=CHUNK) as rd_ex:
        chunks_ex = list(rd_ex.chunks())
    eps = _rate_bound((CHUNK - 1) / fs)  # the rate comes from the first chunk
    assert rd_us.fs_hz == pytest.approx(fs, rel=eps)
    assert rd_us.fs_whole() == pytest.approx(fs, rel=_rate_bound(t[-1]))
    np.testing.assert_array_equal(np.concatenate(chunks), np.concatenate(chunks_ex))
    s_us = exposure_stream(fas7, (c[:, 0] for c in chunks), rd_us.fs_hz)
    s_ex = exposure_stream(fas7, (c[:, 0] for c in chunks_ex), rd_ex.fs_hz)
    np.testing.assert_allclose(s_us.rms_ms2, s_ex.rms_ms2, rtol=3 * eps)
    np.testing.assert_allclose(s_us.vdv_ms175, s_ex.vdv_ms175, rtol=3 * eps)


def _uneven(tmp_path: Path, fs: float, at: int) -> Path:
    # one sample lost at row ``at``: one interval of two steps, far beyond the 1 us rounding
    k = np.arange(int(DURATION_S * fs), dtype=float)
    t = np.where(k >= at, k + 1, k) / fs
    return _write(tmp_path / "uneven.csv", t, _signal(t), ".6f")


@pytest.mark.parametrize("at", [500, 2500])  # in the first chunk, and in a later one
def test_truly_uneven_record_is_refused_on_both_paths(tmp_path, at):
    fs = 2560.0
    p = _uneven(tmp_path, fs, at)
    line = at + 2  # the header is line 1; the interval ends at the sample of row ``at``
    with pytest.raises(DataFileError, match="not uniformly spaced") as whole:
        read_acceleration(p)
    with (
        pytest.raises(DataFileError, match="not uniformly spaced") as chunked,
        AccelerationReader(p, chunk_rows=CHUNK) as rd,
    ):
        for _ in rd.chunks():
            pass
    for exc in (whole, chunked):
        msg = str(exc.value)
        assert "\n" not in msg
        assert f"line {line}:" in msg
        t_a, t_b = np.round(np.array([at - 1, at + 1]) / fs, 6)  # as printed
        assert f"the worst interval is {t_b - t_a:.6g} s, from {t_a:.9g} to {t_b:.9g} s" in msg


@pytest.mark.parametrize("method", ["fft", "filter"])
def test_cli_refuses_an_uneven_record_in_one_line_and_writes_nothing(tmp_path, capsys, method):
    p = _uneven(tmp_path, 2560.0, 2500)
    fig = tmp_path / "fig.png"
    argv = ["exposure", "fas7", "--accel", str(p), "--method", method, "--json"]
    assert main([*argv, "--plot", str(fig)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith("biodyn: error: ") and err.count("\n") == 1
    assert "not uniformly spaced" in err and "line 2502:" in err
    assert not fig.exists()
