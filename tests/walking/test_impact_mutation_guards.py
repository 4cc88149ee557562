"""biodyn.walking.impact by hand: the pulse rows and the JSON block, without a walk7 fit.

Independent sources: the half-sine's closed form at instants chosen here, and the block's
numbers worked out from fake fits (plain namespaces with the attributes the block reads).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking.impact import (
    IMPACT_DURATIONS_S,
    PulseRows,
    impact_columns,
    impact_summary,
    solve_with_impact,
)


def _rows(**kw):
    base = {
        "tau": np.array([0.0, 0.01, 0.02, 0.5, 0.51]),
        "outputs": np.array([0, 0, 0, 1, 1]),
        "anchor_tau": np.array([0.0, 0.01]),
        "anchor_weight": 3.0,
        "extra_tau": np.array([0.01, 0.3]),
        "strikes": (0.0, 0.5),
        "period": 1.0,
    }
    return PulseRows(**(base | kw))


def test_pulse_rows_for_the_data_and_the_weighted_anchors():
    c = _rows()(0.04)
    s = np.sin(np.pi * 0.25)  # 10 ms into a 40 ms pulse
    want = np.array(
        [[0.0, 0.0], [s, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, s], [0.0, 0.0], [3.0 * s, 0.0]]
    )
    assert c == pytest.approx(want, abs=1e-12)


def test_added_pulse_at_the_samples_and_the_predictions():
    r = _rows()
    imp = {"duration_s": 0.04, "amplitude_n": {"T1": 100.0, "T2": 10.0}}
    s = np.sin(np.pi * 0.25)
    # samples: T1 at 0, 10, 20 ms; T2 at 0 and 10 ms after its strike; predictions are T1
    assert r.added(imp) == pytest.approx([0.0, 100 * s, 100.0, 0.0, 10 * s, 100 * s, 0.0])
    assert r.added(None) == pytest.approx(np.zeros(7)) and r.added(None).shape == (7,)
    only_t1 = {"duration_s": 0.04, "amplitude_n": {"T1": 50.0}}  # no T2 amplitude: none there
    assert r.added(only_t1)[4] == 0.0 and r.added(only_t1)[1] == pytest.approx(50 * s)
    one_foot = _rows(strikes=(0.0,), outputs=np.zeros(5, dtype=np.intp))
    assert one_foot.added(imp)[3:5] == pytest.approx([0.0, 0.0])  # 0.5 s: outside the pulse


def _fit(impact, flag=True, weight=800.0):
    return SimpleNamespace(options={"impact_pulse": flag, "impact": impact}, body_weight_n=weight)


def test_impact_summary_by_hand():
    assert impact_summary([_fit(None, flag=False)]) == {"impact_pulse": None}
    fits = [
        _fit({"duration_s": 0.03, "amplitude_n": {"T1": 200.0, "T2": 50.0}}),
        _fit(None),  # asked for, not kept
        _fit({"duration_s": 0.05, "amplitude_n": {"T2": 40.0}}, weight=400.0),
    ]
    block = impact_summary(fits)["impact_pulse"]
    assert block["n_strides"] == 3 and block["n_strides_with_pulse"] == 2
    assert block["duration_s"] == [0.03, 0.05]
    assert block["amplitude_t1_n"] == [200.0, None]
    assert block["amplitude_t1_bw"] == [0.25, None]
    assert block["amplitude_t2_n"] == [50.0, 40.0]
    assert block["durations_tried_s"] == list(IMPACT_DURATIONS_S)
    assert block["model"].startswith("half-sine pulse per heel strike added to the model's")
    # one fit asked for it: the block is there even if no pulse was kept
    empty = impact_summary([_fit(None), _fit(None, flag=False)])["impact_pulse"]
    assert empty["n_strides_with_pulse"] == 0 and empty["duration_s"] == []


def test_the_duration_grid_is_the_documented_one():
    assert IMPACT_DURATIONS_S == (0.01, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05, 0.06, 0.08)


def _lstsq(x, y):
    return SimpleNamespace(theta=np.linalg.lstsq(x, y, rcond=None)[0])


def _problem(tau, pulses, offset=0.0, const=True):
    """y = x theta + sum of a_k half-sines (d_k) + offset, on the instants ``tau``."""
    o = np.zeros(tau.size, dtype=np.intp)
    cols = [np.cos(2 * np.pi * tau)] + ([np.ones_like(tau)] if const else [])
    x = np.column_stack(cols)
    y = x @ np.r_[-300.0, [800.0] if const else []] + offset
    for a, d in pulses:
        y = y + a * impact_columns(tau, o, d, [0.0], 1.0)[:, 0]
    return x, y, (lambda d: impact_columns(tau, o, d, [0.0], 1.0))


def test_the_pulse_ends_exactly_at_its_duration():
    c = impact_columns(np.array([0.04, 0.0400001]), np.array([0, 0]), 0.04, [0.0], 1.0)
    assert c[0, 0] == 0.0 and c[1, 0] == 0.0  # sin(pi) is not taken: the pulse is over


def test_a_scan_goes_on_past_negative_amplitudes_and_empty_durations():
    tau = np.linspace(0.0, 1.0, 1000, endpoint=False)
    # a 150 N dip in the first 10 ms under a 100 N, 60 ms bump: the short durations fit
    # negative amplitudes (no impact) before the long ones fit the bump
    x, y, cols = _problem(tau, [(100.0, 0.06), (-150.0, 0.01)])
    _, imp = solve_with_impact(x, y, cols, tau.size, _lstsq)
    assert imp is not None and imp["duration_s"] == 0.06
    # no sample in the first 12 ms: the 10 ms pulse has no row, the scan goes on to 40 ms
    sparse = 0.012 + np.arange(190) * 0.005
    x, y, cols = _problem(sparse, [(120.0, 0.04)])
    _, imp = solve_with_impact(x, y, cols, sparse.size, _lstsq)
    assert imp["duration_s"] == 0.04 and imp["amplitude_n"]["T1"] == pytest.approx(120.0)


def test_a_small_pulse_is_a_pulse():
    tau = np.linspace(0.0, 1.0, 400, endpoint=False)
    x, y, cols = _problem(tau, [(0.5, 0.03)])
    _, imp = solve_with_impact(x, y, cols, tau.size, _lstsq)
    assert imp["duration_s"] == 0.03 and imp["amplitude_n"]["T1"] == pytest.approx(0.5)


def test_the_criterion_is_the_sum_of_squares():
    # no constant column and an offset of -30 N: the pulse-free residuals sum to a large
    # negative number (their sum or sum of cubes would win any comparison); the pulse lowers
    # the sum of squares, so it is kept
    tau = np.linspace(0.0, 1.0, 200, endpoint=False)
    x, y, cols = _problem(tau, [(60.0, 0.04)], offset=-30.0, const=False)
    r0 = y - x @ _lstsq(x, y).theta
    assert r0.sum() < -1000.0
    _, imp = solve_with_impact(x, y, cols, tau.size, _lstsq)
    assert imp is not None and imp["amplitude_n"]["T1"] > 0


def test_a_foot_without_rows_in_the_pulse_gets_no_amplitude():
    tau = np.linspace(0.0, 1.0, 400, endpoint=False)
    o = np.zeros(tau.size, dtype=np.intp)  # every sample is T1: T2's column is all zero

    def cols(d):
        return impact_columns(tau, o, d, [0.0, 0.5], 1.0)

    x, y, _ = _problem(tau, [(80.0, 0.025)])
    _, imp = solve_with_impact(x, y, cols, tau.size, _lstsq)
    assert imp["amplitude_n"] == {"T1": pytest.approx(80.0)} and imp["duration_s"] == 0.025


def test_the_block_names_the_model():
    block = impact_summary([_fit(None)])["impact_pulse"]
    assert block["model"] == (
        "half-sine pulse per heel strike added to the model's ground force (a nuisance term: "
        "it does not act on the bodies); docs/motive_forces.md"
    )
