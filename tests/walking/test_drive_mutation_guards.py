"""Fast guards of biodyn.walking.drive on a two-mass model driven by a known force (no walk7 fit).

The model: a foot m1 = 2 kg on the ground through k1 = 4e4 N/m, c1 = 200 N s/m (the element
``right_foot``, output T1) and a body m2 = 6 kg on the foot through k2 = 2e4 N/m, c2 = 100 N s/m.
Driven by ``F_j = a0_j + a1_j cos(w tau) + b1_j sin(w tau)`` (w = 2 pi / T, tau = time since the
right heel strike), the periodic steady state is, by Newton's law in the frequency domain,
``X = (K - w^2 M + i w C)^-1 (a1 - i b1)`` and the ground force
``T1 = (m1 + m2) g - sum a0 - Re[(k1 + i w c1) X_1 e^(i w tau)]`` (with a mass scale ``s``, every
mass, stiffness and damping times ``s``). The exact integrator with 0.1 ms steps matches this to
about 1e-6 N (measured); the tests allow 1e-4 N, the effect of any wrong instant, phase, mass,
force or output is newtons.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.constants import g as G

from biodyn.errors import BiodynError
from biodyn.model.loader import model_from_dict
from biodyn.walking.drive import DrivenResponse, forces_block, load_forces, run_forces

M1, M2, K1, C1, K2, C2 = 2.0, 6.0, 4.0e4, 200.0, 2.0e4, 100.0
T = 0.8
START = 0.1
TOL = 1e-4  # N


HEAVY = {"m_b": 9.0, "k2": 3.0e4}  # a second parameter set: a heavier body on a stiffer leg


def two_mass():
    par = {n: {"unit": "1", "lower": 1e-6, "upper": 1e9} for n in ("k1", "c1", "k2", "c2", "m_b")}
    kv = {"type": "kelvin_voigt", "direction": "vertical"}
    values = {"k1": K1, "c1": C1, "k2": K2, "c2": C2, "m_b": M2}
    return model_from_dict(
        {
            "model": {"name": "two", "default_set": "default"},
            "bodies": [
                {"type": "base", "name": "ground", "coordinate": "y0"},
                {"type": "point_mass", "name": "foot", "coordinate": "y1", "mass": M1},
                {"type": "point_mass", "name": "body", "coordinate": "y2", "mass": "m_b"},
            ],
            "elements": [
                {**kv, "name": "right_foot", "between": ["ground", "foot"]}
                | {"stiffness": "k1", "damping": "c1"},
                {**kv, "name": "leg", "between": ["foot", "body"]}
                | {"stiffness": "k2", "damping": "c2"},
            ],
            "parameters": par,
            "parameter_sets": {
                "default": {"values": values},
                "heavy": {"values": values | HEAVY},
            },
            "configurations": {"right": {"inactive": []}, "flight": {"inactive": ["right_foot"]}},
            "metadata": {"ground_forces": {"T1": "right_foot"}},
        }
    )


def closed_t1(tau, coef, scale=1.0, m2=M2, k2=K2):
    """T1 (N) of the periodic steady state under the forces ``coef`` (m1, m2: a0, a1, b1)."""
    a0, a1, b1 = np.asarray(coef, dtype=float).T
    m = np.diag([M1, m2]) * scale
    k = np.array([[K1 + k2, -k2], [-k2, k2]]) * scale
    c = np.array([[C1 + C2, -C2], [-C2, C2]]) * scale
    w = 2 * np.pi / T
    x = np.linalg.solve(k - w**2 * m + 1j * w * c, a1 - 1j * b1)
    dyn = np.real(-(K1 + 1j * w * C1) * scale * x[0] * np.exp(1j * w * np.asarray(tau)))
    return (M1 + m2) * scale * G - a0.sum() + dyn


COEF = [[0.0, 0.0, 0.0], [10.0, 30.0, 20.0]]  # a force on the body only


def block(**kw):
    b = {
        "fourier_coefficients_n": {"m2": COEF[1]},  # m1 left out: no force on the foot
        "period_s": T,
        "n_harmonics": 1,
        "schedule": {"boundaries_s": [START, START + T], "supports": ["right"]},
        "body_mass_kg": M1 + M2,
        "max_step_s": 1e-4,
    }
    return b | kw


def test_the_driven_ground_force_is_newtons():
    tau = np.array([0.5, 0.0, 0.25, 0.5, 0.61])  # unsorted, one instant twice
    offset = np.array([0.0, 0.5, -2.0, 0.0, 0.25])
    fitted = closed_t1(tau, COEF) + offset
    fg = {"tau_s": tau.tolist(), "T1_n": fitted.tolist()}
    r = run_forces(block(fitted_ground_force=fg), model=two_mass())
    assert isinstance(r, DrivenResponse)
    np.testing.assert_allclose(r.ground_force_fit, closed_t1(tau, COEF), atol=TOL)
    np.testing.assert_array_equal(r.tau_fit, tau)
    np.testing.assert_array_equal(r.fitted, fitted)
    assert r.max_difference_n == pytest.approx(2.0, abs=TOL)
    # the response over one period from the heel strike, 1 ms apart by default
    resp = r.response
    np.testing.assert_allclose(resp.t, START + np.arange(0.0, T, 0.001), atol=1e-12)
    np.testing.assert_allclose(
        resp.ground_forces[0, :, 0], closed_t1(resp.t - START, COEF), atol=TOL
    )
    assert resp.method == "exact" and resp.contact == "switched"
    # the true peak over the period, against the closed form's maximum on a fine grid
    fine = closed_t1(np.linspace(0.0, T, 200001), COEF)
    assert resp.peak_ground_forces[0, 0] == pytest.approx(fine.max(), abs=1e-3)


def test_forces_on_both_masses_and_the_body_mass_scale():
    coef = [[-5.0, 8.0, -3.0], [10.0, 30.0, 20.0]]
    b = block(body_mass_kg=2 * (M1 + M2), dt=None)  # twice the model's mass: scale 2
    b.pop("dt")
    b["fourier_coefficients_n"] = {"m1": coef[0], "m2": coef[1]}
    tau = np.array([0.0, 0.1, 0.3, 0.7])
    b["fitted_ground_force"] = {"tau_s": tau.tolist(), "T1_n": closed_t1(tau, coef, 2.0).tolist()}
    r = run_forces(b, model=two_mass(), dt=0.002)
    np.testing.assert_allclose(r.ground_force_fit, closed_t1(tau, coef, 2.0), atol=TOL)
    assert r.max_difference_n < TOL
    np.testing.assert_allclose(r.response.t, START + np.arange(0.0, T, 0.002), atol=1e-12)
    # momentum over a period: the mean ground force is the scaled weight less the mean forces
    mean = r.response.ground_forces[0, :, 0].mean()
    assert mean == pytest.approx(2 * (M1 + M2) * G - 5.0, abs=1e-6 * mean)


def test_the_step_of_the_block_and_the_step_given():
    tau = np.array([0.0, 0.25, 0.5])
    # the block's own 0.1 ms step is used when none is given: 1e-6 N; the coarse step of the
    # fitted instants alone (no step) errs by about a newton
    r = run_forces(block(fitted_ground_force={"tau_s": tau.tolist()}), model=two_mass())
    np.testing.assert_allclose(r.ground_force_fit, closed_t1(tau, COEF), atol=TOL)
    coarse = block(max_step_s=0.2, fitted_ground_force={"tau_s": tau.tolist()})
    assert (
        np.abs(run_forces(coarse, model=two_mass()).ground_force_fit - closed_t1(tau, COEF)).max()
        > 10 * TOL
    )
    r = run_forces(coarse, model=two_mass(), max_step=1e-4)  # the argument wins
    np.testing.assert_allclose(r.ground_force_fit, closed_t1(tau, COEF), atol=TOL)
    # no fitted T1 in the block: no difference to report
    assert np.isnan(r.max_difference_n) and r.fitted.size == 0


def test_instants_are_rounded_to_the_time_resolution():
    tau = np.array([0.003, 0.252, 0.5])
    fg = {"tau_s": tau.tolist()}
    r = run_forces(block(time_resolution_s=0.01, fitted_ground_force=fg), model=two_mass())
    np.testing.assert_allclose(r.ground_force_fit, closed_t1([0.0, 0.25, 0.5], COEF), atol=TOL)
    assert np.abs(closed_t1(tau, COEF) - closed_t1([0.0, 0.25, 0.5], COEF))[:2].min() > 0.4
    np.testing.assert_array_equal(r.tau_fit, tau)  # the instants reported are the fit's own


def test_the_impact_pulse_is_added_to_t1():
    tau = np.array([0.0, 0.02, 0.049, 0.3, T - 0.01])
    imp = {"duration_s": 0.05, "amplitude_n": {"T1": 40.0, "T2": 99.0}}
    fg = {"tau_s": tau.tolist()}
    r = run_forces(block(impact_pulse=imp, fitted_ground_force=fg), model=two_mass())
    # a half sine sin(pi tau / d) from the right heel strike (tau = 0) for d = 0.05 s
    pulse = np.where(tau < 0.05, np.sin(np.pi * tau / 0.05), 0.0)
    np.testing.assert_allclose(r.ground_force_fit, closed_t1(tau, COEF) + 40.0 * pulse, atol=TOL)
    # no T1 amplitude: no pulse
    imp0 = {"duration_s": 0.05, "amplitude_n": {"T2": 99.0}}
    r0 = run_forces(block(impact_pulse=imp0, fitted_ground_force=fg), model=two_mass())
    np.testing.assert_allclose(r0.ground_force_fit, closed_t1(tau, COEF), atol=TOL)


def test_method_and_contact_reach_the_simulation():
    tau = np.array([0.0, 0.4])
    fg = {"tau_s": tau.tolist()}
    r = run_forces(
        block(fitted_ground_force=fg), model=two_mass(), method="rk4", max_step=4e-4, dt=0.01
    )
    assert r.response.method == "rk4"
    np.testing.assert_allclose(r.ground_force_fit, closed_t1(tau, COEF), atol=TOL)
    b = block(contact="zero-force", fitted_ground_force=fg)
    assert run_forces(b, model=two_mass()).response.contact == "zero-force"


class _Form:
    form = "fourier"
    period = T
    n_harmonics = 1

    def force_coefficients(self, theta):
        out = np.zeros((2, 3))
        out[0], out[1] = theta[:3], theta[3:]
        return out


class _Fit:
    """A stand-in MotiveFit whose fitted T1 is the closed form at its right-foot samples."""

    def __init__(self, options):
        self.form = _Form()
        self.theta = np.array(COEF).reshape(-1)
        tau = np.array([0.4, 0.1, 0.4, 0.0, 0.2, 0.1])
        outputs = np.array([0, 0, 1, 0, 1, 0])
        fitted = closed_t1(tau, COEF)
        fitted[outputs == 1] = -1.0  # left-foot samples: left out of the block
        fitted[1] += 3.0  # the earlier of the two samples at 0.1 s (the sort keeps the order)
        self.data = type("D", (), {"outputs": outputs, "tau": tau})()
        self.fitted = fitted
        self.schedule = type("S", (), {"boundaries": np.array([START, START + T]),
                                       "supports": ("right",)})()  # fmt: skip
        self.body_mass_kg = np.float64(M1 + M2)
        self.options = options


def test_forces_block_holds_what_reproduces_the_fit():
    fit = _Fit({"max_step": 1e-4})
    b = forces_block(fit)
    assert b["form"] == "fourier" and b["period_s"] == T and b["n_harmonics"] == 1
    assert type(b["n_harmonics"]) is int and type(b["body_mass_kg"]) is float
    assert b["coefficient_order"] == (
        "a0, a1, b1, ..., aN, bN of F(tau) = a0 + sum an cos(2 pi n tau / T) + bn sin(2 pi n "
        "tau / T), tau = time since the right heel strike (N, upward positive)"
    )
    assert b["fourier_coefficients_n"] == {"m1": COEF[0], "m2": COEF[1]}
    assert b["schedule"] == {"boundaries_s": [START, START + T], "supports": ["right"]}
    assert b["body_mass_kg"] == M1 + M2
    assert b["contact"] == "switched" and b["max_step_s"] == 1e-4
    assert b["time_resolution_s"] is None and b["impact_pulse"] is None
    fg = b["fitted_ground_force"]
    assert fg["tau_s"] == [0.0, 0.1, 0.1, 0.4]  # the right-foot samples in time order
    want = closed_t1([0.0, 0.1, 0.1, 0.4], COEF) + np.array([0.0, 3.0, 0.0, 0.0])
    np.testing.assert_allclose(fg["T1_n"], want, rtol=1e-15)
    json.dumps(b)  # plain JSON values
    # the round trip: the block drives the model to the fitted ground force
    r = run_forces(b, model=two_mass())
    assert r.max_difference_n == pytest.approx(3.0, abs=TOL)


def test_forces_block_options():
    imp = {"duration_s": 0.05, "amplitude_n": {"T1": 1.0}}
    b = forces_block(_Fit({"contact": "zero-force", "time_resolution": 1e-5, "impact": imp}))
    assert b["contact"] == "zero-force" and b["time_resolution_s"] == 1e-5
    assert b["impact_pulse"] == imp
    assert b["max_step_s"] == 0.002  # the fit's default step


def test_load_forces_sources(tmp_path):
    blk = block()
    assert load_forces(blk) is blk  # a block as it is
    assert load_forces({"forces": blk, "other": 1}) is blk  # a whole motive-forces JSON
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"forces": blk}))
    assert load_forces(path) == blk
    assert load_forces(str(path)) == blk


def test_load_forces_refusals(tmp_path):
    missing = tmp_path / "none.json"
    with pytest.raises(BiodynError) as e:
        load_forces(missing)
    assert str(e.value) == f"--forces {missing}: cannot read it (No such file or directory)"
    bad = tmp_path / "bad.json"
    bad.write_text('{"forces":\n  nope}')
    with pytest.raises(BiodynError) as e:
        load_forces(bad)
    assert str(e.value) == f"--forces {bad}: not JSON (Expecting value, line 2)"
    lst = tmp_path / "list.json"
    lst.write_text("[1, 2]")
    with pytest.raises(BiodynError) as e:
        load_forces(lst)
    assert str(e.value) == (
        f"--forces {lst}: expected the JSON of `biodyn motive-forces --json` (a 'forces' "
        "block); missing fourier_coefficients_n, period_s, n_harmonics, schedule, body_mass_kg"
    )
    part = {k: v for k, v in block().items() if k not in ("period_s", "body_mass_kg")}
    with pytest.raises(BiodynError) as e:
        load_forces({"forces": part})
    assert str(e.value) == (
        "--forces <dict>: expected the JSON of `biodyn motive-forces --json` (a 'forces' "
        "block); missing period_s, body_mass_kg"
    )
    with pytest.raises(BiodynError, match=r"missing n_harmonics$"):
        load_forces({k: v for k, v in block().items() if k != "n_harmonics"})
    with pytest.raises(BiodynError, match=r"missing schedule$"):
        load_forces({k: v for k, v in block().items() if k != "schedule"})


def test_the_parameter_set_reaches_the_model_and_the_mass_scale():
    # the heavy set: m2 = 9 kg (a mass named by a parameter), k2 = 3e4 N/m; a block of 16.5 kg
    # scales that 11 kg model by 1.5 (with the default set's 8 kg it would be 2.0625)
    tau = np.array([0.0, 0.2, 0.45])
    b = block(body_mass_kg=1.5 * (M1 + HEAVY["m_b"]), fitted_ground_force={"tau_s": tau.tolist()})
    r = run_forces(b, model=two_mass(), params="heavy", dt=0.01)
    want = closed_t1(tau, COEF, 1.5, m2=HEAVY["m_b"], k2=HEAVY["k2"])
    np.testing.assert_allclose(r.ground_force_fit, want, atol=TOL)


def test_a_block_without_fitted_instants_still_runs():
    # the fitted ground force is optional (load_forces does not require it): the periodic
    # response is returned and there is nothing to compare (before: an error on an empty `t`)
    b = block()
    assert "fitted_ground_force" not in b
    r = run_forces(b, model=two_mass(), dt=0.01)
    assert r.tau_fit.size == r.ground_force_fit.size == r.fitted.size == 0
    assert np.isnan(r.max_difference_n)
    resp = r.response
    np.testing.assert_allclose(
        resp.ground_forces[0, :, 0], closed_t1(resp.t - START, COEF), atol=TOL
    )
    r2 = run_forces(block(fitted_ground_force={"T1_n": []}), model=two_mass(), dt=0.01)
    assert r2.tau_fit.size == 0 and np.isnan(r2.max_difference_n)


def test_the_default_model_is_walk7_scaled_to_the_block():
    # no motive force, both feet on the ground all period: the static state, so the two
    # ground forces carry the weight of the block's body mass (walk7's 80.5 kg scaled to 70)
    b = {
        "fourier_coefficients_n": {},
        "period_s": 1.0,
        "n_harmonics": 1,
        "schedule": {"boundaries_s": [0.0, 1.0], "supports": ["double"]},
        "body_mass_kg": 70.0,
        "fitted_ground_force": {"tau_s": [0.0, 0.5]},
    }
    r = run_forces(b, dt=0.25)
    assert r.response.outputs == ("T1", "T2") and r.response.coordinates[0] == "y1"
    np.testing.assert_allclose(r.response.ground_forces[0].sum(axis=1), 70.0 * G, rtol=1e-9)
