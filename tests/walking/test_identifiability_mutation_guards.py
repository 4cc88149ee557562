"""Fast guards of biodyn.walking.identifiability on hand-built stand-in fits (no walk7 fit).

A stand-in fit has one harmonic over a period T = 2 s and four parameters ``(a, b, c, d)``:
F3 = a cos(w tau), F4 = b cos(w tau), F5 = b sin(w tau), F6 = c, F7 = 0 and d a constant
force on m1 (it counts for the force bound, it is no motive-force feature). With a, b, c >= 0
the peaks over the 241-point grid (which holds tau = 0 and T/8) are, by hand: F3 a, F4 = F5 b,
F6 c, F7 0, F4+F6 b + c (tau = 0), F4+F5+F6+F7 b sqrt(2) + c (tau = T/8), and F3 in a double
support from 0.2 T to 0.3 T after the heel strike a |cos(0.4 pi)| (at the window's ends, both
grid nodes). R^2 = 1 - RSS / SS with y = (3, 1): SS = 2.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking.identifiability import (
    DETERMINED_WIDTH,
    FORCE_INDEX,
    R2_TOLERANCE,
    identifiability,
    path_band,
    stride_band,
)

T = 2.0
W = 4.0  # body weight (N), a power of two: the ranges in body weights are exact
START = 0.3  # the right heel strike on the record's clock (s)
SQRT2 = np.sqrt(2.0)


def _coeffs(n_params=4):
    c = np.zeros((n_params, 7, 3))
    c[0, 2, 1] = 1.0  # F3 = a cos
    c[1, 3, 1] = 1.0  # F4 = b cos
    c[1, 4, 2] = 1.0  # F5 = b sin
    c[2, 5, 0] = 1.0  # F6 = c
    c[3, 0, 0] = 1.0  # m1: d
    if n_params == 5:
        c[4, 5, 1] = 1.0  # F6 += e cos
    return c


class _Schedule:
    start = START

    def __init__(self, double=True):
        self.double = double

    def support_at(self, t):
        x = np.mod(np.asarray(t) - START, T) / T
        win = (x >= 0.2 - 1e-12) & (x <= 0.3 + 1e-12) & self.double
        return np.where(win, "double", "right")


def _fit(theta, *, path=None, rss=0.0, bound=None, double=True, sv=(3.0, 2.0, 1.0), dof=1.5):
    sol = SimpleNamespace(
        path=path, rss=rss, singular_values=np.array(sv), effective_dof=np.float64(dof)
    )
    return SimpleNamespace(
        solution=sol,
        form=SimpleNamespace(period=T, n_harmonics=1, coeffs=_coeffs(len(theta))),
        theta=np.asarray(theta, dtype=float),
        data=SimpleNamespace(y=np.array([3.0, 1.0])),
        max_force_bound_n=bound,
        schedule=_Schedule(double),
        body_weight_n=W,
    )


def _peaks(a, b, c):
    """The features' peaks (N) by hand, in the block's key order."""
    return {
        "F3": a,
        "F4": b,
        "F5": b,
        "F6": c,
        "F7": 0.0,
        "F4+F6": b + c,
        "F4+F5+F6+F7": b * SQRT2 + c,
        "F3 in double support": a * abs(np.cos(0.4 * np.pi)),
    }


def test_a_fit_without_a_path_is_its_own_range():
    d = identifiability(_fit([2.0, 1.0, 0.5, 9.0], sv=(5.0, 0.5, 1e-3), dof=2.25))
    p = _peaks(2.0, 1.0, 0.5)
    assert d["singular_values"] == [5.0, 0.5, 1e-3]
    assert all(type(v) is float for v in d["singular_values"])
    assert d["effective_parameters"] == 2.25 and type(d["effective_parameters"]) is float
    assert d["n_params"] == 3 and type(d["n_params"]) is int
    assert list(d["force_range_bw"]) == list(FORCE_INDEX)
    for k in FORCE_INDEX:
        assert d["force_range_bw"][k] == pytest.approx([p[k] / W] * 2, rel=1e-12, abs=1e-15)
    fr = d["feature_range_bw"]
    assert list(fr) == ["F4+F6", "F4+F5+F6+F7", "F3 in double support"]
    for k in fr:
        assert fr[k] == pytest.approx([p[k] / W] * 2, rel=1e-12)
    # a range of zero width is determined, except a force that is zero (F7: hi = 0)
    assert d["determined"] == [k for k in p if k != "F7"]
    assert d["not_determined"] == ["F7"]
    assert d["r2_tolerance"] == R2_TOLERANCE == 0.002
    assert d["determined_width"] == DETERMINED_WIDTH == 0.2
    assert d["n_path_weights"] == 1 and type(d["n_path_weights"]) is int


def test_no_double_support_no_double_support_feature():
    d = identifiability(_fit([2.0, 1.0, 0.5, 0.0], double=False))
    assert "F3 in double support" not in d["feature_range_bw"]
    assert "F3 in double support" not in d["determined"] + d["not_determined"]


def _path_case():
    """Path rows (a, b, c, d) with their R^2 and whether the rule accepts them (bound 6 N)."""
    best = 0.5
    edge = best - R2_TOLERANCE
    rows = [
        ((10.0, 1.0, 1.0, 0.0), 1.0, False),  # best R^2, but a peak of 10 N > the bound
        ((4.0, 2.0, 1.0, 0.0), best, True),  # the best admissible weight
        ((5.0, 3.0, 1.0, 0.0), edge, True),  # exactly R2_TOLERANCE below: still accepted
        ((6.0, 2.0, 1.0, 0.0), best, True),  # a peak of exactly the bound
        ((6.0 * (1 + 1e-6), 2.0, 1.0, 0.0), best, False),  # just over the bound
        ((1.0, 1.0, 1.0, 7.0), best, False),  # m1's 7 N breaks the bound (all forces count)
        ((3.0, 2.0, 1.0, 0.0), best - 0.0021, False),  # too poor a fit
    ]
    theta = np.array([r[0] for r in rows])
    rss = np.array([(1.0 - r[1]) * 2.0 for r in rows])
    assert 1.0 - rss[2] / 2.0 == edge  # the edge is exact in floating point
    path = SimpleNamespace(theta=theta, rss=rss)
    # the chosen fit: over the bound (m1's 6.5 N), 0.001 below the best R^2, but it always
    # counts, and it alone has c = 2
    chosen = [4.5, 2.5, 2.0, 6.5]
    fit = _fit(chosen, path=path, rss=(1.0 - (best - 0.001)) * 2.0, bound=6.0)
    kept = [r[0] for r in rows if r[2]] + [tuple(chosen)]
    return fit, kept


def test_the_path_rule_bound_tolerance_and_the_chosen_fit():
    fit, kept = _path_case()
    d = identifiability(fit)
    assert d["n_path_weights"] == len(kept) == 4
    per_row = [_peaks(a, b, c) for a, b, c, _ in kept]
    ranges = {**d["force_range_bw"], **d["feature_range_bw"]}
    for k in per_row[0]:
        vals = [p[k] for p in per_row]
        assert ranges[k] == pytest.approx([min(vals) / W, max(vals) / W], rel=1e-12, abs=1e-15)
    # F3: [4, 6] / 4; F6: [1, 2] / 4, the 2 from the chosen fit only
    assert ranges["F3"] == [1.0, 1.5] and ranges["F6"] == [0.25, 0.5]
    assert ranges["F4"] == [0.5, 0.75]  # the 3 N of the row exactly at the tolerance


def test_without_a_bound_every_weight_of_the_path_counts_by_r2():
    fit, _ = _path_case()
    fit.max_force_bound_n = None
    d = identifiability(fit)
    # the best R^2 is now 1 (the 10 N row): only rows within 0.002 of it are kept, that row
    # and... none other but the chosen fit (always counts)
    assert d["n_path_weights"] == 2
    assert d["force_range_bw"]["F3"] == [4.5 / W, 10.0 / W]


def test_determined_up_to_exactly_the_width():
    # F3: 4 and 5 N: (1.25 - 1) / 1.25 = 0.2 exactly (determined); F4: 4 and 5.0001 N (not);
    # F6: 2 N in both, 0.5 body weight (determined: a range under 1 body weight counts)
    path = SimpleNamespace(theta=np.array([[4.0, 4.0, 2.0, 0.0]]), rss=np.array([0.0]))
    fit = _fit([5.0, 5.0001, 2.0, 0.0], path=path, rss=0.0, double=False)
    d = identifiability(fit)
    assert d["force_range_bw"]["F3"] == [1.0, 1.25]
    assert (1.25 - 1.0) / 1.25 == DETERMINED_WIDTH
    # F4+F6: 6 and 7.0001 N (width 0.143); F4+F5+F6+F7: 4 sqrt 2 + 2 and 5.0001 sqrt 2 + 2
    # (width 0.156): both determined
    assert d["determined"] == ["F3", "F6", "F4+F6", "F4+F5+F6+F7"]
    assert d["not_determined"] == ["F4", "F5", "F7"]


def test_path_band_is_the_envelope_of_the_accepted_solutions():
    fit, kept = _path_case()
    n = 9
    band = path_band(fit, n=n)
    tau = np.linspace(0.0, T, n)
    np.testing.assert_array_equal(band["tau"], tau)
    assert list(band) == ["tau", *FORCE_INDEX]
    a = np.array([r[0] for r in kept])
    b = np.array([r[1] for r in kept])
    c = np.array([r[2] for r in kept])
    cos, sin = np.cos(2 * np.pi * tau / T), np.sin(2 * np.pi * tau / T)

    def env(v, s):  # min and max over rows of v_k s(tau), v_k > 0
        return np.vstack([np.where(s >= 0, v.min() * s, v.max() * s),
                          np.where(s >= 0, v.max() * s, v.min() * s)])  # fmt: skip

    np.testing.assert_allclose(band["F3"], env(a, cos), atol=1e-12)
    np.testing.assert_allclose(band["F4"], env(b, cos), atol=1e-12)
    np.testing.assert_allclose(band["F5"], env(b, sin), atol=1e-12)
    np.testing.assert_allclose(band["F6"], np.vstack([np.full(n, c.min()), np.full(n, c.max())]))
    np.testing.assert_array_equal(band["F7"], np.zeros((2, n)))
    # the default grid is the block's 241 points
    assert path_band(fit)["F3"].shape == (2, 241)


class _Form:
    period = 0.5

    def forces(self, theta, tau):
        # profile s(tau) * theta with s = 1 + tau / period: from theta at 0 % to 2 theta at 100 %
        return (1.0 + np.asarray(tau)[:, None] / self.period) * np.asarray(theta)[None, :]


def _stride_fits(values, w=2.0):
    vec = np.array([1.0, -2.0, 0.5, 3.0, -1.0, 0.25, 4.0])
    return [SimpleNamespace(form=_Form(), theta=v * vec, body_weight_n=w) for v in values], vec


def test_stride_band_mean_peaks_and_percent():
    fits, vec = _stride_fits([1.0, 3.0])
    r = stride_band(fits, n=5, n_boot=50)
    s = 1.0 + np.linspace(0.0, 1.0, 5)
    np.testing.assert_array_equal(r["percent"], [0.0, 25.0, 50.0, 75.0, 100.0])
    np.testing.assert_allclose(r["mean"], 2.0 * s[:, None] * vec[None, :] / 2.0, rtol=1e-12)
    assert r["n_strides"] == 2 and type(r["n_strides"]) is int
    assert r["level"] == 0.95
    # peaks of |F| / weight over the cycle: at 100 % (s = 2), strides 1 and 3
    for k, j in FORCE_INDEX.items():
        assert r["stride_peak_range_bw"][k] == pytest.approx(
            [2.0 * abs(vec[j]) / 2.0, 6.0 * abs(vec[j]) / 2.0], rel=1e-12
        )
    assert list(r["stride_peak_range_bw"]) == list(FORCE_INDEX)


def test_stride_band_quantiles_of_the_bootstrap_mean():
    # four strides 0, 1, 2, 3 (times the profile): a resample's mean is S / 4 with S the sum
    # of 4 draws uniform on {0..3}: P(S <= 3) = 35/256 = 0.137, P(S <= 4) = 66/256 = 0.258,
    # so the 15 % quantile (level 0.7) is S = 4 and the 85 % one S = 8 (symmetry)
    p = np.convolve(np.convolve([1, 1, 1, 1], [1, 1, 1, 1]), np.convolve([1, 1, 1, 1], [1] * 4))
    cdf = np.cumsum(p) / 256.0
    assert cdf[3] < 0.15 - 0.01 and cdf[4] > 0.15 + 0.1  # 0.15 sits well inside the S = 4 step
    fits, vec = _stride_fits([0.0, 1.0, 2.0, 3.0], w=1.0)
    r = stride_band(fits, n=3, n_boot=20000, level=0.7, seed=5)
    s = (1.0 + np.linspace(0.0, 1.0, 3))[:, None]
    prof = s * vec[None, :]  # the stride-1 profile; columns with vec < 0 swap low and high
    lo = np.where(prof >= 0, 1.0 * prof, 2.0 * prof)
    hi = np.where(prof >= 0, 2.0 * prof, 1.0 * prof)
    np.testing.assert_allclose(r["low"], lo, rtol=1e-12)
    np.testing.assert_allclose(r["high"], hi, rtol=1e-12)
    assert r["level"] == 0.7


def test_stride_band_defaults_are_the_documented_ones():
    rng = np.random.default_rng(1)
    fits, _ = _stride_fits(rng.uniform(0.5, 2.0, 5))
    a = stride_band(fits)
    b = stride_band(fits, n_boot=1000, level=0.95, seed=0, n=101)
    assert a["percent"].size == 101
    for k in ("low", "high", "mean"):
        np.testing.assert_array_equal(a[k], b[k])
    c = stride_band(fits, n_boot=1000, level=0.95, seed=1, n=101)
    assert not np.array_equal(a["low"], c["low"])  # the seed matters: the check above can fail


def test_the_block_ranges_are_those_of_the_kinematics_rule():
    # biodyn.walking.motive_kinematics.force_ranges states the same rule ("without kinematics
    # this is exactly the block's force_range_bw"): the chosen fit always counts, even when
    # its R^2 is more than R2_TOLERANCE below the best admissible weight
    from biodyn.walking.motive_kinematics import force_ranges

    fit, _ = _path_case()
    fit.solution.rss = (1.0 - 0.4) * 2.0  # the chosen fit's R^2: 0.4, 0.1 below the best
    # no force on m1 (walk7's forms have none: force_ranges bounds F3..F7 only)
    fit.solution.path.theta[:, 3] = 0.0
    fit.theta[3] = 0.0
    theta = np.vstack([fit.solution.path.theta, fit.theta[None, :]])
    r2 = 1.0 - np.append(fit.solution.path.rss, fit.solution.rss) / 2.0
    want = force_ranges(fit, theta, r2)
    got = identifiability(fit)["force_range_bw"]
    for k in FORCE_INDEX:
        assert got[k] == pytest.approx(want[k], rel=1e-12, abs=1e-15)
    assert got["F6"] == [0.25, 0.5]  # the chosen fit's c = 2 is in the range


def test_a_chosen_fit_with_the_best_r2_sets_the_tolerance():
    # the chosen fit (R^2 0.5) is the best: path rows at 0.4995 and 0.4978 are 0.0005 and
    # 0.0022 below it, so only the first is kept (were the path's R^2 the best, 0.4978 would be
    # within 0.002 of 0.4995)
    path = SimpleNamespace(
        theta=np.array([[2.0, 1.0, 1.0, 0.0], [3.0, 1.0, 1.0, 0.0]]),
        rss=np.array([(1 - 0.4995) * 2.0, (1 - 0.4978) * 2.0]),
    )
    d = identifiability(_fit([1.0, 1.0, 1.0, 0.0], path=path, rss=(1 - 0.5) * 2.0))
    assert d["n_path_weights"] == 2
    assert d["force_range_bw"]["F3"] == [1.0 / W, 2.0 / W]


def test_a_chosen_fit_over_the_bound_still_sets_the_best_r2():
    # bound 6 N; the chosen fit has 6.5 N on m1 and the best R^2 (0.5): it is admissible by
    # rule, so a path row 0.0025 below it is not kept (it would be against the path's 0.499)
    path = SimpleNamespace(
        theta=np.array([[2.0, 1.0, 1.0, 0.0], [3.0, 1.0, 1.0, 0.0]]),
        rss=np.array([(1 - 0.499) * 2.0, (1 - 0.4975) * 2.0]),
    )
    fit = _fit([1.0, 1.0, 1.0, 6.5], path=path, rss=(1 - 0.5) * 2.0, bound=6.0)
    d = identifiability(fit)
    assert d["n_path_weights"] == 2
    assert d["force_range_bw"]["F3"] == [1.0 / W, 2.0 / W]


def test_a_peak_of_exactly_the_bound_with_its_rounding_margin_is_kept():
    edge = 6.0 * (1 + 1e-9)  # the largest peak the 6 N bound admits (its 1e-9 margin)
    path = SimpleNamespace(theta=np.array([[edge, 1.0, 1.0, 0.0]]), rss=np.array([1.0]))
    d = identifiability(_fit([1.0, 1.0, 1.0, 0.0], path=path, rss=1.0, bound=6.0))
    assert d["n_path_weights"] == 2
    assert d["force_range_bw"]["F3"] == [1.0 / W, edge / W]


def test_the_combinations_add_the_right_forces():
    # a fifth parameter e adds e cos to F6: F4 + F6 = (b + e) cos, peak b + e (F4 - F6 would
    # give b - e, F5 + F6 = b sin + e cos + c would give sqrt(b^2 + e^2) with c = 0)
    b, e = 3.0, 1.0
    d = identifiability(_fit([0.0, b, 0.0, 0.0, e], double=False))
    assert d["feature_range_bw"]["F4+F6"] == pytest.approx([(b + e) / W] * 2, rel=1e-12)
    # (b + e) cos + b sin peaks at sqrt((b + e)^2 + b^2), between the grid's nodes (1e-4)
    want = np.hypot(b + e, b) / W
    assert d["feature_range_bw"]["F4+F5+F6+F7"] == pytest.approx([want] * 2, rel=1e-4)
    assert d["force_range_bw"]["F6"] == pytest.approx([e / W] * 2, rel=1e-12)
