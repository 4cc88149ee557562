"""The heel-strike impact pulse beside walk7 (issue 21, "Impacts"; biodyn.walking.impact).

Independent sources: the half-sine's closed form, a linear problem built here with a known
pulse, and a stride simulated by walk7 with known forces plus a known pulse (the simulation is
the closed form the fit must return).
"""

from __future__ import annotations

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError
from biodyn.walking.drive import forces_block, run_forces
from biodyn.walking.harmonics_choice import heel_strike_residual
from biodyn.walking.impact import (
    IMPACT_DURATIONS_S,
    impact_columns,
    impact_summary,
    solve_with_impact,
)
from biodyn.walking.motive import fit_motive_forces
from biodyn.walking.motive_record import analyze_record


def test_impact_columns_are_half_sines_from_each_heel_strike():
    tau = np.array([0.0, 0.01, 0.02, 0.03, 0.04, 0.5, 0.51, 0.99, 0.995])
    out = np.array([0, 0, 0, 0, 0, 1, 1, 1, 1])
    c = impact_columns(tau, out, 0.04, [0.0, 0.98], 1.0)
    assert c.shape == (9, 2)
    # T1: sin(pi s / d) on [0, d): 0, sin(pi/4), 1, sin(3 pi/4), then 0 at s = d
    assert c[:5, 0] == pytest.approx([0.0, np.sqrt(0.5), 1.0, np.sqrt(0.5), 0.0], abs=1e-12)
    assert not c[5:, 0].any() and not c[:5, 1].any()
    # T2 from its heel strike at 0.98 s: 0.99 s is 10 ms in, 0.995 s 15 ms, 0.5 s far away
    assert c[7, 1] == pytest.approx(np.sin(np.pi * 0.25), abs=1e-9)
    assert c[8, 1] == pytest.approx(np.sin(np.pi * 0.375), abs=1e-9)
    assert c[5, 1] == 0.0 and c[6, 1] == 0.0
    # periodic: 10 ms before the next right heel strike is not inside the pulse, 10 ms after is
    w = impact_columns(np.array([0.99, 1.01]), np.array([0, 0]), 0.04, [0.0], 1.0)
    assert w[0, 0] == 0.0 and w[1, 0] == pytest.approx(np.sqrt(0.5), abs=1e-9)


def _lstsq(x, y):
    return SimpleNamespace(theta=np.linalg.lstsq(x, y, rcond=None)[0])


def test_a_known_pulse_is_found_on_a_linear_problem():
    rng = np.random.default_rng(3)
    tau = np.sort(rng.uniform(0.0, 1.0, 400))
    outs = np.zeros(tau.size, dtype=np.intp)
    x = np.column_stack([np.cos(2 * np.pi * k * tau) for k in range(4)])
    theta = np.array([700.0, -200.0, 50.0, 10.0])
    d0, a0 = 0.03, 180.0
    y = x @ theta + a0 * impact_columns(tau, outs, d0, [0.0], 1.0)[:, 0]

    def cols(d):
        return impact_columns(tau, outs, d, [0.0], 1.0)

    sol, imp = solve_with_impact(x, y, cols, tau.size, _lstsq)
    assert imp["duration_s"] == d0 and d0 in IMPACT_DURATIONS_S
    assert imp["amplitude_n"]["T1"] == pytest.approx(a0, rel=1e-9)
    assert sol.theta == pytest.approx(theta, rel=1e-9)
    # a dip is no impact: no duration gives a positive amplitude, so no pulse
    sol2, imp2 = solve_with_impact(x, x @ theta - 50.0 * cols(0.03)[:, 0], cols, tau.size, _lstsq)
    assert imp2 is None
    assert sol2.theta == pytest.approx(_lstsq(x, x @ theta - 50.0 * cols(0.03)[:, 0]).theta)


def test_a_pulse_that_does_not_lower_the_residual_is_not_kept():
    # a solver whose solutions of the pulse-free (projected) problems are poor: the joint fits
    # leave more residual than the fit without a pulse, so the criterion keeps no pulse
    tau = np.linspace(0.0, 1.0, 200, endpoint=False)
    outs = np.zeros(tau.size, dtype=np.intp)
    x = np.column_stack([np.ones_like(tau), np.cos(2 * np.pi * tau)])
    y = x @ [800.0, -300.0] + 60.0 * impact_columns(tau, outs, 0.04, [0.0], 1.0)[:, 0]
    calls = []

    def solve(xx, yy):
        calls.append(1)
        return _lstsq(xx, yy) if len(calls) == 1 else SimpleNamespace(theta=np.zeros(2))

    sol, imp = solve_with_impact(
        x, y, lambda d: impact_columns(tau, outs, d, [0.0], 1.0), 200, solve
    )
    assert imp is None and len(calls) == 1 + len(IMPACT_DURATIONS_S)
    assert sol.theta == pytest.approx(_lstsq(x, y).theta)


@pytest.fixture(scope="module")
def pulsed():
    """The shipped record's first stride with a known 200 N, 30 ms half-sine added at heel
    strike (the fit without it must leave a residual there, the fit with it must find it)."""
    from biodyn.data import walking_grf_path

    rec = biodyn.read_grf(walking_grf_path())
    fit0 = analyze_record(rec, max_strides=1, whole_record=False).stride_fits[0]
    data = fit0.data
    bump = 200.0 * impact_columns(data.tau, data.outputs, 0.03, [0.0], fit0.period_s)[:, 0]
    data = dataclasses.replace(data, y=fit0.fitted + bump)  # the model's own T1 plus the pulse
    kw = {"contact_anchor": 1.0, "max_step": fit0.options["max_step"]}
    plain = fit_motive_forces(fit0.system, data, **kw)
    with_pulse = fit_motive_forces(fit0.system, data, impact_pulse=True, **kw)
    return fit0, plain, with_pulse


def test_the_pulse_on_a_simulated_stride_is_found_and_the_heel_strike_residual_falls(pulsed):
    _, plain, fit = pulsed
    imp = fit.options["impact"]
    # the record is sampled at 100 Hz: the 30 ms pulse has 3 samples, so the grid's
    # neighbours are close; the amplitude within 10 % of the true 200 N
    assert imp["duration_s"] in (0.025, 0.03, 0.04)
    assert imp["amplitude_n"]["T1"] == pytest.approx(200.0, rel=0.10)
    before = heel_strike_residual([plain])["heel_strike_residual_rms_n"]
    after = heel_strike_residual([fit])["heel_strike_residual_rms_n"]
    assert after < 0.5 * before, (before, after)
    assert fit.r2 > plain.r2 and fit.rms_error_n < plain.rms_error_n


def test_predict_and_the_driven_model_hold_the_pulse(pulsed):
    _, _, fit = pulsed
    right = fit.data.outputs == 0
    # predict() adds the pulse (the fitted samples come from the same superposition)
    assert fit.predict(fit.data.tau[right]) == pytest.approx(fit.fitted[right], abs=0.2)
    block = json.loads(json.dumps(forces_block(fit)))
    assert block["impact_pulse"]["duration_s"] == fit.options["impact"]["duration_s"]
    driven = run_forces(block)
    assert driven.max_difference_n < 1.0  # `simulate walk7 --forces` reproduces the fit
    without = run_forces({**block, "impact_pulse": None})
    assert without.max_difference_n > 100.0  # the pulse is most of the difference otherwise


def test_json_block_and_refusals(pulsed):
    _, plain, fit = pulsed
    assert impact_summary([plain]) == {"impact_pulse": None}
    block = impact_summary([fit])["impact_pulse"]
    a = fit.options["impact"]["amplitude_n"]["T1"]
    assert block["amplitude_t1_n"] == [a]
    assert block["amplitude_t1_bw"] == [pytest.approx(a / fit.body_weight_n, rel=1e-12)]
    assert block["n_strides_with_pulse"] == 1 and block["n_strides"] == 1
    from biodyn.walking.motive_kinematics import fit_with_kinematics

    with pytest.raises(BiodynError, match="not fitted together with the impact pulse"):
        fit_with_kinematics(fit, None, 0.0)  # type: ignore[arg-type]


def test_cli_impact_pulse_json(capsys):
    from biodyn.cli import main
    from biodyn.data import walking_grf_path

    args = ["motive-forces", "--grf", str(walking_grf_path()), "--max-strides", "2"]
    assert main([*args, "--no-whole-record", "--json", "--impact-pulse"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["impact_pulse"]["durations_tried_s"] == list(IMPACT_DURATIONS_S)
    ip = out["impact_pulse"]
    assert ip["n_strides"] == 2 and len(ip["amplitude_t1_n"]) == ip["n_strides_with_pulse"]
    # the forces block (simulate --forces) carries the first stride's pulse
    first = out["forces"]["impact_pulse"]
    assert first is None or first["amplitude_n"]["T1"] == ip["amplitude_t1_n"][0]
    assert main([*args, "--no-whole-record", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["impact_pulse"] is None
