"""Guards of walking/stride_table.py on hand-built fits (no walk7 fit, milliseconds).

Stand-in fits with closed-form curves: a measured force linear in phase (so the linear
interpolation to 101 points is exact), a fitted T1 linear in time (so the 100 % point shows
whether it was taken periodically), motive forces (j + 1) tau + theta; strides scaled by
amplitudes A_k, whose mean and sample SD are known by hand.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from biodyn.walking import stride_table as st

PERIOD = 0.8
PHASE = np.linspace(0.0, 1.0, 101)


class Form:
    def forces(self, theta, tau):
        tau = np.asarray(tau, float)
        return np.stack([(j + 1) * tau + theta[0] for j in range(7)], axis=1)


def _fit(amp):
    # right-foot samples at phases 0, 0.05, ..., 0.95 (out of order), left-foot ones to ignore
    ph = np.arange(20) / 20.0
    order = np.r_[7, 3, 19, 0, 12, 5, 1, 18, 9, 2, 15, 4, 11, 6, 17, 8, 13, 10, 16, 14]
    tau = np.r_[ph[order] * PERIOD, 0.1, 0.5]
    y = np.r_[amp * (100.0 + 50.0 * ph[order]), 9e3, 9e3]
    outputs = np.r_[np.zeros(20, int), 1, 1]
    return SimpleNamespace(
        period_s=PERIOD,
        data=SimpleNamespace(tau=tau, y=y, outputs=outputs),
        predict=lambda t, a=amp: a * (200.0 + 10.0 * np.asarray(t)),
        form=Form(),
        theta=np.array([amp]),
    )


def _measured(amp):
    """The measured curve by hand: 100 + 50 p up to 95 %, then linear back to the 0 % value."""
    p = PHASE
    last = 100.0 + 50.0 * 0.95
    return amp * np.where(p <= 0.95, 100.0 + 50.0 * p, last + (100.0 - last) * (p - 0.95) / 0.05)


AMPS = np.array([1.0, 1.5, 0.5])


def _table(amps=AMPS):
    analysis = SimpleNamespace(stride_fits=[_fit(a) for a in amps], strides=[4, 6, 8][: len(amps)])
    return st.stride_table(analysis)


def test_curves_by_hand():
    assert st.N_POINTS == 101
    t = _table()
    assert list(t.curves) == ["T1_measured", "T1_fitted", "F3", "F4", "F5", "F6", "F7"]
    np.testing.assert_array_equal(t.strides, [4, 6, 8])
    assert t.strides.dtype == np.intp
    tau = PHASE * PERIOD
    for i, a in enumerate(AMPS):
        np.testing.assert_allclose(t.curves["T1_measured"][i], _measured(a), rtol=0, atol=1e-9)
        fitted = a * (200.0 + 10.0 * tau)
        fitted[-1] = a * 200.0  # the periodic response at 100 % is the one at 0 %
        np.testing.assert_allclose(t.curves["T1_fitted"][i], fitted, rtol=0, atol=1e-9)
        for name, j in (("F3", 2), ("F4", 3), ("F5", 4), ("F6", 5), ("F7", 6)):
            np.testing.assert_allclose(t.curves[name][i], (j + 1) * tau + a, rtol=0, atol=1e-12)
    for c in t.curves.values():
        assert c.shape == (3, 101)


def test_percent_mean_and_sd_closed_form():
    t = _table()
    np.testing.assert_allclose(t.percent, np.arange(101.0), rtol=0, atol=1e-12)
    # curves A_k g(p): mean = mean(A) g, sample SD = std(A, ddof=1) |g|
    g = _measured(1.0)
    mean_a, sd_a = AMPS.mean(), np.sqrt(np.sum((AMPS - AMPS.mean()) ** 2) / 2)
    np.testing.assert_allclose(t.mean("T1_measured"), mean_a * g, rtol=1e-12)
    np.testing.assert_allclose(t.sd("T1_measured"), sd_a * g, rtol=1e-12)
    one = _table(AMPS[:1])
    assert one.sd("F3").shape == (101,) and np.isnan(one.sd("F3")).all()
    np.testing.assert_allclose(one.mean("F3"), 3 * PHASE * PERIOD + 1.0, rtol=0, atol=1e-12)


def test_rows_and_columns_layout():
    t = _table(AMPS[:2])
    cols = t.columns()
    assert cols[:3] == ["quantity", "row", "stride"] and cols[3] == "p0" and cols[-1] == "p100"
    assert len(cols) == 104
    rows = t.rows()
    assert len(rows) == 7 * 4  # two strides, mean and SD per quantity
    assert rows[0][:3] == ["T1_measured", "stride", 4] and type(rows[0][2]) is int
    assert rows[1][:3] == ["T1_measured", "stride", 6]
    assert rows[2][:3] == ["T1_measured", "mean", None]
    assert rows[3][:3] == ["T1_measured", "sd", None]
    assert rows[4][0] == "T1_fitted"
    np.testing.assert_allclose(rows[1][3:], _measured(1.5), rtol=0, atol=1e-9)
    np.testing.assert_allclose(rows[2][3:], 1.25 * _measured(1.0), rtol=1e-12)
    np.testing.assert_allclose(rows[3][3:], np.sqrt(0.125) * _measured(1.0), rtol=1e-12)
    assert all(len(r) == 104 for r in rows)


def test_csv_by_hand(tmp_path):
    t = _table(AMPS[:1])
    path = t.to_csv(tmp_path / "s.csv")
    assert path == tmp_path / "s.csv"
    lines = path.read_text().split("\n")
    assert lines[-1] == "" and len(lines) == 1 + 7 * 3 + 1
    assert lines[0] == ",".join(t.columns())
    first = lines[1].split(",")
    assert first[:3] == ["T1_measured", "stride", "4"]
    assert [float(v) for v in first[3:]] == pytest.approx(_measured(1.0), rel=1e-6)
    assert first[3] == "100" and first[4] == "100.5"
    # the mean row has no stride; a single stride's SD is empty cells
    assert lines[2].split(",")[:3] == ["T1_measured", "mean", ""]
    assert lines[3] == "T1_measured,sd," + "," * 101
    f3 = lines[7].split(",")  # F3 of stride 4: 3 tau + 1, e.g. 1.024 at 1 %
    assert f3[:3] == ["F3", "stride", "4"] and f3[4] == "1.024"
    from biodyn.errors import OutputError

    with pytest.raises(OutputError, match=r"^--x-out "):
        t.to_csv(tmp_path / "missing" / "s.csv", option="--x-out")
    # by default a failed write names the CLI option the table is written by
    with pytest.raises(OutputError, match=r"^--strides-out .*s\.csv: folder .* does not exist"):
        t.to_csv(tmp_path / "missing" / "s.csv")


def test_pandas_and_xarray_carry_the_curves():
    t = _table(AMPS[:2])
    df = t.to_pandas()
    assert list(df.columns) == t.columns() and len(df) == 28
    assert str(df["stride"].dtype) == "Int64"
    assert df.attrs == {"result": "StrideTable", "units": "N", "points": "% of the gait cycle"}
    f4 = df[(df.quantity == "F4") & (df.row == "stride")].filter(like="p").to_numpy()
    np.testing.assert_allclose(f4[1], 4 * PHASE * PERIOD + 1.5, rtol=0, atol=1e-12)
    ds = t.to_xarray()
    assert ds.attrs["biodyn_result"] == "StrideTable"
    np.testing.assert_array_equal(ds["stride"].values, [4, 6])
    np.testing.assert_allclose(ds["gait_cycle"].values, np.arange(101.0), rtol=0, atol=1e-12)
    assert ds["gait_cycle"].attrs["units"] == "%"
    assert ds["F5"].dims == ("stride", "gait_cycle") and ds["F5"].attrs["units"] == "N"
    np.testing.assert_allclose(ds["F5_mean"].values, 5 * PHASE * PERIOD + 1.25, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ds["F5_sd"].values, np.sqrt(0.125), rtol=1e-12)
    assert ds["F5_mean"].dims == ("gait_cycle",) and ds["F5_sd"].attrs["units"] == "N"
    assert ds["F5_sd"].dims == ("gait_cycle",) and ds["F5_mean"].attrs["units"] == "N"
    assert ds["stride"].attrs["units"] == ""  # stride indices: no unit
    assert ds["stride"].dtype == np.int64


def test_stride_indices_are_integers_whatever_the_input():
    # an analysis whose strides come as int32 (or a table built by hand with them) still gives
    # intp indices in the table and int64 labels in the dataset
    analysis = SimpleNamespace(
        stride_fits=[_fit(a) for a in AMPS[:2]], strides=np.array([4, 6], dtype=np.int32)
    )
    t = st.stride_table(analysis)
    assert t.strides.dtype == np.intp
    hand = st.StrideTable(np.array([4, 6], dtype=np.int32), t.curves)
    assert hand.to_xarray()["stride"].dtype == np.int64


def test_rows_refuse_strides_and_curves_of_different_counts():
    t = _table(AMPS[:2])
    bad = st.StrideTable(t.strides[:1], t.curves)
    with pytest.raises(ValueError, match="zip"):
        bad.rows()
