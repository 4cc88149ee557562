"""Behaviour shared by the result objects: short repr, HTML table, summary, pandas export.

A result class mixes in :class:`ResultMixin` and provides

- ``_summary_rows()``: ``(label, text)`` pairs, shown by ``summary()``, ``repr`` (first rows)
  and ``_repr_html_`` (a small table in Jupyter);
- ``to_pandas()``: a tidy DataFrame (one observation per row, units in the column names),
  with what the rows cannot hold (model name, run settings, statistics of all draws...) in
  ``df.attrs``;
- ``from_pandas(df)``: the inverse (a class method).

What a round trip through a file keeps:

- ``DataFrame.to_pickle`` / ``pd.read_pickle`` keep the rows and ``df.attrs``: every result
  comes back (tested for each result class in ``tests/test_results_contract.py``);
- plain ``DataFrame.to_csv`` keeps the rows only (pandas writes no attrs); the results whose
  ``from_pandas`` needs the attrs (``FitResult``, ``MonteCarloResult``, ``MotiveFit``,
  ``PopulationResult``, ``SensitivityResult``, ``RecordAnalysis``) then raise a
  :class:`BiodynError` saying so, the others lose their labels (model name, set label);
- :func:`to_csv` / :func:`read_csv` here write the attrs as one JSON comment line above the
  CSV header and read them back, with floats written to 17 significant digits and parsed
  round-trip, so that the CSV round trip is exact (tested like the pickle one);
- parquet is not checked (pyarrow is not a dependency); pandas' parquet writer keeps attrs
  only with pyarrow and only where they are JSON-serialisable.

Names: every scalar number or text of ``to_dict()`` (the command line's ``--json``) is also an
attribute of the same name (``fit.eps_T``, ``fit.global_objective``, ``pop.n_fitted``,
``motive_fit.n_harmonics``...), except by one rule for all results: the JSON's ``model`` is the
attribute ``model_name``, ``params`` is ``label`` (``params_label`` for exposure), ``record``
and ``data`` are ``record_source`` and ``data_source``. Three attributes hold the whole object
where the JSON has its name or median, and keep that meaning: ``FitResult.start`` (the vector;
JSON ``start`` is ``start_label``), ``MotiveFit.form`` (the ``ForceForm``; JSON ``form`` is
``form.form``) and ``RecordAnalysis.next_stride_r2`` (per stride; JSON: the median).

Batched results (several parameter sets) also mix in :class:`BatchMixin`: ``len(r)`` sets,
``r[i]`` one set, ``r[i:j]`` a smaller batch (``MonteCarloResult`` indexes its kept draws,
``PopulationResult`` its participants, by position or name). A batch's ``to_dict()`` asks
for one set (``r[0].to_dict()``), as the command line prints one set.

Labelled arrays: every result's ``to_xarray()`` is an ``xarray.Dataset`` built by
:func:`dataset` (named dimensions ``set``, ``frequency``, ``location``, ``draw``, ``mode``,
``time``..., complex values kept, ``units`` in each variable's attrs, the result's class in
``ds.attrs["biodyn_result"]``); ``r.to_netcdf(path)`` writes it with :func:`write_netcdf`
(netCDF-3 through scipy: complex variables stored as ``NAME_real`` / ``NAME_imag`` pairs,
attrs netCDF cannot hold as JSON text) and :func:`read_netcdf` gives the same Dataset back.

pandas and xarray are optional dependencies: ``pip install 'biodyn[pandas]'``,
``pip install 'biodyn[xarray]'``.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import BiodynError

__all__ = [
    "ATTRS_PREFIX",
    "BatchMixin",
    "DataMixin",
    "ResultMixin",
    "axes_or_new",
    "column_unit",
    "dataset",
    "exposure_dataset",
    "history_dataset",
    "history_frame",
    "html_table",
    "json_key_attribute",
    "motive_dataset",
    "phase_difference",
    "read_csv",
    "read_netcdf",
    "require_pandas",
    "require_xarray",
    "results_equal",
    "set_dims",
    "table_dataset",
    "to_csv",
    "write_netcdf",
]

_IN_TO_DICT: set[int] = set()


def json_key_attribute(obj: Any, name: str, ready: str) -> Any:
    """``obj.name`` for a key of ``obj.to_dict()`` that is not an attribute (the "Names" rule).

    For a class's ``__getattr__``. ``ready`` names an instance attribute that ``__init__`` sets:
    before it exists (unpickling, copying) and while ``obj.to_dict()`` itself runs, every
    lookup is an ``AttributeError``, so an attribute missing inside ``to_dict`` cannot recurse.
    """
    if name.startswith("_") or ready not in obj.__dict__ or id(obj) in _IN_TO_DICT:
        raise AttributeError(name)
    _IN_TO_DICT.add(id(obj))
    try:
        d = obj.to_dict()
    finally:
        _IN_TO_DICT.discard(id(obj))
    if name in d:
        return d[name]
    raise AttributeError(f"{type(obj).__name__} has no attribute {name!r}")


def require_pandas() -> Any:
    """Import pandas or raise a :class:`BiodynError` saying how to install it."""
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is installed in the test environment
        raise BiodynError(
            "to_pandas needs pandas: pip install 'biodyn[pandas]' (or pip install pandas)"
        ) from None
    return pd


def require_xarray() -> Any:
    """Import xarray or raise a :class:`BiodynError` saying how to install it."""
    try:
        import xarray as xr
    except ImportError:
        raise BiodynError(
            "to_xarray needs xarray: pip install 'biodyn[xarray]' (or pip install xarray)"
        ) from None
    return xr


#: a variable's values, dims and units for :func:`dataset` (None values: the variable is left out)
Variable = tuple[tuple[str, ...], Any, str]


def dataset(
    kind: str,
    variables: dict[str, Variable],
    coords: dict[str, Any],
    attrs: dict[str, Any] | None = None,
) -> Any:
    """The ``xarray.Dataset`` of a result: the one builder behind every ``to_xarray()``.

    ``variables`` maps a name to ``(dims, values, units)`` (a variable whose values are None
    is left out, as an optional array of the result); ``coords`` maps a dimension to its
    labels (a list or tuple of str) or to ``(ndarray, units)`` for a numeric axis. ``kind``
    (the result's class) goes to ``ds.attrs["biodyn_result"]``, then ``attrs``. Complex
    values stay complex.
    """
    xr = require_xarray()
    data = {
        name: (dims, np.asarray(values), {"units": units})
        for name, (dims, values, units) in variables.items()
        if values is not None
    }
    cs: dict[str, Any] = {}
    for dim, c in coords.items():
        if isinstance(c, tuple) and len(c) == 2 and isinstance(c[0], np.ndarray):
            cs[dim] = (dim, c[0], {"units": c[1]})
        else:
            cs[dim] = (dim, [str(x) for x in c])
    return xr.Dataset(data, coords=cs, attrs={"biodyn_result": kind, **(attrs or {})})


def set_dims(result: Any) -> tuple[tuple[str, ...], dict[str, Any]]:
    """``(("set",), {"set": names})`` for a batch, ``((), {})`` for one set."""
    if getattr(result, "is_batch", False):
        return ("set",), {"set": list(result._batch_names())}
    return (), {}


#: units of a table column, read from the end of its name (longest first)
_UNIT_SUFFIXES = (
    ("_ns_m", "N s/m"), ("_n_m", "N/m"), ("_ms175", "m/s^1.75"), ("_ms2", "m/s^2"),
    ("_percent", "%"), ("_per_s", "1/s"), ("_hz", "Hz"), ("_rad", "rad"), ("_kg", "kg"),
    ("_bw", "body weights"), ("_n", "N"), ("_N", "N"), ("_s", "s"), ("_m", "m"),
)  # fmt: skip


def column_unit(name: str) -> str:
    """The unit a tidy table's column name carries (``rms_ms2`` -> ``m/s^2``), else ``""``."""
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return ""


def table_dataset(
    kind: str,
    df: Any,
    index: list[str],
    dims: list[str] | None = None,
    units: dict[str, str] | None = None,
) -> Any:
    """The Dataset of a table-like result from its tidy ``to_pandas()`` frame.

    The ``index`` columns become the dimensions (renamed ``dims``), every other column a
    variable over them, with ``units`` (or the unit its name carries, :func:`column_unit`);
    ``df.attrs`` go to ``ds.attrs`` after ``biodyn_result``. Nullable integer columns become
    floats (NaN for a missing value), as netCDF has no missing integer.
    """
    xr = require_xarray()
    frame = df.copy()
    for col in frame.columns:
        if str(frame[col].dtype) in ("Int64", "Int32"):
            frame[col] = frame[col].astype("float64")
    ds = xr.Dataset.from_dataframe(frame.set_index(index))
    if dims:
        ds = ds.rename(dict(zip(index, dims, strict=True)))
    for name in ds.data_vars:
        ds[name].attrs["units"] = (units or {}).get(str(name), column_unit(str(name)))
    ds.attrs = {"biodyn_result": kind, **dict(df.attrs)}
    return ds


def motive_dataset(kind: str, df: Any) -> Any:
    """The Dataset of a motive-force fit from its ``to_pandas()`` table (``MotiveFit`` and
    the ``MotiveFitTable`` read back): ``motive_force`` over ``time`` (one period) and
    ``mass``, the measured and fitted ground forces over the fitted ``sample``."""
    prof = df[df["quantity"] == "motive_force"]
    masses = list(dict.fromkeys(prof["channel"]))
    f = prof["force_n"].to_numpy(dtype=float).reshape(len(masses), -1).T
    tau = prof["time_s"].to_numpy(dtype=float)[: f.shape[0]]
    meas = df[df["quantity"] == "measured_ground_force"]
    fitted = df[df["quantity"] == "fitted_ground_force"]
    ds = dataset(
        kind,
        {
            "motive_force": (("time", "mass"), f, "N"),
            "measured_ground_force": (("sample",), meas["force_n"].to_numpy(float), "N"),
            "fitted_ground_force": (("sample",), fitted["force_n"].to_numpy(float), "N"),
            "sample_time": (("sample",), meas["time_s"].to_numpy(float), "s"),
            "sample_channel": (("sample",), meas["channel"].astype(str).to_numpy(), ""),
            "sample_stride": (("sample",), meas["stride"].to_numpy(np.int64), ""),
        },
        {"time": (tau, "s"), "mass": masses, "sample": (np.arange(len(meas)), "")},
        dict(df.attrs),
    )
    ds["sample_time"].attrs["long_name"] = "time since heel strike, modulo the period"
    return ds


def exposure_dataset(r: Any) -> Any:
    """The Dataset of an ``ExposureResult``: the values per ``location`` (the table of
    ``to_pandas()``) and the weighted acceleration histories over ``time`` and ``location``."""
    ds = table_dataset(type(r).__name__, r.to_pandas(), ["location"])
    if np.asarray(r.weighted_ms2).size:
        xr = require_xarray()
        ds = ds.assign_coords(time=("time", np.asarray(r.time_s), {"units": "s"}))
        ds["weighted_acceleration"] = xr.DataArray(
            np.asarray(r.weighted_ms2), dims=("time", "location"),
            attrs={"units": "m/s^2", "long_name": f"{r.weighting}-weighted acceleration"},
        )  # fmt: skip
    return ds


def history_frame(r: Any) -> Any:
    """One row per instant of a ``FootAcceleration``: ``time_s``, then ``{location}_ms2``
    for the plate and every output (the columns of ``write_acceleration``'s CSV)."""
    pd = require_pandas()
    cols = {"time_s": np.asarray(r.time_s, dtype=float)}
    a = np.asarray(r.acceleration_ms2, dtype=float)
    cols.update({f"{n}_ms2": a[:, i] for i, n in enumerate(r.locations)})
    df = pd.DataFrame(cols)
    df.attrs.update({"model_name": r.model_name, "fs_hz": float(r.fs_hz)})
    return df


def history_dataset(r: Any) -> Any:
    """The Dataset of a ``FootAcceleration``: ``acceleration`` over ``time`` and ``location``."""
    return dataset(
        type(r).__name__,
        {"acceleration": (("time", "location"), np.asarray(r.acceleration_ms2), "m/s^2")},
        {"time": (np.asarray(r.time_s, dtype=float), "s"), "location": r.locations},
        {"model_name": r.model_name, "fs_hz": float(r.fs_hz)},
    )


_JSON_ATTR = "json:"
_COMPLEX_PART = "biodyn_complex_part"
#: attrs scipy's netCDF file and variable objects keep as their own attributes (an attr of
#: that name breaks the writer): written as ``biodyn_attr_NAME``, renamed back when read
_RESERVED = frozenset({"mode", "fp", "filename", "use_mmap", "version_byte", "maskandscale",
                       "dimensions", "variables", "data", "shape", "isrec", "typecode",
                       "itemsize"})  # fmt: skip
_ESCAPE = "biodyn_attr_"


def _attrs_out(attrs: dict[Any, Any]) -> dict[str, Any]:
    return {(_ESCAPE + k if k in _RESERVED else k): _netcdf_attr(v) for k, v in attrs.items()}


def _attrs_in(attrs: dict[Any, Any]) -> dict[str, Any]:
    n = len(_ESCAPE)
    return {(k[n:] if k.startswith(_ESCAPE) else k): _from_netcdf_attr(v) for k, v in attrs.items()}


def _netcdf_attr(v: Any) -> Any:
    """An attr value netCDF-3 holds as it is (text, a number, a numeric vector), else JSON."""
    if isinstance(v, str) and not v.startswith(_JSON_ATTR):
        return v
    if isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool | np.bool_):
        return v
    if isinstance(v, np.ndarray) and v.ndim == 1 and v.dtype.kind in "if" and v.size:
        return v
    return _JSON_ATTR + json.dumps(v, default=_jsonable)


def _from_netcdf_attr(v: Any) -> Any:
    if isinstance(v, str) and v.startswith(_JSON_ATTR):
        return json.loads(v[len(_JSON_ATTR) :])
    return v


def write_netcdf(ds: Any, path: str | Path) -> Path:
    """Write a result's Dataset as netCDF-3 (scipy's writer, no other package), atomically.

    netCDF-3 has no complex type: a complex variable ``T`` becomes ``T_real`` and ``T_imag``
    (attr ``biodyn_complex_part``); attrs it cannot hold (None, booleans, lists, mappings)
    are written as JSON text after ``json:``, and an attr named as one of scipy's own
    (``mode``...) as ``biodyn_attr_NAME``. :func:`read_netcdf` undoes all three, so
    ``read_netcdf(write_netcdf(ds, p))`` is ``ds`` (``ds.identical``). Other readers see two
    real variables per complex one.
    """
    require_xarray()
    out = ds.copy()
    for name in list(out.variables):
        var = out[name]
        if var.dtype.kind == "c":
            if name in out.coords:
                raise BiodynError(f"write_netcdf: complex coordinate {name!r} is not supported")
            for part in ("real", "imag"):
                v = getattr(var, part).copy()
                v.attrs = {**var.attrs, _COMPLEX_PART: part}
                out[f"{name}_{part}"] = v
            out = out.drop_vars(name)
    for name in out.variables:
        out[name].attrs = _attrs_out(out[name].attrs)
    out.attrs = _attrs_out(out.attrs)
    from biodyn.io.output import atomic_open

    p = Path(path)
    data = bytes(out.to_netcdf(engine="scipy"))
    with atomic_open(p, "wb", option="netCDF file") as fh:
        fh.write(data)
    return p


def read_netcdf(path: str | Path) -> Any:
    """Read a file of :func:`write_netcdf`: complex variables joined, JSON attrs decoded."""
    xr = require_xarray()
    p = Path(path)
    try:
        with xr.open_dataset(p, engine="scipy") as raw:
            ds = raw.load()
    except (OSError, ValueError, TypeError) as exc:
        raise BiodynError(f"cannot read netCDF file {p}: {exc}") from None
    for name in [str(n) for n in ds.data_vars]:
        if name.endswith("_real") and ds[name].attrs.get(_COMPLEX_PART) == "real":
            base = name[: -len("_real")]
            re_, im_ = ds[name], ds[f"{base}_imag"]
            joined = re_ + 1j * im_
            joined.attrs = {k: v for k, v in re_.attrs.items() if k != _COMPLEX_PART}
            ds = ds.drop_vars([name, f"{base}_imag"])
            ds[base] = joined
    for name in ds.variables:
        ds[name].attrs = _attrs_in(ds[name].attrs)
    ds.attrs = _attrs_in(ds.attrs)
    return ds


#: First characters of the line :func:`to_csv` writes the attrs on.
ATTRS_PREFIX = "# biodyn-attrs: "


def _jsonable(x: Any) -> Any:
    """numpy scalars and arrays as plain numbers and lists (for the attrs line)."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, tuple | set):
        return list(x)
    raise TypeError(f"attrs value of type {type(x).__name__} is not JSON-serialisable")


def to_csv(df: Any, path: str | Path) -> Path:
    """Write a result table as CSV with its ``attrs`` on a first comment line.

    The first line is ``# biodyn-attrs: {json}`` (NaN and infinities as JSON's ``NaN`` /
    ``Infinity``, which Python's json reads back); then the table as ``DataFrame.to_csv``
    writes it, missing values as ``NaN``, floats with 17 significant digits so that :func:`read_csv` gives back the same
    numbers. Tuples in the attrs come back as lists (every ``from_pandas`` accepts both).
    Other CSV readers see a comment line, then an ordinary table (pandas:
    ``pd.read_csv(path, skiprows=1)``).
    """
    p = Path(path)
    head = ATTRS_PREFIX + json.dumps(dict(df.attrs), default=_jsonable) + "\n"
    from biodyn.io.output import atomic_open

    with atomic_open(p, "w", newline="", option="result table") as fh:
        fh.write(head)
        df.to_csv(fh, index=False, float_format="%.17g", na_rep="NaN")
    return p


def read_csv(path: str | Path) -> Any:
    """Read a table written by :func:`to_csv`: the rows and ``df.attrs`` (exact floats).

    A CSV without the attrs line is read as a plain table (empty attrs).
    """
    pd = require_pandas()
    p = Path(path)
    try:
        with open(p, encoding="utf-8", newline="") as fh:
            first = fh.readline()
            attrs: dict[str, Any] = {}
            if first.startswith(ATTRS_PREFIX):
                try:
                    attrs = json.loads(first[len(ATTRS_PREFIX) :])
                except json.JSONDecodeError as exc:
                    raise BiodynError(f"{p}: the attrs line is not valid JSON ({exc})") from None
            else:
                fh.seek(0)
            # only "NaN" is missing: an empty string stays an empty string. pandas 3 parses
            # floats exactly by default (and deprecates float_precision); pandas 2 needs it
            exact = (
                {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
            )
            df = pd.read_csv(fh, keep_default_na=False, na_values=["NaN"], **exact)
    except OSError as exc:
        raise BiodynError(f"cannot read result table {p}: {exc.strerror or exc}") from None
    df.attrs.update(attrs)
    return df


def phase_difference(z: ArrayLike, ref: ArrayLike) -> NDArray[np.float64]:
    """``arg(z) - arg(ref)`` wrapped to (-pi, pi]: the one definition of a phase difference.

    Used by the reconstruction errors (eqs 6-7, 10-11: model against measured) and by every
    phase statistic of the Monte Carlo (a draw against the nominal response), so that a phase
    crossing -pi is never counted as a 2 pi jump. It lives in the core so that the figures
    (the Monte Carlo phase envelope) use it too; :mod:`biodyn.fitting.objective` re-exports it.
    """
    # arg(z conj(ref)) is arg z - arg ref already wrapped to [-pi, pi] (one complex product and
    # one angle instead of two angles and a modulo: a third of a Monte Carlo's time); only an
    # exact -pi (a negative real product with -0.0 imaginary part) is moved to +pi
    w = np.angle(np.asarray(z) * np.conj(np.asarray(ref)))
    w = np.asarray(w, dtype=float)
    edge = w == -np.pi
    if edge.any():
        w = np.where(edge, np.pi, w)
    return w


def html_table(caption: str, rows: list[tuple[str, str]]) -> str:
    """A two-column HTML table (label, text) with a caption: the ``_repr_html_`` of results."""
    body = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
        f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
        for k, v in rows
    )
    return f"<table><caption>{html.escape(caption)}</caption>{body}</table>"


def axes_or_new(ax: Any, figsize: tuple[float, float] = (7, 3.6)) -> Any:
    """The axis a result's ``plot(ax=...)`` draws on: ``ax``, or one of a new figure."""
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=figsize)
    return ax


class DataMixin:
    """Value equality (``r1 == r2``) and ``to_netcdf(path)`` (for a class with
    ``to_xarray()``): one definition for every result. A dataclass mixing it in is declared
    with ``eq=False``, so that the dataclass does not write its own ``__eq__``."""

    def __eq__(self, other: object) -> bool:
        """Value equality: same class and every field equal (arrays element by element)."""
        if type(other) is not type(self):
            return NotImplemented
        return results_equal(self, other)

    __hash__ = None  # type: ignore[assignment]  # equal by value, so not hashable (as ndarray)

    def to_netcdf(self, path: str | Path) -> Path:
        """Write :meth:`to_xarray` to a netCDF file (:func:`write_netcdf`: complex values as
        ``_real`` / ``_imag`` pairs); :func:`read_netcdf` reads it back. Needs xarray."""
        return write_netcdf(self.to_xarray(), path)  # type: ignore[attr-defined]


class ResultMixin(DataMixin):
    """Short repr, ``summary()`` (a str), ``_repr_html_``, value equality, netCDF."""

    def _summary_rows(self) -> list[tuple[str, str]]:  # pragma: no cover - overridden
        return []

    def _title(self) -> str:
        return type(self).__name__

    def summary(self) -> str:
        """A few lines of text: what the result holds (``to_dict()`` for the data)."""
        rows = self._summary_rows()
        width = max((len(k) for k, _ in rows), default=0)
        return "\n".join([self._title(), *(f"  {k:<{width}}  {v}" for k, v in rows)])

    def __repr__(self) -> str:
        rows = self._summary_rows()[:3]
        inner = ", ".join(f"{k}: {v}" for k, v in rows)
        return f"<{self._title()}: {inner}>" if inner else f"<{self._title()}>"

    def _repr_html_(self) -> str:
        return html_table(self._title(), self._summary_rows())


def _fields(obj: Any) -> dict[str, Any]:
    import dataclasses

    if dataclasses.is_dataclass(obj):
        return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    return dict(vars(obj))  # a table read back (its _df, _dict) is what it holds


def _values_equal(a: Any, b: Any) -> bool:
    import dataclasses

    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a_, b_ = np.asarray(a), np.asarray(b)
        if a_.shape != b_.shape:
            return False
        if a_.dtype.kind in "fc" or b_.dtype.kind in "fc":
            return bool(np.array_equal(a_, b_, equal_nan=True))
        return bool(np.array_equal(a_, b_))
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return len(a) == len(b) and all(_values_equal(x, y) for x, y in zip(a, b, strict=True))
    a_df, b_df = type(a).__name__ == "DataFrame", type(b).__name__ == "DataFrame"
    if a_df or b_df:  # a table against anything else (None...) is unequal, not an error
        return a_df and b_df and bool(a.equals(b)) and _values_equal(dict(a.attrs), dict(b.attrs))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_values_equal(a[k], b[k]) for k in a)
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return True
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        # a part of a result (its errors, a CovTable, a gait schedule): field by field
        return type(a) is type(b) and results_equal(a, b)
    return bool(a == b)


def results_equal(a: Any, b: Any) -> bool:
    """Whether two results hold the same values (``r1 == r2``): every field, arrays exactly
    (NaN equal to NaN). For a tolerance compare the arrays: ``np.allclose(r1.x, r2.x)``."""
    if type(a) is not type(b):
        return False
    fa, fb = _fields(a), _fields(b)
    return fa.keys() == fb.keys() and all(_values_equal(fa[k], fb[k]) for k in fa)


class BatchMixin:
    """``len`` and indexing over the leading parameter-set axis of a batched result.

    A batch knows the names of its sets (``r.set_names``: the names given to the function,
    ``"alpha"``, a file's stem, a ``Parameters``' ``set_name``, or ``"0"``, ``"1"``... for
    rows of a plain array) and is indexed by position or by name: ``r[0]``, ``r["alpha"]``,
    ``r[["alpha", "beta"]]``, ``r.sel(set="alpha")`` (xarray's spelling); ``r.items()`` gives
    ``(name, one-set result)`` pairs, the loop of every comparison.
    """

    def _batch_names(self) -> tuple[str, ...]:
        names = tuple(getattr(self, "set_names", ()) or ())
        n = self._n_sets()
        if n is not None and len(names) != n:
            return tuple(str(i) for i in range(n))
        return names

    def _position(self, name: str) -> int:
        names = self._batch_names()
        if name not in names:
            shown = ", ".join(names[:20]) + (" ..." if len(names) > 20 else "")
            raise BiodynError(f"no parameter set named {name!r} in this batch; known: {shown}")
        return names.index(name)

    def sel(self, set: Any = None) -> Any:
        """One set (a name or a position) or several (a list): ``r.sel(set="alpha")``."""
        if set is None:
            raise BiodynError("sel needs set=NAME (or a list of names)")
        return self[set]

    def items(self) -> list[tuple[str, Any]]:
        """``(set name, one-set result)`` for every set of the batch, in order."""
        return [(name, self[i]) for i, name in enumerate(self._batch_names())]

    def _n_sets(self) -> int | None:  # pragma: no cover - overridden
        """Number of sets, or None for a single-set result."""
        return None

    def _take(self, index: Any) -> Any:  # pragma: no cover - overridden
        raise NotImplementedError

    def __bool__(self) -> bool:
        return True

    def __len__(self) -> int:
        n = self._n_sets()
        if n is None:
            raise TypeError(f"{type(self).__name__} of one parameter set has no len()")
        return n

    def __getitem__(self, index: Any) -> Any:
        n = self._n_sets()
        if n is None:
            raise BiodynError(
                f"{type(self).__name__} holds one parameter set; there is no batch to index"
            )
        if isinstance(index, str):
            index = self._position(index)
        elif isinstance(index, list | tuple):
            pos = [self._position(i) if isinstance(i, str) else int(i) for i in index]
            for i in pos:
                if not -n <= i < n:
                    raise IndexError(f"set {i} out of range for a batch of {n}")
            return self._take(np.asarray(pos, dtype=int))
        if isinstance(index, int | slice) or hasattr(index, "__index__"):
            if not isinstance(index, slice):
                i = int(index)
                if not -n <= i < n:
                    raise IndexError(f"set {i} out of range for a batch of {n}")
            return self._take(index)
        raise TypeError(
            f"index a batch with an int, a slice, a set name or a list; got {type(index).__name__}"
        )

    def _taken_names(self, index: Any) -> tuple[tuple[str, ...], str]:
        """Set names of ``self._take(index)`` (a batch) and the label of a single set."""
        names = self._batch_names()
        if isinstance(index, slice):
            return names[index], ""
        if isinstance(index, np.ndarray):
            return tuple(names[int(i)] for i in index), ""
        return (), names[int(index)] if names else ""
