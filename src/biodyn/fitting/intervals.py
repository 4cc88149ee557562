"""Profile-likelihood intervals of a fit: :func:`profile_intervals`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from biodyn.errors import BiodynError
from biodyn.fitting.objective import ObjectiveData
from biodyn.fitting.refinement import _Problem, _scales
from biodyn.fitting.result import FitResult
from biodyn.io.curves import MeasuredCurves, read_curves
from biodyn.model import Model

__all__ = ["profile_intervals"]

FloatArray = NDArray[np.float64]


#: two-sided 95 % normal quantile; the profile threshold is this squared (chi^2_1 at 0.95)
_Z95 = 1.959963984540054


def _profile_one(
    problem: _Problem,
    x_hat: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    k: int,
    scale: dict[str, float],
    s_min: float,
    threshold: float,
    first_step: float,
    points: int,
    max_nfev: int,
) -> dict[str, Any]:
    """Profile of parameter ``k`` (log10) on both sides of ``x_hat``; see :func:`profile_intervals`."""
    others = np.array([i for i in range(x_hat.size) if i != k], dtype=np.intp)
    out: dict[str, Any] = {"threshold": threshold, "log10": [float(x_hat[k])], "signed_root": [0.0]}
    lowest = [float("inf")]

    def root_at(target: float, start: FloatArray) -> tuple[float, FloatArray]:
        """Signed-root magnitude with parameter k fixed at ``target``, others re-fitted."""
        base = problem.full(x_hat)[0]
        base[problem.free_idx[k]] = 10.0**target
        sub = _Problem(problem.model, problem.data, problem.weights, base,
                       problem.free_idx[others], problem.form)  # fmt: skip

        def fun(z: FloatArray) -> FloatArray:
            ra, rt = sub.raw_residuals(z)
            return sub.stacked(ra, rt, scale)[0]

        def jac(z: FloatArray) -> FloatArray:
            _, _, ja, jt = sub.jacobians(z)
            return sub.stacked(ja.T, jt.T, scale).T

        z0 = np.clip(start, lo[others] + 1e-12, hi[others] - 1e-12)
        res = least_squares(fun, z0, jac=jac, bounds=(lo[others], hi[others]), method="trf",
                            x_scale="jac", max_nfev=max_nfev)  # fmt: skip
        s = float(np.sum(res.fun**2))
        lowest[0] = min(lowest[0], s)
        out["log10"].append(target)
        return math.sqrt(max(s - s_min, 0.0) / threshold), res.x

    for side, bound in ((-1, lo[k]), (+1, hi[k])):
        z_prev, d_prev = 0.0, 0.0
        nuis_prev = x_hat[others].copy()
        status, limit = "open", float("nan")
        d = first_step
        for _ in range(points):
            target = float(np.clip(x_hat[k] + side * d, lo[k], hi[k]))
            d = abs(target - x_hat[k])
            root, nuis = root_at(target, nuis_prev)
            out["signed_root"].append(side * root)
            if root >= 1.0:
                # bracketed: bisect while the far point is well past the threshold (a profile
                # that turns steeply), then interpolate the signed root, which is close to
                # linear in the parameter near the limit
                for _ in range(4):
                    if root <= 1.5:
                        break
                    mid = 0.5 * (d_prev + d)
                    r_mid, n_mid = root_at(float(x_hat[k] + side * mid), nuis_prev)
                    out["signed_root"].append(side * r_mid)
                    if r_mid >= 1.0:
                        d, root = mid, r_mid
                    else:
                        d_prev, z_prev, nuis_prev = mid, r_mid, n_mid
                d_cross = d_prev + (1.0 - z_prev) * (d - d_prev) / (root - z_prev)
                status, limit = "crossed", float(x_hat[k] + side * d_cross)
                break
            z_prev, d_prev, nuis_prev = root, d, nuis
            if target in (lo[k], hi[k]):
                status, limit = "bound", float(bound)
                break
            d *= 2.0
        out["lower" if side < 0 else "upper"] = limit
        out["lower_status" if side < 0 else "upper_status"] = status
    order = np.argsort(out["log10"], kind="stable")
    out["log10"] = [float(out["log10"][i]) for i in order]
    out["signed_root"] = [float(out["signed_root"][i]) for i in order]
    out["lower_objective_found"] = bool(lowest[0] < s_min * (1 - 1e-6))
    return out


def _profile(
    problem: _Problem,
    x_hat: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    se: FloatArray,
    names: Sequence[str],
    free: Sequence[str],
    points: int,
    max_nfev: int,
    z: float = _Z95,
) -> dict[str, dict[str, Any]]:
    r_am, r_t, j_am, j_t = problem.jacobians(x_hat)
    scale = _scales(problem, r_am, r_t)
    s_min = float(np.sum(problem.stacked(r_am, r_t, scale) ** 2))
    m = 2 * sum(r.size for g, r in (("am", r_am), ("T", r_t)) if g in scale)
    sigma2 = s_min / max(m - x_hat.size, 1)
    # model-based curvature A = sum_g s_g^2 J_g^T J_g over the parameters with a finite SE
    fin = np.isfinite(se) & (se > 0)
    a_inv_diag = np.full(x_hat.size, np.nan)
    kk = np.nonzero(fin)[0]
    if kk.size:
        a = np.zeros((kk.size, kk.size))
        for g, j in (("am", j_am), ("T", j_t)):
            if g in scale:
                jr = np.vstack([j.real, j.imag])[:, kk]
                a += scale[g] ** 2 * (jr.T @ jr)
        a_inv_diag[kk] = np.diag(np.linalg.pinv(a))
    out: dict[str, dict[str, Any]] = {}
    for name in names:
        k = list(free).index(name)
        if fin[k] and a_inv_diag[k] > 0:
            # robust adjustment (Royall and Tsou 2003): the threshold z^2 V_kk / (A^-1)_kk makes the
            # profile interval equal to the sandwich interval where the profile is quadratic
            thr = z**2 * se[k] ** 2 / a_inv_diag[k]
            kind = "robust-adjusted"
            step = z * se[k]
        else:
            thr = z**2 * sigma2
            kind = "pooled variance"
            step = 0.25
        step = float(np.clip(step, 1e-3, 1.0))
        prof = _profile_one(problem, x_hat, lo, hi, k, scale, s_min, thr, step, points, max_nfev)
        prof["threshold_kind"] = kind
        prof["z"] = z
        out[name] = prof
    return out


def profile_intervals(
    result: FitResult,
    model: Model,
    data: MeasuredCurves | str | Path,
    names: Sequence[str] | None = None,
    *,
    points: int = 5,
    max_nfev: int = 20,
    level: float = 0.95,
) -> dict[str, dict[str, Any]]:
    """Profile-likelihood intervals (default 95 %) of fitted parameters (log10), after a fit.

    For each parameter in ``names`` (default: all free ones) its ``log10`` is fixed at points
    stepping away from the fit on either side (first step ``1.96 se`` or 0.25 decades, doubled
    each time, at most ``points`` per side, never past the search bound) and the other free
    parameters are re-fitted by least squares (warm-started from the previous point, at most
    ``max_nfev`` iterations: a coarse profile). The sum of squares ``S`` is that of the
    refinement, the residual groups scaled as at the optimum (for eq 3 as printed those scales
    make ``S`` locally equivalent to eq 3; for the quadratic form ``S`` is eq 3 squared). The
    limit is where the signed root ``sqrt((S - S_min) / threshold)`` reaches 1 (interpolated
    linearly between the two points that bracket it).

    The threshold is ``1.96^2 V_kk / (A^-1)_kk`` (``V`` the sandwich covariance, ``A`` the
    model-based curvature), the robust adjustment of Royall and Tsou (2003): the profile
    interval then equals the linearized one where the profile is quadratic, and follows the
    objective where it is not. Parameters without a finite linearized SE (at a bound, or in a
    direction the data do not resolve) use ``1.96^2 sigma^2``, ``sigma^2 = S_min / (m - p)`` (the
    classical likelihood-ratio interval of nonlinear least squares).

    Returns
    -------
    dict
        Per parameter: ``lower``, ``upper`` (log10; NaN when ``open``), ``lower_status`` and
        ``upper_status`` (``"crossed"``, ``"bound"`` -- the profile stays below the threshold up
        to the search bound -- or ``"open"`` -- not reached within ``points`` steps), the
        profile points ``log10`` and ``signed_root``, ``threshold``, ``threshold_kind`` and
        ``lower_objective_found`` (the profile met a lower objective than the fit: the fit was
        not at the minimum).
    """
    w = result.weights
    curves = data if isinstance(data, MeasuredCurves) else read_curves(data, model.output_names)
    fdata = ObjectiveData.from_curves(
        curves, model.output_names, use_t=w.w_T > 0, use_am=w.w_am > 0
    )
    specs = {s.name: s for s in model.parameter_specs}
    free = tuple(result.free)
    names = free if names is None else tuple(names)
    bad = [n for n in names if n not in free]
    if bad:
        raise BiodynError(f"{bad[0]!r} was not fitted; profile one of: {', '.join(free)}")
    if int(points) != points or points < 1:
        raise BiodynError(f"points must be an integer >= 1; got {points}")
    if not 0 < level < 1:
        raise BiodynError(f"level must lie between 0 and 1; got {level}")
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + level / 2))
    free_idx = np.array([model.parameter_names.index(n) for n in free], dtype=np.intp)
    lo = np.log10([specs[n].lower for n in free])
    hi = np.log10([specs[n].upper for n in free])
    problem = _Problem(model, fdata, w, result.params.astype(float), free_idx,
                       result.objective_form)  # fmt: skip
    x = np.clip(np.log10(result.params[free_idx]), lo, hi)
    return _profile(problem, x, lo, hi, result.se_log10, names, free, int(points), max_nfev, z)
