"""The numbers of the damping claims (U1, Z1), checked against independent computations.

Guards found by mutation testing of ``biodyn.uncertainty._claim_damping`` (docs/testing.md,
"Mutation runs of 24 Dec 2026 (k18-sets)"): the numbers a reading prints are tested against the
closed form of a single-degree-of-freedom body and the library's modal solver applied to models
built here, never against the prose around them. Each model is built inside its test (a mutant
of a cached object would go unseen, docs/testing.md "Pitfall").
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import biodyn
from biodyn.model import add_layer, load_model
from biodyn.uncertainty._claim_damping import (
    _zeta_for_peak,
    damping_claims,
    on_documented_mats,
    with_layer_values,
)
from biodyn.uncertainty._claim_types import _Set
from biodyn.uncertainty.claims import (
    DOCUMENTED_MATS,
    F_MODE_MAX,
    ZETA_BODY,
    ZETA_MODE_MIN,
    least_damped_modes,
    mode_damping,
)

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?|inf|nan"


def _grid_peak(zeta: float) -> float:
    # independent of the module's closed form: the modulus on a dense grid of frequency ratios
    r = np.linspace(1e-3, 6.0, 600001)
    return float(np.abs((1 + 2j * zeta * r) / (1 - r**2 + 2j * zeta * r)).max())


@pytest.mark.parametrize("peak", [1.3, 1.8, 2.5, 4.0, 60.0])
def test_zeta_for_peak_inverts_the_grid_peak(peak):
    # bisection to machine precision; the grid maximum is flat, so 1e-7 bounds the grid error
    # (at peak 60, zeta 0.0083, the grid step 1e-5 in r is 1/60 of the half-power width)
    z = _zeta_for_peak(peak)
    assert _grid_peak(z) == pytest.approx(peak, rel=1e-7)
    # light damping: the peak is 1 / (2 zeta) to first order (sqrt(1 + 4 zeta^2) / (2 zeta))
    if peak > 10:
        assert z == pytest.approx(1 / (2 * peak), rel=2e-3)


def test_zeta_body_is_the_inverse_at_the_R8_band_ends():
    assert ZETA_BODY == (_zeta_for_peak(2.5), _zeta_for_peak(1.3))
    assert ZETA_BODY == pytest.approx((0.223, 0.665), abs=5e-4)  # docs/models/fas7.md


def _fas7_set(**values: float) -> _Set:
    model = biodyn.models.fas7()
    p = model.parameters("beta").copy()
    for n, v in values.items():
        p[model.parameter_names.index(n)] = v
    return _Set(model, np.asarray(p, dtype=float))


def _u1_numbers(reading: str) -> list[float]:
    m = re.search(
        rf"carrying m_b \+ m_c ({_NUM}) and of h carrying m_c ({_NUM}) within ({_NUM})-({_NUM})",
        reading,
    )
    assert m, reading
    return [float(x) for x in m.groups()]


@pytest.mark.parametrize(
    ("zeta_a", "zeta_h"),
    [(0.40, 0.30), (0.30, 0.40), (0.15, 0.40), (0.40, 0.80), (0.60, 0.25)],
)
def test_U1_reading_and_margin_are_the_closed_form_damping_ratios(zeta_a, zeta_h):
    # c set from the single-degree-of-freedom damping ratio of each element carrying the masses
    # above it: c_a = 2 zeta sqrt(k_a (m_b + m_c)), c_h = 2 zeta sqrt(k_h m_c)
    model = biodyn.models.fas7()
    v = dict(zip(model.parameter_names, model.parameters("beta"), strict=True))
    c_a = 2 * zeta_a * np.sqrt(v["k_a"] * (v["m_b"] + v["m_c"]))
    c_h = 2 * zeta_h * np.sqrt(v["k_h"] * v["m_c"])
    u1 = damping_claims(_fas7_set(c_a=c_a, c_h=c_h))[0]
    assert (u1.id, u1.applies_to) == ("U1", "both")
    a, h, lo, hi = _u1_numbers(u1.reading)
    assert (a, h) == pytest.approx((zeta_a, zeta_h), rel=2e-3)  # printed to 3 digits
    assert (lo, hi) == pytest.approx(ZETA_BODY, abs=5.1e-4)  # printed to 3 decimals
    lo_e, hi_e = ZETA_BODY
    margin = min(min(np.log(z / lo_e), np.log(hi_e / z)) for z in (zeta_a, zeta_h))
    assert u1.margin == pytest.approx(margin, rel=1e-9, abs=1e-12)
    assert u1.holds is bool(margin > 0)


def _sdof_model(sdof_toml, mass: float, k: float, c: float):
    model = load_model(sdof_toml(mass=mass))
    return model, model.parameter_vector({"k": k, "c": c})


def test_mode_damping_of_an_oscillating_and_an_overdamped_body(sdof_toml):
    model, p1 = _sdof_model(sdof_toml, 10.0, 4.0e4, 120.0)
    p2 = model.parameter_vector({"k": 4.0e4, "c": 1.5 * 2 * np.sqrt(4.0e4 * 10.0)})
    f, z = mode_damping(model, np.stack([p1, p2]))
    assert f.shape == z.shape == (2, 1)
    wn, zeta = np.sqrt(4.0e4 / 10.0), 120.0 / (2 * np.sqrt(4.0e4 * 10.0))
    assert f[0, 0] == pytest.approx(wn * np.sqrt(1 - zeta**2) / (2 * np.pi), rel=1e-12)
    assert z[0, 0] == pytest.approx(zeta, rel=1e-12)
    assert np.isnan(f[1, 0]) and np.isnan(z[1, 0])  # real poles: no oscillating mode
    # one set given as a vector is a batch of one
    f1, z1 = mode_damping(model, p1)
    assert f1.shape == (1, 1) and z1[0, 0] == pytest.approx(zeta, rel=1e-12)


def test_mode_damping_sorts_the_modes_of_a_batch_by_frequency():
    model = biodyn.models.fas7()
    p = np.stack([model.parameters(s) for s in ("alpha", "beta")])
    f, z = mode_damping(model, p)
    assert f.shape == (2, model.n_dof)
    for j, s in enumerate(("alpha", "beta")):
        r = biodyn.modes(model, s)
        fd = r.damped_natural_frequencies_hz
        order = np.argsort(fd)
        got = f[j][np.isfinite(f[j])]
        assert got == pytest.approx(fd[order], rel=1e-9)
        assert z[j][: got.size] == pytest.approx(r.damping_ratios[order], rel=1e-7, abs=1e-12)


def _expected_rows(model, p):
    # the modal solver on the unlayered model and on each mat built here with add_layer
    rows = []
    mats = [("alone", model, p)]
    for k, c, m in DOCUMENTED_MATS:
        lay = add_layer(model, stiffness=k, damping=c, mass=m, name="mat")
        mats.append(
            (f"{k} {c} {m}", lay, np.concatenate([p, lay.parameters(lay.default_set)[p.size :]]))
        )
    for where, mdl, q in mats:
        r = biodyn.modes(mdl, q)
        sel = r.damped_natural_frequencies_hz < F_MODE_MAX
        if sel.any():
            i = int(np.argmin(np.where(sel, r.damping_ratios, np.inf)))
            rows.append((where, r.damping_ratios[i], r.damped_natural_frequencies_hz[i]))
        else:
            rows.append((where, np.inf, np.nan))
    return rows


def test_least_damped_modes_alone_and_on_each_documented_mat():
    model = biodyn.models.fas7()
    p = model.parameters("alpha")
    rows = least_damped_modes(model, p)
    want = _expected_rows(model, p)
    assert rows[0][0] == "alone"
    for (where, z, f), (_, z_e, f_e), mat in zip(rows[1:], want[1:], DOCUMENTED_MATS, strict=True):
        nums = [float(x) for x in re.findall(_NUM, where)]
        assert nums == pytest.approx(list(mat), rel=1e-12)  # the mat's k, c, m in its label
        assert (z, f) == pytest.approx((z_e, f_e), rel=1e-9)
    assert rows[0][1:] == pytest.approx(want[0][1:], rel=1e-9)


def test_a_body_without_a_mode_below_100_Hz_reports_none_alone(sdof_toml):
    # 200 Hz single-degree-of-freedom body: no mode below F_MODE_MAX alone; on a 5e4 N/m mat
    # (0.5 kg) a mode appears below it
    m = 1.0
    k = (2 * np.pi * 200.0) ** 2 * m
    model, p = _sdof_model(sdof_toml, m, k, 0.05 * 2 * np.sqrt(k * m))
    rows = least_damped_modes(model, p)
    assert rows[0][0] == "alone" and rows[0][1] == np.inf and np.isnan(rows[0][2])
    want = _expected_rows(model, p)
    assert rows[1][1:] == pytest.approx(want[1][1:], rel=1e-9)
    assert rows[1][2] < F_MODE_MAX


def test_Z1_reading_prints_the_limit_and_every_row():
    s = _fas7_set()
    z1 = damping_claims(s)[1]
    assert (z1.id, z1.applies_to) == ("Z1", "both")
    m = re.search(
        rf"below ({_NUM}) Hz >= ({_NUM}) \(half the tendon loss factor ({_NUM})", z1.reading
    )
    assert m, z1.reading
    fmax, limit, tendon = (float(x) for x in m.groups())
    assert fmax == F_MODE_MAX == 100.0
    # half the tendon loss factor: 7 % energy loss (Ker 1981), eta = 4 h / (pi (2 - h))
    eta_tendon = 4 * 0.07 / (np.pi * 2 - np.pi * 0.07)
    assert limit == pytest.approx(eta_tendon / 2, abs=6e-5)
    assert tendon == pytest.approx(eta_tendon, abs=6e-5)
    rows = _expected_rows(s.m, s.p)
    printed = re.findall(rf"(?:alone|kg): ({_NUM}) at ({_NUM}) Hz", z1.reading)
    assert len(printed) == len(rows) == 1 + len(DOCUMENTED_MATS)
    for (z, f), (_, z_e, f_e) in zip(printed, rows, strict=True):
        assert float(z) == pytest.approx(z_e, rel=2e-3)  # 3 digits
        assert float(f) == pytest.approx(f_e, abs=0.051)  # 0.1 Hz
    worst = min(r[1] for r in rows)
    assert z1.margin == pytest.approx(np.log(worst / ZETA_MODE_MIN), rel=1e-9)
    assert z1.holds is bool(worst > ZETA_MODE_MIN)


def test_documented_mats_are_layers_named_mat_under_the_base_elements():
    model = biodyn.models.fas7()
    for mdl, (k, c, m) in zip(on_documented_mats(model), DOCUMENTED_MATS, strict=True):
        v = dict(zip(mdl.parameter_names, mdl.parameters(mdl.default_set), strict=True))
        assert (v["k_mat"], v["c_mat"]) == (k, c)
        assert mdl.n_dof == model.n_dof + 1
        assert "y_mat" in mdl.coordinate_names
        # the layer's mass: the static mass grows by m
        r0 = biodyn.frequency_response(model, [0.01], "beta")
        r1 = biodyn.frequency_response(
            mdl, [0.01], np.concatenate([model.parameters("beta"), [k, c]])
        )
        assert r1.static_mass_kg - r0.static_mass_kg == pytest.approx(m, rel=1e-9)


def test_documented_mats_cite_their_source():
    # every number carries its source (fas7.toml's rule): the mats are the documented ones,
    # not "user-defined layer" (the default of add_layer)
    model = biodyn.models.fas7()
    for mdl in on_documented_mats(model):
        for s in mdl.parameter_set_names:
            srcs = mdl.parameter_set(s).sources
            assert (srcs["k_mat"], srcs["c_mat"]) == ("documented mat", "documented mat")
        assert next(b for b in mdl.bodies if b.name == "mat").source == "documented mat"


def test_layer_values_of_a_batch():
    # a batch (S, n) of unlayered sets gets the layer's k and c appended to every row
    model = biodyn.models.fas7()
    p = np.stack([model.parameters("alpha"), model.parameters("beta"), model.parameters("beta")])
    for mat, (k, c, _) in zip(on_documented_mats(model), DOCUMENTED_MATS, strict=True):
        q = with_layer_values(mat, p)
        assert q.shape == (3, p.shape[1] + 2)
        assert q[:, : p.shape[1]] == pytest.approx(p, rel=0)
        assert q[:, -2:] == pytest.approx(np.tile([k, c], (3, 1)), rel=0)
        # the batched modes of the layered model are those of each row on its own
        f, _ = mode_damping(mat, q)
        for j in (0, 1):
            f1, _ = mode_damping(mat, q[j])
            assert f[j] == pytest.approx(f1[0], rel=1e-12, nan_ok=True)


def _catalogue_quote(cid: str) -> str:
    text = (Path(__file__).resolve().parents[2] / "docs" / "models" / "fas7_claims.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith(f"| {cid} |"))
    return row.split(" | ")[1]


@pytest.mark.parametrize("index", [0, 1])
def test_U1_Z1_statements_are_the_catalogue_quotes(index):
    # the JSON "statement" of a claim is the catalogue's quote (docs/models/fas7_claims.md)
    c = damping_claims(_fas7_set())[index]
    assert c.statement == _catalogue_quote(c.id)


def test_Z1_reading_lists_one_row_per_model():
    s = _fas7_set()
    z1 = damping_claims(s)[1]
    rows = least_damped_modes(s.m, s.p)
    listed = z1.reading.split("(half the tendon loss factor ")[1].split("Ker 1981): ")[1]
    listed = listed.split(". margin:")[0].split("; ")
    assert len(listed) == len(rows)
    for text, (where, z, f) in zip(listed, rows, strict=True):
        name, nums = text.rsplit(": ", 1)
        assert name == where
        got = [float(x) for x in re.findall(_NUM, nums)]
        assert got == pytest.approx([z, f], rel=2e-3, abs=0.051)
