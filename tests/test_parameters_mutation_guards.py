"""Guards of ``biodyn.model.parameters`` (issue 24, its mutation score).

Each test compares with what the docstrings and docs/model_files.md promise, written out by hand:
the error texts (argument named, expected against received), the names a batch's sets get, the
``repr`` and HTML table of a three-parameter set typed here, and round trips through a second
route (TOML read by ``tomllib``, pandas, lmfit, pickle). The sets are built from hand-made
``ParameterSpec`` lists inside each test, so that nothing is cached from the unmutated code.
"""

from __future__ import annotations

import pickle
import re
import tomllib
import warnings

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError, ModelFileError, ParameterError
from biodyn.model import add_layer
from biodyn.model.parameters import (
    Parameters,
    ParameterSet,
    ParametersFilledWarning,
    ParameterSpec,
    as_parameter_array,
    fill_from_model,
    read_parameters,
    resolve_parameter_sets,
    stack_parameters,
    write_parameters,
)

NAMES = ("a", "b", "c")


def specs() -> list[ParameterSpec]:
    return [
        ParameterSpec("a", "N/m", 1.0, 10.0, True, "spring"),
        ParameterSpec("b", "N s/m", 0.5, 5.0, False, "dashpot"),
        ParameterSpec("c", "kg", 2.0, 20.0, True, ""),
    ]


def three(**kw) -> Parameters:
    kw.setdefault("sources", ["paper", "", "fit of x.csv"])
    kw.setdefault("set_name", "s")
    kw.setdefault("model_name", "toy")
    return Parameters([2.0, 3.0, 4.0], specs=specs(), **kw)


def err(exc) -> str:
    return str(exc.value)


# ---------------------------------------------------------------- ParameterSet, ParameterSpec
def test_parameter_set_source_of_falls_back_to_the_default():
    s = ParameterSet("x", {"a": 1.0, "b": 2.0}, source="table 2", sources={"b": "fit"})
    assert s.source_of("b") == "fit" and s.source_of("a") == "table 2"
    spec = ParameterSpec("k", "N/m", 1.0, 2.0)
    assert spec.vary is True and spec.description == ""
    assert ParameterSet("y", {}).source == "" and ParameterSet("y", {}).description == ""


# ---------------------------------------------------------------- as_parameter_array
def test_a_valid_vector_and_batch_come_back_as_float():
    v = as_parameter_array([1, 2, 3], NAMES)
    assert v.dtype == np.float64 and v.tolist() == [1.0, 2.0, 3.0]
    b = as_parameter_array([[1, 2, 3], [4, 5, 6]], NAMES)
    assert b.shape == (2, 3) and b.dtype == np.float64 and b[1, 2] == 6.0
    p = three()
    assert as_parameter_array(p, NAMES).tolist() == [2.0, 3.0, 4.0]


def test_parameters_of_another_model_are_named():
    with pytest.raises(ParameterError) as e:
        as_parameter_array(three(), ("a", "b", "d"))
    assert err(e) == "these parameters are for toy (3 names); this model needs a, b, d"
    with pytest.raises(ParameterError) as e:
        as_parameter_array(three(model_name=""), ("a", "b"))
    assert err(e) == "these parameters are for another model (3 names); this model needs a, b"


def test_mapping_complex_and_text_are_refused_with_the_way_out():
    with pytest.raises(ParameterError) as e:
        as_parameter_array({"a": 1.0, "b": 2.0, "c": 3.0}, NAMES)
    assert err(e) == (
        "params must be an array in the order of model.parameter_names; "
        "use model.parameter_vector(mapping) to convert a mapping"
    )
    with pytest.raises(ParameterError) as e:
        as_parameter_array([1.0, 2.0 + 1j, 3.0], NAMES)
    assert err(e) == "params are complex; give real, positive numbers"
    with pytest.raises(ParameterError) as e:
        as_parameter_array(["x", "y", "z"], NAMES)
    assert err(e) == "params must be numbers; got <U1 values"


def test_wrong_shapes_say_expected_against_received():
    with pytest.raises(ParameterError) as e:
        as_parameter_array([1.0, 2.0], NAMES)
    assert err(e) == "params has 2 entries; expected 3 (a, b, c)"
    with pytest.raises(ParameterError) as e:
        as_parameter_array(np.ones((2, 4)), NAMES)
    assert err(e) == "params has 4 columns; expected 3 (a, b, c)"
    with pytest.raises(ParameterError) as e:
        as_parameter_array(np.ones((2, 3)), NAMES, allow_batch=False)
    assert err(e) == "params must have shape (n_params,); got (2, 3)"
    with pytest.raises(ParameterError) as e:
        as_parameter_array(np.ones((1, 1, 3)), NAMES)
    assert err(e) == "params must have shape (n_params,) or (n_sets, n_params); got (1, 1, 3)"
    with pytest.raises(ParameterError) as e:
        as_parameter_array(1.0, NAMES)
    assert err(e) == "params must have shape (n_params,) or (n_sets, n_params); got ()"


def test_nan_names_the_first_bad_column_and_the_rows():
    with pytest.raises(ParameterError) as e:
        as_parameter_array([1.0, np.nan, np.inf], NAMES)
    assert err(e) == "parameter b is NaN or infinite; give a finite positive value"
    # row 0 is bad in c, row 2 in b: the first bad *column* over the batch is b
    batch = np.array([[1.0, 1.0, np.nan], [1.0, 1.0, 1.0], [1.0, -np.inf, 1.0]])
    with pytest.raises(ParameterError) as e:
        as_parameter_array(batch, NAMES)
    assert err(e) == (
        "parameter b is NaN or infinite in rows 0, 2 (0-based) of the batch; "
        "give a finite positive value"
    )


def test_non_positive_names_the_column_its_smallest_value_and_the_rows():
    with pytest.raises(ParameterError) as e:
        as_parameter_array([1.0, 0.0, 1.0], NAMES)
    assert err(e) == (
        "parameter b must be positive; got 0 "
        "(stiffness, damping and ratios of a passive model are > 0)"
    )
    batch = np.array([[1.0, 1.0, -9.0], [1.0, -2.0, 1.0], [1.0, -3.0, 1.0]])
    with pytest.raises(ParameterError) as e:
        as_parameter_array(batch, NAMES)
    assert err(e) == (
        "parameter b must be positive in rows 0, 1, 2 (0-based) of the batch; got -3 "
        "(stiffness, damping and ratios of a passive model are > 0)"
    )
    with pytest.raises(ParameterError, match=r"^parameter a must be positive in row 1 \(0-b"):
        as_parameter_array([[1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]], NAMES)
    # a tiny positive value is accepted (the rule is > 0, not >= some floor)
    assert as_parameter_array([1e-300, 1.0, 1.0], NAMES)[0] == 1e-300


@pytest.mark.parametrize(
    ("n_bad", "tail"),
    [
        (10, "rows 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 (0-based)"),
        (11, "rows 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 and 1 more (0-based)"),
        (13, "rows 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 and 3 more (0-based)"),
    ],
)
def test_a_long_list_of_bad_rows_names_ten_and_counts_the_rest(n_bad, tail):
    batch = np.ones((n_bad + 2, 3))
    batch[:n_bad, 2] = np.nan
    with pytest.raises(ParameterError) as e:
        as_parameter_array(batch, NAMES)
    assert (
        err(e)
        == f"parameter c is NaN or infinite in {tail} of the batch; give a finite positive value"
    )


# ---------------------------------------------------------------- Parameters: building
def test_the_attributes_are_those_of_the_specs():
    p = three()
    assert type(p) is Parameters and p.dtype == np.float64 and p.shape == (3,)
    assert p.names == NAMES and p.units == ("N/m", "N s/m", "kg")
    assert p.lower.tolist() == [1.0, 0.5, 2.0] and p.upper.tolist() == [10.0, 5.0, 20.0]
    assert p.vary.dtype == np.bool_ and p.vary.tolist() == [True, False, True]
    assert p.sources == ("paper", "", "fit of x.csv")
    assert p.set_name == "s" and p.model_name == "toy"
    assert p.specs == tuple(specs()) and isinstance(p.specs, tuple)
    q = Parameters([1, 2, 3], specs=specs())
    assert q.sources == ("", "", "") and q.set_name == "" and q.model_name == ""


def test_the_values_are_a_copy_and_validated():
    raw = np.array([2.0, 3.0, 4.0])
    p = Parameters(raw, specs=specs())
    raw[0] = 99.0
    assert p[0] == 2.0
    with pytest.raises(ParameterError) as e:
        Parameters([2.0, 3.0, 4.0], specs=specs(), sources=["x", "y"])
    assert err(e) == "2 sources for 3 parameters"
    with pytest.raises(ParameterError, match=r"^parameter c must be positive; got -4 "):
        Parameters([2.0, 3.0, -4.0], specs=specs())
    with pytest.raises(
        ParameterError, match=r"^params must have shape \(n_params,\); got \(1, 3\)"
    ):
        Parameters([[2.0, 3.0, 4.0]], specs=specs())


def test_from_values_orders_by_specs_and_names_unknown_or_missing():
    p = Parameters.from_values(
        specs(), {"c": 4, "a": 2, "b": 3}, sources={"c": "lit"}, default_source="d",
        set_name="n", model_name="m",
    )  # fmt: skip
    assert p.tolist() == [2.0, 3.0, 4.0] and p.sources == ("d", "d", "lit")
    assert p.set_name == "n" and p.model_name == "m"
    assert Parameters.from_values(specs(), {"a": 2, "b": 3, "c": 4}).sources == ("", "", "")
    with pytest.raises(ParameterError) as e:
        Parameters.from_values(specs(), {"a": 1, "b": 1, "c": 1, "z": 1, "y": 1})
    assert err(e) == "unknown parameter 'y'; known: a, b, c"
    with pytest.raises(ParameterError) as e:
        Parameters.from_values(specs(), {"b": 1.0})
    assert err(e) == "no value for parameter(s) a, c"


def test_copies_and_views_keep_or_drop_the_names():
    p = three()
    q = p.copy()
    assert type(q) is Parameters and q.names == NAMES and q.units == p.units
    assert q.lower.tolist() == [1.0, 0.5, 2.0] and q.upper.tolist() == [10.0, 5.0, 20.0]
    assert q.vary.tolist() == [True, False, True] and q.sources == p.sources
    assert q.set_name == "s" and q.model_name == "toy" and q.specs == p.specs
    v = np.array([1.0, 2.0]).view(Parameters)  # from a plain array: nothing to inherit
    assert v.names is None and v.set_name is None and v.model_name == "" and v.specs == ()


def test_numpy_operations_give_plain_arrays_and_write_into_out():
    p = three()
    assert type(p + 1.0) is np.ndarray and (p + 1.0).tolist() == [3.0, 4.0, 5.0]
    assert type(np.add.reduce(p)) is np.float64 and np.add.reduce(p) == 9.0
    q = p.copy()
    res = np.multiply(q, 2.0, out=q)
    assert q.tolist() == [4.0, 6.0, 8.0] and type(q) is Parameters
    assert type(res) is np.ndarray and res.tolist() == [4.0, 6.0, 8.0]
    buf = np.zeros(3)
    np.add(p, p, out=(buf,))
    assert buf.tolist() == [4.0, 6.0, 8.0]
    cat = np.concatenate((p, p), axis=0)
    assert type(cat) is np.ndarray and cat.tolist() == [2.0, 3.0, 4.0] * 2
    st = np.stack([p, np.asarray(p)])
    assert type(st) is np.ndarray and st.shape == (2, 3)
    low = Parameters([2.5, 1.0, 1.0], specs=specs())
    clipped = np.clip(p, a_min=low, a_max=10.0)
    assert type(clipped) is np.ndarray and clipped.tolist() == [2.5, 3.0, 4.0]


def test_pickle_keeps_every_attribute():
    p = three()
    q = pickle.loads(pickle.dumps(p))
    assert type(q) is Parameters and q.tolist() == p.tolist()
    assert q.specs == p.specs and q.sources == p.sources
    assert q.set_name == "s" and q.model_name == "toy" and q.units == p.units


# ---------------------------------------------------------------- Parameters: by name
def test_access_by_name_and_by_position():
    p = three()
    assert p["b"] == 3.0 and type(p["b"]) is float
    assert p[1] == 3.0 and type(p[0:2]) is np.ndarray and p[0:2].tolist() == [2.0, 3.0]
    with pytest.raises(ParameterError) as e:
        p["z"]
    assert err(e) == "unknown parameter 'z'; known: a, b, c"
    assert p.keys() == NAMES and dict(p) == {"a": 2.0, "b": 3.0, "c": 4.0}
    vd = p.values_dict()
    assert vd == {"a": 2.0, "b": 3.0, "c": 4.0} and all(type(v) is float for v in vd.values())
    assert p.items() == [("a", 2.0), ("b", 3.0), ("c", 4.0)]
    assert p.source_of("c") == "fit of x.csv" and p.unit_of("b") == "N s/m"
    assert "b" in p and "z" not in p and 3.0 not in p
    with pytest.raises(ParameterError, match="unknown parameter 'q'"):
        p.unit_of("q")


def test_writes_by_name_are_refused_by_position_allowed():
    p = three()
    with pytest.raises(ParameterError) as e:
        p["b"] = 7.5
    assert err(e) == (
        "Parameters are immutable by name; use p = p.replace(b=7.5)"
        " (a copy whose source for the changed value says who changed it)"
    )
    assert p.tolist() == [2.0, 3.0, 4.0]
    p[1] = 7.5
    assert p["b"] == 7.5 and p.sources[1] == ""


def test_dir_is_the_documented_surface():
    # the class docstring's attributes, its methods, then the array attributes it names
    documented = {
        "names", "units", "lower", "upper", "vary", "sources", "set_name", "model_name",
        "specs", "keys", "values_dict", "items", "source_of", "unit_of", "replace",
        "to_lmfit", "from_lmfit", "from_values", "to_pandas", "from_pandas",
        "shape", "ndim", "size", "dtype", "copy", "tolist",
    }  # fmt: skip
    d = dir(three())
    assert d == sorted(documented)
    cls = set(dir(Parameters))
    # help(Parameters) lists the class's own names: of ndarray's, only the three special
    # methods worth a line; nothing private, every public method
    assert cls & set(dir(np.ndarray)) == {"__getitem__", "__setitem__", "__new__"}
    assert {"replace", "to_lmfit", "from_pandas", "specs", "keys"} <= cls
    assert not {n for n in cls if n.startswith("_") and not n.startswith("__")}
    assert list(dir(Parameters)) == sorted(dir(Parameters))


def test_replace_sets_sources_and_marks_the_set_once():
    p = three()
    q = p.replace(b=7.0)
    assert type(q) is Parameters and q.tolist() == [2.0, 7.0, 4.0] and p["b"] == 3.0
    assert q.sources == ("paper", "user", "fit of x.csv")
    assert q.set_name == "s*" and q.model_name == "toy" and q.specs == p.specs
    r = q.replace("tuning", a=1.5, c=5.0)
    assert r.sources == ("tuning", "user", "tuning") and r.set_name == "s*"
    assert p.replace().set_name == "s" and p.replace().tolist() == p.tolist()
    with pytest.raises(ParameterError) as e:
        p.replace(a="x")
    assert err(e) == "a must be a number; got 'x'"
    with pytest.raises(ParameterError, match=r"^parameter a must be positive; got 0 "):
        p.replace(a=0.0)


# ---------------------------------------------------------------- lmfit
def test_to_lmfit_and_back():
    lm = three().to_lmfit()
    assert list(lm) == list(NAMES)
    b = lm["b"]
    assert (b.value, b.min, b.max, b.vary) == (3.0, 0.5, 5.0, False)
    assert lm["a"].vary is True and lm["c"].min == 2.0 and lm["c"].max == 20.0
    assert lm["c"].user_data == {"source": "fit of x.csv"}
    assert type(lm["a"].value) is float
    lm["c"].value = 6.0
    back = three().from_lmfit(lm)
    assert back.tolist() == [2.0, 3.0, 6.0]
    assert back.sources == ("paper", "", "lmfit") and back.set_name == "s*"
    assert three().from_lmfit(lm, "fit 2").sources[2] == "fit 2"
    same = three().from_lmfit(three().to_lmfit())
    assert same.sources == three().sources and same.set_name == "s"
    del lm["a"], lm["b"]
    with pytest.raises(ParameterError) as e:
        three().from_lmfit(lm)
    assert err(e) == "the lmfit parameters have no a, b"


# ---------------------------------------------------------------- display
def test_repr_is_the_documented_table():
    long_src = "x" * 51
    p = Parameters(
        [2.0, 30.5, 4.0], specs=specs(), sources=["paper", "", long_src], set_name="s",
        model_name="toy",
    )  # fmt: skip
    expected = "\n".join(
        [
            "Parameters(toy 's', 3 values)",
            "  a     2 N/m    [1, 10]   vary=yes  paper",
            "  b  30.5 N s/m  [0.5, 5]  vary=no",
            "  c     4 kg     [2, 20]   vary=yes  " + "x" * 47 + "...",
        ]
    )
    assert repr(p) == expected and str(p) == expected
    fifty = p.replace("y" * 50, a=1.234567891)
    assert repr(fifty).splitlines()[1] == "  a  1.23457 N/m    [1, 10]   vary=yes  " + "y" * 50
    empty = Parameters([], specs=[], set_name="e", model_name="m")
    assert repr(empty) == "Parameters(m 'e', 0 values)"


def test_html_table_escapes_and_has_one_row_per_parameter():
    p = Parameters(
        [2.0, 3.0, 4.0], specs=specs(), sources=["<b>&", "", ""], set_name="s<1>",
        model_name="t&y",
    )  # fmt: skip
    h = p._repr_html_()
    assert h == (
        "<table><caption>t&amp;y parameters s&lt;1&gt;</caption><thead><tr><th>name</th>"
        "<th>value</th><th>unit</th><th>bounds</th><th>vary</th><th>source</th></tr></thead>"
        "<tbody><tr><td>a</td><td>2</td><td>N/m</td><td>[1, 10]</td><td>yes</td>"
        "<td>&lt;b&gt;&amp;</td></tr><tr><td>b</td><td>3</td><td>N s/m</td><td>[0.5, 5]</td>"
        "<td>no</td><td></td></tr><tr><td>c</td><td>4</td><td>kg</td><td>[2, 20]</td>"
        "<td>yes</td><td></td></tr></tbody></table>"
    )


# ---------------------------------------------------------------- pandas
def test_to_pandas_is_one_row_per_parameter_and_inverts():
    p = three()
    df = p.to_pandas()
    assert list(df.columns) == [
        "name", "value", "unit", "lower", "upper", "vary", "source", "description",
    ]  # fmt: skip
    assert df["name"].tolist() == list(NAMES) and df["value"].tolist() == [2.0, 3.0, 4.0]
    assert df["unit"].tolist() == ["N/m", "N s/m", "kg"]
    assert df["lower"].tolist() == [1.0, 0.5, 2.0] and df["upper"].tolist() == [10.0, 5.0, 20.0]
    assert df["vary"].tolist() == [True, False, True]
    assert df["source"].tolist() == ["paper", "", "fit of x.csv"]
    assert df["description"].tolist() == ["spring", "dashpot", ""]
    assert df.attrs == {"set_name": "s", "model_name": "toy"}
    back = Parameters.from_pandas(df)
    assert back.tolist() == p.tolist() and back.specs == p.specs and back.sources == p.sources
    assert back.set_name == "s" and back.model_name == "toy"


def test_from_pandas_defaults_and_errors():
    import pandas as pd

    df = pd.DataFrame({"name": ["a", "b"], "value": [1.0, 2]})
    p = Parameters.from_pandas(df)
    assert p.tolist() == [1.0, 2.0] and p.units == ("", "")
    assert p.lower.tolist() == [0.0, 0.0] and p.upper.tolist() == [np.inf, np.inf]
    assert p.vary.tolist() == [True, True] and p.sources == ("", "")
    assert [s.description for s in p.specs] == ["", ""]
    assert p.set_name == "" and p.model_name == ""
    with pytest.raises(ParameterError) as e:
        Parameters.from_pandas(pd.DataFrame({"name": ["a"]}))
    assert err(e) == "a parameter table needs the columns name and value (missing value)"
    with pytest.raises(ParameterError) as e:
        Parameters.from_pandas(pd.DataFrame({"x": [1.0]}))
    assert err(e) == "a parameter table needs the columns name and value (missing name, value)"


def test_from_pandas_with_a_model_takes_its_specs():
    m = biodyn.models.fas7()
    df = m.parameters("beta").to_pandas()
    df.attrs.clear()
    df["unit"] = "furlong"  # the model's specs win over the table's
    p = Parameters.from_pandas(df, m)
    assert p.specs == m.parameter_specs and p.units == m.parameters().units
    assert p.model_name == "fas7" and p.set_name == ""
    assert p.tolist() == m.parameters("beta").tolist()
    with pytest.raises(ParameterError) as e:
        Parameters.from_pandas(three().to_pandas(), m)
    assert err(e) == (
        f"the table's parameters (a, b, c) are not those of model fas7 "
        f"({', '.join(m.parameter_names)})"
    )


# ---------------------------------------------------------------- stack, fill, resolve
def test_stack_parameters():
    out = stack_parameters([three(), [1, 2, 3]])
    assert type(out) is np.ndarray and out.dtype == np.float64
    assert out.tolist() == [[2.0, 3.0, 4.0], [1.0, 2.0, 3.0]]
    other = Parameters([1.0, 1.0], specs=specs()[:2])
    with pytest.raises(ParameterError) as e:
        stack_parameters([three(), other])
    assert err(e) == "parameter sets of different models cannot be stacked"


def test_fill_from_model_completes_a_base_set_on_a_layer():
    m = biodyn.models.fas7()
    layered = add_layer(m, stiffness=5e4, damping=200.0, mass=0.5)
    p = m.parameters("beta").replace(k_e=2e4)
    filled = fill_from_model(layered, p)
    assert filled.names == layered.parameter_names and filled.model_name == "fas7+layer"
    assert filled["k_layer"] == 5e4 and filled["c_layer"] == 200.0  # the add_layer arguments
    assert filled["k_e"] == 2e4 and filled["k_a"] == m.parameter_set("beta").values["k_a"]
    assert filled.source_of("k_e") == "user" and filled.source_of("k_layer") == "user-defined layer"
    assert filled.source_of("k_a") == p.source_of("k_a") and filled.set_name == "beta*"
    own = layered.parameters("beta")
    assert fill_from_model(layered, own) is own  # already the model's names: as is
    walk = biodyn.models.walk7().parameters()
    with pytest.raises(ParameterError) as e:
        fill_from_model(m, walk)
    assert err(e) == (
        f"these parameters are for walk7 ({', '.join(walk.names)}); "
        f"model fas7 needs {', '.join(m.parameter_names)}"
    )
    with pytest.raises(ParameterError, match=r"^these parameters are for fas7\+layer "):
        fill_from_model(m, own)  # a superset is not filled


def test_resolve_one_set_and_its_name(tmp_path):
    m = biodyn.models.fas7()
    beta = m.parameters("beta")
    arr, names = resolve_parameter_sets(m, None)
    assert names == ("alpha",) and arr.tolist() == m.parameters("alpha").tolist()
    assert type(arr) is np.ndarray
    arr, names = resolve_parameter_sets(m, "beta")
    assert names == ("beta",) and arr.tolist() == beta.tolist()
    path = tmp_path / "mine.toml"
    write_parameters(path, beta, model_name="fas7", names=m.parameter_names, source="t")
    for given in (path, str(path)):
        arr, names = resolve_parameter_sets(m, given)
        assert names == ("mine",) and arr.tolist() == beta.tolist()
    assert resolve_parameter_sets(m, beta.replace(k_e=2e4))[1] == ("beta*",)
    unnamed = Parameters(np.asarray(beta), specs=m.parameter_specs)
    assert resolve_parameter_sets(m, unnamed)[1] == ("",)
    arr, names = resolve_parameter_sets(m, np.asarray(beta))
    assert names == ("",) and arr.tolist() == beta.tolist()
    bad = m.parameters("beta")
    bad[0] = -1.0  # written into after it was built: checked again
    with pytest.raises(ParameterError, match=r"^parameter k_a must be positive; got -1 "):
        resolve_parameter_sets(m, bad)


def test_resolve_a_batch_names_every_set():
    m = biodyn.models.fas7()
    a, b = m.parameters("alpha"), m.parameters("beta")
    unnamed = Parameters(np.asarray(b), specs=m.parameter_specs)
    arr, names = resolve_parameter_sets(m, ["alpha", np.asarray(b), unnamed, "alpha", "alpha"])
    assert names == ("alpha", "1", "2", "alpha (2)", "alpha (3)")
    assert arr.shape == (5, len(m.parameter_names))
    assert arr[1].tolist() == b.tolist() and arr[4].tolist() == a.tolist()
    arr, names = resolve_parameter_sets(m, {"x": "beta", "y": np.asarray(a), 3: b})
    assert names == ("x", "y", "3") and arr[0].tolist() == b.tolist()
    assert arr[1].tolist() == a.tolist()
    arr, names = resolve_parameter_sets(m, np.stack([a, b, a]))
    assert names == ("0", "1", "2") and arr[1].tolist() == b.tolist()
    arr, names = resolve_parameter_sets(m, (a, b))  # a tuple of named sets is a batch too
    assert names == ("alpha", "beta")
    arr, names = resolve_parameter_sets(m, [np.asarray(a), np.asarray(b)])  # plain rows
    assert names == ("0", "1") and arr.shape == (2, len(m.parameter_names))
    with pytest.raises(ParameterError, match=r"^params must be an array in the order"):
        resolve_parameter_sets(m, dict(a))  # a mapping of numbers is one set, not a batch
    with pytest.raises(ParameterError, match=r"^params must be an array in the order"):
        resolve_parameter_sets(m, {})


# ---------------------------------------------------------------- files
def test_write_parameters_is_plain_toml(tmp_path):
    path = tmp_path / "p.toml"
    write_parameters(
        path, [2.0, 3.0, 4.0], model_name="toy", names=NAMES, source="by hand",
        sources=["paper", "", "fit"], extra={"rms": np.float64(0.25), "n": 3, "note": "x"},
    )  # fmt: skip
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    assert doc == {
        "model": "toy",
        "source": "by hand",
        "info": {"rms": 0.25, "n": 3, "note": "x"},
        "values": {"a": 2.0, "b": 3.0, "c": 4.0},
        "sources": {"a": "paper", "c": "fit"},
    }
    write_parameters(path, [2, 3, 4], model_name="toy", names=NAMES, source="s")
    assert tomllib.loads(path.read_text(encoding="utf-8")) == {
        "model": "toy", "source": "s", "values": {"a": 2.0, "b": 3.0, "c": 4.0},
    }  # fmt: skip
    with pytest.raises(ParameterError) as e:
        write_parameters(tmp_path / "q.toml", [1.0, 2.0], model_name="t", names=NAMES, source="")
    assert err(e) == "params has shape (2,); expected (3,)"
    assert not (tmp_path / "q.toml").exists()


def _file(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_read_parameters_reads_sources_and_names_the_set(tmp_path):
    m = biodyn.models.fas7()
    beta = m.parameter_set("beta").values
    body = "\n".join(f"{k} = {v!r}" for k, v in beta.items())
    path = _file(tmp_path, f'model = "fas7"\n[values]\n{body}\n[sources]\nk_e = "lab"\n', "b2.toml")
    p = read_parameters(path, m)
    assert p.tolist() == [beta[n] for n in m.parameter_names]
    assert p.set_name == "b2" and p.model_name == "fas7"
    assert p.source_of("k_e") == "lab" and p.source_of("k_a") == "parameter file b2.toml"
    # sources that are not a table are ignored; an explicit source is the default of each value
    path = _file(tmp_path, f'source = "S"\nsources = "x"\n[values]\n{body}\n')
    assert read_parameters(path, m).sources == ("S",) * len(m.parameter_names)
    # a base model's file on a layered model is accepted (model name up to the layer)
    layered = add_layer(m, stiffness=5e4, damping=200.0, mass=0.5)
    path = _file(tmp_path, f'model = "fas7"\nbase = "alpha"\n[values]\n{body}\n')
    with pytest.warns(ParametersFilledWarning, match=r": k_layer, c_layer filled from alpha$"):
        q = read_parameters(path, layered)
    assert q["k_layer"] == 5e4 and q.model_name == "fas7+layer"


def test_read_parameters_errors_name_the_file_and_the_value(tmp_path):
    m = biodyn.models.fas7()

    def refused(text):
        path = _file(tmp_path, text)
        with pytest.raises(ModelFileError) as e:
            read_parameters(path, m)
        return err(e), path

    text, path = refused('model = "walk7"\n[values]\nk_a = 1.0\n')
    assert text == f"parameter file {path} is for model 'walk7', not 'fas7'"
    text, path = refused('model = "fas7"\n')
    assert text == f"parameter file {path} has no [values] table"
    text, path = refused("model = 3\n[values]\nk_a = 1.0\n")
    assert text == f"parameter file {path}: model: expected a string, got a number"
    text, path = refused('[values]\nk_a = "x"\n')
    assert text == f"{path}: values.k_a must be a number; got 'x'"
    text, path = refused("[values]\nk_a = true\n")
    assert text == f"{path}: values.k_a must be a number; got True"
    text, path = refused("[values]\nk_a = 1.0\nk_z = 2.0\nk_y = 2.0\n")
    assert text == (
        f"parameter file {path}: unknown parameter 'k_y' for model fas7; "
        f"known: {', '.join(m.parameter_names)}"
    )
    text, path = refused("[values]\nk_a = 1.0\nk_b = nan\n")
    assert text == (
        f"parameter file {path}: parameter k_b is NaN or infinite; give a finite positive value"
    )
    text, path = refused("[values]\nk_a = 1.0\nk_b = -2\n")
    assert text.startswith(f"parameter file {path}: parameter k_b must be positive; got -2 ")
    text, path = refused("base = 3\n[values]\nk_a = 1.0\n")
    assert text == f"{path}: base must be the name of a parameter set"
    missing = ", ".join(m.parameter_names[1:])
    text, path = refused("[values]\nk_a = 1.0\n")
    assert text == (
        f"parameter file {path} has no value for {missing}; complete the file, "
        "or name the set to fill them from: base = 'alpha' in the file, or "
        "read_parameters(path, model, base='alpha')"
    )
    assert isinstance(ModelFileError("x"), BiodynError)


def test_read_parameters_fills_from_a_base_vector(tmp_path):
    m = biodyn.models.fas7()
    path = _file(tmp_path, "[values]\nk_a = 111.0\nk_b = 222.0\n")
    base = np.arange(1.0, len(m.parameter_names) + 1.0)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        p = read_parameters(path, m, base=base)
    msg = f"parameter file {path}: {', '.join(m.parameter_names[2:])} filled from the given base vector"
    assert [str(w.message) for w in rec] == [msg]
    assert rec[0].category is ParametersFilledWarning
    assert p.tolist() == [111.0, 222.0, *base[2:].tolist()]
    assert p.source_of("k_c") == "filled from the given base vector"
    assert p.source_of("k_a") == f"parameter file {path.name}"
    # the argument overrides the file's own base; a base with a bad value is named as the file's
    path = _file(tmp_path, 'base = "alpha"\n[values]\nk_a = 111.0\n')
    with pytest.warns(ParametersFilledWarning, match="filled from beta$"):
        assert read_parameters(path, m, base="beta")["k_b"] == m.parameter_set("beta").values["k_b"]
    bad = base.copy()
    bad[5] = -1.0
    with pytest.raises(ModelFileError) as e, pytest.warns(ParametersFilledWarning):
        read_parameters(path, m, base=bad)
    assert re.match(
        rf"^parameter file {re.escape(str(path))}: parameter k_f must be positive", err(e)
    )


# ---------------------------------------------------------------- survivors of the first run
def test_dir_of_a_subclass_lists_what_it_inherits_from_parameters():
    class Tagged(Parameters):
        def tag(self) -> str:
            return "t"

    names = set(dir(Tagged))
    assert {"tag", "replace", "to_pandas", "specs"} <= names and "argmax" not in names


def test_from_values_defaults_to_no_set_or_model_name():
    p = Parameters.from_values(specs(), {"a": 2.0, "b": 3.0, "c": 4.0})
    assert p.set_name == "" and p.model_name == ""


def test_to_lmfit_without_lmfit_says_how_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "lmfit", None)
    with pytest.raises(ParameterError) as e:
        three().to_lmfit()
    assert err(e) == "to_lmfit needs lmfit: pip install 'biodyn[lmfit]'"


def test_a_stack_of_integer_rows_is_float():
    out = stack_parameters([[1, 2, 3], [4, 5, 6]])
    assert out.dtype == np.float64 and out.tolist() == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]


def test_fill_from_model_edges():
    import dataclasses

    m = biodyn.models.fas7()
    # no values at all is "a part of the names": every value from the default set
    empty = fill_from_model(m, Parameters([], specs=[]))
    assert empty.tolist() == [m.parameter_set("alpha").values[n] for n in m.parameter_names]
    assert empty.sources == m.parameters("alpha").sources
    nameless = Parameters(np.ones(3), specs=specs())  # no model name: "another model"
    with pytest.raises(ParameterError) as e:
        fill_from_model(m, nameless)
    assert err(e).startswith("these parameters are for another model (a, b, c); model fas7 needs")
    # a layered model without a default set has nothing to fill from: refused by this rule
    bare = add_layer(
        dataclasses.replace(m, default_set=None), stiffness=5e4, damping=200.0, mass=0.5
    )
    with pytest.raises(ParameterError) as e:
        fill_from_model(bare, m.parameters("beta"))
    assert err(e).startswith("these parameters are for fas7 (k_a, ") and "fas7+layer needs" in err(
        e
    )


def test_a_batch_row_must_be_one_set():
    m = biodyn.models.fas7()
    two = np.stack([m.parameters("alpha"), m.parameters("beta")])
    with pytest.raises(ParameterError) as e:
        resolve_parameter_sets(m, ["alpha", two])
    assert err(e) == f"params must have shape (n_params,); got (2, {len(m.parameter_names)})"


def test_file_errors_name_a_parameter_file(tmp_path):
    m = biodyn.models.fas7()
    path = _file(tmp_path, "[values\n")
    with pytest.raises(ModelFileError) as e:
        read_parameters(path, m)
    assert err(e).startswith(f"parameter file {path} is not valid TOML: ")
    target = tmp_path / "nowhere" / "p.toml"
    with pytest.raises(BiodynError) as e:
        write_parameters(target, [1.0], model_name="t", names=["a"], source="")
    assert err(e) == (
        f"parameter file {target}: folder {target.parent} does not exist; create it first"
    )
    assert not target.parent.exists()
