"""The loop of ``biodyn.vibration.exposure_kernel`` run as plain Python, against scipy.

``_modal_vdv`` is what numba compiles; called uncompiled (small arrays: a few ms) it is checked
here step by step against an independent composition of scipy's filters, per set and output:

- each mode's state ``z_{k+1} = mu z_k + v_k`` with ``v_k = sum_j w_j d_{k,j}`` and the output
  formed from the state before the update: ``scipy.signal.lfilter([0, 1], [1, -mu], v)``;
- ``y_k = Re(sum_i R_i z_{i,k}) + dd d_{k,0}``;
- the weighting: ``scipy.signal.sosfilt(sos, y)`` (transposed direct form II);
- ``sum_k y_k^4``.

The states carried across calls must make two calls equal to one (chunk boundaries anywhere).
The compiled kernel's own numbers against the numpy route are in ``test_exposure_vdv_draws.py``;
running uncompiled, these tests also see mutants of the loop (mutmut cannot reach compiled code).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from biodyn.vibration import exposure_kernel as ek

N_K, UP, N_MODES, N_OUT, N_SETS = 9, 4, 3, 2, 3


def _problem(n_sec, seed=0):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(N_K, UP))
    w = rng.normal(size=(N_MODES, UP, N_SETS)) + 1j * rng.normal(size=(N_MODES, UP, N_SETS))
    # stable modal factors of differing moduli and phases
    mu = rng.uniform(0.3, 0.95, (N_MODES, N_SETS)) * np.exp(
        1j * rng.uniform(-2.5, 2.5, (N_MODES, N_SETS))
    )
    rows = rng.normal(size=(N_MODES, N_OUT, N_SETS)) + 1j * rng.normal(
        size=(N_MODES, N_OUT, N_SETS)
    )
    dd = rng.normal(size=(N_OUT, N_SETS))
    if n_sec:
        # two stable sections (a band-pass-like pair), a0 = 1 as the kernel requires
        sos = signal.butter(2 * n_sec, [0.1, 0.6], btype="bandpass", output="sos")[:n_sec]
        sos = sos / sos[:, 3:4]
        sos[:, 0] *= 1.7  # gains that differ from section to section
    else:
        sos = np.zeros((0, 6))
    return d, w, mu, rows, dd, sos


def _reference(d, w, mu, rows, dd, sos):
    """y (n_k, n_out, n_sets) and sum y^4 by scipy, one set and output at a time."""
    y = np.zeros((d.shape[0], N_OUT, N_SETS))
    for s in range(N_SETS):
        z = np.zeros((d.shape[0], N_MODES), complex)
        for i in range(N_MODES):
            v = d @ w[i, :, s]
            z[:, i] = signal.lfilter([0.0, 1.0], [1.0, -mu[i, s]], v)
        for o in range(N_OUT):
            yo = (z @ rows[:, o, s]).real + dd[o, s] * d[:, 0]
            y[:, o, s] = signal.sosfilt(sos, yo) if sos.shape[0] else yo
    return y, (y**4).sum(axis=0)


def _state(n_sec):
    return (np.zeros((N_MODES, N_SETS)), np.zeros((N_MODES, N_SETS)),
            np.zeros((n_sec, 2, N_OUT, N_SETS)), np.zeros((N_OUT, N_SETS)))  # fmt: skip


def _run(d, w, mu, rows, dd, sos, state):
    zr, zi, zs, sum4 = state
    ek._modal_vdv(
        np.ascontiguousarray(d), w.real.copy(), w.imag.copy(), mu.real.copy(), mu.imag.copy(),
        rows.real.copy(), rows.imag.copy(), dd, sos, zr, zi, zs, sum4,
    )  # fmt: skip


@pytest.mark.parametrize("n_sec", [0, 1, 2])
def test_the_loop_is_scipys_filters_composed(n_sec):
    d, w, mu, rows, dd, sos = _problem(n_sec, seed=n_sec)
    _, want = _reference(d, w, mu, rows, dd, sos)
    state = _state(n_sec)
    _run(d, w, mu, rows, dd, sos, state)
    np.testing.assert_allclose(state[3], want, rtol=1e-12)
    # the modal states after the record: z_{n_k} of the recursion
    zr, zi = state[0], state[1]
    for s in range(N_SETS):
        for i in range(N_MODES):
            v = d @ w[i, :, s]
            z = 0j
            for k in range(N_K):
                z = mu[i, s] * z + v[k]
            assert zr[i, s] + 1j * zi[i, s] == pytest.approx(z, rel=1e-12)


@pytest.mark.parametrize("cut", [1, 4, 8])
def test_two_calls_are_one(cut):
    # every state (modes, sections, sums) is carried: a split record gives the whole one's sums
    d, w, mu, rows, dd, sos = _problem(2, seed=5)
    whole = _state(2)
    _run(d, w, mu, rows, dd, sos, whole)
    parts = _state(2)
    _run(d[:cut], w, mu, rows, dd, sos, parts)
    _, first = _reference(d[:cut], w, mu, rows, dd, sos)
    np.testing.assert_allclose(parts[3], first, rtol=1e-12)
    _run(d[cut:], w, mu, rows, dd, sos, parts)
    for a, b in zip(whole, parts, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14)


def test_sets_are_independent():
    # a set's sums depend on its own arrays only: changing set 2 leaves sets 0 and 1 alone
    d, w, mu, rows, dd, sos = _problem(2, seed=7)
    a = _state(2)
    _run(d, w, mu, rows, dd, sos, a)
    w2, rows2 = w.copy(), rows.copy()
    w2[:, :, 2] *= 3.0
    rows2[:, :, 2] *= -1.0
    b = _state(2)
    _run(d, w2, mu, rows2, dd, sos, b)
    np.testing.assert_array_equal(a[3][:, :2], b[3][:, :2])
    assert not np.allclose(a[3][:, 2], b[3][:, 2])


def test_switch_and_cache(monkeypatch):
    # BIODYN_NO_NUMBA: empty or "0" (spaces ignored) keeps numba, anything else turns it off
    pytest.importorskip("numba")
    monkeypatch.setattr(ek, "_KERNEL", {})
    for value, on in [("", True), ("0", True), (" 0 ", True), ("1", False), (" 1", False),
                      ("yes", False)]:  # fmt: skip
        monkeypatch.setenv("BIODYN_NO_NUMBA", value)
        assert (ek.modal_vdv_kernel() is not None) is on, value
    monkeypatch.delenv("BIODYN_NO_NUMBA")
    k = ek.modal_vdv_kernel()
    assert k is ek.modal_vdv_kernel() and k is ek._KERNEL["fn"]  # compiled once per process
    # the compiled function is the loop tested above, with the options the module states:
    # cached on disk, releasing the GIL (threads), numpy's error model
    assert k.py_func is ek._modal_vdv
    assert k.targetoptions.get("nogil") is True
    assert k.targetoptions.get("error_model") == "numpy"
    assert type(k._cache).__name__ != "NullCache"


def test_without_numba_the_kernel_is_none_and_remembered(monkeypatch):
    # numba not importable (sys.modules entry None makes the import fail): None, cached, so the
    # numpy route is used and the import is not retried on every record
    import sys

    monkeypatch.delenv("BIODYN_NO_NUMBA", raising=False)
    monkeypatch.setattr(ek, "_KERNEL", {})
    monkeypatch.setitem(sys.modules, "numba", None)
    assert ek.modal_vdv_kernel() is None
    assert ek._KERNEL == {"fn": None}
    assert ek.modal_vdv_kernel() is None
