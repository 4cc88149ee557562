"""Identification of walking motive forces from measured vertical ground reaction forces.

The paper (seed 001, section 4) drives its 7-mass walking model with periodic "motive forces"
``F_m(t)`` on the pelvis, thighs and legs (zero on head and trunk; the left-side forces equal the
right-side ones shifted by half a period) and fits them so that the simulated right-foot force
``T1`` (eq 3) matches the measured one in least squares (eq 7). When the left foot's force is
measured too (the paper's two platforms in line), ``T1`` and ``T2`` are fitted together. The
force forms (:mod:`biodyn.walking.motive_forms`):

``"paper"`` (eqs 4-6)
    Four rectangular pulses of equal duration ``T/4`` per period, each smoothed by its Fourier
    series truncated at ``N`` harmonics, with amplitude vectors ``A_1..A_4`` on m3, m4, m6
    (m5, m7 mirrored): 12 amplitudes. The pulse timing relative to heel strike
    (``pulse_offset``) is a hidden parameter of this form; it is fitted (or given).
``"fourier"`` (beyond the paper)
    Free Fourier coefficients ``a_0, a_n, b_n`` (n = 1..N) on m3, m4, m6, m5 and m7 mirrored:
    ``3 (2N + 1)`` coefficients. It shows how much the pulse assumption costs.

Because the model is linear in the forces for a fixed gait schedule, the ground forces are
affine in the force parameters ``theta``: ``T = T_gravity + X theta``. The columns of ``X`` are
the periodic steady-state responses to unit Fourier forces on each driven mass, computed in one
batched run of :func:`biodyn.walking.simulation.periodic_response`, and eq 7 is solved by linear algebra
(SVD, which also reports the conditioning and the parameter directions the data cannot
determine). The paper's iterative nonlinear least squares, re-simulating for each trial
``theta``, is :func:`iterative_solve`: eq 7 as printed (unregularized, on T1) or the same
regularized objective as the linear solve.

The regression is badly conditioned, so it is regularized (Tikhonov,
:mod:`biodyn.walking.motive_solve`): minimize ``||X theta - y||^2 + lam^2 ||L theta||^2`` where
``||L theta||^2`` is the sum over the driven masses of the mean-square motive force over the
period (Parseval). ``lam`` is chosen by the **L-curve corner** by default (Hansen and O'Leary
1993); generalized cross-validation (GCV) is offered but undersmooths this problem, whose misfit
is model error rather than white noise. Every rule chooses only among weights whose motive
forces stay within a bound (default :data:`DEFAULT_MAX_FORCE_BW` body weights).

Optional physics the paper leaves open (see ``docs/motive_forces.md``):

- ``zero_net_force``: muscle and joint forces are internal, so the motive forces may be
  constrained to sum to zero at every instant; then the mean of ``T1 + T2`` equals the weight.
- ``body_mass``: scale the model to a body mass, given or estimated from the record.

The period is the measured stride by default (as the paper takes its 1.2167 s from Figure 3);
on request it is fitted around the linear solve (variable projection: a bounded scalar search,
each evaluation one linear solve), and the unmeasured left foot's heel strike then moves with
half the fitted period, like the mirrored forces. For the paper's form the pulse offset is
scanned and refined the same way.

This module holds the fits (:func:`fit_motive_forces`, :func:`iterative_solve`) and their
result :class:`MotiveFit`, and re-exports the pieces below it: :mod:`biodyn.walking.strides`
(stride windows and samples), :mod:`biodyn.walking.motive_linear` (the regression matrix and
the fit at one period), :mod:`biodyn.walking.motive_forms` and :mod:`biodyn.walking.motive_solve`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import scipy.optimize as sopt
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import BiodynError
from biodyn.model.model import STANDARD_GRAVITY
from biodyn.results import DataMixin, axes_or_new, json_key_attribute, motive_dataset
from biodyn.walking.gait import GaitEvents, GaitSchedule
from biodyn.walking.identifiability import identifiability
from biodyn.walking.impact import impact_columns
from biodyn.walking.motive_forms import (
    FORMS,
    FREE_MASSES,
    MASS_LABELS,
    MIRROR,
    ForceForm,
    Form,
    channel_patterns,
    harmonics,
)
from biodyn.walking.motive_linear import FORCE_GRID, FitSettings, _fit_fixed, _r2, regression
from biodyn.walking.motive_solve import (
    LinearSolution,
    Regularization,
    _null_space,
    null_space,
    solve_regularized,
)
from biodyn.walking.simulation import SwitchedSystem, periodic_response
from biodyn.walking.strides import (
    MAX_STEP_S,
    SCHEDULES,
    Schedule,
    StrideSet,
    StrideWindow,
    events_for,
    implied_body_mass,
    stride_samples,
    stride_windows,
    windows_body_mass,
)

__all__ = [
    "DEFAULT_MAX_FORCE_BW",
    "FORCE_GRID",
    "FORMS",
    "FREE_MASSES",
    "MASS_LABELS",
    "MAX_STEP_S",
    "MIRROR",
    "MOTIVE_CONTACTS",
    "SCHEDULES",
    "ForceForm",
    "Form",
    "LinearSolution",
    "MotiveFit",
    "Schedule",
    "StrideSet",
    "StrideWindow",
    "channel_patterns",
    "events_for",
    "fit_motive_forces",
    "harmonics",
    "implied_body_mass",
    "iterative_solve",
    "null_space",
    "predict_stride",
    "regression",
    "solve_regularized",
    "stride_samples",
    "stride_windows",
    "windows_body_mass",
]


#: Default bound on every motive force, in body weights (see docs/motive_forces.md: in vivo
#: hip and knee contact forces in walking peak near 2.4-2.6 body weights, Bergmann et al. 2001,
#: Kutzner et al. 2010; a lumped muscle-plus-joint force on one segment above 3 body weights
#: in level walking is not physiological).
DEFAULT_MAX_FORCE_BW = 3.0
#: Ground-contact laws the linear identification accepts (:data:`biodyn.walking.simulation.CONTACTS` less
#: "unilateral", which is nonlinear: no superposition, no periodic steady state).
MOTIVE_CONTACTS: tuple[str, ...] = ("switched", "zero-force")


#: results whose to_dict() is being computed (the attribute fallback stays out of it)


@dataclass(frozen=True, eq=False)
class MotiveFit(DataMixin):
    """A fitted set of motive forces and its quality.

    Attributes
    ----------
    form : ForceForm
        The force parametrization (with the period and pulse offset used).
    theta : ndarray
        Force parameters.
    solution : LinearSolution
        The linear solve and its diagnostics.
    schedule : GaitSchedule
        Gait schedule in model time (``start = 0`` at the right heel strike).
    data : StrideSet
        The fitted samples.
    fitted : ndarray
        Model ground force at the samples (N; T1 or T2 as ``data.outputs``).
    r2, rms_error_n : float
        Coefficient of determination and RMS error (N) of the fit of T1.
    max_motive_force_n : float
        Largest |motive force| over the period and the driven masses (N).
    body_weight_n : float
        Weight of the (scaled) model (N).
    body_mass_kg : float
        Mass of the (scaled) model (kg).
    mean_net_force_n : float
        Mean over the period of the summed motive forces (N): the constant net force the fit
        needs (zero with ``zero_net_force``).
    system : SwitchedSystem
        The (scaled) model used.
    r2_left, rms_error_left_n : float or None
        The same for T2 when the left foot's force was fitted too.
    max_force_bound_n : float or None
        The bound on every motive force (N), if any.
    predictions : tuple of ndarray
        T1 at the ``predict_tau`` instants of :func:`fit_motive_forces`, if asked.
    """

    form: ForceForm
    theta: NDArray[np.float64]
    solution: LinearSolution
    schedule: GaitSchedule
    data: StrideSet
    fitted: NDArray[np.float64]
    r2: float
    rms_error_n: float
    max_motive_force_n: float
    body_weight_n: float
    body_mass_kg: float
    mean_net_force_n: float
    system: SwitchedSystem = field(repr=False)
    options: dict[str, Any] = field(default_factory=dict, repr=False)
    r2_left: float | None = None
    rms_error_left_n: float | None = None
    max_force_bound_n: float | None = None
    predictions: tuple[NDArray[np.float64], ...] = field(default=(), repr=False)

    @property
    def period_s(self) -> float:
        """Period of the fit (s)."""
        return self.form.period

    def __getattr__(self, name: str) -> Any:
        """Every key of :meth:`to_dict` is an attribute too (``fit.n_harmonics``,
        ``fit.condition_number``...; ``lambda`` only through ``getattr``)."""
        return json_key_attribute(self, name, "solution")

    @property
    def bound_active(self) -> bool:
        """Whether the force bound moved the regularization weight."""
        return bool(self.solution.bound_active)

    def force_profiles(self, n: int = 241) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Motive forces over one period: times (n,) and forces (n, n_dof) in N."""
        tau = np.linspace(0.0, self.form.period, n)
        return tau, self.form.forces(self.theta, tau)

    def predict(self, tau: ArrayLike, output: int | ArrayLike = 0) -> NDArray[np.float64]:
        """Model ground force (N; T1 by default, ``output=1`` for T2) at times ``tau`` since
        the right heel strike (periodic)."""
        tau = np.asarray(tau, dtype=float)
        f = self.form
        yg, basis = regression(
            self.system,
            self.schedule,
            tau,
            f.period,
            f.n_harmonics,
            output=output,
            max_step=self.options.get("max_step", 0.002),
            time_resolution=self.options.get("time_resolution"),
            contact=self.options.get("contact", "switched"),
        )
        coef = f.force_coefficients(self.theta)[list(FREE_MASSES)]
        out = yg + np.einsum("tch,ch->t", basis, coef)
        imp = self.options.get("impact")
        if imp:  # the impact pulse beside the model (biodyn.walking.impact)
            strikes = [0.0, float(self.data.left_strike or 0.0)]
            outs = np.broadcast_to(np.asarray(output, dtype=np.intp), tau.shape)
            cols = impact_columns(tau, outs, imp["duration_s"], strikes, f.period)
            out = out + cols @ [imp["amplitude_n"].get(k, 0.0) for k in ("T1", "T2")]
        return out

    def summary(self) -> str:
        """A few lines of text, like every result's ``summary()`` (the numbers: :meth:`to_dict`).

        Until issue 10 this returned the dict that :meth:`to_dict` returns now.
        """
        from biodyn.walking.motive_table import motive_summary_text

        return motive_summary_text(self.to_dict(), self.body_weight_n)

    def __repr__(self) -> str:
        from biodyn.walking.motive_table import motive_repr

        return motive_repr(self.to_dict())

    def _repr_html_(self) -> str:
        from biodyn.walking.motive_table import motive_html

        return motive_html(self.to_dict(), self.summary())

    def to_pandas(self, n: int = 241) -> Any:
        """Tidy table: the motive forces at ``n`` instants over one period and the measured
        and fitted ground forces at the samples, in N and body weights; the numbers of
        :meth:`to_dict` (``r2``, ``period_s``, ``bound_active``...), ``contact`` and the force
        parameters in ``df.attrs`` (:mod:`biodyn.walking.motive_table` lists the columns and
        what a round trip keeps)."""
        from biodyn.walking.motive_table import motive_fit_table

        return motive_fit_table(self, n)

    def to_xarray(self, n: int = 241) -> Any:
        """``motive_force`` over ``time`` and ``mass``, ground forces over ``sample``
        (:func:`biodyn.results.motive_dataset`); :meth:`to_dict` in attrs."""
        return motive_dataset("MotiveFit", self.to_pandas(n))

    @classmethod
    def from_pandas(cls, df: Any) -> Any:
        """Read a :meth:`to_pandas` table back as a
        :class:`~biodyn.walking.motive_table.MotiveFitTable`: the same ``to_dict()``,
        ``summary()``, ``repr`` and ``plot()``, without the model (no :meth:`predict`)."""
        from biodyn.walking.motive_table import MotiveFitTable

        return MotiveFitTable(df)

    def plot(self, ax: Any = None, *, kind: str = "ground_force", title: str | None = None) -> Any:
        """Measured and fitted ground force at the fitted samples over one period
        (``kind="ground_force"``, paper Figure 7), or the motive forces in body weights over
        the gait cycle (``kind="motive_force"``), on ``ax`` (a new figure if None); returns
        the figure. The full figures are :func:`biodyn.plots.walking.plot_fit` and
        :func:`~biodyn.plots.walking.plot_force_profiles_gait`."""
        from biodyn.plots.handle import as_plot
        from biodyn.walking.motive_table import draw_motive

        drawn = axes_or_new(ax)
        draw_motive(drawn, self.to_pandas(), kind, title)
        return as_plot(drawn)

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers for reports and JSON (what ``summary()`` returned before issue 10)."""
        bound = self.max_force_bound_n
        return {
            "form": self.form.form,
            "n_harmonics": self.form.n_harmonics,
            "n_params": self.form.n_params,
            "period_s": self.form.period,
            "pulse_offset_s": self.form.pulse_offset if self.form.form == "paper" else None,
            "r2": self.r2,
            "r2_left": self.r2_left,
            "rms_error_n": self.rms_error_n,
            "max_motive_force_n": self.max_motive_force_n,
            "max_motive_force_over_body_weight": self.max_motive_force_n / self.body_weight_n,
            "max_force_bound_bw": None if bound is None else bound / self.body_weight_n,
            "bound_active": self.bound_active,
            "body_mass_kg": self.body_mass_kg,
            "mean_net_force_n": self.mean_net_force_n,
            "regularization": self.solution.rule,
            "lambda": self.solution.lam,
            "effective_dof": self.solution.effective_dof,
            "condition_number": self.solution.condition_number,
            "n_weak_directions": len(self.solution.weak_directions),
            "identifiability": identifiability(self),
        }


def fit_motive_forces(
    system: SwitchedSystem,
    data: StrideSet,
    *,
    form: Form = "fourier",
    n_harmonics: int | None = None,
    period: float | Literal["measured", "fit"] = "measured",
    pulse_offset: float | Literal["fit"] = "fit",
    regularization: Regularization = "lcurve",
    zero_net_force: bool = True,
    symmetric_pelvis: bool = False,
    max_force_bw: float | None = DEFAULT_MAX_FORCE_BW,
    period_range: float = 0.06,
    max_step: float | None = 0.002,
    predict_tau: Any = None,
    time_resolution: float | None = 1e-5,
    contact: str = "switched",
    contact_anchor: float = 0.0,
    impact_pulse: bool = False,
) -> MotiveFit:
    """Fit motive forces to measured samples of T1 (and T2 when present).

    Parameters
    ----------
    system : SwitchedSystem
        The walking model (already scaled to the body mass if wanted), outputs T1, T2.
    data : StrideSet
        Samples mapped on one model period (:func:`stride_samples`).
    form : {"fourier", "paper"}
        Force parametrization (see the module docstring).
    n_harmonics : int, optional
        Fourier terms N (default 12 for "fourier", 20 for "paper": the paper's pulses need
        enough terms to stay pulse-like, while free coefficients above ~12 harmonics, 10 Hz,
        only fit noise of the 100 Hz record).
    period : float, "measured" or "fit"
        Model period (s): the measured stride ``data.period`` (default, as the paper), a given
        value, or fitted within ``data.period * (1 +- period_range)``. An unmeasured left heel
        strike is placed at half the period used, as the mirrored forces are.
    pulse_offset : float or "fit"
        Pulse timing after heel strike (s) for the paper form; "fit" scans and refines it.
    regularization : "lcurve", "gcv", "none" or float
        Rule for the Tikhonov weight: the L-curve corner by default (GCV undersmooths this
        problem, whose error is model error rather than white noise; see the docs).
    zero_net_force : bool
        Constrain the motive forces to sum to zero at every instant.
    symmetric_pelvis : bool
        Constrain the pelvis force F3 to repeat every half period (implied by
        ``zero_net_force``; the paper leaves F3 free over the whole period).
    max_force_bw : float or None
        Bound on every motive force in body weights, enforced inside the choice of the
        regularization weight (default :data:`DEFAULT_MAX_FORCE_BW`; ``None``: unbounded).
    period_range : float
        Relative half-width of the period search.
    max_step : float or None
        Largest integration step (s).
    predict_tau : callable, optional
        ``predict_tau(period) -> list of arrays``: model times (s since heel strike) at which
        T1 is also predicted in the same simulation run (``fit.predictions``), e.g. the next
        stride's samples; this saves one simulation per prediction.
    contact : {"switched", "zero-force"}
        Ground-contact law of the model (docs/models/walk7.md): the paper's switched springs
        (default) or springs that engage at zero force at each heel strike (still linear, so
        the same regression). ``"unilateral"`` is nonlinear and refused.
    contact_anchor : float
        Weight of two pseudo-samples holding the fitted T1 at the right heel strike and just
        before toe off to the measured force there (each counts as ``contact_anchor**2``
        times the number of samples; 0: none). Curbs the touchdown jump and the tension of
        the switched springs (docs/motive_forces.md, "Contact artefacts").
    impact_pulse : bool
        Model the heel-strike impact beside walk7: a half-sine pulse per measured heel strike
        added to the model's ground force, its amplitude fitted and its duration chosen from
        a grid (:mod:`biodyn.walking.impact`; ``options["impact"]``, also in :meth:`predict`).

    Returns
    -------
    MotiveFit
    """
    settings = _fit_settings(
        system,
        form=form,
        n_harmonics=n_harmonics,
        pulse_offset=pulse_offset,
        regularization=regularization,
        zero_net_force=zero_net_force,
        symmetric_pelvis=symmetric_pelvis,
        max_force_bw=max_force_bw,
        max_step=max_step,
        time_resolution=time_resolution,
        contact=contact,
    )
    if contact_anchor:
        if not (np.isfinite(contact_anchor) and contact_anchor >= 0):
            raise BiodynError(f"contact_anchor must be a number >= 0; got {contact_anchor}")
        settings = dataclasses.replace(settings, anchor=float(contact_anchor))
    if impact_pulse:
        settings = dataclasses.replace(settings, impact=True)

    def run(
        per: float, final: bool = False
    ) -> tuple[float, ForceForm, LinearSolution, GaitSchedule, Any, Any]:
        extra = list(predict_tau(per)) if (final and predict_tau is not None) else []
        return _fit_fixed(system, data, settings, per, final, extra)

    per = _fit_period(run, data, period, period_range)
    _, ff, sol, schedule, fit_all, impact = run(per, final=True)
    fit = fit_all[: data.y.size]
    predictions = []
    if predict_tau is not None:
        pos = data.y.size
        for e in predict_tau(per):
            predictions.append(fit_all[pos : pos + np.size(e)])
            pos += np.size(e)
    options = {
        "max_step": max_step,
        "zero_net_force": zero_net_force,
        "symmetric_pelvis": symmetric_pelvis,
        "regularization": regularization,
        "period": period,
        "time_resolution": time_resolution,
        "contact": contact,
        "contact_anchor": contact_anchor,
        "impact_pulse": bool(impact_pulse),
        "impact": impact,
    }
    return _motive_fit(
        system, data, per, ff, sol, schedule, fit, settings.max_force, options, predictions
    )


def _fit_settings(
    system: SwitchedSystem,
    *,
    form: Form,
    n_harmonics: int | None,
    pulse_offset: float | Literal["fit"],
    regularization: Regularization,
    zero_net_force: bool,
    symmetric_pelvis: bool,
    max_force_bw: float | None,
    max_step: float | None,
    time_resolution: float | None,
    contact: str,
) -> FitSettings:
    """The checked options of :func:`fit_motive_forces`, with its defaults filled in."""
    if form not in FORMS:
        raise BiodynError(f"form must be one of {', '.join(FORMS)}; got {form!r}")
    nh = n_harmonics if n_harmonics is not None else (12 if form == "fourier" else 20)
    offsets = None if pulse_offset == "fit" else [float(pulse_offset)]
    if max_force_bw is not None and not (np.isfinite(max_force_bw) and max_force_bw > 0):
        raise BiodynError(f"max_force_bw must be a positive number or None; got {max_force_bw}")
    bound = None if max_force_bw is None else max_force_bw * system.total_weight
    if contact not in MOTIVE_CONTACTS:
        raise BiodynError(
            f"contact must be one of {', '.join(MOTIVE_CONTACTS)} for the motive-force fit "
            f"(linear in the forces); got {contact!r}"
        )
    if isinstance(offsets, list) and not np.isfinite(offsets[0]):
        raise BiodynError(f"pulse_offset must be a number of seconds or 'fit'; got {pulse_offset}")
    return FitSettings(
        form=form,
        n_harmonics=nh,
        offsets=offsets,
        regularization=regularization,
        zero_net_force=zero_net_force,
        symmetric_pelvis=symmetric_pelvis,
        max_force=bound,
        max_step=max_step,
        time_resolution=time_resolution,
        contact=contact,
    )


def _fit_period(
    run: Callable[[float], tuple[float, Any, Any, Any, Any, Any]],
    data: StrideSet,
    period: float | Literal["measured", "fit"],
    period_range: float,
) -> float:
    """The model period: measured, given, or the best fit (bounded scalar search over ``run``)."""
    if period == "fit":
        lo, hi = data.period * (1 - period_range), data.period * (1 + period_range)
        res = sopt.minimize_scalar(
            lambda p: run(p)[0], bounds=(lo, hi), method="bounded", options={"xatol": 2e-4}
        )
        return float(res.x)
    if period == "measured":
        return float(data.period)
    try:
        per = float(period)
    except (TypeError, ValueError):
        per = float("nan")
    if not (np.isfinite(per) and per > 0):
        raise BiodynError(
            f"period must be a positive number of seconds, 'measured' or 'fit'; got {period}"
        )
    return per


def _motive_fit(
    system: SwitchedSystem,
    data: StrideSet,
    per: float,
    ff: ForceForm,
    sol: LinearSolution,
    schedule: GaitSchedule,
    fit: NDArray[np.float64],
    bound: float | None,
    options: dict[str, Any],
    predictions: list[NDArray[np.float64]],
) -> MotiveFit:
    """The result of a fit at period ``per``: its quality on each foot and its force profile."""
    prof = ff.forces(sol.theta, np.linspace(0, per, FORCE_GRID))
    weight = system.total_weight
    coeffs = ff.force_coefficients(sol.theta)
    data_used = StrideSet(
        np.mod(data.tau, per),
        data.y,
        data.stride,
        per,
        data.stance,
        data.left_strike,
        data.output,
        data.left_stance,
        data.schedule_kind,
    )
    outs = data.outputs
    right, left = outs == 0, outs == 1
    r2_left = rms_left = None
    if left.any():
        r2_left = _r2(data.y[left], fit[left])
        rms_left = float(np.sqrt(np.mean((data.y[left] - fit[left]) ** 2)))
    return MotiveFit(
        form=ff,
        theta=sol.theta,
        solution=sol,
        schedule=schedule,
        data=data_used,
        fitted=fit,
        r2=_r2(data.y[right], fit[right]),
        rms_error_n=float(np.sqrt(np.mean((data.y[right] - fit[right]) ** 2))),
        max_motive_force_n=float(np.abs(prof).max()),
        body_weight_n=weight,
        body_mass_kg=weight / STANDARD_GRAVITY,
        mean_net_force_n=float(coeffs[:, 0].sum()),
        system=system,
        options=options,
        r2_left=r2_left,
        rms_error_left_n=rms_left,
        max_force_bound_n=bound,
        predictions=tuple(predictions),
    )


def iterative_solve(
    fit: MotiveFit,
    *,
    theta0: ArrayLike | None = None,
    max_nfev: int = 50,
    objective: Literal["regularized", "eq7"] = "regularized",
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    """Iterative nonlinear least squares that re-simulates the model at every trial.

    Each residual evaluation re-simulates the periodic steady state for the trial forces (no
    use of linearity) with ``scipy.optimize.least_squares`` from ``theta0`` (default zero); the
    Jacobian is by forward differences, all perturbed trials simulated in one batched run.

    ``objective="eq7"`` is the paper's eq 7 as printed: ``E = 1/2 sum (T1_i - T_exp,i)^2`` on
    the T1 samples, unregularized (Levenberg-Marquardt). Its
    optimum has the residual of the unregularized linear solve, with forces that differ along
    the directions the data cannot determine (report: ``r2``, ``r2_linear_unregularized``,
    ``max_motive_force_n`` of the eq-7 solution). ``"regularized"`` minimizes the same
    regularized objective as the linear solve (same ``lam``, same constraint subspace) and must
    reach its solution (report: ``max_rel_diff``, ``max_force_diff_n``).

    Returns
    -------
    theta : ndarray
        The iterative solution.
    info : dict
        ``objective``, ``nfev``, ``cost`` and the comparison numbers above.
    """
    if objective not in ("regularized", "eq7"):
        raise BiodynError(f"objective must be 'regularized' or 'eq7'; got {objective!r}")
    ff = fit.form
    data = fit.data
    right = data.outputs == 0
    tau_all, y_all = data.tau[right], data.y[right]
    res_t = fit.options.get("time_resolution")
    if res_t:  # the instants the linear fit simulated
        tau_all = np.round(tau_all / res_t) * res_t
    eq7 = objective == "eq7"
    lam = 0.0 if eq7 else fit.solution.lam
    rows = []
    if fit.options.get("zero_net_force"):
        rows.append(ff.net_constraint())
    if fit.options.get("symmetric_pelvis"):
        rows.append(ff.odd_pelvis_constraint())
    z = _null_space(np.vstack(rows)) if rows else np.eye(ff.n_params)
    gz = z.T @ ff.mean_square_gram() @ z
    lchol = np.linalg.cholesky(0.5 * (gz + gz.T) + 1e-12 * np.trace(gz) * np.eye(gz.shape[0]))
    if not eq7 and data.has_left:
        raise BiodynError("the regularized cross-check supports T1-only fits; use objective='eq7'")
    simulate_t1 = _t1_simulator(fit, tau_all)
    nfev = [0]

    def resid(eta: NDArray[np.float64]) -> NDArray[np.float64]:
        nfev[0] += 1
        t1 = simulate_t1((z @ eta)[None])[0]
        if eq7:
            return t1 - y_all
        return np.concatenate([t1 - y_all, lam * (lchol.T @ eta)])

    def jac(eta: NDArray[np.float64]) -> NDArray[np.float64]:
        # forward differences of the re-simulated T1, every perturbed trial in one batched run
        nfev[0] += 1
        h = np.maximum(1.0, 1e-7 * np.abs(eta))
        trials = np.vstack([eta[None], eta[None] + np.diag(h)])
        t1 = simulate_t1(trials @ z.T)
        d = ((t1[1:] - t1[0]) / h[:, None]).T
        return d if eq7 else np.vstack([d, lam * lchol.T])

    eta0 = (
        np.zeros(z.shape[1])
        if theta0 is None
        else np.linalg.lstsq(z, np.asarray(theta0), rcond=None)[0]
    )
    scale = max(float(np.abs(fit.theta).max()), 1.0)
    res = sopt.least_squares(
        resid,
        eta0,
        method="lm",
        jac=jac,
        x_scale=scale,
        max_nfev=max_nfev,
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
    )
    theta = z @ res.x
    tau = np.linspace(0, ff.period, FORCE_GRID)
    info: dict[str, Any] = {
        "objective": objective,
        "nfev": int(res.nfev),
        "n_simulations": int(nfev[0]),
        "cost": float(res.cost),
        "max_motive_force_n": float(np.abs(ff.forces(fit.theta, tau)).max()),
    }
    if eq7:
        info.update(_eq7_report(fit, theta, z, tau_all, y_all, simulate_t1(theta[None])[0]))
    else:
        dforce = np.abs(ff.forces(theta, tau) - ff.forces(fit.theta, tau)).max()
        info.update(
            {
                "description": "regularized objective of the linear solve, re-simulated",
                "max_rel_diff": float(np.abs(theta - fit.theta).max() / np.abs(fit.theta).max()),
                "max_force_diff_n": float(dforce),
            }
        )
    return theta, info


def _t1_simulator(
    fit: MotiveFit, tau_all: NDArray[np.float64]
) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """T1 at the instants ``tau_all`` re-simulated for a batch of trial parameters (b, p)."""
    ff, sched, sysm = fit.form, fit.schedule, fit.system
    order = np.argsort(tau_all)
    tau_s, inv = np.unique(tau_all[order], return_inverse=True)
    max_step = fit.options.get("max_step", 0.002)
    contact = fit.options.get("contact", "switched")

    phi_cache: dict[int, NDArray[np.float64]] = {}

    def simulate_t1(thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """T1 at the samples for a batch of trial parameters (b, p): one simulation run with
        one force column per trial (the batch axis of the integrator), shape (b, n)."""
        coef = np.einsum("bp,pjh->bjh", thetas, ff.coeffs)

        def forces(tn: NDArray[np.float64]) -> NDArray[np.float64]:
            key = tn.size
            if key not in phi_cache:
                phi_cache[key] = harmonics(tn - sched.start, ff.period, ff.n_harmonics)
            return np.einsum("th,bjh->btj", phi_cache[key], coef)

        r = periodic_response(
            sysm, sched, tau_s + sched.start, forces, max_step=max_step, contact=contact
        )
        out = np.empty((thetas.shape[0], tau_all.size))
        out[:, order] = r.ground_forces[:, :, 0][:, inv]
        return out

    return simulate_t1


def _eq7_report(
    fit: MotiveFit,
    theta: NDArray[np.float64],
    z: NDArray[np.float64],
    tau_all: NDArray[np.float64],
    y_all: NDArray[np.float64],
    t1: NDArray[np.float64],
) -> dict[str, Any]:
    """The eq-7 solution against the unregularized linear solve on the same T1 samples."""
    ff, sched, sysm = fit.form, fit.schedule, fit.system
    max_step = fit.options.get("max_step", 0.002)
    contact = fit.options.get("contact", "switched")
    tau = np.linspace(0, ff.period, FORCE_GRID)
    yg, basis = regression(
        sysm, sched, tau_all, ff.period, ff.n_harmonics, max_step=max_step, contact=contact
    )
    x = basis.reshape(tau_all.size, -1) @ ff.coeffs[:, list(FREE_MASSES)].reshape(ff.n_params, -1).T
    lin = solve_regularized(
        x @ z, y_all - yg, np.eye(z.shape[1]), regularization="none", diagnostics=False
    )
    lin_fit = yg + x @ (z @ lin.theta)
    return {
        "description": "eq 7 as printed: unregularized nonlinear least squares on T1",
        "r2": _r2(y_all, t1),
        "r2_linear_unregularized": _r2(y_all, lin_fit),
        "r2_regularized_fit": fit.r2,
        "eq7_max_motive_force_n": float(np.abs(ff.forces(theta, tau)).max()),
        "eq7_max_motive_force_over_body_weight": float(
            np.abs(ff.forces(theta, tau)).max() / fit.body_weight_n
        ),
    }


def predict_stride(
    fit: MotiveFit,
    t: NDArray[np.float64],
    force: NDArray[np.float64],
    events: GaitEvents,
    k: int,
    *,
    alignment: Literal["phase", "time"] = "phase",
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """R^2 of predicting the T1 samples of stride ``k`` from ``fit`` (a fit of other data).

    ``alignment="phase"`` (default) uses the predicted stride's own gait events: its samples
    are time-normalized from its heel strike to the next onto the fit's period, as the gait
    schedule of a new stride is known from its events. ``"time"`` uses real time since its
    heel strike (samples past the fitted period wrap around).

    Returns
    -------
    r2 : float
    tau : ndarray
        Model times of the samples (s).
    predicted : ndarray
        Predicted T1 (N).
    """
    d = stride_samples(t, force, events, [k], alignment=alignment, period=fit.period_s)
    yhat = fit.predict(np.mod(d.tau, fit.period_s))
    return _r2(d.y, yhat), d.tau, yhat
