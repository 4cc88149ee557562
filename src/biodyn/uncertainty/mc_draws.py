"""The parameter draws of :func:`biodyn.uncertainty.montecarlo.monte_carlo`: relative normal
about a nominal vector, or lognormal from a fit's covariance (see that module's docstring)."""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn._validation import as_rng, check_memory
from biodyn.errors import BiodynError, ParameterError
from biodyn.model import Model

if TYPE_CHECKING:
    from biodyn.fitting.identification import FitResult

__all__ = ["draw_parameters"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def draw_parameters(
    model: Model,
    params: ArrayLike | str | None,
    n: int = 100,
    sd: float = 0.2,
    seed: Any = None,
    *,
    names: Sequence[str] | None = None,
) -> FloatArray:
    """Random parameter sets about ``params`` (see the module docstring).

    Parameters
    ----------
    model : Model
    params : array_like, str or None
        Nominal vector or parameter-set name.
    n : int
        Number of draws (>= 2).
    sd : float
        Relative standard deviation (>= 0).
    seed : int, Generator or None
    names : sequence of str, optional
        Parameters to vary (default: those with ``vary``).

    Returns
    -------
    ndarray, shape (n, n_params)
    """
    _check_n_sd(n, sd)
    p = model._as_params(params)
    if p.ndim != 1:
        raise ParameterError("the nominal parameters must be one vector")
    check_memory(3 * 8.0 * int(n) * p.size, None, f"{int(n)} parameter draws", "draw fewer")
    idx = _varied_index(model, _varied(model, names))
    return _draw_relative(p, idx, int(n), float(sd), as_rng(seed))


def _check_n_sd(n: Any, sd: float) -> None:
    if int(n) != n or n < 2:
        raise BiodynError(f"n must be an integer >= 2; got {n}")
    if not np.isfinite(sd) or sd < 0:
        raise BiodynError(f"sd must be a finite relative standard deviation >= 0; got {sd}")


def _draw_relative(
    p: FloatArray, idx: NDArray[np.intp], n: int, sd: float, rng: np.random.Generator
) -> FloatArray:
    out = np.tile(p, (n, 1))
    nominal = p[idx]
    if np.any(nominal <= 0):
        raise BiodynError("the nominal values to draw about must be positive")
    vals = nominal * (1.0 + sd * rng.standard_normal((n, idx.size)))
    bad = vals <= 0
    # rounds of redraws (not a loop over draws), each redrawing all bad values: with a positive
    # nominal a value comes out non-positive with probability Phi(-1/sd) < 1/2, so the rounds
    # end (after more than r of them with probability below n_values 2^-r)
    while np.any(bad):
        cols = np.nonzero(bad)[1]
        vals[bad] = nominal[cols] * (1.0 + sd * rng.standard_normal(cols.size))
        bad = vals <= 0
    out[:, idx] = vals
    return out


def _draw_lognormal(
    p: FloatArray,
    idx: NDArray[np.intp],
    factor: FloatArray,
    n: int,
    rng: np.random.Generator,
) -> FloatArray:
    """``log10 p[idx] + factor @ xi``: a multivariate normal in log10 (fit covariance)."""
    out = np.tile(p, (n, 1))
    z = rng.standard_normal((n, factor.shape[1]))
    out[:, idx] = p[idx] * 10.0 ** (z @ factor.T)
    return out


def _varied(model: Model, names: Sequence[str] | None) -> tuple[str, ...]:
    """Parameters to vary: those with ``vary``, or ``names`` (shell patterns such as ``m_*``
    allowed), in model order, each once."""
    if names is None:
        return tuple(s.name for s in model.parameter_specs if s.vary)
    picked: set[str] = set()
    for x in names:
        hits = fnmatch.filter(model.parameter_names, x)
        if not hits:
            raise ParameterError(
                f"unknown parameter {x!r} for model {model.name}; known: "
                f"{', '.join(model.parameter_names)}"
            )
        picked.update(hits)
    return tuple(n for n in model.parameter_names if n in picked)


def _varied_index(model: Model, varied: Sequence[str]) -> NDArray[np.intp]:
    return np.array([model.parameter_names.index(v) for v in varied], dtype=np.intp)


def _fit_factor(
    result: FitResult, scale: float
) -> tuple[NDArray[np.intp], FloatArray, tuple[str, ...], tuple[str, ...]]:
    """Square-root factor of the fit's log10 covariance over the parameters it determines."""
    cov = result.covariance_log10
    ok = np.isfinite(np.diag(cov)) & ~result.at_bound
    ok &= np.all(np.isfinite(cov) | ~ok[None, :], axis=1)
    names = tuple(n for n, k in zip(result.free, ok, strict=True) if k)
    fixed = tuple(n for n, k in zip(result.free, ok, strict=True) if not k)
    if not names:
        raise BiodynError(
            "the fit has no parameter with a finite covariance; nothing to draw from it"
        )
    c = cov[np.ix_(ok, ok)] * scale**2
    evals, evecs = np.linalg.eigh(0.5 * (c + c.T))
    factor = evecs * np.sqrt(np.clip(evals, 0.0, None))
    idx = np.array([result.parameter_names.index(n) for n in names], dtype=np.intp)
    return idx, factor, names, fixed


def _seed_sequence(seed: Any) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, np.random.Generator):
        return np.random.SeedSequence(seed.integers(0, 2**63, size=4))
    return np.random.SeedSequence(seed)
