"""Named parameters of a model, kept apart from the model and mapped to one float vector.

A :class:`ParameterSpec` says what a parameter is (unit, bounds, whether a fit may vary it); a
:class:`ParameterSet` gives values with the source of each. Solvers see only float arrays of
shape ``(n_params,)`` or ``(n_sets, n_params)`` in the order of ``Model.parameter_names``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn._validation import check_real
from biodyn.errors import ParameterError

__all__ = [
    "ParameterSet",
    "ParameterSpec",
    "Parameters",
    "ParametersFilledWarning",
    "as_parameter_array",
    "read_parameters",
    "resolve_parameter_sets",
    "stack_parameters",
    "write_parameters",
]


@dataclass(frozen=True)
class ParameterSpec:
    """What one parameter is.

    Parameters
    ----------
    name : str
        Parameter name (``k_a``, ``c_h``...).
    unit : str
        Unit, for tables and plots.
    lower, upper : float
        Bounds searched by identification (both > 0; searched in log space).
    vary : bool
        Whether identification varies it by default (False: held at its value).
    description : str
        What it is, anatomically.
    """

    name: str
    unit: str
    lower: float
    upper: float
    vary: bool = True
    description: str = ""


@dataclass(frozen=True)
class ParameterSet:
    """A named set of values with the source of each value.

    ``sources`` maps a parameter name to where its value comes from (paper, cited literature,
    our own fit or tuning, synthetic); ``source`` is the default for names not listed.
    """

    name: str
    values: Mapping[str, float]
    source: str = ""
    sources: Mapping[str, str] = field(default_factory=dict)
    description: str = ""

    def source_of(self, name: str) -> str:
        """Where the value of ``name`` comes from."""
        return self.sources.get(name, self.source)


def as_parameter_array(
    params: ArrayLike, names: Sequence[str], *, allow_batch: bool = True
) -> NDArray[np.float64]:
    """Validate a parameter vector or batch against the names it must match.

    Parameters
    ----------
    params : array_like
        Shape ``(n_params,)`` or, if ``allow_batch``, ``(n_sets, n_params)``.
    names : sequence of str
        Parameter names, in order.
    allow_batch : bool
        Accept a 2-D batch.

    Returns
    -------
    ndarray
        The parameters as float, same shape.

    Raises
    ------
    ParameterError
        Wrong shape, NaN or infinite values, or non-positive values.
    """
    if isinstance(params, Parameters) and tuple(params.names) != tuple(names):
        raise ParameterError(
            f"these parameters are for {params.model_name or 'another model'} "
            f"({len(params.names)} names); this model needs {', '.join(names)}"
        )
    if isinstance(params, Mapping):
        raise ParameterError(
            "params must be an array in the order of model.parameter_names; "
            "use model.parameter_vector(mapping) to convert a mapping"
        )
    raw = np.asarray(params)
    if np.iscomplexobj(raw):
        raise ParameterError("params are complex; give real, positive numbers")
    try:
        p = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"params must be numbers; got {raw.dtype} values") from None
    n = len(names)
    if p.ndim == 1:
        if p.shape[0] != n:
            raise ParameterError(
                f"params has {p.shape[0]} entries; expected {n} ({', '.join(names)})"
            )
    elif p.ndim == 2 and allow_batch:
        if p.shape[1] != n:
            raise ParameterError(
                f"params has {p.shape[1]} columns; expected {n} ({', '.join(names)})"
            )
    else:
        shape = "(n_params,) or (n_sets, n_params)" if allow_batch else "(n_params,)"
        raise ParameterError(f"params must have shape {shape}; got {p.shape}")
    bad = ~np.isfinite(p)
    if np.any(bad):
        j = int(np.nonzero(bad.reshape(-1, n).any(axis=0))[0][0])
        raise ParameterError(
            f"parameter {names[j]} is NaN or infinite{_batch_rows(bad)}; give a finite "
            "positive value"
        )
    nonpos = p <= 0
    if np.any(nonpos):
        j = int(np.nonzero(nonpos.reshape(-1, n).any(axis=0))[0][0])
        value = p.reshape(-1, n)[:, j].min()
        raise ParameterError(
            f"parameter {names[j]} must be positive{_batch_rows(nonpos)}; got {value:g} "
            "(stiffness, damping and ratios of a passive model are > 0)"
        )
    return p


def _batch_rows(bad: NDArray[np.bool_]) -> str:
    """`` in rows 3, 17 of the batch`` for a 2-D mask (first ten rows named), else ``""``."""
    if bad.ndim != 2:
        return ""
    rows = np.nonzero(bad.any(axis=1))[0]
    shown = ", ".join(str(int(r)) for r in rows[:10])
    more = f" and {rows.size - 10} more" if rows.size > 10 else ""
    return f" in row{'s' if rows.size > 1 else ''} {shown}{more} (0-based) of the batch"


# ---------------------------------------------------------------------------- Parameters
class ParametersFilledWarning(UserWarning):
    """A partial parameter file was completed from a named base set (names listed)."""


#: the few ndarray attributes ``dir(p)`` lists with the named-set surface
_ARRAY_SURFACE = ("shape", "ndim", "size", "dtype", "copy", "tolist")


class _ParametersType(type):
    """Metaclass of :class:`Parameters`: ``dir(Parameters)``, and so ``help(Parameters)``
    (pydoc lists what ``dir`` of the class gives), show the named-set surface only, not the
    hundred-odd methods ``np.ndarray`` brings. They are all still there (``p.shape``,
    ``p.copy()``...; ``help(np.ndarray)`` documents them)."""

    def __dir__(cls) -> list[str]:
        own: set[str] = set()
        for klass in cls.__mro__:
            if klass is np.ndarray:
                break
            own |= {n for n in vars(klass) if not n.startswith("_") or n in _DUNDERS}
        return sorted(own)


#: special methods of Parameters worth a line in help() (the rest are ndarray's)
_DUNDERS = frozenset({"__getitem__", "__setitem__", "__new__"})


class Parameters(np.ndarray, metaclass=_ParametersType):
    """Named parameter values with units, bounds, ``vary`` and sources, usable as an array.

    In the spirit of lmfit's ``Parameters`` without depending on it: ``p["k_e"]`` is a value by
    name, ``p.replace(k_e=2e4)`` a copy with new values (the source of each changed value
    becomes ``"user"`` unless given), ``dict(p)`` a plain name -> value mapping. It is also a
    1-D float array in ``parameter_names`` order, so it goes wherever a parameter
    vector goes (``np.asarray(p)``, ``p * 1.1``, ``np.stack([p, q])`` give plain arrays, and a
    batch of shape ``(n_sets, n_params)`` runs at full speed). Integer and slice indexing are
    those of the array. Every call of ``model.parameters`` gives a fresh object, so writing
    into it (``p[3] = ...``, as into the plain vectors of earlier versions) changes nothing
    else; use :meth:`replace` to keep the sources right.

    Build one with :meth:`biodyn.model.Model.parameters` or :meth:`Parameters.from_values`.

    ``help(Parameters)`` and ``dir(p)`` list this named-set surface (and ``dir(p)`` the array
    attributes ``shape``, ``ndim``, ``size``, ``dtype``, ``copy``, ``tolist``); every other
    ndarray method still works and is documented by ``help(np.ndarray)``.

    Attributes
    ----------
    names, units : tuple of str
        In ``parameter_names`` order.
    lower, upper : ndarray
        Bounds of each value (the model file's).
    vary : ndarray of bool
        Whether a fit varies the value.
    sources : tuple of str
        Where each value comes from (the paper's table, ``"user"``, ``"fit of FILE"``...).
    set_name, model_name : str
        The set's name (``"alpha"``; an edit is ``"alpha*"``) and the model's.
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    vary: NDArray[np.bool_]
    sources: tuple[str, ...]
    set_name: str
    model_name: str

    def __new__(
        cls,
        values: ArrayLike,
        *,
        specs: Sequence[ParameterSpec],
        sources: Sequence[str] | None = None,
        set_name: str = "",
        model_name: str = "",
    ) -> Parameters:
        """Values in the order of ``specs`` (validated: finite and positive)."""
        names = tuple(s.name for s in specs)
        arr = as_parameter_array(np.asarray(values, dtype=float), names, allow_batch=False)
        obj = np.array(arr, dtype=float).view(cls)
        obj.names = names
        obj.units = tuple(s.unit for s in specs)
        obj.lower = np.array([s.lower for s in specs], dtype=float)
        obj.upper = np.array([s.upper for s in specs], dtype=float)
        obj.vary = np.array([s.vary for s in specs], dtype=bool)
        src = tuple(sources) if sources is not None else ("",) * len(names)
        if len(src) != len(names):
            raise ParameterError(f"{len(src)} sources for {len(names)} parameters")
        obj.sources = src
        obj.set_name = set_name
        obj.model_name = model_name
        obj._specs = tuple(specs)
        return obj

    def __array_finalize__(self, obj: Any) -> None:
        if obj is None:
            return
        for attr in ("names", "units", "lower", "upper", "vary", "sources", "set_name"):
            setattr(self, attr, getattr(obj, attr, None))
        self.model_name = getattr(obj, "model_name", "")
        self._specs = getattr(obj, "_specs", ())

    # numpy operations give plain arrays: a product or a stack is no longer a named set
    def __array_ufunc__(self, ufunc: Any, method: str, *inputs: Any, **kwargs: Any) -> Any:
        args = [np.asarray(x) if isinstance(x, Parameters) else x for x in inputs]
        if "out" in kwargs:
            kwargs["out"] = tuple(
                np.asarray(x) if isinstance(x, Parameters) else x for x in kwargs["out"]
            )
        return getattr(ufunc, method)(*args, **kwargs)

    def __array_function__(self, func: Any, types: Any, args: Any, kwargs: Any) -> Any:
        def plain(x: Any) -> Any:
            if isinstance(x, Parameters):
                return np.asarray(x)
            if isinstance(x, list | tuple):
                return type(x)(plain(y) for y in x)
            return x

        return func(*plain(args), **{k: plain(v) for k, v in kwargs.items()})

    def __reduce__(self) -> Any:
        return (_rebuild_parameters, (np.asarray(self).copy(), self._specs, self.sources,
                                      self.set_name, self.model_name))  # fmt: skip

    @classmethod
    def from_values(
        cls,
        specs: Sequence[ParameterSpec],
        values: Mapping[str, float],
        *,
        sources: Mapping[str, str] | None = None,
        default_source: str = "",
        set_name: str = "",
        model_name: str = "",
    ) -> Parameters:
        """From a complete mapping name -> value (unknown or missing names raise)."""
        names = [s.name for s in specs]
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise ParameterError(f"unknown parameter {unknown[0]!r}; known: {', '.join(names)}")
        missing = [n for n in names if n not in values]
        if missing:
            raise ParameterError(f"no value for parameter(s) {', '.join(missing)}")
        src = sources or {}
        return cls(
            [float(values[n]) for n in names],
            specs=specs,
            sources=[src.get(n, default_source) for n in names],
            set_name=set_name,
            model_name=model_name,
        )

    # ------------------------------------------------------------------ by name
    def _index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise ParameterError(
                f"unknown parameter {name!r}; known: {', '.join(self.names)}"
            ) from None

    def __getitem__(self, key: Any) -> Any:
        """``p["k_e"]``: a value by name (a float); ``p[0]``, ``p[1:3]``: the array's."""
        if isinstance(key, str):
            return float(np.asarray(self)[self._index(key)])
        return np.asarray(self)[key]

    def __setitem__(self, key: Any, value: Any) -> None:
        """By name: refused (Parameters are immutable by name; :meth:`replace` gives a copy
        with the source right). By position (``p[3] = ...``): this copy's array only."""
        if isinstance(key, str):
            raise ParameterError(
                f"Parameters are immutable by name; use p = p.replace({key}={value!r})"
                " (a copy whose source for the changed value says who changed it)"
            )
        super().__setitem__(key, value)

    #: what ``dir(p)`` shows: the named-set surface, then the few array attributes it is used by
    _DIR = (
        "names", "units", "lower", "upper", "vary", "sources", "set_name", "model_name",
        "specs", "keys", "values_dict", "items", "source_of", "unit_of", "replace",
        "to_lmfit", "from_lmfit",
        "from_values", "to_pandas", "from_pandas", *_ARRAY_SURFACE,
    )  # fmt: skip

    def __dir__(self) -> list[str]:
        """The named-set surface, not every ndarray method (``dir(np.ndarray)`` has them)."""
        return sorted(self._DIR)

    def keys(self) -> tuple[str, ...]:
        """Parameter names (so that ``dict(p)`` maps names to values)."""
        return self.names

    def values_dict(self) -> dict[str, float]:
        """Plain ``{name: value}``."""
        return {n: float(v) for n, v in zip(self.names, np.asarray(self), strict=True)}

    def items(self) -> list[tuple[str, float]]:
        """``(name, value)`` pairs in order."""
        return list(self.values_dict().items())

    def source_of(self, name: str) -> str:
        """Where the value of ``name`` comes from."""
        return self.sources[self._index(name)]

    def unit_of(self, name: str) -> str:
        """Unit of ``name``."""
        return self.units[self._index(name)]

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def replace(self, _source: str = "user", **values: float) -> Parameters:
        """A copy with some values changed by name (``p.replace(k_e=2e4)``).

        The changed values get the source ``_source`` (default ``"user"``); the set name gets
        a ``*`` to show it is no longer the shipped set.
        """
        vec = np.array(self, dtype=float)
        src = list(self.sources)
        for name, v in values.items():
            i = self._index(name)
            vec[i] = check_real(name, v)  # "x", None, NaN, complex: one ParameterError line
            src[i] = _source
        label = self.set_name if not values or self.set_name.endswith("*") else f"{self.set_name}*"
        return Parameters(
            vec, specs=self._specs, sources=src, set_name=label, model_name=self.model_name
        )

    def to_lmfit(self) -> Any:
        """An ``lmfit.Parameters``: each value with its bounds (``min``/``max``) and ``vary``;
        the source goes to ``user_data``. Needs ``pip install 'biodyn[lmfit]'``."""
        try:
            import lmfit
        except ImportError:
            raise ParameterError("to_lmfit needs lmfit: pip install 'biodyn[lmfit]'") from None
        out = lmfit.Parameters()
        for n, v, lo, hi, va, src in zip(self.names, np.asarray(self), self.lower, self.upper,
                                         self.vary, self.sources, strict=True):  # fmt: skip
            out.add(n, value=float(v), min=float(lo), max=float(hi), vary=bool(va))
            out[n].user_data = {"source": src}
        return out

    def from_lmfit(self, lm: Any, _source: str = "lmfit") -> Parameters:
        """A copy with the values of an ``lmfit.Parameters`` (or a fit's ``result.params``):
        every name of this set must be there; changed values get the source ``_source``."""
        missing = [n for n in self.names if n not in lm]
        if missing:
            raise ParameterError(f"the lmfit parameters have no {', '.join(missing)}")
        changed = {n: float(lm[n].value) for n in self.names if lm[n].value != self[n]}
        return self.replace(_source, **changed)

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        """The specs (name, unit, bounds, vary, description) in order."""
        return self._specs

    # ------------------------------------------------------------------ display
    def _rows(self) -> list[tuple[str, str, str, str, str, str]]:
        return [
            (n, f"{v:.6g}", u, f"[{lo:g}, {hi:g}]", "yes" if va else "no", s)
            for n, v, u, lo, hi, va, s in zip(
                self.names, np.asarray(self), self.units, self.lower, self.upper, self.vary,
                self.sources, strict=True,
            )
        ]  # fmt: skip

    def __repr__(self) -> str:
        head = f"Parameters({self.model_name} {self.set_name!r}, {len(self.names)} values)"
        rows = self._rows()
        w = [max(len(r[i]) for r in rows) for i in range(5)] if rows else [0] * 5
        lines = [head]
        for r in rows:
            src = r[5] if len(r[5]) <= 50 else r[5][:47] + "..."
            lines.append(
                f"  {r[0]:<{w[0]}}  {r[1]:>{w[1]}} {r[2]:<{w[2]}}  {r[3]:<{w[3]}}  "
                f"vary={r[4]:<3}  {src}".rstrip()
            )
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.__repr__()

    def _repr_html_(self) -> str:
        import html

        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
            for r in self._rows()
        )
        return (
            f"<table><caption>{html.escape(self.model_name)} parameters "
            f"{html.escape(self.set_name)}</caption><thead><tr><th>name</th><th>value</th>"
            "<th>unit</th><th>bounds</th><th>vary</th><th>source</th></tr></thead>"
            f"<tbody>{body}</tbody></table>"
        )

    def to_pandas(self) -> Any:
        """One row per parameter: name, value, unit, lower, upper, vary, source, description.

        ``df.attrs`` keeps ``set_name`` and ``model_name``; :meth:`from_pandas` inverts it.
        """
        from biodyn.results import require_pandas

        pd = require_pandas()
        df = pd.DataFrame(
            {
                "name": list(self.names),
                "value": np.asarray(self, dtype=float),
                "unit": list(self.units),
                "lower": self.lower,
                "upper": self.upper,
                "vary": self.vary,
                "source": list(self.sources),
                "description": [s.description for s in self._specs]
                if len(self._specs) == len(self.names)
                else [""] * len(self.names),
            }
        )
        df.attrs.update({"set_name": self.set_name, "model_name": self.model_name})
        return df

    @classmethod
    def from_pandas(cls, df: Any, model: Any = None) -> Parameters:
        """The inverse of :meth:`to_pandas` (values, units, bounds, ``vary``, sources; the set
        and model names from ``df.attrs`` when present).

        With ``model``, the specs are the model's (the table's names must be its
        ``parameter_names``, in order); without, they are rebuilt from the table's columns.
        """
        need = [c for c in ("name", "value") if c not in df]
        if need:
            raise ParameterError(
                f"a parameter table needs the columns name and value (missing {', '.join(need)})"
            )
        names = [str(n) for n in df["name"]]
        n = len(names)

        def column(key: str, default: Any) -> list[Any]:
            return list(df[key]) if key in df else [default] * n

        if model is not None:
            if tuple(names) != tuple(model.parameter_names):
                raise ParameterError(
                    f"the table's parameters ({', '.join(names)}) are not those of model "
                    f"{model.name} ({', '.join(model.parameter_names)})"
                )
            specs: Sequence[ParameterSpec] = model.parameter_specs
        else:
            specs = [
                ParameterSpec(nm, str(u), float(lo), float(hi), bool(v), str(d))
                for nm, u, lo, hi, v, d in zip(
                    names, column("unit", ""), column("lower", 0.0),
                    column("upper", np.inf), column("vary", True), column("description", ""),
                    strict=True,
                )
            ]  # fmt: skip
        a = dict(df.attrs)
        return cls(
            np.asarray(df["value"], dtype=float),
            specs=specs,
            sources=[str(x) for x in column("source", "")],
            set_name=str(a.get("set_name", "")),
            model_name=str(a.get("model_name", getattr(model, "name", ""))),
        )


def _rebuild_parameters(values: Any, specs: Any, sources: Any, set_name: str, model: str) -> Any:
    return Parameters(values, specs=specs, sources=sources, set_name=set_name, model_name=model)


def stack_parameters(sets: Sequence[ArrayLike]) -> NDArray[np.float64]:
    """A batch ``(n_sets, n_params)`` from parameter sets (names must agree)."""
    names = {tuple(s.names) for s in sets if isinstance(s, Parameters)}
    if len(names) > 1:
        raise ParameterError("parameter sets of different models cannot be stacked")
    return np.stack([np.asarray(s, dtype=float) for s in sets])


# ---------------------------------------------------------------------------- named sets
def _is_named_set(x: Any) -> bool:
    return isinstance(x, str | os.PathLike | Parameters)


def fill_from_model(model: Any, p: Parameters) -> Parameters:
    """``p`` on ``model``: as is when its names are the model's; when they are a part of them
    (fas7's set on fas7 with a mat), the missing values (the layer's) from the model's default
    set, which holds the values its layer was built with."""
    names = tuple(model.parameter_names)
    if tuple(p.names) == names:
        return p
    missing = [n for n in names if n not in p.names]
    if not set(p.names) <= set(names) or not missing or model.default_set is None:
        raise ParameterError(
            f"these parameters are for {p.model_name or 'another model'} "
            f"({', '.join(p.names)}); model {model.name} needs {', '.join(names)}"
        )
    base = model.parameters()
    values = {**base.values_dict(), **p.values_dict()}
    sources = dict(zip(base.names, base.sources, strict=True))
    sources.update(zip(p.names, p.sources, strict=True))
    return Parameters.from_values(
        model.parameter_specs, values, sources=sources, set_name=p.set_name, model_name=model.name
    )


def _one_set(model: Any, x: Any, position: int) -> tuple[NDArray[np.float64], str]:
    """One set given by a name, a file, a ``Parameters`` or a vector, and its name."""
    if x is None or isinstance(x, str | os.PathLike):
        p = model.parameters(x)
        if isinstance(x, os.PathLike) or (
            isinstance(x, str) and x not in model.parameter_set_names
        ):
            return np.asarray(p, dtype=float), Path(x).stem
        return np.asarray(p, dtype=float), p.set_name
    if isinstance(x, Parameters):
        filled = fill_from_model(model, x)  # written into since it was built: check again
        arr = as_parameter_array(np.asarray(filled), model.parameter_names, allow_batch=False)
        return arr, x.set_name or str(position)
    return as_parameter_array(x, model.parameter_names, allow_batch=False), str(position)


def _unique(names: list[str]) -> tuple[str, ...]:
    """Names made unique by a `` (2)``, `` (3)``... suffix on repeats."""
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n} ({seen[n]})")
    return tuple(out)


def resolve_parameter_sets(model: Any, params: Any) -> tuple[NDArray[np.float64], tuple[str, ...]]:
    """The parameter array and the set names of whatever is given as ``params``.

    One set (array ``(n_params,)``, one name): None (the default set), a set name, a
    parameter file, a :class:`Parameters` (the base model's on a model with a layer: the
    layer's values filled in, see :func:`fill_from_model`) or a vector (name ``""``).
    A batch (array ``(n_sets, n_params)``, ``n_sets`` names): a list or tuple of any of
    these (``["alpha", "beta", p_edited, "mine.toml"]``), a mapping ``{name: set}``, or a
    2-D array (names ``"0"``, ``"1"``...). Repeated names get a `` (2)`` suffix.
    """
    if params is None or _is_named_set(params):
        p, name = _one_set(model, params, 0)
        if isinstance(params, Parameters) and not params.set_name:
            name = ""
        return p, (name,)
    if (
        isinstance(params, Mapping)
        and params
        and not all(isinstance(v, int | float | np.number) for v in params.values())
    ):
        rows = [_one_set(model, v, i)[0] for i, v in enumerate(params.values())]
        return np.stack(rows), _unique([str(k) for k in params])
    if isinstance(params, list | tuple) and any(_is_named_set(x) for x in params):
        pairs = [_one_set(model, x, i) for i, x in enumerate(params)]
        return np.stack([a for a, _ in pairs]), _unique([n for _, n in pairs])
    arr = as_parameter_array(params, model.parameter_names)
    if arr.ndim == 1:
        return arr, ("",)
    return arr, tuple(str(i) for i in range(arr.shape[0]))


# ---------------------------------------------------------------------------- files
def read_parameters(
    path: str | Any, model: Any, *, base: str | ArrayLike | None = None
) -> Parameters:
    """Read a parameter file (TOML: ``model``, ``source``, ``[values]``, optional ``[sources]``).

    A file may name the set its missing values come from with a top-level ``base = "alpha"``.

    Parameters
    ----------
    path : str or Path
    model : Model
        The model the values are for (its name must match the file's ``model``, up to layers).
    base : str or array_like, optional
        A parameter set name (or vector) to complete a partial file from (overrides the
        file's ``base``). Without either, a partial file is an error; with one, the filled
        names are listed in a :class:`ParametersFilledWarning`.

    Raises
    ------
    ModelFileError
        Unreadable or invalid file, wrong model, unknown names, a partial file without base.
    """
    import warnings
    from pathlib import Path

    from biodyn.errors import ModelFileError
    from biodyn.model.schema import read_toml, validate_parameter_dict

    p = Path(path)
    data = read_toml(p, "parameter file")  # unreadable, binary, non-UTF-8, bad TOML: one line
    try:
        validate_parameter_dict(data)
    except ModelFileError as exc:
        raise ModelFileError(f"parameter file {p}: {exc}") from None
    if not isinstance(data.get("values"), dict):
        raise ModelFileError(f"parameter file {p} has no [values] table")
    if "model" in data and data["model"] not in (model.name, model.name.split("+")[0]):
        raise ModelFileError(
            f"parameter file {p} is for model {data['model']!r}, not {model.name!r}"
        )
    values: dict[str, float] = {}
    for k, v in data["values"].items():
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ModelFileError(f"{p}: values.{k} must be a number; got {v!r}")
        values[k] = float(v)
    unknown = sorted(set(values) - set(model.parameter_names))
    if unknown:
        raise ModelFileError(
            f"parameter file {p}: unknown parameter {unknown[0]!r} for model {model.name}; "
            f"known: {', '.join(model.parameter_names)}"
        )
    try:  # the given values first: NaN, infinite or non-positive
        as_parameter_array(np.array(list(values.values())), list(values), allow_batch=False)
    except ParameterError as exc:
        raise ModelFileError(f"parameter file {p}: {exc}") from None
    source = str(data.get("source", f"parameter file {p.name}"))
    per = data.get("sources", {})
    per = per if isinstance(per, dict) else {}
    missing = [n for n in model.parameter_names if n not in values]
    srcs = {n: str(per.get(n, source)) for n in values}
    if base is None and "base" in data:  # the file itself asks to be completed
        if not isinstance(data["base"], str):
            raise ModelFileError(f"{p}: base must be the name of a parameter set")
        base = data["base"]
    if missing:
        if base is None:
            raise ModelFileError(
                f"parameter file {p} has no value for {', '.join(missing)}; complete the file, "
                "or name the set to fill them from: base = 'alpha' in the file, or "
                "read_parameters(path, model, base='alpha')"
            )
        base_vec = model.parameters(base) if isinstance(base, str) else np.asarray(base)
        label = base if isinstance(base, str) else "the given base vector"
        for n in missing:
            values[n] = float(np.asarray(base_vec)[model.parameter_names.index(n)])
            srcs[n] = f"filled from {label}"
        warnings.warn(
            f"parameter file {p}: {', '.join(missing)} filled from {label}",
            ParametersFilledWarning,
            stacklevel=2,
        )
    try:
        return Parameters.from_values(
            model.parameter_specs, values, sources=srcs, set_name=p.stem, model_name=model.name
        )
    except ParameterError as exc:
        raise ModelFileError(f"parameter file {p}: {exc}") from None


def write_parameters(
    path: str | Any,
    params: ArrayLike,
    *,
    model_name: str,
    names: Sequence[str],
    source: str,
    sources: Sequence[str] | None = None,
    extra: Mapping[str, Any] | None = None,
) -> None:
    """Write a parameter file with a real TOML writer (tomli-w), atomically.

    Any text is allowed in ``source``, ``sources`` and string ``extra`` values (multi-line,
    quotes, backslashes, non-ASCII): the writer escapes it and :func:`read_parameters` reads it
    back unchanged (tested with arbitrary text).
    """
    from pathlib import Path

    import tomli_w

    vec = np.asarray(params, dtype=float)
    if vec.shape != (len(names),):
        raise ParameterError(f"params has shape {vec.shape}; expected ({len(names)},)")
    doc: dict[str, Any] = {"model": model_name, "source": source}
    if extra:
        doc["info"] = {k: (float(v) if isinstance(v, np.floating) else v) for k, v in extra.items()}
    doc["values"] = {n: float(v) for n, v in zip(names, vec, strict=True)}
    if sources is not None:
        doc["sources"] = {n: str(s) for n, s in zip(names, sources, strict=True) if s}
    from biodyn.io.output import atomic_write

    atomic_write(Path(path), tomli_w.dumps(doc), option="parameter file")
