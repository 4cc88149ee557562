"""Guards of ``biodyn.walking.record_events`` (issue 24: mutation score of the record events).

The forces are piecewise linear with their knots on the samples (1 kHz): each contact ramps
from 0 to 800 N in 20 ms and back, so a threshold crossing interpolated between two samples is
exact (closed form: a rise through 50 N lies 50/800 of the ramp after the contact's start, a
fall through 10 N 10/800 of it before its end). The rules are those of docs/records.md and the
module's docstrings: thresholds on/off with hysteresis (defaults 50 and 10 N, the off threshold
at most the on one), the shortest contact, the file's events used unless ``--events
threshold``, the foot that lands first as T1.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from biodyn.errors import BiodynError, DataFileError
from biodyn.io.grf import GroundForceRecord
from biodyn.walking import record_events as R
from biodyn.walking.gait import CONTACT_OFF_N

RAMP = 0.02
PEAK = 800.0
T = np.round(np.arange(0, 4.0, 0.001), 9)


def _force(contacts, peak: float = PEAK) -> np.ndarray:
    f = np.zeros_like(T)
    for a, b in contacts:
        f = np.maximum(f, peak * np.clip(np.minimum(T - a, b - T) / RAMP, 0.0, 1.0))
    return f


def on_at(a: float, level: float = 50.0, peak: float = PEAK) -> float:
    return a + RAMP * level / peak


def off_at(b: float, level: float, peak: float = PEAK) -> float:
    return b - RAMP * level / peak


RIGHT = [(0.2, 0.9), (1.3, 2.0), (2.4, 3.1)]  # strides of 1.1 s, stance 0.7 s
LEFT = [(0.75, 1.45), (1.85, 2.55), (2.95, 3.65)]


def _rec(right=RIGHT, left=LEFT, source="trial.c3d", file_events=None, peak_left=PEAK):
    fl = None if left is None else _force(left, peak_left)
    return GroundForceRecord(T, _force(right), source, fl, file_events=file_events)


# -- Detection --------------------------------------------------------------------------------------


def test_detection_defaults():
    d = R.Detection.of(50.0, "default", 0.1, None)
    assert d == R.Detection(50.0, 10.0, 0.1, None)
    assert CONTACT_OFF_N == 10.0
    # the off threshold is never above the on one
    assert R.Detection.of(5.0, "default", 0.2, "file") == R.Detection(5.0, 5.0, 0.2, "file")
    assert R.Detection.of(50.0, None, 0.1, "threshold").off is None
    assert R.Detection.of(50.0, 20.0, 0.1, "threshold").off == 20.0
    with pytest.raises(BiodynError) as exc:
        R.Detection.of(50.0, "low", 0.1, None)
    assert str(exc.value) == "threshold_off_n must be a force in N, 'default' or None; got 'low'"


def test_events_with_one_threshold_from_a_number():
    ev = R.events(T, _force(RIGHT), 50, "x: ")
    np.testing.assert_allclose(ev.heel_strikes, [on_at(a) for a, _ in RIGHT], atol=1e-9)
    np.testing.assert_allclose(ev.toe_offs, [off_at(b, 50.0) for _, b in RIGHT], atol=1e-9)
    assert ev.threshold_n == 50.0


def test_events_with_hysteresis_and_shortest_contact():
    how = R.Detection(50.0, 10.0, 0.1, "threshold")
    ev = R.events(T, _force(RIGHT), how, "")
    np.testing.assert_allclose(ev.toe_offs, [off_at(b, 10.0) for _, b in RIGHT], atol=1e-9)
    # a 0.08 s contact: dropped at the default 0.1 s, kept at 0.05 s
    short = [*RIGHT, (3.5, 3.58)]
    assert R.events(T, _force(short), 50.0, "").heel_strikes.size == 3
    kept = R.events(T, _force(short), R.Detection(50.0, None, 0.05, None), "")
    assert kept.heel_strikes.size == 4


def test_events_error_names_the_record():
    with pytest.raises(DataFileError) as exc:
        R.events(T, np.zeros_like(T), 50.0, "trial.c3d: left foot: ")
    assert str(exc.value) == (
        "trial.c3d: left foot: found 0 heel strike(s) (force rising through 50 N); need at "
        "least 1 (check the force column, --force-unit and --threshold)"
    )


# -- the file's events ------------------------------------------------------------------------------


def _file_events():
    # the lab's events 3 ms from the threshold's, one toe off 0.2 s away (not matched)
    return {
        "right_strike": np.array([0.198, 1.298, 2.398]),
        "right_off": np.array([0.903, 1.7]),
        "left_strike": np.array([0.748]),
        "left_off": np.empty(0),
    }


def test_file_events_replace_the_threshold_instants():
    rec = _rec(file_events=_file_events())
    how = R.Detection(50.0, 10.0, 0.1, None)
    ev = R.events(T, rec.force, how, "")
    out, n = R.file_events(ev, rec, "right", how)
    np.testing.assert_allclose(out.heel_strikes, [0.198, 1.298, 2.398])
    np.testing.assert_allclose(
        out.toe_offs, [0.903, off_at(2.0, 10.0), off_at(3.1, 10.0)], atol=1e-9
    )
    assert n == 4
    # the left foot's keys
    evl = R.events(T, rec.force_left, how, "")
    outl, nl = R.file_events(evl, rec, "left", how)
    assert nl == 1 and outl.heel_strikes[0] == 0.748
    # --events threshold: the file is not used
    thr = replace(how, source="threshold")
    same, n0 = R.file_events(ev, rec, "right", thr)
    assert same is ev and n0 == 0
    # "file" uses them like None
    assert R.file_events(ev, rec, "right", replace(how, source="file"))[1] == 4


def test_file_events_absent():
    how = R.Detection(50.0, 10.0, 0.1, None)
    ev = R.events(T, _force(RIGHT), how, "")
    for fe in (None, {}, {"right_strike": np.empty(0), "right_off": np.empty(0)}):
        out, n = R.file_events(ev, _rec(file_events=fe), "right", how)
        assert out is ev and n == 0
    # only toe offs for that foot: still used
    out, n = R.file_events(ev, _rec(file_events={"right_off": np.array([0.9])}), "right", how)
    assert n == 1 and out.toe_offs[0] == 0.9
    # only strikes
    out, n = R.file_events(ev, _rec(file_events={"right_strike": np.array([0.2])}), "right", how)
    assert n == 1 and out.heel_strikes[0] == 0.2


# -- the lead foot -----------------------------------------------------------------------------------


HOW = R.Detection(50.0, 10.0, 0.1, None)


def test_right_foot_first_is_kept():
    rec = _rec()
    out, lead = R.lead_foot(rec, HOW)
    assert out is rec and lead == "right"


def test_left_foot_first_is_swapped_with_its_events():
    fe = {
        "right_strike": np.array([0.75]),
        "left_strike": np.array([0.2]),
        "left_off": np.array([0.9]),
    }
    rec = _rec(right=LEFT, left=RIGHT, file_events=fe, peak_left=700.0)
    out, lead = R.lead_foot(rec, HOW)
    assert lead == "left"
    assert out.force is rec.force_left and out.force_left is rec.force
    assert out.file_events.keys() == {"right_strike", "right_off", "left_strike"}
    np.testing.assert_array_equal(out.file_events["right_strike"], [0.2])
    np.testing.assert_array_equal(out.file_events["right_off"], [0.9])
    np.testing.assert_array_equal(out.file_events["left_strike"], [0.75])
    assert out.source == rec.source and np.array_equal(out.t, rec.t)
    # no file events: none after the swap
    for fe0 in (None, {}):
        out, lead = R.lead_foot(_rec(right=LEFT, left=RIGHT, file_events=fe0), HOW)
        assert lead == "left" and out.file_events is None


def test_lead_foot_ties_and_failures():
    # both feet land at the same instant: the right stays T1
    rec = _rec(right=RIGHT, left=RIGHT)
    out, lead = R.lead_foot(rec, HOW)
    assert out is rec and lead == "right"
    # one foot only
    one = _rec(left=None)
    assert R.lead_foot(one, HOW) == (one, "right")
    # a foot without any contact: left as it is (the fit's own checks name the problem)
    flat = replace(_rec(), force_left=np.zeros_like(T))
    assert R.lead_foot(flat, HOW)[1] == "right"
    flat_r = replace(_rec(), force=np.zeros_like(T))
    assert R.lead_foot(flat_r, HOW)[1] == "right"
    # a left foot with a contact under way at the start only (no heel strike): right
    cut = replace(_rec(), force_left=_force([(-0.5, 0.5)]))
    assert R.lead_foot(cut, HOW)[0].force is cut.force


def test_lead_foot_uses_the_detection():
    # the left foot's first contact is 0.08 s long, before the right's first heel strike: with
    # the shortest contact 0.1 s it is noise and the right leads; at 0.05 s the left leads
    left = [(0.05, 0.13), *LEFT]
    rec = _rec(left=left)
    assert R.lead_foot(rec, HOW)[1] == "right"
    assert R.lead_foot(rec, replace(HOW, min_contact_s=0.05))[1] == "left"


# -- strides of a record -----------------------------------------------------------------------------


def test_record_strides_of_two_feet():
    rec = _rec()
    rs = R.record_strides(rec, HOW, None, None, "events")
    assert rs.event_source == "threshold"
    assert rs.t is rec.t and rs.f is rec.force and rs.fl is rec.force_left
    np.testing.assert_allclose(rs.events.heel_strikes, [on_at(a) for a, _ in RIGHT], atol=1e-9)
    np.testing.assert_allclose(rs.left_events.heel_strikes, [on_at(a) for a, _ in LEFT], atol=1e-9)
    # right heel strikes at 0.20125, 1.30125, 2.40125: two strides of 1.1 s, and the last
    # one followed by the left heel strike at 2.95125 s: a step of 0.55 s, period 1.1 s
    assert [w.index for w in rs.selected] == [0, 1, 2]
    assert [w.kind for w in rs.selected] == ["stride", "stride", "step"]
    np.testing.assert_allclose([w.period for w in rs.selected], [1.1, 1.1, 1.1], atol=1e-9)
    np.testing.assert_allclose(
        [w.stance for w in rs.selected], [0.7 - RAMP * (50 + 10) / PEAK] * 3, atol=1e-9
    )
    assert sorted(rs.windows) == [0, 1, 2]
    assert rs.schedule == "events"
    # the hysteresis is used on the left foot too
    np.testing.assert_allclose(
        rs.left_events.toe_offs, [off_at(b, 10.0) for _, b in LEFT], atol=1e-9
    )
    # the samples of a stride, both feet
    s = rs.samples([0])
    assert s.has_left and s.schedule_kind == "events"
    assert set(s.stride.tolist()) == {0}
    # the right foot's samples are the record's, from its heel strike on (time alignment)
    right = s.outputs == 0
    np.testing.assert_allclose(
        s.y[right], np.interp(s.tau[right] + rs.selected[0].start, T, rec.force), atol=1e-6
    )


def test_record_strides_from_a_number_and_one_foot():
    rs = R.record_strides(_rec(left=None), 50.0, None, None, "paper")
    assert rs.left_events is None and rs.fl is None
    np.testing.assert_allclose(rs.events.toe_offs, [off_at(b, 50.0) for _, b in RIGHT], atol=1e-9)
    # the last stance has no next right heel strike and no left foot: two strides
    assert [w.index for w in rs.selected] == [0, 1]
    assert rs.schedule == "paper"


def test_record_strides_with_the_files_events():
    fe = _file_events()
    rs = R.record_strides(_rec(file_events=fe), HOW, None, None, "events")
    assert rs.event_source == "file"
    np.testing.assert_allclose(rs.events.heel_strikes, [0.198, 1.298, 2.398])
    assert rs.left_events.heel_strikes[0] == 0.748
    # the left foot's events alone make the source "file"
    only_left = {"left_strike": np.array([0.748])}
    assert (
        R.record_strides(_rec(file_events=only_left), HOW, None, None, "events").event_source
        == "file"
    )
    # --events threshold
    thr = replace(HOW, source="threshold")
    assert (
        R.record_strides(_rec(file_events=fe), thr, None, None, "events").event_source
        == "threshold"
    )


def test_events_file_without_events_refused():
    how = replace(HOW, source="file")
    with pytest.raises(DataFileError) as exc:
        R.record_strides(_rec(), how, None, None, "events")
    assert str(exc.value) == (
        "trial.c3d: events='file' (--events file) but the file holds no gait event near the "
        "contacts the force shows; use --events threshold"
    )
    # events far from every contact count for nothing
    far = {"right_strike": np.array([3.9])}
    with pytest.raises(DataFileError, match="holds no gait event"):
        R.record_strides(_rec(file_events=far), how, None, None, "events")


def test_no_stride_messages():
    # one heel strike cut by the end of the record, no left foot
    with pytest.raises(DataFileError) as exc:
        R.record_strides(_rec(right=[(3.5, 4.5)], left=None), HOW, None, None, "events")
    assert str(exc.value) == (
        "trial.c3d: one right heel strike at 3.501 s and no stride: its stance is cut by the "
        "end of the record, and no left foot's force is given (--left-force-column or "
        "--left-plate); a stride needs the next heel strike of the same foot or of the other "
        "foot"
    )
    # one complete stance, nothing after it; a left foot that lands before it only
    rec = _rec(right=[(2.0, 2.7)], left=[(0.5, 1.2)], source="")
    with pytest.raises(DataFileError) as exc:
        R.record_strides(rec, HOW, None, None, "events")
    assert str(exc.value) == (
        "one right heel strike at 2.001 s and no stride: no second heel strike follows it, and "
        "no left heel strike follows it within 1.5 s; a stride needs the next heel strike of "
        "the same foot or of the other foot"
    )
    # after lead_foot swapped the plates the feet are named as the user knows them
    with pytest.raises(DataFileError) as exc:
        R.record_strides(rec, HOW, None, None, "events", lead="left")
    assert "one left heel strike at 2.001 s" in str(exc.value)
    assert "no right heel strike follows it within 1.5 s" in str(exc.value)
    # (the third text, "every stance but the last is cut", needs two heel strikes and no
    # stride; only the last contact of a record can lack its toe off, so it is not reachable)


def test_window_and_max_strides():
    rec = _rec()
    rs = R.record_strides(rec, HOW, (1.0, 3.0), None, "events")
    # strides starting at 1.30125 (to 2.40125) is inside; 2.40125 + 1.1 > 3.0 is not
    assert [w.index for w in rs.selected] == [1]
    assert sorted(rs.windows) == [0, 1, 2]  # every stride, by index, still
    # a window whose ends are exactly a stride's start and end keeps it (closed window)
    s0 = on_at(0.2)
    rs = R.record_strides(rec, HOW, (s0, s0 + 1.1 + 1e-9), None, "events")
    assert [w.index for w in rs.selected] == [0]
    rs = R.record_strides(rec, HOW, None, 2, "events")
    assert [w.index for w in rs.selected] == [0, 1]
    rs = R.record_strides(rec, HOW, None, 1, "events")
    assert [w.index for w in rs.selected] == [0]
    rs = R.record_strides(rec, HOW, (0.0, 4.0), 2, "events")
    assert [w.index for w in rs.selected] == [0, 1]
    with pytest.raises(BiodynError) as exc:
        R.record_strides(rec, HOW, None, 0, "events")
    assert str(exc.value) == "max_strides must be at least 1; got 0"
    for bad in ((2.0, 1.0), (1.0, 1.0), (float("nan"), 2.0), (0.0, float("inf"))):
        with pytest.raises(BiodynError) as exc:
            R.record_strides(rec, HOW, bad, None, "events")
        assert str(exc.value) == f"window must be two finite times T0 < T1; got {bad}"
    with pytest.raises(DataFileError) as exc:
        R.record_strides(rec, HOW, (1.4, 2.0), None, "events")
    assert str(exc.value) == (
        "window [1.4, 2] s holds no whole stride; need at least one (the record spans 0 to "
        "3.999 s, strides of about 1.10 s)"
    )


# -- edges found by the first mutation run -----------------------------------------------------------


def test_events_use_the_given_threshold():
    # 100 N: the rise crosses it 100/800 of the ramp after the contact starts
    ev = R.events(T, _force(RIGHT), 100.0, "")
    np.testing.assert_allclose(ev.heel_strikes, [on_at(a, 100.0) for a, _ in RIGHT], atol=1e-9)
    assert ev.threshold_n == 100.0


def test_one_strike_and_one_off_from_the_file():
    fe = {"right_strike": np.array([0.198]), "right_off": np.array([0.903])}
    ev = R.events(T, _force(RIGHT), HOW, "")
    out, n = R.file_events(ev, _rec(file_events=fe), "right", HOW)
    assert n == 2 and out.heel_strikes[0] == 0.198 and out.toe_offs[0] == 0.903


def test_a_bare_threshold_means_threshold_events():
    # record_strides(record, 50.0, ...): one threshold, the file's events not used
    rs = R.record_strides(_rec(file_events=_file_events()), 50.0, None, None, "events")
    assert rs.event_source == "threshold"
    np.testing.assert_allclose(rs.events.heel_strikes, [on_at(a) for a, _ in RIGHT], atol=1e-9)


def test_file_events_of_either_foot_count():
    # one right event: "file", whatever the left foot has
    one_right = {"right_strike": np.array([0.198])}
    assert (
        R.record_strides(_rec(file_events=one_right), HOW, None, None, "events").event_source
        == "file"
    )
    # one right and one left event: two instants from the file
    both = {"right_strike": np.array([0.198]), "left_strike": np.array([0.748])}
    how = replace(HOW, source="file")
    rs = R.record_strides(_rec(file_events=both), how, None, None, "events")
    assert rs.event_source == "file"
    assert rs.events.heel_strikes[0] == 0.198 and rs.left_events.heel_strikes[0] == 0.748


def test_detection_errors_name_the_record_and_the_foot():
    with pytest.raises(DataFileError) as exc:
        R.record_strides(replace(_rec(), force=np.zeros_like(T)), HOW, None, None, "events")
    assert str(exc.value).startswith(
        "trial.c3d: found 0 heel strike(s) (force rising through 50 N)"
    )
    with pytest.raises(DataFileError) as exc:
        R.record_strides(replace(_rec(), force_left=np.zeros_like(T)), HOW, None, None, "events")
    assert str(exc.value).startswith("trial.c3d: left foot: found 0 heel strike(s)")
    rec = replace(_rec(), force_left=np.zeros_like(T))
    with pytest.raises(DataFileError, match=r"^trial\.c3d: right foot: found 0"):
        R.record_strides(rec, HOW, None, None, "events", lead="left")


def test_the_paper_schedule_reaches_the_samples():
    rs = R.record_strides(_rec(), HOW, None, None, "paper")
    assert rs.samples([0]).schedule_kind == "paper"
    assert rs.samples([0], "phase").schedule_kind == "paper"


def test_a_window_that_ends_on_a_strides_end_keeps_it():
    rs = R.record_strides(_rec(), HOW, None, None, "events")
    w = rs.windows[1]
    inside = R.record_strides(_rec(), HOW, (w.start, w.start + w.period), None, "events")
    assert [x.index for x in inside.selected] == [1]
