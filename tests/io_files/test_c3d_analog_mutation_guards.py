"""Rules of the C3D format that ``biodyn.io.c3d_analog`` follows and no other test exercised.

Each file here is written byte by byte from c3d.org's "The C3D File Format: A Technical User
Guide" (the independent source): header word 1 the parameter block and the key 0x50, word 2
the points, word 3 the analog values per frame, words 4-5 the first and last frame, words 7-8
the POINT scale (a float; negative: floating-point data), word 9 the data start block, word 10
the analog samples per frame, words 11-12 the frame rate; the parameter section's four-byte
header (third byte: its number of 512-byte blocks, fourth: the processor type, 84 + ...);
each group or parameter a signed character count (negative: locked), a signed group id
(negative: a group), the name and a 16-bit offset to the next item (0: the last item); a
parameter's type (-1 characters, 1 byte, 2 16-bit integer, 4 float), dimensions and data.
The expected values are computed by hand from those rules, not by the reader.
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io.c3d_analog import C3DAnalogReader, c3d_parameters, check_offsets

INTEL, DEC, MIPS = 84, 85, 86


def _i2(values, proc=INTEL) -> bytes:
    return np.asarray(values).astype((">" if proc == MIPS else "<") + "i2").tobytes()


def _f4(values, proc=INTEL) -> bytes:
    v = np.asarray(values, dtype=np.float32).reshape(-1)
    if proc == MIPS:
        return v.astype(">f4").tobytes()
    if proc == DEC:
        b = (v * np.float32(4.0)).astype("<f4").view(np.uint8).reshape(-1, 4)
        return b[:, [2, 3, 0, 1]].tobytes()
    return v.astype("<f4").tobytes()


def param(name, gid, typ, dims, data, proc=INTEL, *, locked=False, last=False) -> bytes:
    """One parameter record; ``locked``: a negative character count; ``last``: offset 0."""
    end = ">" if proc == MIPS else "<"
    rest = struct.pack("b", typ) + bytes([len(dims), *dims]) + data + b"\x00"
    n = -len(name) if locked else len(name)
    return (
        struct.pack("bb", n, gid)
        + name.encode("latin-1")
        + struct.pack(end + "h", 0 if last else len(rest) + 2)
        + rest
    )


def group(name, gid, proc=INTEL) -> bytes:
    end = ">" if proc == MIPS else "<"
    return struct.pack("bb", len(name), -gid) + name.encode() + struct.pack(end + "h", 3) + b"\x00"


def chars(strings, width) -> bytes:
    return b"".join(s.ljust(width).encode() for s in strings)


def analog_params(*, used=2, labels=("a", "b"), scale=None, offset=None, gen=None, rate=None,
                  fmt=None, frames=None, data_start=None, proc=INTEL) -> list[bytes]:  # fmt: skip
    """POINT and ANALOG groups with only the parameters given (None: left out)."""
    out = [group("POINT", 1, proc)]
    if frames is not None:
        out.append(param("FRAMES", 1, 2, [], _i2([frames], proc), proc))
    if data_start is not None:
        out.append(param("DATA_START", 1, 2, [], _i2([data_start], proc), proc))
    out.append(group("ANALOG", 2, proc))
    if used is not None:
        out.append(param("USED", 2, 2, [], _i2([used], proc), proc))
    if labels is not None:
        out.append(param("LABELS", 2, -1, [4, len(labels)], chars(labels, 4), proc))
    if scale is not None:
        out.append(param("SCALE", 2, 4, [len(scale)], _f4(scale, proc), proc))
    if offset is not None:
        out.append(param("OFFSET", 2, 2, [len(offset)], _i2(offset, proc), proc))
    if gen is not None:
        out.append(param("GEN_SCALE", 2, 4, [], _f4([gen], proc), proc))
    if rate is not None:
        out.append(param("RATE", 2, 4, [], _f4([rate], proc), proc))
    if fmt is not None:
        out.append(param("FORMAT", 2, -1, [len(fmt)], fmt.encode(), proc))
    return out


def write(path, params, data=b"", *, proc=INTEL, points=0, analog_per_frame=2, first=1, last=1,
          data_start=None, spf=1, rate=100.0, point_scale=1.0, pblock=2, nblocks=None,
          key=0x50, section=None) -> None:  # fmt: skip
    """A C3D file: header, parameter section at block ``pblock`` (``nblocks`` long, as said in
    its own header), data from block ``data_start`` (default: right after the parameters)."""
    body = bytes([1, 0x50, 0, proc]) + b"".join(params) if section is None else section
    blocks = max(1, -(-len(body) // 512))
    said = blocks if nblocks is None else nblocks
    body = bytes([body[0], body[1], said, proc]) + body[4:]
    body = body.ljust(blocks * 512, b"\x00")
    start = pblock + blocks if data_start is None else data_start
    head = bytearray(512)
    head[0:2] = bytes([pblock, key])
    head[2:4] = _i2([points], proc)
    head[4:6] = _i2([analog_per_frame], proc)
    head[6:8] = _i2([first], proc)
    head[8:10] = _i2([last], proc)
    head[12:16] = _f4([point_scale], proc)
    head[16:18] = _i2([start], proc)
    head[18:20] = _i2([spf], proc)
    head[20:24] = _f4([rate], proc)
    gap = b"\x00" * ((pblock - 2) * 512)
    filler = b"\x00" * max(0, (start - pblock - blocks) * 512)
    path.write_bytes(bytes(head) + gap + body + filler + data)


def frames_i2(values, proc=INTEL) -> bytes:
    return _i2(np.asarray(values).reshape(-1), proc)


# ---------------------------------------------------------------- the parameter section


def test_locked_lowercase_and_padded_names(tmp_path):
    # a negative character count marks a locked parameter (its name is |count| long); names
    # are compared uppercase and without padding
    ps = [
        group("POINT", 1),
        group("analog", 2),
        param("USED", 2, 2, [], _i2([1]), locked=True),
        param("labels", 2, -1, [4, 1], chars(["acc"], 4)),
        param("SCALE ", 2, 4, [1], _f4([0.5]), locked=True),
    ]
    p = tmp_path / "a.c3d"
    write(p, ps, frames_i2([[7], [-9], [11]]), analog_per_frame=1, last=3)
    _, params = c3d_parameters(p)
    assert set(params["ANALOG"]) == {"USED", "LABELS", "SCALE"}
    assert params["ANALOG"]["USED"].tolist() == [1.0] and params["ANALOG"]["LABELS"] == ["acc"]
    rd = C3DAnalogReader(p, [0])
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [3.5, -4.5, 5.5])


def test_the_last_item_ends_the_section(tmp_path):
    # offset 0 marks the last item: what follows in the block is not read, even a valid record
    ps = [group("POINT", 1), group("ANALOG", 2), param("USED", 2, 2, [], _i2([1]), last=True),
          param("GEN_SCALE", 2, 4, [], _f4([3.0]))]  # fmt: skip
    p = tmp_path / "e.c3d"
    write(p, ps, frames_i2([[2]]), analog_per_frame=1)
    _, params = c3d_parameters(p)
    assert params == {"POINT": {}, "ANALOG": {"USED": pytest.approx([1.0])}}
    # a zero character count ends it too
    ps2 = [group("POINT", 1), group("ANALOG", 2), b"\x00\x00\x00\x00",
           param("GEN_SCALE", 2, 4, [], _f4([3.0]))]  # fmt: skip
    write(p, ps2, frames_i2([[2]]), analog_per_frame=1)
    assert c3d_parameters(p)[1] == {"POINT": {}, "ANALOG": {}}


def test_a_group_without_parameters_and_group_order(tmp_path):
    ps = [group("EVENT", 5), group("POINT", 1), group("ANALOG", 2),
          param("USED", 2, 2, [], _i2([1]))]  # fmt: skip
    p = tmp_path / "g.c3d"
    write(p, ps, frames_i2([[2]]), analog_per_frame=1)
    _, params = c3d_parameters(p)
    assert list(params) == ["EVENT", "POINT", "ANALOG"] and params["EVENT"] == {}


def test_no_groups_is_refused(tmp_path):
    p = tmp_path / "n.c3d"
    write(p, [param("USED", 2, 2, [], _i2([1]))], frames_i2([[2]]), analog_per_frame=1)
    with pytest.raises(DataFileError, match=r"n\.c3d has no parameter groups"):
        c3d_parameters(p)


def test_parameter_types_and_shapes(tmp_path):
    ps = [
        group("POINT", 1),
        group("X", 3),
        param("BYTES", 3, 1, [3], bytes([0, 200, 255])),
        param("INTS", 3, 2, [2], _i2([-32768, 32767])),
        param("FLOAT", 3, 4, [], _f4([-2.5])),
        param("WORD", 3, -1, [], b"h"),  # a character scalar: one character
        param("EMPTY", 3, -1, [0], b""),
        param("NONE", 3, -1, [3, 0], b""),
        param("GRID", 3, -1, [2, 3], b"ab" + b"c " + b"  "),
    ]
    p = tmp_path / "t.c3d"
    write(p, ps)
    x = c3d_parameters(p)[1]["X"]
    assert x["BYTES"].tolist() == [0.0, 200.0, 255.0]  # unsigned bytes
    assert x["INTS"].tolist() == [-32768.0, 32767.0]
    assert x["FLOAT"].tolist() == [-2.5]
    assert x["WORD"] == ["h"]
    assert x["EMPTY"] == [] and x["NONE"] == []
    assert x["GRID"] == ["ab", "c", ""]


@pytest.mark.parametrize("proc", [INTEL, DEC, MIPS])
def test_parameters_in_each_processor_format(tmp_path, proc):
    ps = [group("POINT", 1, proc), group("X", 3, proc),
          param("INTS", 3, 2, [3], _i2([-300, 2, 513], proc), proc),
          param("FLOAT", 3, 4, [2], _f4([0.375, -1e3], proc), proc)]  # fmt: skip
    p = tmp_path / "t.c3d"
    write(p, ps, proc=proc, rate=250.0, point_scale=-0.25)
    h, params = c3d_parameters(p)
    assert params["X"]["INTS"].tolist() == [-300.0, 2.0, 513.0]
    assert params["X"]["FLOAT"].tolist() == [0.375, -1000.0]
    assert h["processor"] == proc and h["frame_rate"] == 250.0 and h["point_scale"] == -0.25


# ---------------------------------------------------------------- header and section layout


def test_parameter_section_elsewhere_and_longer_than_a_block(tmp_path):
    # the header's first byte points to the parameter block (here 5), and the section's own
    # header says how many blocks it has (here 3: the last parameter starts after byte 1024)
    filler = [param(f"P{i:02d}", 3, 4, [60], _f4(np.arange(60.0) + i)) for i in range(5)]
    ps = [group("POINT", 1), group("X", 3), *filler, group("ANALOG", 2),
          param("USED", 2, 2, [], _i2([1])), param("GEN_SCALE", 2, 4, [], _f4([0.25])),
          param("LABELS", 2, -1, [4, 1], chars(["a"], 4))]  # fmt: skip
    assert len(b"".join(ps)) > 1024
    p = tmp_path / "far.c3d"
    write(p, ps, frames_i2([[8], [-4]]), analog_per_frame=1, last=2, pblock=5)
    _, params = c3d_parameters(p)
    assert params["X"]["P04"].tolist() == (np.arange(60.0) + 4).tolist()
    rd = C3DAnalogReader(p, [0])
    assert rd.data_offset == (5 + 3 - 1) * 512
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [2.0, -1.0])


def test_a_section_that_says_zero_blocks_is_read_as_one(tmp_path):
    ps = [group("POINT", 1), group("ANALOG", 2), param("USED", 2, 2, [], _i2([1]))]
    p = tmp_path / "z.c3d"
    write(p, ps, frames_i2([[5]]), analog_per_frame=1, nblocks=0, data_start=3)
    assert c3d_parameters(p)[1]["ANALOG"]["USED"].tolist() == [1.0]


def test_a_section_longer_than_said_is_cut_at_its_blocks(tmp_path):
    # the section says 1 block (508 bytes after its 4-byte header): a parameter starting at
    # byte 508 is not in it; one that starts inside and ends past it is refused, never half read
    pad = param("PAD", 3, 1, [240, 2], bytes(480))  # 492 bytes
    ps = [group("POINT", 1), group("X", 3), pad, param("LATE", 3, 2, [], _i2([1]))]
    assert len(b"".join(ps[:3])) == 508
    p = tmp_path / "cut.c3d"
    write(p, ps, nblocks=1)
    assert set(c3d_parameters(p)[1]["X"]) == {"PAD"}
    write(p, ps, nblocks=2)  # said 2: LATE is read
    assert c3d_parameters(p)[1]["X"]["LATE"].tolist() == [1.0]
    short = param("PAD", 3, 1, [236, 2], bytes(472))  # LATE starts at byte 500, ends past 508
    write(p, [*ps[:2], short, ps[3]], nblocks=1)
    with pytest.raises(DataFileError) as e:
        c3d_parameters(p)
    assert str(e.value) == (
        f"C3D file {p}: its parameter section ends inside 'LATE' (the file is truncated, or "
        "the section's header counts too few 512-byte blocks)"
    )
    # an item whose first two bytes (count and group) are the section's last two: cut too
    pad = param("PAD", 3, 1, [239, 2], bytes(478))  # 490 bytes: the next item starts at 506
    write(p, [*ps[:2], pad, ps[3]], nblocks=1)
    assert len(b"".join([*ps[:2], pad])) == 506
    with pytest.raises(DataFileError, match="ends inside ''"):
        c3d_parameters(p)
    # an item starting on the section's last byte: outside it (one byte is no item header)
    pad = param("PADS", 3, 1, [239, 2], bytes(478))  # 491 bytes: the next item starts at 507
    write(p, [*ps[:2], pad, ps[3]], nblocks=1)
    assert set(c3d_parameters(p)[1]["X"]) == {"PADS"}


def test_group_id_zero_is_no_group(tmp_path):
    # groups have negative ids, parameters positive; an item of id 0 belongs to no group
    ps = [group("POINT", 1), param("ODD", 0, 2, [], _i2([1])), group("ANALOG", 2)]
    p = tmp_path / "g0.c3d"
    write(p, ps)
    assert c3d_parameters(p)[1] == {"POINT": {}, "ANALOG": {}}


def test_the_reader_names_the_file_of_a_negative_offset(tmp_path):
    ps = analog_params(used=1, labels=("a",), offset=[-3])
    p = tmp_path / "neg.c3d"
    write(p, ps, frames_i2([[1]]), analog_per_frame=1)
    with pytest.raises(DataFileError, match=f"^C3D file {p}: channel a \\(-3\\) has a negative"):
        C3DAnalogReader(p, [0])


def test_first_value_or_the_default():
    from biodyn.io.c3d_analog import _first

    assert _first([3.0, 4.0], None) == 3.0 and _first(np.array([[2.0]]), None) == 2.0
    assert _first(None, 7) == 7 and _first([], 7) == 7 and _first(["x"], 7) == 7


def test_an_index_outside_the_channels_is_refused(tmp_path):
    ps = analog_params(used=2, labels=("a", "b"))
    p = tmp_path / "i.c3d"
    write(p, ps, frames_i2([[1, 2]]), analog_per_frame=2)
    for bad in (2, -1):
        with pytest.raises(DataFileError, match=f"no analog channel {bad} "):
            C3DAnalogReader(p, [0, bad])


def test_header_words_read_unsigned(tmp_path):
    # frame numbers and the data start are 16-bit words: 40,000 is stored as -25,536
    ps = [
        group("POINT", 1),
        group("ANALOG", 2),
        param("USED", 2, 2, [], _i2([1])),
        param("LABELS", 2, -1, [4, 1], chars(["a"], 4)),
    ]
    p = tmp_path / "u.c3d"
    write(p, ps, frames_i2([[1], [2], [3]]), analog_per_frame=1, first=40000 - 65536,
          last=40002 - 65536, points=0)  # fmt: skip
    h, _ = c3d_parameters(p)
    assert (h["first_frame"], h["last_frame"]) == (40000, 40002)
    rd = C3DAnalogReader(p, [0])  # no POINT:FRAMES: last - first + 1 frames
    assert rd.n_frames == 3 and rd.n_samples == 3


@pytest.mark.parametrize(
    ("size", "key", "message"),
    [(511, 0x50, "is not a C3D file"), (512, 0x51, "is not a C3D file")],
)
def test_not_a_c3d_header(tmp_path, size, key, message):
    p = tmp_path / "h.c3d"
    head = bytearray(size)
    head[0:2] = bytes([2, key])[: min(2, size)]
    p.write_bytes(bytes(head))
    with pytest.raises(DataFileError, match=message):
        c3d_parameters(p)


def test_truncated_parameter_section_and_unreadable(tmp_path):
    p = tmp_path / "t.c3d"
    head = bytearray(512)
    head[0:2] = bytes([2, 0x50])
    p.write_bytes(bytes(head) + bytes([1, 0x50, 1]))  # three of its four header bytes
    with pytest.raises(DataFileError, match=r"truncated \(no parameter section\)"):
        c3d_parameters(p)
    with pytest.raises(DataFileError, match="cannot read C3D file"):
        c3d_parameters(tmp_path)  # a folder


# ---------------------------------------------------------------- the ANALOG parameters


def test_defaults_of_missing_analog_parameters(tmp_path):
    # no USED (the labels count), no SCALE, OFFSET, GEN_SCALE (1, 0, 1), no RATE (frame rate x
    # samples per frame), no FORMAT (signed), no DATA_START (the header's word 9)
    ps = analog_params(used=None, labels=("a", "b"))
    data = frames_i2([[1, -2], [3, -4], [5, -6], [7, -8], [9, -10], [-11, 12]])
    p = tmp_path / "d.c3d"
    write(p, ps, data, analog_per_frame=4, spf=2, last=3, rate=50.0)
    rd = C3DAnalogReader(p, [1, 0])
    assert rd.n_analog == 2 and rd.labels == ["a", "b"] and rd.fs_hz == 100.0
    assert rd.spf == 2 and rd.n_samples == 6 and not rd.unsigned
    np.testing.assert_array_equal(
        np.concatenate(list(rd.chunks())), [[-2, 1], [-4, 3], [-6, 5], [-8, 7], [-10, 9], [12, -11]]
    )


def test_used_fewer_than_labels_and_short_scale_lists(tmp_path):
    # USED 2 of three labels; SCALE and OFFSET given for the first channel only: the second
    # keeps 1 and 0; GEN_SCALE applies to all
    ps = analog_params(used=2, labels=("a", "b", "c"), scale=[0.5], offset=[4], gen=2.0,
                       rate=10.0)  # fmt: skip
    p = tmp_path / "s.c3d"
    write(p, ps, frames_i2([[10, 10], [0, -3]]), analog_per_frame=2, last=2)
    rd = C3DAnalogReader(p, [0, 1])
    assert rd.labels == ["a", "b"] and rd.fs_hz == 10.0
    # (raw - OFFSET) x SCALE x GEN_SCALE
    np.testing.assert_array_equal(
        np.concatenate(list(rd.chunks())), [[(10 - 4) * 0.5 * 2, 10 * 2], [(0 - 4) * 0.5 * 2, -6]]
    )


def test_samples_per_frame_from_the_analog_count(tmp_path):
    # a header whose word 10 disagrees with word 3 / USED: word 3 (values per frame) rules;
    # a word 10 of 0 is one sample per frame
    ps = analog_params(used=1, labels=("a",))
    p = tmp_path / "w.c3d"
    write(p, ps, frames_i2([[1, 2, 3], [4, 5, 6]]), analog_per_frame=3, spf=5, last=2)
    rd = C3DAnalogReader(p, [0])
    assert rd.spf == 3 and rd.fs_hz == 300.0
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [1, 2, 3, 4, 5, 6])
    write(p, ps, frames_i2([[7], [8]]), analog_per_frame=1, spf=0, last=2)
    rd = C3DAnalogReader(p, [0])
    assert rd.spf == 1 and rd.fs_hz == 100.0 and rd.n_samples == 2
    # an analog count of 0 in the header leaves word 10 as it is (and 0 there is 1)
    write(p, ps, frames_i2([[7, 9], [8, 1]]), analog_per_frame=0, spf=2, last=2)
    assert C3DAnalogReader(p, [0]).spf == 2
    write(p, ps, frames_i2([[7], [8]]), analog_per_frame=0, spf=0, last=2)
    rd = C3DAnalogReader(p, [0])
    assert rd.spf == 1 and rd.n_samples == 2


@pytest.mark.parametrize(("fmt", "unsigned"), [("unsigned", True), (" UNSIGNED ", True),
                                               ("SIGNED", False), ("", False)])  # fmt: skip
def test_format_unsigned_in_any_case(tmp_path, fmt, unsigned):
    ps = analog_params(used=1, labels=("a",), fmt=fmt)
    p = tmp_path / "f.c3d"
    write(p, ps, _i2([-1]), analog_per_frame=1)  # the word 0xFFFF
    rd = C3DAnalogReader(p, [0])
    assert rd.unsigned is unsigned
    assert np.concatenate(list(rd.chunks()))[0, 0] == (65535.0 if unsigned else -1.0)


def test_data_start_parameter_over_the_header_word(tmp_path):
    # POINT:DATA_START (here block 6) is used; the header's word 9 (block 3) is not
    ps = analog_params(used=1, labels=("a",), data_start=6)
    p = tmp_path / "ds.c3d"
    wrong = frames_i2([[99]]).ljust(512 * 3, b"\x00")
    write(p, ps, wrong + frames_i2([[42]]), analog_per_frame=1, data_start=3)
    rd = C3DAnalogReader(p, [0])
    assert rd.data_offset == 5 * 512 and next(rd.chunks())[0, 0] == 42.0


def test_floating_point_data_with_points(tmp_path):
    # negative POINT scale: 4-byte floats, 4 words per point before the analog values
    ps = analog_params(used=2, labels=("a", "b"), scale=[2.0, 1.0])
    rows = np.array([[9, 9, 9, 9, 1.5, -2.25], [8, 8, 8, 8, 0.125, 4.0]], dtype=np.float32)
    p = tmp_path / "fl.c3d"
    write(p, ps, _f4(rows), points=1, analog_per_frame=2, last=2, point_scale=-1.0)
    rd = C3DAnalogReader(p, [0, 1])
    assert rd.floating and rd.point_bytes == 16 and rd.frame_bytes == 24
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks())), [[3.0, -2.25], [0.25, 4.0]])


# ---------------------------------------------------------------- frame counts


def _trial(start, end):
    return [group("TRIAL", 3), param("ACTUAL_START_FIELD", 3, 2, [len(start)], _i2(start)),
            param("ACTUAL_END_FIELD", 3, 2, [len(end)], _i2(end))]  # fmt: skip


def test_trial_fields_not_starting_at_one(tmp_path):
    # frames 5..9 by the TRIAL fields (low word, high word): 5 frames, though the header says 2
    ps = analog_params(used=1, labels=("a",)) + _trial([5, 0], [9, 0])
    p = tmp_path / "tr.c3d"
    write(p, ps, frames_i2([[1], [2], [3], [4], [5]]), analog_per_frame=1, last=2)
    assert C3DAnalogReader(p, [0]).n_frames == 5


def test_trial_fields_with_high_words(tmp_path):
    # start 65,537 (1 + 65536 x 1) to 65,539: 3 frames
    ps = analog_params(used=1, labels=("a",)) + _trial([1, 1], [3, 1])
    p = tmp_path / "hi.c3d"
    write(p, ps, frames_i2([[1], [2], [3]]), analog_per_frame=1, last=1)
    assert C3DAnalogReader(p, [0]).n_frames == 3


def test_trial_fields_of_one_word_are_not_used(tmp_path):
    # a single word cannot be the two-word count: POINT:FRAMES (3) is used
    ps = analog_params(used=1, labels=("a",), frames=3) + _trial([1], [7])
    p = tmp_path / "one.c3d"
    write(p, ps, frames_i2([[1], [2], [3]]), analog_per_frame=1, last=1)
    assert C3DAnalogReader(p, [0]).n_frames == 3
    ps = analog_params(used=1, labels=("a",), frames=3) + _trial([1, 0], [7])
    write(p, ps, frames_i2([[1], [2], [3]]), analog_per_frame=1, last=1)
    assert C3DAnalogReader(p, [0]).n_frames == 3


def test_point_frames_over_the_header(tmp_path):
    ps = analog_params(used=1, labels=("a",), frames=4)
    p = tmp_path / "pf.c3d"
    write(p, ps, frames_i2([[1], [2], [3], [4]]), analog_per_frame=1, last=9)
    assert C3DAnalogReader(p, [0]).n_frames == 4


def test_padding_of_the_last_block_is_allowed_and_more_is_refused(tmp_path):
    # frames of 2 bytes: a count of 3 with the data padded to its 512-byte block (256 frames'
    # worth of zeros) is read as 3 frames; 300 frames of data past a count of 3 is refused
    ps = analog_params(used=1, labels=("a",), frames=3)
    p = tmp_path / "pad.c3d"
    write(p, ps, frames_i2([[1], [2], [3]]).ljust(512, b"\x00"), analog_per_frame=1)
    rd = C3DAnalogReader(p, [0])
    assert rd.n_frames == 3
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [1, 2, 3])
    # one frame's bytes less than a block and a frame past it: exactly the allowed padding
    # (512 // 2 + 1 = 257 frames beyond the count) is read; one more is refused
    write(p, ps, frames_i2(np.ones((3 + 257, 1))), analog_per_frame=1)
    assert C3DAnalogReader(p, [0]).n_frames == 3
    write(p, ps, frames_i2(np.ones((3 + 258, 1))), analog_per_frame=1)
    with pytest.raises(DataFileError) as e:
        C3DAnalogReader(p, [0])
    assert str(e.value) == (
        f"C3D file {p}: its parameters count 3 frames but the data section holds 261: a 16-bit "
        "frame count that wrapped? (a record over 65,535 frames needs TRIAL:ACTUAL_START_FIELD "
        "and ACTUAL_END_FIELD, or POINT:FRAMES 65535)"
    )
    # a stray byte after the allowed padding is no frame: still 260 whole frames, accepted
    write(p, ps, frames_i2(np.ones((3 + 257, 1))) + b"\x07", analog_per_frame=1)
    assert C3DAnalogReader(p, [0]).n_frames == 3


def test_the_65535_count_without_trailing_zeros_keeps_every_frame(tmp_path):
    # the count 65535 means "the frames of the file": trailing frames that are not zero are
    # data; zero frames at the very end that fit in the last block are padding
    ps = analog_params(used=1, labels=("a",), frames=-1)  # 0xFFFF as a signed word
    p = tmp_path / "s.c3d"
    n = 65535 + 10
    vals = np.arange(1, n + 1) % 30000 + 1  # no zero word
    write(p, ps, frames_i2(vals), analog_per_frame=1)
    assert C3DAnalogReader(p, [0]).n_frames == n
    write(p, ps, frames_i2(np.concatenate([vals, [0, 0, 0, 5, 0, 0]])), analog_per_frame=1)
    assert C3DAnalogReader(p, [0]).n_frames == n + 4  # the two zeros after the 5 are padding


def test_padding_never_counts_frames_larger_than_a_block(tmp_path):
    # a frame of 602 bytes (75 integer points and one channel) cannot be block padding: with a
    # count of 65535 every whole frame is data, zero or not
    ps = analog_params(used=1, labels=("a",), frames=-1)
    p = tmp_path / "big.c3d"
    write(p, ps, bytes(602 * 2), points=75, analog_per_frame=1)  # two frames of zeros
    rd = C3DAnalogReader(p, [0])
    assert rd.frame_bytes == 602 and rd.n_frames == 2
    # 298 bytes a frame (37 points, one channel): one frame of zeros at the end fits in the
    # last block (298 < 512), and is padding; a second does not (596 > 511)
    one = np.ones(37 * 4 + 1, dtype=int)
    write(p, ps, frames_i2(np.concatenate([one, one, one, np.zeros(149, int)])), points=37,
          analog_per_frame=1)  # fmt: skip
    rd = C3DAnalogReader(p, [0])
    assert rd.frame_bytes == 298 and rd.n_frames == 3
    write(p, ps, frames_i2(np.concatenate([one, one, np.zeros(298, int)])), points=37,
          analog_per_frame=1)  # fmt: skip
    assert C3DAnalogReader(p, [0]).n_frames == 3


def test_padding_is_less_than_a_block(tmp_path):
    # padding fills the last 512-byte block, so it is at most 511 bytes: with frames of 2 bytes
    # at most 255 zero frames are padding; a 256th zero frame before them is data (a record may
    # be zero), and a tail of zeros longer than the block is counted so
    ps = analog_params(used=1, labels=("a",), frames=-1)
    p = tmp_path / "z.c3d"
    write(p, ps, frames_i2(np.concatenate([[5, 6, 7], np.zeros(256, int)])), analog_per_frame=1)
    assert C3DAnalogReader(p, [0]).n_frames == 3 + 1
    write(p, ps, frames_i2(np.concatenate([[5], np.zeros(600, int)])), analog_per_frame=1)
    assert C3DAnalogReader(p, [0]).n_frames == 1 + 600 - 255
    # frames of 512 bytes (one block each: 252 channels and a point): no frame is padding
    labels = tuple(f"c{i}" for i in range(252))
    ps = analog_params(used=252, labels=labels, frames=-1)
    write(p, ps, bytes(2 * 512), points=1, analog_per_frame=252)
    rd = C3DAnalogReader(p, [251])
    assert rd.frame_bytes == 512 and rd.n_frames == 2


def test_padding_of_frames_that_do_not_divide_the_block(tmp_path):
    # 6-byte frames (three channels) padded to the 512-byte block: the block's last 2 bytes are
    # no whole frame and must not be read as one; the 65535 count gives the 40 data frames
    ps = analog_params(used=3, labels=("a", "b", "c"), frames=-1)
    p = tmp_path / "six.c3d"
    vals = np.arange(1, 3 * 40 + 1).reshape(40, 3)
    write(p, ps, frames_i2(vals).ljust(512, b"\x00"), analog_per_frame=3)
    rd = C3DAnalogReader(p, [2, 0])
    assert rd.n_frames == 40
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks())), vals[:, [2, 0]])


def test_a_file_cut_after_opening_is_refused_while_reading(tmp_path):
    # frames of two channels (4 bytes); the file loses half of its last frame after the count
    # was checked: the block read is short by 2 bytes, refused, never reshaped
    ps = analog_params(used=2, labels=("a", "b"), frames=4)
    p = tmp_path / "c.c3d"
    write(p, ps, frames_i2([[1, -1], [2, -2], [3, -3], [4, -4]]), analog_per_frame=2)
    rd = C3DAnalogReader(p, [1], chunk_frames=3)
    p.write_bytes(p.read_bytes()[:-2])
    chunks = rd.chunks()
    np.testing.assert_array_equal(next(chunks)[:, 0], [-1, -2, -3])
    with pytest.raises(DataFileError, match="truncated in its data section"):
        next(chunks)


# ---------------------------------------------------------------- offsets


def test_check_offsets_names_every_negative_channel():
    from pathlib import Path

    check_offsets(Path("x.c3d"), ["a", "b"], [0, 7])  # zero and positive pass
    with pytest.raises(DataFileError) as e:
        check_offsets(Path("x.c3d"), ["a", "b", "c"], [-1, 0, -20])
    assert str(e.value) == (
        "C3D file x.c3d: channel a (-1), c (-20) has a negative ANALOG:OFFSET, whose sign C3D "
        "readers disagree on (ezc3d subtracts its absolute value); rewrite the channel with "
        "offset 0 (or a positive offset) to use it"
    )


def test_non_numeric_analog_values_fall_back_to_defaults(tmp_path):
    # a RATE written as characters, an empty GEN_SCALE: not numbers, so the defaults apply
    ps = [group("POINT", 1), group("ANALOG", 2), param("USED", 2, 2, [], _i2([1])),
          param("RATE", 2, -1, [4], b"fast"), param("GEN_SCALE", 2, 4, [0], b""),
          param("LABELS", 2, -1, [4, 1], chars(["a"], 4))]  # fmt: skip
    p = tmp_path / "nn.c3d"
    write(p, ps, frames_i2([[3], [4]]), analog_per_frame=1, last=2, rate=20.0)
    rd = C3DAnalogReader(p, [0])
    assert rd.fs_hz == 20.0
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [3.0, 4.0])


def test_a_zero_point_scale_is_integer_data(tmp_path):
    # only a negative POINT scale means floats; 0 (no points to scale) is integer data
    ps = analog_params(used=1, labels=("a",))
    p = tmp_path / "zero.c3d"
    write(p, ps, frames_i2([[-7], [9]]), analog_per_frame=1, last=2, point_scale=0.0)
    rd = C3DAnalogReader(p, [0])
    assert not rd.floating and rd.word == 2
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [-7.0, 9.0])


def test_blocks_of_4096_frames_by_default(tmp_path):
    # the documented block: 4096 frames at a time (docs/exposure.md), the rest in the last
    ps = analog_params(used=1, labels=("a",), frames=5000)
    p = tmp_path / "b.c3d"
    write(p, ps, frames_i2(np.arange(5000) % 100), analog_per_frame=1)
    rd = C3DAnalogReader(p, [0])
    assert rd.chunk_frames == 4096
    assert [c.shape[0] for c in rd.chunks()] == [4096, 904]


def test_trial_words_above_32767_are_unsigned(tmp_path):
    # the end field's low word 40,000 is stored as -25,536: read unsigned, frames 1..40,000
    ps = analog_params(used=1, labels=("a",)) + _trial([1, 0], [40000 - 65536, 0])
    p = tmp_path / "w.c3d"
    write(p, ps, frames_i2(np.arange(40000) % 1000), analog_per_frame=1, last=1)
    assert C3DAnalogReader(p, [0]).n_frames == 40000


def test_files_without_an_analog_or_point_group(tmp_path):
    # no ANALOG group: no labels, no channels (biodyn.io.acceleration then says "no analog
    # channels"); no POINT group: the header's counts and data start
    p = tmp_path / "np.c3d"
    write(p, [group("POINT", 1), param("USED", 1, 2, [], _i2([0]))], frames_i2([[0]] * 4),
          points=0, analog_per_frame=0, first=1, last=0)  # fmt: skip
    rd = C3DAnalogReader(p, [])
    assert rd.labels == [] and rd.n_analog == 0 and rd.n_frames == 0
    with pytest.raises(DataFileError, match="no analog channel 0"):
        C3DAnalogReader(p, [0])
    ps = [group("ANALOG", 2), param("USED", 2, 2, [], _i2([1])),
          param("LABELS", 2, -1, [4, 1], chars(["a"], 4))]  # fmt: skip
    write(p, ps, frames_i2([[4], [5], [6]]), analog_per_frame=1, last=3)
    rd = C3DAnalogReader(p, [0])
    assert rd.n_frames == 3
    np.testing.assert_array_equal(np.concatenate(list(rd.chunks()))[:, 0], [4, 5, 6])
    # an ANALOG group without LABELS: no labelled channel
    ps = [group("POINT", 1), group("ANALOG", 2), param("USED", 2, 2, [], _i2([1]))]
    write(p, ps, frames_i2([[4]]), analog_per_frame=1, last=1)
    assert C3DAnalogReader(p, []).labels == []


def test_a_floating_point_frame_count_above_65535(tmp_path):
    # POINT:FRAMES written as a float (as some writers do for long records) is taken as it is,
    # not as a 16-bit word: 70,000 frames
    ps = analog_params(used=1, labels=("a",))
    ps.insert(1, param("FRAMES", 1, 4, [], _f4([70000.0])))
    p = tmp_path / "fl.c3d"
    write(p, ps, frames_i2(np.arange(70000) % 7), analog_per_frame=1, last=1)
    rd = C3DAnalogReader(p, [0])
    assert rd.n_frames == 70000
