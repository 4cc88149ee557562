"""Guards of ``biodyn.io.c3d`` (issue 24: mutation score of the C3D force reader).

Two kinds of source, neither sharing the reader's code: the C3D format as c3d.org documents it
(``FORCE_PLATFORM:USED/TYPE/CHANNEL/ZERO/CAL_MATRIX``, channels column-major per platform and
1-based, the header's first and last frame as 16-bit words at bytes 7-10, the processor byte of
the parameter section, 84 Intel and 86 MIPS), applied to parameter groups written here by hand
(the reader takes ezc3d's nested dictionaries, so a dictionary of the same shape is a C3D's
parameters), and files written by ezc3d itself in ``tmp_path`` whose forces, units, baseline
and sign are known exactly (docs/records.md: the reaction force upward, the ``ZERO`` frames'
mean removed, ``N``/``nt``/``kN``/``lbf``, several plates per foot summed).
"""

from __future__ import annotations

import struct
import sys

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io import c3d as C

P = "t.c3d"


def _c(groups: dict, analogs: np.ndarray | None = None, frames: int = 0, first: int = 0):
    params = {g: {k: {"value": v} for k, v in names.items()} for g, names in groups.items()}
    a = np.zeros((1, 1, 2)) if analogs is None else analogs
    return {
        "parameters": params,
        "data": {"analogs": a, "points": np.zeros((4, 0, frames))},
        "header": {"analogs": {"first_frame": first}},
    }


LABELS6 = ["Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1", "Fx2", "Fy2", "Fz2", "Mx2", "My2", "Mz2"]


def _fp(used=2, chan=None, types=None, labels=None, **more):
    fp = {"USED": [used]}
    fp["CHANNEL"] = chan if chan is not None else [[1 + r, 7 + r] for r in range(6)]
    if types is not None:
        fp["TYPE"] = types
    if labels is not None:
        fp["LABELS"] = labels
    fp.update(more)
    return {"ANALOG": {"LABELS": LABELS6, "UNITS": ["N"] * 12}, "FORCE_PLATFORM": fp}


# -- parameters ------------------------------------------------------------------------------------


def test_value_and_first_number():
    c = _c({"A": {"B": [3]}})
    assert C._value(c["parameters"], "A", "B") == [3]
    assert C._value(c["parameters"], "A", "X") is None
    assert C._value(c["parameters"], "X", "B") is None
    assert C._value(None, "A", "B") is None
    assert C._first_number([3]) == 3.0 and isinstance(C._first_number([3]), float)
    assert C._first_number([[2.5, 7.0]]) == 2.5
    assert C._first_number([]) is None
    assert C._first_number(["abc"]) is None
    assert C._first_number([float("nan"), 1.0]) is None
    assert C._first_number(None) is None
    assert C._first_number({"a": 1}) is None


def test_platforms_of_two_type_2_plates():
    c = _c(_fp(labels=[" Left plate ", "Right"], types=[2, 2]))
    plates, labels, units = C._platforms(P, c)
    assert labels == LABELS6 and units == ["N"] * 12
    assert plates == [
        {"number": 1, "label": "Left plate", "type": 2, "channels": [2],
         "channel_labels": ["Fz1"]},
        {"number": 2, "label": "Right", "type": 2, "channels": [8], "channel_labels": ["Fz2"]},
    ]  # fmt: skip


def test_platform_defaults_and_column_major_channels():
    # CHANNEL given flat (12 entries for 2 platforms): column-major, 6 per platform
    c = _c(_fp(chan=list(range(1, 13))))
    plates, _, _ = C._platforms(P, c)
    assert [pl["channels"] for pl in plates] == [[2], [8]]
    assert [pl["type"] for pl in plates] == [2, 2]  # no TYPE: type 2
    assert [pl["label"] for pl in plates] == ["", ""]
    # TYPE not numbers: type 2 too; a TYPE shorter than USED: type 2 for the rest
    assert [pl["type"] for pl in C._platforms(P, _c(_fp(types=["x", "y"])))[0]] == [2, 2]
    assert [pl["type"] for pl in C._platforms(P, _c(_fp(types=[1])))[0]] == [1, 2]
    # a platform label list shorter than USED: "" for the rest
    assert [pl["label"] for pl in C._platforms(P, _c(_fp(labels=["A"])))[0]] == ["A", ""]
    # labels and units stripped, missing units: empty
    g = _fp(used=1, chan=[[1], [2], [3]])
    g["ANALOG"] = {"LABELS": [" a ", "b", " Fz "]}
    plates, labels, units = C._platforms(P, _c(g))
    assert labels == ["a", "b", "Fz"] and units == [] and plates[0]["channel_labels"] == ["Fz"]
    # three rows are enough for type 2 (Fz is the third)
    assert plates[0]["channels"] == [2]


def test_type_3_sums_four_vertical_channels():
    labels = ["fx12", "fx34", "fy14", "fy23", "fz1", "fz2", "fz3", "fz4"]
    g = {"ANALOG": {"LABELS": labels}, "FORCE_PLATFORM": {"USED": [1], "TYPE": [3],
         "CHANNEL": [[k] for k in range(1, 9)]}}  # fmt: skip
    plates, _, _ = C._platforms(P, _c(g))
    assert plates[0]["channels"] == [4, 5, 6, 7]
    assert plates[0]["channel_labels"] == ["fz1", "fz2", "fz3", "fz4"]


@pytest.mark.parametrize("fp", [{"USED": [0]}, {}, {"USED": [2]}, {"USED": [2], "CHANNEL": []},
                                {"USED": [-1], "CHANNEL": [[1]]}])  # fmt: skip
def test_no_platform(fp):
    n = int(fp.get("USED", [0])[0]) if fp.get("USED", [0])[0] > 0 else 0
    with pytest.raises(DataFileError) as exc:
        C._platforms(P, _c({"ANALOG": {"LABELS": LABELS6}, "FORCE_PLATFORM": fp}))
    assert str(exc.value) == (
        f"t.c3d: the C3D file describes no force platform (FORCE_PLATFORM:USED is {n}); it "
        "holds no ground reaction force to fit"
    )


def test_disagreeing_channel_parameters():
    with pytest.raises(DataFileError) as exc:
        C._platforms(P, _c(_fp(chan=list(range(1, 8)))))
    assert str(exc.value) == (
        "t.c3d: FORCE_PLATFORM:CHANNEL holds 7 entries, which do not divide into "
        "FORCE_PLATFORM:USED = 2 platforms; the file's parameters disagree"
    )
    with pytest.raises(DataFileError) as exc:
        C._platforms(P, _c(_fp(chan=[[1], [2], [3]])))
    assert str(exc.value) == (
        "t.c3d: FORCE_PLATFORM:USED = 2 but FORCE_PLATFORM:CHANNEL describes 1 platform(s); "
        "the file's parameters disagree"
    )
    with pytest.raises(DataFileError) as exc:
        C._platforms(P, _c(_fp(used=1, chan=3)))
    assert str(exc.value) == (
        "t.c3d: FORCE_PLATFORM:USED = 1 but FORCE_PLATFORM:CHANNEL describes 0 platform(s); "
        "the file's parameters disagree"
    )
    with pytest.raises(DataFileError, match="CHANNEL holds 2 entries"):
        C._platforms(P, _c(_fp(used=1, chan=["a", "b"])))


def test_too_few_channel_rows_and_channels_outside_the_labels():
    with pytest.raises(DataFileError) as exc:
        C._platforms(P, _c(_fp(used=1, chan=[[1], [2]])))
    assert str(exc.value) == (
        "t.c3d: force platform 1 (type 2) needs 3 channels in FORCE_PLATFORM:CHANNEL, the file "
        "gives 2; the file's parameters disagree"
    )
    with pytest.raises(DataFileError) as exc:
        C._platforms(P, _c(_fp(types=[2, 3])))
    assert str(exc.value) == (
        "t.c3d: force platform 2 (type 3) needs 8 channels in FORCE_PLATFORM:CHANNEL, the file "
        "gives 6; the file's parameters disagree"
    )
    for bad in (0, 13):
        chan = [[1, 7], [2, 8], [3, bad]]
        with pytest.raises(DataFileError) as exc:
            C._platforms(P, _c(_fp(chan=chan)))
        assert str(exc.value) == (
            f"t.c3d: force platform 2 names analog channel(s) [{bad}] but the file has 12 "
            "analog channels (ANALOG:LABELS); the file's parameters disagree"
        )
    # channel 12 is the last one: accepted
    assert C._platforms(P, _c(_fp(chan=[[1, 7], [2, 8], [3, 12]])))[0][1]["channels"] == [11]


# -- the header ------------------------------------------------------------------------------------


def _header_file(tmp_path, first, last, proc=84, block=2, size=1024):
    fmt = ">" if proc == 86 else "<"
    head = bytearray(512)
    head[0] = block
    head[1] = 0x50
    head[6:10] = struct.pack(fmt + "2H", first, last)
    par = bytearray(512)
    par[3] = proc
    p = tmp_path / "h.c3d"
    p.write_bytes(bytes(head + par)[:size])
    return p


def test_header_frames_by_hand(tmp_path):
    assert C._header_frames(_header_file(tmp_path, 1, 100)) == 100
    assert C._header_frames(_header_file(tmp_path, 11, 20)) == 10
    assert C._header_frames(_header_file(tmp_path, 5, 5)) == 1
    # MIPS (big-endian words); DEC writes little-endian words like Intel
    assert C._header_frames(_header_file(tmp_path, 1, 300, proc=86)) == 300
    assert C._header_frames(_header_file(tmp_path, 1, 300, proc=85)) == 300
    # more than 65535 frames: the header cannot say
    assert C._header_frames(_header_file(tmp_path, 1, 65535)) is None
    assert C._header_frames(_header_file(tmp_path, 10, 9)) is None
    # a parameter section that is not there, or a header cut short
    assert C._header_frames(_header_file(tmp_path, 1, 100, size=515)) is None
    assert C._header_frames(_header_file(tmp_path, 1, 100, size=9)) is None
    assert C._header_frames(tmp_path / "missing.c3d") is None
    # parameter block 1 (the header itself): its 4th byte is read as the processor
    p = _header_file(tmp_path, 1, 100, block=1)
    assert C._header_frames(p) == 100


# -- opening ---------------------------------------------------------------------------------------


def test_opening_errors(tmp_path, monkeypatch):
    pytest.importorskip("ezc3d")
    with pytest.raises(DataFileError) as exc:
        C._open(tmp_path / "nope.c3d")
    assert str(exc.value) == (
        f"C3D file {tmp_path / 'nope.c3d'} does not exist; give the path of a .c3d file"
    )
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"not a c3d file at all")
    with pytest.raises(DataFileError) as exc:
        C._open(bad)
    msg = str(exc.value)
    assert msg.startswith(f"{bad}: not a readable C3D file (") and msg.endswith(")")
    assert "\n" not in msg
    monkeypatch.setitem(sys.modules, "ezc3d", None)
    with pytest.raises(DataFileError) as exc:
        C._open(bad)
    assert str(exc.value) == (
        "reading C3D files needs the ezc3d package: pip install 'biodyn[c3d]' (or pip install "
        "ezc3d)"
    )


# -- choosing platforms ----------------------------------------------------------------------------


PLATES = [
    {"number": 1, "label": "Left", "type": 2, "channels": [2], "channel_labels": ["Fz1"]},
    {"number": 2, "label": "", "type": 2, "channels": [8], "channel_labels": ["Fz2"]},
    {"number": 3, "label": "P3", "type": 3, "channels": [12, 13],
     "channel_labels": ["fz3", "fz4"]},
]  # fmt: skip


@pytest.mark.parametrize(
    "name, out",
    [("1", [1]), (" 2 ", [2]), ("Left", [1]), ("P3", [3]), ("fz4", [3]), ("Fz3", [3]), ("FZ1", [1]),
     ("3,1", [3, 1]), ("Fz2, P3", [2, 3]), (2, [2])],
)  # fmt: skip
def test_choose_platforms(name, out):
    assert C._choose(P, PLATES, [], name) == out


def test_choose_errors():
    avail = "1 (Fz1) Left, 2 (Fz2), 3 (fz3+fz4) P3"
    with pytest.raises(DataFileError) as exc:
        C._choose(P, PLATES, [], "4")
    assert str(exc.value) == (
        f"t.c3d: no force platform 4; platforms are numbered from 1 (1 to 3): {avail}"
    )
    with pytest.raises(DataFileError) as exc:
        C._choose(P, PLATES, [], "0")
    assert str(exc.value).startswith("t.c3d: no force platform 0; platforms are numbered")
    with pytest.raises(DataFileError, match="no force platform -1; platforms are numbered"):
        C._choose(P, PLATES, [], "-1")
    with pytest.raises(DataFileError) as exc:
        C._choose(P, PLATES, [], "Fz9")
    assert str(exc.value) == (
        f"t.c3d: no force platform or analog channel named 'Fz9'; platforms: {avail}"
    )
    with pytest.raises(DataFileError, match="named ''; platforms"):
        C._choose(P, PLATES, [], "1,")
    with pytest.raises(DataFileError) as exc:
        C._choose(P, PLATES, [], "1,Left")
    assert str(exc.value) == "t.c3d: platform 1 is named twice in '1,Left'"


def test_choose_by_label_before_channel_label():
    # a platform label that is also another platform's channel label: the platform label wins
    plates = [
        {"number": 1, "label": "", "type": 2, "channels": [2], "channel_labels": ["B"]},
        {"number": 2, "label": "B", "type": 2, "channels": [8], "channel_labels": ["Fz2"]},
    ]
    assert C._choose(P, plates, [], "B") == [2]


# -- units, baseline, calibration ------------------------------------------------------------------


@pytest.mark.parametrize(
    "u, k",
    [("N", 1.0), (" nt ", 1.0), ("Newton", 1.0), ("newtons", 1.0), ("kN", 1000.0),
     ("lbf", 4.4482216152605), ("LB", 4.4482216152605)],
)  # fmt: skip
def test_unit_factors(u, k):
    notes: list[str] = []
    assert C._unit_factor(P, "Fz1", u, np.ones(3), notes) == k
    assert notes == []


def test_volts_that_are_newtons_and_other_units():
    notes: list[str] = []
    assert C._unit_factor(P, "Fz1", "V", np.array([0.0, -812.4, 30.0]), notes) == 1.0
    assert notes == [
        "analog channel 'Fz1' is marked 'V' but reaches 812, beyond any analog input range "
        "(+-10 V): read as calibrated newtons (declare the unit with --force-unit to silence "
        "this)"
    ]
    assert C._unit_factor(P, "Fz1", "volts", np.array([21.0]), notes) == 1.0
    assert C._unit_factor(P, "Fz1", "Volt", np.array([-21.0]), notes) == 1.0
    assert len(notes) == 3
    for u, v in (("V", np.array([19.9, -5.0])), ("V", np.array([20.0])), ("mm", np.ones(3)),
                 ("", np.ones(3)), ("V", np.empty(0))):  # fmt: skip
        with pytest.raises(DataFileError) as exc:
            C._unit_factor(P, "Fz1", u, v, [])
        assert str(exc.value) == (
            f"t.c3d: analog channel 'Fz1' of a force platform has unit {u!r}, not a force (N, "
            "nt, kN or lbf): calibrate the channel in the lab's software or declare its unit "
            "with --force-unit N|kN"
        )


def test_zero_slice():
    def z(zero, n=1000, frames=100):
        g = {"FORCE_PLATFORM": {} if zero is None else {"ZERO": zero}}
        return C._zero_slice(_c(g, frames=frames), n)

    assert z([1, 10]) == slice(0, 100)  # frames 1-10 of 10 analog samples each
    assert z([3, 4]) == slice(20, 40)
    assert z([1, 100]) == slice(0, 1000)  # the whole record: still inside
    assert z([1, 101]) is None
    assert z([0, 0]) is None and z([0, 10]) is None and z([5, 4]) is None
    assert z([1]) is None and z(None) is None and z(["a", "b"]) is None
    assert z([2, 2]) == slice(10, 20)
    # no point frames: one analog sample per frame
    assert z([1, 10], frames=0) == slice(0, 10)
    # analog samples per frame rounded (1005 / 100 -> 10), never below 1
    assert z([1, 10], n=1005) == slice(0, 100)
    assert z([1, 10], n=50) == slice(0, 10)


def _cal(k_plates=1, row=None, chan=None, n_ch=6):
    cal = np.zeros((6, 6, k_plates))
    for k in range(k_plates):
        cal[:, :, k] = np.eye(6)
        if row is not None:
            cal[2, :, k] = row
    ch = chan if chan is not None else np.arange(1, 6 * k_plates + 1).reshape(k_plates, 6).T
    g = {"FORCE_PLATFORM": {"CAL_MATRIX": cal, "CHANNEL": np.asarray(ch)}}
    return _c(g, analogs=np.zeros((1, n_ch, 4)))


def test_cal_row():
    row = np.array([0.1, 0.2, 1.0, 0.3, 0.4, 0.5])
    six, w = C._cal_row(_cal(row=row), {"number": 1})
    assert six == [0, 1, 2, 3, 4, 5]
    np.testing.assert_array_equal(w, row)
    # the second platform: its own channels and its own matrix
    c2 = _cal(k_plates=2, row=row, n_ch=12)
    c2["parameters"]["FORCE_PLATFORM"]["CAL_MATRIX"]["value"][2, :, 1] = 2 * row
    six, w = C._cal_row(c2, {"number": 2})
    assert six == [6, 7, 8, 9, 10, 11]
    np.testing.assert_array_equal(w, 2 * row)
    # no usable matrix: None
    assert C._cal_row(_cal(), {"number": 2}) is None  # one platform's matrix only
    assert C._cal_row(_cal(n_ch=5), {"number": 1}) is None  # channel 6 beyond 5 channels
    bad = _cal(chan=np.array([[0], [1], [2], [3], [4], [5]]))
    assert C._cal_row(bad, {"number": 1}) is None  # channel 0
    nan = _cal()
    nan["parameters"]["FORCE_PLATFORM"]["CAL_MATRIX"]["value"][0, 0, 0] = np.nan
    assert C._cal_row(nan, {"number": 1}) is None
    flat = _cal()
    flat["parameters"]["FORCE_PLATFORM"]["CHANNEL"]["value"] = np.arange(1, 7)
    assert C._cal_row(flat, {"number": 1}) is None
    five = _cal()
    five["parameters"]["FORCE_PLATFORM"]["CAL_MATRIX"]["value"] = np.zeros((6, 5, 1))
    assert C._cal_row(five, {"number": 1}) is None
    two = _cal()
    two["parameters"]["FORCE_PLATFORM"]["CAL_MATRIX"]["value"] = np.eye(6)
    assert C._cal_row(two, {"number": 1}) is None
    text = _cal()
    text["parameters"]["FORCE_PLATFORM"]["CAL_MATRIX"]["value"] = ["a"]
    assert C._cal_row(text, {"number": 1}) is None
    assert C._cal_row(_c({"FORCE_PLATFORM": {}}), {"number": 1}) is None


# -- one platform's force --------------------------------------------------------------------------


def _plate(ptype=2, channels=(0,), labels=("Fz1",)):
    return {"number": 1, "label": "", "type": ptype, "channels": list(channels),
            "channel_labels": list(labels)}  # fmt: skip


N = 400
LOAD = np.where(np.arange(N) >= 100, 700.0, 0.0)  # unloaded for the first 100 samples


def _force(analogs, units, unit=None, zero=None, plate=None, frames=N, groups=None):
    g = groups or {"FORCE_PLATFORM": {}}
    if zero is not None:
        g["FORCE_PLATFORM"]["ZERO"] = zero
    c = _c(g, analogs=np.asarray(analogs, dtype=float)[None], frames=frames)
    notes: list[str] = []
    done: list[str] = []
    f = C._plate_force(P, c, plate or _plate(), np.asarray(analogs, float), units, unit, notes,
                       done)  # fmt: skip
    return f, notes, done


def test_reaction_sign_baseline_and_units():
    # the force on the plate, negative under load, plus an unloaded offset of 25 N, in kN
    raw = (-LOAD - 25.0) / 1000.0
    f, notes, done = _force([raw], ["kN"], zero=[1, 100])
    np.testing.assert_allclose(f, LOAD, atol=1e-9)
    assert notes == []
    assert done == [
        "platform 1: FORCE_PLATFORM:ZERO baseline -25.0 removed",
        "platform 1: the file stores the force on the plate (negative under load); read as "
        "the upward reaction force",
    ]
    # already upward, a baseline within 1 N: removed without a word
    f, _, done = _force([LOAD + 0.5], ["N"], zero=[1, 100])
    np.testing.assert_allclose(f, LOAD, atol=1e-12)
    assert done == []
    # a baseline of 1.5 N is said
    assert _force([LOAD - 1.5], ["N"], zero=[1, 100])[2] == [
        "platform 1: FORCE_PLATFORM:ZERO baseline -1.5 removed"
    ]
    # no ZERO: the offset stays
    f, _, done = _force([LOAD + 25.0], ["N"])
    np.testing.assert_allclose(f, LOAD + 25.0)
    assert done == []
    # lbf
    f, _, _ = _force([LOAD / 4.4482216152605], ["lbf"])
    np.testing.assert_allclose(f, LOAD, rtol=1e-12)
    # a missing unit entry is refused
    with pytest.raises(DataFileError, match="has unit '', not a force"):
        _force([LOAD], [])


def test_unit_override():
    f, _, _ = _force([LOAD / 1000.0], ["mm"], unit="kN")
    np.testing.assert_allclose(f, LOAD, rtol=1e-12)
    f, _, _ = _force([LOAD / 4.4482216152605], ["N"], unit="lbf")
    np.testing.assert_allclose(f, LOAD, rtol=1e-12)
    f, _, _ = _force([LOAD], ["kN"], unit="N")
    np.testing.assert_allclose(f, LOAD)
    # body weights: the values as they are, for the caller
    f, _, _ = _force([LOAD / 700.0], ["V"], unit="BW")
    np.testing.assert_allclose(f, LOAD / 700.0)


def test_sign_rule_by_percentiles():
    # negative excursion exactly twice the positive one: kept; beyond: flipped
    x = np.r_[np.full(200, -200.0), np.full(200, 100.0)]
    assert np.array_equal(_force([x], ["N"])[0], x)
    y = np.r_[np.full(200, -201.0), np.full(200, 100.0)]
    assert np.array_equal(_force([y], ["N"])[0], -y)
    # all negative: flipped; all positive: kept
    assert np.all(_force([-LOAD - 1.0], ["N"])[0] > 0)
    # the 0.5th percentile, not the minimum: one spike below does not flip a loaded plate
    s = LOAD.copy()
    s[5] = -5000.0
    assert np.array_equal(_force([s], ["N"])[0], s)


def test_several_vertical_channels_are_summed():
    parts = [0.4 * LOAD, 0.3 * LOAD, 0.2 * LOAD, 0.1 * LOAD]
    plate = _plate(3, channels=(0, 1, 2, 3), labels=("fz1", "fz2", "fz3", "fz4"))
    f, _, _ = _force(parts, ["N", "kN", "N", "N"], plate=plate)
    np.testing.assert_allclose(f, 0.4 * LOAD + 300.0 * LOAD + 0.3 * LOAD, rtol=1e-12)
    f, _, _ = _force(parts, ["N"] * 4, unit="kN", plate=plate)
    np.testing.assert_allclose(f, 1000.0 * LOAD, rtol=1e-12)
    f, _, _ = _force(parts, ["mm"] * 4, unit="BW", plate=plate)
    np.testing.assert_allclose(f, LOAD, rtol=1e-12)


def test_nan_refused():
    x = LOAD.copy()
    x[7] = np.nan
    with pytest.raises(DataFileError) as exc:
        _force([x], ["N"])
    assert str(exc.value) == "t.c3d: the vertical force of platform 1 has NaN"


def test_type_4_calibration_row():
    rng = np.random.default_rng(1)
    raw = rng.standard_normal((6, N)) * 10.0
    raw[2] += LOAD
    row = np.array([0.03, -0.02, 1.05, 0.002, -0.001, 0.0005])
    cal = np.zeros((6, 6, 1))
    cal[:, :, 0] = np.eye(6)
    cal[2, :, 0] = row
    g = {"FORCE_PLATFORM": {"CAL_MATRIX": cal, "CHANNEL": np.arange(1, 7)[:, None]}}
    plate = _plate(4, channels=(2,), labels=("Fz1",))
    f, _, done = _force(raw, ["N"] * 6, plate=plate, groups=g)
    np.testing.assert_allclose(f, row @ raw, rtol=1e-12)
    assert done == ["platform 1: type 4, FORCE_PLATFORM:CAL_MATRIX applied"]
    g = {"FORCE_PLATFORM": {"CAL_MATRIX": cal, "CHANNEL": np.arange(1, 7)[:, None]}}
    f, _, _ = _force(raw / 1000.0, ["mm"] * 6, unit="kN", plate=plate, groups=g)
    np.testing.assert_allclose(f, row @ raw, rtol=1e-12)
    g = {"FORCE_PLATFORM": {"CAL_MATRIX": cal, "CHANNEL": np.arange(1, 7)[:, None]}}
    f, _, _ = _force(raw, ["mm"] * 6, unit="BW", plate=plate, groups=g)
    np.testing.assert_allclose(f, row @ raw, rtol=1e-12)
    # a type-2 platform with the same parameters ignores the matrix
    g = {"FORCE_PLATFORM": {"CAL_MATRIX": cal, "CHANNEL": np.arange(1, 7)[:, None]}}
    f, _, done = _force(raw, ["N"] * 6, plate=_plate(2, (2,)), groups=g)
    np.testing.assert_allclose(f, raw[2])
    assert done == []


# -- metadata --------------------------------------------------------------------------------------


def test_subject_mass_order_and_limits():
    def m(groups):
        return C._subject_mass(_c(groups)["parameters"])

    assert m({"PROCESSING": {"Bodymass": [73.4]}, "SUBJECT": {"WEIGHT": [80.0]}}) == 73.4
    assert m({"PROCESSING": {"BodyMass": [73.5]}}) == 73.5
    assert m({"SUBJECT": {"WEIGHT": [80.0], "MASS": [81.0]}}) == 80.0
    assert m({"SUBJECT": {"MASS": [81.0]}}) == 81.0
    assert m({"SUBJECTS": {"WEIGHT": [62.0]}}) == 62.0
    # outside 20-250 kg (a weight in N, a mass in g): the next one, or none
    assert m({"PROCESSING": {"Bodymass": [720.0]}, "SUBJECT": {"WEIGHT": [73.0]}}) == 73.0
    assert m({"PROCESSING": {"Bodymass": [19.9]}}) is None
    assert m({"PROCESSING": {"Bodymass": [20.0]}}) == 20.0
    assert m({"PROCESSING": {"Bodymass": [250.0]}}) == 250.0
    assert m({"PROCESSING": {"Bodymass": [250.1]}}) is None
    assert m({}) is None


def test_file_events_by_context_and_label():
    labels = ["Foot Strike", "Foot Off", "Foot Strike", "Foot Off", "RHS", "LTO", "Event",
              "lfs", "rfo", "Foot Contact", "Strike"]  # fmt: skip
    contexts = ["Right", "Right", "Left", " left ", "", "", "Right", "", "", "Left", "General"]
    secs = [1.2, 0.9, 0.7, 0.4, 2.3, 1.6, 3.0, 2.9, 3.1, 3.3, 3.5]
    g = {"EVENT": {"LABELS": labels, "CONTEXTS": contexts,
                   "TIMES": [[0.0] * len(secs), secs]}}  # fmt: skip
    ev = C.file_events(_c(g))
    assert list(ev) == ["right_strike", "right_off", "left_strike", "left_off"]
    np.testing.assert_array_equal(ev["right_strike"], [1.2, 2.3])
    np.testing.assert_array_equal(ev["right_off"], [0.9, 3.1])
    np.testing.assert_array_equal(ev["left_strike"], [0.7, 2.9, 3.3])
    np.testing.assert_array_equal(ev["left_off"], [0.4, 1.6])


def test_file_event_times_in_minutes_and_seconds():
    g = {"EVENT": {"LABELS": ["RHS", "RHS"], "TIMES": [[1.0, 0.0], [2.5, 0.75]]}}
    np.testing.assert_array_equal(C.file_events(_c(g))["right_strike"], [0.75, 62.5])
    # one row of seconds
    g = {"EVENT": {"LABELS": ["LHS", "LTO"], "TIMES": [0.5, 1.25]}}
    ev = C.file_events(_c(g))
    assert ev["left_strike"].tolist() == [0.5] and ev["left_off"].tolist() == [1.25]
    # more labels than times, a NaN time, times that are not numbers, labels not a list
    g = {"EVENT": {"LABELS": ["LHS", "LHS", "LHS"], "TIMES": [[0.0, 0.0], [0.5, np.nan]]}}
    assert C.file_events(_c(g))["left_strike"].tolist() == [0.5]
    assert (
        C.file_events(_c({"EVENT": {"LABELS": ["LHS"], "TIMES": ["x"]}}))["left_strike"].size == 0
    )
    assert C.file_events(_c({"EVENT": {"LABELS": "LHS", "TIMES": [0.5]}}))["left_strike"].size == 0
    ev = C.file_events(_c({}))
    assert all(v.size == 0 and v.dtype == float for v in ev.values())


# -- read_c3d end to end, ezc3d writing the file ---------------------------------------------------


RATE = 500.0


def _write_c3d(path, right, left=None, *, units=("N", "N"), zero=None, rate=RATE,
               first_frame=None, used=None, points=True):  # fmt: skip
    ezc3d = pytest.importorskip("ezc3d")
    n = right.size
    rows = [np.zeros(n), np.zeros(n), right, np.zeros(n), np.zeros(n), np.zeros(n)]
    labels = ["Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1"]
    u = [units[0]] * 3 + ["Nmm"] * 3
    if left is not None:
        rows += [np.zeros(n), np.zeros(n), left, np.zeros(n), np.zeros(n), np.zeros(n)]
        labels += ["Fx2", "Fy2", "Fz2", "Mx2", "My2", "Mz2"]
        u += [units[1]] * 3 + ["Nmm"] * 3
    k = len(rows) // 6
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate / 5]
    if points:
        c["parameters"]["POINT"]["LABELS"]["value"] = ["m1"]
        pts = np.zeros((4, 1, n // 5))
        pts[3] = 1
        c["data"]["points"] = pts
    c["parameters"]["ANALOG"]["RATE"]["value"] = [rate]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = labels
    c["parameters"]["ANALOG"]["UNITS"]["value"] = u
    c["data"]["analogs"] = np.asarray(rows)[None]
    c.add_parameter("FORCE_PLATFORM", "USED", [used if used is not None else k])
    c.add_parameter("FORCE_PLATFORM", "TYPE", [2] * k)
    c.add_parameter("FORCE_PLATFORM", "CHANNEL", [[1 + r + 6 * j for j in range(k)]
                                                   for r in range(6)])  # fmt: skip
    if zero is not None:
        c.add_parameter("FORCE_PLATFORM", "ZERO", zero)
    if first_frame is not None:
        c["header"]["points"]["first_frame"] = first_frame
    c.write(str(path))
    return path


def _steps(n=1000, t_on=0.4, t_off=1.2, level=700.0):
    t = np.arange(n) / RATE
    return np.where((t >= t_on) & (t < t_off), level, 0.0)


def test_read_c3d_sign_zero_and_sum(tmp_path):
    a, b = _steps(), _steps(t_on=0.8, t_off=1.6, level=600.0)
    p = _write_c3d(tmp_path / "two.c3d", -a - 25.0, -b + 10.0, units=("nt", "kN"),
                   zero=[1, 10])  # fmt: skip
    rec = C.read_c3d(p, plate="1", left_plate="2")
    np.testing.assert_allclose(rec.force, a, atol=1e-3)
    np.testing.assert_allclose(rec.force_left, 1000.0 * b, atol=1e-1)
    np.testing.assert_allclose(rec.t, np.arange(1000) / RATE, atol=1e-12)
    assert rec.source == str(p)
    assert "platform 1: FORCE_PLATFORM:ZERO baseline -25.0 removed" in rec.conversions
    # both plates summed for the right foot
    rec = C.read_c3d(p, plate="1,2", unit="N")
    np.testing.assert_allclose(rec.force, a + b, atol=1e-3)
    assert rec.force_left is None
    assert rec.file_events is not None and rec.subject_mass_kg is None
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(p, plate="1,2", left_plate="2")
    assert str(exc.value) == (
        f"{p}: platform 2 is named for both feet (--plate 1,2, --left-plate 2); a plate "
        "measures one foot at a time: name different platforms"
    )
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(p, unit="kgf")
    assert str(exc.value) == "force unit 'kgf' is not known; use one of N, kN, lbf, BW"


def test_read_c3d_one_platform_defaults(tmp_path):
    a = _steps()
    p = _write_c3d(tmp_path / "one.c3d", a)
    rec = C.read_c3d(p)
    np.testing.assert_allclose(rec.force, a, atol=1e-3)
    assert rec.force_left is None and rec.notes == () and rec.conversions == ()
    assert C.plate_names(p) == ["1: Fz1"]
    # a left plate alone: the right foot is platform 1 by default
    q = _write_c3d(tmp_path / "l.c3d", a, 2 * a)
    rec = C.read_c3d(q, left_plate="2")
    np.testing.assert_allclose(rec.force, a, atol=1e-3)
    np.testing.assert_allclose(rec.force_left, 2 * a, atol=1e-3)
    assert C.plate_names(q) == ["1: Fz1", "2: Fz2"]


def test_read_c3d_time_starts_at_the_first_frame(tmp_path):
    a = _steps()
    p = _write_c3d(tmp_path / "ff.c3d", a, first_frame=49)
    rec = C.read_c3d(p)
    import ezc3d

    first = int(ezc3d.c3d(str(p))["header"]["analogs"]["first_frame"])
    np.testing.assert_allclose(rec.t, (first + np.arange(1000)) / RATE, atol=1e-12)
    assert first > 0


def _fake_file(monkeypatch, rate=(RATE,), n=1000, frames=200, announced=None):
    g = _fp(used=1, chan=[[1], [2], [3]])
    g["ANALOG"]["RATE"] = list(rate)
    analogs = np.zeros((1, 12, n))
    analogs[0, 2] = _steps(n) if n >= 1000 else 700.0
    c = _c(g, analogs=analogs, frames=frames)
    monkeypatch.setattr(C, "_open", lambda p: c)
    monkeypatch.setattr(C, "_header_frames", lambda p: announced)
    return c


@pytest.mark.parametrize("rate", [(0.0,), (-500.0,), (), (float("nan"),)])
def test_read_c3d_rate(monkeypatch, rate):
    _fake_file(monkeypatch, rate)
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(P)
    assert str(exc.value) == "t.c3d: ANALOG:RATE is missing or not positive"


def test_read_c3d_frames(monkeypatch):
    rec = _fake_file(monkeypatch, n=2, frames=0)
    assert C.read_c3d(P).t.tolist() == [0.0, 1 / RATE]
    _fake_file(monkeypatch, n=1)
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(P)
    assert str(exc.value) == "t.c3d: the C3D file holds fewer than two analog frames"
    rec = _fake_file(monkeypatch)
    rec["data"]["analogs"] = np.zeros((12, 1000))
    with pytest.raises(DataFileError, match="fewer than two analog frames"):
        C.read_c3d(P)
    # frames announced by the header against those read
    _fake_file(monkeypatch, frames=200, announced=201)
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(P)
    assert str(exc.value) == (
        "t.c3d: the header announces 201 frames but the file holds 200: it is truncated (cut "
        "while copying or writing?); export it again"
    )
    _fake_file(monkeypatch, frames=200, announced=200)
    assert C.read_c3d(P).t.size == 1000
    # a file without point frames is not judged by them
    _fake_file(monkeypatch, frames=0, announced=200)
    assert C.read_c3d(P).t.size == 1000


def test_read_c3d_truncated_file(tmp_path):
    a = _steps()
    p = _write_c3d(tmp_path / "full.c3d", a)
    data = p.read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[: len(data) - 2048])
    try:
        import ezc3d

        frames = np.asarray(ezc3d.c3d(str(cut))["data"]["points"]).shape[2]
    except Exception:  # ezc3d may refuse it itself
        with pytest.raises(DataFileError, match="not a readable C3D file"):
            C.read_c3d(cut)
        return
    assert frames < 200
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(cut)
    assert str(exc.value) == (
        f"{cut}: the header announces 200 frames but the file holds {frames}: it is truncated "
        "(cut while copying or writing?); export it again"
    )


# -- platforms to feet by the file's foot strikes ----------------------------------------------------


def _feet_case():
    t = np.arange(2000) / RATE
    rows = np.zeros((6, t.size))
    rows[0] = np.where(t >= 0.3, 50.0, 0.0) + np.where(t >= 0.4, 650.0, 0.0)  # onset 0.4 s
    rows[1] = np.where((t >= 0.9) & (t < 1.5), 700.0, 0.0)  # onset 0.9 s
    rows[2] = np.where(t >= 2.0, 99.0, 0.0) + np.where((t >= 1.2) & (t < 1.4), 99.0, 0.0)
    rows[3] = np.where((t >= 2.5) & (t < 3.0), 100.0, 0.0)  # onset 2.5 s, peak 100 N exactly
    rows[4] = np.where((t >= 3.5) & (t < 3.9), 700.0, 0.0)  # onset 3.5 s
    rows[5] = np.where(t >= 1.0, np.nan, 700.0)  # refused by the force reader: skipped
    plates = [
        {"number": k + 1, "label": "", "type": 2, "channels": [k], "channel_labels": [f"Fz{k}"]}
        for k in range(6)
    ]
    return t, rows, plates


def test_platforms_assigned_by_the_nearest_foot_strike_within_0_1_s():
    t, rows, plates = _feet_case()
    c = _c({"FORCE_PLATFORM": {}}, analogs=rows[None], frames=0)
    ev = {
        "right_strike": np.array([0.45, 2.59]),  # 0.05 s after plate 1, 0.09 s after plate 4
        "left_strike": np.array([0.99, 3.61]),  # 0.09 s after plate 2; 0.11 s after plate 5
        "right_off": np.empty(0),
        "left_off": np.empty(0),
    }
    # plate 1's 50 N step at 0.3 s is not yet loaded (more than 50 N): its onset is 0.4 s;
    # plate 3 never reaches 100 N; plate 5's strike is too far; plate 6 has NaN
    got = C._assign_by_events(P, c, plates, rows, t, ["N"] * 6, None, ev)
    assert got == ([1, 4], [2])
    # no foot strike at all, or none of the right foot on a plate: cannot say
    none = {k: np.empty(0) for k in ev}
    assert C._assign_by_events(P, c, plates, rows, t, ["N"] * 6, None, none) is None
    left_only = dict(none, left_strike=np.array([0.99]))
    assert C._assign_by_events(P, c, plates, rows, t, ["N"] * 6, None, left_only) is None
    # right strikes only: the left list is empty
    right_only = dict(none, right_strike=np.array([0.45]))
    assert C._assign_by_events(P, c, plates, rows, t, ["N"] * 6, None, right_only) == ([1], [])
    # the unit is applied before the loads are judged: plate 3's 99 read as kN is loaded
    ev_kn = dict(none, right_strike=np.array([1.25]))
    assert C._assign_by_events(P, c, plates, rows, t, ["N"] * 6, None, ev_kn) is None
    assert C._assign_by_events(P, c, plates, rows, t, ["kN"] * 6, None, ev_kn) == ([3], [])
    assert C._assign_by_events(P, c, plates, rows, t, ["N"] * 6, "kN", ev_kn) == ([3], [])


# -- read_c3d's choices on a file given as its parameter groups ----------------------------------------


def _two_plates(monkeypatch, *, events=None, rate=RATE, mass=None, units=("N", "N"), nan=False):
    t, rows, _ = _feet_case()
    analogs = np.zeros((1, 12, t.size))
    analogs[0, 2] = rows[0]
    analogs[0, 8] = rows[1]
    if nan:
        analogs[0, 2, 5] = np.nan
    g = _fp(used=2)
    g["ANALOG"]["RATE"] = [rate]
    g["ANALOG"]["UNITS"] = [units[0]] * 6 + [units[1]] * 6
    if events is not None:
        g["EVENT"] = events
    if mass is not None:
        g["SUBJECT"] = {"WEIGHT": [mass]}
    c = _c(g, analogs=analogs, frames=0)
    del c["header"]["analogs"]["first_frame"]
    monkeypatch.setattr(C, "_open", lambda p: c)
    monkeypatch.setattr(C, "_header_frames", lambda p: None)
    return t, rows


def test_read_c3d_assigns_the_plates_by_the_files_foot_strikes(monkeypatch):
    ev = {"LABELS": ["Foot Strike", "Foot Strike"], "CONTEXTS": ["Left", "Right"],
          "TIMES": [[0.0, 0.0], [0.45, 0.95]]}  # fmt: skip
    t, rows = _two_plates(monkeypatch, events=ev, mass=73.0)
    rec = C.read_c3d(P)
    # plate 1 loads at 0.4 s (the left strike at 0.45 s), plate 2 at 0.9 s (the right one)
    np.testing.assert_array_equal(rec.force, rows[1])
    np.testing.assert_array_equal(rec.force_left, rows[0])
    assert rec.conversions[0] == (
        "platforms assigned to the feet from the file's foot-strike events: right 2, left 1 "
        "(--plate and --left-plate choose them)"
    )
    # no file on disk for the centre of pressure: the events stand without a warning
    assert rec.notes == ()
    assert rec.subject_mass_kg == 73.0
    np.testing.assert_array_equal(rec.file_events["right_strike"], [0.95])
    # no first_frame in the header: time from 0
    np.testing.assert_allclose(rec.t, t, atol=1e-12)
    # the right strike only: the left foot has no plate
    ev1 = {"LABELS": ["RHS"], "TIMES": [0.95]}
    _two_plates(monkeypatch, events=ev1)
    rec = C.read_c3d(P)
    assert rec.force_left is None
    assert rec.conversions[0].startswith(
        "platforms assigned to the feet from the file's foot-strike events: right 2, left - "
    )


def test_read_c3d_without_events_or_names(monkeypatch):
    # two loaded platforms, no events, no names, no centre of pressure to be had: platform 1
    # as the right foot, with a warning that says why
    _, rows = _two_plates(monkeypatch)
    rec = C.read_c3d(P)
    np.testing.assert_array_equal(rec.force, rows[0])
    assert rec.force_left is None
    assert len(rec.notes) == 1
    assert rec.notes[0].startswith(
        "2 platforms are loaded and none is named: platform 1 is read as the right foot ("
    )
    assert rec.notes[0].endswith("); name them with --plate and --left-plate")


def test_read_c3d_choices_and_messages(monkeypatch):
    _, rows = _two_plates(monkeypatch, rate=0.5)
    rec = C.read_c3d(P, plate="2", left_plate="1")
    assert rec.t[1] == 2.0  # any positive rate is a rate
    np.testing.assert_array_equal(rec.force_left, rows[0])
    # body weights: accepted, the values left for the caller
    _two_plates(monkeypatch)
    assert C.read_c3d(P, plate="1", unit="BW").force.max() == 700.0
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(P, plate="1,2", left_plate="2,1")
    assert str(exc.value) == (
        "t.c3d: platform 1, 2 is named for both feet (--plate 1,2, --left-plate 2,1); a plate "
        "measures one foot at a time: name different platforms"
    )
    for kw in ({"plate": "9"}, {"left_plate": "9"}):
        with pytest.raises(DataFileError, match=r"^t\.c3d: no force platform 9; platforms"):
            C.read_c3d(P, **kw)
    # a channel marked V holding newtons: read, with the note kept on the record
    _two_plates(monkeypatch, units=("V", "N"))
    rec = C.read_c3d(P, plate="1")
    assert rec.notes == (
        "analog channel 'Fz1' is marked 'V' but reaches 700, beyond any analog input range "
        "(+-10 V): read as calibrated newtons (declare the unit with --force-unit to silence "
        "this)",
    )
    _two_plates(monkeypatch, nan=True)
    with pytest.raises(DataFileError) as exc:
        C.read_c3d(P, plate="1")
    assert str(exc.value) == "t.c3d: the vertical force of platform 1 has NaN"


def test_edges_left_by_the_mutation_run():
    # a vertical force on analog channel 1 (index 0) is inside the labels
    g = {"ANALOG": {"LABELS": ["Fz", "a", "b"]},
         "FORCE_PLATFORM": {"USED": [1], "CHANNEL": [[3], [2], [1]]}}  # fmt: skip
    assert C._platforms(P, _c(g))[0][0]["channels"] == [0]
    # a plate whose force cannot be read, before the plates that can: skipped, not the end
    t, rows, plates = _feet_case()
    order = [plates[5], *plates[:5]]
    c = _c({"FORCE_PLATFORM": {}}, analogs=rows[None], frames=0)
    ev = {"right_strike": np.array([0.45]), "left_strike": np.array([0.99]),
          "right_off": np.empty(0), "left_off": np.empty(0)}  # fmt: skip
    assert C._assign_by_events(P, c, order, rows, t, ["N"] * 6, None, ev) == ([1], [2])
