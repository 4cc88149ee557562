"""Every checkable statement of Chadefaux et al. (2020) about the shipped sets, as a test.

The predicates are :func:`biodyn.uncertainty.claims.check_claims`, the same that
``biodyn claims fas7 --params SET`` prints; the catalogue with the quotes, the readings and the
tolerances is ``docs/models/fas7_claims.md``. Each claim of each shipped set is one test; a
statement that the shipped sets cannot keep together with the others (a measured trade-off, see
the catalogue's "Conflicts") is ``xfail(strict=True)`` with the reason, so that it turns red if a
future set keeps it. Below them, the predicates themselves are checked against independent
computations (closed forms, a second method).

Run as a script, ``python tests/vibration/test_fas7_claims.py [MODEL.toml]``, it prints the claims
table of both sets of a model file.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from scipy.integrate import quad

import biodyn
from biodyn.cli import main
from biodyn.uncertainty.claims import (
    LOSS_FACTOR_RANGES,
    check_claims,
    energy_loss_to_loss_factor,
    local_maxima,
)
from biodyn.uncertainty.montecarlo import monte_carlo

#: (set, claim) pairs the shipped sets do not keep, with the measured reason (the catalogue's
#: "Conflicts and trade-offs"); everything else must hold
_OLD_D4 = (
    "the project's old D4 reading (arch ligaments b, c less damped than the soles e, f) cannot hold "
    "with tissue-like loss factors: c = eta k / w with the ligaments stiffer than the soles and "
    "their measured loss factors (0.046-0.134 against 0.124-0.831) gives the ligaments the larger "
    "damping coefficients; the sole reading D4-sole is the one tested"
)
_D4B = (
    "'stiffness higher at the skin in contact' cannot hold with the paper's own k_e = 9.6 kN/m and "
    "the measured plantar aponeurosis (Kitaoka et al. 1994, k_d >= 1.03e5 N/m)"
)
_CROSS = (
    "(issue 18, second review) with both upper bodies damped like a standing body (U1), beta's "
    "ankle peak is the foot with m_b on its stiffer soles and ligaments, and alpha's Goggins bands "
    "need its own foot: moving alpha's ligaments towards beta's (the orderings candidate of the "
    "catalogue's trade-off table) moves alpha's midfoot peak out of its band (G-midfoot -0.018) "
    "with k_c, c_c still 3.4 x beta's, so alpha's "
    "k_b, k_c, c_b, c_c, c_d stay above beta's and k_d equals it (measured: R2 -1.60, R3 and D9 -1.67)"
)
_R3E = (
    "alpha's c_e is capped by its k_e = 9.6 kN/m and the heel-pad loss factor (at most 0.83 at "
    "31.6 Hz: 40 N s/m); beta's heel pad carries its ankle peak (k_e 8.8e4 N/m, c_e 80 N s/m, "
    "loss factor 0.18 at 31.6 Hz): margin -0.72"
)
_COV = (
    "known Monte Carlo conflict (docs/models/fas7_claims.md): over all 25 cells the phase COV "
    "(SD/|mean|) is inflated where the nominal phase is near 0; on the cells lagging more than "
    "0.5 rad the paper's ordering holds (R10-lag, R11-lag)"
)
KNOWN: dict[tuple[str, str], str] = {
    ("alpha", "I1"): (
        "alpha's upper body hangs on its soft k_a = 172 N/m (R6) with m_b and m_c moving as one "
        "(D11): k_a, k_h and c_h move alpha's outputs by 0.0026, 0.0015 and 0.0014 rms; k_a "
        "identifiable (x1.5 moving 0.02 rms, near 935 N/m) puts a standing-body c_a (U1, >= 81 "
        "N s/m) on the ankle and damps the Goggins ankle peak away (tuner: G-ankle -0.16)"
    ),
    ("alpha", "D4-ligament"): _OLD_D4,
    ("beta", "D4-ligament"): _OLD_D4,
    ("alpha", "D4b"): _D4B,
    ("beta", "D4b"): _D4B,
    ("beta", "D5"): (
        "m_b rides on the foot (k_a 1.74e6 N/m = 50 x REF_K) so that the ankle peak survives a "
        "standing-body c_h (U1): k_a more than a decade above the stand-in, margin -0.70"
    ),
    ("beta", "D7'"): (
        "c_h 561 N s/m below REF_C 1050 (margin -0.62): a larger c_h damps the ankle peak, which "
        "holds on a 0.14 % margin (G-ankle)"
    ),
    ("beta", "D4-sole"): (
        "the sole reading wants k_f above k_g, D15 ('rigidly connected ... as shown by k_c and "
        "k_g') wants k_g the stiffest sole element in beta; D15 is the explicit one (margin -0.030)"
    ),
    ("alpha", "R2"): _CROSS,
    ("beta", "R2"): _CROSS,
    ("alpha", "R3"): _CROSS,
    ("beta", "R3"): _CROSS,
    ("alpha", "D9"): _CROSS,
    ("beta", "D9"): _CROSS,
    ("alpha", "R3'"): _R3E,
    ("beta", "R3'"): _R3E,
    ("alpha", "R10"): _COV,
    ("beta", "R11-swapped"): "the literal labels hold (R11-literal); " + _COV,
}

SETS = ("alpha", "beta")


@pytest.fixture(scope="module")
def reports():
    model = biodyn.models.fas7()
    return {s: check_claims(model, s) for s in SETS}


def _cases():
    model = biodyn.models.fas7()
    out = []
    for s in SETS:
        rep = check_claims(model, s, monte_carlo_claims=False)
        ids = [c.id for c in rep.claims if c.holds is not None or c.reading.startswith("skipped")]
        for cid in ids:
            marks = ()
            if (s, cid) in KNOWN:
                marks = (pytest.mark.xfail(strict=True, reason=KNOWN[(s, cid)]),)
            out.append(pytest.param(s, cid, marks=marks, id=f"{s}-{cid}"))
    return out


@pytest.mark.parametrize(("pset", "claim_id"), _cases())
def test_shipped_set_keeps_the_statement(reports, pset, claim_id):
    c = reports[pset].get(claim_id)
    assert c.holds is True, f"{claim_id}: margin {c.margin}; {c.reading}"


def test_not_checkable_statements_are_listed_with_a_reason(reports):
    for rep in reports.values():
        nc = [c for c in rep.claims if c.holds is None]
        assert {"R12", "D13", "D17", "D18", "F6"} <= {c.id for c in nc}
        assert all(c.margin is None and len(c.reading) > 10 for c in nc)
        assert rep.n_hold + rep.n_fail + rep.n_not_checkable == len(rep.claims)


# --------------------------------------------------------------------------- the predicates
def test_energy_loss_to_loss_factor_matches_the_integrated_hysteresis_loop():
    # a Kelvin-Voigt element (k = 1, c = eta / w) driven x = (1 - cos wt) / 2, i.e. from 0 to 1
    # and back: loading work and loop area by quadrature, against the closed form of the module
    w = 2 * np.pi
    for eta in (0.05, 0.2, 0.8):
        c = eta / w

        def power(t, c=c):
            x, v = (1 - np.cos(w * t)) / 2, w * np.sin(w * t) / 2
            return (x + c * v) * v

        load = quad(power, 0, 0.5)[0]
        loop = load - (-quad(power, 0.5, 1.0)[0])
        assert float(energy_loss_to_loss_factor(loop / load)) == pytest.approx(eta, rel=1e-9)


def test_tissue_loss_factor_ranges_are_the_cited_energy_losses():
    # heel pad / plantar tissue 17.8-79 % (gait fluoroscopy; Kinoshita et al. 1993), the 30 % of
    # continuous oscillation (Bennett and Ker 1990) inside; tendon 7-19 % (Ker 1981; Maganaris
    # and Paul 2000)
    lo, hi = LOSS_FACTOR_RANGES["e"]
    assert lo < float(energy_loss_to_loss_factor(0.30)) < hi
    assert (lo, hi) == pytest.approx((0.1244, 0.8313), abs=2e-4)
    assert LOSS_FACTOR_RANGES["d"] == pytest.approx((0.0462, 0.1336), abs=2e-4)


def test_local_maxima_are_interior_and_strict_on_the_left():
    a = np.array([3.0, 1.0, 2.0, 2.0, 1.0, 5.0])
    assert local_maxima(a).tolist() == [False, False, True, False, False, False]


def test_R9_per_location_against_the_draws_themselves(reports):
    # second method: the SD of |T| straight from the kept draws of the same Monte Carlo
    model = biodyn.models.fas7()
    mc = monte_carlo(model, "beta", n=1000, sd=0.2, seed=1, keep_responses=True)
    f = mc.frequency_hz
    t = np.abs(mc.response().transmissibility)[:, (f >= 10) & (f <= 100)]
    sd = t.std(axis=0, ddof=1).mean(axis=0)
    worst = float(sd.max())
    assert reports["beta"].get("R9").margin == pytest.approx(0.52 - worst, abs=1e-9)


def test_identifiability_against_a_direct_perturbation(reports):
    model = biodyn.models.fas7()
    p = model.parameters("alpha").copy()
    f = np.arange(10.0, 101.0)
    t0 = np.abs(biodyn.frequency_response(model, f, p).transmissibility)
    p[model.parameter_names.index("k_e")] *= 1.5
    t1 = np.abs(biodyn.frequency_response(model, f, p).transmissibility)
    fa = np.arange(2.0, 21.0)
    a0 = np.abs(biodyn.frequency_response(model, fa, "alpha").apparent_mass)
    a1 = np.abs(biodyn.frequency_response(model, fa, p).apparent_mass)
    direct = max(np.sqrt(np.mean((t1 - t0) ** 2, axis=0)).max(), np.sqrt(np.mean((a1 - a0) ** 2)))
    assert reports["alpha"].identifiability["k_e"] == pytest.approx(direct, rel=1e-9)


def test_a_set_given_as_a_vector_plays_beta_and_is_compared_with_alpha():
    model = biodyn.models.fas7()
    rep = check_claims(model, model.parameters("beta"), monte_carlo_claims=False)
    assert (rep.role, rep.partner, rep.params) == ("beta", "alpha", "custom")
    named = check_claims(model, "beta", monte_carlo_claims=False)
    assert [c.holds for c in rep.claims] == [c.holds for c in named.claims]


def test_bad_role_is_refused():
    with pytest.raises(biodyn.BiodynError, match="role must be"):
        check_claims(biodyn.models.fas7(), "beta", role="gamma")


def test_cli_json_is_the_same_predicates(capsys, reports):
    code = main(["claims", "fas7", "--params", "alpha", "--json"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    data = json.loads(out)
    assert {"claims", "n_hold", "n_fail", "n_not_checkable"} <= set(data)
    assert all(
        {"id", "statement", "holds", "margin", "reading"} <= set(row) for row in data["claims"]
    )
    rep = reports["alpha"]
    assert [(r["id"], r["holds"]) for r in data["claims"]] == [(c.id, c.holds) for c in rep.claims]
    assert (data["n_hold"], data["n_fail"]) == (rep.n_hold, rep.n_fail)


def test_cli_checks_a_parameter_file_as_the_set_it_plays(tmp_path, capsys):
    # a researcher's own set: beta with c_h raised to the standing reference (the trade-off of
    # the catalogue): D7' then holds and the Goggins ankle band fails, as measured there
    from biodyn.model import write_parameter_file

    model = biodyn.models.fas7()
    p = model.parameters("beta").copy()
    p[model.parameter_names.index("c_h")] = 1100.0
    path = tmp_path / "mine.toml"
    write_parameter_file(path, model, p, source="test")
    code = main(["claims", "fas7", "--params", str(path), "--n", "50", "--json"])
    out, _ = capsys.readouterr()
    data = json.loads(out)
    assert code == 0 and (data["params"], data["role"], data["partner"]) == (
        "mine",
        "beta",
        "alpha",
    )
    rows = {r["id"]: r for r in data["claims"]}
    assert rows["D7'"]["holds"] is True and rows["G-ankle"]["holds"] is False


def test_cli_bad_params_is_one_line(capsys):
    code = main(["claims", "fas7", "--params", "gamma"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("biodyn: error: --params 'gamma'")


if __name__ == "__main__":  # the claims tables of a model file
    mdl = biodyn.load_model(sys.argv[1]) if len(sys.argv) > 1 else biodyn.models.fas7()
    for name in SETS:
        print(check_claims(mdl, name).table(), end="\n\n")
