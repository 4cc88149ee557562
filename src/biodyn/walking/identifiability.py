"""What a ground reaction force determines about the motive forces, and what it does not.

The regression of a motive-force fit, ``T = T_gravity + X theta``, is nearly singular (condition
numbers near 1e15 on one stride): the regularization weight and the force bound choose part of
the forces, the data the rest. :func:`identifiability` says which part, for one fit:

- ``singular_values`` of the regression in the penalty's standard form (descending) and
  ``effective_parameters``, the trace of the influence matrix at the chosen weight (how many
  combinations of the ``n_params`` free parameters the data fix);
- ``force_range_bw``: for each motive force F3..F7, the range of its peak ``max |F|`` (body
  weights) over the **regularization path**, among the weights whose forces respect the force
  bound and whose R^2 (all fitted samples) stays within :data:`R2_TOLERANCE` of the best such
  weight (the chosen weight always counts, so the fit's own peak lies in its range). Forces
  whose range is wide are chosen by the regularization, not by the record;
- ``feature_range_bw``: the same for combinations (the right limb F4 + F6, all four limb forces,
  F3 in double support) and ``determined``: the features whose range is narrow (relative width
  ``(hi - lo) / hi`` at most :data:`DETERMINED_WIDTH`).

:func:`stride_band` is the other band: the stride-to-stride bootstrap of the mean force
profile over a record's strides (time-normalized to the gait cycle).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DETERMINED_WIDTH",
    "FORCE_INDEX",
    "R2_TOLERANCE",
    "identifiability",
    "path_band",
    "stride_band",
]

#: R^2 (over every fitted sample) a weight of the path may lose against the best admissible one
#: and still count as explaining the record as well: 0.002 is about the stride-to-stride spread
#: of single-stride R^2 on the shipped record (0.9985-0.9997).
R2_TOLERANCE = 0.002
#: Relative width ``(hi - lo) / hi`` of a feature's range below which the record determines it.
DETERMINED_WIDTH = 0.2
#: The motive forces by name and walk7 coordinate (m3 pelvis, m4/m5 thighs, m6/m7 legs).
FORCE_INDEX = {"F3": 2, "F4": 3, "F5": 4, "F6": 5, "F7": 6}
_GRID = 241


def _admissible(
    peak: NDArray[np.float64], r2: NDArray[np.float64], bound: float | None
) -> NDArray[np.bool_]:
    """The path weights a range is taken over: ``peak`` (largest force, N) and ``r2`` of each
    path solution, the chosen fit last. A weight is admissible when its forces respect the
    ``bound`` (N; None: no bound) and its R^2 is within :data:`R2_TOLERANCE` of the best such
    weight; the chosen fit always is (its own peak lies in its range). Shared by this block and
    :func:`biodyn.walking.motive_kinematics.force_ranges`."""
    ok = np.ones(r2.size, dtype=bool) if bound is None else peak <= bound * (1 + 1e-9)
    ok[-1] = True
    accepted = ok & (r2 >= float(np.max(r2[ok])) - R2_TOLERANCE)
    accepted[-1] = True
    return np.asarray(accepted)


def _path_forces(fit: Any, n: int = _GRID) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Forces (n_lam, n, 7) in N along the path at ``n`` instants, and the accepted mask."""
    path = fit.solution.path
    tau = np.linspace(0.0, fit.form.period, n)
    from biodyn.walking.motive_forms import harmonics

    phi = harmonics(tau, fit.form.period, fit.form.n_harmonics)  # (n, h)
    if path is None:
        theta = np.asarray(fit.theta)[None, :]
        accepted = np.ones(1, dtype=bool)
    else:
        theta = path.theta
        y = fit.data.y
        sst = float(np.sum((y - y.mean()) ** 2))
        r2 = 1.0 - path.rss / sst
        bound = fit.max_force_bound_n
        theta = np.vstack([theta, fit.theta[None, :]])
        r2 = np.append(r2, 1.0 - fit.solution.rss / sst)
        forces = np.einsum("kp,pjh,th->ktj", theta, fit.form.coeffs, phi, optimize=True)
        return forces, _admissible(np.abs(forces).max(axis=(1, 2)), r2, bound)
    forces = np.einsum("kp,pjh,th->ktj", theta, fit.form.coeffs, phi, optimize=True)
    return forces, accepted


def _features(
    forces: NDArray[np.float64], double: NDArray[np.bool_]
) -> dict[str, NDArray[np.float64]]:
    """Peak |feature| (N) of every path solution: each force and three combinations."""
    out = {name: np.abs(forces[:, :, j]).max(axis=1) for name, j in FORCE_INDEX.items()}
    out["F4+F6"] = np.abs(forces[:, :, 3] + forces[:, :, 5]).max(axis=1)
    out["F4+F5+F6+F7"] = np.abs(forces[:, :, 3:7].sum(axis=2)).max(axis=1)
    if double.any():
        out["F3 in double support"] = np.abs(forces[:, double, 2]).max(axis=1)
    return out


def identifiability(fit: Any) -> dict[str, Any]:
    """The identifiability block of one :class:`~biodyn.walking.motive.MotiveFit` (plain JSON
    values; see the module docstring for every key)."""
    forces, accepted = _path_forces(fit)
    tau = np.linspace(0.0, fit.form.period, _GRID)
    double = np.asarray(fit.schedule.support_at(tau + fit.schedule.start)) == "double"
    weight = float(fit.body_weight_n)
    feats = _features(forces[accepted], double)
    ranges = {k: [float(v.min() / weight), float(v.max() / weight)] for k, v in feats.items()}
    determined = [
        k for k, (lo, hi) in ranges.items() if hi > 0 and (hi - lo) / hi <= DETERMINED_WIDTH
    ]
    sol = fit.solution
    return {
        "singular_values": [float(v) for v in sol.singular_values],
        "effective_parameters": float(sol.effective_dof),
        "n_params": int(np.size(sol.singular_values)),
        "force_range_bw": {k: ranges[k] for k in FORCE_INDEX},
        "feature_range_bw": {k: v for k, v in ranges.items() if k not in FORCE_INDEX},
        "determined": determined,
        "not_determined": [k for k in ranges if k not in determined],
        "r2_tolerance": R2_TOLERANCE,
        "determined_width": DETERMINED_WIDTH,
        "n_path_weights": int(accepted.sum()),
    }


def path_band(fit: Any, n: int = _GRID) -> dict[str, NDArray[np.float64]]:
    """Per force (F3..F7): the instant-by-instant envelope (N) of the accepted path solutions,
    ``{"tau": (n,), "F3": (2, n) [low, high], ...}``, for the bands figure."""
    forces, accepted = _path_forces(fit, n)
    acc = forces[accepted]
    out: dict[str, NDArray[np.float64]] = {"tau": np.linspace(0.0, fit.form.period, n)}
    for name, j in FORCE_INDEX.items():
        out[name] = np.vstack([acc[:, :, j].min(axis=0), acc[:, :, j].max(axis=0)])
    return out


def stride_band(
    fits: Sequence[Any], *, n_boot: int = 1000, level: float = 0.95, seed: int = 0, n: int = 101
) -> dict[str, Any]:
    """Stride-to-stride bootstrap of the mean motive-force profile over the gait cycle.

    Every fit's forces at ``n`` points from 0 to 100 % of its period (body weights); strides
    are resampled with replacement ``n_boot`` times and the mean profile of each resample
    taken: the band is its central ``level`` interval at each point. Also the spread of the
    peaks over the strides (``stride_peak_range_bw``).
    """
    prof = np.stack(
        [f.form.forces(f.theta, np.linspace(0.0, f.form.period, n)) / f.body_weight_n for f in fits]
    )  # (n_strides, n, 7)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, prof.shape[0], size=(n_boot, prof.shape[0]))
    means = prof[idx].mean(axis=1)  # (n_boot, n, 7)
    a = (1 - level) / 2
    lo, hi = np.quantile(means, [a, 1 - a], axis=0)
    peaks = np.abs(prof).max(axis=1)  # (n_strides, 7)
    return {
        "percent": np.linspace(0.0, 100.0, n),
        "mean": prof.mean(axis=0),
        "low": lo,
        "high": hi,
        "level": level,
        "n_strides": int(prof.shape[0]),
        "stride_peak_range_bw": {
            k: [float(peaks[:, j].min()), float(peaks[:, j].max())] for k, j in FORCE_INDEX.items()
        },
    }
