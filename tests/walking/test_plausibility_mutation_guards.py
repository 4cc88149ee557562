"""Guards of ``biodyn.walking.plausibility`` (issue 24: mutation score of the record checks).

The limits are those of docs/records.md and issue 17 (body mass 20-250 kg, stance fraction
0.5-0.75, median R^2 below 0 refused, a signal whose 1st percentile reaches 0.3 of its 99th
swings both ways, masses that disagree by more than 5 %); the signals are built so that their
percentiles, means and ratios are known by hand, and every message is compared whole.
"""

from __future__ import annotations

import numpy as np
import pytest

from biodyn.errors import BiodynError, DataFileError
from biodyn.walking import plausibility as P

OVERRIDE = "; override with --plausibility warn (plausibility='warn')"
KEPT = " (kept: --plausibility warn)"


def test_documented_limits():
    assert P.MASS_RANGE_KG == (20.0, 250.0)
    assert P.STANCE_RANGE == (0.5, 0.75)
    assert P.MASS_TOLERANCE == 0.05
    assert P.BIPOLAR_RATIO == 0.3
    assert P.PLAUSIBILITY_MODES == ("strict", "warn")


def test_check_mode():
    assert P.check_mode("strict") == "strict"
    assert P.check_mode("warn") == "warn"
    for bad in ("Warn", "", None, "loose"):
        with pytest.raises(BiodynError) as exc:
            P.check_mode(bad)
        assert str(exc.value) == f"plausibility must be 'strict' or 'warn'; got {bad!r}"


def test_refuse_strict_and_warn():
    notes: list[str] = []
    with pytest.raises(DataFileError) as exc:
        P._refuse("x is wrong", "strict", notes)
    assert str(exc.value) == "x is wrong" + OVERRIDE
    assert notes == []
    assert P._refuse("x is wrong", "warn", notes) is None
    assert notes == ["x is wrong" + KEPT]


def _two_level(lo: float, hi: float) -> np.ndarray:
    # 1st percentile lo and 99th percentile hi exactly (numpy's linear rule: the 1st percentile
    # of 101 sorted values is the 2nd value, the 99th is the 100th)
    return np.array([lo] * 2 + [0.0] * 97 + [hi] * 2)


def _swings_message(f: np.ndarray, src: str = "", what: str = "force") -> str:
    lo, hi = np.percentile(f, [1, 99])
    return (
        f"{src}the {what} swings both ways ({lo:.0f} to {hi:.0f} N, mean {np.mean(f):.1f} N): "
        "a vertical ground reaction force is never negative beyond noise; this looks like an "
        "anteroposterior or mediolateral shear column: choose the vertical one "
        "(--force-column NAME, e.g. ground_force_vy or Fz)"
    )


def test_percentiles_of_the_two_level_signal():
    f = _two_level(-40.0, 100.0)
    assert tuple(np.percentile(f, [1, 99])) == (-40.0, 100.0)


def test_a_shear_is_refused_with_the_whole_message():
    f = _two_level(-40.0, 100.0)  # -p1 = 40 > 0.3 * 100
    with pytest.raises(DataFileError) as exc:
        P.check_signal(f, "trial.csv: ", "right force", "strict", [])
    assert str(exc.value) == _swings_message(f, "trial.csv: ", "right force") + OVERRIDE
    assert "(-40 to 100 N, mean 1.2 N)" in str(exc.value)
    notes: list[str] = []
    P.check_signal(f, "", "force", "warn", notes)
    assert notes == [_swings_message(f) + KEPT]


def test_signal_limits():
    notes: list[str] = []
    # negative excursion 0.29 of the positive one: noise of a vertical force, accepted
    P.check_signal(_two_level(-29.0, 100.0), "", "force", "strict", notes)
    # 0.31: refused
    with pytest.raises(DataFileError):
        P.check_signal(_two_level(-31.0, 100.0), "", "force", "strict", notes)
    # mostly negative (more than twice the positive): a flipped sign, left to the sign check
    P.check_signal(_two_level(-201.0, 100.0), "", "force", "strict", notes)
    # 1.9 times: still a swing both ways
    with pytest.raises(DataFileError):
        P.check_signal(_two_level(-190.0, 100.0), "", "force", "strict", notes)
    # nothing positive at all: not this check's business
    P.check_signal(_two_level(-100.0, 0.0), "", "force", "strict", notes)
    P.check_signal(np.full(50, 700.0), "", "force", "strict", notes)
    assert notes == []
    # a list is read too
    with pytest.raises(DataFileError):
        P.check_signal(list(_two_level(-40.0, 100.0)), "", "force", "strict", notes)


def _mass_message(implied: float, cause: str, src: str = "") -> str:
    return f"{src}the record implies a body mass of {implied:.4g} kg, outside 20-250 kg: {cause}"


TOO_LARGE = (
    "the forces are too large by a unit factor: a record in newtons declared as kilonewtons "
    "(--force-unit kN)? Give --force-unit N"
)
TOO_SMALL = (
    "the forces are too small: kilonewtons or body weights read as newtons (declare "
    "--force-unit kN|BW), or a shear column taken as vertical (--force-column)"
)
NOT_UP = (
    "the mean force is not upward: a shear column taken as vertical (choose the vertical one "
    "with --force-column) or a flipped sign (--invert-force)"
)


@pytest.mark.parametrize(
    "implied, cause",
    [
        (59752.0, TOO_LARGE),
        (250.01, TOO_LARGE),
        (19.99, TOO_SMALL),
        (0.07, TOO_SMALL),
        (0.0, NOT_UP),
        (-2.2, NOT_UP),
    ],
)
def test_implied_mass_refused_with_its_cause(implied, cause):
    with pytest.raises(DataFileError) as exc:
        P.check_implied_mass(implied, "t.c3d: ", "strict", [])
    assert str(exc.value) == _mass_message(implied, cause, "t.c3d: ") + OVERRIDE
    notes: list[str] = []
    P.check_implied_mass(implied, "", "warn", notes)
    assert notes == [_mass_message(implied, cause) + KEPT]


def test_implied_mass_limits_are_accepted():
    notes: list[str] = []
    for m in (20.0, 20.01, 73.4, 249.99, 250.0):
        P.check_implied_mass(m, "", "strict", notes)
    assert notes == []
    assert "5.975e+04 kg" in _mass_message(59752.0, TOO_LARGE)  # 4 significant digits


def test_given_body_mass_that_disagrees():
    notes: list[str] = []
    P.mass_agreement(83.0, 73.4, None, notes)
    rel = 100 * (73.4 - 83.0) / 83.0  # -11.6 %
    assert notes == [
        f"--body-mass 73.4 kg differs from the 83.0 kg the record implies by {rel:+.1f} % "
        "(more than 5 %): the fit pays for the difference (use --body-mass estimate, or check "
        "the mass and --force-unit)"
    ]
    assert "by -11.6 %" in notes[0]
    # an integer mass counts too; 5 % exactly above is +5.0 %: within
    notes = []
    P.mass_agreement(80.0, 90, None, notes)
    assert len(notes) == 1 and "--body-mass 90 kg" in notes[0] and "+12.5 %" in notes[0]
    notes = []
    for given in (76.1, 83.9, 80.0, "estimate", None, True):
        P.mass_agreement(80.0, given, None, notes)
    assert notes == []
    # relative to the record's mass, not the given one: 80 given for 76 implied is +5.26 %
    P.mass_agreement(76.0, 80.0, None, notes)
    assert len(notes) == 1 and "+5.3 %" in notes[0]
    # and 72.3 given for 76 implied is -4.9 %: within
    notes = []
    P.mass_agreement(76.0, 72.3, None, notes)
    assert notes == []


def test_file_stated_mass_that_disagrees():
    notes: list[str] = []
    P.mass_agreement(83.0, "estimate", 75.0, notes)
    rel = 100 * (83.0 - 75.0) / 75.0  # +10.7 %
    assert notes == [
        f"the record implies 83.0 kg but the file states the subject's mass as 75.0 kg "
        f"({rel:+.1f} %): check the plates (a foot off the plate, a plate not zeroed) and "
        "--force-unit"
    ]
    # relative to the file's mass: 79 implied for 75 stated is +5.33 % (of 79 it would be 5.06)
    notes = []
    P.mass_agreement(79.0, None, 75.0, notes)
    assert len(notes) == 1 and "(+5.3 %)" in notes[0]
    # 71.5 implied for 75 stated is -4.67 %: within (of 71.5 it would be -4.9 %, also within),
    # 71.3 is -4.93 % of 75 but -5.19 % of 71.3
    notes = []
    P.mass_agreement(71.3, None, 75.0, notes)
    assert notes == []
    # both masses disagree: two warnings, the given one first
    P.mass_agreement(83.0, 70.0, 75.0, notes)
    assert len(notes) == 2 and notes[0].startswith("--body-mass 70") and "file states" in notes[1]
    # a mass within 5 % is no note
    notes = []
    P.mass_agreement(76.0, None, 75.0, notes)
    assert notes == []


def test_fit_with_negative_median_r2_refused():
    r2 = np.array([-3.5, -3.2, 0.9])
    with pytest.raises(DataFileError) as exc:
        P.check_fit(r2, np.array([0.6]), "w.mot: ", "strict", [])
    assert str(exc.value) == (
        "w.mot: the fits explain less than the mean (median R^2 -3.20 < 0): the force is not a "
        "vertical walking force (wrong column or sign?)" + OVERRIDE
    )
    notes: list[str] = []
    P.check_fit(r2, np.array([0.6]), "", "warn", notes)
    assert notes == [
        "the fits explain less than the mean (median R^2 -3.20 < 0): the force is not a "
        "vertical walking force (wrong column or sign?)" + KEPT
    ]
    # the median, not the mean (mean of these is -1.9) nor the best stride
    notes = []
    P.check_fit(np.array([0.9, 0.8, -5.0]), np.array([0.6]), "", "strict", notes)
    P.check_fit(np.array([0.0]), np.array([0.6]), "", "strict", notes)
    P.check_fit(np.array([]), np.array([]), "", "strict", notes)
    assert notes == []
    with pytest.raises(DataFileError):
        P.check_fit([-0.5, 0.2, -0.1], [0.6], "", "strict", notes)


def test_stance_fraction_outside_walking_warned():
    notes: list[str] = []
    P.check_fit(np.array([0.99]), np.array([0.18, 0.20]), "", "strict", notes)
    assert notes == [
        "the stance fraction is 0.19, outside walking's 0.5-0.75: running, a foot partly off "
        "the plate, or contact thresholds that do not suit the record (--threshold, "
        "--threshold-off)"
    ]
    notes = []
    P.check_fit(np.array([0.99]), np.array([0.8]), "", "strict", notes)
    assert len(notes) == 1 and "is 0.80" in notes[0]
    # the mean of the strides: 0.45 and 0.6 average 0.525, inside
    notes = []
    for s in ([0.45, 0.6], [0.5], [0.75], [0.62, 0.63]):
        P.check_fit(np.array([0.99]), np.array(s), "", "strict", notes)
    P.check_fit(np.array([0.99]), [0.62], "", "warn", notes)
    assert notes == []


# -- edges found by the first mutation run -----------------------------------------------------------


def test_a_shear_with_an_impact_spike_is_still_refused():
    # the 99th percentile, not the peak: one spike of 1000 N does not hide the swing of a
    # shear whose excursions are -40 and +100 N
    # (201 values: the 1st percentile is the 3rd sorted value, the 99th the 199th)
    f = np.r_[np.full(3, -40.0), np.zeros(195), np.full(2, 100.0), 1000.0]
    assert tuple(np.percentile(f, [1, 99])) == pytest.approx((-40.0, 100.0), abs=1e-9)
    with pytest.raises(DataFileError, match="swings both ways"):
        P.check_signal(f, "", "force", "strict", [])


def test_a_small_signal_that_swings_both_ways_is_refused():
    # the rule is a ratio: a 0.5 N shear (a record in kN read as N) swings both ways too
    with pytest.raises(DataFileError, match=r"swings both ways \(-0 to 0 N"):
        P.check_signal(_two_level(-0.4, 0.5), "", "force", "strict", [])


def test_exactly_five_percent_is_no_disagreement():
    # "more than 5 %": 84 kg against 80 kg is 5 % exactly (4 / 80, the double nearest 0.05)
    assert (84.0 - 80.0) / 80.0 == P.MASS_TOLERANCE
    notes: list[str] = []
    P.mass_agreement(80.0, 84.0, None, notes)
    P.mass_agreement(84.0, None, 80.0, notes)
    assert notes == []
