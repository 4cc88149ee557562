"""Force platforms checked against the foot markers (io/c3d_heels.py, issue p17-heels).

Synthetic trials (tests/io_files/c3d_heels_synth.py) put each foot on a known plate, so the
answer is known by construction; the distances are checked against their closed forms. The real
trial BTKData's ``Gait.c3d`` (copies looked for in /tmp/k21-motive-data and $BIODYN_SAMPLE_C3D;
skipped without them) is checked by a second method: the heel-height rule, which uses no centre
of pressure, must agree with the CoP rule, and with the heel heights measured by hand (LHEE 33 mm
during platform 1's contact, RHEE 28 mm during platform 2's).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest
from tests.io_files.c3d_heels_synth import OFFSETS, cop_point, write_trial

from biodyn.io.c3d import read_c3d
from biodyn.io.c3d_heels import NEAR_MM, assign_by_markers

ezc3d = pytest.importorskip("ezc3d")


def _forces(path: Path) -> tuple[list[np.ndarray], float]:
    c = ezc3d.c3d(str(path))
    a = np.asarray(c["data"]["analogs"], dtype=float)[0]
    n_pl = a.shape[0] // 6
    return [-a[6 * k + 2] for k in range(n_pl)], float(
        c["parameters"]["ANALOG"]["RATE"]["value"][0]
    )


def _nearest(foot: str, own: tuple[float, float], other_cop: np.ndarray) -> float:
    """Closed form: floor distance from a CoP point to the nearest marker of ``foot``, whose
    markers sit at the offsets from the CoP point of its own plate centred at ``own``."""
    side = 1.0 if foot == "R" else -1.0
    p = cop_point(own, foot)
    pts = [p + np.array([dx * side if mk == "ANK" else dx, dy]) for mk, (dx, dy) in OFFSETS.items()]
    return float(min(np.hypot(*(q - other_cop)) for q in pts))


@pytest.mark.parametrize("feet", ["RL", "LR", "RLR"])
def test_feet_on_known_plates_with_the_closed_form_distances(tmp_path, feet):
    p = write_trial(tmp_path / "t.c3d", feet)
    forces, rate = _forces(p)
    got = assign_by_markers(p, forces, rate)
    assert got.marker_set == "plug-in-gait" and got.why == ""
    assert got.right == [k + 1 for k, f in enumerate(feet) if f == "R"]
    assert got.left == [k + 1 for k, f in enumerate(feet) if f == "L"]
    centres = [(0.0, 600.0 * k) for k in range(len(feet))]
    for k, foot in enumerate(feet):
        pf = got.foot_of(k + 1)
        assert pf is not None and pf.rule == "centre of pressure"
        own = pf.right_mm if foot == "R" else pf.left_mm
        # the ankle, hypot(40, 30) from the CoP point; the CoP moves +-5 mm along y: +-3 mm
        assert own == pytest.approx(50.0, abs=3.0)
        # the other foot stands over the plate of its latest contact (its first before it)
        others = [i for i, f in enumerate(feet) if f != foot]
        j = max((i for i in others if i < k), default=others[0])
        other = pf.left_mm if foot == "R" else pf.right_mm
        expect = _nearest(feet[j], centres[j], cop_point(centres[k], foot))
        assert other == pytest.approx(expect, abs=5.0)


def test_platforms_named_the_wrong_way_round_are_warned_not_swapped(tmp_path):
    p = write_trial(tmp_path / "t.c3d", "RL")
    right_one = read_c3d(p, plate="2").force
    rec = read_c3d(p, plate="2", left_plate="1")
    assert len(rec.notes) == 1
    note = rec.notes[0]
    assert note.startswith("the foot markers contradict the platforms named with --plate")
    assert "platform 2 is named for the right foot, the markers put the left foot on it" in note
    assert "platform 1 is named for the left foot, the markers put the right foot on it" in note
    assert note.endswith("name the platforms --plate 1 --left-plate 2")
    # the measures of platform 1 against their closed forms (50 +- 3: the CoP wobble)
    mine = re.search(
        r"right foot on it \(the right foot's markers (\d+) mm [^,]*, the left's (\d+)", note
    )
    assert mine is not None
    assert float(mine[1]) == pytest.approx(50.0, abs=3.0)
    far = _nearest("L", (0.0, 600.0), cop_point((0.0, 0.0), "R"))
    assert float(mine[2]) == pytest.approx(far, abs=5.0)
    np.testing.assert_array_equal(rec.force, right_one)  # what the user named is read
    # named the right way: no warning
    assert read_c3d(p, plate="1", left_plate="2").notes == ()


def test_a_single_wrong_plate_gets_the_generic_fix(tmp_path):
    p = write_trial(tmp_path / "t.c3d", "RR")  # the right foot on both plates
    rec = read_c3d(p, left_plate="2")
    assert len(rec.notes) == 1
    assert "platform 2 is named for the left foot, the markers put the right foot" in rec.notes[0]
    assert rec.notes[0].endswith("--plate N --left-plate M")


def test_no_foot_markers_no_check_no_warning(tmp_path):
    p = write_trial(tmp_path / "t.c3d", "RL", with_feet=False)
    forces, rate = _forces(p)
    got = assign_by_markers(p, forces, rate)
    assert got.plates == () and "no foot markers" in got.why
    assert read_c3d(p, plate="2", left_plate="1").notes == ()


def test_plates_side_by_side_are_assigned_by_the_markers(tmp_path):
    # two plates across the walkway (as on Gait.c3d): the CoP rule cannot say
    p = write_trial(tmp_path / "t.c3d", "LR", [(200.0, 0.0), (-200.0, 0.0)])
    rec = read_c3d(p)
    how = [c for c in rec.conversions if "from the foot markers" in c]
    assert len(how) == 1 and "right 2, left 1 (--plate" in how[0]
    assert "the centre of pressure cannot say" in how[0]
    assert rec.notes == ()
    f1, f2 = _forces(p)[0]
    np.testing.assert_allclose(rec.force, f2, atol=1e-9)
    np.testing.assert_allclose(rec.force_left, f1, atol=1e-9)


def test_events_are_checked_against_the_markers(tmp_path):
    p = write_trial(tmp_path / "t.c3d", "RLR", events="LRL")
    rec = read_c3d(p)
    warn = [n for n in rec.notes if n.startswith("the foot markers contradict the platforms")]
    assert len(warn) == 1 and "the file's events name" in warn[0]
    assert "platform 1 is named for the left foot, the markers put the right foot" in warn[0]
    assert warn[0].endswith("--plate 1,3 --left-plate 2")
    ok = write_trial(tmp_path / "ok.c3d", "RLR", events="RLR")
    assert read_c3d(ok).notes == ()


def test_marker_gaps(tmp_path):
    # the right ankle unseen for part of its stance: the heel and toe still tell
    p = write_trial(tmp_path / "t.c3d", "RL", gaps={"RANK": (0.3, 0.5)})
    forces, rate = _forces(p)
    assert assign_by_markers(p, forces, rate).right == [1]
    # the right foot unseen during all of platform 1's contact: no answer for that plate
    gone = {m: (0.15, 0.9) for m in ("RHEE", "RTOE", "RANK")}
    p = write_trial(tmp_path / "g.c3d", "RL", gaps=gone)
    got = assign_by_markers(p, *_forces(p))
    one = got.foot_of(1)
    assert one is not None and one.foot is None and np.isnan(one.right_mm)
    assert one.why == "the right foot's markers were not seen during its contact"
    assert got.left == [2]
    rec = read_c3d(p, plate="2", left_plate="1")  # platform 2 is still checked
    assert len(rec.notes) == 1 and "platform 1" not in rec.notes[0]


def test_cast_names(tmp_path):
    p = write_trial(tmp_path / "t.c3d", "LR", names="cast")
    got = assign_by_markers(p, *_forces(p))
    assert got.marker_set == "cast" and (got.right, got.left) == ([2], [1])


def test_heel_rule_without_moments(tmp_path):
    # no moment channels: ezc3d's CoP is the plate's origin and does not move
    p = write_trial(tmp_path / "t.c3d", "RL", moments=False)
    got = assign_by_markers(p, *_forces(p))
    assert (got.right, got.left) == ([1], [2])
    one = got.foot_of(1)
    assert one is not None and one.rule == "heel height"
    assert one.right_mm == pytest.approx(40.0, abs=1e-6)  # the standing heel, by construction
    assert one.left_mm > 100.0  # the other is 120 mm high but for the frames it lands


def _gait() -> Path | None:
    for d in ("/tmp/k21-motive-data", os.environ.get("BIODYN_SAMPLE_C3D", "")):
        if d and (Path(d) / "Gait.c3d").is_file():
            return Path(d) / "Gait.c3d"
    return None


@pytest.mark.skipif(_gait() is None, reason="BTKData's Gait.c3d not found")
def test_gait_c3d_right_foot_on_platform_2():
    from biodyn.io import c3d as c3d_io
    from biodyn.io.c3d_heels import feet_on_plates

    path = _gait()
    assert path is not None
    rec = read_c3d(path, plate="1", left_plate="2")
    assert len(rec.notes) == 1 and rec.notes[0].endswith("--plate 2 --left-plate 1")
    auto = read_c3d(path)
    assert any("from the foot markers" in c and "right 2, left 1" in c for c in auto.conversions)
    np.testing.assert_array_equal(auto.force, read_c3d(path, plate="2").force)
    # second method: the heel heights alone (no centre of pressure)
    c = c3d_io._open(path)
    plates, _, units = c3d_io._platforms(path, c)
    an = np.asarray(c["data"]["analogs"], dtype=float)[0]
    forces = [c3d_io._plate_force(path, c, pl, an, units, None, [], []) for pl in plates]
    cop_answer = assign_by_markers(path, forces, 1000.0)
    assert (cop_answer.right, cop_answer.left) == ([2], [1])
    one = cop_answer.foot_of(1)
    assert one is not None and one.left_mm < NEAR_MM < one.right_mm - NEAR_MM
    labels = [s.strip() for s in c["parameters"]["POINT"]["LABELS"]["value"]]
    pts = np.asarray(c["data"]["points"], dtype=float)
    feet = {
        side: pts[:3, [labels.index(s[0].upper() + m) for m in names]].transpose(2, 1, 0)
        for side, names, s in (("right", ("HEE", "TOE"), "r"), ("left", ("HEE", "TOE"), "l"))
    }
    corners = np.asarray(c["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"], dtype=float)
    heel = feet_on_plates(forces, 1000.0, feet, corners, None)
    assert [x.foot for x in heel] == ["left", "right"]
    assert heel[0].rule == "heel height"
    # measured by hand: the standing heel 30-50 mm above the plate, the other about 115 mm
    assert 20.0 < heel[0].left_mm < 60.0 and heel[0].right_mm > 100.0
    assert 20.0 < heel[1].right_mm < 60.0 and heel[1].left_mm > 100.0


def test_the_centre_of_pressure_checked_against_the_markers(tmp_path):
    # the markers' sides swapped (R <-> L labels): the CoP puts the right foot on plate 1,
    # the markers the left; the CoP's assignment is used, with a warning
    p = write_trial(tmp_path / "t.c3d", "RL")
    c = ezc3d.c3d(str(p))
    labels = c["parameters"]["POINT"]["LABELS"]["value"]
    c["parameters"]["POINT"]["LABELS"]["value"] = [
        {"R": "L", "L": "R"}[s[0]] + s[1:] for s in labels
    ]
    del c["data"]["meta_points"]
    q = tmp_path / "swapped.c3d"
    c.write(str(q))
    rec = read_c3d(q)
    assert any("right 1, left 2 (--plate" in x for x in rec.conversions)
    assert len(rec.notes) == 1
    assert rec.notes[0].startswith(
        "the foot markers contradict the platforms the centre of pressure assigns: platform 1 "
        "is assigned to the right foot, the markers put the left foot on it"
    )
    assert rec.notes[0].endswith("--plate 2 --left-plate 1")
    assert read_c3d(p).notes == ()  # the unswapped trial: the two rules agree
