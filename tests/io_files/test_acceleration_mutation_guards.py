"""Acceleration records built in memory and read axis by axis: what each field must hold.

Independent answers: the record's definition (time ``k / fs`` from 0, or from the file's first
time; the samples as written; the file's SHA-256 from :mod:`hashlib`) and the documented
refusals (docs/exposure.md: a 1-D record of two samples or more, finite, at a positive rate;
distinct axes among x, y, z; one channel per axis; a column per axis found by its name).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from biodyn.errors import BiodynError, DataFileError
from biodyn.io.acceleration import AccelerationRecord, axis_channels, read_acceleration, read_axes


def test_from_array_times_from_zero_at_the_rate():
    r = AccelerationRecord.from_array([1, 2, 3], 0.5)  # integers, a rate below 1 Hz
    np.testing.assert_array_equal(r.time_s, [0.0, 2.0, 4.0])
    assert r.acceleration_ms2.dtype == np.float64
    assert r.fs_hz == 0.5 and type(r.fs_hz) is float
    assert r.source == "" and r.sha256 == ""
    assert AccelerationRecord.from_array([0.0, 1.0], 10.0, source="sled").source == "sled"


@pytest.mark.parametrize(
    ("a", "fs", "msg"),
    [
        ([1.0], 10.0, "acceleration must be a 1-D array of at least 2 samples"),
        ([[1.0, 2.0], [3.0, 4.0]], 10.0, "acceleration must be a 1-D array of at least 2 samples"),
        ([1.0, np.nan], 10.0, "acceleration contains NaN or infinite values"),
        ([1.0, 2.0], 0.0, "sample rate must be positive; got 0.0"),
        ([1.0, 2.0], np.inf, "sample rate must be positive; got inf"),
    ],
)
def test_from_array_refusals(a, fs, msg):
    with pytest.raises(DataFileError) as exc:
        AccelerationRecord.from_array(a, fs)
    assert str(exc.value) == msg


def _triaxial(p: Path) -> tuple[Path, np.ndarray]:
    t = 2.0 + np.arange(40) / 200.0
    data = np.column_stack([t, np.sin(t), 2 * np.cos(t), 3 + t])
    np.savetxt(p, data, delimiter=",", header="time_s,ax,ay,az", comments="", fmt="%.9f")
    return p, data


def test_read_axes_whole_record(tmp_path):
    p, data = _triaxial(tmp_path / "tri.csv")
    recs = read_axes(p)
    assert list(recs) == ["x", "y", "z"]
    sha = hashlib.sha256(p.read_bytes()).hexdigest()
    for k, (axis, r) in enumerate(recs.items()):
        np.testing.assert_allclose(r.acceleration_ms2, data[:, k + 1], atol=1e-9)
        np.testing.assert_allclose(r.time_s, 2.0 + np.arange(40) / 200.0, atol=1e-12)
        assert r.fs_hz == pytest.approx(200.0, rel=1e-9)
        assert r.source == f"{p}:a{axis}" and r.sha256 == sha
    # the channels named, in the order of the axes
    two = read_axes(p, ["x", "z"], ["az", "ax"])
    np.testing.assert_allclose(two["x"].acceleration_ms2, data[:, 3], atol=1e-9)
    np.testing.assert_allclose(two["z"].acceleration_ms2, data[:, 1], atol=1e-9)
    # the whole-record reader gives the same channel
    az = read_acceleration(p, channel="az")
    np.testing.assert_array_equal(az.acceleration_ms2, recs["z"].acceleration_ms2)


@pytest.mark.parametrize(
    ("axes", "channels", "msg"),
    [
        (["w"], None, "axes must be distinct letters among x, y, z; got w"),
        (["x", "x"], None, "axes must be distinct letters among x, y, z; got x,x"),
        ([], None, "axes must be distinct letters among x, y, z; got "),
        (["x", "y"], ["ax"], "give one channel per axis: 2 axes (x,y), 1 channels"),
    ],
)
def test_read_axes_refusals(tmp_path, axes, channels, msg):
    p, _ = _triaxial(tmp_path / "tri.csv")
    with pytest.raises(BiodynError) as exc:
        read_axes(p, axes, channels)
    assert str(exc.value) == msg


def test_axis_channels_by_name_and_the_error():
    names = ["time", "Acc_X (m/s2)", "accel.y", "acceleration z [m/s^2]"]
    assert axis_channels(names, ["z", "x", "y"], "f") == [names[3], names[1], names[2]]
    # the time column is never an axis, even if called x
    assert axis_channels(["x", "ax"], ["x"], "f") == ["ax"]
    with pytest.raises(DataFileError) as exc:
        axis_channels(["time", "ax", "x"], ["x"], "f.csv")
    assert str(exc.value) == (
        "f.csv: more than one column for axis x (columns: time, ax, x); "
        "name the three with --channel X,Y,Z"
    )
    with pytest.raises(DataFileError, match=r"f\.csv: no column for axis y"):
        axis_channels(["time", "ax"], ["y"], "f.csv")
