"""Guards of ``biodyn.modes`` against closed forms (p24-core).

mutmut 3 skipped the body of ``modes`` while it was decorated. A 2-DOF chain (plate -k1,c1- m1
-k2,c2- m2) has the characteristic polynomial
``det(M s^2 + C s + K) = (m1 s^2 + (c1 + c2) s + k1 + k2)(m2 s^2 + c2 s + k2) - (c2 s + k2)^2``,
whose roots (numpy.roots, a second method) are the poles, and undamped natural frequencies from
``m1 m2 L^2 - (m1 k2 + m2 (k1 + k2)) L + k1 k2 = 0`` with ``L = w^2`` and shapes
``x2 / x1 = (k1 + k2 - L m1) / k2``. walk7's right-support frequencies are the paper's Table 2
row. Every model is built inside its test.
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError, ParameterError
from biodyn.model import load_model

CHAIN_TOML = """
[model]
name = "chain"
default_set = "light"

[[bodies]]
type = "point_mass"
name = "m1"
coordinate = "y1"
mass = 10.0
position = [0.0, 1.0]

[[bodies]]
type = "point_mass"
name = "m2"
coordinate = "y2"
mass = 2.0
position = [0.0, 2.0]

[[bodies]]
type = "base"
name = "plate"
coordinate = "u"

[[elements]]
type = "kelvin_voigt"
name = "e1"
between = ["plate", "m1"]
stiffness = "k1"
damping = "c1"

[[elements]]
type = "kelvin_voigt"
name = "e2"
between = ["m1", "m2"]
stiffness = "k2"
damping = "c2"

[[outputs]]
name = "m2"
point = "m2"

[parameters.k1]
unit = "N/m"
lower = 1.0
upper = 1.0e9
[parameters.c1]
unit = "N s/m"
lower = 1.0e-3
upper = 1.0e6
[parameters.k2]
unit = "N/m"
lower = 1.0
upper = 1.0e9
[parameters.c2]
unit = "N s/m"
lower = 1.0e-3
upper = 1.0e6

[parameter_sets.light]
source = "test"
values = { k1 = 4.0e4, c1 = 100.0, k2 = 1.0e4, c2 = 20.0 }

[parameter_sets.over]
source = "test"
values = { k1 = 4.0e4, c1 = 8.0e3, k2 = 1.0e4, c2 = 20.0 }
"""

M1, M2 = 10.0, 2.0


def chain(tmp_path):
    p = tmp_path / "chain.toml"
    p.write_text(CHAIN_TOML)
    return load_model(p)


def poles_closed_form(k1, c1, k2, c2):
    a = np.polymul([M1, c1 + c2, k1 + k2], [M2, c2, k2])
    return np.roots(np.polysub(a, np.polymul([c2, k2], [c2, k2])))


def test_undamped_frequencies_and_shapes_of_the_chain(tmp_path):
    k1, k2 = 4.0e4, 1.0e4
    r = biodyn.modes(chain(tmp_path), "light")
    lam = np.sort(np.roots([M1 * M2, -(M1 * k2 + M2 * (k1 + k2)), k1 * k2]).real)
    # 2x2 symmetric-definite eigenproblem against the quadratic's roots: 1e-12 relative
    np.testing.assert_allclose(r.natural_frequencies_hz, np.sqrt(lam) / (2 * np.pi), rtol=1e-12)
    for j, L in enumerate(lam):
        ratio = (k1 + k2 - L * M1) / k2
        want = np.array([1.0, ratio]) / (ratio if abs(ratio) > 1 else 1.0)
        np.testing.assert_allclose(r.mode_shapes[:, j], want, rtol=1e-10, atol=1e-12)
    assert r.coordinates == ("y1", "y2") and r.model_name == "chain" and r.label == "light"


def test_damped_pairs_in_ascending_frequency_against_the_polynomial(tmp_path):
    r = biodyn.modes(chain(tmp_path), "light")
    p = poles_closed_form(4.0e4, 100.0, 1.0e4, 20.0)
    up = p[p.imag > 0]
    up = up[np.argsort(up.imag)]
    assert up.size == 2 and r.real_poles.size == 0 and r.poles.size == 4
    np.testing.assert_allclose(r.damped_natural_frequencies_hz, up.imag / (2 * np.pi), rtol=1e-10)
    np.testing.assert_allclose(r.damping_ratios, -up.real / np.abs(up), rtol=1e-9)
    np.testing.assert_allclose(np.sort_complex(r.poles), np.sort_complex(p), rtol=1e-10)
    # the two pairs are well apart (about 8.35 and 13.48 Hz): the order is a real check
    assert r.damped_natural_frequencies_hz[1] > 1.5 * r.damped_natural_frequencies_hz[0]


def test_an_overdamped_mode_gives_sorted_real_poles_and_one_pair(tmp_path):
    r = biodyn.modes(chain(tmp_path), "over")
    p = poles_closed_form(4.0e4, 8.0e3, 1.0e4, 20.0)
    real = np.sort(p[np.abs(p.imag) < 1e-9 * np.abs(p).max()].real)
    up = p[p.imag > 1e-9 * np.abs(p).max()]
    assert real.size == 2 and up.size == 1
    np.testing.assert_allclose(r.real_poles, real, rtol=1e-9)
    assert r.real_poles[0] < r.real_poles[1] < 0
    np.testing.assert_allclose(r.damped_natural_frequencies_hz, up.imag / (2 * np.pi), rtol=1e-9)
    np.testing.assert_allclose(r.damping_ratios, -up.real / np.abs(up), rtol=1e-9)
    d = r.to_dict()
    np.testing.assert_allclose(d["overdamped_time_constants_s"], -1.0 / real, rtol=1e-9)


def test_several_sets_are_refused_with_their_names(tmp_path):
    model = chain(tmp_path)
    five = {f"s{i}": "light" for i in range(1, 6)}
    with pytest.raises(ParameterError) as info:
        biodyn.modes(model, five)
    assert str(info.value) == (
        "modes takes one parameter set; got 5 (s1, s2, s3, s4, s5): loop over them, "
        "{name: biodyn.modes(model, name) for name in [...]}"
    )
    six = {f"s{i}": "light" for i in range(1, 7)}
    with pytest.raises(ParameterError) as info:
        biodyn.modes(model, six)
    assert str(info.value) == (
        "modes takes one parameter set; got 6 (s1, s2, s3, s4, s5 ...): loop over them, "
        "{name: biodyn.modes(model, name) for name in [...]}"
    )


def test_active_elements_change_the_modes(tmp_path):
    """Without e2, m2 is free (a rigid-body mode at 0 Hz) and m1 is the SDOF sqrt(k1 / m1)."""
    r = biodyn.modes(chain(tmp_path), "light", active=("e1",))
    np.testing.assert_allclose(
        r.natural_frequencies_hz, [0.0, np.sqrt(4.0e4 / M1) / (2 * np.pi)], rtol=1e-12, atol=1e-6
    )


def test_walk7_support_is_the_papers_right_single_support():
    from biodyn.model import load_model as load
    from biodyn.models import builtin_path

    walk7 = load(builtin_path("walk7"))
    r = biodyn.modes(walk7, "table1", support="right")
    # paper Table 2: the square roots of the frequencies in Hz, printed to two decimals
    row = np.array([2.07, 3.78, 4.47, 5.25, 6.14, 6.49, 6.59])
    assert np.array_equal(np.round(np.sqrt(r.natural_frequencies_hz), 2), row)
    assert r.label == "table1 (right)"
    both = biodyn.modes(walk7, "table1", support="double")
    assert not np.allclose(both.natural_frequencies_hz, r.natural_frequencies_hz, rtol=1e-3)
    with pytest.raises(BiodynError) as info:
        biodyn.modes(walk7, "table1", support="right", active=("k1",))
    assert str(info.value) == "give either support= or active=, not both"
