"""Guards of ``biodyn.uncertainty.phase`` found by mutation testing, against closed forms.

docs/testing.md, "Mutation runs of 24 Dec 2026 (m18-pred)": the bounds of the mean resultant
length, the axis and turns defaults, the sample SD (ddof=1) of the branch COV and of the
restricted COV, the lag threshold's strict inequality and its refusals, ``to_dict``'s keys.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from biodyn.errors import BiodynError
from biodyn.uncertainty.phase import (
    DEFAULT_LAG_THRESHOLD,
    branch_cov,
    circular_mean,
    circular_sd,
    circular_sd_from_resultant,
    restricted_cov,
)


def test_resultant_bounds_are_inclusive_and_a_zero_resultant_is_an_infinite_sd():
    # R = 1: every angle the same, SD 0; R = 0: uniform spread, -2 ln 0 = +inf, without a warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = circular_sd_from_resultant([0.0, 1.0, 1.0 + 5e-13, np.exp(-0.5 * 0.3**2)])
    assert got[0] == np.inf
    assert got[1] == 0.0 and got[2] == 0.0  # rounding above 1 is clipped, not refused
    assert got[3] == pytest.approx(0.3, rel=1e-12)  # wrapped normal: R = exp(-sigma^2 / 2)


@pytest.mark.parametrize("r", [-1e-9, 1.0 + 1e-9, 2.0])
def test_resultant_outside_0_1_is_refused(r):
    with pytest.raises(BiodynError, match=r"mean resultant length must be in \[0, 1\]"):
        circular_sd_from_resultant(r)


def test_two_opposite_angles_have_no_mean_direction_and_an_infinite_sd():
    # exp(i 0) + exp(i pi) = 0 exactly up to rounding: R ~ 1e-17, SD = sqrt(-2 ln R) ~ 8.9
    got = float(circular_sd(np.array([0.0, np.pi])))
    assert got > 8.0


def test_the_default_axis_is_the_draws_axis_0():
    # rows: draws of a wrapped normal per column with sigma 0.1 and 0.6 around 3.0 rad
    rng = np.random.default_rng(11)
    sig = np.array([0.1, 0.6])
    ph = 3.0 + sig * rng.standard_normal((100_000, 2))
    sd = circular_sd(ph)
    assert sd.shape == (2,)
    assert sd == pytest.approx(sig, rel=0.02)
    mu = circular_mean(ph)
    assert mu.shape == (2,)
    assert mu == pytest.approx([3.0, 3.0], abs=0.01)
    # along axis 1, the columns' statistics
    assert circular_sd(ph.T, axis=1) == pytest.approx(sd, rel=1e-12)
    assert circular_mean(ph.T, axis=1) == pytest.approx(mu, rel=1e-12)


def test_the_circular_mean_is_written_in_minus_pi_pi():
    # a wrapped normal around 3.0 + 4 pi: its mean direction is 3.0, not 3.0 + 4 pi
    ph = 3.0 + 4 * np.pi + np.array([-0.1, 0.0, 0.1])
    assert float(circular_mean(ph)) == pytest.approx(3.0, abs=1e-12)
    ph = -3.0 - 2 * np.pi + np.array([-0.1, 0.0, 0.1])
    assert float(circular_mean(ph)) == pytest.approx(-3.0, abs=1e-12)


def test_branch_cov_default_turns_and_sample_sd_by_hand():
    # three angles -0.4, -0.5, -0.6 (mean -0.5, sample SD 0.1): COV 0.1 / 0.5 and 0.1 / (0.5 + 2 pi)
    ph = np.array([-0.4, -0.5, -0.6])
    cov = branch_cov(ph)
    assert cov.shape == (2,)
    assert cov[0] == pytest.approx(0.1 / 0.5, rel=1e-12)
    assert cov[1] == pytest.approx(0.1 / (0.5 + 2 * np.pi), rel=1e-12)
    # one turn up: 0.1 / |-0.5 + 2 pi|; the angles first taken around their circular mean
    up = branch_cov(ph - 6 * np.pi, turns=[1, 2])
    assert up == pytest.approx([0.1 / (2 * np.pi - 0.5), 0.1 / (4 * np.pi - 0.5)], rel=1e-12)


def test_branch_cov_of_angles_across_the_cut_is_taken_around_their_circular_mean():
    # 3.1 and -3.1 (= 3.1832 rad): the mean direction is pi, the angles pi - 0.0416 and pi + 0.0416
    ph = np.array([3.1, -3.1])
    d = np.pi - 3.1
    sd = np.std([np.pi - d, np.pi + d], ddof=1)
    assert branch_cov(ph, turns=(0,))[0] == pytest.approx(sd / np.pi, rel=1e-9)


def test_branch_cov_along_axis_1():
    ph = np.array([[-0.4, -0.5, -0.6], [-1.8, -2.0, -2.2]])
    cov = branch_cov(ph, axis=1, turns=(0,))
    assert cov.shape == (1, 2)
    assert cov[0] == pytest.approx([0.1 / 0.5, 0.2 / 2.0], rel=1e-12)


def test_branch_cov_of_a_zero_mean_is_infinite_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cov = branch_cov(np.array([-0.1, 0.0, 0.1]), turns=(0,))
    assert cov[0] == np.inf


def test_restricted_cov_default_threshold_is_half_a_radian_and_strict():
    assert DEFAULT_LAG_THRESHOLD == 0.5
    cov = np.array([0.1, 0.2, 0.4, 0.8])
    phase = np.array([-0.5, -0.50001, -1.0, -0.2])  # a lag of exactly 0.5 is not kept
    r = restricted_cov(cov, phase)
    assert r.threshold_rad == 0.5
    assert r.mask.tolist() == [False, True, True, False]
    assert r.n_cells == 2
    assert r.mean == pytest.approx(0.3, rel=1e-12)
    assert r.sd == pytest.approx(np.sqrt(0.02), rel=1e-12)  # ddof=1: ((0.1)^2 + (0.1)^2) / 1


def test_restricted_cov_leaves_out_non_finite_cov_cells():
    r = restricted_cov([0.2, np.nan, np.inf, 0.4], [-1.0, -1.0, -1.0, -1.0], 0.5)
    assert r.mask.tolist() == [True, False, False, True]
    assert r.n_cells == 2 and r.mean == pytest.approx(0.3)


def test_restricted_cov_of_one_cell_has_a_mean_and_no_sd():
    r = restricted_cov([[0.2, 0.7]], [[-1.0, 0.0]], 0.5)
    assert r.n_cells == 1 and r.mean == pytest.approx(0.2) and np.isnan(r.sd)
    d = r.to_dict()
    assert d == {
        "threshold_rad": 0.5,
        "n_cells": 1,
        "mean": pytest.approx(0.2),
        "sd": None,
        "cells": [[True, False]],
    }
    two = restricted_cov([0.2, 0.4], [-1.0, -2.0], 0.5).to_dict()
    assert two["sd"] == pytest.approx(np.sqrt(0.02)) and two["mean"] == pytest.approx(0.3)


@pytest.mark.parametrize("threshold", [0.0, -0.5, np.nan, np.inf])
def test_restricted_cov_refuses_a_threshold_that_is_not_positive_and_finite(threshold):
    with pytest.raises(BiodynError, match=r"threshold_rad must be a positive number; got"):
        restricted_cov([0.1], [-1.0], threshold)


def test_restricted_cov_names_both_shapes():
    with pytest.raises(BiodynError, match=r"one shape; got \(2, 3\) and \(3, 2\)"):
        restricted_cov(np.zeros((2, 3)), np.zeros((3, 2)))


def test_missing_values_read_back_from_json_are_nan_not_a_type_error():
    # ``to_dict`` and the JSON tables write NaN as None: read back, such a list holds None
    r = circular_sd_from_resultant([1.0, None])
    assert r[0] == 0.0 and np.isnan(r[1])
    assert np.isnan(circular_sd([0.1, None, 0.2]))
    assert np.isnan(circular_mean([0.1, None, 0.2]))
    assert np.isnan(branch_cov([0.1, None, 0.2], turns=(0,))[0])
    got = restricted_cov([0.2, None, 0.4, 0.9], [-1.0, -1.0, -2.0, None], 0.5)
    assert got.mask.tolist() == [True, False, True, False]
    assert got.mean == pytest.approx(0.3)


def test_branch_cov_of_identical_zero_angles_is_nan_without_a_warning():
    # SD 0 over |mean| 0: 0 / 0 is NaN, an undefined COV, not a warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cov = branch_cov(np.zeros(4), turns=(0,))
    assert np.isnan(cov[0])


def test_the_resultant_refusal_is_the_whole_message():
    with pytest.raises(BiodynError, match=r"^mean resultant length must be in \[0, 1\]$"):
        circular_sd_from_resultant(1.5)
