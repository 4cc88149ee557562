"""Guards of ``biodyn.uncertainty._claim_predicates`` found by mutation testing.

docs/testing.md, "Mutation runs of 24 Dec 2026 (m18-pred)". Each predicate is fed a set whose
margin follows by hand from the catalogue's reading (``docs/models/fas7_claims.md``): log
distances inside the cited ranges, log ratios of two parameters, a hand-built transmissibility
with known peaks for the Goggins bands, a hand-built apparent-mass peak for R6/R8/D12, and a
hand-built Monte Carlo table with a known nominal lag for the restricted COV cells.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import biodyn
from biodyn.uncertainty import _claim_predicates as cp
from biodyn.uncertainty._claim_types import _Set

MODEL = biodyn.models.fas7()
NAMES = MODEL.parameter_names


def _set(role: str = "beta", **values: float) -> _Set:
    p = np.asarray(MODEL._as_params(role), dtype=float).copy()
    for n, v in values.items():
        p[NAMES.index(n)] = v
    return _Set(MODEL, p)


def _by_id(claims):
    return {c.id: c for c in claims}


def test_C1_k_margin_is_the_log_distance_inside_the_nearest_cited_bound():
    # k_d 1e6 N/m is above Kitaoka's 3.047e5: margin log(3.047e5 / 1e6) < 0
    got = _by_id(cp._ranges(_set(k_d=1e6)))["C1-k"]
    assert got.margin == pytest.approx(np.log(3.047e5 / 1e6), rel=1e-12)
    assert got.holds is False and got.applies_to == "both"
    # every k well inside: the nearest bound of the set decides
    s = _set(k_b=1e6, k_c=1e6, k_d=np.sqrt(1.026e5 * 3.047e5), k_e=7e4, k_f=7e4, k_g=7e4)
    want = min(np.log(np.sqrt(3.047e5 / 1.026e5)), np.log(7e4 / 5e3), np.log(1e6 / 1e5))
    assert _by_id(cp._ranges(s))["C1-k"].margin == pytest.approx(want, rel=1e-12)


def test_loss_factor_margins_are_log_distances_inside_the_tissue_ranges():
    # loss factor w c / k at sqrt(10 x 100) Hz; set every sole to 0.3 and one ligament to 0.2
    w = 2 * np.pi * np.sqrt(1000.0)
    k = 1e5
    s = _set(
        k_e=k, k_f=k, k_g=k, c_e=0.3 * k / w, c_f=0.3 * k / w, c_g=0.5 * k / w,
        k_b=k, k_c=k, k_d=k, c_b=0.08 * k / w, c_c=0.08 * k / w, c_d=0.2 * k / w,
    )  # fmt: skip
    lo_s, hi_s = 0.1243889346667722, 0.8312886283808089  # 18 % and 79 % energy loss
    hi_l = 0.13365497983407787  # 19 % energy loss (the lower bound, 7 %, is 0.046)
    got = _by_id(cp._ranges(s))
    # e, f 0.3 and g 0.5: the nearest bound is g's upper one
    assert got["L-sole"].margin == pytest.approx(
        min(np.log(0.3 / lo_s), np.log(hi_s / 0.5)), rel=1e-9
    )
    assert got["L-sole"].holds is True
    assert got["L-ligament"].margin == pytest.approx(np.log(hi_l / 0.2), rel=1e-9)
    assert got["L-ligament"].holds is False
    assert "ligament, tendon, fascia range 0.046-0.134" in got["L-ligament"].reading
    assert "heel pad / plantar tissue range 0.124-0.831" in got["L-sole"].reading
    assert "sole is viscoelastic tissue" in got["L-sole"].statement
    assert "ligaments and tendon are lightly damped" in got["L-ligament"].statement
    assert {c.applies_to for c in got.values()} == {"both"}


def test_sole_order_margins_are_the_smallest_log_ratio():
    s = _set(k_e=1e5, k_f=4e5, k_g=2e5, c_e=300.0, c_f=100.0, c_g=150.0)
    got = _by_id(cp._elements(s, "beta"))
    assert got["D3"].margin == pytest.approx(1 - abs(np.log10(7e5 / 2.4e5)), rel=1e-12)
    assert got["D4-sole"].margin == pytest.approx(min(np.log(2.0), np.log(1.5)), rel=1e-12)
    s = _set(k_e=1e5, k_f=4e5, k_g=2e5, c_e=300.0, c_f=100.0, c_g=90.0)
    assert _by_id(cp._elements(s, "beta"))["D4-sole"].margin == pytest.approx(np.log(0.9))


def test_ligament_and_skin_order_margins():
    s = _set(
        k_b=9e5, k_c=8e5, k_d=2e5, k_e=1e5, k_f=2e5, k_g=3e5,
        c_b=50.0, c_c=60.0, c_d=70.0, c_e=40.0, c_f=30.0, c_g=20.0,
    )  # fmt: skip
    got = _by_id(cp._elements(s, "beta"))
    # k_b, k_c over k_e, k_f: smallest 8e5 / 2e5; c_e, c_f over c_b, c_c: smallest 30 / 60
    assert got["D4-ligament"].margin == pytest.approx(np.log(30.0 / 60.0), rel=1e-12)
    # min k_efg 1e5 over max k_bcd 9e5; min c_bcd 50 over max c_efg 40
    assert got["D4b"].margin == pytest.approx(np.log(1e5 / 9e5), rel=1e-12)
    s = _set(
        k_b=2e5, k_c=2e5, k_d=2e5, k_e=6e5, k_f=5e5, k_g=4e5,
        c_b=50.0, c_c=60.0, c_d=70.0, c_e=40.0, c_f=30.0, c_g=20.0,
    )  # fmt: skip
    got = _by_id(cp._elements(s, "beta"))
    assert got["D4b"].margin == pytest.approx(min(np.log(2.0), np.log(50.0 / 40.0)), rel=1e-12)
    assert got["D4-ligament"].margin == pytest.approx(np.log(2e5 / 6e5), rel=1e-12)  # k_b / k_e


def test_static_mass_margin_is_in_kg():
    s = _set()
    tot = float(MODEL.static_mass(s.p))
    got = _by_id(cp._elements(s, "beta"))["M2"]
    assert got.margin == pytest.approx(2e-4 - abs(tot - 70.1 / 2), abs=1e-12)


def test_upper_body_margins_against_the_standing_body_stand_in():
    # REF_K = (2 pi 5)^2 35.05, REF_C = 2 0.475 sqrt(REF_K 35.05)
    rk = (2 * np.pi * 5.0) ** 2 * 35.05
    rc = 2 * 0.475 * np.sqrt(rk * 35.05)
    s = _set(k_a=0.5 * rk, c_a=0.25 * rc, k_h=3 * rk, c_h=0.05 * rc)
    got = _by_id(cp._elements(s, "alpha"))
    assert got["D5"].margin == pytest.approx(1 - np.log10(20.0), rel=1e-9)  # k_h, c_h only
    assert got["D6"].margin == pytest.approx(np.log(2.0), rel=1e-9)  # min(-ln 0.5, -ln 0.25)
    assert got["D6"].applies_to == "alpha" and "D7" not in got
    got = _by_id(cp._elements(_set(k_a=0.5 * rk, c_a=2 * rc, k_h=3 * rk, c_h=4 * rc), "beta"))
    assert got["D5"].margin == pytest.approx(1 - np.log10(4.0), rel=1e-9)  # all four
    assert got["D7"].margin == pytest.approx(1 - np.log10(3.0), rel=1e-9)
    assert got["D7'"].margin == pytest.approx(np.log(0.5), rel=1e-9)
    assert {got[i].applies_to for i in ("D7", "D7'", "D15")} == {"beta"} and "D6" not in got


def test_D15_margin_is_the_smallest_forefoot_log_ratio():
    s = _set(k_e=1e5, k_f=2e5, k_g=5e5, k_b=3e5, k_c=4.5e5)
    assert _by_id(cp._upper_body(s, "beta"))["D15"].margin == pytest.approx(np.log(1.5))
    s = _set(k_e=1e5, k_f=2e5, k_g=2.2e5, k_b=3e5, k_c=9e5)
    assert _by_id(cp._upper_body(s, "beta"))["D15"].margin == pytest.approx(np.log(1.1))


class _Peak:
    """A set whose apparent-mass peak is given by hand."""

    def __init__(self, f: float, a: float):
        self.peak = (f, a)

    def am_peak(self):
        return self.peak


@pytest.mark.parametrize(("f", "a"), [(5.0, 2.0), (4.6, 1.4), (6.3, 2.4), (7.0, 1.2)])
def test_R8_and_R6_margins_are_log_clearances_of_the_peak(f, a):
    (r8,) = cp._apparent_mass(_Peak(f, a), "beta")
    want = min(np.log(f / 4.5), np.log(6.5 / f), np.log(a / 1.3), np.log(2.5 / a))
    assert r8.id == "R8" and r8.margin == pytest.approx(want, rel=1e-12)
    assert r8.applies_to == "beta"
    (r6,) = cp._apparent_mass(_Peak(0.8, a), "alpha")
    assert r6.id == "R6" and r6.margin == pytest.approx(np.log(1 / 0.8), rel=1e-12)
    assert r6.applies_to == "alpha"


def _fake_response(peaks):
    """frequency_response stand-in: per location a sum of Lorentzian peaks (f0, height, width)."""

    def fr(m, f, p, locations=()):
        t = np.zeros((f.size, len(locations)))
        for j, loc in enumerate(locations):
            for f0, h, w in peaks[loc]:
                t[:, j] += h / (1 + ((f - f0) / w) ** 2)
        return SimpleNamespace(transmissibility=t)

    return fr


def test_goggins_margins_from_a_hand_built_transmissibility(monkeypatch):
    # bands: ankle 16-39, midfoot 51-84, toes 99-147 Hz; grid 10-200 Hz, log step 7.5e-4
    peaks = {
        "ankle": [(25.0, 3.0, 0.5), (150.0, 2.0, 0.5)],  # out-of-band max 2 / 3 of the peak
        "midfoot": [(52.0, 4.0, 0.3)],  # 52 Hz: log(52 / 51) - 0.02 < 0
        "toes": [(120.0, 0.8, 1.0)],  # |T| < 1
    }
    monkeypatch.setattr(cp, "frequency_response", _fake_response(peaks))
    got = _by_id(cp._goggins(_set(), "both"))
    tol = 1e-3  # the grid's log step, 7.5e-4, on a peak's frequency
    want = min(np.log(25 / 16) - 0.02, np.log(39 / 25) - 0.02, np.log(0.9 * 3 / 2), np.log(3))
    assert got["G-ankle"].margin == pytest.approx(want, abs=tol)
    assert "at 150.0 Hz" in got["G-ankle"].reading
    assert got["G-midfoot"].margin == pytest.approx(np.log(52 / 51) - 0.02, abs=tol)
    assert got["G-midfoot"].holds is False
    assert got["G-toes"].margin == pytest.approx(np.log(0.8), abs=tol)
    assert "(none)" in got["G-toes"].reading
    # an out-of-band local maximum above 0.9 x the peak fails the band
    peaks["ankle"] = [(25.0, 3.0, 0.5), (90.0, 2.9, 0.5)]
    got = _by_id(cp._goggins(_set(), "both"))
    assert got["G-ankle"].margin == pytest.approx(np.log(0.9 * 3 / 2.9), abs=tol)
    assert got["G-ankle"].applies_to == "both"


def test_cross_margins_are_log_ratios_beyond_1_001():
    a = _set("alpha")
    up = {n: a[n] * 1.5 for n in ("k_a", "k_b", "k_c", "k_d", "k_e", "k_f")}
    b = _set("alpha", **up, c_e=a["c_e"] * 0.5, k_g=a["k_g"] * 1.0005)
    got = _by_id(cp._cross(a, b))
    # every k but k_h x1.5 except k_g (x1.0005 < 1.001): R2 fails by the latter
    assert got["R2"].margin == pytest.approx(np.log(1.0005) - np.log(1.001), rel=1e-9)
    assert got["R3'"].margin == pytest.approx(np.log(2.0) - np.log(1.001), rel=1e-12)
    assert got["R3"].margin == pytest.approx(-np.log(1.001), rel=1e-9)  # equal dampings
    assert {c.applies_to for c in got.values()} == {"alpha+beta"}
    # the ratios printed are beta / alpha themselves: 1.5 and 1.0005 (1 to 3 digits)
    assert got["R2"].reading == (
        "every stiffness but k_h (higher in alpha by D11) higher in beta: k_a 1.5, k_b 1.5, k_c 1.5, "
        "k_d 1.5, k_e 1.5, k_f 1.5, k_g 1 (beta / alpha). margin: smallest log ratio beyond 1.001"
    )
    assert got["R3"].reading.startswith("every damping but the heel pad's higher in beta: c_a 1, ")


def _fake_mc(lag_rows, t_mod, t_ph):
    f = np.array([10.0, 20.0, 40.0, 80.0, 100.0])
    nominal = np.exp(-1j * np.asarray(lag_rows, dtype=float).T)  # (frequencies, locations)
    tab = SimpleNamespace(t_frequency_hz=f[[0, 2, 4]], t_modulus=t_mod, t_phase=t_ph)
    return SimpleNamespace(
        frequency_hz=f, nominal_transmissibility=nominal, cov={"sd_over_mean": tab}
    )


def test_cov_cells_read_the_nominal_lag_at_the_cov_frequencies():
    # lag grows past pi along frequency: unwrapped, not folded back into (-pi, pi]
    lags = [[0.1, 0.6, 1.5, 2.8, 3.6], [0.0, 0.2, 0.4, 0.45, 0.7]]
    mod = np.arange(6.0).reshape(2, 3)
    mc = _fake_mc(lags, mod, 2 * mod)
    m, p, lag = cp._cov_cells(mc)
    assert m == pytest.approx(mod) and p == pytest.approx(2 * mod)
    assert lag == pytest.approx(np.array([[0.1, 1.5, 3.6], [0.0, 0.4, 0.7]]), abs=1e-12)


def test_I1_and_D2_margins_from_given_effects(monkeypatch):
    monkeypatch.setattr(cp, "_dashpot", lambda s: None)
    ident = {n: 0.5 for n in NAMES if n[:2] in ("k_", "c_")}
    ident.update(k_f=0.01, c_b=1e-4, c_c=1e-4, c_d=1e-4, k_e=0.08)
    got = _by_id(c for c in cp._mechanisms(_set("alpha"), "alpha", ident) if c is not None)
    # the ligament dampings are reported, not required: the weakest is k_f
    assert got["I1"].margin == pytest.approx(np.log(0.01 / 0.02), rel=1e-12)
    assert "weakest k_f" in got["I1"].reading and "below: k_f" in got["I1"].reading
    assert got["D2-matters"].margin == pytest.approx(np.log(0.08 / 0.02), rel=1e-12)
    assert got["D2-matters"].applies_to == "alpha" and "M3" not in got
    ident["k_f"] = 0.5
    got = _by_id(c for c in cp._mechanisms(_set("alpha"), "alpha", ident) if c is not None)
    assert (
        got["I1"].margin == pytest.approx(np.log(0.08 / 0.02)) and "below" not in got["I1"].reading
    )


def test_identifiability_is_the_rms_change_of_one_parameter_at_a_time():
    # second path: one parameter vector at a time instead of the batch
    s = _set()
    got = cp._identifiability(s)
    ft, fa = np.arange(10.0, 101.0), np.arange(2.0, 21.0)
    t0 = np.abs(biodyn.frequency_response(MODEL, ft, s.p).transmissibility)
    a0 = np.abs(biodyn.frequency_response(MODEL, fa, s.p).apparent_mass)
    for n in ("k_a", "k_e", "c_g", "c_h"):
        p = s.p.copy()
        p[NAMES.index(n)] *= 1.5
        t = np.abs(biodyn.frequency_response(MODEL, ft, p).transmissibility)
        a = np.abs(biodyn.frequency_response(MODEL, fa, p).apparent_mass)
        d_t = np.sqrt(np.mean((t - t0) ** 2, axis=0)).max()
        d_a = np.sqrt(np.mean((a - a0) ** 2))
        assert got[n] == pytest.approx(max(d_t, d_a), rel=1e-9), n
    assert sorted(got) == sorted(n for n in NAMES if n[:2] in ("k_", "c_"))


@pytest.mark.parametrize("carried", [(), ("midfoot",)])
def test_I7_is_plus_one_unless_a_peak_is_dashpot_carried(monkeypatch, carried):
    def pe(m, p, loc, band):
        assert band == (10.0, 200.0)
        return SimpleNamespace(dashpot_carried=loc in carried, carrying_elements=("b", "e"))

    monkeypatch.setattr(cp, "peak_energy", pe)
    got = cp._dashpot(_set())
    assert got.id == "I7" and got.margin == (-1.0 if carried else 1.0)
    assert ("carried: midfoot via b,e" in got.reading) == bool(carried)


def _fake_study(sd_rows, mod, ph, lags):
    f = np.array([5.0, 10.0, 40.0, 100.0, 150.0])
    n_loc = len(mod)
    nominal = np.exp(-1j * np.asarray(lags, dtype=float).T)
    tab = SimpleNamespace(t_frequency_hz=f[1:4], t_modulus=np.asarray(mod), t_phase=np.asarray(ph))
    return SimpleNamespace(
        frequency_hz=f,
        locations=("ankle", "midfoot", "toes")[:n_loc],
        t_spread=SimpleNamespace(modulus_sd=np.asarray(sd_rows, dtype=float).T),
        cov={"sd_over_mean": tab},
        nominal_transmissibility=nominal,
    )


@pytest.mark.parametrize("role", ["alpha", "beta"])
def test_monte_carlo_margins_from_a_hand_built_study(monkeypatch, role):
    # SD of |T| per location over 5, 10, 40, 100, 150 Hz; only 10-100 Hz is averaged
    sd = [[9.0, 0.1, 0.2, 0.3, 9.0], [0.0, 0.4, 0.5, 0.6, 0.0]]
    mod = [[0.10, 0.20, 0.30], [0.40, 0.50, 0.60]]
    ph = [[0.90, 0.10, 0.05], [0.80, 0.20, 0.10]]
    lags = [[0.0, 0.1, 0.9, 2.0, 2.5], [0.0, 0.3, 0.4, 0.6, 0.7]]  # lag > 0.5 at 40, 100 | 100 Hz
    study = _fake_study(sd, mod, ph, lags)
    calls = []

    def mc(m, p, n, sd, seed):
        calls.append((n, sd, seed))
        return study

    monkeypatch.setattr(cp, "monte_carlo", mc)
    monkeypatch.setattr(cp, "MonteCarloResult", SimpleNamespace)
    got = _by_id(cp._monte_carlo(_set(role), role, 7, 3))
    assert calls == [(7, 0.2, 3)]
    assert got["R9"].margin == pytest.approx(0.52 - 0.5, rel=1e-12)
    assert "7 draws (seed 3)" in got["R9"].reading
    cm, cpp = np.mean(mod), np.mean(ph)
    lm, lp = np.mean([0.30, 0.20, 0.60]), np.mean([0.05, 0.10, 0.10])
    if role == "alpha":
        assert got["R10"].margin == pytest.approx(np.log(cm / (1.02 * cpp)), rel=1e-12)
        assert got["R10-lag"].margin == pytest.approx(np.log(lm / (1.02 * lp)), rel=1e-12)
        assert "3 cells with nominal lag > 0.5 rad" in got["R10-lag"].reading
        assert {got[i].applies_to for i in ("R10", "R10-lag")} == {"alpha"}
    else:
        assert got["R11-literal"].margin == pytest.approx(np.log(cpp / (1.02 * cm)), rel=1e-12)
        assert got["R11-swapped"].margin == pytest.approx(np.log(cm / (1.02 * cpp)), rel=1e-12)
        assert got["R11-lag"].margin == pytest.approx(np.log(lm / (1.02 * lp)), rel=1e-12)
        assert {got[i].applies_to for i in ("R11-literal", "R11-swapped", "R11-lag")} == {"beta"}
    # the readings' numbers by hand: SD means 0.2 and 0.5; all 6 cells: modulus 2.1 / 6 = 35.0 %,
    # phase 2.15 / 6 = 35.8 %; the 3 lagging cells: modulus 1.1 / 3 = 36.7 %, phase 0.25 / 3 = 8.3 %
    assert got["R9"].reading == (
        "per location, the mean over 10-100 Hz of the SD of |T| over 7 draws (seed 3) below 0.52: "
        "ankle 0.200, midfoot 0.500. margin: 0.52 - worst"
    )
    all_txt = "all 6 cells: modulus 35.0 %, phase 35.8 %. margin: log ratio"
    lag_txt = "3 cells with nominal lag > 0.5 rad: modulus 36.7 %, phase 8.3 %. margin: log ratio"
    est = "mean COV (SD/|mean|, phase relative to the nominal, biodyn.uncertainty.montecarlo)"
    if role == "alpha":
        assert got["R10"].reading == f"{est}, modulus > 1.02 x phase; {all_txt}"
        assert got["R10-lag"].reading == (
            f"as R10 on the cells where the phase is not near 0; {lag_txt}"
        )
    else:
        assert got["R11-literal"].reading == (
            f"labels as printed: phase COV > 1.02 x modulus COV; {all_txt}"
        )
        assert got["R11-swapped"].reading == (
            f"'similar results' (labels swapped): modulus > 1.02 x phase; {all_txt}"
        )
        assert got["R11-lag"].reading == (
            f"as R11-swapped on the cells where the phase is not near 0; {lag_txt}"
        )
    # no cell lags more than 0.5 rad: the restricted statement is not checkable
    study.nominal_transmissibility = np.ones_like(study.nominal_transmissibility)
    got = _by_id(cp._monte_carlo(_set(role), role, 7, 3))
    assert got["R10-lag" if role == "alpha" else "R11-lag"].holds is None


class _PeakSet(_Set):
    """A real set whose apparent-mass peak is given by hand."""

    def __init__(self, base: _Set, peak: tuple[float, float]):
        super().__init__(base.m, base.p)
        self.peak = peak

    def am_peak(self):
        return self.peak


def test_D9_D11_D12_D16_margins_of_a_hand_made_partner():
    a = _set("alpha")
    up = {n: a[n] * 2.0 for n in ("k_b", "k_c", "k_d", "c_b", "c_c")} | {"c_d": a["c_d"] * 1.2}
    b = _set("alpha", **up, k_g=a["k_g"] * 3.0)
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (5.0, 2.0))))
    assert got["D9"].margin == pytest.approx(np.log(1.2) - np.log(1.001), rel=1e-12)
    # the same k_h on both sides: D11 fails by log(1 / 1.001) (alpha's m_b, m_c move as one)
    assert got["D11"].margin == pytest.approx(-np.log(1.001), rel=1e-9)
    assert got["D12"].margin == pytest.approx(
        min(np.log(1 / 0.8), np.log(5 / 4.5), np.log(6.5 / 5))
    )
    got = _by_id(cp._cross(_PeakSet(a, (0.8, 1.0)), _PeakSet(b, (6.0, 2.0))))
    assert got["D12"].margin == pytest.approx(np.log(6.5 / 6.0), rel=1e-12)
    # D16: beta with alpha's k_c, k_g; midfoot by its column index, rms over 10-100 and 2-20 Hz
    sub = b.p.copy()
    for n in ("k_c", "k_g"):
        sub[NAMES.index(n)] = a[n]
    ft, fam = np.arange(10.0, 101.0), np.arange(2.0, 21.0)
    j = biodyn.frequency_response(MODEL, ft, b.p).locations.index("midfoot")
    tb = np.abs(biodyn.frequency_response(MODEL, ft, b.p).transmissibility[:, j])
    ts = np.abs(biodyn.frequency_response(MODEL, ft, sub).transmissibility[:, j])
    ab = np.abs(biodyn.frequency_response(MODEL, fam, b.p).apparent_mass)
    as_ = np.abs(biodyn.frequency_response(MODEL, fam, sub).apparent_mass)
    dm, da = np.sqrt(np.mean((ts - tb) ** 2)), np.sqrt(np.mean((as_ - ab) ** 2))
    assert dm > 0 and da > 0
    assert got["D16"].margin == pytest.approx(min(np.log(dm / 0.05), np.log(da / 0.01)), rel=1e-9)


def _catalogue_checkable() -> dict[str, tuple[str | None, str]]:
    """id -> (first quote of the row, "applies to") of the catalogue's checkable table."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "models" / "fas7_claims.md").read_text()
    part = text.split("| id | quote (short) | where | applies to |")[1].split("\n\n")[0]
    rows, prev = {}, None
    for line in part.splitlines():
        m = re.match(r"\| ([^|]+) \| ([^|]+) \| [^|]+ \| ([^|]+) \|", line)
        if not m or m.group(1).startswith("-"):
            continue
        q = re.search(r'"(.*?)"', m.group(2))
        quote = prev if m.group(2).startswith("idem") else (q.group(1) if q else None)
        for cid in m.group(1).split(","):
            rows[cid.strip()] = (quote, m.group(3).strip())
        prev = quote
    return rows


def _quotes(cid: str, statement: str, quote: str) -> bool:
    # the whole quote, the quote with our context on one side, the end of an elided quote, or
    # (D2-matters only: "idem" of D2 with its own second part) the head of an elided quote
    head = quote.split(" ... ")[0]
    return (
        statement == quote
        or statement.startswith(quote + " ")
        or statement.endswith(" " + quote)
        or (statement.startswith("... ") and quote.endswith(" " + statement[4:]))
        or (cid == "D2-matters" and statement.startswith(head + " ... ") and head != quote)
    )


@pytest.mark.parametrize("role", ["alpha", "beta"])
def test_statements_and_roles_are_the_catalogue_rows(role):
    from biodyn.uncertainty.claims import check_claims

    rows = _catalogue_checkable()
    rep = check_claims(MODEL, role, n_draws=20)
    seen = 0
    for c in rep.claims:
        if c.id not in rows:
            continue
        quote, applies = rows[c.id]
        assert c.applies_to == applies, c.id
        if quote is not None and not c.id.startswith("G-"):
            assert _quotes(c.id, c.statement, quote), (c.id, c.statement, quote)
            seen += 1
    assert seen >= 20
