"""Spread of a phase over Monte Carlo draws, honestly: circular statistics and the branch problem.

The paper summarizes the spread of the transmissibility phase by a coefficient of variation,
SD / |mean| (eqs 14-15 as read in ``docs/montecarlo.md``). For an angle that number depends on
the branch the phases are written on: the same draws written in (-pi, pi] or shifted by a full
turn give the same SD but a different mean, hence a different COV (:func:`branch_cov`), and it
explodes where the nominal phase is near zero. Two statistics that do not have that problem are
given beside it:

- the **circular SD** ``sqrt(-2 ln R)`` with ``R = |mean(exp(i phi))|`` (rad; degrees too), which
  is the same on every branch and equals the SD for a wrapped normal spread;
- the **COV restricted to the cells whose nominal lag exceeds a threshold** (0.5 rad by default),
  where SD / |mean| is a meaningful relative spread.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import BiodynError

__all__ = [
    "DEFAULT_LAG_THRESHOLD",
    "RestrictedCov",
    "branch_cov",
    "circular_mean",
    "circular_sd",
    "circular_sd_from_resultant",
    "restricted_cov",
]

FloatArray = NDArray[np.float64]

#: rad: cells whose nominal phase lag exceeds this enter the restricted COV
DEFAULT_LAG_THRESHOLD = 0.5


def circular_sd_from_resultant(r: ArrayLike) -> FloatArray:
    """``sqrt(-2 ln R)`` (rad) from the mean resultant length ``R`` in [0, 1]."""
    r = np.asarray(r, dtype=float)
    if np.any((r < 0) | (r > 1 + 1e-12)):
        raise BiodynError("mean resultant length must be in [0, 1]")
    with np.errstate(divide="ignore"):
        return np.sqrt(-2.0 * np.log(np.minimum(r, 1.0)))  # r < 0 refused above


def circular_sd(phases: ArrayLike, axis: int = 0) -> FloatArray:
    """Circular SD (rad) of angles along ``axis``: the same whatever branch they are written on."""
    z = np.exp(1j * np.asarray(phases, dtype=float))
    return circular_sd_from_resultant(np.abs(z.mean(axis=axis)))


def circular_mean(phases: ArrayLike, axis: int = 0) -> FloatArray:
    """Mean direction (rad, in (-pi, pi]) of angles along ``axis``."""
    return np.angle(np.exp(1j * np.asarray(phases, dtype=float)).mean(axis=axis))


def branch_cov(phases: ArrayLike, axis: int = 0, turns: ArrayLike = (0, -1)) -> FloatArray:
    """SD / |mean| of the same angles shifted by whole turns: one row per entry of ``turns``.

    The angles are first brought to (-pi, pi] around their circular mean, then shifted by
    ``2 pi turns``; the SD is the same on every row, the COV is not.
    """
    ph = np.asarray(phases, dtype=float)
    mu = np.expand_dims(circular_mean(ph, axis=axis), axis)
    rel = np.angle(np.exp(1j * (ph - mu)))
    base = mu + rel
    out = []
    for k in np.atleast_1d(np.asarray(turns, dtype=float)):
        x = base + 2 * np.pi * k
        with np.errstate(divide="ignore", invalid="ignore"):
            out.append(np.std(x, axis=axis, ddof=1) / np.abs(np.mean(x, axis=axis)))
    return np.array(out)


@dataclass(frozen=True)
class RestrictedCov:
    """Mean and SD of a COV table over the cells whose nominal lag exceeds ``threshold_rad``.

    Attributes
    ----------
    threshold_rad : float
    mask : ndarray of bool
        The cells kept (same shape as the table).
    n_cells : int
    mean, sd : float
        Over the kept cells (NaN if none; SD with ddof=1, NaN for one cell).
    """

    threshold_rad: float
    mask: NDArray[np.bool_]
    n_cells: int
    mean: float
    sd: float

    def to_dict(self) -> dict[str, Any]:
        """Plain values (NaN as None)."""

        def f(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        return {
            "threshold_rad": self.threshold_rad,
            "n_cells": self.n_cells,
            "mean": f(self.mean),
            "sd": f(self.sd),
            "cells": self.mask.tolist(),
        }


def restricted_cov(
    cov: ArrayLike, nominal_phase: ArrayLike, threshold_rad: float = DEFAULT_LAG_THRESHOLD
) -> RestrictedCov:
    """The COV over the cells whose nominal lag ``-phase`` exceeds ``threshold_rad``.

    Parameters
    ----------
    cov : array_like
        A COV table (e.g. ``CovTable.t_phase``, locations x frequencies).
    nominal_phase : array_like
        The nominal phase (rad, unwrapped along frequency) of the same cells.
    threshold_rad : float
        Lag threshold (rad), > 0.
    """
    c = np.asarray(cov, dtype=float)
    ph = np.asarray(nominal_phase, dtype=float)
    if c.shape != ph.shape:
        raise BiodynError(
            f"cov and nominal_phase must have one shape; got {c.shape} and {ph.shape}"
        )
    if not np.isfinite(threshold_rad) or threshold_rad <= 0:
        raise BiodynError(f"threshold_rad must be a positive number; got {threshold_rad}")
    mask = (-ph > threshold_rad) & np.isfinite(c)
    n = int(mask.sum())
    mean = float(c[mask].mean()) if n else float("nan")
    sd = float(c[mask].std(ddof=1)) if n > 1 else float("nan")
    return RestrictedCov(float(threshold_rad), mask, n, mean, sd)
