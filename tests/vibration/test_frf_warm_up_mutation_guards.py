"""Mutation guards for ``biodyn.kernels._frf_numba.warm_up`` (issue 24).

``warm_up`` compiles the numba kernel (or loads it from numba's on-disk cache) by calling it once
on a one-coordinate problem. mutmut mutates only ``warm_up``: the kernel and its inlined steps
are ``@njit``-decorated, and mutmut skips decorated functions (their numbers are checked against
the numpy plan in ``test_kernel.py``, ``test_kernel_contract.py`` and ``test_kernel_plan_guards.py``).

What ``warm_up`` must do, checked here against two independent sources:

- its call is the plan that :func:`biodyn.kernels.plan_for` builds for the same problem, a unit
  mass on a unit spring and a unit dashpot to the plate (``k = c = m = 1``) at ``w = 1 rad/s``:
  every argument of the same numba type (so the real calls reuse the specialization compiled at
  start-up instead of compiling another one in the middle of a run), shape and value;
- the kernel's answer to it is the closed form of that oscillator,
  ``T = (k + i w c) / (k - w^2 m + i w c) = (1 + i) / i = 1 - i``, and the apparent mass of a
  single mass over its static mass is the same ``1 - i``; no set is flagged.
"""

from __future__ import annotations

import numpy as np
import pytest
from tests.vibration.test_kernel_mutation_guards import chain

from biodyn import kernels

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba kernel unavailable")

numba = pytest.importorskip("numba")

#: the kernel's arguments, in order (kernels._frf_numba.frf_kernel)
NAMES = ("p", "w", "n_leaf", "leaf_nbr", "d", "k_col", "c_col", "arm_k", "arm_r", "arm_c",
         "arm_e", "m0", "m_col", "m_g", "s", "m_cc", "out_f", "out_c", "limit2", "t_out",
         "am_out", "flag")  # fmt: skip


def _types(args):
    return tuple(numba.typeof(a) for a in args)


def _recorder(calls, expected_types=None):
    """Record the kernel's arguments, then run it; with ``expected_types``, a call of other
    numba types fails before the kernel runs (numba would compile a new specialization for it,
    which is the failure itself and takes half a minute)."""
    from biodyn.kernels import _frf_numba

    real = _frf_numba.frf_kernel

    def record(*args):
        calls.append(args)
        if expected_types is not None:
            assert _types(args) == expected_types, "not the signature of the real calls"
        return real(*args)

    return record


def _warm_up_call(monkeypatch):
    from biodyn.kernels import _frf_numba

    real, *_ = _plan_call(monkeypatch)
    calls: list[tuple] = []
    monkeypatch.setattr(_frf_numba, "frf_kernel", _recorder(calls, _types(real)))
    assert _frf_numba.warm_up() is None
    assert len(calls) == 1
    return calls[0]


def _plan_call(monkeypatch):
    """The arguments the real route passes for the unit oscillator at w = 1 rad/s."""
    calls: list[tuple] = []
    monkeypatch.setitem(kernels._STATE, "fn", _recorder(calls))
    model = chain(1, masses=(1.0,))
    assert model.parameter_names == ("k1", "c1")
    t, am, flag = kernels.run_plan(
        kernels.plan_for(model, None), np.array([1.0]), np.array([[1.0, 1.0]])
    )
    assert len(calls) == 1
    return calls[0], t, am, flag


def test_warm_up_compiles_the_signature_of_the_real_calls(monkeypatch):
    from biodyn.kernels import _frf_numba

    real, *_ = _plan_call(monkeypatch)
    warm: list[tuple] = []
    monkeypatch.setattr(_frf_numba, "frf_kernel", lambda *args: warm.append(args))  # not run
    _frf_numba.warm_up()
    assert len(warm) == 1 and len(warm[0]) == len(real) == len(NAMES)
    for name, a, b in zip(NAMES, warm[0], real, strict=True):
        assert numba.typeof(a) == numba.typeof(b), name


def test_warm_up_is_the_plan_of_a_unit_oscillator(monkeypatch):
    warm = _warm_up_call(monkeypatch)
    real, *_ = _plan_call(monkeypatch)
    for name, a, b in zip(NAMES, warm, real, strict=True):
        if name == "limit2":  # any bound: the one multiplier of this problem is the right side's
            assert np.isfinite(a) and a > 1.0, name
            continue
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape, name
        np.testing.assert_array_equal(a, b, err_msg=name)  # outputs after the call included


def test_warm_up_problem_gives_the_closed_form_of_the_oscillator(monkeypatch):
    warm = _warm_up_call(monkeypatch)
    t_out, am_out, flag = warm[-3:]
    k = c = m = w = 1.0
    expected = (k + 1j * w * c) / (k - w**2 * m + 1j * w * c)
    assert expected == pytest.approx(1 - 1j)
    assert t_out.shape == (1, 1, 2) and am_out.shape == (1, 1, 2)
    assert complex(*t_out[0, 0]) == pytest.approx(expected, abs=1e-14)
    assert complex(*am_out[0, 0]) == pytest.approx(expected, abs=1e-14)
    assert flag.tolist() == [0]
    # the real route on the same problem agrees (a second method for the same numbers)
    _, t, am, flag_real = _plan_call(monkeypatch)
    assert t[0, 0, 0] == pytest.approx(expected, abs=1e-14)
    assert am[0, 0] == pytest.approx(expected, abs=1e-14)
    assert flag_real.tolist() == [False]
