"""What ``check_claims`` itself decides, against the catalogue and closed forms.

Guards found by mutation testing of ``biodyn.uncertainty.claims`` (docs/testing.md, "Mutation
runs of 24 Dec 2026 (k18-sets)"): the not-checkable statements against the catalogue
(``docs/models/fas7_claims.md``, the documented quotes and totals), the roles and partners, D2's
margin against its closed form, the skipped Monte Carlo and partner rows, the loss factors.
``monte_carlo_claims=False`` throughout (the Monte Carlo predicates have their own tests).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import biodyn
from biodyn.model import load_model
from biodyn.uncertainty.claims import NOT_CHECKABLE, check_claims

ROOT = Path(__file__).resolve().parents[2]
CATALOGUE = (ROOT / "docs" / "models" / "fas7_claims.md").read_text()


def _catalogue_rows() -> dict[str, str]:
    # the table "Statements that need the measured curves (not checkable here)"
    part = CATALOGUE.split("## Statements that need the measured curves")[1].split("\n## ")[0]
    rows = {}
    for line in part.splitlines():
        m = re.match(r"\| (\w+) \| (.*)", line)
        if m and m.group(1) != "id":
            rows[m.group(1)] = m.group(2)
    return rows


def _norm(text: str) -> str:
    return re.sub(r"\s+", " ", text.replace('"', "").replace("...", " ")).strip()


def test_not_checkable_statements_are_the_catalogue_rows():
    rows = _catalogue_rows()
    assert [cid for cid, *_ in NOT_CHECKABLE] == list(rows)
    for cid, _, quote, _ in NOT_CHECKABLE:
        if cid == "F6":  # the catalogue quotes the caption with its own abbreviation
            assert "equations 15 and 16" in rows[cid] and "epsilon(f)" in rows[cid]
            continue
        assert _norm(quote) in _norm(rows[cid]), cid


@pytest.mark.parametrize(("role", "n"), [("alpha", 9), ("beta", 11)])
def test_not_checkable_totals_are_the_catalogue_totals(role, n):
    # catalogue, "Before and after": n_not_checkable alpha 9, beta 11
    model = biodyn.models.fas7()
    rep = check_claims(model, role, monte_carlo_claims=True, n_draws=20)
    assert rep.n_not_checkable == n
    # a statement tagged for one set appears for that role only; the catalogue's "(alpha)" and
    # "(beta)" marks of A1, A2, R4, R7, R8b
    ids = {c.id for c in rep.claims if c.holds is None}
    marks = {"A1": "alpha", "R4": "alpha", "A2": "beta", "R7": "beta", "R8b": "beta"}
    for cid, who in marks.items():
        assert (cid in ids) is (who == role), cid
    assert {"A3", "R1", "R12", "D13", "D17", "D18", "F6"} <= ids
    for c in rep.claims:
        if c.holds is None:
            assert c.margin is None and c.applies_to in ("both", role)


def _with(name: str, **values: float) -> np.ndarray:
    model = biodyn.models.fas7()
    p = model.parameters(name).copy()
    for n, v in values.items():
        p[model.parameter_names.index(n)] = v
    return p


@pytest.mark.parametrize("rel", [5e-5, -5e-5, 2e-4, -3e-4])
def test_D2_margin_is_the_closed_form(rel):
    model = biodyn.models.fas7()
    p = _with("alpha", k_e=9600.0 * (1 + rel))
    c = check_claims(model, p, role="alpha", monte_carlo_claims=False).get("D2")
    assert c.margin == pytest.approx(1e-4 - abs(rel), abs=1e-12)
    assert c.holds is (abs(rel) < 1e-4) and c.applies_to == "alpha"
    k_e = float(re.search(r"k_e = ([\d.e+]+) N/m", c.reading).group(1))
    assert k_e == pytest.approx(9600.0 * (1 + rel), rel=1e-6)  # printed to 6 digits


def test_D2_is_only_for_alpha():
    model = biodyn.models.fas7()
    rep = check_claims(model, "beta", monte_carlo_claims=False)
    assert "D2" not in {c.id for c in rep.claims}


def test_roles_partners_and_labels():
    model = biodyn.models.fas7()
    a = check_claims(model, "alpha", monte_carlo_claims=False)
    assert (a.model, a.params, a.role, a.partner) == ("fas7", "alpha", "alpha", "beta")
    b = check_claims(model, model.parameters("beta"), label="mine", monte_carlo_claims=False)
    assert (b.params, b.role, b.partner) == ("mine", "beta", "alpha")
    c = check_claims(
        model,
        model.parameters("alpha"),
        role="alpha",
        partner=model.parameters("beta"),
        monte_carlo_claims=False,
    )
    assert (c.params, c.role, c.partner) == ("custom", "alpha", "custom")
    # the partner given as a vector is the shipped beta: the comparisons are the same
    for cid in ("R2", "R3", "D9", "D11", "D16"):
        assert c.get(cid).margin == pytest.approx(a.get(cid).margin, rel=1e-12)
    # a partner of a set made 1 % stiffer everywhere turns R2 ("beta stiffer") around
    stiff = model.parameters("alpha").copy()
    for n in model.parameter_names:
        if n.startswith("k_"):
            stiff[model.parameter_names.index(n)] *= 1.01
    d = check_claims(model, "alpha", partner=stiff, monte_carlo_claims=False)
    assert d.get("R2").margin == pytest.approx(np.log(1.01) - np.log(1.001), rel=1e-6)


def test_skipped_monte_carlo_rows_name_the_role():
    model = biodyn.models.fas7()
    for role, ids in (
        ("alpha", ["R9", "R10", "R10-lag"]),
        ("beta", ["R9", "R11-literal", "R11-swapped", "R11-lag"]),
    ):
        rep = check_claims(model, role, monte_carlo_claims=False)
        rows = [c for c in rep.claims if c.reading.startswith("skipped")]
        assert [c.id for c in rows] == ids
        assert all(c.holds is None and c.margin is None and c.applies_to == role for c in rows)
        assert all(c.reading == "skipped (monte_carlo_claims=False)" for c in rows)


def test_without_a_partner_the_comparisons_are_not_checkable(tmp_path):
    # fas7 with its alpha set removed: beta has no partner
    text = biodyn.models.builtin_path("fas7").read_text()
    text = re.sub(r"\[parameter_sets\.alpha\].*?(?=\[parameter_sets\.beta\])", "", text, flags=re.S)
    path = tmp_path / "fas7_beta_only.toml"
    path.write_text(text.replace('default_set = "alpha"', 'default_set = "beta"'))
    model = load_model(path)
    assert model.parameter_set_names == ("beta",) or list(model.parameter_set_names) == ["beta"]
    rep = check_claims(model, "beta", monte_carlo_claims=False)
    assert rep.partner is None
    rows = {c.id: c for c in rep.claims}
    for cid in ("R2", "R3", "R3'", "D9", "D11", "D12", "D16"):
        c = rows[cid]
        assert (c.holds, c.margin, c.applies_to) == (None, None, "alpha+beta")
        assert c.reading == "no partner set to compare with"


def test_loss_factors_are_w_c_over_k_at_10_and_100_Hz():
    model = biodyn.models.fas7()
    rep = check_claims(model, "beta", monte_carlo_claims=False)
    v = dict(zip(model.parameter_names, model.parameters("beta"), strict=True))
    assert set(rep.loss_factors) == set(model.element_names)
    for e, (lo, hi) in rep.loss_factors.items():
        eta = v[f"c_{e}"] / v[f"k_{e}"] * 2 * np.pi
        assert (lo, hi) == pytest.approx((10 * eta, 100 * eta), rel=1e-12)


def test_refusals_name_the_problem():
    model = biodyn.models.fas7()
    with pytest.raises(biodyn.BiodynError, match=r"role must be 'alpha' or 'beta'; got 'gamma'"):
        check_claims(model, "beta", role="gamma")
    walk = biodyn.models.walk7()
    with pytest.raises(biodyn.BiodynError, match=r"needs the fas7 parameters; walk7 lacks \['k_a'"):
        check_claims(walk, walk.parameters(walk.default_set))


def test_defaults_are_the_catalogue_monte_carlo():
    # catalogue, "Before and after": Monte Carlo 1000 draws, seed 1, checked by default
    import inspect

    sig = inspect.signature(check_claims).parameters
    assert (sig["n_draws"].default, sig["seed"].default) == (1000, 1)
    assert sig["monte_carlo_claims"].default is True


def test_monte_carlo_rows_use_the_given_draws_and_seed():
    # R9 against the SD of |T| straight from the draws of the same Monte Carlo (20 draws, seed 3)
    from biodyn.uncertainty.montecarlo import monte_carlo

    model = biodyn.models.fas7()
    rep = check_claims(model, "beta", n_draws=20, seed=3)
    mc = monte_carlo(model, "beta", n=20, sd=0.2, seed=3, keep_responses=True)
    f = mc.frequency_hz
    t = np.abs(mc.response().transmissibility)[:, (f >= 10) & (f <= 100)]
    worst = float(t.std(axis=0, ddof=1).mean(axis=0).max())
    assert rep.get("R9").margin == pytest.approx(0.52 - worst, abs=1e-9)
    assert rep.get("R9").applies_to == "both"
    assert {c.id for c in rep.claims} >= {"R11-literal", "R11-swapped", "R11-lag"}


def test_each_role_gets_its_statements_and_every_group_runs():
    model = biodyn.models.fas7()
    a = {c.id: c for c in check_claims(model, "alpha", monte_carlo_claims=False).claims}
    b = {c.id: c for c in check_claims(model, "beta", monte_carlo_claims=False).claims}
    # the catalogue's "applies to" column
    assert {"R6", "D2", "D2-matters", "D6"} <= set(a) and not {"R8", "M3", "D7", "D15"} & set(a)
    assert {"R8", "M3", "D7", "D7'", "D15"} <= set(b) and not {"R6", "D2", "D6"} & set(b)
    for ids in (a, b):
        for cid in ("G-ankle", "G-midfoot", "G-toes", "I1", "C1-k", "U1", "Z1", "D3", "D4-sole"):
            assert ids[cid].holds is not None, cid
        for cid in ("G-ankle", "G-midfoot", "G-toes", "U1", "Z1"):
            assert ids[cid].applies_to == "both"
    assert a["D2"].statement == _catalogue_quote("D2")


def _catalogue_quote(cid: str) -> str:
    row = next(line for line in CATALOGUE.splitlines() if line.startswith(f"| {cid} |"))
    return row.split(" | ")[1].strip('"')


def test_not_checkable_rows_of_a_report_are_the_table():
    model = biodyn.models.fas7()
    for role in ("alpha", "beta"):
        rep = check_claims(model, role, monte_carlo_claims=False)
        rows = {c.id: c for c in rep.claims}
        for cid, who, quote, why in NOT_CHECKABLE:
            if who in ("both", role):
                c = rows[cid]
                assert (c.statement, c.reading, c.applies_to) == (quote, why, who)
                assert c.holds is None and c.margin is None
        # placeholders of the skipped and partner-less rows are strings (the JSON contract)
        assert all(isinstance(c.statement, str) and c.statement for c in rep.claims)


def test_the_comparisons_are_the_same_from_either_side():
    # alpha checked against beta and beta against alpha compare the same two sets
    model = biodyn.models.fas7()
    a = check_claims(model, "alpha", monte_carlo_claims=False)
    b = check_claims(model, "beta", monte_carlo_claims=False)
    for cid in ("R2", "R3", "R3'", "D9", "D11", "D12", "D16"):
        assert a.get(cid).margin == pytest.approx(b.get(cid).margin, rel=1e-12), cid


def test_identifiability_is_reported_for_every_k_and_c():
    model = biodyn.models.fas7()
    rep = check_claims(model, "alpha", monte_carlo_claims=False)
    kc = {n for n in model.parameter_names if n[:2] in ("k_", "c_")}
    assert set(rep.identifiability) == kc
    # k_e against a direct x1.5 perturbation (|T| 10-100 Hz worst location, |AM| 2-20 Hz)
    p = model.parameters("alpha").copy()
    f, fa = np.arange(10.0, 101.0), np.arange(2.0, 21.0)
    t0 = np.abs(biodyn.frequency_response(model, f, p).transmissibility)
    a0 = np.abs(biodyn.frequency_response(model, fa, p).apparent_mass)
    p[model.parameter_names.index("k_e")] *= 1.5
    t1 = np.abs(biodyn.frequency_response(model, f, p).transmissibility)
    a1 = np.abs(biodyn.frequency_response(model, fa, p).apparent_mass)
    direct = max(np.sqrt(np.mean((t1 - t0) ** 2, axis=0)).max(), np.sqrt(np.mean((a1 - a0) ** 2)))
    assert rep.identifiability["k_e"] == pytest.approx(direct, rel=1e-9)
