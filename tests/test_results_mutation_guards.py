"""Guards of ``biodyn.results`` (issue 24, its mutation score): the result idiom on small classes.

The result base is checked on tiny result classes written here (a dataclass mixing in
``ResultMixin`` and ``BatchMixin``), against what the module's docstrings promise: the selection
by set name and position and its errors, value equality, the text and HTML views typed by hand,
the unit a column name carries, and the round trips through a second route: the netCDF file read
back by xarray's own scipy reader (complex pairs, ``json:`` attrs, escaped names), the CSV's
attrs line read by ``json`` and its rows by ``csv``, a phase difference against the closed form.
Every input is built inside its test (no module fixtures, nothing cached).
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import io
import json
import sys

import numpy as np
import pytest

from biodyn.errors import BiodynError
from biodyn.results import (
    ATTRS_PREFIX,
    BatchMixin,
    DataMixin,
    ResultMixin,
    axes_or_new,
    column_unit,
    dataset,
    exposure_dataset,
    history_dataset,
    history_frame,
    html_table,
    json_key_attribute,
    motive_dataset,
    phase_difference,
    read_csv,
    read_netcdf,
    require_pandas,
    require_xarray,
    results_equal,
    set_dims,
    table_dataset,
    to_csv,
    write_netcdf,
)

pd = pytest.importorskip("pandas")
xr = pytest.importorskip("xarray")


@dataclasses.dataclass(eq=False, repr=False)
class Toy(ResultMixin, BatchMixin):
    """A result of ``n`` sets (``values`` of shape ``(n, 2)``) or of one (``(2,)``)."""

    values: np.ndarray
    set_names: tuple[str, ...] = ()
    label: str = ""

    @property
    def is_batch(self) -> bool:
        return self.values.ndim == 2

    def _n_sets(self):
        return self.values.shape[0] if self.is_batch else None

    def _take(self, index):
        names, label = self._taken_names(index)
        return Toy(self.values[index], names, label)

    def _summary_rows(self):
        return [("model", "toy"), ("sets", str(self._n_sets())), ("peak", "3 Hz"), ("x", "y")]

    def to_dict(self):
        return {"model": "toy", "n_sets": self._n_sets()}

    def to_xarray(self):
        dims, coords = set_dims(self)
        return dataset("Toy", {"v": ((*dims, "k"), self.values, "N")}, {**coords, "k": ["a", "b"]})


def toy(n=3, names=None):
    vals = np.arange(2.0 * n).reshape(n, 2)
    return Toy(vals, tuple("abcdefghijklmnopqrstuvwxyz"[:n]) if names is None else names)


# ---------------------------------------------------------------- selection of sets
def test_sets_by_position_name_list_and_sel():
    r = toy()
    assert len(r) == 3 and bool(r) and bool(Toy(np.zeros((0, 2))))
    one = r["b"]
    assert one.values.tolist() == [2.0, 3.0] and one.label == "b" and one.set_names == ()
    assert r[-1].values.tolist() == [4.0, 5.0] and r[-1].label == "c"
    assert r[np.int64(1)].label == "b"  # anything with __index__ is a position
    sub = r[["c", 0]]
    assert sub.values.tolist() == [[4.0, 5.0], [0.0, 1.0]] and sub.set_names == ("c", "a")
    assert r[("b",)].set_names == ("b",)
    sl = r[1:]
    assert sl.set_names == ("b", "c") and sl.values.shape == (2, 2) and sl.label == ""
    assert r.sel(set="c").label == "c" and r.sel(set=["a", "b"]).set_names == ("a", "b")
    assert [(n, x.values.tolist()) for n, x in r.items()] == [
        ("a", [0.0, 1.0]), ("b", [2.0, 3.0]), ("c", [4.0, 5.0]),
    ]  # fmt: skip


def test_selection_errors_say_what_was_expected():
    r = toy()
    with pytest.raises(BiodynError) as e:
        r["z"]
    assert str(e.value) == "no parameter set named 'z' in this batch; known: a, b, c"
    many = toy(22)
    with pytest.raises(BiodynError) as e:
        many["zz"]
    assert str(e.value).endswith("known: " + ", ".join("abcdefghijklmnopqrst") + " ...")
    twenty = toy(20)
    with pytest.raises(BiodynError) as e:
        twenty["zz"]
    assert str(e.value).endswith("known: " + ", ".join("abcdefghijklmnopqrst"))
    for bad in (3, -4):
        with pytest.raises(IndexError) as e:
            r[bad]
        assert str(e.value) == f"set {bad} out of range for a batch of 3"
        with pytest.raises(IndexError) as e:
            r[["a", bad]]
        assert str(e.value) == f"set {bad} out of range for a batch of 3"
    assert r[-3].label == "a" and r[[-3, 2]].set_names == ("a", "c")
    with pytest.raises(TypeError) as e:
        r[1.0]
    assert str(e.value) == "index a batch with an int, a slice, a set name or a list; got float"
    with pytest.raises(BiodynError) as e:
        r.sel()
    assert str(e.value) == "sel needs set=NAME (or a list of names)"
    single = Toy(np.array([1.0, 2.0]))
    with pytest.raises(BiodynError) as e:
        single[0]
    assert str(e.value) == "Toy holds one parameter set; there is no batch to index"
    with pytest.raises(TypeError) as e:
        len(single)
    assert str(e.value) == "Toy of one parameter set has no len()"
    assert bool(single)


def test_set_names_fall_back_to_positions():
    r = toy(3, names=("only", "two"))  # wrong length: the positions name the sets
    assert r._batch_names() == ("0", "1", "2") and r[1].label == "1"
    assert toy(2, names=())[["1"]].set_names == ("1",)
    single = Toy(np.array([1.0, 2.0]), ("kept",))
    assert single._batch_names() == ("kept",)
    nameless = Toy(np.zeros((2, 2)), None)
    assert nameless._batch_names() == ("0", "1")
    assert Toy(np.zeros((0, 2)))._taken_names(0) == ((), "")


# ---------------------------------------------------------------- text views and equality
def test_summary_repr_and_html_as_documented():
    r = toy()
    assert r.summary() == "Toy\n  model  toy\n  sets   3\n  peak   3 Hz\n  x      y"
    assert repr(r) == "<Toy: model: toy, sets: 3, peak: 3 Hz>"
    assert r._repr_html_() == html_table("Toy", r._summary_rows())

    class Bare(ResultMixin):
        pass

    assert repr(Bare()) == "<Bare>" and Bare().summary() == "Bare"
    assert Bare()._repr_html_() == "<table><caption>Bare</caption></table>"


def test_html_table_escapes_label_text_and_caption():
    assert html_table("a<b", [("k&", "<v>"), ("x", "y")]) == (
        "<table><caption>a&lt;b</caption>"
        "<tr><th style='text-align:left'>k&amp;</th><td style='text-align:left'>&lt;v&gt;</td></tr>"
        "<tr><th style='text-align:left'>x</th><td style='text-align:left'>y</td></tr></table>"
    )


def test_value_equality_field_by_field():
    a, b = toy(), toy()
    assert a == b and results_equal(a, b) and not (a != b)
    b.values[2, 1] = 99.0
    assert a != b
    assert a.__eq__("x") is NotImplemented and a != "x"
    with pytest.raises(TypeError):
        hash(a)
    c = toy()
    c.values[0, 0] = np.nan
    d = toy()
    d.values[0, 0] = np.nan
    assert c == d  # NaN equal to NaN, as documented
    assert toy(3) != toy(2) and toy(3) != Toy(toy(3).values, ("a", "b", "c"), "lab")
    assert results_equal(1, 1.0) is False  # different types are never equal


def test_values_equal_rules():
    @dataclasses.dataclass(eq=False)
    class Holder(DataMixin):
        x: object

    def eq(x, y):
        return Holder(x) == Holder(y)

    assert eq(np.array([1, 2]), np.array([1, 2])) and not eq(np.array([1, 2]), np.array([1, 3]))
    assert not eq(np.array([1.0, 2.0]), np.array([[1.0, 2.0]]))  # shape differs
    assert eq(np.array([np.nan, 1j]), np.array([np.nan, 1j]))
    assert eq(np.array([1.0, 2.0]), [1.0, 2.0])  # one side an array: compared as arrays
    assert not eq(np.array(["a", "b"]), np.array(["a", "c"]))
    assert eq((1, [2.0, np.nan]), [1, (2.0, np.nan)])  # tuples and lists item by item
    assert not eq((1, 2), (1, 2, 3)) and not eq((1, 2), (1, 3))
    assert eq({"a": np.array([1.0])}, {"a": np.array([1.0])})
    assert not eq({"a": 1}, {"b": 1}) and not eq({"a": 1}, {"a": 2})
    assert eq(float("nan"), float("nan")) and not eq(float("nan"), 1.0)
    assert eq(Holder(np.array([np.nan])), Holder(np.array([np.nan])))  # nested dataclass
    assert not eq(Holder(1), Holder(2))
    df1 = pd.DataFrame({"a": [1.0, np.nan]})
    df2 = df1.copy()
    df1.attrs["k"] = np.array([1.0, np.nan])
    df2.attrs["k"] = np.array([1.0, np.nan])
    assert eq(df1, df2)
    df2.attrs["k"] = np.array([1.0, 2.0])
    assert not eq(df1, df2)
    assert not eq(df1, pd.DataFrame({"a": [1.0, 2.0]}))
    # a table on one side only (an optional table left None): unequal (it raised ValueError)
    for other in (None, 1.0, {"a": [1.0, np.nan]}):
        assert not eq(df1, other) and not eq(other, df1)

    class Plain:
        def __init__(self, v):
            self.v = v

    assert results_equal(Plain(np.array([1.0])), Plain(np.array([1.0])))
    assert not results_equal(Plain(1), Plain(2))
    other = Plain(1)
    other.extra = 0
    assert not results_equal(Plain(1), other)


# ---------------------------------------------------------------- JSON keys as attributes
class Named:
    def __init__(self, broken=False):
        self.broken = broken
        self.ready = True

    def to_dict(self):
        if self.broken:
            return {"model": self.model_name_missing}
        return {"model": "fas7", "eps_T": 0.25}

    def __getattr__(self, name):
        return json_key_attribute(self, name, "ready")


def test_json_keys_are_attributes_without_recursion():
    n = Named()
    assert n.eps_T == 0.25 and n.model == "fas7" and n.eps_T == 0.25  # twice: the guard is reset
    with pytest.raises(AttributeError) as e:
        _ = n.nothing
    assert str(e.value) == "Named has no attribute 'nothing'"
    with pytest.raises(AttributeError) as e:
        _ = n._private
    assert str(e.value) == "_private"
    with pytest.raises(AttributeError) as e:
        _ = Named(broken=True).model  # an attribute missing inside to_dict: no recursion
    assert str(e.value) == "model_name_missing"
    early = Named.__new__(Named)  # before __init__ set "ready" (unpickling, copying)
    early.__dict__["broken"] = False
    with pytest.raises(AttributeError) as e:
        _ = early.eps_T
    assert str(e.value) == "eps_T"


# ---------------------------------------------------------------- optional packages
def test_missing_xarray_says_how_to_install(monkeypatch):
    assert require_xarray() is xr and require_pandas() is pd
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(BiodynError) as e:
        require_xarray()
    assert str(e.value) == (
        "to_xarray needs xarray: pip install 'biodyn[xarray]' (or pip install xarray)"
    )


# ---------------------------------------------------------------- Datasets
def test_dataset_builds_named_dims_units_and_labels():
    f = np.array([1.0, 2.0])
    ds = dataset(
        "Kind",
        {
            "T": (("frequency", "location"), np.array([[1 + 1j, 2], [3, 4j]]), "1"),
            "skip": (("frequency",), None, "s"),
            "m": (("frequency",), [5.0, 6.0], "kg"),
        },
        {"frequency": (f, "Hz"), "location": ("toes", "heel"), "pair": ("x", "y")},
        {"model_name": "fas7"},
    )
    assert set(ds.data_vars) == {"T", "m"} and ds["T"].dtype.kind == "c"
    assert ds["T"].dims == ("frequency", "location") and ds["T"].values[1, 1] == 4j
    assert ds["T"].attrs == {"units": "1"} and ds["m"].attrs == {"units": "kg"}
    assert ds["frequency"].values.tolist() == [1.0, 2.0] and ds["frequency"].attrs == {
        "units": "Hz"
    }
    assert ds["location"].values.tolist() == ["toes", "heel"] and ds["location"].attrs == {}
    assert ds["pair"].values.tolist() == [
        "x",
        "y",
    ]  # a 2-tuple of labels is labels, not (array, units)
    assert ds.attrs == {"biodyn_result": "Kind", "model_name": "fas7"}
    assert dataset("K", {}, {}).attrs == {"biodyn_result": "K"}
    assert list(dataset("K", {}, {}, {"biodyn_result": "over"}).attrs.values()) == ["over"]
    assert set_dims(toy(2)) == (("set",), {"set": ["a", "b"]})
    assert set_dims(Toy(np.zeros(2))) == ((), {}) and set_dims(object()) == ((), {})


@pytest.mark.parametrize(
    ("name", "unit"),
    [
        ("c_ns_m", "N s/m"), ("k_n_m", "N/m"), ("vdv_ms175", "m/s^1.75"), ("rms_ms2", "m/s^2"),
        ("share_percent", "%"), ("rate_per_s", "1/s"), ("f_hz", "Hz"), ("phase_rad", "rad"),
        ("mass_kg", "kg"), ("peak_bw", "body weights"), ("force_n", "N"), ("force_N", "N"),
        ("time_s", "s"), ("length_m", "m"), ("label", ""), ("hz", ""),
    ],
)  # fmt: skip
def test_column_unit_reads_the_longest_suffix(name, unit):
    assert column_unit(name) == unit


def test_table_dataset_from_a_tidy_frame():
    df = pd.DataFrame(
        {
            "location": ["toes", "heel", "toes", "heel"],
            "mode": [1, 1, 2, 2],
            "rms_ms2": [0.5, 0.25, 1.0, 2.0],
            "count": pd.array([1, None, 3, 4], dtype="Int64"),
            "small": pd.array([7, 8, None, 9], dtype="Int32"),
            "note": ["a", "b", "c", "d"],
        }
    )
    df.attrs = {"model_name": "fas7"}
    ds = table_dataset("Table", df, ["location", "mode"], ["loc", "m"], {"note": "text"})
    assert set(ds.dims) == {"loc", "m"} and ds["rms_ms2"].dims == ("loc", "m")
    assert ds["rms_ms2"].sel(loc="heel", m=2).item() == 2.0
    assert ds["count"].dtype == np.float64 and np.isnan(ds["count"].sel(loc="heel", m=1).item())
    assert ds["small"].dtype == np.float64 and np.isnan(ds["small"].sel(loc="toes", m=2).item())
    assert ds["rms_ms2"].attrs == {"units": "m/s^2"} and ds["note"].attrs == {"units": "text"}
    assert ds["count"].attrs == {"units": ""}
    assert ds.attrs == {"biodyn_result": "Table", "model_name": "fas7"}
    assert str(df["count"].dtype) == "Int64"  # the caller's frame is left as it was
    kept = table_dataset("T", df, ["location", "mode"])
    assert set(kept.dims) == {"location", "mode"}


def test_motive_dataset_reshapes_per_mass():
    # two masses x three instants of the motive force, then two fitted samples
    t = [0.0, 0.1, 0.2]
    rows = [("motive_force", m, 10.0 * j + i, ti, 0) for j, m in enumerate(["m1", "m2"])
            for i, ti in enumerate(t)]  # fmt: skip
    rows += [("measured_ground_force", "left", 700.0, 0.05, 1),
             ("measured_ground_force", "right", 710.0, 0.15, 2),
             ("fitted_ground_force", "left", 699.0, 0.05, 1),
             ("fitted_ground_force", "right", 711.0, 0.15, 2)]  # fmt: skip
    df = pd.DataFrame(rows, columns=["quantity", "channel", "force_n", "time_s", "stride"])
    df.attrs = {"n_harmonics": 3}
    ds = motive_dataset("MotiveFit", df)
    assert ds["motive_force"].dims == ("time", "mass")
    assert ds["motive_force"].values.tolist() == [[0.0, 10.0], [1.0, 11.0], [2.0, 12.0]]
    assert ds["time"].values.tolist() == t and ds["mass"].values.tolist() == ["m1", "m2"]
    assert ds["measured_ground_force"].values.tolist() == [700.0, 710.0]
    assert ds["fitted_ground_force"].values.tolist() == [699.0, 711.0]
    assert ds["sample_time"].values.tolist() == [0.05, 0.15]
    assert ds["sample_channel"].values.tolist() == ["left", "right"]
    assert ds["sample_stride"].values.tolist() == [1, 2] and ds["sample_stride"].dtype == np.int64
    assert ds["sample"].values.tolist() == [0, 1] and "sample" in ds.coords
    assert ds["sample"].attrs == {"units": ""} and set(ds.dims) == {"time", "mass", "sample"}
    for name, unit in [
        ("measured_ground_force", "N"), ("fitted_ground_force", "N"), ("sample_time", "s"),
        ("sample_channel", ""), ("sample_stride", ""),
    ]:  # fmt: skip
        assert ds[name].dims == ("sample",) and ds[name].attrs["units"] == unit
    assert ds["sample_time"].attrs == {
        "units": "s", "long_name": "time since heel strike, modulo the period",
    }  # fmt: skip
    assert ds["motive_force"].attrs == {"units": "N"} and ds["time"].attrs == {"units": "s"}
    assert ds.attrs == {"biodyn_result": "MotiveFit", "n_harmonics": 3}


class Exposure:
    def __init__(self, weighted):
        self.weighted_ms2 = weighted
        self.time_s = np.arange(len(weighted)) / 100.0
        self.weighting = "Wk"

    def to_pandas(self):
        df = pd.DataFrame({"location": ["toes", "heel"], "rms_ms2": [0.3, 0.4]})
        df.attrs = {"model_name": "fas7"}
        return df


def test_exposure_dataset_with_and_without_histories():
    w = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    ds = exposure_dataset(Exposure(w))
    assert ds.attrs == {"biodyn_result": "Exposure", "model_name": "fas7"}
    assert ds["rms_ms2"].sel(location="heel").item() == 0.4
    assert ds["weighted_acceleration"].dims == ("time", "location")
    assert ds["weighted_acceleration"].sel(location="heel").values.tolist() == [2.0, 4.0, 6.0]
    assert ds["weighted_acceleration"].attrs == {
        "units": "m/s^2", "long_name": "Wk-weighted acceleration",
    }  # fmt: skip
    assert ds["time"].values.tolist() == [0.0, 0.01, 0.02] and ds["time"].attrs == {"units": "s"}
    assert ds["time"].dims == ("time",) and set(ds.dims) == {"time", "location"}
    bare = exposure_dataset(Exposure(np.zeros((0, 2))))
    assert "weighted_acceleration" not in bare and "time" not in bare.coords


class History:
    time_s = (0, 1)  # integers: the float conversion is visible
    acceleration_ms2 = ((1, 2), (3, 4))
    locations = ("plate", "toes")
    model_name = "fas7"
    fs_hz = np.int64(1)


def test_history_frame_and_dataset():
    df = history_frame(History())
    assert list(df.columns) == ["time_s", "plate_ms2", "toes_ms2"]
    assert df["toes_ms2"].tolist() == [2.0, 4.0] and df["time_s"].dtype == np.float64
    assert df["time_s"].tolist() == [0.0, 1.0]
    assert df["plate_ms2"].dtype == np.float64
    assert df.attrs == {"model_name": "fas7", "fs_hz": 1.0} and type(df.attrs["fs_hz"]) is float
    ds = history_dataset(History())
    assert ds["acceleration"].dims == ("time", "location")
    assert ds["acceleration"].sel(location="toes").values.tolist() == [2, 4]
    assert ds["acceleration"].attrs == {"units": "m/s^2"} and ds["time"].attrs == {"units": "s"}
    assert ds["time"].dtype == np.float64 and ds["location"].values.tolist() == ["plate", "toes"]
    assert ds["time"].values.tolist() == [0.0, 1.0]
    assert ds.attrs == {"biodyn_result": "History", "model_name": "fas7", "fs_hz": 1.0}
    assert type(ds.attrs["fs_hz"]) is float


# ---------------------------------------------------------------- netCDF
def _awkward_dataset():
    attrs = {
        "text": "plain", "looks_json": "json:[1]", "n": 3, "x": 0.5, "i64": np.int64(4),
        "vec": np.array([1.0, 2.0]), "empty": np.array([], dtype=float), "flag": True,
        "npflag": np.bool_(False), "none": None, "lst": [1, "a"], "map": {"k": [1.5]},
        "mode": "kept", "dimensions": "also", "words": np.array(["a", "b"]),
    }  # fmt: skip
    ds = dataset(
        "Kind",
        {"T": (("f",), np.array([1 + 2j, -3j]), "1"), "r": (("f",), [1.0, 2.0], "kg")},
        {"f": (np.array([1.0, 2.0]), "Hz")},
        attrs,
    )
    ds["T"].attrs["flag"] = True
    return ds


def test_netcdf_round_trip_is_identical(tmp_path):
    ds = _awkward_dataset()
    p = write_netcdf(ds, tmp_path / "a.nc")
    assert p == tmp_path / "a.nc"
    back = read_netcdf(p)
    assert back["T"].dtype.kind == "c" and back["T"].values.tolist() == [1 + 2j, -3j]
    assert back["T"].attrs == {"units": "1", "flag": True} and set(back.data_vars) == {"T", "r"}
    a = back.attrs
    assert a["none"] is None and a["flag"] is True and a["npflag"] is False
    assert a["lst"] == [1, "a"] and a["map"] == {"k": [1.5]} and a["looks_json"] == "json:[1]"
    assert a["mode"] == "kept" and a["dimensions"] == "also" and a["text"] == "plain"
    assert a["n"] == 3 and a["x"] == 0.5 and a["i64"] == 4 and a["empty"] == []
    assert list(a["vec"]) == [1.0, 2.0] and a["words"] == ["a", "b"]
    assert not any(k.startswith("biodyn_attr_") for k in a)


def test_netcdf_file_as_other_readers_see_it(tmp_path):
    p = write_netcdf(_awkward_dataset(), tmp_path / "a.nc")
    with xr.open_dataset(p, engine="scipy") as raw:
        raw = raw.load()
    assert set(raw.data_vars) == {"T_real", "T_imag", "r"}
    assert raw["T_real"].values.tolist() == [1.0, 0.0] and raw["T_imag"].values.tolist() == [
        2.0,
        -3.0,
    ]
    assert raw["T_real"].attrs["biodyn_complex_part"] == "real"
    assert raw["T_imag"].attrs["biodyn_complex_part"] == "imag"
    assert raw["T_real"].attrs["units"] == "1" and raw["T_real"].attrs["flag"] == "json:true"
    a = raw.attrs
    assert a["none"] == "json:null" and a["flag"] == "json:true" and a["npflag"] == "json:false"
    assert a["lst"] == 'json:[1, "a"]' and a["map"] == 'json:{"k": [1.5]}'
    assert a["looks_json"] == 'json:"json:[1]"' and a["empty"] == "json:[]"
    assert a["words"] == 'json:["a", "b"]' and a["text"] == "plain"
    assert a["biodyn_attr_mode"] == "kept" and a["biodyn_attr_dimensions"] == "also"
    assert "mode" not in a and a["n"] == 3 and list(a["vec"]) == [1.0, 2.0]
    assert a["biodyn_result"] == "Kind"


def test_netcdf_refusals(tmp_path):
    ds = dataset("K", {}, {"c": (np.array([1j, 2j]), "")})
    with pytest.raises(BiodynError) as e:
        write_netcdf(ds, tmp_path / "c.nc")
    assert str(e.value) == "write_netcdf: complex coordinate 'c' is not supported"
    assert not (tmp_path / "c.nc").exists()
    junk = tmp_path / "junk.nc"
    junk.write_text("not a netCDF file")
    with pytest.raises(BiodynError, match=rf"^cannot read netCDF file {junk}: "):
        read_netcdf(junk)
    with pytest.raises(BiodynError, match=r"^cannot read netCDF file .*nothing\.nc: "):
        read_netcdf(tmp_path / "nothing.nc")


def test_to_netcdf_of_a_result_reads_back_its_dataset(tmp_path):
    r = toy(2)
    p = r.to_netcdf(tmp_path / "t.nc")
    assert p == tmp_path / "t.nc" and read_netcdf(p).identical(r.to_xarray())
    assert read_netcdf(p)["v"].sel(set="b", k="b").item() == 3.0


# ---------------------------------------------------------------- CSV with attrs
def test_csv_attrs_line_and_exact_rows(tmp_path):
    df = pd.DataFrame(
        {"x": [0.1 + 0.2, np.nan, 1 / 3, 0.1, 1e-20], "s": ["", "a,b", "c", "d\r\ne", "f"]}
    )
    df.attrs = {"t": (1, 2), "a": np.array([1.5]), "g": np.float64(2.5), "z": {3}, "nan": np.nan}
    p = to_csv(df, tmp_path / "r.csv")
    assert p == tmp_path / "r.csv"
    with open(p, encoding="utf-8", newline="") as fh:
        first, rest = fh.read().split("\n", 1)
    lines = [first]
    assert lines[0].startswith(ATTRS_PREFIX) and ATTRS_PREFIX == "# biodyn-attrs: "
    assert lines[0] == ATTRS_PREFIX + '{"t": [1, 2], "a": [1.5], "g": 2.5, "z": [3], "nan": NaN}'
    rows = list(csv.reader(io.StringIO(rest, newline="")))
    assert rows[4][1] == "d\r\ne"
    assert rows[0] == ["x", "s"] and rows[2] == ["NaN", "a,b"] and rows[1][1] == ""
    assert float(rows[1][0]) == 0.1 + 0.2 and rows[1][0] == "%.17g" % (0.1 + 0.2)
    # 17 significant digits even where a shorter repr exists, exponent as %g writes it
    assert rows[4][0] == "0.10000000000000001" and rows[5][0] == f"{1e-20:.17g}"
    assert rows[5][0].endswith("e-21")
    back = read_csv(p)
    assert back["x"].tolist()[0] == 0.1 + 0.2 and back["x"].tolist()[2] == 1 / 3
    assert np.isnan(back["x"][1]) and back["s"].tolist() == ["", "a,b", "c", "d\r\ne", "f"]
    assert back["x"].tolist()[3:] == [0.1, 1e-20]
    assert back.attrs["t"] == [1, 2] and back.attrs["g"] == 2.5 and np.isnan(back.attrs["nan"])
    assert back.attrs["z"] == [3] and back.attrs["a"] == [1.5]
    assert json.loads(lines[0][len(ATTRS_PREFIX) :])["t"] == [1, 2]


def test_csv_refusals_and_a_plain_table(tmp_path):
    bad = pd.DataFrame({"x": [1.0]})
    bad.attrs = {"o": object()}
    with pytest.raises(TypeError) as e:
        to_csv(bad, tmp_path / "o.csv")
    assert str(e.value) == "attrs value of type object is not JSON-serialisable"
    plain = tmp_path / "plain.csv"
    plain.write_text("x,y\n1.5,NaN\n2,\n", encoding="utf-8")
    df = read_csv(plain)
    assert df.attrs == {} and df["x"].tolist() == [1.5, 2.0] and np.isnan(df["y"][0])
    broken = tmp_path / "broken.csv"
    broken.write_text(ATTRS_PREFIX + "{nope\nx\n1\n", encoding="utf-8")
    with pytest.raises(BiodynError, match=rf"^{broken}: the attrs line is not valid JSON \("):
        read_csv(broken)
    with pytest.raises(BiodynError) as e:
        read_csv(tmp_path / "missing.csv")
    assert (
        str(e.value)
        == f"cannot read result table {tmp_path / 'missing.csv'}: No such file or directory"
    )


# ---------------------------------------------------------------- phase, axes
def test_phase_difference_is_the_wrapped_closed_form():
    a = np.array([3.0, -3.0, 0.5, 2.0])
    b = np.array([-3.0, 3.0, 0.25, -2.0])
    z, ref = 2.0 * np.exp(1j * a), 0.5 * np.exp(1j * b)
    expected = np.angle(np.exp(1j * (a - b)))  # a - b wrapped to (-pi, pi]
    got = phase_difference(z, ref)
    assert got.dtype == np.float64
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    assert abs(got[0] - (6.0 - 2 * np.pi)) < 1e-12 and abs(got[1] - (2 * np.pi - 6.0)) < 1e-12
    # exactly -pi (a negative real product with a -0.0 imaginary part) is +pi
    edge = phase_difference(np.array([complex(-1.0, -0.0), 1j]), np.array([1.0, 1.0]))
    assert edge.tolist() == [np.pi, np.pi / 2]
    assert phase_difference(complex(-1.0, -0.0), 1.0) == np.pi
    assert phase_difference([1j], [1.0]).tolist() == [np.pi / 2]


def test_axes_or_new():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _fig, ax = plt.subplots()
    assert axes_or_new(ax) is ax
    new = axes_or_new(None)
    assert new is not ax and tuple(new.figure.get_size_inches()) == (7.0, 3.6)
    other = axes_or_new(None, figsize=(3, 2))
    assert tuple(other.figure.get_size_inches()) == (3.0, 2.0)
    plt.close("all")


# ---------------------------------------------------------------- survivors of the first run
def test_missing_pandas_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(BiodynError) as e:
        require_pandas()
    assert str(e.value) == (
        "to_pandas needs pandas: pip install 'biodyn[pandas]' (or pip install pandas)"
    )


@pytest.mark.parametrize("dtype", ["Int64", "Int32"])
def test_nullable_integers_become_floats_on_one_index(dtype):
    # on one index xarray would keep pandas' nullable integers, which netCDF cannot hold
    df = pd.DataFrame({"location": ["toes", "heel"], "n": pd.array([3, None], dtype=dtype)})
    ds = table_dataset("T", df, ["location"])
    assert ds["n"].dtype == np.float64 and ds["n"].sel(location="toes").item() == 3.0
    assert np.isnan(ds["n"].sel(location="heel").item())


def test_netcdf_and_csv_write_errors_name_the_file_kind(tmp_path):
    where = tmp_path / "nowhere"
    with pytest.raises(BiodynError) as e:
        write_netcdf(dataset("K", {}, {}), where / "a.nc")
    assert (
        str(e.value)
        == f"netCDF file {where / 'a.nc'}: folder {where} does not exist; create it first"
    )
    with pytest.raises(BiodynError) as e:
        to_csv(pd.DataFrame({"x": [1.0]}), where / "a.csv")
    assert str(e.value) == (
        f"result table {where / 'a.csv'}: folder {where} does not exist; create it first"
    )
    assert not where.exists()


def test_equality_of_mixed_and_nested_fields():
    @dataclasses.dataclass(eq=False)
    class Holder(DataMixin):
        x: object

    @dataclasses.dataclass
    class Part:  # a plain dataclass holding an array: its own == would be ambiguous
        a: np.ndarray

    def eq(x, y):
        return Holder(x) == Holder(y)

    assert eq(Part(np.array([1.0, 2.0])), Part(np.array([1.0, 2.0])))
    assert not eq(Part(np.array([1.0, 2.0])), Part(np.array([1.0, 3.0])))
    assert eq(float("2.5"), float("2.5")) and eq("a" * 3, "aa" + "a") and eq(1, 1.0)
    assert not eq(("a", "b"), "ab")  # a tuple is not a string with the same items
    assert not eq({"a": 1}, 1) and not eq(1, {"a": 1})
    assert eq(Part, Part)  # a dataclass *type* as a value: compared as an object


def test_equality_ignores_cached_values_outside_the_fields():
    @dataclasses.dataclass(eq=False)
    class Cached(DataMixin):
        x: float

        @functools.cached_property
        def doubled(self) -> float:
            return 2 * self.x

    a, b = Cached(1.5), Cached(1.5)
    assert a.doubled == 3.0  # now cached in a's __dict__ only
    assert a == b


class NoNames(BatchMixin):
    """A batch without a ``set_names`` attribute at all."""

    def __init__(self, n):
        self.n = n

    def _n_sets(self):
        return self.n

    def _take(self, index):
        return self._taken_names(index)


def test_batch_names_without_the_attribute_and_empty_selections():
    assert NoNames(2)._batch_names() == ("0", "1") and NoNames(2)["1"] == ((), "1")
    r = toy()
    empty = r[[]]
    assert len(empty) == 0 and empty.set_names == () and empty.values.shape == (0, 2)
    assert r[["a"]].label == "" and r[["a"]].set_names == ("a",)
    with pytest.raises(BiodynError) as e:
        toy(21)["zz"]
    assert str(e.value).endswith("known: " + ", ".join("abcdefghijklmnopqrst") + " ...")
