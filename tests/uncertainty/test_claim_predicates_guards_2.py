"""Second set of guards of ``biodyn.uncertainty._claim_predicates`` (mutation testing).

docs/testing.md, "Mutation runs of 24 Dec 2026 (n18-pred)". The readings are the ``reading``
field of ``biodyn claims --json``: each is checked word for word on a hand-made set whose
numbers follow by hand (log ratios of chosen parameters, loss factors ``w c / k`` of chosen
dampings, the standing-body stand-in of the catalogue, (2 pi 5 Hz)^2 x 35.05 kg and 2 x 0.475 x
sqrt(REF_K x 35.05 kg)); the Goggins grid edges with monotonic responses whose largest value
sits at 10 or 200 Hz; D8's sole forces and D11's relative motion and M3's mode by a second
method (a linear solve of the model's matrices, scipy's generalized ``eigh``), D8's forces
checked first against the plate reaction ``w^2 M |AM|`` (Newton's law on the whole body).
Inputs are built in each test (no module fixture: mutmut credits only the first user).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import eigh

import biodyn
from biodyn.uncertainty import _claim_predicates as cp
from biodyn.uncertainty._claim_types import Claim, _Set

MODEL = biodyn.models.fas7()
NAMES = MODEL.parameter_names
W_LOSS = 2 * np.pi * np.sqrt(10.0 * 100.0)  # the log-centre of 10-100 Hz (catalogue, L-sole)
# the standing-body stand-in of the catalogue: half of 70.1 kg at 5 Hz, damping ratio 0.475
RK = (2 * np.pi * 5.0) ** 2 * 35.05
RC = 2 * 0.475 * np.sqrt(RK * 35.05)
STAND = (
    "standing-body stand-in REF_K 3.46e+04 N/m, REF_C 1.05e+03 N s/m (half the body mass at 5 "
    "Hz, damping ratio 0.475 of Fairley and Griffin 1989; Matsumoto and Griffin's own values are "
    "not in our sources)"
)
GRID = np.geomspace(10.0, 200.0, 4000)  # the Goggins grid: 4000 log points over 10-200 Hz


def _set(role: str = "beta", **values: float) -> _Set:
    p = np.asarray(MODEL._as_params(role), dtype=float).copy()
    for n, v in values.items():
        p[NAMES.index(n)] = v
    return _Set(MODEL, p)


def _by_id(claims):
    return {c.id: c for c in claims}


def _eta(h: float) -> float:
    # loss factor of a Kelvin-Voigt element losing the fraction h of its loading energy:
    # h = 2 pi eta / (4 + pi eta)  (sinusoidal compression from 0 to X and back)
    return 4 * h / (np.pi * (2 - h))


def _tissue_set() -> _Set:
    k = {"k_b": 2e6, "k_c": 3e6, "k_d": 2e5, "k_e": 1e4, "k_f": 5e4, "k_g": 6e4}
    eta = {"e": 0.3, "f": 0.2, "g": 0.5, "b": 0.05, "c": 0.06, "d": 0.1}
    c = {f"c_{e}": v * k[f"k_{e}"] / W_LOSS for e, v in eta.items()}
    return _set(**k, **c)


def test_ranges_readings_word_for_word():
    got = _by_id(cp._ranges(_tissue_set()))
    assert list(got) == ["C1-k", "L-sole", "L-ligament"]
    assert got["C1-k"].reading == (
        "every foot stiffness inside its cited range (k_d: Kitaoka et al. 1994, 1.03e5-3.05e5 N/m; "
        "soles 5e3-1e6 N/m; arch ligaments 1e5-1e7 N/m, ours): k_b 2e+06, k_c 3e+06, k_d 2e+05, "
        "k_e 1e+04, k_f 5e+04, k_g 6e+04. margin: log distance inside the nearest bound"
    )
    # loss factors at 31.6 Hz; x 10 / 31.6 and x 100 / 31.6 at 10 and 100 Hz
    assert got["L-sole"].reading == (
        "loss factor w c / k at 31.6 Hz (the log-centre of 10-100 Hz) within the measured heel "
        "pad / plantar tissue range 0.124-0.831: e 0.3 (0.0949-0.949), f 0.2 (0.0632-0.632), "
        "g 0.5 (0.158-1.58) (in brackets at 10 and 100 Hz). margin: log distance inside the range"
    )
    assert got["L-ligament"].reading == (
        "loss factor w c / k at 31.6 Hz (the log-centre of 10-100 Hz) within the measured "
        "ligament, tendon, fascia range 0.046-0.134: b 0.05 (0.0158-0.158), c 0.06 (0.019-0.19), "
        "d 0.1 (0.0316-0.316) (in brackets at 10 and 100 Hz). margin: log distance inside the "
        "range"
    )
    # heel pad energy losses 17.8-79 %, tendon 7-19 % (catalogue): the nearest bounds decide
    assert got["L-sole"].margin == pytest.approx(np.log(0.2 / _eta(0.178)), rel=1e-9)
    assert got["L-ligament"].margin == pytest.approx(np.log(0.05 / _eta(0.07)), rel=1e-9)
    # every k inside: the nearest is k_d's upper bound (3.047e5 / 2e5)
    assert got["C1-k"].margin == pytest.approx(np.log(3.047e5 / 2e5), rel=1e-12)
    # the catalogue's "(C1, tissue-like elements)" rows, one statement each
    for cid, tail in (
        ("L-sole", "the sole is viscoelastic tissue that returns most of the energy it stores"),
        ("L-ligament", "ligaments and tendon are lightly damped"),
    ):
        assert got[cid].statement == "(C1, tissue-like elements) " + tail, cid
        assert got[cid].applies_to == "both" and got[cid].holds is True
    assert got["C1-k"].applies_to == "both"


def test_a_loss_factor_outside_its_range_fails_by_its_log_distance():
    s = _tissue_set()
    # e at 0.9 (above 79 % loss) and d at 0.04 (below 7 %)
    s = _set(**{**s.v, "c_e": 0.9 * s["k_e"] / W_LOSS, "c_d": 0.04 * s["k_d"] / W_LOSS})
    got = _by_id(cp._ranges(s))
    assert got["L-sole"].margin == pytest.approx(np.log(_eta(0.79) / 0.9), rel=1e-9)
    assert got["L-ligament"].margin == pytest.approx(np.log(0.04 / _eta(0.07)), rel=1e-9)
    assert got["L-sole"].holds is False and got["L-ligament"].holds is False


def _ident(**over: float) -> dict[str, float]:
    ident = {n: 0.5 for n in NAMES if n[:2] in ("k_", "c_")}
    ident.update(over)
    return ident


def test_mechanism_readings_and_the_dashpot_row_last(monkeypatch):
    sentinel = Claim("I7", "s", True, 1.0, "r", "both")
    monkeypatch.setattr(cp, "_dashpot", lambda s: sentinel)
    # k_h exactly at the 0.02 rms threshold is not "below" (the claim asks >= 0.02)
    ident = _ident(k_f=0.01, k_g=0.015, k_h=0.02, c_b=1e-4, c_c=2e-4, c_d=3e-4, k_e=0.08)
    out = cp._mechanisms(_set("alpha"), "alpha", ident)
    assert [c.id for c in out] == ["I1", "D2-matters", "I7"] and out[-1] is sentinel
    got = _by_id(out)
    assert got["I1"].reading == (
        "x1.5 on each k and c (but c_b, c_c, c_d) moves |T| over 10-100 Hz (worst location) or "
        "|AM| over 2-20 Hz by >= 0.02 rms; weakest k_f 0.01; below: k_f, k_g; ligament dampings "
        "(reported, not required): c_b 0.0001, c_c 0.0002, c_d 0.0003. margin: log(weakest / 0.02)"
    )
    assert got["I1"].statement == (
        "(mechanism) every stiffness and every damping but the ligaments' matters"
    )
    assert got["I1"].applies_to == "both"
    assert got["D2-matters"].reading == (
        "the paper's one element value changes the response: k_e x1.5 moves an output by 0.08 "
        "rms (>= 0.02). margin: log(effect / 0.02)"
    )
    # the weakest exactly at the threshold: margin 0, which does not hold (strictly positive)
    ident = _ident(k_h=0.02)
    got = _by_id(cp._mechanisms(_set("alpha"), "alpha", ident))
    assert got["I1"].margin == pytest.approx(0.0, abs=1e-12) and got["I1"].holds is False
    assert "below" not in got["I1"].reading and "weakest k_h 0.02;" in got["I1"].reading


def test_beta_mechanisms_are_I1_M3_and_the_dashpot_row(monkeypatch):
    sentinel = Claim("I7", "s", True, 1.0, "r", "both")
    monkeypatch.setattr(cp, "_dashpot", lambda s: sentinel)
    s = _PeakSet(_set("beta"), (5.0, 2.0))
    out = cp._mechanisms(s, "beta", _ident())
    assert [c.id for c in out] == ["I1", "M3", "I7"]


class _PeakSet(_Set):
    """A real set whose apparent-mass peak is given by hand."""

    def __init__(self, base: _Set, peak: tuple[float, float]):
        super().__init__(base.m, base.p)
        self.peak = peak

    def am_peak(self):
        return self.peak


def test_M3_reading_by_eigh(monkeypatch):
    # (replaces test_claim_predicates_mutation_guards' margin-only check of M3)
    # second method: undamped modes by scipy's generalized eigh of K_FF, M_FF, strain energy of
    # element j  k_j (d_j phi)^2 / 2, shares of their sum
    s = _set("beta")
    mats = MODEL.matrices(s.p)
    lam, phi = eigh(mats.K_FF, mats.M_FF)
    fn = np.sqrt(lam) / (2 * np.pi)
    d = MODEL.element_deformation_matrix()[:, : MODEL.n_dof]
    k = MODEL.element_stiffness(s.p)
    names = MODEL.element_names
    monkeypatch.setattr(cp, "_dashpot", lambda s: None)
    for f_am in (fn[0] * 1.01, fn[1] * 0.99, fn[2] * 1.02):
        i = int(np.argmin(np.abs(np.log(fn / f_am))))
        u = k * (d @ phi[:, i]) ** 2
        u = u / u.sum()
        ah = u[names.index("a")] + u[names.index("h")]
        top = int(np.argmax(u))
        got = _by_id(c for c in cp._mechanisms(_PeakSet(s, (f_am, 2.0)), "beta", _ident()) if c)
        assert got["M3"].reading == (
            f"the undamped mode nearest the apparent-mass peak ({fn[i]:.2f} Hz) stores more than "
            f"half of its strain energy in a and h: {ah:.2f} (largest: {names[top]} {u[top]:.2f})"
            ". margin: share - 0.5"
        )
        assert got["M3"].margin == pytest.approx(ah - 0.5, abs=1e-9)
        assert got["M3"].applies_to == "beta"


def test_dashpot_reading_lists_every_carried_peak(monkeypatch):
    calls = []

    def pe(m, p, loc, band):
        calls.append((m, p, loc, band))
        carrying = {"midfoot": ("b", "e"), "toes": ("c",)}
        return SimpleNamespace(dashpot_carried=loc in carrying, carrying_elements=carrying.get(loc))

    monkeypatch.setattr(cp, "peak_energy", pe)
    s = _set()
    got = cp._dashpot(s)
    assert [c[2] for c in calls] == ["ankle", "midfoot", "toes"]
    assert all(c[0] is MODEL and c[1] is s.p and c[3] == (10.0, 200.0) for c in calls)
    head = (
        "no ankle, midfoot or toe peak dashpot-carried (biodyn.vibration.energy.peak_energy: an "
        "element on the peak mode's dominant body with w c / k > 10)"
    )
    assert (
        got.reading == head + "; carried: midfoot via b,e; toes via c. margin: +1 holds, -1 fails"
    )
    assert got.statement == (
        "(issue 7) no peak exists only because a dashpot carries a mass on a far too soft spring"
    )
    assert (got.margin, got.holds, got.applies_to) == (-1.0, False, "both")
    monkeypatch.setattr(
        cp, "peak_energy", lambda m, p, loc, band: SimpleNamespace(dashpot_carried=False)
    )
    got = cp._dashpot(s)
    assert got.reading == head + ". margin: +1 holds, -1 fails"
    assert (got.margin, got.holds) == (1.0, True)


def _sole_share(p: np.ndarray) -> np.ndarray:
    """Heel-pad share of the sole force per 2-20 Hz, from a linear solve of the matrices."""
    w = 2 * np.pi * np.arange(2.0, 21.0)
    mats = MODEL.matrices(p)
    z_ff = mats.K_FF - w[:, None, None] ** 2 * mats.M_FF + 1j * w[:, None, None] * mats.C_FF
    z_fc = mats.K_FC - w[:, None, None] ** 2 * mats.M_FC + 1j * w[:, None, None] * mats.C_FC
    y = -np.linalg.solve(z_ff, z_fc)[..., 0]  # free coordinates per unit plate displacement
    d = MODEL.element_deformation_matrix()
    delta = y @ d[:, : MODEL.n_dof].T + d[:, MODEL.n_dof]
    k, c = MODEL.element_stiffness(p), MODEL.element_damping(p)
    force = (k + 1j * w[:, None] * c) * delta
    sole = [MODEL.element_names.index(e) for e in "efg"]
    # Newton on the whole body: the soles' forces add up to the plate reaction w^2 M |AM|
    am = np.abs(biodyn.frequency_response(MODEL, w / (2 * np.pi), p).apparent_mass)
    assert np.abs(force[:, sole].sum(axis=1)) == pytest.approx(
        w**2 * float(MODEL.static_mass(p)) * am, rel=1e-9
    )
    f = np.abs(force[:, sole])
    return f[:, 0] / f.sum(axis=1)


def _element_set() -> _Set:
    return _set(
        k_b=9e5, k_c=8e5, k_d=2e5, k_e=1e5, k_f=4e5, k_g=2e5,
        c_b=50.0, c_c=60.0, c_d=70.0, c_e=300.0, c_f=100.0, c_g=150.0,
    )  # fmt: skip


def test_element_readings_word_for_word():
    s = _element_set()
    out = cp._elements(s, "beta")
    assert [c.id for c in out][:6] == ["D3", "D4-sole", "D4-ligament", "D4b", "D8", "M2"]
    assert [c.id for c in out][6:] == [c.id for c in cp._upper_body(s, "beta")]
    got = _by_id(out)
    assert got["D3"].reading == (
        "k_e + k_f + k_g = 7e+05 N/m within a decade of 2.4e5. margin: 1 - |log10 ratio|"
    )
    # ln 4, ln 2, ln 3, ln 1.5
    assert got["D4-sole"].reading == (
        "sole reading (the plantar tissue in contact: midfoot contact f against the rearfoot e "
        "and the toes g; absorbing capability = the damping coefficient, the Table 2 quantity): "
        "k_f > k_e +1.39, k_f > k_g +0.69, c_f < c_e +1.10, c_f < c_g +0.41. margin: smallest "
        "log ratio"
    )
    # ln 9, ln 9/4, ln 8, ln 2; ln 300/50, ln 100/50, ln 300/60, ln 100/60
    assert got["D4-ligament"].reading == (
        "the project's old reading (midfoot = the arch ligaments b, c against the soles e, f): "
        "k_b > k_e +2.20, k_b > k_f +0.81, k_c > k_e +2.08, k_c > k_f +0.69, c_b < c_e +1.79, "
        "c_b < c_f +0.69, c_c < c_e +1.61, c_c < c_f +0.51. margin: smallest log ratio"
    )
    assert got["D4-ligament"].margin == pytest.approx(np.log(100 / 60), rel=1e-12)
    # ln 1e5 / 9e5, ln 50 / 300
    assert got["D4b"].reading == (
        "the sole elements in contact (e, f, g) stiffer and less damped than the foot's inner "
        "elements (b, c, d): min k_efg > max k_bcd -2.20, max c_efg < min c_bcd -1.79. margin: "
        "smallest log ratio"
    )
    tot = float(MODEL.static_mass(s.p))
    assert got["M2"].reading == (
        f"static mass of the model {tot:.4f} kg = 70.1 / 2 kg to 2e-4 kg. margin: kg"
    )
    assert {got[i].applies_to for i in ("D3", "D4-sole", "D4-ligament", "D4b", "D8", "M2")} == {
        "both"
    }
    assert (
        got["D4-sole"].statement
        == got["D4-ligament"].statement
        == (
            "the midfoot was stiffer and had lower absorbing capability than the rearfoot and the "
            "forefoot (Table 2)"
        )
    )


@pytest.mark.parametrize("role", ["alpha", "beta"])
def test_D8_share_against_a_linear_solve_of_the_matrices(role):
    for s in (_set(role), _element_set()):
        share = _sole_share(s.p)
        got = _by_id(cp._elements(s, role))["D8"]
        assert got.margin == pytest.approx(share.min() - 0.5, abs=1e-9)
        assert got.reading == (
            "heel pad e carries more than half of the sole force at every 2-20 Hz: min share "
            f"{share.min():.2f}. margin: share - 0.5"
        )


def test_upper_body_readings_word_for_word():
    got = _by_id(
        cp._upper_body(_set(k_a=0.5 * RK, c_a=0.25 * RC, k_h=3 * RK, c_h=0.05 * RC), "alpha")
    )
    assert list(got) == ["D5", "D6"]
    assert got["D5"].reading == (
        f"k_h, c_h within a decade of the {STAND}: k_h 3 x ref, c_h 0.05 x ref (alpha's k_a, c_a "
        "are lower: D6). margin: 1 - largest |log10 ratio|"
    )
    assert got["D6"].reading == (
        f"k_a 0.5 x ref, c_a 0.25 x ref, both < 1 ({STAND}). margin: smallest log ratio"
    )
    s = _set(
        k_a=0.5 * RK, c_a=2 * RC, k_h=3 * RK, c_h=4 * RC,
        k_e=1e5, k_f=2e5, k_g=5e5, k_b=3e5, k_c=4.5e5,
    )  # fmt: skip
    got = _by_id(cp._upper_body(s, "beta"))
    assert list(got) == ["D5", "D7", "D7'", "D15"]
    assert got["D5"].reading == (
        f"k_a, k_h, c_a, c_h within a decade of the {STAND}: k_a 0.5 x ref, k_h 3 x ref, c_a 2 x "
        "ref, c_h 4 x ref. margin: 1 - largest |log10 ratio|"
    )
    assert got["D7"].reading == "k_h 3 x REF_K, within a decade. margin: 1 - |log10 ratio|"
    assert got["D7'"].reading == (
        f"k_a 0.5 x ref, c_a 2 x ref, c_h 4 x ref, all > 1 ({STAND}). margin: smallest log ratio"
    )
    # ln 5, ln 2.5, ln 1.5
    assert got["D15"].reading == (
        "k_g > k_e +1.61, k_g > k_f +0.92, k_c > k_b +0.41. margin: smallest log ratio"
    )
    assert got["D5"].applies_to == "both"


def test_apparent_mass_readings_word_for_word():
    class Peak:
        def __init__(self, f, a):
            self.peak = (f, a)

        def am_peak(self):
            return self.peak

    (r6,) = cp._apparent_mass(Peak(0.8, 1.0), "alpha")
    assert r6.reading == (
        "normalized apparent-mass peak at 0.80 Hz (0.01 Hz grid) below 1 Hz. margin: log(1 Hz / "
        "peak)"
    )
    (r8,) = cp._apparent_mass(Peak(5.0, 2.0), "beta")
    assert r8.reading == (
        "apparent-mass peak 5.00 Hz in 4.5-6.5 Hz (standing subjects) with modulus 2.00 in 1.3-2.5 "
        "(ours: a damped resonance). margin: smallest log clearance"
    )
    # the peak 1 Hz exactly: R6 does not hold (margin 0)
    (r6,) = cp._apparent_mass(Peak(1.0, 1.0), "alpha")
    assert r6.margin == 0.0 and r6.holds is False


def _lowest_mode_relative_motion(p: np.ndarray) -> float:
    mats = MODEL.matrices(p)
    _, phi = eigh(mats.K_FF, mats.M_FF)
    cn = MODEL.coordinate_names
    ib, ic = cn.index("y_B"), cn.index("y_C")
    return float(abs(phi[ib, 0] - phi[ic, 0]) / abs(phi[ic, 0]))


def test_cross_readings_word_for_word():
    a = _set("alpha")
    up = {n: a[n] * 2.0 for n in ("k_a", "k_b", "k_c", "k_d", "k_e", "k_f", "k_g")}
    damp = {n: a[n] * 3.0 for n in ("c_a", "c_b", "c_c", "c_d", "c_f", "c_g", "c_h")}
    b = _set("alpha", **up, **damp, c_e=a["c_e"] * 0.5, k_h=a["k_h"] / 1000.0)
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (5.0, 2.0))))
    assert list(got) == ["R2", "R3", "R3'", "D9", "D11", "D12", "D16"]
    tail = " (beta / alpha). margin: smallest log ratio beyond 1.001"
    assert got["R3"].reading == (
        "every damping but the heel pad's higher in beta: c_a 3, c_b 3, c_c 3, c_d 3, c_f 3, "
        "c_g 3, c_h 3" + tail
    )
    assert got["R3"].margin == pytest.approx(np.log(3.0) - np.log(1.001), rel=1e-12)
    assert got["R3'"].reading == (
        "c_e (the rearfoot sole) lower in beta: beta / alpha 0.5. margin: log ratio"
    )
    assert got["D9"].reading == (
        "b, c (ligaments) and d (plantar aponeurosis) stiffer and more damped in beta: k_b 2, "
        "k_c 2, k_d 2, c_b 3, c_c 3, c_d 3" + tail
    )
    assert got["D9"].margin == pytest.approx(np.log(2.0) - np.log(1.001), rel=1e-12)
    # k_h 1000 x higher in alpha: the relative motion of m_b, m_c (eigh) decides D11
    rel = _lowest_mode_relative_motion(a.p)
    assert got["D11"].margin == pytest.approx(np.log(0.1 / rel), rel=1e-6)
    assert got["D11"].reading == (
        f"k_h(alpha) / k_h(beta) 1e+03 > 1 and m_b, m_c moving as one in alpha's lowest mode "
        f"(relative motion {rel:.3g} < 0.1). margin: smallest log ratio"
    )
    assert got["D12"].reading == (
        "beta's peak 5.00 Hz in 4.5-6.5 Hz, alpha's 0.80 Hz below 1 Hz (R6, R8). margin: "
        "smallest log clearance"
    )
    assert got["D16"].reading.startswith("the substitution moves beta's midfoot |T| by ")
    assert got["D16"].reading.endswith(
        " rms (>= 0.01) (beta's curves stand in for the data it fits). margin: smallest log ratio"
    )
    assert {c.applies_to for c in got.values()} == {"alpha+beta"}


def test_D16_reading_numbers_are_the_rms_changes():
    a = _set("alpha")
    b = _set("beta")
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (5.0, 2.0))))["D16"]
    sub = b.p.copy()
    for n in ("k_c", "k_g"):
        sub[NAMES.index(n)] = a[n]
    ft, fam = np.arange(10.0, 101.0), np.arange(2.0, 21.0)
    j = MODEL.output_names.index("midfoot")
    tb = np.abs(biodyn.frequency_response(MODEL, ft, b.p).transmissibility[:, j])
    ts = np.abs(biodyn.frequency_response(MODEL, ft, sub).transmissibility[:, j])
    ab = np.abs(biodyn.frequency_response(MODEL, fam, b.p).apparent_mass)
    as_ = np.abs(biodyn.frequency_response(MODEL, fam, sub).apparent_mass)
    dm, da = np.sqrt(np.mean((ts - tb) ** 2)), np.sqrt(np.mean((as_ - ab) ** 2))
    assert got.reading == (
        f"the substitution moves beta's midfoot |T| by {dm:.3g} rms (>= 0.05) and |AM| by "
        f"{da:.3g} rms (>= 0.01) (beta's curves stand in for the data it fits). margin: smallest "
        "log ratio"
    )


def _fake_response(curve):
    def fr(m, f, p, locations=()):
        return SimpleNamespace(transmissibility=np.stack([curve(f)] * len(locations), axis=1))

    return fr


@pytest.mark.parametrize(
    ("curve", "edge"), [(lambda f: f / 20.0, 200.0), (lambda f: 100.0 / f, 10.0)]
)
def test_goggins_reads_the_largest_value_on_the_whole_10_200_Hz_grid(monkeypatch, curve, edge):
    # a monotonic |T| peaks at the grid's end: 10 at 200 Hz, or 10 at 10 Hz; no local maximum
    monkeypatch.setattr(cp, "frequency_response", _fake_response(curve))
    got = _by_id(cp._goggins(_set(), "alpha"))
    bands = {"ankle": (16.0, 39.0), "midfoot": (51.0, 84.0), "toes": (99.0, 147.0)}
    for loc, (lo, hi) in bands.items():
        c = got[f"G-{loc}"]
        want = np.log(hi / edge) if edge > hi else np.log(edge / lo)
        assert c.margin == pytest.approx(want - 0.02, rel=1e-12), loc
        assert c.reading == (
            f"largest |T| over 10-200 Hz at {edge:.1f} Hz (|T| 10), at least 2 % (log) inside the "
            "band, |T| > 1, and no out-of-band local max above 0.9 x it (none). margin: smallest "
            "of the log clearances"
        )
        assert c.statement == f"{loc} resonance in the Goggins et al. (2019) band {lo:g}-{hi:g} Hz"
        assert c.applies_to == "alpha"


def test_goggins_reading_with_an_out_of_band_peak_on_the_documented_grid(monkeypatch):
    # one narrow in-band peak at 25 Hz, one wide out-of-band peak at 150 Hz; both read on the
    # grid point nearest them
    def curve(f):
        return 3.0 / (1 + ((f - 25.0) / 0.5) ** 2) + 2.0 / (1 + ((f - 150.0) / 5.0) ** 2)

    monkeypatch.setattr(cp, "frequency_response", _fake_response(curve))
    got = _by_id(cp._goggins(_set(), "both"))["G-ankle"]
    t = curve(GRID)
    i = int(np.argmin(np.abs(GRID - 25.0)))
    io = int(np.argmin(np.abs(GRID - 150.0)))
    fp, hp, ho = GRID[i], t[i], t[io]
    want = min(np.log(fp / 16) - 0.02, np.log(39 / fp) - 0.02, np.log(0.9 * hp / ho), np.log(hp))
    assert got.margin == pytest.approx(want, rel=1e-12)
    assert got.reading == (
        f"largest |T| over 10-200 Hz at {fp:.1f} Hz (|T| {hp:.3g}), at least 2 % (log) inside "
        f"the band, |T| > 1, and no out-of-band local max above 0.9 x it (largest out-of-band "
        f"local max {ho:.3g} at {GRID[io]:.1f} Hz). margin: smallest of the log clearances"
    )


def test_R9_averages_10_to_100_Hz_only_on_a_finer_grid(monkeypatch):
    # a study on a grid past 100 Hz (9.5, 10, 55, 100, 100.5 Hz): the two ends are left out
    f = np.array([9.5, 10.0, 55.0, 100.0, 100.5])
    sd = np.array([[5.0, 0.1, 0.2, 0.3, 5.0], [5.0, 0.2, 0.3, 0.4, 5.0]]).T
    nominal = np.exp(-1j * np.outer(np.linspace(0.1, 2.0, 5), [1.0, 1.0]))
    tab = SimpleNamespace(
        t_frequency_hz=f[1:4], t_modulus=np.full((2, 3), 0.2), t_phase=np.full((2, 3), 0.1)
    )
    study = SimpleNamespace(
        frequency_hz=f,
        locations=("ankle", "toes"),
        t_spread=SimpleNamespace(modulus_sd=sd),
        cov={"sd_over_mean": tab},
        nominal_transmissibility=nominal,
    )
    monkeypatch.setattr(cp, "monte_carlo", lambda m, p, n, sd, seed: study)
    monkeypatch.setattr(cp, "MonteCarloResult", SimpleNamespace)
    got = _by_id(cp._monte_carlo(_set(), "beta", 5, 1))["R9"]
    assert got.margin == pytest.approx(0.52 - 0.3, rel=1e-12)  # toes: (0.2 + 0.3 + 0.4) / 3
    assert "ankle 0.200, toes 0.300. margin" in got.reading


def test_R8_modulus_upper_bound_and_D12_alpha_term_decide_when_nearest():
    class Peak:
        def __init__(self, f, a):
            self.peak = (f, a)

        def am_peak(self):
            return self.peak

    # modulus 2.45 under 2.5: log(2.5 / 2.45) is the smallest clearance of R8
    (r8,) = cp._apparent_mass(Peak(5.0, 2.45), "beta")
    assert r8.margin == pytest.approx(np.log(2.5 / 2.45), rel=1e-12)
    # alpha's peak at 0.95 Hz: log(1 / 0.95) is below beta's clearances at 5.5 Hz
    a, b = _set("alpha"), _set("beta")
    got = _by_id(cp._cross(_PeakSet(a, (0.95, 1.0)), _PeakSet(b, (5.5, 2.0))))
    assert got["D12"].margin == pytest.approx(np.log(1 / 0.95), rel=1e-12)


def test_D16_rms_over_10_100_and_2_20_Hz_from_hand_made_responses(monkeypatch):
    # the substituted set differs from beta by 1 at 10 and 100 Hz (|T| midfoot) and at 2 and
    # 20 Hz (|AM|) only: dm = sqrt(2 / 91), da = sqrt(2 / 19); dm decides the margin
    a, b = _set("alpha"), _set("beta")

    def fr(m, f, p):
        f = np.asarray(f, dtype=float)
        sub = not np.array_equal(p, b.p)
        t = 1.0 + sub * np.isin(f, (10.0, 100.0))
        am = 1.0 + sub * np.isin(f, (2.0, 20.0))

        def location(name):
            assert name == "midfoot"
            return t

        return SimpleNamespace(location=location, apparent_mass=am)

    monkeypatch.setattr(cp, "frequency_response", fr)
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (5.0, 2.0))))["D16"]
    dm, da = np.sqrt(2 / 91), np.sqrt(2 / 19)
    assert got.margin == pytest.approx(min(np.log(dm / 0.05), np.log(da / 0.01)), rel=1e-12)
    assert got.margin == pytest.approx(np.log(dm / 0.05), rel=1e-12)
    assert f"|T| by {dm:.3g} rms (>= 0.05) and |AM| by {da:.3g} rms" in got.reading


def test_D11_reads_the_lowest_mode_of_the_given_alpha():
    # an alpha that is not the model's default set: its own lowest mode (eigh) decides
    a0 = _set("alpha")
    a = _set("alpha", k_h=a0["k_h"] * 0.05, k_a=a0["k_a"] * 3.0)
    b = _set("alpha", k_h=a["k_h"] * 1e-4, k_c=a["k_c"] * 2, k_g=a["k_g"] * 2)  # D16 finite
    rel = _lowest_mode_relative_motion(a.p)
    assert rel != pytest.approx(_lowest_mode_relative_motion(a0.p), rel=1e-3)
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (5.0, 2.0))))["D11"]
    assert got.margin == pytest.approx(
        min(np.log(1e4) - np.log(1.001), np.log(0.1 / rel)), rel=1e-6
    )
    assert f"(relative motion {rel:.3g} < 0.1)" in got.reading


def test_goggins_small_out_of_band_peak_and_the_set_passed(monkeypatch):
    # an out-of-band local maximum of 0.5 (below 1) is still the one reported; the response is
    # asked of the set checked, at the three band locations
    seen = []

    def curve(f):
        return 3.0 / (1 + ((f - 25.0) / 0.5) ** 2) + 0.5 / (1 + ((f - 150.0) / 5.0) ** 2)

    def fr(m, f, p, locations=()):
        seen.append((m, p, locations))
        return _fake_response(curve)(m, f, p, locations)

    monkeypatch.setattr(cp, "frequency_response", fr)
    s = _set("alpha", k_a=300.0)
    got = _by_id(cp._goggins(s, "both"))["G-ankle"]
    assert len(seen) == 1 and seen[0][0] is MODEL and seen[0][1] is s.p
    assert seen[0][2] == ("ankle", "midfoot", "toes")
    io = int(np.argmin(np.abs(GRID - 150.0)))
    ho = curve(GRID)[io]
    assert f"(largest out-of-band local max {ho:.3g} at {GRID[io]:.1f} Hz)" in got.reading


def test_C1_k_lower_bound_decides_when_nearest():
    # k_e 6e3 N/m, 20 % above the soles' cited lower bound of 5e3 N/m; every other k far inside
    s = _set(k_b=2e6, k_c=3e6, k_d=np.sqrt(1.026e5 * 3.047e5), k_e=6e3, k_f=5e4, k_g=6e4)
    assert _by_id(cp._ranges(s))["C1-k"].margin == pytest.approx(np.log(1.2), rel=1e-12)


def test_D8_includes_2_Hz():
    # a stiff leg spring on alpha puts the heel pad's smallest share at 2 Hz, the window's start
    s = _set("alpha", k_a=1e6)
    share = _sole_share(s.p)
    assert int(np.argmin(share)) == 0
    got = _by_id(cp._elements(s, "alpha"))["D8"]
    assert got.margin == pytest.approx(share.min() - 0.5, abs=1e-9)


def test_D8_statement_is_the_catalogue_row():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "models" / "fas7_claims.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| D8 |"))
    cell = row.split(" | ")[1]  # "quote" (source)
    got = _by_id(cp._elements(_set(), "beta"))["D8"]
    assert got.statement == cell.replace('"', "")


def test_M2_static_mass_of_the_set_itself():
    # 1 kg more on m_c: the static mass is the sum of the masses, 35.05 + 1 kg
    s = _set("beta", m_c=_set("beta")["m_c"] + 1.0)
    got = _by_id(cp._elements(s, "beta"))["M2"]
    assert got.margin == pytest.approx(2e-4 - 1.0, abs=1e-3)
    assert "static mass of the model 36.05" in got.reading


def test_D11_on_an_alpha_whose_lowest_mode_is_the_foot():
    # a stiff leg spring: alpha's lowest mode is a foot rotation in which y_C is not the
    # largest coordinate; the relative motion of m_b, m_c (eigh, scale-free) still decides
    a = _set("alpha", k_a=1e6)
    b = _set("alpha", k_h=a["k_h"] * 1e-4, k_c=a["k_c"] * 2, k_g=a["k_g"] * 2)
    rel = _lowest_mode_relative_motion(a.p)
    assert 0.1 < rel < 1.0
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (5.0, 2.0))))["D11"]
    assert got.margin == pytest.approx(np.log(0.1 / rel), rel=1e-6)
    assert got.holds is False
