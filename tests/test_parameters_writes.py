"""What writing into ``model.parameters()`` does, and that the docstrings say the same.

The Parameters API keeps the old plain vectors' habit: each call of ``model.parameters`` is a
fresh object, writable by position (``p[3] = x``: that object only, its sources untouched);
by name it is immutable (``p["k_e"] = x`` points to ``replace``, which gives a copy with the
source of the changed value ``"user"``). ``model.parameters()``'s docstring said "read-only";
it now says what the class docstring and the runtime do. The values are compared with the
model file's set read another way (``model.parameter_set``).
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError, ParameterError

M = biodyn.models.fas7()


def _table(name):
    s = M.parameter_set(name)
    return np.array([s.values[n] for n in M.parameter_names])


def test_a_write_by_position_changes_that_object_only():
    p = M.parameters("alpha")
    i = M.parameter_names.index("k_e")
    src = p.source_of("k_e")
    p[i] = 1234.0
    assert p["k_e"] == 1234.0 and p[i] == 1234.0
    assert p.source_of("k_e") == src  # as documented: the sources are not updated
    np.testing.assert_array_equal(np.delete(np.asarray(p), i), np.delete(_table("alpha"), i))
    np.testing.assert_array_equal(np.asarray(M.parameters("alpha")), _table("alpha"))
    p[:2] = [1.0, 2.0]  # slices too, as on any vector
    assert p.tolist()[:2] == [1.0, 2.0]


def test_a_write_by_name_points_to_replace_and_writes_nothing():
    p = M.parameters("alpha")
    with pytest.raises(ParameterError) as err:
        p["k_e"] = 2.0e4
    text = str(err.value)
    assert "use p = p.replace(k_e=20000.0)" in text and "\n" not in text
    assert isinstance(err.value, BiodynError)
    np.testing.assert_array_equal(np.asarray(p), _table("alpha"))
    q = p.replace(k_e=2.0e4)
    assert q["k_e"] == 2.0e4 and q.source_of("k_e") == "user" and q.set_name == "alpha*"
    assert p["k_e"] == _table("alpha")[M.parameter_names.index("k_e")]


def test_the_docstrings_agree_with_the_runtime():
    doc = " ".join(M.parameters.__doc__.split())
    cls = " ".join(biodyn.Parameters.__doc__.split())
    assert "read-only" not in doc and "read-only" not in cls
    assert "fresh object" in doc and "writable by position" in doc and "replace" in doc
    assert "fresh object" in cls and "p[3] = ..." in cls
