"""C3D analog channels read chunk by chunk (``biodyn.io.c3d_analog``) against ezc3d's whole read.

The files are written here byte by byte after the C3D format description (c3d.org, "The C3D File
Format: A Technical User Guide"): 16-bit integer data (signed and UNSIGNED) and 32-bit float data,
in the Intel, DEC and MIPS (big-endian) processor formats, two 3D points and three analog
channels of four samples per frame, each with its own SCALE and OFFSET and a GEN_SCALE. ezc3d,
reading the whole file, is the independent reader the chunks must equal.
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io.c3d_analog import C3DAnalogReader, c3d_parameters

ezc3d = pytest.importorskip("ezc3d")

INTEL, DEC, MIPS = 84, 85, 86
FRAMES, SPF, POINTS = 53, 4, 2
LABELS = ["Fz", "acc_z", "acc_x"]
SCALE = np.array([0.25, 0.002, 0.004])
OFFSET = np.array([10, 3, 0])
GEN = 0.5


def _f4(values, proc) -> bytes:
    v = np.asarray(values, dtype=np.float32).reshape(-1)
    if proc == MIPS:
        return v.astype(">f4").tobytes()
    if proc == DEC:  # DEC F-float: 4x the IEEE value, 16-bit words swapped
        b = (v * np.float32(4.0)).astype("<f4").view(np.uint8).reshape(-1, 4)
        return b[:, [2, 3, 0, 1]].tobytes()
    return v.astype("<f4").tobytes()


def _i2(values, proc, unsigned=False) -> bytes:
    code = "u2" if unsigned else "i2"
    return np.asarray(values).astype((">" if proc == MIPS else "<") + code).tobytes()


def _param(name, gid, typ, dims, data: bytes, proc) -> bytes:
    end = ">" if proc == MIPS else "<"
    rest = struct.pack("b", typ) + bytes([len(dims), *dims]) + data + b"\x00"
    return (
        struct.pack("bb", len(name), gid)
        + name.encode()
        + struct.pack(end + "h", len(rest) + 2)
        + rest
    )


def _group(name, gid, proc) -> bytes:
    end = ">" if proc == MIPS else "<"
    return struct.pack("bb", len(name), -gid) + name.encode() + struct.pack(end + "h", 3) + b"\x00"


def _chars(strings, width):
    return b"".join(s.ljust(width).encode() for s in strings)


def write_c3d(path, proc, floating, unsigned=False, raw=None, frames=FRAMES, trial=False):
    """A C3D file; returns the raw analog values (frames * SPF, 3) as stored. ``frames`` above
    32767 wraps the 16-bit counts as a writer's words do; ``trial`` adds TRIAL:ACTUAL_START_FIELD
    and ACTUAL_END_FIELD (two 16-bit words each, low first), the count of long records."""
    FRAMES = frames  # the count this file has
    rng = np.random.default_rng(proc + 2 * floating + unsigned)
    n = FRAMES * SPF
    if raw is None:
        if floating:
            raw = rng.normal(0.0, 300.0, (n, 3)).astype(np.float32)
        elif unsigned:
            raw = rng.integers(0, 65535, (n, 3))
        else:
            raw = rng.integers(-32000, 32000, (n, 3))
    points = rng.normal(0.0, 100.0, (FRAMES, POINTS, 4))
    f4 = lambda v: _f4(v, proc)  # noqa: E731
    i2 = lambda v: _i2(v, proc)  # noqa: E731
    pscale = -0.1 if floating else 0.1
    params = [
        _group("POINT", 1, proc),
        _param("USED", 1, 2, [], i2([POINTS]), proc),
        _param("SCALE", 1, 4, [], f4([pscale]), proc),
        _param("RATE", 1, 4, [], f4([250.0]), proc),
        _param("FRAMES", 1, 2, [], i2([FRAMES]), proc),
        _param("DATA_START", 1, 2, [], i2([4]), proc),
        _param("LABELS", 1, -1, [4, POINTS], _chars(["P1", "P2"], 4), proc),
        _param("UNITS", 1, -1, [2], b"mm", proc),
        _group("ANALOG", 2, proc),
        _param("USED", 2, 2, [], i2([3]), proc),
        _param("LABELS", 2, -1, [5, 3], _chars(LABELS, 5), proc),
        _param("SCALE", 2, 4, [3], f4(SCALE), proc),
        _param("OFFSET", 2, 2, [3], i2(OFFSET), proc),
        _param("GEN_SCALE", 2, 4, [], f4([GEN]), proc),
        _param("RATE", 2, 4, [], f4([250.0 * SPF]), proc),
        _param("UNITS", 2, -1, [5, 3], _chars(["N", "m/s^2", "m/s^2"], 5), proc),
        _param("FORMAT", 2, -1, [8], b"UNSIGNED" if unsigned else b"SIGNED  ", proc),
    ]
    if trial:
        end = [FRAMES % 65536, FRAMES // 65536]
        params += [
            _group("TRIAL", 3, proc),
            _param("ACTUAL_START_FIELD", 3, 2, [2], i2([1, 0]), proc),
            _param("ACTUAL_END_FIELD", 3, 2, [2], i2(end), proc),
        ]
    body = bytes([1, 0x50, 2, proc]) + b"".join(params)
    body = body.ljust(2 * 512, b"\x00")
    head = bytearray(512)
    head[0:2] = bytes([2, 0x50])
    head[2:4] = i2([POINTS])
    head[4:6] = i2([3 * SPF])
    head[6:8] = i2([1])
    head[8:10] = i2([FRAMES])
    head[10:12] = i2([10])
    head[12:16] = f4([pscale])
    head[16:18] = i2([4])
    head[18:20] = i2([SPF])
    head[20:24] = f4([250.0])
    if floating:
        block = np.concatenate(
            [points.reshape(FRAMES, POINTS * 4), raw.reshape(FRAMES, 3 * SPF)], axis=1
        )
        data = _f4(block, proc)
    else:
        pts = np.round(points.reshape(FRAMES, POINTS * 4)).astype(int)
        block = np.concatenate([pts, raw.reshape(FRAMES, 3 * SPF)], axis=1)
        data = _i2(block, proc, unsigned and not pts.min() < 0)
        if unsigned:  # points signed, analog unsigned: the same bits either way for the words
            data = _i2(np.where(block < 0, block + 65536, block), proc, True)
    path.write_bytes(bytes(head) + body + data)
    return raw


CASES = [
    ("intel-int", INTEL, False, False),
    ("intel-unsigned", INTEL, False, True),
    ("intel-float", INTEL, True, False),
    ("dec-float", DEC, True, False),
    ("dec-int", DEC, False, False),
    ("mips-int", MIPS, False, False),
    ("mips-float", MIPS, True, False),
]


@pytest.mark.parametrize(("name", "proc", "floating", "unsigned"), CASES)
def test_chunks_equal_ezc3d(tmp_path, name, proc, floating, unsigned):
    path = tmp_path / f"{name}.c3d"
    raw = write_c3d(path, proc, floating, unsigned)
    rd = C3DAnalogReader(path, [0, 1, 2], chunk_frames=7)  # 53 frames: blocks of 7 and a rest
    got = np.concatenate(list(rd.chunks()))
    assert rd.labels == LABELS and rd.fs_hz == 1000.0 and rd.n_samples == FRAMES * SPF
    # the format's own rule, by hand: (raw - OFFSET) x SCALE x GEN_SCALE
    np.testing.assert_allclose(got, (raw - OFFSET) * SCALE * GEN, rtol=1e-6)
    if proc == MIPS or unsigned:
        # ezc3d 1.7 refuses MIPS files and reads UNSIGNED words as signed (values above 32767
        # come out 65536 too low): the rule above is the reference for these
        return
    whole = ezc3d.c3d(str(path))
    ref = np.asarray(whole["data"]["analogs"][0], dtype=float)  # (channels, samples)
    assert list(whole["parameters"]["ANALOG"]["LABELS"]["value"]) == LABELS
    np.testing.assert_allclose(got, ref.T, rtol=1e-6, atol=1e-9)


def test_one_channel_of_three_and_the_header(tmp_path):
    path = tmp_path / "a.c3d"
    write_c3d(path, INTEL, False)
    header, params = c3d_parameters(path)
    assert header["points"] == POINTS and header["samples_per_frame"] == SPF
    assert params["ANALOG"]["LABELS"] == LABELS
    rd = C3DAnalogReader(path, [1], chunk_frames=1)
    chunks = list(rd.chunks())
    assert len(chunks) == FRAMES and all(c.shape == (SPF, 1) for c in chunks)
    ref = np.asarray(ezc3d.c3d(str(path))["data"]["analogs"][0, 1, :])
    np.testing.assert_allclose(np.concatenate(chunks)[:, 0], ref, rtol=1e-6)


def test_a_negative_offset_is_refused(tmp_path):
    # ezc3d subtracts |OFFSET| (measured: raw 100, OFFSET -3 gives 97 x scale), the C3D guide
    # OFFSET itself (103 x scale): with readers disagreeing on the sign, no number is given
    global OFFSET
    path = tmp_path / "neg.c3d"
    saved, OFFSET = OFFSET, np.array([10, -3, 0])
    try:
        write_c3d(path, INTEL, False)
    finally:
        OFFSET = saved
    with pytest.raises(DataFileError, match="negative ANALOG:OFFSET"):
        C3DAnalogReader(path, [1])
    C3DAnalogReader(path, [0, 2])  # the other channels are read
    from biodyn.io.acceleration import read_c3d_channels

    with pytest.raises(DataFileError, match="negative ANALOG:OFFSET"):
        read_c3d_channels(path, ["acc_z"])


def test_streamed_exposure_of_a_c3d_record(tmp_path, capsys):
    # biodyn exposure --method filter streams the C3D channel block by block: the same values
    # as the whole record through exposure_stream
    import json

    import biodyn
    from biodyn.cli import main
    from biodyn.io.acceleration import read_c3d_channels
    from biodyn.vibration.exposure_stream import exposure_stream

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("marker",)
    c["data"]["points"] = np.ones((4, 1, 300))
    c["parameters"]["ANALOG"]["RATE"]["value"] = [1000.0]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = ("force", "plate_acc")
    rng = np.random.default_rng(2)
    c["data"]["analogs"] = rng.standard_normal((1, 2, 3000))
    p = tmp_path / "rec.c3d"
    c.write(str(p))
    assert main(["exposure", "fas7", "--accel", str(p), "--method", "filter", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    rec = read_c3d_channels(p, None)[0]
    ref = exposure_stream(biodyn.models.fas7(), [rec.acceleration_ms2], rec.fs_hz)
    assert out["record"] == f"{p}:plate_acc"
    for i, loc in enumerate(ref.locations[1:], start=1):
        assert out["locations"][loc]["rms_ms2"] == pytest.approx(ref.rms_ms2[i], rel=1e-10)
        assert out["locations"][loc]["vdv_ms175"] == pytest.approx(ref.vdv_ms175[i], rel=1e-10)


def test_not_a_c3d_and_truncated_files_are_refused(tmp_path):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"\x00" * 600)
    with pytest.raises(DataFileError, match="is not a C3D file"):
        C3DAnalogReader(bad, [0])
    path = tmp_path / "cut.c3d"
    write_c3d(path, INTEL, False)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 100])  # the last frames cut off
    with pytest.raises(DataFileError, match=f"truncated: its parameters count {FRAMES} frames"):
        C3DAnalogReader(path, [0])
    head = tmp_path / "head.c3d"
    head.write_bytes(data[:512])  # a header and nothing else
    with pytest.raises(DataFileError, match="truncated"):
        C3DAnalogReader(head, [0])
    weird = bytearray(data)
    weird[512 + 3] = 90  # processor type byte of the parameter section
    (tmp_path / "proc.c3d").write_bytes(bytes(weird))
    with pytest.raises(DataFileError, match="unknown processor type 90"):
        C3DAnalogReader(tmp_path / "proc.c3d", [0])


def test_header_fields(tmp_path):
    path = tmp_path / "h.c3d"
    write_c3d(path, MIPS, True)
    h, params = c3d_parameters(path)
    assert (h["processor"], h["points"], h["analog_per_frame"], h["first_frame"]) == (
        MIPS,
        2,
        12,
        1,
    )
    assert (h["last_frame"], h["data_start"], h["samples_per_frame"]) == (FRAMES, 4, SPF)
    assert h["point_scale"] == pytest.approx(-0.1) and h["frame_rate"] == pytest.approx(250.0)
    assert list(params) == ["POINT", "ANALOG"] and params["POINT"]["LABELS"] == ["P1", "P2"]
    np.testing.assert_allclose(params["ANALOG"]["SCALE"], SCALE, rtol=1e-7)
    np.testing.assert_array_equal(params["ANALOG"]["OFFSET"], OFFSET)
    assert params["ANALOG"]["UNITS"] == ["N", "m/s^2", "m/s^2"]


@pytest.mark.parametrize(("frames", "trial"), [(40000, False), (70000, True)])
def test_long_records_count_their_frames(tmp_path, frames, trial):
    # 40,000 frames: POINT:FRAMES and the header's last frame wrap negative as 16-bit words,
    # read unsigned; 70,000: TRIAL:ACTUAL_END_FIELD's two words give the count
    path = tmp_path / "long.c3d"
    raw = write_c3d(path, INTEL, False, frames=frames, trial=trial)
    rd = C3DAnalogReader(path, [2], chunk_frames=4096)
    assert rd.n_frames == frames
    got = np.concatenate(list(rd.chunks()))[:, 0]
    np.testing.assert_allclose(got, (raw[:, 2] - OFFSET[2]) * SCALE[2] * GEN)


def test_a_wrapped_frame_count_is_refused(tmp_path):
    # 70,000 frames with only 16-bit counts (70,000 - 65,536 = 4,464): never read in part
    path = tmp_path / "wrapped.c3d"
    write_c3d(path, INTEL, False, frames=70000)
    with pytest.raises(DataFileError, match="count 4464 frames but the data section holds 70000"):
        C3DAnalogReader(path, [0])


def test_ezc3d_long_record_with_the_65535_sentinel(tmp_path):
    # ezc3d writes a record over 65,535 frames with the count 65535 and pads the data section to
    # its 512-byte block with zeros: the frames are those of the file, without the padding
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("m",)
    c["data"]["points"] = np.ones((4, 1, 70000))
    c["parameters"]["ANALOG"]["RATE"]["value"] = [200.0]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = ("a",)
    c["data"]["analogs"] = (1.0 + np.arange(140000.0))[None, None, :]
    p = tmp_path / "e.c3d"
    c.write(str(p))
    rd = C3DAnalogReader(p, [0])
    assert rd.n_frames == 70000
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], 1.0 + np.arange(140000))
