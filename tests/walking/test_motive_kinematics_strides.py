"""Kinematics on every stride (issue 21): the joint fit of each stride of a record.

Independent sources: markers built from walk7's own body motions under each stride's fitted
forces (the simulation is the closed form the heights must follow), the one-stride function
:func:`record_kinematics` on each stride (a second path to the same numbers), and the union of
the strides' ranges worked out here.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from tests.walking.test_motive_kinematics import _markers_from_bodies

import biodyn
from biodyn.errors import BiodynError
from biodyn.io.markers import body_heights
from biodyn.walking.motive_forms import harmonics
from biodyn.walking.motive_kinematics import record_kinematics, record_kinematics_all
from biodyn.walking.motive_record import analyze_record
from biodyn.walking.simulation import periodic_response


def _stride_heights(fit, tk):
    """walk7's body displacements (m) at stride times ``tk`` under the fit's own forces."""
    ff, sch, per = fit.form, fit.schedule, fit.period_s
    coef = ff.force_coefficients(fit.theta)

    def forces(tn):
        return harmonics(tn - sch.start, per, ff.n_harmonics) @ coef.T

    resp = periodic_response(
        fit.system, sch, tk + sch.start, forces, max_step=fit.options["max_step"]
    )
    return resp.displacement[0]


@pytest.fixture(scope="module")
def three_strides():
    """The shipped record's first three strides, and markers on its clock over the first two
    (each stride's frames moved by that stride's own fitted forces)."""
    from biodyn.data import walking_grf_path

    rec = biodyn.read_grf(walking_grf_path())
    a = analyze_record(rec, max_strides=3, whole_record=False)
    t_all, y_all = [], []
    for fit, win in zip(a.stride_fits[:2], a.windows[:2], strict=True):
        first = np.ceil(win.start / 0.01) * 0.01
        tk = np.arange(first, win.start + fit.period_s - 1e-9, 0.01)
        t_all.append(tk)
        y_all.append(_stride_heights(fit, tk - win.start))
    t, y = np.concatenate(t_all), np.concatenate(y_all)
    return a, body_heights(_markers_from_bodies(t, y))


def test_every_covered_stride_is_fitted_and_matches_the_one_stride_fit(three_strides):
    a, h = three_strides
    rk = record_kinematics_all(a, h)
    assert rk.strides == (0, 1)
    assert rk.starts == (a.windows[0].start, a.windows[1].start)
    # the third stride has no marker frame: skipped with the one-stride fit's reason
    assert list(rk.skipped) == [2] and "no body height over the stride" in rk.skipped[2]
    for i, k in zip(rk.strides, rk.fits, strict=True):
        ref = record_kinematics(a, h, stride=i)
        assert np.array_equal(k.theta, ref.theta)
        assert k.force_range_bw == ref.force_range_bw
        # each stride's heights are walk7's own under that stride's forces: followed closely
        # (a stride fitted against another stride's frames would not be)
        assert min(k.r2_heights.values()) > 0.99, (i, k.r2_heights)


def test_record_ranges_are_the_union_of_the_strides(three_strides):
    a, h = three_strides
    rk = record_kinematics_all(a, h)
    rr = rk.record_ranges()
    for name in rk.fits[0].force_range_bw:
        lo = min(f.force_range_bw[name][0] for f in rk.fits)
        hi = max(f.force_range_bw[name][1] for f in rk.fits)
        lo0 = min(f.force_range_bw_force_only[name][0] for f in rk.fits)
        hi0 = max(f.force_range_bw_force_only[name][1] for f in rk.fits)
        assert rr["force_range_bw"][name] == [lo, hi]
        assert rr["force_range_bw_force_only"][name] == [lo0, hi0]
        assert rr["range_width_ratio"][name] == pytest.approx((hi - lo) / (hi0 - lo0), rel=1e-12)
        mid = 0.5 * sum(f.shrink()[name] for f in rk.fits)  # the median of two
        assert rr["median_width_ratio"][name] == pytest.approx(mid, rel=1e-12)
    d = rk.to_dict()
    assert d["stride_index"] == 0 and d["record"]["n_strides"] == 2
    assert [s["stride"] for s in d["strides"]] == [0, 1]
    assert d["strides"][1]["force_range_bw"] == rk.fits[1].force_range_bw
    assert d["skipped_strides"] == {"2": rk.skipped[2]}
    assert d["force_range_bw"] == rk.fits[0].force_range_bw  # the first stride's, as before
    json.dumps(d)


def test_markers_over_no_stride_raise_the_first_strides_error(three_strides):
    a, h = three_strides
    late = type(h)(h.t + 100.0, h.height, h.marker_set, h.rules)
    with pytest.raises(BiodynError, match="no body height over the stride"):
        record_kinematics_all(a, late)
    with pytest.raises(BiodynError, match="sigma_force_n and sigma_height_m must be positive"):
        record_kinematics_all(a, h, sigma_height_m=0.0)


def test_a_later_stride_is_used_when_the_first_is_not_covered(three_strides):
    a, h = three_strides
    sel = h.t >= a.windows[1].start
    rk = record_kinematics_all(a, type(h)(h.t[sel], h.height[sel], h.marker_set, h.rules))
    assert rk.strides == (1,) and set(rk.skipped) == {0, 2}
    assert rk.to_dict()["stride_index"] == 1


def test_cli_block_carries_every_stride_and_the_record(capsys):
    from tests.walking.test_motive_kinematics import GRF, TRC

    from biodyn.cli import main

    args = ["motive-forces", "--grf", str(GRF), "--left-force-column", "3", "--markers", str(TRC)]
    assert main([*args, "--no-whole-record", "--json"]) == 0
    block = json.loads(capsys.readouterr().out)["kinematics"]
    # the derived kineticstoolkit trial holds one stride: the record is that stride
    assert block["record"]["n_strides"] == 1 and block["skipped_strides"] == {}
    assert block["strides"][0]["force_range_bw"] == block["force_range_bw"]
    assert block["record"]["force_range_bw"] == block["force_range_bw"]
    assert block["record"]["range_width_ratio"] == pytest.approx(block["range_width_ratio"])


def test_record_table_dataset_and_netcdf(three_strides, tmp_path):
    pytest.importorskip("xarray")
    from biodyn.results import read_netcdf

    a, h = three_strides
    rk = record_kinematics_all(a, h)
    df = rk.to_pandas()
    assert len(df) == 2 * len(rk.fits[0].force_range_bw)
    for _, row in df.iterrows():
        f = rk.fits[list(rk.strides).index(row["stride"])]
        assert (row["lo_bw"], row["hi_bw"]) == tuple(f.force_range_bw[row["force"]])
        assert row["start_s"] == rk.starts[list(rk.strides).index(row["stride"])]
    assert df.attrs["n_strides"] == 2 and json.loads(df.attrs["skipped_strides"]) == {
        "2": rk.skipped[2]
    }
    ds = rk.to_xarray()
    assert ds.attrs["biodyn_result"] == "RecordKinematics"
    assert float(ds["hi_bw"].sel(stride=1, force="F3")) == rk.fits[1].force_range_bw["F3"][1]
    assert read_netcdf(rk.to_netcdf(tmp_path / "rk.nc")).identical(ds)
