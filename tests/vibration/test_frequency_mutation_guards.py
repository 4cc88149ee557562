"""Guards of ``frequency_response`` and ``FrequencyResponse`` against closed forms (p24-core).

mutmut 3 skipped ``frequency_response`` while it was decorated; these tests pin what its body
passes on (locations, the static mass of the set itself, set names and label) and the result's
``peaks``, ``to_frd`` and ``to_xarray`` with the single-DOF base-excited oscillator, whose
transmissibility is ``T = (k + i w c) / (k - m w^2 + i w c)`` and whose normalized apparent mass
equals ``T`` (the plate's force is ``m`` times the mass's acceleration). Every model is built
inside its test (no cached object ran the unmutated code).
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError
from biodyn.model import load_model

M, K, C = 10.0, 4.0e4, 120.0

# two masses on the plate, each by its own Kelvin-Voigt element, the lower mass a parameter:
# two independent SDOF oscillators, each output its own closed form
TWO_TOML = """
[model]
name = "two"
default_set = "nominal"

[[bodies]]
type = "point_mass"
name = "a"
coordinate = "ya"
mass = "m_a"
position = [0.0, 1.0]

[[bodies]]
type = "point_mass"
name = "b"
coordinate = "yb"
mass = 4.0
position = [1.0, 1.0]

[[bodies]]
type = "base"
name = "plate"
coordinate = "u"

[[elements]]
type = "kelvin_voigt"
name = "ea"
between = ["plate", "a"]
stiffness = "k_a"
damping = "c_a"

[[elements]]
type = "kelvin_voigt"
name = "eb"
between = ["plate", "b"]
stiffness = "k_b"
damping = "c_b"

[[outputs]]
name = "a"
point = "a"

[[outputs]]
name = "b"
point = "b"

[parameters.m_a]
unit = "kg"
lower = 0.1
upper = 100.0
[parameters.k_a]
unit = "N/m"
lower = 1.0
upper = 1.0e9
[parameters.c_a]
unit = "N s/m"
lower = 1.0e-3
upper = 1.0e6
[parameters.k_b]
unit = "N/m"
lower = 1.0
upper = 1.0e9
[parameters.c_b]
unit = "N s/m"
lower = 1.0e-3
upper = 1.0e6

[parameter_sets.nominal]
source = "test"
values = { m_a = 10.0, k_a = 4.0e4, c_a = 120.0, k_b = 9.0e4, c_b = 60.0 }

[parameter_sets.heavy]
source = "test"
values = { m_a = 20.0, k_a = 4.0e4, c_a = 120.0, k_b = 9.0e4, c_b = 60.0 }
"""


def t_sdof(f, m, k, c):
    w = 2 * np.pi * np.asarray(f, dtype=float)
    return (k + 1j * w * c) / (k - m * w**2 + 1j * w * c)


def two_model(tmp_path):
    p = tmp_path / "two.toml"
    p.write_text(TWO_TOML)
    return load_model(p)


F = np.linspace(1.0, 40.0, 391)


def test_locations_are_passed_on_in_the_given_order(tmp_path):
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, "nominal", locations=("b", "a"))
    assert r.locations == ("b", "a")
    # 1e-13: the same rational function in double precision (resonance gain < 30)
    np.testing.assert_allclose(r.transmissibility[:, 0], t_sdof(F, 4.0, 9.0e4, 60.0), rtol=1e-13)
    np.testing.assert_allclose(r.transmissibility[:, 1], t_sdof(F, 10.0, K, C), rtol=1e-13)
    one = biodyn.frequency_response(model, F, "nominal", locations="b")
    assert one.locations == ("b",) and one.transmissibility.shape == (F.size, 1)


def test_static_mass_and_apparent_mass_follow_the_sets_own_masses(tmp_path):
    """The static mass is the set's: 20 + 4 kg for "heavy", not the default set's 10 + 4 kg.
    The apparent mass over it is the mass-weighted mean of the two oscillators' T."""
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, "heavy")
    assert r.static_mass_kg == pytest.approx(24.0, rel=1e-15)
    want = (20.0 * t_sdof(F, 20.0, K, C) + 4.0 * t_sdof(F, 4.0, 9.0e4, 60.0)) / 24.0
    np.testing.assert_allclose(r.apparent_mass, want, rtol=1e-13)
    assert r.label == "heavy" and r.set_names == () and not r.is_batch
    assert r.model_name == "two"


def test_a_batch_keeps_the_set_names_and_no_label(tmp_path):
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, ["heavy", "nominal"])
    assert r.is_batch and r.set_names == ("heavy", "nominal") and r.label == ""
    assert r.transmissibility.shape == (2, F.size, 2) and r.apparent_mass.shape == (2, F.size)
    np.testing.assert_allclose(r.location("a")[0], t_sdof(F, 20.0, K, C), rtol=1e-13)
    np.testing.assert_allclose(r.location("a")[1], t_sdof(F, 10.0, K, C), rtol=1e-13)
    np.testing.assert_allclose(r["heavy"].apparent_mass, r.apparent_mass[0], rtol=0, atol=0)


def test_peaks_are_the_grid_maximum_of_the_closed_form(tmp_path):
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, "nominal")
    mag, f_pk = r.peaks()
    for i, (m, k, c) in enumerate(((10.0, K, C), (4.0, 9.0e4, 60.0))):
        t = np.abs(t_sdof(F, m, k, c))
        j = int(np.argmax(t))
        assert f_pk[i] == F[j]
        assert mag[i] == pytest.approx(t[j], rel=1e-13)
    # near the closed-form resonance sqrt(k / m) / 2 pi (grid step 0.1 Hz)
    assert f_pk[0] == pytest.approx(np.sqrt(K / 10.0) / (2 * np.pi), abs=0.2)
    assert f_pk[1] == pytest.approx(np.sqrt(9.0e4 / 4.0) / (2 * np.pi), abs=0.2)
    b_mag, b_f = biodyn.frequency_response(model, F, ["nominal", "heavy"]).peaks()
    assert b_mag.shape == (2, 2) and b_f.shape == (2, 2)
    j = int(np.argmax(np.abs(t_sdof(F, 20.0, K, C))))
    assert b_f[1, 0] == F[j] and b_f[0, 1] == b_f[1, 1] == f_pk[1]
    assert b_mag[1, 0] == pytest.approx(abs(t_sdof(F[j], 20.0, K, C)), rel=1e-13)


def test_to_frd_is_the_closed_form_in_rad_per_s(tmp_path):
    control = pytest.importorskip("control")
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, "nominal")
    frd = r.to_frd()
    assert isinstance(frd, control.FrequencyResponseData)
    assert frd.output_labels == ["a", "b"] and frd.input_labels == ["plate"]
    assert frd.name == "two nominal"
    np.testing.assert_allclose(frd.omega, 2 * np.pi * F, rtol=1e-15)
    w = 2 * np.pi * F[100]
    got = frd.eval(w).ravel()
    np.testing.assert_allclose(got[0], t_sdof(F[100], 10.0, K, C), rtol=1e-13)
    np.testing.assert_allclose(got[1], t_sdof(F[100], 4.0, 9.0e4, 60.0), rtol=1e-13)
    b = r.to_frd("b")
    assert b.output_labels == ["b"] and b.noutputs == 1
    np.testing.assert_allclose(b.eval(w).ravel()[0], got[1], rtol=1e-15)
    with pytest.raises(BiodynError, match=r"^unknown location 'c'; known: a, b$"):
        r.to_frd("c")


def test_to_xarray_values_units_and_names(tmp_path):
    pytest.importorskip("xarray")
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, "heavy")
    ds = r.to_xarray()
    assert ds.transmissibility.dims == ("frequency", "location")
    assert ds.apparent_mass.dims == ("frequency",)
    assert list(ds.location.values) == ["a", "b"]
    np.testing.assert_allclose(ds.frequency.values, F, rtol=0)
    assert ds.frequency.attrs["units"] == "Hz"
    assert ds.transmissibility.attrs["units"] == "1" and ds.apparent_mass.attrs["units"] == "1"
    assert ds.transmissibility.attrs["long_name"] == "vertical velocity over plate velocity (eq 32)"
    assert ds.apparent_mass.attrs["long_name"] == "apparent mass over static mass (eq 33)"
    assert ds.attrs["model_name"] == "two" and ds.attrs["set_name"] == "heavy"
    assert ds.attrs["static_mass_kg"] == pytest.approx(24.0, rel=1e-15)
    np.testing.assert_allclose(
        ds.transmissibility.sel(location="a").values, t_sdof(F, 20.0, K, C), rtol=1e-13
    )
    b = biodyn.frequency_response(model, F, ["nominal", "heavy"]).to_xarray()
    assert b.transmissibility.dims == ("set", "frequency", "location")
    assert list(b.set.values) == ["nominal", "heavy"]


def test_one_location_by_a_name_of_several_letters(tmp_path):
    text = TWO_TOML.replace('name = "b"\npoint = "b"', 'name = "upper"\npoint = "b"')
    p = tmp_path / "named.toml"
    p.write_text(text)
    model = load_model(p)
    r = biodyn.frequency_response(model, F, "nominal", locations="upper")
    assert r.locations == ("upper",)
    np.testing.assert_allclose(r.location("upper"), t_sdof(F, 4.0, 9.0e4, 60.0), rtol=1e-13)


def test_a_location_that_is_not_a_str_is_named_in_the_error(tmp_path):
    model = two_model(tmp_path)
    with pytest.raises(BiodynError) as info:
        biodyn.frequency_response(model, F, "nominal", locations=("a", 3))
    assert str(info.value) == "locations are output names (str); got int"


def test_a_set_taken_from_a_batch_is_named_by_its_label(tmp_path):
    model = two_model(tmp_path)
    r = biodyn.frequency_response(model, F, ["heavy", "nominal"])
    one = r["nominal"]
    assert one.label == "nominal" and one.set_names == () and not one.is_batch
    np.testing.assert_allclose(one.location("a"), t_sdof(F, 10.0, K, C), rtol=1e-13)
    part = r[0:2]
    assert part.set_names == ("heavy", "nominal") and part.label == ""


def test_result_kind_messages_and_a_round_trip_of_one_set(tmp_path, monkeypatch):
    import sys

    model = two_model(tmp_path)
    one = biodyn.frequency_response(model, F, "heavy")
    both = biodyn.frequency_response(model, F, ["heavy", "nominal"])
    pytest.importorskip("xarray")
    assert one.to_xarray().attrs["biodyn_result"] == "FrequencyResponse"
    with pytest.raises(BiodynError) as info:
        both.to_frd()
    assert str(info.value) == 'to_frd takes one set; select it first: resp["alpha"].to_frd()'
    monkeypatch.setitem(sys.modules, "control", None)  # python-control missing
    with pytest.raises(BiodynError) as info:
        one.to_frd()
    assert str(info.value) == "to_frd needs python-control: pip install 'biodyn[control]'"
    pytest.importorskip("pandas")
    back = type(one).from_pandas(one.to_pandas())
    assert back.set_names == () and back.label == "heavy" and not back.is_batch
    np.testing.assert_array_equal(back.transmissibility, one.transmissibility)


def test_compare_names_a_batch_by_its_key_and_refuses_other_objects(tmp_path):
    model = two_model(tmp_path)
    one = biodyn.frequency_response(model, F, "heavy")
    both = biodyn.frequency_response(model, F, ["heavy", "nominal"])
    curves = one._named_curves({"B": both})
    assert [n for n, _ in curves] == ["heavy", "B heavy", "B nominal"]
    assert [n for n, _ in one._named_curves([both])] == ["heavy", "heavy", "nominal"]
    with pytest.raises(BiodynError) as info:
        one._named_curves([one, 3.0])
    assert str(info.value) == "compare takes FrequencyResponse objects; got float"
