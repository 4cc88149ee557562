"""Why the exposure draws' A(8) at zero spread is not exposure()'s, and by how much at most.

The draws' A(8) comes from Parseval's theorem on the record's DFT: the record taken as one period
of a periodic vibration, the foot in periodic steady state. ``exposure()`` runs the foot from rest
at the record's first sample. By linearity the periodic response is the response from rest plus
the free decay ``d(t) = C e^{At} x0`` of the periodic state at ``t = 0``,
``x0 = (1/N) sum_k (j w_k - A)^-1 B U_k`` (the state's Fourier series at 0). With the weighting
applied to both as the FFT route does, the triangle inequality and Parseval give

    |a_w(Parseval) - a_w(exposure)| <= max|W| rms(d) <= max|W| sqrt(x0' Q x0 / N),

``Q = sum_k (A_d^k)' c' c A_d^k`` (discrete Lyapunov, one output row ``c``): a bound computed here
from the model's state-space matrices alone (neither the Parseval code nor the time recurrence),
plus the time route's documented 0.6 % interpolation error. ``x0' Q x0`` does not grow with the
record, so the bound falls as ``1/sqrt(T)``; on a record repeated ``k`` times (the same ``x0``,
the same decay) the difference of the mean squares falls exactly as ``1/k``.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import biodyn
from biodyn.io.acceleration import AccelerationRecord
from biodyn.model.base_excited import relative_system
from biodyn.uncertainty.exposure_mc import A8_ROUTE, VDV_ROUTE, exposure_uncertainty
from biodyn.vibration.exposure import exposure, synthetic_plate_record
from biodyn.vibration.weighting import frequency_weighting

INTERP = 6e-3  # foot_acceleration's interpolation bound (4x band-limited, up to fs / 6)


def _bound(model, p, rec, weighting="Wk"):
    """max|W| sqrt(x0' Q x0 / N) per location (m/s^2 of a_w): the module docstring."""
    a, b, c, _ = relative_system(model, p, model.output_names)
    u = rec.acceleration_ms2
    n, h = u.size, 1.0 / rec.fs_hz
    spec, f = np.fft.rfft(u), np.fft.rfftfreq(n, h)
    two_sided = np.full(f.size, 2.0)
    two_sided[0] = 1.0
    if n % 2 == 0:
        two_sided[-1] = 1.0
    eye = np.eye(a.shape[0])
    x = np.linalg.solve(
        (2j * np.pi * f)[:, None, None] * eye - a, b[None, :, :] * spec[:, None, None]
    )
    x0 = np.sum(two_sided[:, None] * x[..., 0], axis=0).real / n
    ad = scipy.linalg.expm(a * h)
    wmax = np.abs(frequency_weighting(weighting, np.geomspace(0.01, rec.fs_hz / 2, 20_000))).max()
    out = []
    for row in c[1:]:  # c's first row is the plate's (no state)
        q = scipy.linalg.solve_discrete_lyapunov(ad.T, np.outer(row, row))
        out.append(wmax * np.sqrt(x0 @ q @ x0 / n))
    return np.array(out)


@pytest.mark.parametrize(("duration_s", "seed"), [(2.0, 2), (4.0, 1), (8.0, 2), (32.0, 7)])
def test_zero_spread_a8_against_exposure_within_the_start_transient_bound(duration_s, seed):
    fas7 = biodyn.models.fas7()
    p = fas7.parameters("beta")
    rec = synthetic_plate_record(duration_s=duration_s, seed=seed)
    u = exposure_uncertainty(fas7, rec, p, n=2, sd=0.0, seed=1, duration_h=8.0, vdv=False)
    assert u["a8_route"] == A8_ROUTE and A8_ROUTE.startswith("Parseval")
    e = exposure(fas7, rec, p, duration_h=8.0).a8_ms2[1:]
    bound = _bound(fas7, p, rec)
    for j, name in enumerate(fas7.output_names):
        med = u["locations"][name]["a8_ms2"]["median"]
        assert med == pytest.approx(u["nominal_a8_ms2"][name], rel=1e-12)  # the same route
        assert abs(med - e[j]) <= bound[j] + INTERP * e[j], (name, med, e[j], bound[j])


def test_the_difference_is_real_on_a_short_record_and_inside_its_bound():
    """On this 2 s record the two routes differ by more than 10 % at the rearfoot: no rounding,
    the start-up transient of alpha's and beta's lightly damped body mode."""
    fas7 = biodyn.models.fas7()
    p = fas7.parameters("beta")
    rec = synthetic_plate_record(duration_s=2.0, seed=2)
    u = exposure_uncertainty(fas7, rec, p, n=2, sd=0.0, seed=1, duration_h=8.0, vdv=False)
    e = exposure(fas7, rec, p, duration_h=8.0).a8_ms2[1:]
    i = fas7.output_names.index("rearfoot")
    med = u["locations"]["rearfoot"]["a8_ms2"]["median"]
    assert abs(med / e[i] - 1) > 0.10
    assert abs(med - e[i]) <= _bound(fas7, p, rec)[i] + INTERP * e[i]


def test_the_difference_falls_as_one_over_the_length():
    """The 2 s record repeated 4, 8 and 16 times: the same periodic state x0 and the same free
    decay, so N (a_p^2 - a_t^2) is the same and the transient's share of the mean square halves
    when the length doubles. The time route's interpolation error adds a constant share
    (0.04 % at the toes), which differences remove: rel(4) - rel(8) = 2 (rel(8) - rel(16)), to
    the decay's tail beyond the first copy. The bound falls as 1/sqrt(k)."""
    fas7 = biodyn.models.fas7()
    p = fas7.parameters("beta")
    base = synthetic_plate_record(duration_s=2.0, seed=2)
    rel, bounds = {}, {}
    for k in (4, 8, 16):
        rec = AccelerationRecord.from_array(np.tile(base.acceleration_ms2, k), base.fs_hz)
        u = exposure_uncertainty(fas7, rec, p, n=2, sd=0.0, seed=1, duration_h=8.0, vdv=False)
        ap = np.array([u["nominal_a8_ms2"][n] for n in fas7.output_names])
        at = exposure(fas7, rec, p, duration_h=8.0).a8_ms2[1:]
        rel[k] = (ap**2 - at**2) / ap**2
        bounds[k] = _bound(fas7, p, rec)
    big = np.abs(rel[8]) > 2e-3  # the locations where the transient shows (not the toes)
    assert big.sum() >= 3
    np.testing.assert_allclose((rel[4] - rel[8])[big], 2 * (rel[8] - rel[16])[big], rtol=0.03)
    np.testing.assert_allclose(bounds[16] * np.sqrt(2), bounds[8], rtol=1e-6)
    np.testing.assert_allclose(bounds[8] * np.sqrt(2), bounds[4], rtol=1e-6)


def test_the_cli_says_which_route_and_prints_the_nominal_by_it(capsys):
    """`biodyn exposure --n` prints, under the draws' table, the nominal set's A(8) by the
    draws' route (the zero-spread median, to the printed 4 digits) and why it differs from the
    table above; the JSON carries the same as nominal_a8_ms2 and a8_route."""
    import json

    from biodyn.cli import main
    from biodyn.vibration.exposure import example_record

    assert (
        main(["exposure", "fas7", "--duration-h", "8", "--n", "3", "--sd", "0", "--seed", "1"]) == 0
    )
    *_, last, vdv_line = capsys.readouterr().out.rstrip().splitlines()
    assert vdv_line == "VDV of the draws by the causal weighting filter, as --method filter"
    fas7 = biodyn.models.fas7()
    u = exposure_uncertainty(fas7, example_record(), None, n=3, sd=0.0, seed=1, duration_h=8.0)
    nom = ", ".join(f"{k} {u['locations'][k]['a8_ms2']['median']:.4g}" for k in fas7.output_names)
    assert last == (
        f"A(8) of the draws by Parseval (the record taken as periodic; the nominal set so: {nom}); "
        "the A(8) above starts the foot at rest: on a short record they differ by the start-up "
        "transient (docs/exposure.md)"
    )
    args = ["exposure", "fas7", "--duration-h", "8", "--n", "3", "--sd", "0", "--json"]
    assert main(args) == 0
    got = json.loads(capsys.readouterr().out)["uncertainty"]
    assert got["a8_route"] == A8_ROUTE and got["vdv_route"] == VDV_ROUTE
    assert got["nominal_a8_ms2"] == pytest.approx(u["nominal_a8_ms2"], rel=1e-12)


def test_zero_spread_vdv_is_the_filter_routes():
    """The draws' VDV is the causal filter's from rest: at zero spread exposure(method="filter")'s
    to rounding (the default method="fft" differs by its periodic weighting: 1-2 % on 10 s)."""
    fas7 = biodyn.models.fas7()
    rec = synthetic_plate_record(duration_s=3.0, seed=5)
    u = exposure_uncertainty(fas7, rec, "beta", n=2, sd=0.0, seed=1, duration_h=4.0)
    e = exposure(fas7, rec, "beta", duration_h=4.0, method="filter").vdv_exposure_ms175[1:]
    got = [u["locations"][n]["vdv_exposure_ms175"]["median"] for n in fas7.output_names]
    np.testing.assert_allclose(got, e, rtol=1e-9)
    assert "vdv_route" not in exposure_uncertainty(fas7, rec, "beta", n=2, sd=0.0, vdv=False)


def test_the_nominal_by_the_draws_route_is_the_zero_spread_median():
    """nominal_a8_ms2 is the nominal set asked for (beta, not the default alpha), with the weighting
    and the duration asked for: the zero-spread median of every location, to rounding; the result's
    keys say the routes."""
    fas7 = biodyn.models.fas7()
    rec = synthetic_plate_record(duration_s=2.0, seed=4)
    u = exposure_uncertainty(fas7, rec, "beta", n=2, sd=0.0, seed=1, weighting="Wd", duration_h=2.0)
    assert set(u) == {"n", "sd", "seed", "duration_h", "weighting", "draws", "locations",
                      "nominal_a8_ms2", "a8_route", "vdv_route"}  # fmt: skip
    assert (u["a8_route"], u["vdv_route"]) == (A8_ROUTE, VDV_ROUTE)
    assert list(u["nominal_a8_ms2"]) == list(fas7.output_names)
    for name, v in u["nominal_a8_ms2"].items():
        assert v == pytest.approx(u["locations"][name]["a8_ms2"]["median"], rel=1e-12)
    alpha = exposure_uncertainty(fas7, rec, "alpha", n=2, sd=0.0, weighting="Wd", duration_h=2.0)
    assert alpha["nominal_a8_ms2"]["toes"] != pytest.approx(u["nominal_a8_ms2"]["toes"], rel=1e-3)
