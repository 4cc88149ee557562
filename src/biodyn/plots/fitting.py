"""Figures of identification and Monte Carlo: the paper's Figures 2-3 (fit against data with the
measured SD band), 4-5 (Monte Carlo envelope about the nominal curves) and 6 (COV bars).

Plotting only reads results (FitResult, MonteCarloResult, MeasuredCurves); the curves drawn are
those the results hold or compute (``FitResult.response``). Like every plot module this one
imports no analysis module (docs/architecture.md): the results are read by their attributes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from biodyn.errors import BiodynError
from biodyn.io.curves import APPARENT_MASS, MeasuredCurves
from biodyn.plots.vibration import plot_frequency_response

if TYPE_CHECKING:
    from biodyn.fitting.identification import FitResult
    from biodyn.model import Model
    from biodyn.uncertainty.montecarlo import MonteCarloResult

__all__ = [
    "MeasuredResponse",
    "measured_response",
    "plot_cov",
    "plot_fit",
    "plot_monte_carlo",
    "plot_monte_carlo_compare",
]


@dataclass(frozen=True)
class MeasuredResponse:
    """Measured curves on one frequency axis, read like a single-set ``FrequencyResponse``.

    The attributes a figure reads of a :class:`~biodyn.vibration.frequency.FrequencyResponse`
    (same names, shapes and meaning); NaN where a quantity has no point. A plot builds no
    analysis result, hence this small view of the data.
    """

    frequency_hz: np.ndarray
    locations: tuple[str, ...]
    transmissibility: np.ndarray
    apparent_mass: np.ndarray
    static_mass_kg: float = float("nan")
    model_name: str = "measured"

    @property
    def is_batch(self) -> bool:
        """Always False: measured curves are one set."""
        return False

    def location(self, name: str) -> np.ndarray:
        """Transmissibility at one location, shape ``(n_freq,)``."""
        if name not in self.locations:
            raise BiodynError(f"unknown location {name!r}; known: {', '.join(self.locations)}")
        return self.transmissibility[..., self.locations.index(name)]


def measured_response(
    curves: MeasuredCurves, locations: tuple[str, ...]
) -> tuple[MeasuredResponse, dict[str, np.ndarray]]:
    """Measured curves on one frequency axis (NaN where a quantity has no point) and their SDs."""
    qs = [q for q in (*locations, APPARENT_MASS) if q in curves]
    f = np.unique(np.concatenate([curves[q].frequency_hz for q in qs]))
    t = np.full((f.size, len(locations)), np.nan, dtype=complex)
    am = np.full(f.size, np.nan, dtype=complex)
    sd: dict[str, np.ndarray] = {}
    for q in qs:
        c = curves[q]
        idx = np.searchsorted(f, c.frequency_hz)
        if q == APPARENT_MASS:
            am[idx] = c.value
        else:
            t[idx, locations.index(q)] = c.value
        if c.sd is not None:
            s = np.full(f.size, np.nan)
            s[idx] = c.sd
            sd[q] = s
    return MeasuredResponse(f, tuple(locations), t, am), sd


def plot_fit(
    result: FitResult,
    model: Model,
    curves: MeasuredCurves | None = None,
    *,
    frequencies_hz: np.ndarray | None = None,
    **kwargs: Any,
) -> Any:
    """Figure 2 (weights alpha) / 3 (beta): fitted curves (black), data (grey) with its 95 % band.

    The per-panel error printed is eq 4-5 (modulus) for the transmissibilities and eq 8-9 for the
    apparent mass. ``frequencies_hz`` (default 2, 3, ..., 100 Hz) is the model curve's grid;
    other keywords go to :func:`biodyn.plots.vibration.plot_frequency_response` (``log_frequency``,
    ``phase_unit``, ``am_frequency_range``, ``axes`` ...).
    """
    f = np.arange(2.0, 101.0) if frequencies_hz is None else np.asarray(frequencies_hz, float)
    resp = result.response(model, f)  # the result computes its curves; the plot draws them
    errors = dict(zip(result.errors.locations, result.errors.t_modulus, strict=True))
    if np.isfinite(result.errors.am_modulus):
        errors[APPARENT_MASS] = result.errors.am_modulus
    measured = sd = None
    if curves is not None:
        measured, sd = measured_response(curves, resp.locations)
    fig = plot_frequency_response(
        resp,
        measured=measured,
        measured_sd=sd,
        errors=errors,
        label=f"fit, weights {result.weights.name}",
        **kwargs,
    )
    data = ""
    if curves is not None and curves.source:
        data = f" to {Path(curves.source).name}" + (" (SYNTHETIC)" if curves.synthetic else "")
    fig.suptitle(
        f"{result.model_name}: fit{data} with weights {result.weights.label}; "
        f"eq 3 = {result.objective:.4g}",
        fontsize=9,
    )
    _label_synthetic(fig, curves)
    return fig


def plot_monte_carlo(
    mc: MonteCarloResult, curves: MeasuredCurves | None = None, **kwargs: Any
) -> Any:
    """Figures 4-5: nominal curves and the 2.5-97.5 percentile envelope of the draws.

    The envelope comes from the draws kept (all with ``keep_responses=True``, else the first
    ``reservoir`` draws, a simple random sample of all of them); the phase envelope is that of
    each draw's phase relative to the nominal, about the nominal's unwrapped phase. Keywords go
    to :func:`biodyn.plots.vibration.plot_frequency_response`.
    """
    measured = sd = None
    if curves is not None:
        measured, sd = measured_response(curves, mc.locations)
    kwargs.setdefault("label", f"nominal ({mc.label})" if mc.label else "nominal")
    fig = plot_frequency_response(
        mc.nominal_response(),
        bands=mc.response(),
        measured=measured,
        measured_sd=sd,
        **kwargs,
    )
    spread = f"SD {100 * mc.sd:g} %" if np.isfinite(mc.sd) else "from the fit's covariance"
    n_env = mc.response().transmissibility.shape[0]
    about = f" about {mc.label}" if mc.label else ""
    fig.suptitle(
        f"{mc.model_name}: {mc.n} Monte Carlo draws{about}, {spread}; envelope of {n_env} draws",
        fontsize=9,
    )
    _label_synthetic(fig, curves)
    return fig


def plot_monte_carlo_compare(
    studies: Mapping[str, MonteCarloResult], curves: MeasuredCurves | None = None, **kwargs: Any
) -> Any:
    """Several Monte Carlo studies overlaid (``{set name: result}``): each set's nominal
    curves and its 2.5-97.5 percentile envelope in the set's colour, the data in grey
    (keyword ``prefix``: a text before each nominal line's label; the other keywords go to
    :func:`~biodyn.plots.vibration.plot_frequency_response`)."""
    prefix = str(kwargs.pop("prefix", ""))
    measured = sd = None
    first = next(iter(studies.values()))
    if curves is not None:
        measured, sd = measured_response(curves, first.locations)
    fig = plot_frequency_response(
        [mc.nominal_response() for mc in studies.values()],
        bands=[mc.response() for mc in studies.values()],
        measured=measured,
        measured_sd=sd,
        labels=[f"{prefix}nominal ({name})" for name in studies],
        **kwargs,
    )
    spread = f"SD {100 * first.sd:g} %" if np.isfinite(first.sd) else "from the fit's covariance"
    fig.suptitle(
        f"{first.model_name}: {first.n} Monte Carlo draws about each of "
        f"{', '.join(studies)}, {spread}",
        fontsize=9,
    )
    _label_synthetic(fig, curves)
    return fig


def _label_synthetic(fig: Any, curves: MeasuredCurves | None) -> None:
    """Synthetic data are never called measured: rename the legend entries."""
    if curves is None or not curves.synthetic:
        return
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None:
            for t in leg.get_texts():
                t.set_text(t.get_text().replace("measured", "SYNTHETIC data"))


def plot_cov(mc: MonteCarloResult, method: str = "sd_over_mean", *, axes: Any = None) -> Any:
    """Figure 6: COV of modulus and phase at the five frequencies, by one estimator.

    Transmissibility (left): bars are the mean across locations, dots each location, whiskers
    +/- 1 SD across locations. ``sd_over_mean`` is drawn in percent; a COV cannot be negative,
    so a whisker that would cross zero is cut at zero (and the axis says so). ``as_printed``
    (eqs 12-19) is not a percentage nor dimensionless (a variance over a mean: modulus -, phase
    rad) and is drawn as it comes; its phase value is negative where the phase lag is (the
    denominator is a sum of phases), so its whiskers are not cut. Apparent mass (right): bars.
    """
    import matplotlib.pyplot as plt

    tab = mc.cov[method]
    printed = method == "as_printed"
    factor = 1.0 if printed else 100.0
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), layout="constrained")
    else:
        fig = axes[0].figure
    x = np.arange(tab.t_frequency_hz.size)
    whiches: tuple[Literal["modulus", "phase"], ...] = ("modulus", "phase")
    units = {"modulus": "-", "phase": "rad"} if printed else {"modulus": "%", "phase": "%"}
    cut_any = False
    for k, which in enumerate(whiches):
        mean, sd = tab.across_locations(which)
        per = tab.t_modulus if which == "modulus" else tab.t_phase
        lower = sd.copy()
        if not printed or which == "modulus":  # quantities that cannot be negative
            cut = mean - sd < 0
            cut_any |= bool(np.any(cut))
            lower = np.where(cut, np.maximum(mean, 0.0), sd)
        pos = x + (k - 0.5) * 0.38
        axes[0].bar(
            pos,
            factor * mean,
            0.38,
            yerr=factor * np.vstack([lower, sd]),
            capsize=3,
            label=f"{which} ({units[which]})" if printed else which,
            color=("0.3", "0.7")[k],
        )
        axes[0].plot(
            np.repeat(pos[None, :], per.shape[0], axis=0).ravel(),
            factor * per.ravel(),
            "o",
            ms=2.5,
            color=("C0", "C1")[k],
            label=f"{which}, per location",
        )
    axes[0].set_xticks(x, [f"{v:g}" for v in tab.t_frequency_hz])
    axes[0].set_xlabel("frequency (Hz)")
    ylabel = (
        "eqs 12-19 as printed:\nsum (x - xbar)^2 / sum x (not %)"
        if printed
        else "COV = SD / |mean| (%)"
    )
    axes[0].set_ylabel(ylabel)
    # as printed, the phase values may be negative: the note names what was cut and why
    cut_what = "modulus whiskers cut at 0: a modulus COV is >= 0" if printed else (
        "whiskers cut at 0: SD / |mean| is >= 0")  # fmt: skip
    note = f" ({cut_what})" if cut_any else ""
    axes[0].set_title(f"transmissibility: mean +/- SD across locations{note}", fontsize=8)
    axes[0].legend(fontsize=7)
    for k, arr in enumerate((tab.am_modulus, tab.am_phase)):
        axes[1].bar(
            x + (k - 0.5) * 0.38,
            factor * arr,
            0.38,
            color=("0.3", "0.7")[k],
            label=("modulus", "phase")[k] + (f" ({('-', 'rad')[k]})" if printed else ""),
        )
    axes[1].set_xticks(x, [f"{v:g}" for v in tab.am_frequency_hz])
    axes[1].set_xlabel("frequency (Hz)")
    axes[1].set_ylabel(ylabel)
    axes[1].set_title("apparent mass", fontsize=9)
    axes[1].legend(fontsize=8)
    name = "eqs 12-19 as printed" if printed else "SD / |mean|"
    fig.suptitle(
        f"{mc.model_name} ({mc.label}): COV, {name}; phase relative to the nominal", fontsize=9
    )
    for a in axes:
        a.grid(True, axis="y", lw=0.3)
        a.axhline(0.0, color="k", lw=0.6)
    return fig
