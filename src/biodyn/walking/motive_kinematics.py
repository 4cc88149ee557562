"""Motive forces from the ground force and the body kinematics together (issue 21).

A ground reaction force alone leaves most of walk7's motive forces to the regularization
(:mod:`biodyn.walking.identifiability`): the record fixes about 19 of 50 combinations. Marker
trajectories add the vertical motion of the bodies (:func:`biodyn.io.markers.body_heights`),
and the bodies' displacements are affine in the same force parameters as the ground force,
``y_b = y_b,gravity + Y_b theta`` (the periodic steady state of the same equations of motion,
one batched run of the exact integrator). :func:`fit_with_kinematics` solves the stacked
least-squares problem

    minimize  sum_i (T_i - T_model,i)^2                                (ground force, N)
            + s^2 sum_b sum_k (z_b,k - y_b,k)^2                        (heights, m; centred)
            + lam^2 P(theta)                                           (the same penalty)

with the force fit's form, constraints, contact anchors, force bound and rule for ``lam``.
Each body's heights are centred over the stride on both sides (the model's coordinates are
measured from the unloaded position, the markers from the lab floor: a constant offset is not
information). The kinematic weight is ``s = (sigma_F / sigma_z) sqrt(n_F / n_z)``: both blocks
weigh as their mean-square residual in units of a stated uncertainty, :data:`SIGMA_FORCE_N`
= 20 N for the ground force (about the force-only fits' own RMS misfit on real records,
11.6-28.5 N) and :data:`SIGMA_HEIGHT_M` = 5 mm for a body height from markers (soft-tissue
motion of the pelvis and thigh markers and the segment-centre rule).

The force ranges with and without kinematics (:func:`force_ranges`) use the rule of the
identifiability block: the peaks ``max |F|`` (body weights) over the regularization path, among
the weights within the force bound whose R^2 over all the rows of the solve stays within
:data:`~biodyn.walking.identifiability.R2_TOLERANCE` of the best (with kinematics the rows are
the ground force and the weighted heights, and R^2 is their weighted residual over their total
weighted sum of squares). Without kinematics this is exactly the block's ``force_range_bw``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from biodyn.errors import BiodynError
from biodyn.io.markers import BODIES, BodyHeights
from biodyn.results import DataMixin, require_pandas, table_dataset
from biodyn.walking.identifiability import FORCE_INDEX, _admissible
from biodyn.walking.motive_forms import FREE_MASSES, channel_patterns, harmonics
from biodyn.walking.motive_linear import FORCE_GRID, _anchors, basis_forces, regression
from biodyn.walking.motive_solve import LinearSolution, _null_space, solve_regularized
from biodyn.walking.simulation import periodic_response

__all__ = [
    "SIGMA_FORCE_N",
    "SIGMA_HEIGHT_M",
    "KinematicFit",
    "RecordKinematics",
    "body_regression",
    "fit_with_kinematics",
    "force_ranges",
    "record_kinematics",
    "record_kinematics_all",
]

#: Uncertainty of a ground-force sample against the model (N): the weight of the force rows.
SIGMA_FORCE_N = 20.0
#: Uncertainty of a body height from markers (m): the weight of the kinematic rows.
SIGMA_HEIGHT_M = 0.005


def body_regression(
    system: Any,
    schedule: Any,
    tau: NDArray[np.float64],
    period: float,
    n_harmonics: int,
    bodies: Sequence[int],
    *,
    max_step: float | None = 0.002,
    time_resolution: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Periodic displacements (m) of ``bodies`` under gravity and per unit Fourier force.

    The kinematic counterpart of :func:`biodyn.walking.motive_linear.regression` (same basis
    forces, same run): returns ``y_gravity`` (n_t, n_b) and ``basis`` (n_t, n_b, n_ch, 2N+1).
    """
    tau = np.asarray(tau, dtype=float)
    if time_resolution is not None:
        tau = np.round(tau / time_resolution) * time_resolution
    pat = channel_patterns(n_harmonics, system.n)
    h, n_ch = 2 * n_harmonics + 1, pat.shape[0]
    uniq, inv = np.unique(np.mod(tau, period), return_inverse=True)

    forces = basis_forces(system, schedule, period, n_harmonics, pat)
    resp = periodic_response(
        system, schedule, uniq + schedule.start, forces, gravity=False, max_step=max_step
    )
    d = resp.displacement[:, inv.reshape(-1), :][:, :, list(bodies)]  # (1 + n_ch*h, n_t, n_b)
    basis = np.moveaxis(d[1:].reshape(n_ch, h, tau.size, len(bodies)), (2, 3), (0, 1))
    return d[0], basis


def _peaks(fit: Any, theta: NDArray[np.float64]) -> NDArray[np.float64]:
    """Peak |F| (N) of every force (F3..F7) for each parameter row of ``theta``."""
    ff = fit.form
    phi = harmonics(np.linspace(0.0, ff.period, 241), ff.period, ff.n_harmonics)
    forces = np.einsum("kp,pjh,th->ktj", np.atleast_2d(theta), ff.coeffs, phi, optimize=True)
    return np.abs(forces[:, :, [FORCE_INDEX[k] for k in FORCE_INDEX]]).max(axis=1)


def force_ranges(
    fit: Any, theta: NDArray[np.float64], r2: NDArray[np.float64]
) -> dict[str, list[float]]:
    """Per force, ``[lo, hi]`` of its peak (body weights) over the admissible path weights.

    ``theta`` (n_lam, p) are the path's solutions (the chosen one last: it always counts) and
    ``r2`` their R^2 over every row of the solve, ``1 - RSS / SS``: the weighted residual
    over the data's total sum of squares about the mean (ground force; with kinematics plus
    the weighted centred heights). A weight is admissible when its forces respect the bound and
    its R^2 is within :data:`~biodyn.walking.identifiability.R2_TOLERANCE` of the best
    admissible one, the rule of :func:`biodyn.walking.identifiability.identifiability`.
    """
    peaks = _peaks(fit, theta)
    acc = _admissible(peaks.max(axis=1), np.asarray(r2, dtype=float), fit.max_force_bound_n)
    sel = peaks[acc] / float(fit.body_weight_n)
    return {k: [float(sel[:, i].min()), float(sel[:, i].max())] for i, k in enumerate(FORCE_INDEX)}


@dataclass(frozen=True, eq=False)
class KinematicFit(DataMixin):
    """The motive forces identified from the ground force and the heights together.

    Attributes
    ----------
    theta : ndarray
        Force parameters (the force fit's form).
    solution : LinearSolution
        The stacked solve (its path is the joint regularization path).
    bodies : tuple of str
        The bodies whose heights were used.
    r2_force : float
        R^2 of the joint fit's ground force over every fitted sample (T1, and T2 when measured;
        the force fit's own, recomputed on the same samples: ``r2_force_only``).
    r2_heights : dict
        Per body, the R^2 of its height (about its mean over the stride).
    rms_height_mm : dict
        Per body, the RMS height error (mm).
    force_range_bw, force_range_bw_force_only : dict
        The force ranges with and without kinematics (:func:`force_ranges`).
    max_force_bw : float
        Largest motive force of the joint fit (body weights).
    n_height_samples : int
        Kinematic rows (frames x bodies).
    weight : float
        The kinematic row weight ``s`` (N/m).
    sigma_force_n, sigma_height_m : float
        The stated uncertainties behind it.
    rules : dict
        Per body used, how its centre was placed (:func:`biodyn.io.markers.body_heights`).
    dropped : dict
        Bodies the markers place but not over the whole stride (a gap), and why (JSON
        ``dropped_bodies``); naming such a body in ``bodies`` is refused instead.
    """

    theta: NDArray[np.float64]
    solution: LinearSolution = field(repr=False)
    bodies: tuple[str, ...]
    r2_force: float
    r2_force_only: float
    r2_heights: dict[str, float]
    rms_height_mm: dict[str, float]
    force_range_bw: dict[str, list[float]]
    force_range_bw_force_only: dict[str, list[float]]
    max_force_bw: float
    n_height_samples: int
    weight: float
    sigma_force_n: float
    sigma_height_m: float
    rules: dict[str, str] = field(default_factory=dict)
    dropped: dict[str, str] = field(default_factory=dict)

    def shrink(self) -> dict[str, float]:
        """Per force, the width of its range with kinematics over the width without."""
        out = {}
        for k, (lo, hi) in self.force_range_bw.items():
            lo0, hi0 = self.force_range_bw_force_only[k]
            out[k] = float((hi - lo) / (hi0 - lo0)) if hi0 > lo0 else float("nan")
        return out

    def to_pandas(self) -> Any:
        """One row per motive force: its range (body weights) with and without the heights
        (``lo_bw``, ``hi_bw``, ``lo_bw_force_only``, ``hi_bw_force_only``) and the width ratio;
        ``df.attrs`` keep the fit's scalars and per-body R^2 and RMS (``to_dict``'s values)."""
        pd = require_pandas()
        ratio = self.shrink()
        rows = [
            (k, lo, hi, *self.force_range_bw_force_only[k], ratio[k])
            for k, (lo, hi) in self.force_range_bw.items()
        ]
        cols = ["force", "lo_bw", "hi_bw", "lo_bw_force_only", "hi_bw_force_only", "width_ratio"]
        df = pd.DataFrame(rows, columns=cols)
        info = self.to_dict()
        for key in ("force_range_bw", "force_range_bw_force_only", "range_width_ratio"):
            info.pop(key)
        df.attrs.update(info)
        return df

    def to_xarray(self) -> Any:
        """:meth:`to_pandas` as a Dataset over ``force`` (ranges in body weights)."""
        return table_dataset("KinematicFit", self.to_pandas(), ["force"])

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON values (the ``kinematics`` block of ``biodyn motive-forces --markers``)."""
        return {
            "bodies": list(self.bodies),
            "rules": dict(self.rules),
            "dropped_bodies": dict(self.dropped),
            "r2_force": self.r2_force,
            "r2_force_only": self.r2_force_only,
            "r2_heights": dict(self.r2_heights),
            "rms_height_mm": dict(self.rms_height_mm),
            "force_range_bw": self.force_range_bw,
            "force_range_bw_force_only": self.force_range_bw_force_only,
            "range_width_ratio": self.shrink(),
            "max_force_bw": self.max_force_bw,
            "effective_parameters": float(self.solution.effective_dof),
            "n_height_samples": self.n_height_samples,
            "sigma_force_n": self.sigma_force_n,
            "sigma_height_m": self.sigma_height_m,
            "kinematic_weight_n_per_m": self.weight,
            "regularization": self.solution.rule,
        }


def fit_with_kinematics(
    fit: Any,
    heights: BodyHeights,
    start: float,
    *,
    bodies: Sequence[str] | None = None,
    sigma_force_n: float = SIGMA_FORCE_N,
    sigma_height_m: float = SIGMA_HEIGHT_M,
    lead_foot: str = "right",
) -> KinematicFit:
    """Identify the motive forces of one stride from its ground force and the bodies' heights.

    Parameters
    ----------
    fit : MotiveFit
        The force-only fit of the stride (its model, form, constraints, schedule, contact
        anchors, bound and regularization rule are kept).
    heights : BodyHeights
        Body heights from markers (:func:`biodyn.io.markers.body_heights`), on the record's
        clock.
    start : float
        The stride's right heel strike on that clock (s).
    bodies : sequence of str, optional
        Which bodies to use (names of :data:`biodyn.io.markers.BODIES`); default every
        estimated one.
    sigma_force_n, sigma_height_m : float
        The stated uncertainties that weigh the two blocks (module docstring).
    lead_foot : {"right", "left"}
        The real foot of the fit's T1 (the model's right foot):
        :func:`~biodyn.walking.record_events.lead_foot` makes the foot that lands first T1, so
        after a left lead the model's right thigh and leg are the subject's left ones, and
        their heights are fitted so (the names reported stay the subject's).
        :func:`record_kinematics` passes the analysis' own.
    """
    if fit.options.get("contact", "switched") != "switched":
        raise BiodynError(
            "kinematics are fitted with the switched contact only (with zero-force contact the "
            "body's height drifts over a period); got contact="
            f"{fit.options.get('contact')!r}"
        )
    if fit.options.get("impact_pulse"):
        raise BiodynError(
            "kinematics are not fitted together with the impact pulse (impact_pulse / "
            "--impact-pulse): fit the markers without it"
        )
    if not (sigma_force_n > 0 and sigma_height_m > 0):
        raise BiodynError(
            f"sigma_force_n and sigma_height_m must be positive; got {sigma_force_n}, "
            f"{sigma_height_m}"
        )
    if lead_foot not in ("right", "left"):
        raise BiodynError(f"lead_foot must be 'right' or 'left'; got {lead_foot!r}")
    per = fit.period_s
    use = list(heights.estimated) if bodies is None else _body_indices(bodies, heights)
    inside = (heights.t >= start) & (heights.t < start + per)
    z = heights.height[inside][:, use]
    good = np.isfinite(z).all(axis=0)
    dropped = {
        BODIES[b]: f"markers missing in {int(np.sum(~np.isfinite(z[:, i])))} of {z.shape[0]} "
        "frames of the stride"
        for i, b in enumerate(use)
        if not good[i]
    }
    if dropped and bodies is not None:
        raise BiodynError(f"bodies: {'; '.join(f'{k}: {v}' for k, v in dropped.items())}")
    use = [b for b, g in zip(use, good, strict=True) if g]
    z = z[:, good]
    if not use or z.shape[0] < 4:
        raise BiodynError(
            f"no body height over the stride {start:.3f}-{start + per:.3f} s: the markers "
            f"cover {heights.t[0]:.3f}-{heights.t[-1]:.3f} s (the marker and force files "
            "must share one clock)"
        )
    xf, tf, xa, ta = _force_rows(fit)
    model = [_SIDES.get(b, b) for b in use] if lead_foot == "left" else use
    xk, tk = _height_rows(fit, heights.t[inside] - start, z, model)
    xk2, tk2 = xk.transpose(1, 0, 2).reshape(-1, xk.shape[2]), tk.T.reshape(-1)
    s = float(sigma_force_n / sigma_height_m * np.sqrt(tf.size / tk2.size))
    x = np.vstack([xf, xa, s * xk2])
    y = np.concatenate([tf, ta, s * tk2])
    sol = _solve(fit, x, y)
    assert sol.path is not None
    path_j = np.vstack([sol.path.theta, sol.theta[None, :]])
    sst_f = float(np.sum((fit.data.y - fit.data.y.mean()) ** 2))  # as the identifiability block
    sst_j = sst_f + s**2 * float(np.sum((z - z.mean(axis=0)) ** 2))
    r2_j = 1.0 - np.sum((y[None, :] - path_j @ x.T) ** 2, axis=1) / sst_j
    p0 = fit.solution.path
    path_0 = fit.theta[None, :] if p0 is None else np.vstack([p0.theta, fit.theta[None, :]])
    x0, y0 = np.vstack([xf, xa]), np.concatenate([tf, ta])
    r2_0 = 1.0 - np.sum((y0[None, :] - path_0 @ x0.T) ** 2, axis=1) / sst_f
    names = tuple(BODIES[b] for b in use)
    res_k = tk - xk @ sol.theta  # (n_k, n_b)
    zc = z - z.mean(axis=0)
    r2_b = 1.0 - np.sum(res_k**2, axis=0) / np.sum(zc**2, axis=0)
    rms_b = np.sqrt(np.mean(res_k**2, axis=0)) * 1e3
    return KinematicFit(
        theta=sol.theta,
        solution=sol,
        bodies=names,
        r2_force=float(1.0 - np.sum((tf - xf @ sol.theta) ** 2) / sst_f),
        r2_force_only=float(1.0 - np.sum((tf - xf @ fit.theta) ** 2) / sst_f),
        r2_heights={n: float(v) for n, v in zip(names, r2_b, strict=True)},
        rms_height_mm={n: float(v) for n, v in zip(names, rms_b, strict=True)},
        force_range_bw=force_ranges(fit, path_j, r2_j),
        force_range_bw_force_only=force_ranges(fit, path_0, r2_0),
        max_force_bw=float(_peaks(fit, sol.theta).max() / fit.body_weight_n),
        n_height_samples=int(tk2.size),
        weight=s,
        sigma_force_n=float(sigma_force_n),
        sigma_height_m=float(sigma_height_m),
        rules={k: v for k, v in heights.rules.items() if k in names},
        dropped=dropped,
    )


#: The model's body on the other side (index in BODIES): after a left lead, the subject's left
#: thigh and leg are the model's right (T1) ones, and the right ones its left.
_SIDES = {3: 4, 4: 3, 5: 6, 6: 5}


def _body_indices(bodies: Sequence[str], heights: BodyHeights) -> list[int]:
    """Indices of the named bodies, each known and placed by the markers."""
    out = []
    for b in bodies:
        if b not in BODIES:
            raise BiodynError(f"bodies: {b!r} is not one of walk7's bodies ({', '.join(BODIES)})")
        if BODIES.index(b) not in heights.estimated:
            placed = ", ".join(BODIES[j] for j in heights.estimated)
            raise BiodynError(f"bodies: the markers do not place the {b} (they place {placed})")
        out.append(BODIES.index(b))
    return out


def _param_map(ff: Any) -> NDArray[np.float64]:
    """Matrix mapping the driven channels' Fourier coefficients to the form's parameters."""
    return np.asarray(ff.coeffs[:, list(FREE_MASSES)].reshape(ff.n_params, -1).T)


def _force_rows(fit: Any) -> tuple[NDArray[np.float64], ...]:
    """Ground-force rows and targets, and the contact anchors' (weighted), as the fit's own."""
    per, ff, data, opt = fit.period_s, fit.form, fit.data, fit.options
    a_tau, a_y, a_w = _anchors(data, float(opt.get("contact_anchor") or 0.0))
    tau_f = np.concatenate([np.mod(data.tau, per), a_tau])
    out_f = np.concatenate([data.outputs, np.zeros(a_tau.size, dtype=np.intp)])
    yg, basis = regression(
        fit.system, fit.schedule, tau_f, per, ff.n_harmonics, output=out_f,
        max_step=opt.get("max_step"), time_resolution=opt.get("time_resolution"),
        contact="switched",
    )  # fmt: skip
    x_all = basis.reshape(tau_f.size, -1) @ _param_map(ff)
    n_f = data.y.size
    return x_all[:n_f], data.y - yg[:n_f], a_w * x_all[n_f:], a_w * (a_y - yg[n_f:])


def _height_rows(
    fit: Any, tau: NDArray[np.float64], z: NDArray[np.float64], use: list[int]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centred height rows (n_k, n_b, p) and targets (n_k, n_b) of the bodies ``use``."""
    ff, opt = fit.form, fit.options
    gk, bk = body_regression(
        fit.system, fit.schedule, tau, fit.period_s, ff.n_harmonics, use,
        max_step=opt.get("max_step"), time_resolution=opt.get("time_resolution"),
    )  # fmt: skip
    xk = bk.reshape(tau.size, len(use), -1) @ _param_map(ff)
    return xk - xk.mean(axis=0), (z - z.mean(axis=0)) - (gk - gk.mean(axis=0))


def _solve(fit: Any, x: NDArray[np.float64], y: NDArray[np.float64]) -> LinearSolution:
    """The stacked solve with the force fit's constraints, penalty, bound and rule."""
    ff, opt, per = fit.form, fit.options, fit.period_s
    rows = [ff.net_constraint()] if opt.get("zero_net_force", True) else []
    if opt.get("symmetric_pelvis"):
        rows.append(ff.odd_pelvis_constraint())
    nb = _null_space(np.vstack(rows)) if rows else None
    phi_grid = harmonics(np.linspace(0.0, per, FORCE_GRID), per, ff.n_harmonics)
    cf = ff.coeffs[:, list(FREE_MASSES)]
    fmat = (phi_grid @ cf.transpose(2, 1, 0).reshape(cf.shape[2], -1)).reshape(-1, ff.n_params)
    return solve_regularized(
        x, y, ff.mean_square_gram(), regularization=cast(Any, opt.get("regularization", "lcurve")),
        null_basis=nb, labels=ff.labels, diagnostics=True, force_matrix=fmat,
        force_bound=fit.max_force_bound_n,
    )  # fmt: skip


def record_kinematics(
    analysis: Any, heights: BodyHeights, *, stride: int = 0, **kwargs: Any
) -> KinematicFit:
    """:func:`fit_with_kinematics` on one stride (default the first) of a
    :class:`~biodyn.walking.motive_record.RecordAnalysis`."""
    fits, wins = analysis.stride_fits, analysis.windows
    if not (0 <= stride < len(fits)) or len(wins) != len(fits):
        raise BiodynError(f"stride must be 0..{len(fits) - 1} of the analysis; got {stride}")
    kwargs.setdefault("lead_foot", analysis.options.get("lead_foot", "right"))
    return fit_with_kinematics(fits[stride], heights, wins[stride].start, **kwargs)


@dataclass(frozen=True, eq=False)
class RecordKinematics(DataMixin):
    """The joint fit of every stride of a record (:func:`record_kinematics_all`).

    Attributes
    ----------
    fits : tuple of KinematicFit
        One joint fit per stride the markers cover, in the record's order.
    strides : tuple of int
        The index of each fitted stride in the analysis (``analysis.stride_fits``).
    starts : tuple of float
        Each fitted stride's right heel strike (s, the record's clock).
    skipped : dict
        Strides that could not be fitted with the heights (index: why), e.g. no marker frame
        in them.
    """

    fits: tuple[KinematicFit, ...]
    strides: tuple[int, ...]
    starts: tuple[float, ...]
    skipped: dict[int, str] = field(default_factory=dict)

    def record_ranges(self) -> dict[str, Any]:
        """Over the record: per force the union of the strides' ranges (``[min lo, max hi]``,
        body weights) with and without kinematics, their width ratio, and the median of the
        strides' own width ratios (the union also holds the stride-to-stride variation)."""
        with_k = [f.force_range_bw for f in self.fits]
        without = [f.force_range_bw_force_only for f in self.fits]
        ratios = [f.shrink() for f in self.fits]
        out: dict[str, Any] = {"force_range_bw": {}, "force_range_bw_force_only": {}}
        out["range_width_ratio"], out["median_width_ratio"] = {}, {}
        for name in with_k[0]:
            lo = min(r[name][0] for r in with_k)
            hi = max(r[name][1] for r in with_k)
            lo0 = min(r[name][0] for r in without)
            hi0 = max(r[name][1] for r in without)
            out["force_range_bw"][name] = [lo, hi]
            out["force_range_bw_force_only"][name] = [lo0, hi0]
            out["range_width_ratio"][name] = (
                float((hi - lo) / (hi0 - lo0)) if hi0 > lo0 else (float("nan"))
            )
            out["median_width_ratio"][name] = float(np.median([r[name] for r in ratios]))
        return out

    def to_pandas(self) -> Any:
        """One row per fitted stride and motive force (``stride``: the index in the analysis,
        ``start_s``, and :meth:`KinematicFit.to_pandas`'s range columns); ``df.attrs`` keep
        ``n_strides`` and the skipped strides (JSON text)."""
        import json

        pd = require_pandas()
        parts = []
        for i, t0, f in zip(self.strides, self.starts, self.fits, strict=True):
            df = f.to_pandas()
            df.attrs = {}
            df.insert(0, "start_s", t0)
            df.insert(0, "stride", i)
            parts.append(df)
        out = pd.concat(parts, ignore_index=True)
        out.attrs = {
            "n_strides": len(self.fits),
            "skipped_strides": json.dumps({str(k): v for k, v in self.skipped.items()}),
        }
        return out

    def to_xarray(self) -> Any:
        """:meth:`to_pandas` as a Dataset over ``stride`` and ``force``."""
        return table_dataset("RecordKinematics", self.to_pandas(), ["stride", "force"])

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON values: the first fitted stride's block (``KinematicFit.to_dict``, as
        before every stride was fitted) with ``stride_index``, ``strides`` (one short block
        per fitted stride), ``record`` (:meth:`record_ranges`) and ``skipped_strides``."""
        out = self.fits[0].to_dict()
        out["stride_index"] = self.strides[0]
        keys = {"force_range_bw", "force_range_bw_force_only", "range_width_ratio", "r2_force"}
        keys |= {"r2_force_only", "r2_heights", "rms_height_mm", "max_force_bw"}
        out["strides"] = [
            {"stride": i, "start_s": t0, "bodies": list(f.bodies)}
            | {k: v for k, v in f.to_dict().items() if k in keys}
            for i, t0, f in zip(self.strides, self.starts, self.fits, strict=True)
        ]
        out["record"] = self.record_ranges() | {"n_strides": len(self.fits)}
        out["skipped_strides"] = {str(k): v for k, v in self.skipped.items()}
        return out


def record_kinematics_all(analysis: Any, heights: BodyHeights, **kwargs: Any) -> RecordKinematics:
    """:func:`fit_with_kinematics` on every stride of a
    :class:`~biodyn.walking.motive_record.RecordAnalysis` (the force-only fit's strides).

    A stride the heights cannot serve (no marker frame in it, a named body with a gap) is
    skipped with its reason; when no stride can be fitted the first stride's error is raised.
    """
    fits, wins = analysis.stride_fits, analysis.windows
    if not fits or len(wins) != len(fits):
        raise BiodynError(
            f"the analysis keeps {len(wins)} stride windows for {len(fits)} stride fits: "
            "kinematics need each stride's heel strike"
        )
    kwargs.setdefault("lead_foot", analysis.options.get("lead_foot", "right"))
    done, idx, starts, skipped = [], [], [], {}
    first_error: BiodynError | None = None
    for i, (fit, win) in enumerate(zip(fits, wins, strict=True)):
        try:
            done.append(fit_with_kinematics(fit, heights, win.start, **kwargs))
        except BiodynError as exc:
            first_error = first_error or exc
            skipped[i] = str(exc)
            continue
        idx.append(i)
        starts.append(float(win.start))
    if not done:
        assert first_error is not None
        raise first_error
    return RecordKinematics(tuple(done), tuple(idx), tuple(starts), skipped)
