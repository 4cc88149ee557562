"""biodyn.walking.impact by hand: the pulse rows and the JSON block, without a walk7 fit.

Independent sources: the half-sine's closed form at instants chosen here, and the block's
numbers worked out from fake fits (plain namespaces with the attributes the block reads).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking.impact import IMPACT_DURATIONS_S, PulseRows, impact_summary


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
