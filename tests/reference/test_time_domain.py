"""The frequency response against a time-domain simulation that never calls the package's solve.

The reference equations of motion (``assembly.py``, first-order form with the aponeurosis'
dashpot stroke as a state) are driven by a multisine plate displacement
``u(t) = sum_k sin(2 pi f_k t + phi_k)`` and integrated with scipy's ``solve_ivp`` (LSODA: the
system is stiff, |lambda| up to 5e5 1/s against a slowest decay of 2 1/s).

Steady state without waiting for the transient (which would need ~10 s of simulated time): the
periodic solution starts from ``x0 = (I - Phi)^-1 x_T``, where ``x_T`` is the state after one
period from rest and ``Phi = expm(A T)`` the monodromy matrix (shooting on a linear system). One
more period from ``x0`` is sampled at 128 points and Fourier analysed: the steady response holds
only the excited lines (4 ... 80 Hz, below the 256 Hz Nyquist frequency), so the DFT at those
lines is exact up to the integration error.

Cases: fas7 alpha and beta, fas7 on a mat, and two "moved" vectors whose fixed parameters are
not the default set's (upper-body masses m_b 20 kg and m_c 4.5 kg, r_d and the mat's k and c
x 3.7): fas7 with its aponeurosis as a standard linear solid (a Maxwell-arm state) and the mat.

Tolerance: LSODA at rtol 1e-10 gives |T_sim - T| <= 6.7e-9 and |am_sim - am| <= 9.2e-10
(measured over the five cases, |T| up to 3.2, |am| ~ 1); the bounds 5e-8 and 5e-9 are 5-10x
those and well inside the 1e-6 the issue asks for.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

import biodyn

from .assembly import make_model, reference, state_space

F_K = np.array([4.0, 12.0, 20.0, 40.0, 80.0])  # both fitting bands; all multiples of 4 Hz
PERIOD = 0.25  # s, 1 / 4 Hz
N_SAMPLES = 128
TOL_T = 5e-8
TOL_AM = 5e-9


def _simulate(ref):
    a, b0, b1 = state_space(ref)
    phase = np.random.default_rng(0).uniform(0, 2 * np.pi, F_K.size)  # a fixed multisine
    w = 2 * np.pi * F_K

    def u(t):
        return np.sum(np.sin(np.multiply.outer(t, w) + phase), axis=-1)

    def du(t):
        return np.sum(w * np.cos(np.multiply.outer(t, w) + phase), axis=-1)

    def rhs(t, x):
        return a @ x + b0[:, 0] * u(t) + b1[:, 0] * du(t)

    opts = {"method": "LSODA", "rtol": 1e-10, "atol": 1e-12}
    first = solve_ivp(rhs, (0.0, PERIOD), np.zeros(a.shape[0]), **opts)
    x0 = np.linalg.solve(np.eye(a.shape[0]) - scipy.linalg.expm(a * PERIOD), first.y[:, -1])
    ts = np.arange(N_SAMPLES) * PERIOD / N_SAMPLES
    sim = solve_ivp(rhs, (0.0, PERIOD), x0, t_eval=np.r_[ts, PERIOD], **opts)
    assert sim.success
    x = sim.y[:, :N_SAMPLES]
    # periodicity of the computed orbit: the shooting closed it (integration error ~1e-9 of x)
    assert np.abs(sim.y[:, -1] - x0).max() <= 1e-6 * np.abs(x).max()
    n, na = ref.n, ref.na
    uu = u(ts)
    y = ref.out[:, :n] @ x[:n] + ref.out[:, n + na :] @ uu[None]
    # force of the plate on the body: dU/du + dD/du_dot (eq 33), with the stroke rate from A
    xdot = a @ x + b0 @ uu[None] + b1 @ du(ts)[None]
    iu = n + na
    coords = np.vstack([x[:n], x[2 * n :], uu[None]])
    rates = np.vstack([xdot[:n], xdot[2 * n :], du(ts)[None]])
    force = ref.K[iu] @ coords + ref.C[iu] @ rates
    lines = np.rint(F_K * PERIOD).astype(int)
    spec_u = np.fft.rfft(uu)[lines]
    t_sim = (np.fft.rfft(y, axis=1)[:, lines] / spec_u).T
    am_sim = np.fft.rfft(force)[lines] / spec_u / (-(w**2)) / ref.total_mass
    return t_sim, am_sim


def _moved(model):
    """beta with the fixed parameters moved (m_b 20 kg, m_c 4.5 kg, r_d and layer x 3.7), as in
    test_assembly.py: the reference takes them from the vector."""
    from .test_assembly import _moved as moved

    return moved(model, "beta")


@pytest.mark.parametrize(
    "name, pset",
    [
        ("fas7", "alpha"),
        ("fas7", "beta"),
        ("fas7+mat", "beta"),
        ("fas7-sls", "moved"),  # aponeurosis as a standard linear solid, other masses and r_d
        ("fas7+mat", "moved"),
    ],
)
def test_frequency_response_equals_steady_state_of_simulation(name, pset):
    model = make_model(name)
    if pset == "moved":
        pset = _moved(model)
    t_sim, am_sim = _simulate(reference(model, pset))
    got = biodyn.frequency_response(model, F_K, pset)
    np.testing.assert_allclose(got.transmissibility, t_sim, rtol=0, atol=TOL_T)
    np.testing.assert_allclose(got.apparent_mass, am_sim, rtol=0, atol=TOL_AM)
