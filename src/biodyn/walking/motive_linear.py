"""The linear identification of one stride set: regression matrix and the fixed-form fit.

The ground forces are affine in the force parameters, ``T = T_gravity + X theta``
(:func:`regression`, one batched periodic run); :func:`_fit_fixed` solves the regularized
least squares for a given period and scans or refines the paper form's pulse offset. Split
out of :mod:`biodyn.walking.motive`, which re-exports every public name.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import scipy.optimize as sopt
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import BiodynError
from biodyn.walking.gait import GaitSchedule
from biodyn.walking.impact import PulseRows, solve_with_impact
from biodyn.walking.motive_forms import (
    FREE_MASSES,
    ForceForm,
    Form,
    channel_patterns,
    harmonics,
)
from biodyn.walking.motive_solve import (
    LinearSolution,
    Regularization,
    _null_space,
    solve_regularized,
)
from biodyn.walking.simulation import SwitchedSystem, periodic_response
from biodyn.walking.strides import StrideSet

#: Instants per period at which the motive forces are evaluated for the bound and the reported
#: maximum (the 20th harmonic then has 24 points per cycle: a peak between points is missed by
#: at most 1 - cos(pi / 24) = 0.9 % of that harmonic's amplitude).
FORCE_GRID = 481


# ----------------------------------------------------------------------------- regression


def basis_forces(
    system: Any, schedule: Any, period: float, n_harmonics: int, pat: NDArray[np.float64]
) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """The input of one periodic run: gravity, then every channel's unit Fourier forces.

    Returns ``forces(tn) -> (1 + n_ch (2N+1), nodes, n)``, the ``forces`` argument of
    :func:`biodyn.walking.simulation.periodic_response` for the columns of :func:`regression`
    (and of the kinematic rows, :mod:`biodyn.walking.motive_kinematics`).
    """
    n, h, n_ch = system.n, 2 * n_harmonics + 1, pat.shape[0]

    def forces(tn: NDArray[np.float64]) -> NDArray[np.float64]:
        phi = harmonics(tn - schedule.start, period, n_harmonics)  # (nodes, h)
        u = np.empty((1 + n_ch * h, tn.size, n))
        u[0] = np.asarray(system.gravity)[None, :]
        # basis force (c, h) at node t on coordinate j: phi[t, h] pat[c, j, h] (broadcast, as
        # an outer product it is twice as fast as einsum)
        u[1:] = (pat.transpose(0, 2, 1)[:, :, None, :] * phi.T[None, :, :, None]).reshape(
            n_ch * h, tn.size, n
        )
        return u

    return forces


def regression(
    system: SwitchedSystem,
    schedule: GaitSchedule,
    tau: ArrayLike,
    period: float,
    n_harmonics: int,
    *,
    output: int | ArrayLike = 0,
    patterns: NDArray[np.float64] | None = None,
    max_step: float | None = 0.002,
    time_resolution: float | None = None,
    contact: str = "switched",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Periodic responses of the ground forces to gravity and to unit Fourier forces, in one run.

    Parameters
    ----------
    system, schedule : SwitchedSystem, GaitSchedule
        The model and a periodic schedule starting at the right heel strike.
    tau : array_like
        Sample times since heel strike (s).
    period : float
        Period of the Fourier basis (s).
    n_harmonics : int
        Number of harmonics N.
    output : int or array_like of int
        Output index (0 = T1, 1 = T2), one for all samples or one per sample.
    patterns : ndarray (n_channels, n_dof, 2N+1), optional
        Basis force ``(c, h)`` is ``patterns[c, :, h] * phi_h(tau)``; default
        :func:`channel_patterns`.
    max_step : float or None
        Largest integration step (s).
    time_resolution : float or None
        Round the sample instants to this many seconds first (None: exact). Measured sample
        clocks jitter (+-1 ms in the shipped record), so every integration step is a new length
        and needs its own step matrices; on a 10 us grid the step lengths repeat and the run is
        about 30 % faster, while the response moves by at most ``|dT/dt| * 5 us`` (0.1 N at
        the steepest 20 kN/s of a heel strike).
    contact : {"switched", "zero-force"}
        Ground-contact law (:func:`biodyn.walking.simulation.periodic_response`). With ``"zero-force"``
        each foot's reference is its position at its heel strike, a linear function of the
        state, so every column (gravity and each unit force) is the periodic response to that
        input alone, its own references included, and the columns superpose exactly.

    Returns
    -------
    y_gravity : ndarray (n_t,)
        Output under gravity alone (N).
    basis : ndarray (n_t, n_channels, 2N+1)
        Output per unit Fourier coefficient ``h`` of channel ``c``.
    """
    tau = np.asarray(tau, dtype=float)
    if time_resolution is not None:
        if not (np.isfinite(time_resolution) and time_resolution > 0):
            raise BiodynError(f"time_resolution must be positive; got {time_resolution}")
        tau = np.round(tau / time_resolution) * time_resolution
    pat = channel_patterns(n_harmonics, system.n) if patterns is None else np.asarray(patterns)
    n, h = system.n, 2 * n_harmonics + 1
    if pat.ndim != 3 or pat.shape[1:] != (n, h):
        raise BiodynError(f"patterns must have shape (n_channels, {n}, {h}); got {pat.shape}")
    n_ch = pat.shape[0]
    uniq, inv = np.unique(tau, return_inverse=True)
    inv = inv.reshape(-1)
    out_idx = np.broadcast_to(np.asarray(output, dtype=np.intp), tau.shape).reshape(-1)

    forces = basis_forces(system, schedule, period, n_harmonics, pat)
    resp = periodic_response(
        system,
        schedule,
        uniq + schedule.start,
        forces,
        gravity=False,
        max_step=max_step,
        contact=cast(Any, contact),
    )
    g = resp.ground_forces[:, inv, out_idx]  # (1 + n_ch*h, n_t)
    basis = np.moveaxis(g[1:].reshape(n_ch, h, -1), 2, 0)  # (n_t, n_ch, h)
    return g[0], basis


def _r2(y: NDArray[np.float64], yhat: NDArray[np.float64]) -> float:
    ss = float(np.sum((y - y.mean()) ** 2))
    if ss == 0.0:
        return float("nan")
    return float(1.0 - np.sum((y - yhat) ** 2) / ss)


def _build_form(form: Form, period: float, n_harmonics: int, offset: float) -> ForceForm:
    if form == "paper":
        return ForceForm.paper(period, n_harmonics, offset)
    return ForceForm.fourier(period, n_harmonics)


@dataclass(frozen=True)
class FitSettings:
    """The options of one motive-force fit that stay the same whatever the period tried."""

    form: Form
    n_harmonics: int
    offsets: Sequence[float] | None  # pulse offsets to try (None: scan and refine)
    regularization: Regularization
    zero_net_force: bool
    symmetric_pelvis: bool
    max_force: float | None  # bound on every motive force (N)
    max_step: float | None
    time_resolution: float | None
    contact: str
    anchor: float = 0.0  # weight of the contact anchors (0: none; see _anchors)
    impact: bool = False  # an impact pulse per heel strike (biodyn.walking.impact)


def _anchors(
    data: StrideSet, weight: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Contact anchors: the right foot's T1 at its heel strike and just before its toe off
    should equal the measured force there (the first and last measured stance samples), as
    pseudo-samples of weight ``weight * sqrt(n_samples)`` each (0: none)."""
    if weight <= 0:
        return np.empty(0), np.empty(0), 0.0
    right = data.outputs == 0
    tau, y = data.tau[right], data.y[right]
    inside = tau < data.stance
    if not inside.any():
        return np.empty(0), np.empty(0), 0.0
    ti, yi = tau[inside], y[inside]
    a_tau = np.array([0.0, data.stance - 1e-4])
    a_y = np.array([float(yi[np.argmin(ti)]), float(yi[np.argmax(ti)])])
    return a_tau, a_y, float(weight * np.sqrt(tau.size))


def _fit_fixed(
    system: SwitchedSystem,
    data: StrideSet,
    settings: FitSettings,
    period: float,
    final: bool = False,
    extra_tau: Sequence[NDArray[np.float64]] = (),
) -> tuple[float, ForceForm, LinearSolution, GaitSchedule, NDArray[np.float64], Any]:
    """Best fit at one period (scanning and refining the pulse offset for the paper form).

    ``extra_tau``: more T1 instants at which the model is evaluated in the same simulation
    run (predictions of other strides); their values follow the fitted samples' in the
    returned model vector. The last element is the impact pulse (``settings.impact``;
    :func:`biodyn.walking.impact.solve_with_impact`) or None.
    """
    form, n_harmonics, offsets = settings.form, settings.n_harmonics, settings.offsets
    regularization, max_force = settings.regularization, settings.max_force
    zero_net_force, symmetric_pelvis = settings.zero_net_force, settings.symmetric_pelvis
    max_step, time_resolution, contact = (
        settings.max_step,
        settings.time_resolution,
        settings.contact,
    )
    phi_grid = harmonics(np.linspace(0.0, period, FORCE_GRID), period, n_harmonics)
    schedule = data.schedule(period)
    tau = np.mod(data.tau, period)
    n_data = tau.size
    extra = [np.mod(np.asarray(e, dtype=float), period) for e in extra_tau]
    a_tau, a_y, a_w = _anchors(data, settings.anchor)
    tau_all = np.concatenate([tau, *extra, a_tau])
    out_all = np.concatenate(
        [
            data.outputs,
            *(np.zeros(e.size, dtype=np.intp) for e in extra),
            np.zeros(a_tau.size, dtype=np.intp),
        ]
    )
    n_extra = tau_all.size - a_tau.size
    yg_all, basis = regression(
        system,
        schedule,
        tau_all,
        period,
        n_harmonics,
        output=out_all,
        max_step=max_step,
        time_resolution=time_resolution,
        contact=contact,
    )
    rflat_all = basis.reshape(tau_all.size, -1)  # channels x harmonics
    rflat, yg = rflat_all[:n_data], yg_all[:n_data]
    target = data.y - yg
    if a_tau.size:  # weighted pseudo-samples: the fitted force at touchdown and toe off
        rflat = np.vstack([rflat, a_w * rflat_all[n_extra:]])
        target = np.concatenate([target, a_w * (a_y - yg_all[n_extra:])])
    free = list(FREE_MASSES)  # the mirrored masses reach the same extremes over a period
    strikes = (0.0, float(data.left_strike or 0.0)) if data.has_left else (0.0,)
    pulses = PulseRows(tau, data.outputs, a_tau, a_w, tau_all[n_data:n_extra], strikes, period)

    def solve(
        offset: float, diagnostics: bool = False
    ) -> tuple[float, ForceForm, LinearSolution, NDArray[np.float64], Any]:
        ff = _build_form(form, period, n_harmonics, offset)
        x = rflat @ ff.coeffs[:, free].reshape(ff.n_params, -1).T
        rows = []
        if zero_net_force:
            rows.append(ff.net_constraint())
        if symmetric_pelvis:
            rows.append(ff.odd_pelvis_constraint())
        z = _null_space(np.vstack(rows)) if rows else None
        cf = ff.coeffs[:, free]  # (p, 3, h): forces at the grid instants, (t, 3, p) -> rows
        fmat = (phi_grid @ cf.transpose(2, 1, 0).reshape(cf.shape[2], -1)).reshape(-1, ff.n_params)
        reg = functools.partial(
            solve_regularized, gram=ff.mean_square_gram(), regularization=regularization,
            null_basis=z, labels=ff.labels, diagnostics=diagnostics, force_matrix=fmat,
            force_bound=max_force,
        )  # fmt: skip
        sol, imp = (
            solve_with_impact(x, target, pulses, n_data, reg)
            if settings.impact
            else (reg(x, target), None)
        )
        fit = yg + x[:n_data] @ sol.theta
        if extra:
            x_all = rflat_all[n_data:n_extra] @ ff.coeffs[:, free].reshape(ff.n_params, -1).T
            fit = np.concatenate([fit, yg_all[n_data:n_extra] + x_all @ sol.theta])
        fit = fit + pulses.added(imp)[: fit.size]
        return float(np.sum((data.y - fit[:n_data]) ** 2)), ff, sol, fit, imp

    if form == "fourier":
        rss, ff, sol, fit, imp = solve(0.0, final)
        return rss, ff, sol, schedule, fit, imp
    cand = list(offsets) if offsets is not None else list(np.linspace(0, period / 4, 9)[:-1])
    results = [solve(o) for o in cand]
    best = int(np.argmin([r[0] for r in results]))
    if offsets is None:  # refine the scan's best
        step = period / 32
        res = sopt.minimize_scalar(
            lambda o: solve(o)[0],
            bounds=(cand[best] - step, cand[best] + step),
            method="bounded",
            options={"xatol": 1e-4},
        )
        refined = solve(float(res.x))
        if refined[0] < results[best][0]:
            results.append(refined)
            best = len(results) - 1
    rss, ff, sol, fit, imp = results[best]
    if final:
        rss, ff, sol, fit, imp = solve(ff.pulse_offset, True)
    return rss, ff, sol, schedule, fit, imp
