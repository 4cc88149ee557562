"""Guards of ``uncertainty/mc_draws.py``'s relative draws (issue 24, mutation survivors).

The redraw of non-positive values ends because every nominal value drawn about is positive (each
round then leaves a value non-positive with probability ``Phi(-1/sd) < 1/2``); ``_draw_relative``
(shared by :func:`biodyn.uncertainty.montecarlo.draw_parameters` and the Monte Carlo chunks)
states that precondition itself instead of counting rounds. The distribution is checked against
the normal truncated at zero (``docs/montecarlo.md``: "Non-positive draws are redrawn
(independently, until positive)") with closed-form moments from scipy.stats.truncnorm.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import truncnorm
from tests.uncertainty._guards import finishes_within

from biodyn.errors import BiodynError
from biodyn.uncertainty.mc_draws import _draw_relative


@pytest.mark.parametrize("nominal", [0.0, -1.0, -1e-300])
def test_a_non_positive_nominal_value_is_refused_before_any_draw(nominal):
    p = np.array([2.0, nominal, 3.0])
    rng = np.random.default_rng(1)
    state = rng.bit_generator.state
    # without the check a zero nominal would redraw zeros for ever: the guard fails it instead
    with finishes_within(10.0, ": the redraw loop never ends"), pytest.raises(BiodynError) as err:
        _draw_relative(p, np.array([0, 1], dtype=np.intp), 10, 0.2, rng)
    assert str(err.value) == "the nominal values to draw about must be positive"
    assert rng.bit_generator.state == state  # nothing drawn


def test_only_the_varied_nominal_values_must_be_positive():
    # a parameter that is not varied is copied, whatever its value
    p = np.array([0.5, 0.0, 1e-3])
    out = _draw_relative(p, np.array([0, 2], dtype=np.intp), 5, 0.1, np.random.default_rng(2))
    assert out.shape == (5, 3)
    assert np.all(out[:, 1] == 0.0) and np.all(out[:, [0, 2]] > 0)


@pytest.mark.parametrize(("nominal", "sd"), [(0.5, 2.0), (3e4, 1.0), (1e-3, 0.7)])
def test_draws_at_a_large_spread_are_the_normal_truncated_at_zero(nominal, sd):
    # about a third of the first draws are non-positive at sd = 2 (Phi(-0.5) = 0.31), so several
    # rounds of redraws act; 20000 draws: bounds of 5 standard errors on the mean and the SD
    n = 20000
    out = _draw_relative(np.array([nominal]), np.array([0], dtype=np.intp), n, sd,
                         np.random.default_rng(24))[:, 0]  # fmt: skip
    dist = truncnorm(a=-1.0 / sd, b=np.inf, loc=nominal, scale=sd * nominal)
    assert out.min() > 0
    assert abs(out.mean() - dist.mean()) < 5 * dist.std() / np.sqrt(n)
    # SE of a sample SD: sigma sqrt((excess kurtosis + 2) / (4 n))
    se_sd = dist.std() * np.sqrt((float(dist.stats(moments="k")) + 2) / (4 * n))
    assert abs(out.std(ddof=1) - dist.std()) < 5 * se_sd
    # the fraction below the nominal: (1/2 - Phi(-1/sd)) / (1 - Phi(-1/sd)), binomial SE
    want = dist.cdf(nominal)
    assert abs(np.mean(out < nominal) - want) < 5 * np.sqrt(want * (1 - want) / n)


def test_a_zero_spread_gives_the_nominal_in_every_draw():
    p = np.array([0.5, 2.0])
    out = _draw_relative(p, np.array([0, 1], dtype=np.intp), 4, 0.0, np.random.default_rng(3))
    np.testing.assert_array_equal(out, np.tile(p, (4, 1)))


def test_a_generator_seed_in_the_same_state_gives_the_same_seed_sequence():
    # docs/montecarlo.md: the same seed gives bit-identical numbers; for a Generator "the same
    # seed" is the same state, whose next integers become the SeedSequence's entropy
    from biodyn.uncertainty.mc_draws import _seed_sequence

    a = _seed_sequence(np.random.default_rng(11))
    b = _seed_sequence(np.random.default_rng(11))
    assert np.array_equal(a.entropy, b.entropy)
    assert a.generate_state(4).tolist() == b.generate_state(4).tolist()
    assert not np.array_equal(_seed_sequence(np.random.default_rng(12)).entropy, a.entropy)
    ss = np.random.SeedSequence(5)
    assert _seed_sequence(ss) is ss
    assert _seed_sequence(3).entropy == 3
