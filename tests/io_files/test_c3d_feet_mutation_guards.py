"""The centre-of-pressure rule of :mod:`biodyn.io.c3d_feet`, piece by piece, in closed form.

``test_c3d_feet.py`` checks the rule end to end on ezc3d-written walkways. Here each step of
docs/records.md ("Platforms to feet") is checked on arrays whose answer is known by
construction: the contacts (a platform is loaded above 50 N for at least 0.1 s, once; its
position is the mean CoP while the force exceeds half its peak; the contacts follow one another),
the lateral offsets from the line of progression (the sign of ``d x r . up`` in a right-handed
lab, Z up or Y up, either direction of travel, two contacts on the line through their platforms'
centres) and the assignment (alternation, :data:`~biodyn.io.c3d_feet.SIDE_MM`, millimetres from
metres), the last through a stand-in for ezc3d that returns the CoP and corners it is given.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

import numpy as np
import pytest

from biodyn.io import c3d_feet as cf

RATE = 1000.0


def test_runs_are_the_start_and_end_of_each_stretch_of_true():
    on = np.array([0, 1, 1, 0, 1, 0, 0, 1], dtype=bool)
    assert cf._runs(on) == [(1, 3), (4, 5), (7, 8)]
    assert cf._runs(np.ones(4, dtype=bool)) == [(0, 4)]
    assert cf._runs(np.zeros(4, dtype=bool)) == []


def _pulse(n: int, a: int, b: int, level: float = 400.0) -> np.ndarray:
    f = np.zeros(n)
    f[a:b] = level
    return f


def _cop(n: int, x: float, y: float) -> np.ndarray:
    return np.tile(np.array([[x], [y], [0.0]]), (1, n))


def test_contact_position_is_the_mean_cop_above_half_the_peak():
    # a ramp to 400 N over samples 100-299 (2 N a sample), then 400 N to sample 499: the force
    # exceeds half its peak (200 N, reached at sample 200) from sample 201 on; the CoP's x is
    # the sample number, so its mean over samples 201-499 is 350 (over the whole contact, or
    # from 200, another number)
    n = 800
    f = np.zeros(n)
    f[100:300] = np.linspace(0.0, 400.0, 200, endpoint=False)
    f[300:500] = 400.0
    cop = np.vstack([np.arange(n, dtype=float), np.full(n, 7.0), np.zeros(n)])
    other = _pulse(n, 450, 700)
    found = cf._contacts([f, other], [cop, _cop(n, 1.0, 2.0)], RATE)
    assert not isinstance(found, str)
    (n1, on1, p1), (n2, on2, p2) = found
    mid = np.arange(n)[(f > 50.0) & (f > 200.0)]
    assert p1[0] == pytest.approx(np.mean(mid)) == pytest.approx(350.0)
    assert p1[1] == 7.0 and p2.tolist() == [1.0, 2.0, 0.0]
    first = int(np.argmax(f > 50.0))  # the onset is the first sample above 50 N
    assert (n1, n2) == (1, 2)
    assert on1 == pytest.approx(first / RATE) and on2 == pytest.approx(0.45)


def test_contacts_come_in_time_order_with_their_platform_numbers():
    n = 1500
    forces = [_pulse(n, 900, 1300), _pulse(n, 100, 500), _pulse(n, 500, 900)]
    cops = [_cop(n, 3.0, 0.0), _cop(n, 1.0, 0.0), _cop(n, 2.0, 0.0)]
    found = cf._contacts(forces, cops, RATE)
    assert [(k, on, p[0]) for k, on, p in found] == [(2, 0.1, 1.0), (3, 0.5, 2.0), (1, 0.9, 3.0)]


def test_loaded_means_above_50_n_for_at_least_a_tenth_of_a_second():
    n = 1200
    two = [_pulse(n, 100, 400), _pulse(n, 500, 800)]
    cops = [_cop(n, 0.0, 0.0)] * 3
    # exactly 50 N is not loaded (the third platform does not count)
    assert len(cf._contacts([*two, _pulse(n, 0, n, 50.0)], cops, RATE)) == 2
    # a little above: a third contact, here standing on it throughout
    assert isinstance(cf._contacts([*two, _pulse(n, 0, n, 50.5)], cops, RATE), str)
    # a contact of exactly 0.1 s (100 samples at 1 kHz) counts, 99 samples do not
    assert len(cf._contacts([*two, _pulse(n, 1000, 1100)], cops, RATE)) == 3
    assert len(cf._contacts([*two, _pulse(n, 1000, 1099)], cops, RATE)) == 2


def test_refusals_name_the_platform_and_the_reason():
    n = 1200
    c2 = [_cop(n, 0.0, 0.0)] * 2
    twice = _pulse(n, 100, 300) + _pulse(n, 600, 800)
    assert cf._contacts([_pulse(n, 400, 700), twice], c2, RATE) == (
        "platform 2 carries 2 contacts (one foot each time?)"
    )
    nan = np.full((3, n), np.nan)
    got = cf._contacts([_pulse(n, 100, 400), _pulse(n, 500, 800)], [c2[0], nan], RATE)
    assert got == "platform 2 has no centre of pressure"
    one = cf._contacts([_pulse(n, 100, 400), np.zeros(n)], c2, RATE)
    assert one == "fewer than two platforms are loaded"


def test_non_finite_cop_samples_are_left_out_of_the_mean():
    n = 1000
    cop = _cop(n, 10.0, 20.0)
    cop[0, 150:200] = np.nan  # the first half of the contact: x unknown there
    cop[0, 200:300] = 30.0
    found = cf._contacts([_pulse(n, 100, 300), _pulse(n, 400, 600)], [cop, cop], RATE)
    # samples 100-149 (x 10) and 200-299 (x 30); 150-199 dropped whole (all three axes)
    assert found[0][2][0] == pytest.approx((50 * 10.0 + 100 * 30.0) / 150)
    assert found[0][2][1] == pytest.approx(20.0)


def test_each_contact_must_start_after_the_middle_of_the_previous_one():
    n = 1200
    cops = [_cop(n, 0.0, 0.0)] * 2
    why = "the contacts do not follow one another (standing rather than walking?)"
    # the first contact 0.1-0.5 s, its middle 0.3 s: a second onset at 0.3 s is standing,
    # at 0.301 s stepping
    assert cf._contacts([_pulse(n, 100, 500), _pulse(n, 300, 700)], cops, RATE) == why
    assert not isinstance(cf._contacts([_pulse(n, 100, 500), _pulse(n, 301, 700)], cops, RATE), str)


def _contacts_at(xs, ys, times=None, plates=None):
    times = np.arange(len(xs), dtype=float) * 0.5 if times is None else times
    plates = range(1, len(xs) + 1) if plates is None else plates
    return [(k, t, np.array([x, y, 0.0])) for k, t, x, y in zip(plates, times, xs, ys, strict=True)]


def test_offsets_from_the_least_squares_line_z_up():
    # walking +y in a Z-up lab: right of the direction of travel is +x. Three CoPs at x = 80,
    # -80, 80 and y = 0, 500, 1000: their least-squares line is x = 80/3 (x and y uncorrelated),
    # so the offsets are -(x - 80/3) (negative: right)
    xs, ys = [80.0, -80.0, 80.0], [0.0, 500.0, 1000.0]
    expect = -(np.array(xs) - 80.0 / 3.0)
    side = cf._sides(_contacts_at(xs, ys), None, 2)
    np.testing.assert_allclose(side, expect, atol=1e-9)
    # the same contacts in the reverse order of time: walking -y, right is -x
    back = cf._sides(_contacts_at(xs, ys, times=np.array([2.0, 1.0, 0.0])), None, 2)
    np.testing.assert_allclose(back, -expect, atol=1e-9)


def test_offsets_on_a_line_at_an_angle_and_off_the_origin():
    # three contacts along the direction (3, 4)/5 from (100, 200), 60 mm either side: the
    # offsets relative to the least-squares line through them (c0 their mean)
    d = np.array([3.0, 4.0]) / 5.0
    n = np.array([d[1], -d[0]])  # right of d in a Z-up lab (d x z)
    lat = np.array([60.0, -60.0, 60.0])
    pts = np.array([100.0, 200.0]) + np.outer([0.0, 600.0, 1200.0], d) + np.outer(lat, n)
    side = cf._sides(_contacts_at(pts[:, 0], pts[:, 1]), None, 2)
    # the line through the three: the mean lateral is 20 mm to the right, so the offsets are
    # -(lat - 20): right negative
    np.testing.assert_allclose(side, -(lat - lat.mean()), atol=1e-9)


def test_offsets_in_a_y_up_lab():
    # Y up: the floor is (x, z); walking +z, right is -x (z x y = -x); CoPs at x = -70, 70, -70
    contacts = [
        (k + 1, 0.5 * k, np.array([x, 0.0, z]))
        for k, (x, z) in enumerate([(-70.0, 0.0), (70.0, 600.0), (-70.0, 1200.0)])
    ]
    side = cf._sides(contacts, None, 1)
    np.testing.assert_allclose(side, np.array([-70.0, 70.0, -70.0]) + 70.0 / 3.0, atol=1e-9)


def test_two_contacts_use_the_line_through_their_platforms_centres():
    # two plates centred on x = 0 at y = 300 and 900: the line x = 0, not the line through
    # the two CoPs (which would put both on it)
    centres = np.array([[0.0, 0.0, 0.0], [300.0, 900.0, 0.0], [0.0, 0.0, 0.0]])
    side = cf._sides(_contacts_at([90.0, -50.0], [250.0, 950.0]), centres, 2)
    np.testing.assert_allclose(side, [-90.0, 50.0], atol=1e-9)
    # plates side by side (centres along x) with the walk along y: not a line of progression
    across = np.array([[0.0, 500.0, 0.0], [300.0, 300.0, 0.0], [0.0, 0.0, 0.0]])
    why = cf._sides(_contacts_at([80.0, 420.0], [0.0, 600.0]), across, 2)
    assert why == "the two platforms are not laid along the direction of travel"
    # 29 degrees off the line of the plates is still along it, 31 is not
    for deg, ok in ((29.0, True), (31.0, False)):
        a = np.radians(deg)
        travel = 600.0 * np.array([np.sin(a), np.cos(a)])
        got = cf._sides(_contacts_at([0.0, travel[0]], [0.0, travel[1]]), centres, 2)
        assert isinstance(got, str) is not ok


class _FakeEzc3d(types.ModuleType):
    """Stands in for ezc3d: returns the CoPs and corners it was given (or raises)."""

    def __init__(self, cops, corners, units="mm", error=None):
        super().__init__("ezc3d")
        self._c = {
            "data": {
                "platform": [
                    {"center_of_pressure": p, "corners": c}
                    for p, c in zip(cops, corners, strict=True)
                ]
            },
            "parameters": {"POINT": {"UNITS": {"value": [units]}}},
        }
        self._error = error

    def c3d(self, path, extract_forceplat_data=False):
        assert extract_forceplat_data
        if self._error is not None:
            raise self._error
        return self._c


def _plate_corners(k: int, up: int = 2) -> np.ndarray:
    along = 1 if up == 2 else 2
    c = np.zeros((3, 4))
    c[0] = [200.0, -200.0, -200.0, 200.0]
    c[along] = k * 600.0 + np.array([300.0, 300.0, -300.0, -300.0])
    c[up] = 0.0
    return c


def _walk(lateral, scale=1.0, up=2):
    """Contact k on plate k at 0.1 + 0.5 k s, its CoP at x = lateral[k] (walking +y, Z up;
    +z, Y up); the positions along the walk in millimetres times ``scale``."""
    n = int((0.6 + 0.5 * len(lateral)) * RATE)
    along = 1 if up == 2 else 2
    forces, cops = [], []
    for k, x in enumerate(lateral):
        a = int((0.1 + 0.5 * k) * RATE)
        forces.append(_pulse(n, a, a + 600))
        cop = np.zeros((3, n))
        cop[0], cop[along] = x, (k * 600.0) * scale
        cops.append(cop)
    return forces, cops, [_plate_corners(k, up) for k in range(len(lateral))]


def _assign(monkeypatch, forces, cops, corners, **kw):
    monkeypatch.setitem(sys.modules, "ezc3d", _FakeEzc3d(cops, corners, **kw))
    return cf.assign_by_cop(Path("trial.c3d"), forces, RATE)


def test_assignment_and_its_sentence(monkeypatch):
    forces, cops, corners = _walk([80.0, -80.0, 80.0])  # right (+x walking +y), left, right
    right, left, note = _assign(monkeypatch, forces, cops, corners)
    assert (right, left) == ([1, 3], [2])
    # offsets from the least-squares line x = 80/3: -53, +107, -53
    assert note == (
        "platforms assigned to the feet from the centre of pressure: contacts in time order on "
        "platforms 1, 2, 3, -53, +107, -53 mm from the line of progression (right of it: the "
        "right foot): right 1,3, left 2 (--plate and --left-plate choose them)"
    )
    # left foot first
    forces, cops, corners = _walk([-80.0, 80.0, -80.0, 80.0])
    right, left, _ = _assign(monkeypatch, forces, cops, corners)
    assert (right, left) == ([2, 4], [1, 3])


def test_metres_are_read_as_millimetres(monkeypatch):
    forces, cops, corners = _walk([0.08, -0.08, 0.08], scale=1e-3)  # CoP in metres
    corners = [c / 1000.0 for c in corners]
    right, left, note = _assign(monkeypatch, forces, cops, corners, units="m")
    assert (right, left) == ([1, 3], [2])
    assert "-53, +107, -53 mm" in note  # as in millimetres: 0.08 m is 80 mm
    # the same numbers declared in millimetres: 0.08 mm is within SIDE_MM of the line
    why = _assign(monkeypatch, forces, cops, corners, units="mm")
    assert why == "the centres of pressure do not alternate sides of the line of progression"


def test_the_floor_normal_is_the_axis_the_corners_do_not_vary_along(monkeypatch):
    # a Y-up lab (BTS, OpenSim): walking +z, right is -x
    forces, cops, corners = _walk([-80.0, 80.0, -80.0], up=1)
    right, left, _ = _assign(monkeypatch, forces, cops, corners)
    assert (right, left) == ([1, 3], [2])
    # the same CoPs read in a Z-up lab would be the other feet
    forces, cops, corners = _walk([-80.0, 80.0, -80.0], up=2)
    assert _assign(monkeypatch, forces, cops, corners)[:2] == ([2], [1, 3])


@pytest.mark.parametrize(
    ("offsets", "feet"),
    [
        # right first (the alternating sum is negative): the third contact belongs right,
        # on the negative side; SIDE_MM on the wrong side is tolerated, beyond it is not
        ([-80.0, 80.0, cf.SIDE_MM, 80.0], ([1, 3], [2, 4])),
        ([-80.0, 80.0, cf.SIDE_MM + 0.5, 80.0], None),
        # left first
        ([80.0, -80.0, 80.0, -cf.SIDE_MM], ([2, 4], [1, 3])),
        ([80.0, -80.0, 80.0, cf.SIDE_MM + 0.5], None),
        # every contact within SIDE_MM of the line: no side counts
        ([-cf.SIDE_MM, cf.SIDE_MM, -cf.SIDE_MM, cf.SIDE_MM], None),
        ([-cf.SIDE_MM - 0.5, cf.SIDE_MM, -cf.SIDE_MM, cf.SIDE_MM], ([1, 3], [2, 4])),
    ],
)
def test_alternation_and_side_mm(monkeypatch, offsets, feet):
    # the offsets given (the geometry is tested above): the assignment from them alone
    monkeypatch.setattr(cf, "_sides", lambda *a: np.array(offsets))
    forces, cops, corners = _walk([0.0] * 4)
    got = _assign(monkeypatch, forces, cops, corners)
    if feet is None:
        assert got == "the centres of pressure do not alternate sides of the line of progression"
    else:
        assert got[:2] == feet


def test_a_reason_from_the_line_is_passed_on(monkeypatch):
    forces, cops, corners = _walk([80.0, -80.0])
    corners[1] = corners[0] + np.array([[500.0], [0.0], [0.0]])  # side by side
    assert _assign(monkeypatch, forces, cops, corners) == (
        "the two platforms are not laid along the direction of travel"
    )
    forces[1] = forces[0]  # standing on both
    assert _assign(monkeypatch, forces, cops, corners) == (
        "the contacts do not follow one another (standing rather than walking?)"
    )


def test_ezc3d_failures_and_missing_corners_are_reasons_not_errors(monkeypatch):
    forces, cops, corners = _walk([80.0, -80.0])
    long = RuntimeError("x" * 200)
    why = _assign(monkeypatch, forces, cops, corners, error=long)
    assert why == f"ezc3d cannot compute the centres of pressure ({'x' * 80})"
    # fewer platforms in ezc3d than forces read
    assert _assign(monkeypatch, [*forces, forces[0]], cops, corners) == (
        "the platforms' corners are missing"
    )
    bad = [c[:, :3] for c in corners]  # three corners a platform
    assert _assign(monkeypatch, forces, cops, bad) == "the platforms' corners are missing"


def test_an_unloaded_platform_before_loaded_ones_is_skipped():
    n = 1200
    forces = [np.zeros(n), _pulse(n, 100, 500), _pulse(n, 600, 1000)]
    found = cf._contacts(forces, [_cop(n, 0.0, 0.0)] * 3, RATE)
    assert [k for k, _, _ in found] == [2, 3]


def test_a_platform_without_its_cop_is_an_error_not_dropped():
    n = 1000
    with pytest.raises(ValueError):
        cf._contacts([_pulse(n, 100, 300), _pulse(n, 400, 600)], [_cop(n, 0.0, 0.0)], RATE)


def test_two_contacts_either_direction_and_off_the_origin():
    # two plates centred on x = 1000 at y = 5300 and 5900 (the travel between the CoPs is the
    # difference of their positions, far from their sum); walking +y right is +x, and with the
    # contacts' times reversed (walking -y) it is -x
    centres = np.array([[1000.0, 1000.0], [5300.0, 5900.0], [0.0, 0.0]])
    fwd = _contacts_at([1090.0, 950.0], [5250.0, 5950.0])
    np.testing.assert_allclose(cf._sides(fwd, centres, 2), [-90.0, 50.0], atol=1e-9)
    back = _contacts_at([1090.0, 950.0], [5250.0, 5950.0], times=np.array([1.0, 0.0]))
    np.testing.assert_allclose(cf._sides(back, centres, 2), [90.0, -50.0], atol=1e-9)
    # 30.5 degrees off the plates' line is more than 30: not along it
    a = np.radians(30.5)
    walk = _contacts_at([1000.0, 1000.0 + 600.0 * np.sin(a)], [5300.0, 5300.0 + 600.0 * np.cos(a)])
    assert isinstance(cf._sides(walk, centres, 2), str)


def test_offsets_in_an_x_up_lab():
    # X up: the floor is (y, z), right-handed (y x z = x); walking +z, right is +y
    contacts = [
        (k + 1, 0.5 * k, np.array([0.0, y, z]))
        for k, (y, z) in enumerate([(60.0, 0.0), (-60.0, 600.0), (60.0, 1200.0)])
    ]
    side = cf._sides(contacts, None, 0)
    np.testing.assert_allclose(side, -(np.array([60.0, -60.0, 60.0]) - 20.0), atol=1e-9)


@pytest.mark.parametrize(
    ("offsets", "feet"),
    [
        # the alternating sum decides the first foot, not a sum weighted otherwise: right
        # first here (-16 - 10 - 10 + 14 < 0), the last contact 14 mm on the wrong side
        ([-16.0, 10.0, -10.0, -14.0], ([1, 3], [2, 4])),
        # an alternating sum of exactly 0, or 0.5: the first contact is left (not right)
        ([20.0, 5.0, -15.0, 0.0], ([2, 4], [1, 3])),
        ([20.0, 5.0, -14.5, 0.0], ([2, 4], [1, 3])),
    ],
)
def test_the_first_foot_from_the_alternating_sum(monkeypatch, offsets, feet):
    monkeypatch.setattr(cf, "_sides", lambda *a: np.array(offsets))
    forces, cops, corners = _walk([0.0] * 4)
    assert _assign(monkeypatch, forces, cops, corners)[:2] == feet


def test_metres_scale_the_cops_and_the_platform_centres_by_1000(monkeypatch):
    forces, cops, corners = _walk([0.08, -0.08], scale=1e-3)
    corners = [c / 1000.0 for c in corners]
    seen = {}
    sides = cf._sides

    def spy(found, centres, up):
        seen["cop"], seen["centres"] = [c[2] for c in found], centres
        return sides(found, centres, up)

    monkeypatch.setattr(cf, "_sides", spy)
    right, left, _ = _assign(monkeypatch, forces, cops, corners, units="m")
    assert (right, left) == ([1], [2])
    np.testing.assert_allclose(seen["cop"][1], [-80.0, 600.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(seen["centres"][:, 1], [0.0, 600.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("params", [{}, {"POINT": {}}, {"POINT": {"UNITS": {}}}])
def test_missing_point_units_mean_millimetres(monkeypatch, params):
    forces, cops, corners = _walk([80.0, -80.0, 80.0])
    fake = _FakeEzc3d(cops, corners)
    fake._c["parameters"] = params
    monkeypatch.setitem(sys.modules, "ezc3d", fake)
    right, left, note = cf.assign_by_cop(Path("trial.c3d"), forces, RATE)
    assert (right, left) == ([1, 3], [2]) and "-53, +107, -53 mm" in note
