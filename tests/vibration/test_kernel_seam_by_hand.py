"""The accelerator seam (``biodyn.kernels`` docstring) on plans written by hand, for every
implementation: a plan is nothing but arrays, so one can be typed in and its responses derived
on paper (issue 24: survivors of ``kernels/_plan_numpy.py``).

One free coordinate ``x`` on a Kelvin-Voigt element to the base ``u`` (deformation row
``d = [1, -1]``), a mass matrix with a free-base coupling ``mc`` and a base mass ``mcc`` (a segment
hinged at the base has both), an output with a base term ``out_c``, and the damping parameter in
column 0. With ``Z = K - w^2 M + i w C`` and ``u = 1``: ``x = -Z_FC / Z_FF =
(k + i w c + w^2 mc) / (k + i w c - w^2 m)``, ``T = x + out_c``; the base force per unit base
acceleration is the whole system's inertia along the rigid translation ``s = [1, 1]``,
``s^T M [x, 1] = (m + mc) x + mc + mcc`` (Newton's second law), over the static mass
``s^T M s = m + 2 mc + mcc``.
"""

from __future__ import annotations

import numpy as np
import pytest

from biodyn import kernels
from biodyn.kernels import KernelPlan
from biodyn.kernels._plan_numpy import plan_numpy

M, MC, MCC, OUT_C = 2.0, 0.5, 3.0, 0.25
W = 2 * np.pi * np.array([0.0, 1.5, 7.0, 40.0])
_I = np.intp


def _numba(plan, w, p):
    if not kernels.available():
        pytest.skip("numba kernel unavailable")
    return kernels.run_plan(plan, w, p)


IMPLEMENTATIONS = {"numba": _numba, "numpy": plan_numpy}


@pytest.fixture(params=sorted(IMPLEMENTATIONS))
def impl(request):
    return IMPLEMENTATIONS[request.param]


def hand_plan(m0, m_col=(), m_g=None, m_cc=MCC):
    """The one-coordinate plan; parameters: column 0 damping c, column 1 stiffness k."""
    return KernelPlan(
        order=np.array([0], _I),
        n_leaf=0,
        leaf_nbr=np.zeros(1, _I),
        d=np.array([[1.0, -1.0]]),
        k_col=np.array([1], _I),
        c_col=np.array([0], _I),
        arm_k=np.zeros(0, _I),
        arm_r=np.zeros(0, _I),
        arm_c=np.zeros(0, _I),
        arm_e=np.zeros(0, _I),
        m0=np.array(m0, dtype=float),
        m_col=np.array(m_col, _I),
        m_g=np.zeros((0, 1, 2)) if m_g is None else np.array(m_g, dtype=float),
        s=np.array([1.0, 1.0]),
        m_cc=float(m_cc),
        out_f=np.array([[1.0]]),
        out_c=np.array([OUT_C]),
        supported=True,
    )


def test_a_plan_typed_in_gives_the_responses_derived_by_hand(impl):
    plan = hand_plan([[M, MC]])
    c = np.array([30.0, 4.0])
    k = np.array([1e4, 2.5e3])
    p = np.column_stack([c, k])  # the damping in column 0
    t, am, flag = impl(plan, W, p)
    assert not flag.any()
    zk = k[:, None] + 1j * W[None] * c[:, None]
    x = (zk + W[None] ** 2 * MC) / (zk - W[None] ** 2 * M)
    # rtol 1e-12: one 1x1 solve; the same rational function evaluated two ways
    np.testing.assert_allclose(t[:, :, 0], x + OUT_C, rtol=1e-12)
    want_am = ((M + MC) * x + MC + MCC) / (M + 2 * MC + MCC)
    np.testing.assert_allclose(am, want_am, rtol=1e-12)
    # at w = 0 the mass moves with the base: T = 1 + out_c, apparent mass 1
    np.testing.assert_allclose(t[:, 0, 0], 1.0 + OUT_C, rtol=1e-14)
    np.testing.assert_allclose(am[:, 0], 1.0, rtol=1e-14)


def test_non_finite_results_are_flagged_set_by_set(impl):
    # the mass is parameter 2 (m0 = 0, dM/dp2 = 1 on the free diagonal), the base massless:
    # set 0 is ordinary; set 1 has a NaN stiffness (T and the apparent mass are NaN); set 2 has
    # a zero mass, so the static mass is 0 and only the apparent mass is not finite (T = 1 +
    # out_c: the coordinate follows the base)
    plan = hand_plan([[0.0, 0.0]], m_col=[2], m_g=[[[1.0, 0.0]]], m_cc=0.0)
    w = W[1:]
    p = np.array([[30.0, 1e4, 2.0], [30.0, np.nan, 2.0], [30.0, 1e4, 0.0]])
    with np.errstate(all="ignore"):
        t, am, flag = impl(plan, w, p)
    assert flag.tolist() == [False, True, True]
    zk = 1e4 + 1j * w * 30.0
    np.testing.assert_allclose(t[0, :, 0], zk / (zk - w**2 * 2.0) + OUT_C, rtol=1e-12)
    np.testing.assert_allclose(am[0], zk / (zk - w**2 * 2.0), rtol=1e-12)
