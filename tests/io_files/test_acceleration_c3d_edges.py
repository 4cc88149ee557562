"""C3D acceleration records at their edges: no analog channel, one channel, no frame, two samples.

Each file is written here (ezc3d's writer, or the byte-by-byte writer of
``test_exposure_c3d_chunks`` where ezc3d refuses, as for a file of no frames) and read back by
ezc3d as the second reader. The rules checked are the ones ``biodyn.io.acceleration`` documents: a
file's one analog channel is the default whatever its label; a record needs at least two samples
(one interval to give a rate); a file without analog channels is refused by name.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io.acceleration import read_acceleration, read_c3d_channels

ezc3d = pytest.importorskip("ezc3d")


def _ezc3d_file(path: Path, labels: list[str], frames: int, per_frame: int) -> np.ndarray:
    """A C3D file of ``labels`` analog channels sampled ``per_frame`` times per 250 Hz frame;
    returns the analog values as ezc3d reads them back (channels, samples)."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [250.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["P1"]
    c["parameters"]["ANALOG"]["RATE"]["value"] = [250.0 * per_frame]
    if labels:
        c["parameters"]["ANALOG"]["LABELS"]["value"] = labels
        c["parameters"]["ANALOG"]["UNITS"]["value"] = ["m/s^2"] * len(labels)
    n = frames * per_frame
    rng = np.random.default_rng(len(labels) + 7 * n)
    c["data"]["analogs"] = rng.normal(0.0, 2.0, (1, len(labels), n))
    c["data"]["points"] = np.ones((4, 1, frames))
    c.write(str(path))
    return np.asarray(ezc3d.c3d(str(path))["data"]["analogs"][0])


def test_a_file_without_analog_channels_is_refused_by_name(tmp_path):
    p = tmp_path / "points_only.c3d"
    _ezc3d_file(p, [], frames=10, per_frame=4)
    for call in (lambda: read_c3d_channels(p, None), lambda: read_acceleration(p)):
        with pytest.raises(DataFileError) as exc:
            call()
        assert str(exc.value) == f"C3D file {p} has no analog channels"


def test_the_one_channel_is_the_default_whatever_its_label(tmp_path):
    # "Vertical" has no "acc" in it: the single channel is still the one meant
    p = tmp_path / "one.c3d"
    ref = _ezc3d_file(p, ["Vertical"], frames=10, per_frame=4)
    (rec,) = read_c3d_channels(p, None)
    assert rec.fs_hz == 1000.0
    assert rec.acceleration_ms2.size == 40
    # ezc3d stores float32: the two readers agree to its rounding
    np.testing.assert_allclose(rec.acceleration_ms2, ref[0], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(rec.time_s, np.arange(40) / 1000.0, rtol=0, atol=1e-12)
    assert rec.source.endswith(":Vertical")
    np.testing.assert_array_equal(read_acceleration(p).acceleration_ms2, rec.acceleration_ms2)
    # and by number: channel 1 is that one; channel 2 does not exist
    np.testing.assert_array_equal(read_c3d_channels(p, ["1"])[0].acceleration_ms2,
                                  rec.acceleration_ms2)  # fmt: skip
    with pytest.raises(DataFileError, match=r"analog channel 2 does not exist"):
        read_c3d_channels(p, ["2"])


def test_two_samples_are_a_record_and_one_is_not(tmp_path):
    # two samples give one interval, hence a rate: the smallest record there is
    p2 = tmp_path / "two.c3d"
    ref = _ezc3d_file(p2, ["acc_z"], frames=2, per_frame=1)
    (rec,) = read_c3d_channels(p2, None)
    assert rec.acceleration_ms2.size == 2
    assert rec.fs_hz == 250.0
    np.testing.assert_allclose(rec.acceleration_ms2, ref[0], rtol=1e-6, atol=1e-6)
    p1 = tmp_path / "one_sample.c3d"
    _ezc3d_file(p1, ["acc_z"], frames=1, per_frame=1)
    with pytest.raises(DataFileError) as exc:
        read_c3d_channels(p1, None)
    assert str(exc.value) == f"C3D file {p1}: channel acc_z has NaN/inf or < 2 samples"


@pytest.mark.parametrize("floating", [False, True])
def test_a_file_of_no_frames_is_refused_not_crashed(tmp_path, floating):
    from tests.io_files import test_exposure_c3d_chunks as w

    p = tmp_path / "empty.c3d"
    w.write_c3d(p, w.INTEL, floating, frames=0)
    assert ezc3d.c3d(str(p))["data"]["analogs"].shape == (1, 3, 0)  # the second reader agrees
    for chans in (["acc_z"], ["acc_z", "acc_x"], ["1"]):
        with pytest.raises(DataFileError) as exc:
            read_c3d_channels(p, chans)
        label = {"acc_z": "acc_z", "1": "Fz"}[chans[0]]
        assert str(exc.value) == f"C3D file {p}: channel {label} has NaN/inf or < 2 samples"
