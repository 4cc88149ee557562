"""Guards of ``biodyn.kernels`` against its documented contract (issue 24, mutation survivors).

- The accelerator seam (module docstring): ``c_col (E,)`` holds ``-1`` for an element without a
  dashpot (a standard linear solid's damping sits in its Maxwell arm), and the arm arrays name
  the element's stiffness, ratio and damping columns. Another implementation of the seam (a
  future GPU one) reads these arrays, so the marker is part of the contract, not a detail of the
  numba kernel (which tests ``>= 0``).
- **Threads** (module docstring): ``run_plan`` splits a batch over threads in blocks of at least
  :data:`biodyn.kernels.MIN_SETS_PER_THREAD` sets; the kernel calls are recorded on fresh state.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from tests.vibration.test_kernel_contract import one_mass as _one_mass  # the one-mass model

from biodyn import kernels
from biodyn.model import model_from_dict

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba kernel unavailable")


def test_a_standard_linear_solid_has_no_dashpot_column_and_one_arm():
    m = _one_mass("standard_linear_solid")
    plan = kernels.plan_for(m, m.output_names)
    names = m.parameter_names
    assert plan.c_col.tolist() == [-1]  # the documented "no dashpot" marker
    assert plan.arm_e.tolist() == [0]
    assert plan.arm_k.tolist() == [names.index("k")]
    assert plan.arm_r.tolist() == [names.index("r")]
    assert plan.arm_c.tolist() == [names.index("c")]
    for a in (plan.k_col, plan.c_col, plan.arm_k, plan.arm_r, plan.arm_c, plan.arm_e):
        assert a.dtype == np.intp and a.flags.c_contiguous
    kv = kernels.plan_for(_one_mass("kelvin_voigt"), ("top",))
    assert kv.c_col.tolist() == [names.index("c")] and kv.arm_e.size == 0


@pytest.mark.parametrize(
    ("n_sets", "n_threads", "sizes"),
    [
        (200, 4, [200]),  # 200 // 128 = 1: one block, however many threads
        (300, 4, [150, 150]),  # two blocks of at least 128
        (512, 4, [128, 128, 128, 128]),
        (512, 2, [256, 256]),  # never more blocks than threads
        (7, 4, [7]),  # a small batch is not split
    ],
)
def test_run_plan_splits_in_blocks_of_at_least_min_sets_per_thread(
    monkeypatch, n_sets, n_threads, sizes
):
    assert kernels.MIN_SETS_PER_THREAD == 128  # the documented block size
    m = _one_mass("kelvin_voigt")
    plan = kernels.plan_for(m, ("top",))
    real = kernels._STATE["fn"]
    calls: list[int] = []
    lock = threading.Lock()

    def recording(p, *args):
        with lock:
            calls.append(p.shape[0])
        return real(p, *args)

    monkeypatch.setitem(kernels._STATE, "fn", recording)
    w = 2 * np.pi * np.array([1.0, 10.0])
    p = np.tile([2e4, 80.0, 1.0], (n_sets, 1))
    with kernels.threads(n_threads):
        t, _, flag = kernels.run_plan(plan, w, p)
    assert sorted(calls) == sorted(sizes)
    # one mass on a Kelvin-Voigt element: T = (k + i w c) / (k + i w c - w^2 m), every block
    z = 2e4 + 1j * w * 80.0
    np.testing.assert_allclose(t[:, :, 0], np.tile(z / (z - w**2 * 2.0), (n_sets, 1)), rtol=1e-12)
    assert not flag.any()


def _micro_chain():
    """plate - m1 - m2 - m3 in micrograms: 2e-6 and 3e-6 kg, the top mass a parameter m_top
    (bounds 1e-6 to 16e-6 kg, so the probe point is 4e-6 kg)."""
    bodies = [{"type": "base", "name": "plate", "coordinate": "y0"}]
    elements, params = [], {"m_top": {"unit": "kg", "lower": 1e-6, "upper": 16e-6}}
    for i, mass in enumerate((2e-6, 3e-6, "m_top"), start=1):
        bodies.append({"type": "point_mass", "name": f"m{i}", "coordinate": f"y{i}", "mass": mass})
        below = "plate" if i == 1 else f"m{i - 1}"
        elements.append({"type": "kelvin_voigt", "name": f"e{i}", "between": [below, f"m{i}"],
                         "stiffness": f"k{i}", "damping": f"c{i}", "direction": "vertical"})  # fmt: skip
        params[f"k{i}"] = {"unit": "N/m", "lower": 1e-3, "upper": 1e3}
        params[f"c{i}"] = {"unit": "N s/m", "lower": 1e-6, "upper": 1e-2}
    values = {f"k{i}": 1.0 * i for i in (1, 2, 3)} | {f"c{i}": 1e-4 * i for i in (1, 2, 3)}
    values["m_top"] = 5e-6
    return model_from_dict(
        {
            "model": {"name": "micro", "default_set": "nominal"},
            "parameter_sets": {"nominal": {"values": values}},
            "bodies": bodies,
            "elements": elements,
            "parameters": params,
            "outputs": [{"name": "top", "point": "m3"}],
        }
    )


def test_the_affinity_check_of_the_masses_does_not_depend_on_the_unit_of_mass(monkeypatch):
    # The same relative curvature must be refused whether masses are near 1 kg or near 1e-6 kg:
    # m_top's mass entry is p (1 + eps p / p0) here, p0 = 4e-6 kg the probe point, so the probes
    # at p0, 2 p0, 3 p0 miss the line through the first two by 2 eps p0 = 8e-13 kg for
    # eps = 1e-7 (a relative curvature of 1e-7, which would put the kernel's responses off by
    # about that, above the 1e-9 of the seam's contract). The check's tolerance is relative to
    # the masses (1e-11 of 12e-6 kg plus 1e-12 of 4e-6 kg: 1.2e-16 kg), not absolute.
    from dataclasses import replace

    m = _micro_chain()
    original = type(m).matrices
    i = m.parameter_names.index("m_top")
    curve = {"eps": 1e-7}

    def matrices(self, params=None, *, active=None):
        mats = original(self, params, active=active)
        if self is not m:
            return mats
        mff = mats.M_FF.copy()
        p = np.asarray(params)[..., i]
        mff[..., 2, 2] = p * (1 + curve["eps"] * p / 4e-6)
        return replace(mats, M_FF=mff)

    monkeypatch.setattr(type(m), "matrices", matrices)
    m0, m_col, m_g, affine = kernels._mass_structure(m, m.n_dof)
    assert m_col.tolist() == [i]  # the mass parameter is found (gradient 1, not below 1e-13)
    assert affine is False
    curve["eps"] = 0.0  # exactly affine in micrograms: accepted, with dM/dm_top = 1
    m0, m_col, m_g, affine = kernels._mass_structure(m, m.n_dof)
    assert affine is True and m_g[0, 2, 2] == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(np.diag(m0[:, :3]), [2e-6, 3e-6, 0.0], rtol=1e-9, atol=1e-18)
