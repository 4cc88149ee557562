"""Guards of walking/contact_check.py on hand-built fits (no walk7 fit, milliseconds).

A stand-in fit has a known T1 (a closed-form function of the stride time) and hand-written
measured samples, so every artefact has an answer worked out by hand.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking import contact_check as cc

STANCE = 0.6
EPS = 1e-4  # the module's offset before toe off (beyond the 10 us time resolution)


class LinearFit:
    """T1(tau) = a + b tau, so T1 at 0 is a and just before toe off a + b (stance - 1e-4)."""

    def __init__(self, a, b, tau, y, outputs, fitted, stance=STANCE):
        self.a, self.b = a, b
        self.data = SimpleNamespace(
            stance=stance, tau=np.asarray(tau, float), y=np.asarray(y, float),
            outputs=np.asarray(outputs),
        )  # fmt: skip
        self.fitted = np.asarray(fitted, float)
        self.calls = []

    def predict(self, tau):
        tau = np.asarray(tau, float)
        self.calls.append(tau)
        return self.a + self.b * tau


def _fit(a=300.0, b=-100.0, fitted_low=50.0):
    # right-foot samples (outputs 0) out of time order, one exactly at toe off (not stance),
    # left-foot samples (outputs 1) with values that would be wrong if taken
    tau = [0.30, 0.05, 0.55, 0.60, 0.70, 0.01, 0.59]
    y = [900.0, 80.0, 120.0, 7.0, 1.0, 3000.0, 4000.0]
    out = [0, 0, 0, 0, 0, 1, 1]
    fitted = [400.0, fitted_low, 350.0, -999.0, -500.0, -800.0, -700.0]
    return LinearFit(a, b, tau, y, out, fitted)


def test_events_and_grid_are_the_documented_instants():
    fit = _fit()
    cc.contact_artefacts(fit)
    (tau,) = fit.calls
    assert tau.shape == (2 + cc.STANCE_GRID,)
    assert cc.STANCE_GRID == 150
    assert tau[0] == 0.0
    assert tau[1] == pytest.approx(STANCE - EPS, abs=1e-15)
    np.testing.assert_allclose(tau[2:], np.linspace(0.0, STANCE - EPS, 150), rtol=0, atol=1e-15)


def test_touchdown_toe_off_and_measured_events_by_hand():
    r = cc.contact_artefacts(_fit())
    assert r["touchdown_jump_n"] == pytest.approx(300.0, abs=1e-12)
    assert r["toe_off_drop_n"] == pytest.approx(300.0 - 100.0 * (STANCE - EPS), abs=1e-9)
    # first right sample inside the stance is tau = 0.05 (80 N), last tau = 0.55 (120 N); the
    # sample at tau = stance (7 N) and the left foot's are not in the stance
    assert r["measured_touchdown_n"] == 80.0
    assert r["measured_toe_off_n"] == 120.0
    assert set(r) == {
        "touchdown_jump_n", "toe_off_drop_n", "min_stance_force_n",
        "measured_touchdown_n", "measured_toe_off_n",
    }  # fmt: skip


def test_min_stance_force_from_grid_or_fitted_samples():
    # the fitted samples in the stance (right foot, tau < stance) bottom out at 50 N; the
    # line's smallest value on the stance grid is 300 - 100 (0.6 - 1e-4) = 240.01 N
    assert cc.contact_artefacts(_fit())["min_stance_force_n"] == 50.0
    # a fitted minimum above the grid's leaves the grid's minimum
    r = cc.contact_artefacts(_fit(fitted_low=260.0))
    assert r["min_stance_force_n"] == pytest.approx(300.0 - 100.0 * (STANCE - EPS), abs=1e-9)
    # a rising line: the grid's minimum is its first point, T1(0) = a
    r = cc.contact_artefacts(_fit(a=20.0, b=100.0, fitted_low=260.0))
    assert r["min_stance_force_n"] == pytest.approx(20.0, abs=1e-12)


def test_min_over_grid_sees_an_interior_dip():
    # a V with its tip on the 150-point grid's node 77: only that node reaches -5 N
    node = np.linspace(0.0, STANCE - EPS, 150)[77]
    fit = _fit(fitted_low=260.0)
    fit.predict = lambda tau: (
        100.0 * np.abs(np.asarray(tau) - node) - 5.0 + 1e3 * (np.asarray(tau) == 0.0)
    )
    r = cc.contact_artefacts(fit)
    assert r["min_stance_force_n"] == pytest.approx(-5.0, abs=1e-9)
    assert r["touchdown_jump_n"] == pytest.approx(1e3 + 100.0 * node - 5.0)


def test_no_measured_stance_sample_gives_nan_and_grid_minimum():
    fit = LinearFit(10.0, 1.0, [0.7, 0.8], [5.0, 6.0], [0, 0], [-50.0, -60.0])
    r = cc.contact_artefacts(fit)
    assert np.isnan(r["measured_touchdown_n"]) and np.isnan(r["measured_toe_off_n"])
    # no fitted sample in the stance: the minimum is the grid's, T1(0) = 10 N
    assert r["min_stance_force_n"] == pytest.approx(10.0, abs=1e-12)


def _stride(jump, drop, low, m_first, m_last):
    """A fit whose artefacts are given: T1(0) = jump, T1(stance - 1e-4) = drop."""
    b = (drop - jump) / (STANCE - EPS)
    tau = [0.1, 0.5] if np.isfinite(m_first) else [0.9]
    y = [m_first, m_last] if np.isfinite(m_first) else [1.0]
    return LinearFit(jump, b, tau, y, [0] * len(tau), [low] * len(tau))


def test_record_artefacts_by_hand():
    fits = [
        _stride(-400.0, 30.0, 20.0, 100.0, 60.0),  # grid minimum -400 N; |jump| > 1.01 * 100 + 1
        _stride(250.0, -90.0, 0.0, 300.0, 80.0),  # grid minimum -90 N
        _stride(120.0, 40.0, -15.0, float("nan"), float("nan")),  # no stance sample: 40 N
        _stride(5.0, 50.0, 0.0, 2.0, 3.0),  # fitted samples' minimum exactly 0: not pulling
    ]
    r = cc.record_contact_artefacts(fits)
    assert r["max_touchdown_jump_n"] == pytest.approx(400.0, abs=1e-9)
    assert r["max_toe_off_drop_n"] == pytest.approx(90.0, abs=1e-9)
    assert r["min_fitted_ground_force_n"] == pytest.approx(-400.0, abs=1e-9)
    assert r["measured_max_touchdown_n"] == 300.0
    assert r["measured_max_toe_off_n"] == 80.0
    assert r["jump_exceeds_measured"] is True
    assert r["n_strides_pulling_ground"] == 2
    assert type(r["n_strides_pulling_ground"]) is int
    assert type(r["jump_exceeds_measured"]) is bool


@pytest.mark.parametrize(
    ("jump", "exceeds"),
    [(101.5, False), (100.0 * 1.01 + 1.0, False), (102.5, True), (-102.5, True)],
)
def test_jump_exceeds_measured_by_1_n_and_1_percent(jump, exceeds):
    # measured first stance sample 100 N: the fit exceeds it beyond 1.01 * 100 + 1 = 102 N
    # ("by more than": a jump of exactly that much does not)
    fits = [_stride(jump, 150.0, 200.0, 100.0, 90.0), _stride(10.0, 20.0, 30.0, 400.0, 90.0)]
    assert cc.record_contact_artefacts(fits)["jump_exceeds_measured"] is exceeds
