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

from biodyn import kernels
from biodyn.model import model_from_dict

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba kernel unavailable")


def _one_mass(element: str):
    extra = {"ratio": "r"} if element == "standard_linear_solid" else {}
    return model_from_dict(
        {
            "model": {"name": "one"},
            "bodies": [
                {"type": "base", "name": "plate", "coordinate": "y0"},
                {"type": "point_mass", "name": "m", "coordinate": "y1", "mass": 2.0},
            ],
            "elements": [
                {
                    "type": element,
                    "name": "e",
                    "between": ["plate", "m"],
                    "stiffness": "k",
                    "damping": "c",
                    "direction": "vertical",
                    **extra,
                }
            ],
            "parameters": {n: {"unit": "1", "lower": 1e-6, "upper": 1e9} for n in ("k", "c", "r")},
            "outputs": [{"name": "top", "point": "m"}],
        }
    )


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
