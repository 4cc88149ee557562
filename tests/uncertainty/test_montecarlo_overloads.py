"""The overloads of ``monte_carlo`` say what the runtime returns, case by case.

Each case below is run (pytest: the runtime type, and the numbers the result holds against the
sets given) and type-checked: ``typing.assert_type`` is a no-op at run time, and a type checker
fails on it when the overload it picks returns another type. The static half is checked by hand
(it needs mypy and ~25 s of CPU, too slow for the suite):

    MYPYPATH=src mypy --cache-dir /tmp/mypy-overloads tests/uncertainty/test_montecarlo_overloads.py

(the test functions are annotated ``-> None`` so that mypy checks their bodies).

The rules (``montecarlo._several_sets``): a fit is one study; one set (a name, a file, a
``Parameters``, a list or tuple of numbers: one vector) is one :class:`MonteCarloResult`; a list
or tuple of sets or a mapping name -> set is a :class:`MonteCarloSets`; a NumPy array is decided
by its ``ndim`` (1: one study, 2: one per row), which a type checker cannot read, so its overload
says ``MonteCarloResult | MonteCarloSets``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import assert_type

import numpy as np
import pytest

import biodyn
from biodyn import MonteCarloResult, MonteCarloSets, monte_carlo
from biodyn.errors import ParameterError

M = biodyn.models.fas7()
ALPHA = M.parameters("alpha")
BETA = M.parameters("beta")
F = [10.0]  # one frequency (the ten COV frequencies are added): a fast study


def _one(mc: object, nominal: np.ndarray) -> None:
    assert type(mc) is MonteCarloResult
    np.testing.assert_array_equal(mc.nominal, nominal)  # the set given is the nominal


def _sets(mc: object, names: tuple[str, ...], nominals: list[np.ndarray]) -> None:
    assert type(mc) is MonteCarloSets
    assert mc.set_names == names
    for r, nom in zip(mc.results, nominals, strict=True):
        assert type(r) is MonteCarloResult
        np.testing.assert_array_equal(r.nominal, nom)


def test_one_set_is_one_study() -> None:
    _one(
        assert_type(monte_carlo(M, "alpha", n=2, seed=0, frequencies_hz=F), MonteCarloResult), ALPHA
    )
    _one(assert_type(monte_carlo(M, ALPHA, n=2, seed=0, frequencies_hz=F), MonteCarloResult), ALPHA)
    _one(
        assert_type(monte_carlo(M, n=2, seed=0, frequencies_hz=F), MonteCarloResult), M.parameters()
    )
    # a list (or tuple) of numbers is one vector, not a batch of sets
    vec: list[float] = [float(x) for x in BETA]
    _one(assert_type(monte_carlo(M, vec, n=2, seed=0, frequencies_hz=F), MonteCarloResult), BETA)
    _one(
        assert_type(monte_carlo(M, tuple(vec), n=2, seed=0, frequencies_hz=F), MonteCarloResult),
        BETA,
    )


def test_one_set_from_a_file(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    biodyn.models.write_parameters(path, BETA, model_name="fas7", names=M.parameter_names,
                                   source="test")  # fmt: skip
    _one(assert_type(monte_carlo(M, path, n=2, seed=0, frequencies_hz=F), MonteCarloResult), BETA)
    _one(
        assert_type(monte_carlo(M, str(path), n=2, seed=0, frequencies_hz=F), MonteCarloResult),
        BETA,
    )


def test_several_sets_are_a_batch_of_studies() -> None:
    _sets(
        assert_type(
            monte_carlo(M, ["alpha", "beta"], n=2, seed=0, frequencies_hz=F), MonteCarloSets
        ),
        ("alpha", "beta"),
        [ALPHA, BETA],
    )
    _sets(
        assert_type(monte_carlo(M, ("beta", ALPHA), n=2, seed=0, frequencies_hz=F), MonteCarloSets),
        ("beta", "alpha"),
        [BETA, ALPHA],
    )
    rows: list[list[float]] = [ALPHA.tolist(), BETA.tolist()]
    _sets(
        assert_type(monte_carlo(M, rows, n=2, seed=0, frequencies_hz=F), MonteCarloSets),
        ("0", "1"),
        [ALPHA, BETA],
    )
    _sets(
        assert_type(
            monte_carlo(M, {"a": "alpha", "b": BETA}, n=2, seed=0, frequencies_hz=F), MonteCarloSets
        ),
        ("a", "b"),
        [ALPHA, BETA],
    )


def test_an_array_is_decided_by_its_ndim() -> None:
    vec = np.asarray(ALPHA, dtype=float)
    one = assert_type(
        monte_carlo(M, vec, n=2, seed=0, frequencies_hz=F), MonteCarloResult | MonteCarloSets
    )
    _one(one, ALPHA)
    two = assert_type(
        monte_carlo(M, np.stack([vec, np.asarray(BETA)]), n=2, seed=0, frequencies_hz=F),
        MonteCarloResult | MonteCarloSets,
    )
    _sets(two, ("0", "1"), [ALPHA, BETA])


def test_a_fit_is_one_study_whatever_params_says() -> None:
    data = biodyn.fitting.synthesize(M, "beta", 0.02, seed=1)
    fr = biodyn.fit(M, data, "alpha", start="beta", seed=0, maxiter=1, popsize=2,
                    escape=False, ls_max_nfev=1)  # fmt: skip
    k = len(fr.free)
    fr = dataclasses.replace(fr, se_log10=np.full(k, 0.05), correlation=np.eye(k),
                             at_bound=np.zeros(k, dtype=bool))  # fmt: skip
    mc = assert_type(
        monte_carlo(fr, ["alpha", "beta"], n=2, seed=0, frequencies_hz=F), MonteCarloResult
    )
    _one(mc, fr.params)
    assert mc.source == "fit covariance"


def test_a_mapping_of_numbers_is_refused_at_run_time_and_by_the_overloads() -> None:
    # no overload takes Mapping[str, float] (mypy reports the argument: arg-type); the runtime
    # points to model.parameter_vector
    numbers: dict[str, float] = dict(ALPHA)
    with pytest.raises(ParameterError, match="parameter_vector"):
        monte_carlo(M, numbers, n=2, seed=0, frequencies_hz=F)  # type: ignore[arg-type]


def test_monte_carlo_sets_is_exported() -> None:
    from biodyn.uncertainty.mc_sets import MonteCarloSets as Direct

    assert biodyn.MonteCarloSets is Direct and "MonteCarloSets" in biodyn.__all__
