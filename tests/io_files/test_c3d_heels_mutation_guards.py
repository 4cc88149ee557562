"""Fast guards of io/c3d_heels.py on arrays (no file) and small files: the documented margins at
their boundaries, the floor geometry, the frame matching, the fallbacks (docs/records.md,
"Platforms checked against the foot markers", is the source of every rule checked here).

Layout of :func:`_arrays`: analog rate 200 Hz, markers at 100 Hz (two samples a frame); plate k
(400 x 600 mm) centred at (0, 600 k) in a Z-up lab, one 600 N half-sine contact on it over
samples [100 + 300 k, 200 + 300 k); its CoP at ``cop[k]`` (+-2 mm along y, a 20-sample period). A foot stands over
the CoP point of its plate only during its own contact's frames and is far away (y = -3000)
otherwise, so a contact matched to the wrong frames finds nobody near.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from tests.io_files.c3d_heels_synth import write_trial

from biodyn.io import c3d_heels as h

ROOT = Path(__file__).resolve().parents[2]
RATE = 200.0


def _arrays(
    feet: str,
    *,
    near: tuple[float, float] = (0.0, 0.0),
    wobble: float = 2.0,
    heel: tuple[float, float] = (40.0, 120.0),
    up_sign: float = 1.0,
    shift: tuple[float, float] = (0.0, 0.0),
) -> tuple[list[np.ndarray], dict[str, np.ndarray], np.ndarray, list[np.ndarray]]:
    """Forces, feet (frames, 3 markers, 3), corners and CoPs; the standing foot's markers all
    sit ``near[0]`` mm from the CoP point (in x), the other's ``near[1]`` mm (its heel
    ``heel[1]`` high, the standing one's ``heel[0]``); ``shift`` moves the feet in the floor."""
    n_pl = len(feet)
    n = 300 * n_pl + 200
    frames = n // 2
    forces, cops = [], []
    corners = np.zeros((3, 4, n_pl))
    pos = {s: np.full((frames, 3, 3), np.nan) for s in ("right", "left")}
    for side in pos:
        pos[side][:, :, 1] = -3000.0
        pos[side][:, :, 0] = 0.0
        pos[side][:, :, 2] = up_sign * heel[1]
    for k, foot in enumerate(feet):
        a, b = 100 + 300 * k, 200 + 300 * k
        f = np.zeros(n)
        f[a:b] = 600.0 * np.sin(np.pi * (np.arange(b - a) + 0.5) / (b - a))
        forces.append(f)
        centre = np.array([0.0, 600.0 * k])
        cop = np.zeros((3, n))
        cop[0] = centre[0]
        cop[1] = centre[1] + wobble * np.sin(2 * np.pi * np.arange(n) / 20.0)
        cops.append(cop)
        corners[0, :, k] = centre[0] + np.array([1, -1, -1, 1]) * 200.0
        corners[1, :, k] = centre[1] + np.array([1, 1, -1, -1]) * 300.0
        me = "right" if foot == "R" else "left"
        other = "left" if me == "right" else "right"
        fr = slice(a // 2, b // 2)
        for side, d, z in ((me, near[0], heel[0]), (other, near[1], heel[1])):
            pos[side][fr, :, 0] = centre[0] + d + shift[0]
            pos[side][fr, :, 1] = centre[1] + shift[1]
            pos[side][fr, :, 2] = up_sign * z
    return forces, pos, corners, cops


def test_standing_foot_and_distances_on_arrays():
    forces, feet, corners, cops = _arrays("RL", near=(10.0, 200.0))
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)
    assert [x.foot for x in got] == ["right", "left"]
    assert [x.platform for x in got] == [1, 2]
    # every marker of the standing foot 10 mm from the CoP in x, the CoP +-2 mm along y
    assert got[0].right_mm == pytest.approx(10.0, abs=2.0 * 2.0 / 10.0 + 0.01)
    assert got[0].left_mm == pytest.approx(200.0, abs=0.02)
    assert got[1].left_mm == pytest.approx(10.0, abs=0.21) and got[1].why == ""
    assert got[0].rule == "centre of pressure"


@pytest.mark.parametrize(("far", "foot"), [(60.0, "right"), (59.5, None)])
def test_the_50_mm_margin_at_its_boundary(far, foot):
    # docs: "the foot nearer by at least 50 mm stands on the plate"
    forces, feet, corners, cops = _arrays("R", near=(10.0, far), wobble=0.0)
    cops[0][0, 150:] += 2.0  # the CoP moves (2 mm) only after mid-stance: distances exact
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)[0]
    assert got.foot == foot and got.rule == "centre of pressure"
    if foot is None:
        assert got.why == "both feet are within 50 mm of each other"


def test_the_left_foot_nearer_and_a_cop_that_does_not_move():
    forces, feet, corners, cops = _arrays("L", near=(5.0, 300.0))
    assert h.feet_on_plates(forces, RATE, feet, corners, cops)[0].foot == "left"
    # a CoP still to within 1 mm is no CoP: the heel rule decides (heels 40 and 120 mm)
    for move, rule in ((0.9, "heel height"), (1.2, "centre of pressure")):
        still = [c.copy() for c in cops]
        still[0][1] = 600.0 * 0 + np.where(np.arange(still[0].shape[1]) < 150, 0.0, move)
        got = h.feet_on_plates(forces, RATE, feet, corners, still)[0]
        assert got.rule == rule and got.foot == "left"
    got = h.feet_on_plates(forces, RATE, feet, corners, None)[0]
    assert got.rule == "heel height"
    assert (got.left_mm, got.right_mm) == (pytest.approx(40.0), pytest.approx(120.0))


@pytest.mark.parametrize(("other", "foot"), [(70.0, "right"), (69.5, None)])
def test_the_30_mm_heel_margin_at_its_boundary(other, foot):
    # docs: "the foot whose heel marker is lower by at least 30 mm"
    forces, feet, corners, _ = _arrays("R", heel=(40.0, other))
    got = h.feet_on_plates(forces, RATE, feet, corners, None)[0]
    assert got.foot == foot
    if foot is None:
        assert got.why == "both feet are within 30 mm of each other"


def test_heel_rule_with_the_vertical_axis_pointing_down():
    # markers below the plates (a lab whose Z points down): up is the markers' side
    forces, feet, corners, _ = _arrays("RL", heel=(40.0, 120.0), up_sign=-1.0)
    got = h.feet_on_plates(forces, RATE, feet, corners, None)
    assert [x.foot for x in got] == ["right", "left"]
    assert got[0].right_mm == pytest.approx(40.0) and got[0].left_mm == pytest.approx(120.0)


def test_heel_rule_in_a_y_up_lab_and_the_plate_level():
    forces, feet, corners, _ = _arrays("R", heel=(40.0, 120.0))
    # rotate the lab: (x, y, z) -> (x, z + 500, y): Y up, the plate's surface at y = 500
    feet = {s: v[..., [0, 2, 1]] + np.array([0.0, 500.0, 0.0]) for s, v in feet.items()}
    corners = corners[[0, 2, 1]] + np.array([0.0, 500.0, 0.0])[:, None, None]
    got = h.feet_on_plates(forces, RATE, feet, corners, None)[0]
    assert got.foot == "right" and got.right_mm == pytest.approx(40.0)


def test_the_lower_heel_must_be_inside_the_plate():
    forces, feet, corners, _ = _arrays("R", heel=(40.0, 120.0), shift=(250.0, 0.0))
    got = h.feet_on_plates(forces, RATE, feet, corners, None)[0]  # x = 250 > 200: outside
    assert got.foot is None
    assert got.why == "the lower heel (right) is not inside the platform's corners"
    forces, feet, corners, _ = _arrays("R", heel=(40.0, 120.0), shift=(150.0, -250.0))
    assert h.feet_on_plates(forces, RATE, feet, corners, None)[0].foot == "right"


def test_the_heel_inside_for_most_of_mid_stance():
    forces, feet, corners, _ = _arrays("R", heel=(40.0, 120.0))
    mid_frames = np.arange(58, 92)  # force above half its peak: samples 117-183
    right = feet["right"]
    right[mid_frames[:20], :, 0] = 300.0  # outside for 20 of the ~34 mid-stance frames
    assert h.feet_on_plates(forces, RATE, feet, corners, None)[0].foot is None
    right[mid_frames[:20], :, 0] = 0.0
    right[mid_frames[:12], :, 0] = 300.0  # outside for 12 of the 34 mid-stance frames
    assert h.feet_on_plates(forces, RATE, feet, corners, None)[0].foot == "right"


def test_a_foot_not_seen_and_gaps():
    forces, feet, corners, cops = _arrays("R", near=(10.0, 200.0))
    feet["left"][:] = np.nan
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)[0]
    assert got.foot is None and np.isnan(got.left_mm)
    assert got.why == "the left foot's markers were not seen during its contact"
    assert (got.platform, got.rule) == (1, "centre of pressure")
    forces, feet, corners, cops = _arrays("R", near=(10.0, 200.0))
    feet["right"][:] = np.nan
    got = h.feet_on_plates(forces, RATE, feet, corners, None)[0]
    assert got.why == "the right foot's markers were not seen during its contact"
    # one marker of each foot missing, and the CoP missing for half the samples: still told
    forces, feet, corners, cops = _arrays("R", near=(10.0, 200.0))
    feet["right"][:, 0] = np.nan
    feet["left"][:, 1] = np.nan
    cops[0][:, :150] = np.nan
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)[0]
    assert got.foot == "right" and got.right_mm == pytest.approx(10.0, abs=0.5)


def test_a_platform_stepped_on_by_both_feet():
    forces, feet, corners, cops = _arrays("RL", near=(10.0, 200.0))
    # one plate carrying both contacts (plate 2's force and CoP moved onto plate 1)
    both = [forces[0] + forces[1]]
    cop = cops[0].copy()
    cop[:, 300:] = cops[0][:, 300:] + np.array([[0.0], [0.0], [0.0]])
    for s in feet:  # the left foot now stands on plate 1 during the second contact
        feet[s][150:250, :, 1] -= 600.0
    got = h.feet_on_plates(both, RATE, feet, corners[:, :, :1], [cop])
    assert len(got) == 1 and got[0].foot is None
    assert got[0].why == "its contacts are of different feet (or some cannot say)"
    assert got[0].right_mm == pytest.approx(10.0, abs=0.5)  # the first contact's measures
    assert got[0].left_mm == pytest.approx(200.0, abs=0.5)
    assert (got[0].platform, got[0].rule) == (1, "centre of pressure")
    same = h.feet_on_plates([forces[0] + forces[0][::-1]], RATE, feet, corners[:, :, :1], [cop])
    assert same[0].foot is None  # the second contact is at the end: nobody there


def test_unloaded_and_short_contacts_are_not_judged():
    forces, feet, corners, cops = _arrays("RL", near=(10.0, 200.0))
    forces[1] = np.minimum(forces[1], 50.0)  # never above 50 N
    assert [x.platform for x in h.feet_on_plates(forces, RATE, feet, corners, cops)] == [1]
    forces[1] = np.zeros_like(forces[1])
    forces[1][700:719] = 600.0  # 95 ms above 50 N
    assert len(h.feet_on_plates(forces, RATE, feet, corners, cops)) == 1


def test_the_frame_of_each_sample():
    # four analog samples a frame: the feet are where they stand in those frames only
    forces, feet, corners, cops = _arrays("RL", near=(10.0, 200.0))
    wide = {s: np.repeat(v, 2, axis=0)[: v.shape[0]] for s, v in feet.items()}
    assert [x.foot for x in h.feet_on_plates(forces, RATE, feet, corners, cops)] == [
        "right",
        "left",
    ]
    assert [x.foot for x in h.feet_on_plates(forces, RATE, wide, corners, cops)] != [
        "right",
        "left",
    ]
    # a force record one sample longer than twice the frames: the last frame is used
    f2 = [np.concatenate([f, [0.0]]) for f in forces]
    c2 = [np.concatenate([c, c[:, -1:]], axis=1) for c in cops]
    assert [x.foot for x in h.feet_on_plates(f2, RATE, feet, corners, c2)] == ["right", "left"]
    late = [np.roll(f, f.size - 200) for f in forces[:1]]  # a contact to the last sample
    got = h.feet_on_plates(late, RATE, feet, corners[:, :, :1], None)
    assert len(got) == 1


def test_messages_and_lists():
    a = h.PlateFoot(2, "left", 413.4, 35.2, "centre of pressure")
    assert a.measures() == (
        "the right foot's markers 413 mm from the centre of pressure, the left's 35 mm"
    )
    assert a.describe() == (
        "platform 2: left (the right foot's markers 413 mm from the centre of pressure, the "
        "left's 35 mm)"
    )
    b = h.PlateFoot(1, None, 40.0, 120.0, "heel height", "x")
    assert (
        b.describe()
        == "platform 1: cannot say (the right foot's heel 40 mm high, the left's 120 mm)"
    )
    feet = h.MarkerFeet((a, b, h.PlateFoot(3, "right", 1.0, 90.0, "heel height")), "cast")
    assert (feet.right, feet.left) == ([3], [2])
    assert feet.foot_of(1) is b and feet.foot_of(4) is None
    assert feet.why == "" and h.MarkerFeet(()).marker_set == ""


def test_marker_sets_are_the_documented_names():
    text = (ROOT / "docs" / "records.md").read_text()
    block = text[text.index("## Platforms checked against the foot markers") :]
    block = block[: block.index("- **contact**")]
    for name, sides in h.FOOT_MARKERS.items():
        for side, labels in sides.items():
            assert len(labels) >= 3 and labels[0][-3:] in ("HEE", "FCC")
            for lab in labels:
                shown = lab if side == "right" or "_" not in lab else None
                if shown:
                    assert f"`{shown}`" in block, (name, lab)
                else:  # the CAST left names are documented as `L_...`
                    assert "`L_...`" in block and lab.replace("L_", "R_") in sides["right"]
    assert h._foot_set(["rhee ", " LHEE", "R_FCC", "L_FCC"]) == "plug-in-gait"
    assert h._foot_set(["R_FCC", "l_fcc"]) == "cast"
    assert h._foot_set(["RHEE", "L_FCC"]) == ""
    assert h._foot_set([]) == ""


def test_inside_either_winding():
    square = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    pts = np.array([[0.0, 0.0], [0.9, -0.9], [1.1, 0.0], [0.0, -1.2], [1.0, 0.0]])
    expect = [True, True, False, False, True]
    assert h._inside(square, pts).tolist() == expect
    assert h._inside(square[::-1], pts).tolist() == expect
    # against the closed forms: |x|, |y| <= 1 for the square, |x| + |y| <= 1 for the diamond
    rng = np.random.default_rng(7)
    many = rng.uniform(-1.5, 1.5, (400, 2))
    inside = (np.abs(many) <= 1.0).all(axis=1)
    assert np.array_equal(h._inside(square, many), inside)
    diamond = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    assert np.array_equal(h._inside(diamond, many), np.abs(many).sum(axis=1) <= 1.0)


def test_mean_seen():
    assert h._mean_seen(np.array([1.0, np.nan, 3.0])) == 2.0
    assert np.isnan(h._mean_seen(np.array([np.nan])))


def test_file_fallbacks(tmp_path):
    ezc3d = pytest.importorskip("ezc3d")
    p = write_trial(tmp_path / "t.c3d", "RL")
    c = ezc3d.c3d(str(p))
    a = np.asarray(c["data"]["analogs"], dtype=float)[0]
    forces = [-a[2], -a[8]]
    # ezc3d cannot compute the CoP (type 4 without its CAL_MATRIX): the heel rule alone
    c = ezc3d.c3d(str(p))
    c["parameters"]["FORCE_PLATFORM"]["TYPE"]["value"] = [4, 4]
    four = tmp_path / "four.c3d"
    c.write(str(four))
    got = h.assign_by_markers(four, forces, 1000.0)
    assert (got.right, got.left) == ([1], [2]) and got.plates[0].rule == "heel height"
    # a length unit of metres: the CoP and markers scaled alike, the distances in mm
    c = ezc3d.c3d(str(p))
    c["parameters"]["POINT"]["UNITS"]["value"] = ["m"]
    c["data"]["points"][:3] /= 1000.0
    c["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"] = (
        np.asarray(c["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"]) / 1000.0
    )
    c["data"]["analogs"][0, [3, 4, 9, 10]] /= 1000.0  # the moments in N m
    del c["data"]["meta_points"]
    m = tmp_path / "m.c3d"
    c.write(str(m))
    mm = h.assign_by_markers(p, forces, 1000.0).plates[0]
    got_m = h.assign_by_markers(m, forces, 1000.0)
    assert (got_m.right, got_m.left) == ([1], [2])
    assert got_m.plates[0].right_mm == pytest.approx(mm.right_mm, rel=1e-6)
    # more platforms than corners
    three = h.assign_by_markers(p, [*forces, forces[0]], 1000.0)
    assert three.plates == () and three.why == "the platforms' corners are missing"
    assert three.marker_set == "plug-in-gait"


def test_no_corners_parameter(tmp_path):
    ezc3d = pytest.importorskip("ezc3d")
    p = write_trial(tmp_path / "t.c3d", "RL")
    c = ezc3d.c3d(str(p))
    a = np.asarray(c["data"]["analogs"], dtype=float)[0]
    c["parameters"]["FORCE_PLATFORM"].pop("CORNERS")
    q = tmp_path / "nc.c3d"
    c.write(str(q))
    got = h.assign_by_markers(q, [-a[2], -a[8]], 1000.0)
    assert got.why == "the platforms' corners are missing" and got.plates == ()
    text = re.sub(r"\s+", " ", h.assign_by_markers.__doc__ or "")
    assert "why the markers cannot say" in text


def test_the_fields_of_an_answer_that_cannot_say():
    forces, feet, corners, cops = _arrays("R", near=(10.0, 59.5), wobble=0.0)
    cops[0][0, 150:] += 2.0
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)[0]
    assert (got.platform, got.foot, got.rule) == (1, None, "centre of pressure")
    assert got.right_mm == pytest.approx(10.0, abs=2.0) and got.left_mm == pytest.approx(
        59.5, abs=2.0
    )
    forces, feet, corners, _ = _arrays("RL", heel=(40.0, 120.0), shift=(250.0, 0.0))
    got = h.feet_on_plates(forces, RATE, feet, corners, None)[1]
    assert (got.platform, got.foot, got.rule) == (2, None, "heel height")
    assert (got.right_mm, got.left_mm) == (pytest.approx(120.0), pytest.approx(40.0))


def test_a_cop_still_away_from_the_origin_and_the_1_mm_boundary():
    # docs: a CoP that moves less than 1 mm over mid-stance is no CoP (plate 2, at y = 600)
    forces, feet, corners, cops = _arrays("RL", near=(5.0, 300.0))
    for move, rule in ((0.0, "heel height"), (0.99, "heel height"), (1.0, "centre of pressure")):
        still = [c.copy() for c in cops]
        still[1][1] = 600.0 + np.where(np.arange(still[1].shape[1]) < 450, 0.0, move)
        still[1][0] = 0.0
        got = h.feet_on_plates(forces, RATE, feet, corners, still)[1]
        assert got.rule == rule and got.foot == "left", move


def test_the_distance_is_a_mean_over_mid_stance():
    # the standing foot drifts from 10 to 30 mm off the CoP over the contact's frames
    forces, feet, corners, cops = _arrays("R", near=(10.0, 300.0), wobble=0.0)
    cops[0][0, 150:] += 0.0
    cops[0][1, 150:] += 1.0
    frames = np.arange(50, 100)
    feet["right"][frames, :, 0] += np.linspace(0.0, 20.0, frames.size)[:, None]
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)[0]
    # mid-stance frames 58-91, nearly symmetric about 74.5: the mean drift is 20 mm
    assert got.right_mm == pytest.approx(20.0, abs=0.7)


def test_one_sample_a_frame_and_exactly_half_inside():
    forces, feet, corners, _ = _arrays("R", heel=(40.0, 120.0))
    per_sample = {s: np.repeat(v, 2, axis=0) for s, v in feet.items()}  # one sample a frame
    assert h.feet_on_plates(forces, RATE, per_sample, corners, None)[0].foot == "right"
    mid = np.nonzero(forces[0] > 0.5 * forces[0].max())[0]
    assert mid.size == 66  # samples 117-182
    right = per_sample["right"]
    right[mid[:33], :, 0] = 300.0  # 33 of 66 outside: not "most" inside
    assert h.feet_on_plates(forces, RATE, per_sample, corners, None)[0].foot is None
    right[mid[32], :, 0] = 0.0  # 32 of 66 outside
    assert h.feet_on_plates(forces, RATE, per_sample, corners, None)[0].foot == "right"


def test_a_contact_of_exactly_0_1_s_and_an_unloaded_first_plate():
    forces, feet, corners, cops = _arrays("RL", near=(10.0, 200.0))
    forces[1] = np.zeros_like(forces[1])
    forces[1][700:720] = 600.0  # 100 ms above 50 N: a contact
    assert [x.platform for x in h.feet_on_plates(forces, RATE, feet, corners, cops)] == [1, 2]
    forces, feet, corners, cops = _arrays("RL", near=(10.0, 200.0))
    forces[0] = np.zeros_like(forces[0])
    got = h.feet_on_plates(forces, RATE, feet, corners, cops)
    assert [(x.platform, x.foot) for x in got] == [(2, "left")]


def test_a_contact_to_the_last_sample_of_a_longer_record():
    # 2 n + 1 samples for n frames: the last sample falls in frame n, read as frame n - 1
    forces, feet, corners, cops = _arrays("R", near=(10.0, 200.0))
    n = forces[0].size
    f = np.zeros(n + 1)
    f[n + 1 - 100 :] = 600.0 * np.sin(np.pi * (np.arange(100) + 0.5) / 200)  # rising to the end
    for s in feet:
        feet[s][-60:] = feet[s][75]  # the feet where they stood at mid-stance
    cop = np.concatenate([cops[0], cops[0][:, -1:]], axis=1)
    cop[:, -100:] = cops[0][:, 150:151] + np.array([[0.0], [2.0], [0.0]]) * np.sin(
        np.arange(100) / 3.0
    )
    got = h.feet_on_plates([f], RATE, feet, corners, [cop])
    assert got[0].foot == "right"


def test_no_foot_markers_message(tmp_path):
    pytest.importorskip("ezc3d")
    p = write_trial(tmp_path / "t.c3d", "RL", with_feet=False)
    got = h.assign_by_markers(p, [np.zeros(10), np.zeros(10)], 1000.0)
    assert got.marker_set == ""
    assert got.why == "the file has no foot markers (RHEE/LHEE or R_FCC/L_FCC)"


def test_metres_with_the_heel_rule(tmp_path):
    ezc3d = pytest.importorskip("ezc3d")
    p = write_trial(tmp_path / "t.c3d", "RL")
    c = ezc3d.c3d(str(p))
    a = np.asarray(c["data"]["analogs"], dtype=float)[0]
    forces = [-a[2], -a[8]]
    c["parameters"]["POINT"]["UNITS"]["value"] = ["m"]
    c["data"]["points"][:3] /= 1000.0
    c["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"] = (
        np.asarray(c["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"]) / 1000.0
    )
    c["parameters"]["FORCE_PLATFORM"]["TYPE"]["value"] = [4, 4]  # no CoP: the heel rule
    del c["data"]["meta_points"]
    m = tmp_path / "m.c3d"
    c.write(str(m))
    got = h.assign_by_markers(m, forces, 1000.0)
    assert (got.right, got.left) == ([1], [2])
    one = got.foot_of(1)
    assert one is not None and one.rule == "heel height"
    assert one.right_mm == pytest.approx(40.0, abs=1e-6)  # 0.040 m, read in mm


def test_corners_of_the_wrong_size(tmp_path):
    ezc3d = pytest.importorskip("ezc3d")
    p = write_trial(tmp_path / "t.c3d", "R")
    c = ezc3d.c3d(str(p))
    a = np.asarray(c["data"]["analogs"], dtype=float)[0]
    c["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"] = np.zeros(10)  # not 3 x 4 x n
    del c["data"]["meta_points"]
    q = tmp_path / "bad.c3d"
    c.write(str(q))
    got = h.assign_by_markers(q, [-a[2]], 1000.0)
    assert got.plates == () and got.why == "the platforms' corners are missing"
