"""Which sets ``response_arrays`` sends to the compiled kernel, and the kernel's hand-back (p24-core).

Documented in :mod:`biodyn.kernels` and :func:`biodyn.vibration.frequency._chunk_response`:
batches of at least ``MIN_KERNEL_SETS`` (8) sets go to the kernel, fewer to the numpy
reference; one decision holds for the whole batch (every chunk); the sets the kernel flags
(``redo``) are recomputed by the numpy reference. A spy wraps the real kernel, so the numbers
are checked too: against the single-DOF closed form ``T = (k + i w c) / (k - m w^2 + i w c)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from biodyn import kernels
from biodyn.model import load_model
from biodyn.vibration import frequency as fr

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba not available")

F = np.linspace(1.0, 30.0, 30)


def t_sdof(k, c, m=10.0):
    w = 2 * np.pi * F
    return (k + 1j * w * c) / (k - m * w**2 + 1j * w * c)


@pytest.fixture
def spy(monkeypatch):
    real = kernels.response_kernel
    seen: list[int] = []
    state = {"flag": None}

    def wrapped(model, w, params, locations=None, **kw):
        seen.append(params.shape[0])
        t, am, redo = real(model, w, params, locations, **kw)
        if state["flag"] is not None:  # pretend the kernel flagged a set: garbage, redo
            i = state["flag"]
            t[i], am[i], redo[i] = np.nan, np.nan, True
        return t, am, redo

    monkeypatch.setattr(kernels, "response_kernel", wrapped)
    return seen, state


def batch(sdof_toml, n):
    model = load_model(sdof_toml(mass=10.0))
    k = 4.0e4 * (1.0 + 0.05 * np.arange(n))
    return model, np.column_stack([k, np.full(n, 120.0)]), k


def test_eight_sets_go_to_the_kernel_seven_do_not(sdof_toml, spy):
    seen, _ = spy
    model, p, k = batch(sdof_toml, 8)
    t, _ = fr.response_arrays(model, F, p)
    assert seen == [8]
    np.testing.assert_allclose(t[7, :, 0], t_sdof(k[7], 120.0), rtol=1e-12)
    seen.clear()
    fr.response_arrays(model, F, p[:7])
    assert seen == []


def test_one_decision_for_every_chunk(sdof_toml, spy):
    """10 sets in chunks of 8 and 2: both go to the kernel (the batch has 10)."""
    seen, _ = spy
    model, p, k = batch(sdof_toml, 10)
    t, am = fr.response_arrays(model, F, p, chunk_size=8)
    assert seen == [8, 2]
    np.testing.assert_allclose(t[9, :, 0], t_sdof(k[9], 120.0), rtol=1e-12)
    np.testing.assert_allclose(am[9], t_sdof(k[9], 120.0), rtol=1e-12)


def test_a_chunk_alone_decides_from_its_own_size(sdof_toml, spy):
    seen, _ = spy
    model, p, _ = batch(sdof_toml, 8)
    w = 2 * np.pi * F
    fr._chunk_response(model, w, p[:2], None)  # 2 sets (of 2 parameters each): numpy
    assert seen == []
    fr._chunk_response(model, w, p, None)
    assert seen == [8]


def test_flagged_sets_are_recomputed_by_the_numpy_reference(sdof_toml, spy):
    seen, state = spy
    state["flag"] = 3
    model, p, k = batch(sdof_toml, 8)
    t, am = fr.response_arrays(model, F, p)
    assert seen == [8]
    for i in (2, 3, 4):
        np.testing.assert_allclose(t[i, :, 0], t_sdof(k[i], 120.0), rtol=1e-12)
        np.testing.assert_allclose(am[i], t_sdof(k[i], 120.0), rtol=1e-12)
