"""biodyn.io.markers worked by hand: every rule and message against its documented value.

Independent sources: marker positions placed here (so every mean, fraction and sign is known),
the module docstring's rules (Dempster's fractions in Winter 2009 Table 4.1, Harrington 2007),
and the text of the files written here. No walk7 fit: these run in milliseconds (the mutation
run of the module uses them with the reading tests of tests/walking/test_motive_kinematics.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from biodyn.errors import BiodynError, DataFileError
from biodyn.io import markers as mk
from biodyn.io.markers import MarkerData, body_heights, read_markers


def _data(pos: dict[str, tuple[float, float, float]], n=4, axis=2, sign=1.0, src="hand"):
    """Markers at fixed positions (m), frame k raised by 0.01 k on the vertical axis."""
    cols = []
    for v in pos.values():
        p = np.tile(np.asarray(v, float), (n, 1))
        p[:, axis] += sign * 0.01 * np.arange(n)
        cols.append(p)
    return MarkerData(
        np.arange(n) * 0.01, tuple(pos), np.stack(cols, 1), 100.0, "m", axis, sign, src
    )


PIG = {
    "LFHD": (0.0, 0.1, 1.70), "RFHD": (0.1, 0.1, 1.72), "LBHD": (0.0, -0.1, 1.66),
    "RBHD": (0.1, -0.1, 1.68),
    "C7": (0.0, -0.1, 1.45), "T10": (0.0, -0.12, 1.25), "CLAV": (0.0, 0.1, 1.40),
    "STRN": (0.0, 0.12, 1.30),
    "RASI": (0.12, 0.0, 1.00), "LASI": (-0.12, 0.0, 1.00), "RPSI": (0.04, -0.15, 1.04),
    "LPSI": (-0.04, -0.15, 1.04),
    "RKNE": (0.12, 0.0, 0.50), "LKNE": (-0.12, 0.0, 0.52), "RANK": (0.12, 0.0, 0.08),
    "LANK": (-0.12, 0.0, 0.10),
}  # fmt: skip


def test_marker_data_lookup_height_and_errors():
    m = _data({"A": (1.0, 2.0, 3.0), " b ": (0.0, 0.0, 0.5)}, n=3)
    assert m.n_frames == 3 and isinstance(m.n_frames, int)
    assert m.has("a") and m.has("B") and not m.has("C")  # case and padding do not matter
    assert m.marker("A")[2] == pytest.approx([1.0, 2.0, 3.02])
    assert m.height("b") == pytest.approx([0.5, 0.51, 0.52])
    down = MarkerData(m.t, m.labels, m.positions, 100.0, "m", 1, -1.0, "x")
    assert down.height("A") == pytest.approx([-2.0, -2.0, -2.0])  # -Y: the Y column negated
    unseen = m.positions.copy()
    unseen[:, 0, 0] = np.nan
    assert not MarkerData(m.t, m.labels, unseen, 100.0, "m", 2, 1.0, "x").has("A")
    seen_once = m.positions.copy()
    seen_once[:2, 0, 0] = np.nan
    assert MarkerData(m.t, m.labels, seen_once, 100.0, "m", 2, 1.0, "x").has("A")
    with pytest.raises(BiodynError) as err:
        m.marker("Z9")
    assert str(err.value) == "hand: no marker 'Z9'; the file has A,  b "
    many = _data({f"M{i}": (0.0, 0.0, 1.0) for i in range(41)}, n=2)
    with pytest.raises(BiodynError) as err:
        many.marker("Q")
    text = str(err.value)
    assert text.endswith("M39 ...") and "M40" not in text
    exactly = _data({f"M{i}": (0.0, 0.0, 1.0) for i in range(40)}, n=2)
    with pytest.raises(BiodynError) as err:
        exactly.marker("Q")
    assert str(err.value).endswith("M39")


@pytest.mark.parametrize(
    ("spec", "want"),
    [("X", (0, 1.0)), ("y", (1, 1.0)), (" -Z ", (2, -1.0)), ("+Y", (1, 1.0)), ("-x", (0, -1.0))],
)
def test_vertical_axis_specs(spec, want):
    assert mk._axis(spec) == want


def test_vertical_axis_refused_and_units(tmp_path):
    for bad in ("W", "", "--", "XY"):
        with pytest.raises(BiodynError) as err:
            mk._axis(bad)
        assert str(err.value) == (
            f"vertical_axis must be X, Y or Z with an optional sign; got {bad!r}"
        )
    assert mk._unit(" MM ", tmp_path) == 1e-3 and mk._unit("cm", tmp_path) == 1e-2
    assert mk._unit("m", tmp_path) == 1.0
    with pytest.raises(DataFileError) as err:
        mk._unit("in", tmp_path / "f.trc")
    assert str(err.value) == (
        f"{tmp_path / 'f.trc'}: marker unit 'in' is not a length unit (expected mm, cm or m)"
    )


def test_read_markers_file_kind_errors(tmp_path):
    with pytest.raises(DataFileError) as err:
        read_markers(tmp_path / "none.trc")
    assert str(err.value) == f"marker file {tmp_path / 'none.trc'} does not exist"
    plain = tmp_path / "trial"
    plain.write_text("x")
    with pytest.raises(DataFileError) as err:
        read_markers(plain)
    assert str(err.value) == f"{plain}: markers are read from .c3d or .trc files; got no extension"
    upper = tmp_path / "t.TXT"
    upper.write_text("x")
    with pytest.raises(DataFileError, match=r"got \.txt$"):
        read_markers(upper)


def _trc(path, lines):
    path.write_text("\n".join(lines) + "\n")
    return path


HEAD = [
    "PathFileType\t4\t(X/Y/Z)\tt.trc",
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits",
    "50.0\t50.0\t3\t2\tcm",
    "Frame#\tTime\tA\t\t\tB",
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2",
    "",
]


def test_trc_reading_by_hand(tmp_path):
    rows = ["1\t0.10\t1\t2\t3\t4\t5\t6", "", "2\t0.12\t1\t2.5\t3\t\t\t", "3\t0.14\t1\t3\t3"]
    m = read_markers(_trc(tmp_path / "t.trc", HEAD + rows))
    assert (m.rate_hz, m.unit, m.labels, m.vertical_axis, m.vertical_sign) == (
        50.0, "cm", ("A", "B"), 1, 1.0,
    )  # fmt: skip
    assert m.t == pytest.approx([0.10, 0.12, 0.14])
    assert m.marker("A")[:, 1] == pytest.approx([0.02, 0.025, 0.03])  # cm -> m
    assert m.marker("B")[0] == pytest.approx([0.04, 0.05, 0.06])
    assert np.isnan(m.marker("B")[1:]).all()  # empty cells and a short row: unseen
    assert m.source == str(tmp_path / "t.trc")
    z = read_markers(tmp_path / "t.trc", vertical_axis="-Z")
    assert (z.vertical_axis, z.vertical_sign) == (2, -1.0)
    assert z.height("A")[0] == pytest.approx(-0.03)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda L: L[:5], ":1: not a .trc file (its first line must be PathFileType ...)"),
        (lambda L: ["Path", *L[1:]], ":1: not a .trc file"),
        (lambda L: [*L[:2], "50.0\t50.0\t3\tx\tmm", *L[3:]], ":3: DataRate and NumMarkers must be numbers"),
        (lambda L: [L[0], "Rate\tNumMarkers", "50\t2", *L[3:]], ":3: DataRate and NumMarkers must be numbers"),
        (lambda L: [*L[:3], "Frame#\tTime\tA", *L[4:]], ":4: 1 marker names for NumMarkers 2"),
        (lambda L: [*L, "1\tx\t1\t2\t3\t4\t5\t6"], ":7: a frame must hold numbers"),
        (lambda L: [*L, "1"], ":7: a frame must hold numbers"),
        (lambda L: [*L, ""], ": no frames"),
        (lambda L: [*L, "1\t0.1\t1\t2\t3\t4\t5\t6", "2\t0.1\t1\t2\t3\t4\t5\t6"], ": frame times do not increase"),
    ],
)  # fmt: skip
def test_trc_errors_name_the_line(tmp_path, edit, message):
    path = _trc(tmp_path / "bad.trc", edit(list(HEAD)))
    with pytest.raises(DataFileError) as err:
        read_markers(path)
    assert str(err.value).startswith(f"{path}{message}")


def test_plug_in_gait_full_body_by_hand():
    h = body_heights(_data(PIG))
    assert h.marker_set == "plug-in-gait" and h.estimated == (0, 1, 2, 3, 4, 5, 6)
    rise = 0.01 * np.arange(4)
    assert h.height[:, 0] == pytest.approx(1.69 + rise)  # mean of the four head markers
    assert h.height[:, 1] == pytest.approx(1.35 + rise)
    assert h.height[:, 2] == pytest.approx(1.02 + rise)  # ASIS 1.00, PSIS 1.04
    # legs: knee + 0.606 (ankle - knee)
    assert h.height[:, 5] == pytest.approx(0.50 + 0.606 * (0.08 - 0.50) + rise)
    assert h.height[:, 6] == pytest.approx(0.52 + 0.606 * (0.10 - 0.52) + rise)
    # thighs: Harrington's hip centre (worked out in tests/walking/test_motive_kinematics.py)
    hip_r, hip_l = mk._hip_centres(_data(PIG))
    assert hip_r[0, 2] == pytest.approx(hip_l[0, 2])
    assert h.height[0, 3] == pytest.approx(hip_r[0, 2] + 0.433 * (0.50 - hip_r[0, 2]))
    assert h.height[0, 4] == pytest.approx(hip_l[0, 2] + 0.433 * (0.52 - hip_l[0, 2]))
    assert h.rules == {
        "head": "mean of LFHD, RFHD, LBHD, RBHD",
        "trunk": "mean of C7, T10, CLAV, STRN",
        "pelvis": "mean of RASI, LASI, RPSI, LPSI",
        "right_thigh": "hip centre (Harrington 2007) + 0.433 (RKNE - hip centre)",
        "left_thigh": "hip centre (Harrington 2007) + 0.433 (LKNE - hip centre)",
        "right_leg": "RKNE + 0.606 (RANK - RKNE)",
        "left_leg": "LKNE + 0.606 (LANK - LKNE)",
    }
    assert mk.THIGH_FRACTION == 0.433 and mk.LEG_FOOT_FRACTION == 0.606  # Winter Table 4.1


def test_joint_centres_are_preferred_to_the_lateral_markers():
    pos = dict(PIG) | {"RKJC": (0.1, 0.0, 0.48), "RAJC": (0.1, 0.0, 0.07)}
    h = body_heights(_data(pos))
    assert h.height[0, 5] == pytest.approx(0.48 + 0.606 * (0.07 - 0.48))
    assert h.rules["right_leg"] == "RKJC + 0.606 (RAJC - RKJC)"
    assert h.rules["left_leg"] == "LKNE + 0.606 (LANK - LKNE)"  # no LKJC: the marker


def test_missing_markers_leave_bodies_unplaced():
    no_head = {k: v for k, v in PIG.items() if k != "RBHD"}  # one head marker missing
    h = body_heights(_data(no_head))
    assert 0 not in h.estimated and 1 in h.estimated and "head" not in h.rules
    assert np.isnan(h.height[:, 0]).all()
    no_psis = {k: v for k, v in PIG.items() if "PSI" not in k}  # nor a sacrum: no hips
    h2 = body_heights(_data(no_psis))
    assert h2.estimated == (0, 1, 5, 6)
    sacr = no_psis | {"SACR": (0.0, -0.15, 1.04)}
    h3 = body_heights(_data(sacr))
    assert h3.rules["pelvis"] == "mean of RASI, LASI, SACR"
    assert h3.height[0, 2] == pytest.approx((1.00 + 1.00 + 1.04) / 3)
    assert h3.estimated == (0, 1, 2, 3, 4, 5, 6)
    no_ankle = {k: v for k, v in PIG.items() if k != "LANK"}
    assert body_heights(_data(no_ankle)).estimated == (0, 1, 2, 3, 4, 5)
    no_knee = {k: v for k, v in PIG.items() if k != "RKNE"}
    assert body_heights(_data(no_knee)).estimated == (0, 1, 2, 4, 6)


def test_nothing_to_place_is_one_message():
    with pytest.raises(BiodynError) as err:
        body_heights(_data({"X": (0.0, 0.0, 1.0)}, src="f.c3d"))
    assert str(err.value) == (
        "f.c3d: none of walk7's bodies can be placed with the plug-in-gait marker set (it "
        "needs RASI, LASI, RPSI, LPSI, SACR, R/L KJC, R/L AJC)"
    )
    with pytest.raises(BiodynError) as err:
        body_heights(_data({"X": (0.0, 0.0, 1.0)}, src="f"), marker_set="cast")
    assert str(err.value).endswith(
        "(it needs R_IAS, L_IAS, R_IPS, L_IPS, R/L _FLE, R/L _FME, R/L _FAL, R/L _TAM)"
    )
    with pytest.raises(BiodynError) as err:
        body_heights(_data({"X": (0.0, 0.0, 1.0)}), marker_set="none")
    assert str(err.value) == (
        "marker_set must be one of plug-in-gait, cast, helen-hayes, gait2354; got 'none'"
    )


def test_an_axis_pointing_down_is_refused_with_the_flip():
    up = _data(PIG)
    down = MarkerData(up.t, up.labels, -up.positions, 100.0, "m", 2, 1.0, "f.c3d")
    with pytest.raises(BiodynError) as err:
        body_heights(down)
    gap = np.nanmean(body_heights(up).height[:, 2]) - np.nanmean(body_heights(up).height[:, 5:])
    assert str(err.value) == (
        f"f.c3d: along the vertical axis used (+Z) the pelvis lies {gap:.2f} m below the leg "
        "centres: that axis points down; state the vertical axis (-Z?) with --vertical-axis "
        "(vertical_axis=)"
    )
    neg = MarkerData(up.t, up.labels, up.positions, 100.0, "m", 2, -1.0, "g")
    with pytest.raises(BiodynError, match=r"axis used \(-Z\) .* \(\+Z\?\)"):
        body_heights(neg)
    # without legs nothing is compared: no refusal
    pelvis_only = {k: v for k, v in PIG.items() if "ASI" in k or "PSI" in k}
    flat = _data(pelvis_only)
    flipped = MarkerData(flat.t, flat.labels, -flat.positions, 100.0, "m", 2, 1.0, "h")
    assert body_heights(flipped).estimated == (2,)
    # a pelvis level with the legs is refused too (not above them)
    level = {k: (v[0], v[1], 0.3) for k, v in PIG.items()}
    with pytest.raises(BiodynError, match="below the leg centres"):
        body_heights(_data(level))


def test_cast_set_by_hand():
    pos = {
        "L_HDF": (0, 0, 1.7), "R_HDF": (0, 0, 1.7), "L_HDB": (0, 0, 1.66), "R_HDB": (0, 0, 1.66),
        "CV7": (0, 0, 1.45), "TV8": (0, 0, 1.3), "SNJ": (0, 0, 1.42), "SXS": (0, 0, 1.25),
        "R_IAS": (0.12, 0.0, 1.0), "L_IAS": (-0.12, 0.0, 1.0),
        "R_IPS": (0.04, -0.15, 1.04), "L_IPS": (-0.04, -0.15, 1.04),
        "R_FLE": (0.16, 0, 0.5), "R_FME": (0.08, 0, 0.52), "L_FLE": (-0.16, 0, 0.5),
        "L_FME": (-0.08, 0, 0.5),
        "R_FAL": (0.14, 0, 0.08), "R_TAM": (0.1, 0, 0.1), "L_FAL": (-0.14, 0, 0.09),
        "L_TAM": (-0.1, 0, 0.09),
    }  # fmt: skip
    h = body_heights(_data(pos), marker_set="cast")
    assert h.height[0, 0] == pytest.approx(1.68) and h.height[0, 1] == pytest.approx(1.355)
    assert h.height[0, 5] == pytest.approx(0.51 + 0.606 * (0.09 - 0.51))
    assert h.rules["right_leg"] == "mid R_FLE/R_FME + 0.606 (mid R_FAL/R_TAM - mid R_FLE/R_FME)"
    assert h.rules["pelvis"] == "mean of R_IAS, L_IAS, R_IPS, L_IPS"
    assert h.estimated == (0, 1, 2, 3, 4, 5, 6)
    # CAST has no sacrum fallback: without the PSIS no pelvis and no hips
    no_ips = {k: v for k, v in pos.items() if "_IPS" not in k} | {"SACR": (0, -0.15, 1.04)}
    assert body_heights(_data(no_ips), marker_set="cast").estimated == (0, 1, 5, 6)


def test_hip_centres_need_both_asis_and_a_back_marker():
    assert mk._hip_centres(_data({k: v for k, v in PIG.items() if k != "LASI"})) is None
    assert mk._hip_centres(_data({k: v for k, v in PIG.items() if "PSI" not in k})) is None
    # depth uses the mid-PSIS: moving both PSIS back moves the centres back (x = -0.24 PD)
    # (a level pelvis, PSIS at the ASIS height: x is then the lab's +y)
    level = dict(PIG) | {"RPSI": (0.04, -0.15, 1.0), "LPSI": (-0.04, -0.15, 1.0)}
    deep = dict(PIG) | {"RPSI": (0.04, -0.25, 1.0), "LPSI": (-0.04, -0.25, 1.0)}
    r0, r1 = mk._hip_centres(_data(level))[0][0], mk._hip_centres(_data(deep))[0][0]
    assert r1[1] - r0[1] == pytest.approx(-0.24 * 0.1, abs=1e-12)
    assert r0 == pytest.approx(
        [0.33 * 0.24 + 0.0073, -0.24 * 0.15 - 0.0099, 1.0 - 0.30 * 0.24 - 0.0109]
    )


def test_hip_centres_need_the_right_asis_too():
    assert mk._hip_centres(_data({k: v for k, v in PIG.items() if k != "RASI"})) is None


@pytest.mark.parametrize("missing", ["RKNE", "LANK", "RANK"])
def test_the_axis_check_runs_with_one_leg_or_no_right_thigh(missing):
    # the pelvis against whichever leg centres there are: one leg is enough to see the flip
    pos = {k: v for k, v in PIG.items() if k != missing}
    up = _data(pos)
    down = MarkerData(up.t, up.labels, -up.positions, 100.0, "m", 2, 1.0, "f")
    with pytest.raises(BiodynError, match="below the leg centres"):
        body_heights(down)


def test_hip_frame_removes_a_lateral_offset_of_the_psis():
    # the mid-PSIS 30 mm to the right of the mid-ASIS: the anterior axis is still the lab's +y
    # (its lateral part is projected out), the depth PD the full distance sqrt(0.15^2 + 0.03^2)
    d = 0.03
    pos = {
        "RASI": (0.12, 0.0, 1.0), "LASI": (-0.12, 0.0, 1.0),
        "RPSI": (0.04 + d, -0.15, 1.0), "LPSI": (-0.04 + d, -0.15, 1.0),
    }  # fmt: skip
    right, left = mk._hip_centres(_data(pos, n=3))
    pd = np.hypot(0.15, d) * 1e3
    hx, hy, hz = -0.24 * pd - 9.9, -0.30 * 240 - 10.9, 0.33 * 240 + 7.3
    want = np.array([hz, hx, hy]) * 1e-3 + np.array([0.0, 0.0, 1.0])
    assert right[0] == pytest.approx(want, abs=1e-12)
    assert left[0] == pytest.approx(want * np.array([-1.0, 1.0, 1.0]), abs=1e-12)
    assert right[2] == pytest.approx(
        want + np.array([0.0, 0.0, 0.02]), abs=1e-12
    )  # every frame alike


def _head(keys, vals, names="Frame#\tTime\tA\t\t\tB"):
    return [
        "PathFileType\t4\t(X/Y/Z)\tt.trc",
        keys,
        vals,
        names,
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2",
        "",
    ]


def test_trc_cells_are_split_on_tabs_only(tmp_path):
    # empty header cells, a marker name with a space, an unseen first marker, a trailing tab
    keys = "DataRate\t\tNumFrames\tNumMarkers\tUnits"
    vals = "50.0\t\t2\t2\tmm"
    rows = ["1\t0.0\t\t\t\t4\t5\t6", "2\t0.02\t1\t2\t3\t4\t5\t6\t"]
    path = _trc(tmp_path / "t.trc", _head(keys, vals, "Frame#\tTime\tR ASIS\t\t\tB") + rows)
    m = read_markers(path)
    assert m.labels == ("R ASIS", "B") and m.rate_hz == 50.0 and m.unit == "mm"
    assert np.isnan(m.marker("R ASIS")[0]).all()
    assert m.marker("B")[0] == pytest.approx([0.004, 0.005, 0.006])
    assert m.marker("R ASIS")[1] == pytest.approx([0.001, 0.002, 0.003])
    # a values line shorter than the keys (no Units value): the unit is missing, said so
    short = _trc(tmp_path / "s.trc", _head(keys, "50.0\t\t2\t2", "Frame#\tTime\tA\t\t\tB") + rows)
    with pytest.raises(DataFileError) as err:
        read_markers(short)
    assert str(err.value) == f"{short}: marker unit '' is not a length unit (expected mm, cm or m)"
    nounit = _trc(tmp_path / "n.trc", _head("DataRate\tNumMarkers", "50\t2") + rows)
    with pytest.raises(DataFileError) as err:
        read_markers(nounit)
    assert str(err.value) == f"{nounit}: marker unit '' is not a length unit (expected mm, cm or m)"
    # keys and values both shorter than the other line are read by position
    fewer = _trc(tmp_path / "f.trc", _head("DataRate\tNumMarkers\tUnits", "50\t2\tmm\t7") + rows)
    assert read_markers(fewer).n_frames == 2


def test_trc_text_that_is_not_utf8_is_read(tmp_path):
    path = tmp_path / "latin.trc"
    head = _head("DataRate\tNumMarkers\tUnits", "50\t2\tmm", "Frame#\tTime\tA\t\t\tB")
    lines = [*head, "1\t0.0\t1\t2\t3\t4\t5\t6"]
    raw = "\n".join(lines).replace("PathFileType\t4", "PathFileType\t4\tcaf\u00e9", 1)
    path.write_bytes(raw.encode("latin-1"))  # a byte that is not UTF-8
    assert read_markers(path).labels == ("A", "B")


def test_an_unreadable_trc_says_why(tmp_path):
    d = tmp_path / "dir.trc"
    d.mkdir()
    with pytest.raises(DataFileError) as err:
        mk._read_trc(d, None)
    assert str(err.value).startswith(f"{d}: cannot be read (")


def _fake_c3d(monkeypatch, *, labels=("A", "B"), n_markers=2, n_frames=5, rate=100.0,
              units=("mm",), screen=("+Z",), first=None):  # fmt: skip
    """A C3D file as ezc3d returns it (the reader's only input), without writing one."""
    from biodyn.io import c3d as c3d_io

    pts = np.ones((4, n_markers, n_frames))
    pts[2] = 1000.0 + np.arange(n_frames)  # Z in mm, rising 1 mm a frame
    params = {"POINT": {"LABELS": {"value": list(labels)}, "RATE": {"value": [rate]}}}
    if units is not None:
        params["POINT"]["UNITS"] = {"value": units}
    if screen is not None:
        params["POINT"]["Y_SCREEN"] = {"value": screen}
    header = {} if first is None else {"first_frame": first}
    fake = {"parameters": params, "data": {"points": pts}, "header": {"points": header}}
    monkeypatch.setattr(c3d_io, "_open", lambda p: fake)
    return "trial.c3d"


def test_c3d_reader_by_hand(monkeypatch, tmp_path):
    path = tmp_path / _fake_c3d(monkeypatch, first=None, units=None, screen="+Z")
    m = mk._read_c3d(path, None)
    assert m.source == str(path) and m.labels == ("A", "B") and m.unit == "mm"
    assert m.t == pytest.approx(np.arange(5) / 100.0)  # no first frame in the header: 0
    assert (m.vertical_axis, m.vertical_sign) == (2, 1.0)  # a plain string Y_SCREEN
    assert m.height("B") == pytest.approx(1.0 + 1e-3 * np.arange(5))
    path = tmp_path / _fake_c3d(monkeypatch, labels=("A", "B", "C"), first=10, rate=0.5)
    m = mk._read_c3d(path, None)
    assert m.labels == ("A", "B") and m.positions.shape == (5, 2, 3)  # labels beyond markers
    assert m.t[0] == pytest.approx(20.0) and m.rate_hz == 0.5  # a slow rate is a rate


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"labels": ()}, ": the file holds no marker trajectories (POINT:USED is 0)"),
        ({"n_markers": 0}, ": the file holds no marker trajectories (POINT:USED is 0)"),
        ({"rate": 0.0}, ": POINT:RATE is missing or not positive"),
        ({"rate": -100.0}, ": POINT:RATE is missing or not positive"),
        ({"rate": float("nan")}, ": POINT:RATE is missing or not positive"),
        ({"units": ("deg",)}, ": marker unit 'deg' is not a length unit (expected mm, cm or m)"),
        (
            {"screen": None},
            ": the file does not say which axis is vertical (no POINT:Y_SCREEN); state it "
            "(--vertical-axis Z, vertical_axis='Z')",
        ),
    ],
)
def test_c3d_reader_refusals(monkeypatch, tmp_path, kw, message):
    path = tmp_path / _fake_c3d(monkeypatch, **kw)
    with pytest.raises(DataFileError) as err:
        mk._read_c3d(path, None)
    assert str(err.value) == f"{path}{message}"


def test_heights_keep_the_frame_times_and_the_sets_messages():
    m = _data(PIG)
    assert body_heights(m).t is m.t
    with pytest.raises(BiodynError) as err:
        body_heights(_data({"X": (0.0, 0.0, 1.0)}, src="g"), marker_set="helen-hayes")
    assert str(err.value) == (
        "g: none of walk7's bodies can be placed with the helen-hayes marker set (it needs "
        "RASI, LASI, SACR, R/L KNE, R/L ANK)"
    )
