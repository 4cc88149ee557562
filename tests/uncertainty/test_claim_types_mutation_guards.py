"""Guards of the claims check's types (``biodyn.uncertainty._claim_types``), each against a source
of its own: the loss factor of a Kelvin-Voigt loop integrated here numerically, hand-built reports
whose JSON, table, frame and dataset are typed out, local maxima of hand-made arrays, and the
apparent-mass peak against a bounded scalar search of the same response.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import biodyn
from biodyn.errors import BiodynError
from biodyn.uncertainty._claim_types import (
    F_LOSS,
    LOSS_FACTOR_RANGES,
    Claim,
    ClaimsReport,
    _c,
    _Set,
    energy_loss_to_loss_factor,
    local_maxima,
)
from biodyn.vibration.frequency import frequency_response


def _loop_energy_loss(eta: float) -> float:
    """Fraction of the loading work a Kelvin-Voigt element loses over one compression from 0 to
    X and back, x = X (1 - cos w t) / 2, integrated numerically (k = X = w = 1, c = eta)."""
    t = np.linspace(0.0, 2 * np.pi, 200_001)
    x = 0.5 * (1 - np.cos(t))
    v = 0.5 * np.sin(t)
    force = x + eta * v
    power = force * v
    half = t <= np.pi
    loading = np.trapezoid(power[half], t[half])
    loop = np.trapezoid(eta * v**2, t)  # the dashpot's work over the whole loop
    return float(loop / loading)


@pytest.mark.parametrize("eta", [0.05, 0.3, 1.0, 1.25])
def test_loss_factor_inverts_the_loop_integrated_by_hand(eta):
    # eta below 4 / pi: above it the unloading force turns tensile (h >= 1), which a
    # compression test cannot do, and the function refuses that fraction
    h = _loop_energy_loss(eta)
    assert float(energy_loss_to_loss_factor(h)) == pytest.approx(eta, rel=1e-6)


def test_loss_factor_domain_and_ranges():
    assert float(energy_loss_to_loss_factor(0.0)) == 0.0
    np.testing.assert_allclose(
        energy_loss_to_loss_factor([0.0, 0.5]), [0.0, 4 * 0.5 / (np.pi * 1.5)]
    )
    for bad in (-0.01, 1.0, 1.5):
        with pytest.raises(BiodynError) as exc:
            energy_loss_to_loss_factor(bad)
        assert str(exc.value) == f"energy loss fraction must be in [0, 1); got {np.asarray(bad)}"
    # the catalogue's ranges are the loop's inverse of the cited energy losses
    for el in "efg":
        lo, hi = LOSS_FACTOR_RANGES[el]
        assert _loop_energy_loss(lo) == pytest.approx(0.178, rel=1e-6)
        assert _loop_energy_loss(hi) == pytest.approx(0.79, rel=1e-6)
    for el in "bcd":
        lo, hi = LOSS_FACTOR_RANGES[el]
        assert _loop_energy_loss(lo) == pytest.approx(0.07, rel=1e-6)
        assert _loop_energy_loss(hi) == pytest.approx(0.19, rel=1e-6)


def _report() -> ClaimsReport:
    claims = (
        Claim("R1", "peaks in band", True, 0.25, "ankle 20 Hz in 16-39", "alpha"),
        Claim("D4", "soles softer", False, -1.5, "k_e / k_b", "beta"),
        Claim("R9", "variability 0.52", None, None, "needs the data"),
    )
    return ClaimsReport(
        "fas7", "alpha", "alpha", "beta", claims,
        identifiability={"k_e": 0.03}, loss_factors={"e": (0.5, 5.0)},
    )  # fmt: skip


def test_claim_and_report_json_layout():
    r = _report()
    assert r.claims[2].to_dict() == {
        "id": "R9", "statement": "variability 0.52", "holds": None, "margin": None,
        "reading": "needs the data", "applies_to": "both",
    }  # fmt: skip
    assert (r.n_hold, r.n_fail, r.n_not_checkable) == (1, 1, 1)
    d = r.to_dict()
    assert d == {
        "model": "fas7", "params": "alpha", "role": "alpha", "partner": "beta",
        "claims": [c.to_dict() for c in r.claims],
        "n_hold": 1, "n_fail": 1, "n_not_checkable": 1,
        "identifiability": {"k_e": 0.03}, "loss_factors": {"e": [0.5, 5.0]},
    }  # fmt: skip
    assert d["claims"][0]["applies_to"] == "alpha" and d["claims"][1]["holds"] is False


def test_report_get_finds_the_claim_or_lists_the_ids():
    r = _report()
    assert r.get("D4") is r.claims[1]
    assert r.get("R9") is r.claims[2]
    with pytest.raises(BiodynError) as exc:
        r.get("Z9")
    assert str(exc.value) == "no claim 'Z9' for role alpha; known: R1, D4, R9"


def test_report_table_lines():
    lines = _report().table().splitlines()
    assert lines[0] == "fas7 --params alpha (as set alpha; partner beta)"
    assert lines[1] == f"{'R1':11s} {'holds':13s} {'+0.25':>9s}  ankle 20 Hz in 16-39"
    assert lines[2] == f"{'D4':11s} {'FAILS':13s} {'-1.5':>9s}  k_e / k_b"
    assert lines[3] == f"{'R9':11s} {'not checkable':13s} {'':>9s}  needs the data"
    assert lines[4] == "1 hold, 1 fail, 1 not checkable"
    assert len(lines) == 5


def test_report_frame_and_dataset():
    pytest.importorskip("pandas")
    df = _report().to_pandas()
    assert list(df.columns) == ["id", "statement", "verdict", "margin", "reading", "applies_to"]
    assert df["id"].tolist() == ["R1", "D4", "R9"]
    assert df["verdict"].tolist() == ["holds", "fails", "not checkable"]
    assert df["margin"].iloc[:2].tolist() == [0.25, -1.5] and np.isnan(df["margin"].iloc[2])
    assert df["statement"].iloc[1] == "soles softer" and df["reading"].iloc[2] == "needs the data"
    assert df["applies_to"].tolist() == ["alpha", "beta", "both"]
    assert df.attrs == {"model": "fas7", "params": "alpha", "role": "alpha", "partner": "beta"}
    alone = ClaimsReport("fas7", "x.toml", "beta", None, _report().claims[:1])
    assert alone.to_pandas().attrs["partner"] == ""
    pytest.importorskip("xarray")
    ds = _report().to_xarray()
    assert list(ds.sizes) == ["claim"] and ds.sizes["claim"] == 3
    assert ds["claim"].values.tolist() == ["R1", "D4", "R9"]
    assert ds["verdict"].values.tolist() == ["holds", "fails", "not checkable"]
    assert ds.attrs["biodyn_result"] == "ClaimsReport"
    assert ds.attrs["identifiability"] == {"k_e": 0.03}
    assert ds.attrs["loss_factors"] == {"e": [0.5, 5.0]}


def test_local_maxima_interior_and_first_of_a_plateau():
    a = np.array([3.0, 1.0, 2.0, 2.0, 0.0, 5.0])
    # edges never count; a plateau counts at its first point only (> left, >= right)
    assert local_maxima(a).tolist() == [False, False, True, False, False, False]
    b = np.array([[0.0, 1.0, 0.0, 1.0, 0.0], [1.0, 0.0, 1.0, 0.0, 1.0]])
    assert local_maxima(b).tolist() == [
        [False, True, False, True, False], [False, False, True, False, False],
    ]  # fmt: skip
    assert local_maxima([1, 2]).tolist() == [False, False]
    assert local_maxima([0, 2, 1]).dtype == bool


def test_claim_maker_holds_only_on_a_positive_margin():
    assert _c("X", "s", 0.0, "r", "beta") == Claim("X", "s", False, 0.0, "r", "beta")
    c = _c("X", "s", np.float64(1e-9), "r", "both")
    assert c.holds is True and type(c.margin) is float and type(c.holds) is bool
    assert _c("Y", "t", -2, "q", "alpha") == Claim("Y", "t", False, -2.0, "q", "alpha")
    assert _c("Z", "u", None, "w", "alpha+beta") == Claim("Z", "u", None, None, "w", "alpha+beta")


@pytest.mark.parametrize("name", ["alpha", "beta"])
def test_set_values_loss_and_apparent_mass_peak(name):
    model = biodyn.models.fas7()
    p = np.asarray(model.parameters(name), dtype=float)
    s = _Set(model, p)
    assert s.m is model and s.p is p
    assert list(s.v) == list(model.parameter_names)
    for k, n in enumerate(model.parameter_names):
        assert s[n] == p[k]
    assert s.loss("e") == pytest.approx(2 * np.pi * F_LOSS * s["c_e"] / s["k_e"], rel=1e-12)
    assert s.loss("b", 10.0) == pytest.approx(2 * np.pi * 10.0 * s["c_b"] / s["k_b"], rel=1e-12)
    # the peak against a bounded search of the same |AM| near the grid's answer
    f0, am0 = s.am_peak()

    def neg(f):
        return -float(np.abs(frequency_response(model, [f], p).apparent_mass).ravel()[0])

    best = minimize_scalar(neg, bounds=(max(0.1, f0 - 0.05), f0 + 0.05), method="bounded",
                           options={"xatol": 1e-5})  # fmt: skip
    assert abs(f0 - best.x) <= 0.005 + 1e-9  # a grid of 0.01 Hz: within half a step
    assert am0 == pytest.approx(-neg(f0), rel=1e-12)
    assert am0 <= -best.fun * (1 + 1e-12) and am0 == pytest.approx(-best.fun, rel=1e-3)
    # the paper's mechanisms: alpha's peak below 1 Hz, beta's near 5 Hz
    assert (f0 < 1.0) if name == "alpha" else (4.0 < f0 < 6.0)
    # the grid runs from 0.1 to 20 Hz: the peak is the largest |AM| there
    grid = np.arange(0.1, 20.001, 0.5)
    assert am0 >= np.abs(frequency_response(model, grid, p).apparent_mass).max() * (1 - 1e-3)


def test_apparent_mass_peak_is_sought_from_0_1_to_20_hz(monkeypatch):
    # a stand-in response whose |AM| grows with frequency: the peak is the window's top, 20 Hz,
    # on its 0.01 Hz grid from 0.1 Hz
    from types import SimpleNamespace

    import biodyn.uncertainty._claim_types as ct

    seen = {}

    def fake(model, f, p):
        seen["f"] = np.asarray(f)
        return SimpleNamespace(apparent_mass=np.asarray(f) * (1 + 1j))

    monkeypatch.setattr(ct, "frequency_response", fake)
    model = biodyn.models.fas7()
    f0, am0 = _Set(model, np.asarray(model.parameters("alpha"), dtype=float)).am_peak()
    assert f0 == pytest.approx(20.0, abs=1e-9)
    assert am0 == pytest.approx(20.0 * np.sqrt(2), rel=1e-12)
    assert seen["f"][0] == pytest.approx(0.1) and np.diff(seen["f"]) == pytest.approx(0.01)
