"""The body mass of a one-step trial (one contact of each foot, each on its own plate; issue 17).

Closed-form records (``records_synth``): each contact is the double hump whose impulse is
``M g T / 2`` (``T`` the stride), so a trial whose two contacts are wholly on the plates implies
exactly ``M`` (:data:`records_synth.MASS_KG`) although the trailing foot before the first
recorded heel strike and the leading foot after the last toe off stand on the floor, off the
plates: the estimator takes each foot's mean over its own stride from its heel strike, not the
plates' total over the window (whose mean would read ``T / (step + stance)`` of the mass, 11 %
low here: the hypothesis the brief names is the naive estimator's bias, not this one's).

What does bias the real one-step trials (docs/records.md, "One-step trials") is a foot partly off
its plate: ``PiG_Motion-FlatFoot-Hole.c3d``'s right heel marker stays 190 mm outside its plate
through the stance, and that contact carries 40 % less impulse than the other. A plate can miss
part of a foot's load but never add to it, so when the two contacts differ by more than
``STEP_IMPULSE_MISMATCH`` the larger one stands for both feet (closed form: ``M`` again), with a
warning; a smaller difference is read as gait and both contacts count.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from tests.walking import records_synth as rs

from biodyn.io.grf import GroundForceRecord
from biodyn.walking import strides as st
from biodyn.walking.record_events import record_strides
from biodyn.walking.strides import STEP_IMPULSE_MISMATCH, windows_body_mass

STEP_S = rs.STRIDE_S / 2
#: the force below the 50 N heel-strike threshold before each heel strike is outside the
#: windows: about 50 N x 8-14 ms / 2 a contact against 709 N s, under 0.1 % of the mass
REL = 1e-3
#: a partial contact's onset falls otherwise between the 500 Hz samples than a whole one's:
#: up to one sample (2 ms) of the measured step, 0.2 % of the ~1 s period, on top of REL
REL_PARTIAL = REL + 1 / (rs.RATE_HZ * rs.STRIDE_S)


def _onset(scale: float) -> float:
    """When (s after touchdown) a contact whose plate reads ``scale`` of it rises through
    50 N: the root of the closed-form hump."""
    hump = lambda u: scale * rs.W * (rs.A * np.sin(np.pi * u) + rs.B * np.sin(3 * np.pi * u))  # noqa: E731
    return rs.STANCE_S * brentq(lambda u: hump(u) - 50.0, 0.0, 0.25)


def _period(scale_first: float, step: float = STEP_S) -> float:
    """Twice the step the plates show: the partial first contact is found later."""
    return 2 * (step - (_onset(scale_first) - _onset(1.0)))


def _one_step(
    scale_first: float = 1.0, step: float = STEP_S, left_first: bool = False
) -> GroundForceRecord:
    """One contact of each foot: the first at 0.3 s, the second ``step`` later; the first
    foot's plate reads ``scale_first`` of its load (the rest on the floor beside the plate)."""
    t = np.arange(int(1.9 * rs.RATE_HZ)) / rs.RATE_HZ
    first = scale_first * rs._foot(t, np.array([0.3]))
    second = rs._foot(t, np.array([0.3 + step]))
    if left_first:
        return GroundForceRecord(t, second, "", first)
    return GroundForceRecord(t, first, "", second)


def _mass(rec: GroundForceRecord, notes: list[str] | None = None) -> float:
    s = record_strides(rec, 50.0, None, None, "events")
    assert [w.kind for w in s.selected] == ["step"]
    return windows_body_mass(s.t, s.f, s.selected, s.fl, notes=notes)


def test_whole_contacts_imply_the_mass_despite_the_feet_off_the_plates():
    notes: list[str] = []
    assert _mass(_one_step(), notes) == pytest.approx(rs.MASS_KG, rel=REL)
    assert notes == []


def test_a_foot_partly_off_its_plate_biased_the_mass_and_now_does_not(monkeypatch):
    rec = _one_step(scale_first=0.55)  # 45 % of the right foot's load on the floor
    stride = rs.STRIDE_S / _period(0.55)  # the partial contact's later onset: about +1.3 %
    # the rule before: both contacts count, (1 + 0.55) / 2 of the mass (22.5 % low, the size
    # of the real trials' bias)
    monkeypatch.setattr(st, "STEP_IMPULSE_MISMATCH", 1.0)
    assert _mass(rec) == pytest.approx(0.775 * rs.MASS_KG * stride, rel=REL_PARTIAL)
    monkeypatch.undo()
    notes: list[str] = []
    assert _mass(rec, notes) == pytest.approx(rs.MASS_KG * stride, rel=REL_PARTIAL)
    (note,) = notes
    assert "the right foot's contact carries 45 % less vertical impulse" in note
    assert "partly off its plate" in note and "--body-mass" in note
    assert "both contacts: 56.1 kg" in note  # 0.775 of the mass, the +1.3 % above


def test_a_difference_within_gait_keeps_both_contacts():
    # 25 % less on one plate is within what one step of gait shows (up to 30 %): both count
    scale = 0.75
    assert 1 - scale < STEP_IMPULSE_MISMATCH
    notes: list[str] = []
    expect = (1 + scale) / 2 * rs.MASS_KG * rs.STRIDE_S / _period(scale)
    assert _mass(_one_step(scale_first=scale), notes) == pytest.approx(expect, rel=REL_PARTIAL)
    assert notes == []


def test_one_step_assumes_equal_steps():
    # the documented limit: the stride is taken as twice the step; a first step of 0.55 s in
    # a 1 s stride reads STRIDE / (2 x 0.55) of the mass (closed form)
    m = _mass(_one_step(step=0.55))
    assert m == pytest.approx(rs.MASS_KG * rs.STRIDE_S / (2 * 0.55), rel=REL)


def test_whole_strides_keep_their_rule():
    # two strides, the left plate reading half: the stride rule (both feet over their strides)
    # is unchanged, 0.75 of the mass; only one-step windows take the larger contact
    rec = rs.walking(duration=2.95)
    r = GroundForceRecord(rec["t"], rec["right"], "", 0.5 * rec["left"])
    s = record_strides(r, 50.0, None, None, "events")
    assert {w.kind for w in s.selected} == {"stride"}
    notes: list[str] = []
    m = windows_body_mass(s.t, s.f, s.selected, s.fl, notes=notes)
    assert m == pytest.approx(0.75 * rs.MASS_KG, rel=2e-3)
    assert notes == []


def test_the_warning_names_the_feet_of_a_left_first_trial():
    from biodyn.walking.motive_record import analyze_record

    # the left foot lands first and its plate reads 55 %: the warning names the left foot.
    # The model now carries the whole mass, and a contact with 45 % of its load off the plate
    # is no walking force it can fit (median R^2 < 0, refused by default: kept here with
    # plausibility="warn"; docs/records.md says so)
    rec = _one_step(scale_first=0.55, left_first=True)
    r = analyze_record(rec, whole_record=False, plausibility="warn")
    expect = rs.MASS_KG * rs.STRIDE_S / _period(0.55)
    assert r.implied_body_mass_kg == pytest.approx(expect, rel=REL_PARTIAL)
    (note,) = [w for w in r.warnings if w.startswith("one step")]
    assert "the left foot's contact carries 45 % less" in note
