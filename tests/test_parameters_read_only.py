"""``Parameters`` are read-only, as ``model.parameters()``'s docstring says.

The rest of the Parameters API treats a set as a value: ``replace`` gives a copy (the changed
values' sources ``"user"``, the set name starred), writing by name is refused, NumPy arithmetic
gives plain arrays. A write by position or in place would leave the shipped sources beside
changed values (a silent wrong provenance in every report), so those are refused too, each with
one ``ParameterError`` line that names the parameter(s) and ``replace``. The values must come out
unchanged (compared with the model file's set read another way: ``model.parameter_set``).
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError, ParameterError

M = biodyn.models.fas7()


def _table_values():
    s = M.parameter_set("alpha")
    return np.array([s.values[n] for n in M.parameter_names])


@pytest.mark.parametrize(
    ("key", "named"),
    [
        (3, "p[3] is k_d; use p = p.replace(k_d=...)"),
        (-1, "p[-1] is m_c; use p = p.replace(m_c=...)"),
        (slice(0, 2), "those positions are k_a, k_b; use p = p.replace(k_a=..., k_b=...)"),
        ([1, 2], "those positions are k_b, k_c; use p = p.replace(k_b=..., k_c=...)"),
        (99, "Parameters are read-only; use p = p.replace(name=value)"),
    ],
)
def test_a_write_by_position_is_refused_and_names_replace(key, named):
    p = M.parameters("alpha")
    assert M.parameter_names[3] == "k_d" and M.parameter_names[-1] == "m_c"
    with pytest.raises(ParameterError) as err:
        p[key] = 1.0
    text = str(err.value)
    assert named in text and "\n" not in text and "np.array(p)" in text
    assert isinstance(err.value, BiodynError)
    np.testing.assert_array_equal(np.asarray(p), _table_values())  # nothing written
    assert p.source_of("k_d") == M.parameters("alpha").source_of("k_d")


def test_a_boolean_mask_write_is_one_line():
    p = M.parameters("alpha")
    mask = np.zeros(len(p), dtype=bool)
    mask[0] = True
    with pytest.raises(
        ParameterError,
        match=r"^Parameters are read-only; that position is k_a; use p = p\.replace\(k_a=\.\.\.\)",
    ):
        p[mask] = 1.0
    with pytest.raises(ParameterError) as err:
        p[mask] = 1.0
    assert "\n" not in str(err.value) and "k_a" in str(err.value)


def test_writing_by_name_still_points_to_replace():
    p = M.parameters("alpha")
    with pytest.raises(ParameterError, match=r"immutable by name; use p = p\.replace\(k_e=2\.0\)"):
        p["k_e"] = 2.0


@pytest.mark.parametrize("op", ["*=", "+=", "-=", "/="])
def test_an_in_place_operator_is_refused(op):
    p = M.parameters("alpha")
    with pytest.raises(ParameterError, match=r"Parameters are read-only; \w+ cannot write"):
        exec(f"p {op} 2.0", {}, {"p": p})
    np.testing.assert_array_equal(np.asarray(p), _table_values())


def test_replace_and_plain_copies_are_the_ways_to_edit():
    p = M.parameters("alpha")
    q = p.replace(k_d=1.5 * p["k_d"])
    assert q["k_d"] == pytest.approx(1.5 * _table_values()[3], rel=1e-15)
    assert q.source_of("k_d") == "user" and q.set_name == "alpha*"
    v = np.array(p)  # a plain vector, writable, independent of p
    v[3] = 7.0
    assert type(v) is np.ndarray and p[3] == _table_values()[3]
    # arithmetic gives plain arrays, so reassignment works as with any vector
    p2 = p * 2.0
    np.testing.assert_allclose(p2, 2.0 * _table_values(), rtol=0)


def test_the_docstrings_say_read_only():
    assert "read-only" in M.parameters.__doc__ and "replace" in M.parameters.__doc__
    assert "read-only" in biodyn.Parameters.__doc__
