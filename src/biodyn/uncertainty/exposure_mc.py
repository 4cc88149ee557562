"""Exposure with uncertainty: the distribution of A(8) and VDV at each foot location.

The parameter sets are drawn by the Monte Carlo engine (:func:`biodyn.uncertainty.mc_draws.
draw_parameters`: relative normal draws of the varied parameters about the nominal set, as
``biodyn montecarlo``), or from a fit's covariance (``fit=``: a :class:`biodyn.fitting.FitResult`,
the ``biodyn fit --json`` dictionary or its file; :func:`fit_draws`): ``log10`` of the parameters
the fit determines (finite standard error, not at a bound, ``determined``) multivariate normal with the fit's
covariance of ``log10``, i.e. log-normal, as the fit's intervals ``p 10^(+-1.96 se)`` are; the
other parameters held at their fitted values. For every draw:

- ``a_w`` (hence ``A(8) = a_w sqrt(T_e / 8 h)``) comes from Parseval's theorem on the record's
  spectrum with the draw's exact transmissibility (:func:`biodyn.vibration.layer_design.
  weighted_rms_spectral`: all draws in batched frequency responses, the record's power binned once);
- the VDV, a fourth-power measure that no spectrum gives, from the streamed time response of the
  draws (:func:`biodyn.vibration.exposure_stream.vdv_draws`, the causal weighting filter: the
  record read once for all draws, the compiled recursion batched over them).

Reported per location: the median and the 5-95 % range of A(8) and of the day's VDV, and the
fraction of draws above the Directive's whole-body action and limit values (vertical axis only).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import BiodynError
from biodyn.io.acceleration import AccelerationRecord
from biodyn.model import Model
from biodyn.uncertainty.mc_draws import draw_parameters
from biodyn.vibration.directive import WHOLE_BODY
from biodyn.vibration.exposure_stream import vdv_draws
from biodyn.vibration.layer_design import weighted_rms_spectral

__all__ = ["A8_ROUTE", "VDV_ROUTE", "FitCovariance", "exposure_uncertainty", "fit_draws"]

FloatArray = NDArray[np.float64]

#: how the draws' A(8) is computed, said in the result (``"a8_route"``) next to ``exposure()``'s
A8_ROUTE = (
    "Parseval: the record taken as one period of a periodic vibration (exposure() starts the "
    "foot at rest; on a short record the two differ by the start-up transient, see "
    "docs/exposure.md; nominal_a8_ms2 is the nominal set by this route)"
)
#: how the draws' VDV is computed (``"vdv_route"``): not exposure()'s default FFT weighting
VDV_ROUTE = (
    "the causal weighting filter from rest, as exposure(method='filter') (equal to it at zero "
    "spread; exposure()'s default method='fft' weights the record as periodic)"
)


class FitCovariance:
    """A fit's nominal parameters and the covariance of ``log10`` of those it determines.

    ``values``: every fitted parameter by name; ``names``: the parameters drawn (free, with a
    finite standard error, not at a bound and ``determined`` by the data, as the fit reports it),
    in the fit's order; ``cov_log10``: their covariance of ``log10`` (correlation x se x se, the
    block of the drawn ones); ``held``: free parameters held at their fitted value (a parameter
    the data do not determine can have a standard error of many decades: drawing it would give
    sets 10^30 times the fitted value, not an uncertainty).
    """

    def __init__(self, model_name: str, values: dict[str, float], names: tuple[str, ...],
                 cov_log10: FloatArray, held: tuple[str, ...], source: str = "") -> None:  # fmt: skip
        self.model_name, self.values, self.names = model_name, values, names
        self.cov_log10, self.held, self.source = cov_log10, held, source

    @classmethod
    def of(cls, fit: Any) -> FitCovariance:
        """From a FitResult, the ``biodyn fit --json`` dictionary, or the path of that JSON."""
        if isinstance(fit, FitCovariance):
            return fit
        source = ""
        if isinstance(fit, str | Path):
            source = str(fit)
            try:
                fit = json.loads(Path(fit).read_text(encoding="utf-8"))
            except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
                raise BiodynError(
                    f"fit file {source}: cannot read the JSON of biodyn fit ({e})"
                ) from None
        if not isinstance(fit, dict) and hasattr(fit, "to_dict"):
            fit = fit.to_dict()
        if not isinstance(fit, dict) or not {"parameters", "uncertainty", "correlation"} <= set(
            fit
        ):
            raise BiodynError(
                f"fit {source or type(fit).__name__}: expected the output of `biodyn fit --json` "
                "(keys parameters, uncertainty, correlation)"
            )
        return cls._from_json(fit, source)

    @classmethod
    def _from_json(cls, d: dict[str, Any], source: str) -> FitCovariance:
        free = list(d["correlation"]["names"])
        corr = np.array(d["correlation"]["matrix"], dtype=float)
        se = np.array([_num(d["uncertainty"][n].get("se_log10")) for n in free])
        u = d["uncertainty"]
        ok = np.isfinite(se) & np.array([u[n].get("determined", True) for n in free], bool)
        ok &= np.array([not u[n].get("at_bound", False) for n in free], bool)
        if corr.shape != (len(free), len(free)):
            raise BiodynError(f"fit {source}: correlation matrix is not {len(free)} x {len(free)}")
        ok &= np.all(np.isfinite(corr) | ~ok[None, :], axis=1)
        names = tuple(n for n, k in zip(free, ok, strict=True) if k)
        if not names:
            raise BiodynError(
                f"fit {source}: no parameter is determined by the data with a finite standard "
                "error; nothing to draw from it"
            )
        c = corr[np.ix_(ok, ok)] * np.outer(se[ok], se[ok])
        values = {str(k): float(v) for k, v in d["parameters"].items()}
        held = tuple(n for n, k in zip(free, ok, strict=True) if not k)
        return cls(str(d.get("model", "")), values, names, c, held, source)

    def nominal(self, model: Model) -> FloatArray:
        """The fitted values as a parameter vector of ``model`` (its default set elsewhere)."""
        unknown = [k for k in self.values if k not in model.parameter_names]
        if unknown:
            raise BiodynError(
                f"fit {self.source or self.model_name}: {', '.join(unknown)} are not parameters "
                f"of model {model.name} (the fit is of {self.model_name or 'another model'})"
            )
        p = np.array(model._as_params(None), dtype=float)
        for k, v in self.values.items():
            p[model.parameter_names.index(k)] = v
        return p


def _num(x: Any) -> float:
    return float("nan") if x is None else float(x)


def fit_draws(
    model: Model, fit: Any, n: int, seed: Any = None, *, scale: float = 1.0
) -> FloatArray:
    """``n`` parameter sets of ``model`` drawn from a fit's covariance (log-normal).

    Parameters
    ----------
    model : Model
        The fitted model, or it on a layer (the fit's parameters are set by name; the others
        keep the model's default set).
    fit : FitResult, dict or path
        See :meth:`FitCovariance.of`.
    n : int
        Number of draws (>= 2).
    seed : int, Generator or None
    scale : float
        Factor on the standard deviations (default 1).

    Returns
    -------
    ndarray, shape (n, n_params)
        ``log10`` of the drawn parameters is ``log10 p + L xi`` with ``L L^T`` the fit's
        covariance of ``log10`` and ``xi`` standard normal.
    """
    from biodyn._validation import as_rng

    fc = FitCovariance.of(fit)
    if int(n) != n or n < 2:
        raise BiodynError(f"n must be an integer >= 2; got {n}")
    if not (np.isfinite(scale) and scale >= 0):
        raise BiodynError(f"scale must be a finite number >= 0; got {scale}")
    p = fc.nominal(model)
    idx = np.array([model.parameter_names.index(k) for k in fc.names], dtype=np.intp)
    c = fc.cov_log10 * scale**2
    evals, evecs = np.linalg.eigh(0.5 * (c + c.T))
    factor = evecs * np.sqrt(np.clip(evals, 0.0, None))
    out = np.tile(p, (int(n), 1))
    z = as_rng(seed).standard_normal((int(n), factor.shape[1]))
    out[:, idx] = p[idx] * 10.0 ** (z @ factor.T)
    return out


def _band(v: np.ndarray) -> dict[str, float]:
    q5, q50, q95 = np.percentile(v, [5.0, 50.0, 95.0])
    return {"median": float(q50), "p05": float(q5), "p95": float(q95)}


def exposure_uncertainty(
    model: Model,
    record: AccelerationRecord,
    params: ArrayLike | str | None = None,
    *,
    n: int = 1000,
    sd: float = 0.2,
    seed: Any = None,
    weighting: str = "Wk",
    duration_h: float = 8.0,
    vdv: bool = True,
    fit: Any = None,
) -> dict[str, Any]:
    """Distribution of A(8) and VDV at each location over ``n`` parameter draws.

    The draws are relative normal with SD ``sd`` about ``params``, or, with ``fit`` (a
    FitResult, the ``biodyn fit --json`` dictionary or its file), from the fit's covariance
    (:func:`fit_draws`; ``params`` and ``sd`` are then not used).

    Returns
    -------
    dict
        ``{"n", "sd", "seed", "duration_h", "weighting", "draws", "locations": {name: {"a8_ms2": {"median", "p05",
        "p95"}, "vdv_exposure_ms175": {...}, "p_exceeds_action", "p_exceeds_limit"}}, "nominal_a8_ms2":
        {name: A(8)}, "a8_route", "vdv_route"}``: ``nominal_a8_ms2`` is the nominal set's A(8) by the draws'
        route (Parseval, the record taken as periodic), which differs from :func:`biodyn.vibration.
        exposure.exposure`'s (the foot started at rest) by the start-up transient, at most
        ``max|W| sqrt(x0' Q x0 / N)`` (docs/exposure.md); the VDV is that of the causal filter
        (``exposure(..., method="filter")``'s at zero spread); with
        ``vdv=False`` the VDV is left out and the probabilities use A(8) alone. ``draws`` says
        how they were drawn (``"relative normal"``, or ``"fit covariance (FILE)"`` with ``sd``
        None and ``"from_fit"`` naming the parameters drawn and held).
    """
    if not (np.isfinite(duration_h) and duration_h > 0):
        raise BiodynError(f"duration_h must be a positive number of hours; got {duration_h!r}")
    if fit is not None:
        fc = FitCovariance.of(fit)
        draws = fit_draws(model, fc, n, seed)
        nominal = fc.nominal(model)
    else:
        draws = draw_parameters(model, params, n, sd, seed)
        nominal = model._as_params(params)
    aw = np.concatenate(
        [
            weighted_rms_spectral(model, record, draws[i : i + 200], weighting)
            for i in range(0, n, 200)
        ]
    )
    a8 = aw * np.sqrt(duration_h / 8.0)
    names = model.output_names
    vd = None
    if vdv:
        scale = (duration_h * 3600.0 / record.duration_s) ** 0.25
        a = record.acceleration_ms2
        step = 1 << 16
        chunks = (a[i : i + step] for i in range(0, a.size, step))
        vd = vdv_draws(model, chunks, record.fs_hz, draws, weighting=weighting) * scale
    # the nominal set by the draws' own route: exposure() starts the foot at rest, this takes the
    # record as one period; on a short record the two differ by the start-up transient
    a8_nom = weighted_rms_spectral(model, record, nominal, weighting)[0] * np.sqrt(duration_h / 8.0)
    out: dict[str, Any] = {"n": int(n), "sd": None if fit is not None else float(sd),
                           "seed": seed, "duration_h": duration_h, "weighting": weighting,
                           "draws": "relative normal", "locations": {},
                           "nominal_a8_ms2": dict(zip(names, map(float, a8_nom), strict=True)),
                           "a8_route": A8_ROUTE}  # fmt: skip
    if vd is not None:
        out["vdv_route"] = VDV_ROUTE
    if fit is not None:
        out["draws"] = f"fit covariance ({fc.source})" if fc.source else "fit covariance"
        out["from_fit"] = {"drawn": list(fc.names), "held": list(fc.held)}
    for j, name in enumerate(names):
        act = a8[:, j] > WHOLE_BODY["a8_action"]
        lim = a8[:, j] > WHOLE_BODY["a8_limit"]
        loc: dict[str, Any] = {"a8_ms2": _band(a8[:, j])}
        if vd is not None:
            loc["vdv_exposure_ms175"] = _band(vd[:, j])
            act |= vd[:, j] > WHOLE_BODY["vdv_action"]
            lim |= vd[:, j] > WHOLE_BODY["vdv_limit"]
        loc["p_exceeds_action"] = float(np.mean(act))
        loc["p_exceeds_limit"] = float(np.mean(lim))
        out["locations"][name] = loc
    return out
