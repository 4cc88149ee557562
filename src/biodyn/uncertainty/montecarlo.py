"""Monte Carlo study of the foot-ankle model (eqs 12-19), reduced as it goes.

Draws
-----
``N`` parameter sets (default 100) are drawn with every varied parameter (default: those with
``ParameterSpec.vary``, for fas7 the sixteen k and c; ``names=`` picks any others, the masses
too once a model file declares them as parameters) normal about its nominal value with a
relative standard deviation ``sd`` (default 0.2, the paper's 20 %). A draw that is not positive
is redrawn, independently, until it is: the draws follow a normal distribution truncated at
zero. At ``sd = 0.2`` a non-positive draw has probability ``Phi(-5) = 2.9e-7`` per value, so
this almost never acts and shifts the mean by less than 1e-7 relative; at ``sd = 0.5`` the
probability is 2.3 % and the mean is raised by about 1 %. Alternatively ``monte_carlo(fit_result)``
draws ``log10`` of the fitted parameters from the fit's (sandwich) covariance.

Chunks, seeds and executors
---------------------------
The draws are made and evaluated in chunks of ``chunk_size`` sets (default 1000). Each chunk is
one call of the pure top-level function :func:`biodyn.uncertainty.mc_chunks._mc_chunk`: it
draws its sets from its own seed (``numpy.random.SeedSequence(seed).spawn(n_chunks)``),
evaluates them in one batched
:func:`biodyn.vibration.frequency.response_arrays` call and returns only *sums* (count, complex sum,
sums and sums of squares of the modulus and the relative phase, per frequency and location)
plus the first few responses for the envelope sample. The sums of the chunks are added in
chunk order. Memory is therefore O(chunk_size x n_freq) and the result of a given seed and chunk
layout is bit-identical whether the chunks run in this process or on any
``concurrent.futures.Executor`` (a process pool, a Dask ``Client.get_executor()``).

Coefficients of variation
-------------------------
Two estimators are computed at 20, 40, 60, 80, 100 Hz (transmissibility) and 4, 8, 12, 16,
20 Hz (apparent mass), with their mean and SD (ddof=1) across the locations:

``as_printed`` (eqs 12-19)
    ``sum_j (x_j - xbar)^2 / sum_j x_j`` with ``x_j = |T_ij(f)|`` (or the phase) and
    ``xbar = |mean_j T_ij(f)|`` (or the phase of the mean response): the overbar of the equations
    sits on the complex transmissibility inside the modulus / argument, and is read so. If
    ``xbar`` were the mean of the ``x_j`` this would be the population variance over the mean,
    ``sigma^2 / mu``: it is not dimensionless, it scales with the size of the curve (twice the
    modulus gives twice the value), and for phases the denominator ``sum arg`` can be near zero
    or negative, giving huge or negative values. For a modulus around 1 it equals
    ``COV^2 * mu``, i.e. roughly the square of the usual coefficient.
``sd_over_mean``
    The usual coefficient of variation ``SD(x_j) / |mean(x_j)|`` (sample SD, ddof=1), for the
    modulus and for the phase (in rad).

Both are evaluated from running sums shifted by the nominal value (``x - x_nominal``), so that
the sums of squares do not cancel catastrophically:
``sum (x - c)^2 = S2 - 2 (c - x0) S1 + n (c - x0)^2`` with ``S1 = sum (x - x0)``,
``S2 = sum (x - x0)^2``.

Phases are taken relative to the nominal response (see :func:`phase_samples`): the phase of a
draw is the nominal phase unwrapped along frequency plus the draw's phase difference from the
nominal, wrapped to (-pi, pi], so that draws crossing -pi are not counted as 2 pi jumps; the mean
phase in ``SD / |mean|`` is the nominal phase lag plus the mean offset (``docs/montecarlo.md``).

The paper reports its COVs in percent (for example ``COV_T^mod|alpha = 15 +/- 9 %``); multiply
the fractions here by 100 to compare.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn import kernels
from biodyn._validation import api_checks, as_frequencies, check_memory, location_names
from biodyn.errors import BiodynError, ParameterError
from biodyn.model import Model
from biodyn.uncertainty.mc_chunks import (
    DEFAULT_CHUNK,
    DEFAULT_RESERVOIR,
    KEEP_BUDGET_BYTES,
    _ChunkTask,
    run_chunks,
)
from biodyn.uncertainty.mc_draws import (
    _check_n_sd,
    _fit_factor,
    _seed_sequence,
    _varied,
    _varied_index,
    draw_parameters,
)
from biodyn.uncertainty.mc_result import MonteCarloResult
from biodyn.uncertainty.mc_sets import MonteCarloSets
from biodyn.uncertainty.mc_stats import (
    COV_AM_FREQUENCIES_HZ,
    COV_METHODS,
    COV_T_FREQUENCIES_HZ,
    DEFAULT_FREQUENCIES_HZ,
    CovTable,
    Nominal,
    Spread,
    _with_cov_frequencies,
    cov_as_printed,
    cov_sd_over_mean,
    frequency_grid,
    phase_samples,
    reduce_sums,
)
from biodyn.vibration.frequency import response_arrays, static_mass

if TYPE_CHECKING:
    import os

    from biodyn.fitting.identification import FitResult
    from biodyn.model.parameters import Parameters

    # one parameter set as ``params`` takes it, and several (the overloads of monte_carlo);
    # a mapping name -> number is refused (model.parameter_vector converts it)
    _OneSet = str | os.PathLike[str] | Parameters | Sequence[float]
    _SeveralSets = Sequence[_OneSet] | Mapping[str, _OneSet]

__all__ = [
    "COV_AM_FREQUENCIES_HZ",
    "COV_METHODS",
    "COV_T_FREQUENCIES_HZ",
    "DEFAULT_FREQUENCIES_HZ",
    "CovTable",
    "MonteCarloResult",
    "MonteCarloSets",
    "Spread",
    "cov_as_printed",
    "cov_sd_over_mean",
    "draw_parameters",
    "frequency_grid",
    "monte_carlo",
    "phase_samples",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class _Draws:
    """What the draws vary and how: about a nominal vector, or from a fit's covariance."""

    model: Model
    nominal: FloatArray
    idx: NDArray[np.intp]
    varied: tuple[str, ...]
    held: tuple[str, ...]
    sd: float  # relative SD (NaN with a fit's covariance)
    factor: FloatArray | None  # square-root factor of the fit's log10 covariance
    source: str
    default_label: str


@dataclass(frozen=True)
class _Grid:
    """Where a study evaluates: frequencies (with the COV ones), locations, chunk size."""

    frequency_hz: FloatArray
    locations: tuple[str, ...]
    chunk: int


# What the runtime returns (``_several_sets``), case by case; tests/uncertainty/
# test_montecarlo_overloads.py runs each case. A fit: one study (its covariance), always.
@overload
def monte_carlo(
    model: FitResult,
    params: Any = ...,
    n: int = ...,
    sd: float = ...,
    seed: Any = ...,
    *,
    names: Sequence[str] | None = ...,
    label: str | None = ...,
    frequencies_hz: ArrayLike | None = ...,
    locations: Sequence[str] | str | None = ...,
    chunk_size: int | None = ...,
    executor: Executor | None = ...,
    keep_responses: bool = ...,
    reservoir: int = ...,
    progress: bool = ...,
    fit_model: Model | None = ...,
    cov_scale: float = ...,
) -> MonteCarloResult: ...


# One set: a name, a file, a Parameters, a vector of numbers (a list of numbers is one vector).
# A str is also a Sequence[str] (the next overload's type): this one, first, takes it.
@overload
def monte_carlo(  # type: ignore[overload-overlap]
    model: Model,
    params: _OneSet | None = ...,
    n: int = ...,
    sd: float = ...,
    seed: Any = ...,
    *,
    names: Sequence[str] | None = ...,
    label: str | None = ...,
    frequencies_hz: ArrayLike | None = ...,
    locations: Sequence[str] | str | None = ...,
    chunk_size: int | None = ...,
    executor: Executor | None = ...,
    keep_responses: bool = ...,
    reservoir: int = ...,
    progress: bool = ...,
    fit_model: Model | None = ...,
    cov_scale: float = ...,
) -> MonteCarloResult: ...


# Several sets: a list or tuple of sets, a mapping name -> set.
@overload
def monte_carlo(
    model: Model,
    params: _SeveralSets,
    n: int = ...,
    sd: float = ...,
    seed: Any = ...,
    *,
    names: Sequence[str] | None = ...,
    label: str | None = ...,
    frequencies_hz: ArrayLike | None = ...,
    locations: Sequence[str] | str | None = ...,
    chunk_size: int | None = ...,
    executor: Executor | None = ...,
    keep_responses: bool = ...,
    reservoir: int = ...,
    progress: bool = ...,
    fit_model: Model | None = ...,
    cov_scale: float = ...,
) -> MonteCarloSets: ...


# A NumPy array: its ndim decides (1: one study, 2: one per row).
@overload
def monte_carlo(
    model: Model,
    params: ArrayLike,
    n: int = ...,
    sd: float = ...,
    seed: Any = ...,
    *,
    names: Sequence[str] | None = ...,
    label: str | None = ...,
    frequencies_hz: ArrayLike | None = ...,
    locations: Sequence[str] | str | None = ...,
    chunk_size: int | None = ...,
    executor: Executor | None = ...,
    keep_responses: bool = ...,
    reservoir: int = ...,
    progress: bool = ...,
    fit_model: Model | None = ...,
    cov_scale: float = ...,
) -> MonteCarloResult | MonteCarloSets: ...


@api_checks(model=("Model", "FitResult"), ints={"n": 2})
def monte_carlo(
    model: Model | FitResult,
    params: Any = None,
    n: int = 100,
    sd: float = 0.2,
    seed: Any = None,
    *,
    names: Sequence[str] | None = None,
    label: str | None = None,
    frequencies_hz: ArrayLike | None = None,
    locations: Sequence[str] | str | None = None,
    chunk_size: int | None = None,
    executor: Executor | None = None,
    keep_responses: bool = False,
    reservoir: int = DEFAULT_RESERVOIR,
    progress: bool = False,
    fit_model: Model | None = None,
    cov_scale: float = 1.0,
) -> MonteCarloResult | MonteCarloSets:
    """Monte Carlo of the transmissibilities and apparent mass (eqs 12-19), reduced per chunk.

    Parameters
    ----------
    model : Model or FitResult
        The model; or a :class:`biodyn.fitting.FitResult`, whose fitted parameters are the
        nominal and whose covariance of ``log10`` (free parameters with a finite standard error
        and not at a bound; the others held at their fitted value) the draws come from
        (multivariate normal in log10, i.e. lognormal). The model is then ``fit_model`` or the
        built-in model of that name; ``params``, ``sd`` and ``names`` are not used.
    params : set, list of sets, mapping or array, optional
        Nominal parameters: one set (a set name, a parameter file, a :class:`Parameters`, a
        vector; None: the default set), or several (a list of these, a mapping
        ``{name: set}``, an array ``(n_sets, n_params)``; see
        :func:`biodyn.model.parameters.resolve_parameter_sets`): one study per set, all with
        the same ``seed`` and so the same relative draws, returned as a
        :class:`~biodyn.uncertainty.mc_sets.MonteCarloSets` (``mc["alpha"]``, ``set_names``).
    n : int
        Number of draws (default 100).
    sd : float
        Relative SD of the varied parameters (default 0.2).
    seed : int, SeedSequence, Generator or None
        Chunk ``i`` draws from ``SeedSequence(seed).spawn(n_chunks)[i]``.
    names : sequence of str, optional
        Parameters to vary (default: those with ``vary``); any parameters of the model, shell
        patterns allowed (``["k_*", "c_*", "m_*"]`` varies the masses too once the model file
        declares them as parameters).
    label : str, optional
        Name of the nominal parameters for reports (one set; several are named by their
        names).
    frequencies_hz : array_like, optional
        Frequency grid (Hz; default 2, 3, ..., 100); the ten COV frequencies are added to it.
    locations : str or sequence of str, optional
        Outputs (default: all of the model's, vertical); one name may be given as a str.
    chunk_size : int, optional
        Draws per chunk (default 1000). With the same seed and chunk size the numbers are
        bit-identical on every executor.
    executor : concurrent.futures.Executor, optional
        Where the chunks run (``Executor.map``); default in this process.
    keep_responses : bool
        Keep every draw and response (memory O(n)); refused beyond 2 GiB.
    reservoir : int
        Responses kept for the envelopes (the first ``reservoir`` draws; default 2000).
    progress : bool
        A progress bar on stderr.
    fit_model : Model, optional
        The model of a FitResult given as ``model``.
    cov_scale : float
        Factor on the standard deviations when drawing from a fit's covariance (default 1).

    Returns
    -------
    MonteCarloResult
        For one set; :class:`~biodyn.uncertainty.mc_sets.MonteCarloSets` for several.
    """
    several = _several_sets(model, params)
    if several is not None:
        if label is not None:
            raise ParameterError(
                "monte_carlo: label names one set; several sets keep their own names "
                "(a mapping {name: set} gives names of your own)"
            )
        arr, set_names = several
        # each row is one vector of a Model's parameters (a fit is one study), so one study
        # each: the casts say so to the overloads (which cannot read an array's ndim)
        return MonteCarloSets(
            tuple(
                cast(MonteCarloResult, monte_carlo(
                    cast(Model, model), row, n, sd, seed, names=names, label=name,
                    frequencies_hz=frequencies_hz, locations=locations,
                    chunk_size=chunk_size, executor=executor,
                    keep_responses=keep_responses, reservoir=reservoir, progress=progress))
                for row, name in zip(arr, set_names, strict=True)
            ),
            set_names,
        )  # fmt: skip
    draws = _draws(model, params, n, sd, names, fit_model, cov_scale)
    n = int(n)
    grid = _grid(draws, n, frequencies_hz, locations, chunk_size, reservoir, keep_responses)
    mdl, f, locs = draws.model, grid.frequency_hz, grid.locations
    t0, am0 = response_arrays(mdl, f, draws.nominal[None, :], locations=locs)
    nom = Nominal.of(t0[0], am0[0])
    template = _ChunkTask(model=mdl, nominal=draws.nominal, idx=draws.idx, sd=draws.sd,
                          factor=draws.factor, seed=np.random.SeedSequence(0), n=0,
                          frequency_hz=f, locations=locs, t_nominal=nom.t, am_nominal=nom.am,
                          n_sample=0, keep=keep_responses)  # fmt: skip
    tot = run_chunks(template, n, grid.chunk, _seed_sequence(seed), int(reservoir), executor,
                     progress)  # fmt: skip
    tables, t_sp, am_sp = reduce_sums(tot.t, tot.am, n, f, locs, nom)
    return MonteCarloResult(
        model_name=mdl.name,
        parameter_names=mdl.parameter_names,
        nominal=draws.nominal,
        n_draws=n,
        varied=draws.varied,
        sd=draws.sd,
        seed=seed,
        frequency_hz=f,
        locations=locs,
        nominal_transmissibility=nom.t,
        nominal_apparent_mass=nom.am,
        static_mass_kg=static_mass(mdl),
        cov=tables,
        t_spread=t_sp,
        am_spread=am_sp,
        sample_transmissibility=tot.sample_t,
        sample_apparent_mass=tot.sample_am,
        draws=tot.draws,
        transmissibility=tot.all_t,
        apparent_mass=tot.all_am,
        chunk_size=grid.chunk,
        n_chunks=-(-n // grid.chunk),
        source=draws.source,
        label=label if label is not None else draws.default_label,
        held_fixed=draws.held,
    )


def _several_sets(model: Any, params: Any) -> tuple[FloatArray, tuple[str, ...]] | None:
    """The sets and their names when ``params`` names several (else None: one set)."""
    from biodyn.fitting.identification import FitResult
    from biodyn.model.parameters import resolve_parameter_sets

    if isinstance(model, FitResult):
        return None
    if not isinstance(params, list | tuple | Mapping | np.ndarray):
        return None
    if isinstance(params, np.ndarray) and params.ndim != 2:
        return None
    arr, set_names = resolve_parameter_sets(model, params)
    return (arr, set_names) if arr.ndim == 2 else None


def _draws(
    model: Model | FitResult,
    params: ArrayLike | str | None,
    n: int,
    sd: float,
    names: Sequence[str] | None,
    fit_model: Model | None,
    cov_scale: float,
) -> _Draws:
    """Check the options of the draws and resolve the model, nominal vector and varied set."""
    from biodyn.fitting.identification import FitResult

    if not isinstance(model, FitResult):
        _check_n_sd(n, sd)
        nominal = model._as_params(params)
        if nominal.ndim != 1:
            raise ParameterError("the nominal parameters must be one vector")
        varied = _varied(model, names)
        label = params if isinstance(params, str) else ""
        return _Draws(model, nominal, _varied_index(model, varied), varied, (), float(sd), None,
                      "relative normal", label)  # fmt: skip
    fr = model
    if fit_model is not None:
        mdl = fit_model
    else:
        from biodyn.models import get

        mdl = get(fr.model_name)
    if mdl.parameter_names != fr.parameter_names:
        raise BiodynError(f"the fit's parameters do not match model {mdl.name}; pass fit_model=")
    if not np.isfinite(cov_scale) or cov_scale < 0:
        raise BiodynError(f"cov_scale must be a finite number >= 0; got {cov_scale}")
    _check_n_sd(n, 0.0)
    nominal = np.asarray(fr.params, dtype=float)
    idx, factor, varied, held = _fit_factor(fr, cov_scale)
    return _Draws(mdl, nominal, idx, varied, held, float("nan"), factor, "fit covariance",
                  f"fit ({fr.weights.name})")  # fmt: skip


def _grid(
    draws: _Draws,
    n: int,
    frequencies_hz: ArrayLike | None,
    locations: Sequence[str] | str | None,
    chunk_size: int | None,
    reservoir: int,
    keep_responses: bool,
) -> _Grid:
    """Check the grid, locations, chunk size and the memory a chunk (or all draws) needs."""
    mdl = draws.model
    if frequencies_hz is None:
        f0 = frequency_grid()
    else:
        f0 = as_frequencies(frequencies_hz, "frequencies_hz")
    f = _with_cov_frequencies(f0)
    locs = location_names(locations, mdl.output_names)
    for name in locs:
        mdl.output(name)
    chunk = DEFAULT_CHUNK if chunk_size is None else int(chunk_size)
    if chunk < 1 or (chunk_size is not None and chunk != chunk_size):
        raise BiodynError(f"chunk_size must be a positive integer; got {chunk_size}")
    if int(reservoir) != reservoir or reservoir < 0:
        raise BiodynError(f"reservoir must be an integer >= 0; got {reservoir}")
    # memory: one chunk's responses and draws, not n draws. The peak of a chunk (tracemalloc,
    # fas7, 1000 draws on the default 99 frequencies) is 1.75 times its complex responses with
    # the compiled kernels (the responses and the kernel's outputs; the reduction is one pass
    # without temporaries) and 7.3 times with the numpy reference (the batched solve's matrices
    # and the reduction's moduli and phases): 1.9 and 7.6 copies bound them
    compiled = kernels.available() and min(n, chunk) >= kernels.MIN_KERNEL_SETS
    copies = 1.9 if compiled else 7.6
    per_draw = copies * 16.0 * f.size * (len(locs) + 1) + 3 * 8.0 * draws.nominal.size
    check_memory(
        per_draw * min(n, chunk),
        None,
        f"monte_carlo with chunks of {min(n, chunk)} draws",
        "lower chunk_size",
    )
    if keep_responses:
        need = n * f.size * (len(locs) + 1) * 16
        check_memory(need, None, f"monte_carlo with {n} draws kept", "drop keep_responses")
        if need > KEEP_BUDGET_BYTES:
            raise BiodynError(
                f"keep_responses for {n} draws on {f.size} frequencies needs "
                f"{need / 1024**3:.1f} GiB (limit {KEEP_BUDGET_BYTES / 1024**3:.0f} GiB); "
                "drop keep_responses (the statistics are reduced as they go) or lower n"
            )
    return _Grid(f, locs, chunk)
