"""Kinematics as data (issue 21): marker files, the Plug-in Gait body rule, and the joint fit.

Independent sources: the marker file's own text (frame count, rate, unit, a value), a C3D file
written here with known positions, the segment rules inverted by hand, and a trial simulated by
walk7 with known forces (the simulation is the closed form the joint fit must return).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from tests.walking import records_synth as rs

import biodyn
from biodyn.errors import BiodynError, DataFileError
from biodyn.io.markers import (
    LEG_FOOT_FRACTION,
    THIGH_FRACTION,
    BodyHeights,
    MarkerData,
    _hip_centres,
    body_heights,
    read_markers,
)
from biodyn.walking.identifiability import identifiability
from biodyn.walking.motive import fit_motive_forces
from biodyn.walking.motive_forms import harmonics
from biodyn.walking.motive_kinematics import _peaks, fit_with_kinematics, record_kinematics
from biodyn.walking.motive_record import analyze_record
from biodyn.walking.simulation import periodic_response

DATA = Path(__file__).parent / "data"
TRC = DATA / "walk_pig_markers.trc"
GRF = DATA / "walk_pig_grf.csv"


def test_trc_reading_matches_the_file_text():
    m = read_markers(TRC)
    lines = TRC.read_text().splitlines()
    head = dict(zip(lines[1].split("\t"), lines[2].split("\t"), strict=True))
    assert m.n_frames == int(head["NumFrames"]) == 221
    assert m.rate_hz == float(head["DataRate"]) == 100.0
    assert m.unit == head["Units"] == "mm"
    assert len(m.labels) == int(head["NumMarkers"]) == 12
    first = lines[6].split("\t")  # frame 1 (after a blank line): Frame#, Time, LASI, RASI ...
    assert m.t[0] == float(first[1]) == 1.52
    assert np.allclose(m.marker("RASI")[0], np.array(first[5:8], float) * 1e-3, atol=1e-12)
    assert m.vertical_axis == 1  # .trc: Y up (OpenSim)
    assert m.height("RASI")[0] == pytest.approx(float(first[6]) * 1e-3, abs=1e-12)
    assert np.allclose(np.diff(m.t), 0.01, atol=1e-9)  # the rate agrees with the Time column


def test_c3d_points_with_units_clock_and_vertical_axis(tmp_path):
    ezc3d = pytest.importorskip("ezc3d")
    n, rate = 30, 50.0
    xyz = np.zeros((4, 2, n))
    xyz[0, 0] = 100.0  # mm
    xyz[1, 0] = 1000.0 + 10.0 * np.arange(n)  # Y rises 10 mm a frame
    xyz[2, 1] = 5.0
    xyz[3] = 1.0
    xyz[:3, 1, 3] = np.nan  # marker B unseen at frame 3 (written with a negative residual)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["A", "B"]
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c.add_parameter("POINT", "Y_SCREEN", ["+Y"])
    c["data"]["points"] = xyz
    path = tmp_path / "pts.c3d"
    c.write(str(path))
    m = read_markers(path)
    assert (m.n_frames, m.rate_hz, m.unit, m.vertical_axis) == (n, rate, "mm", 1)
    assert np.allclose(m.height("A"), 1.0 + 0.01 * np.arange(n), atol=1e-6)
    assert np.isnan(m.marker("B")[3]).all() and np.isfinite(m.marker("B")[4]).all()
    assert m.t[1] - m.t[0] == pytest.approx(1 / rate)
    down = read_markers(path, vertical_axis="-Y")
    assert np.allclose(down.height("A"), -m.height("A"))


def _write_c3d(path, *, units="mm", screen=("+Z",), n_markers=1, rate=100.0):
    ezc3d = pytest.importorskip("ezc3d")
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = [f"M{i}" for i in range(n_markers)]
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    if screen:
        c.add_parameter("POINT", "Y_SCREEN", list(screen))
    pts = np.ones((4, n_markers, 10))
    pts[2] = 2.5  # Z
    c["data"]["points"] = pts
    if n_markers == 0:
        c["parameters"]["ANALOG"]["RATE"]["value"] = [1000.0]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = ["A1"]
        c["data"]["analogs"] = np.zeros((1, 1, 100))
    c.write(str(path))
    return path


def test_c3d_units_axis_and_empty_files(tmp_path):
    m = read_markers(_write_c3d(tmp_path / "m.c3d", units="m"))
    assert m.unit == "m" and m.height("M0") == pytest.approx(np.full(10, 2.5))
    mm = read_markers(_write_c3d(tmp_path / "mm.c3d", units="mm"))
    assert mm.height("M0") == pytest.approx(np.full(10, 2.5e-3))
    nos = _write_c3d(tmp_path / "noscreen.c3d", screen=())
    with pytest.raises(DataFileError, match="does not say which axis is vertical"):
        read_markers(nos)
    assert read_markers(nos, vertical_axis="Z").height("M0")[0] == pytest.approx(2.5e-3)
    with pytest.raises(DataFileError, match="holds no marker trajectories"):
        read_markers(_write_c3d(tmp_path / "none.c3d", n_markers=0))
    with pytest.raises(DataFileError, match="not a length unit"):
        read_markers(_write_c3d(tmp_path / "deg.c3d", units="deg"))
    with pytest.raises(BiodynError, match="no marker 'M7'"):
        mm.marker("M7")


def test_marker_file_errors(tmp_path):
    bad = tmp_path / "inches.trc"
    text = TRC.read_text().splitlines()
    text[2] = text[2].replace("\tmm\t", "\tin\t")
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(DataFileError, match="not a length unit"):
        read_markers(bad)
    cells = list(text)
    cells[2] = cells[2].replace("\tin\t", "\tmm\t")
    cells[7] = cells[7].replace("\t", "\tx", 3)
    bad.write_text("\n".join(cells) + "\n")
    with pytest.raises(DataFileError, match=r"inches.trc:8: a frame must hold numbers"):
        read_markers(bad)
    back = list(text)
    back[2] = cells[2]
    back[7] = back[7].replace("\t1.5300\t", "\t1.5100\t")
    bad.write_text("\n".join(back) + "\n")
    with pytest.raises(DataFileError, match="frame times do not increase"):
        read_markers(bad)
    bad.write_text("Frame#\tTime\n1\t0\n")
    with pytest.raises(DataFileError, match=r"not a \.trc file"):
        read_markers(bad)
    with pytest.raises(DataFileError, match=r"\.c3d or \.trc"):
        read_markers(GRF)
    with pytest.raises(BiodynError, match="marker_set must be one of plug-in-gait"):
        body_heights(read_markers(TRC), marker_set="oxford-foot")
    with pytest.raises(BiodynError, match="vertical_axis must be X, Y or Z"):
        read_markers(TRC, vertical_axis="up")


def _markers_from_bodies(t: np.ndarray, y: np.ndarray) -> MarkerData:
    """Plug-in Gait markers whose rules give back heights ``y`` (n, 7) + constants: the pelvis
    translates level (so the Harrington hip centres move with it), and the knee and ankle
    centres are placed by inverting the thigh and leg fractions by hand."""
    n = t.size
    base = {"RASI": (0.15, 0.10, 0.95), "LASI": (-0.15, 0.10, 0.95)}
    base |= {"RPSI": (0.05, -0.08, 1.0), "LPSI": (-0.05, -0.08, 1.0)}
    pos = {k: np.tile(v, (n, 1)) for k, v in base.items()}
    for v in pos.values():
        v[:, 2] += y[:, 2]
    # the hip centres by the reader's Harrington rule: they translate with the level pelvis
    probe = MarkerData(t, tuple(pos), np.stack(list(pos.values()), 1), 100.0, "m", 2, 1.0, "x")
    hips = _hip_centres(probe)
    assert hips is not None
    assert np.ptp(hips[0][:, 2] - y[:, 2]) < 1e-12
    for k, side in enumerate("RL"):
        z_hip = hips[k][:, 2]
        z_knee = (y[:, 3 + k] + 0.5 - (1 - THIGH_FRACTION) * z_hip) / THIGH_FRACTION
        z_ank = (y[:, 5 + k] + 0.25 - (1 - LEG_FOOT_FRACTION) * z_knee) / LEG_FOOT_FRACTION
        sx = 0.12 if side == "R" else -0.12
        pos[side + "KJC"] = np.column_stack([np.full(n, sx), np.zeros(n), z_knee])
        pos[side + "AJC"] = np.column_stack([np.full(n, sx), np.zeros(n), z_ank])
    return MarkerData(t, tuple(pos), np.stack(list(pos.values()), 1), 100.0, "m", 2, 1.0, "syn")


@pytest.fixture(scope="module")
def synthetic():
    """A stride simulated by walk7 with known forces: one admissible force set of the shipped
    record's first stride that the regularization does NOT choose (the largest pelvis peak)."""
    from biodyn.data import walking_grf_path

    rec = biodyn.read_grf(walking_grf_path())
    fit0 = analyze_record(rec, max_strides=1, whole_record=False).stride_fits[0]
    path = np.vstack([fit0.solution.path.theta, fit0.theta[None]])
    peaks = _peaks(fit0, path)
    sst = np.sum((fit0.data.y - fit0.data.y.mean()) ** 2)
    ok = (peaks.max(axis=1) <= fit0.max_force_bound_n) & (
        1 - np.append(fit0.solution.path.rss, fit0.solution.rss) / sst > fit0.r2 - 0.002
    )
    true = path[np.nonzero(ok)[0][np.argmax(peaks[ok, 0])]]
    ff, sch, system, per = fit0.form, fit0.schedule, fit0.system, fit0.period_s
    coef = ff.force_coefficients(true)

    def forces(tn):
        return harmonics(tn - sch.start, per, ff.n_harmonics) @ coef.T

    step = fit0.options["max_step"]
    tau = np.round(np.mod(fit0.data.tau, per) / 1e-5) * 1e-5
    tu, inv = np.unique(tau, return_inverse=True)
    t1 = periodic_response(system, sch, tu + sch.start, forces, max_step=step)
    data = dataclasses.replace(fit0.data, y=t1.ground_forces[0][inv.reshape(-1), 0])
    tk = np.arange(0.0, per, 0.01)
    yk = periodic_response(system, sch, tk + sch.start, forces, max_step=step).displacement[0]
    fit = fit_motive_forces(system, data, contact_anchor=1.0, max_step=step)
    start = 3.0  # any clock: the markers are placed on it
    markers = _markers_from_bodies(tk + start, yk)
    return {"fit": fit, "true": true, "yk": yk, "markers": markers, "start": start}


def test_plug_in_gait_rules_give_the_body_heights_back(synthetic):
    h = body_heights(synthetic["markers"])
    assert h.estimated == (2, 3, 4, 5, 6)  # no head or trunk markers: not placed
    d = h.height[:, 2:] - synthetic["yk"][:, 2:]
    assert np.ptp(d, axis=0).max() < 1e-9  # the heights up to a constant offset
    assert set(h.rules) == {"pelvis", "right_thigh", "left_thigh", "right_leg", "left_leg"}


def test_cast_landmarks_give_the_same_heights(synthetic):
    # the same geometry under the CAST names: epicondyles and malleoli placed symmetrically
    # about the joint centres (so their midpoints are the centres)
    m = synthetic["markers"]
    names = {"RASI": "R_IAS", "LASI": "L_IAS", "RPSI": "R_IPS", "LPSI": "L_IPS"}
    labels, cols = [], []
    for lab in m.labels:
        p = m.marker(lab)
        if lab in names:
            labels.append(names[lab])
            cols.append(p)
            continue
        side, joint = lab[0], lab[1:]
        pair = ("_FLE", "_FME") if joint == "KJC" else ("_FAL", "_TAM")
        for sgn, suffix in zip((1.0, -1.0), pair, strict=True):
            labels.append(side + suffix)
            cols.append(p + sgn * np.array([0.05, 0.0, 0.01]))
    cast = MarkerData(m.t, tuple(labels), np.stack(cols, 1), 100.0, "m", 2, 1.0, "cast")
    h_pig, h_cast = body_heights(m), body_heights(cast, marker_set="cast")
    assert np.allclose(h_cast.height[:, 2:], h_pig.height[:, 2:], atol=1e-12)
    assert "mid R_FLE/R_FME" in h_cast.rules["right_leg"]


def test_a_vertical_axis_pointing_down_is_refused():
    # the pelvis would lie below the legs: a silently inverted motion otherwise
    with pytest.raises(BiodynError, match=r"pelvis lies .* below the leg centres"):
        body_heights(read_markers(TRC, vertical_axis="-Y"))


def test_synthetic_trial_returns_the_forces_and_the_ranges_shrink(synthetic):
    fit, true = synthetic["fit"], synthetic["true"]
    heights = body_heights(synthetic["markers"])
    k = fit_with_kinematics(fit, heights, synthetic["start"])
    tt = np.linspace(0.0, fit.period_s, 481)
    f_true = fit.form.forces(true, tt)[:, 2:]
    scale = np.abs(f_true).max()
    err_joint = np.abs(fit.form.forces(k.theta, tt)[:, 2:] - f_true).max() / scale
    err_force = np.abs(fit.form.forces(fit.theta, tt)[:, 2:] - f_true).max() / scale
    # the ground force alone leaves the pelvis/limb split to the regularization (35 % of the
    # peak off here); with the heights the L-curve's remaining bias is below 10 % (7.5 %)
    assert err_force > 0.25
    assert err_joint < 0.10 and err_joint < err_force / 3
    assert min(k.r2_heights.values()) > 0.999  # the model's own heights are followed
    ratios = k.shrink()
    assert max(ratios.values()) < 0.75, ratios
    # the ranges without kinematics are the identifiability block's (the same rule)
    ref = identifiability(fit)["force_range_bw"]
    for name, (lo, hi) in k.force_range_bw_force_only.items():
        assert (lo, hi) == pytest.approx(tuple(ref[name]), rel=1e-10)
    # the true forces lie in both ranges (they explain the record as well as the best)
    true_peaks = _peaks(fit, true[None])[0] / fit.body_weight_n
    for i, name in enumerate(k.force_range_bw):
        lo, hi = k.force_range_bw_force_only[name]
        assert lo - 1e-9 <= true_peaks[i] <= hi + 1e-9


def test_a_body_with_a_marker_gap_is_dropped_and_said(synthetic):
    h = body_heights(synthetic["markers"])
    height = h.height.copy()
    height[10:14, 5] = np.nan  # the right leg's markers unseen for 4 frames
    gap = BodyHeights(h.t, height, h.marker_set, h.rules)
    k = fit_with_kinematics(synthetic["fit"], gap, synthetic["start"])
    assert "right_leg" not in k.bodies and len(k.bodies) == 4
    assert k.to_dict()["dropped_bodies"] == {
        "right_leg": f"markers missing in 4 of {h.t.size} frames of the stride"
    }
    with pytest.raises(BiodynError, match="right_leg: markers missing in 4"):
        fit_with_kinematics(synthetic["fit"], gap, synthetic["start"], bodies=["right_leg"])


def test_heights_outside_the_stride_are_refused(synthetic):
    h = body_heights(synthetic["markers"])
    late = BodyHeights(h.t + 100.0, h.height, h.marker_set, h.rules)
    with pytest.raises(BiodynError, match="no body height over the stride"):
        fit_with_kinematics(synthetic["fit"], late, synthetic["start"])


def test_real_plug_in_gait_trial():
    """The derived kineticstoolkit trial (tests/walking/data/NOTICE.md): markers and forces on
    one clock; measured here on 2026-12-23 (docs/motive_forces.md)."""
    rec = biodyn.read_grf(GRF, left_force_column=3)
    a = analyze_record(rec, whole_record=False)
    k = record_kinematics(a, body_heights(read_markers(TRC)))
    assert k.bodies == ("pelvis", "right_thigh", "left_thigh", "right_leg", "left_leg")
    # the pelvis follows its markers; the ground force costs about 0.0002 of R^2
    assert k.r2_heights["pelvis"] > 0.75  # 0.82
    assert k.r2_force_only - k.r2_force < 0.005
    # the pelvis and thigh ranges shrink (to 0.11 and 0.18 of their widths); the leg's does not
    ratios = k.shrink()
    assert ratios["F3"] < 0.3 and ratios["F4"] < 0.4
    assert k.to_dict()["range_width_ratio"] == ratios


def test_cli_markers_block_is_the_python_joint_fit(capsys):
    from biodyn.cli import main

    args = ["motive-forces", "--grf", str(GRF), "--left-force-column", "3"]
    code = main([*args, "--markers", str(TRC), "--no-whole-record", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    block = out["kinematics"]
    rec = biodyn.read_grf(GRF, left_force_column=3)
    ref = record_kinematics(
        analyze_record(rec, whole_record=False), body_heights(read_markers(TRC))
    )
    # (one approx per force: pytest 9.2 refuses approx of a mapping of lists)
    assert block["force_range_bw"].keys() == ref.force_range_bw.keys()
    for k, want in ref.force_range_bw.items():
        assert block["force_range_bw"][k] == pytest.approx(want, rel=1e-9)
    assert block["r2_heights"] == pytest.approx(ref.r2_heights, rel=1e-9)
    assert block["marker_set"] == "plug-in-gait" and block["stride"] == "first"
    assert block["sigma_height_m"] == 0.005 and block["sigma_force_n"] == 20.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--markers", "same"], "--markers same needs --grf FILE.c3d"),
        (["--markers", "missing.trc"], "--markers"),
        (["--markers", str(TRC), "--height-sigma-mm", "0"], "--height-sigma-mm must be positive"),
        (["--markers", str(TRC), "--vertical-axis", "W"], "vertical_axis must be X, Y or Z"),
        (["--markers", str(TRC), "--marker-bodies", "pelvis,head"], "do not place the head"),
        (["--markers", str(TRC), "--marker-bodies", "hip"], "'hip' is not one of walk7's"),
    ],
)
def test_cli_marker_errors_are_one_line(tmp_path, capsys, extra, message):
    from biodyn.cli import main

    strides = tmp_path / "s.csv"
    args = ["motive-forces", "--grf", str(GRF), "--left-force-column", "3"]
    assert main([*args, *extra, "--strides-out", str(strides)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("biodyn: error: ") and message in err[0]
    assert not strides.exists()  # nothing half-written


def test_c3d_markers_and_forces_share_the_file_clock(tmp_path):
    # a trial whose first frame is not the first: the markers' times must be the forces'
    # (biodyn.io.c3d.read_c3d's), or the joint fit would read the wrong frames
    ezc3d = pytest.importorskip("ezc3d")
    from biodyn.io.c3d import read_c3d

    path = rs.write_c3d(tmp_path / "trial.c3d", rs.walking())
    c = ezc3d.c3d(str(path))
    c["header"]["points"]["first_frame"] = 152
    c.write(str(path))
    m, rec = read_markers(path, vertical_axis="Z"), read_c3d(path)
    per = round(rec.t.size / m.n_frames)
    assert m.t[0] == pytest.approx(152 / m.rate_hz) and m.t[0] > 3.0
    assert np.allclose(m.t, rec.t[::per][: m.n_frames], atol=1e-9)


def test_hip_centres_are_harrington_2007_by_hand():
    # a pelvis 240 mm wide (ASIS) and 150 mm deep (mid-ASIS to mid-PSIS), level, facing +y,
    # its right ASIS on +x: Harrington et al. 2007 in mm, x anterior, y up, z right:
    # x = -0.24 * 150 - 9.9 = -45.9, y = -0.30 * 240 - 10.9 = -82.9, z = +-(0.33 * 240 + 7.3)
    pos = {
        "RASI": (0.12, 0.0, 1.0),
        "LASI": (-0.12, 0.0, 1.0),
        "RPSI": (0.04, -0.15, 1.0),
        "LPSI": (-0.04, -0.15, 1.0),
    }
    arr = np.stack([np.tile(v, (3, 1)) for v in pos.values()], 1)
    m = MarkerData(np.arange(3) * 0.01, tuple(pos), arr, 100.0, "m", 2, 1.0, "hand")
    right, left = _hip_centres(m)
    z = (0.33 * 240 + 7.3) * 1e-3
    assert right[0] == pytest.approx([z, -45.9e-3, 1.0 - 82.9e-3], abs=1e-12)
    assert left[0] == pytest.approx([-z, -45.9e-3, 1.0 - 82.9e-3], abs=1e-12)
    # with a sacrum instead of the PSIS pair (midway between them) the same centres
    sac = {k: v for k, v in pos.items() if "PSI" not in k} | {"SACR": (0.0, -0.15, 1.0)}
    arr2 = np.stack([np.tile(v, (3, 1)) for v in sac.values()], 1)
    m2 = MarkerData(m.t, tuple(sac), arr2, 100.0, "m", 2, 1.0, "hand")
    assert _hip_centres(m2)[0][0] == pytest.approx(right[0], abs=1e-12)
    h = body_heights(m2)
    assert h.rules["pelvis"] == "mean of RASI, LASI, SACR" and h.height[0, 2] == 1.0


def test_kinematic_fit_table_dataset_and_netcdf(synthetic, tmp_path):
    """The table's ranges are the fit's ranges, the width ratio their widths' quotient worked
    out here, and the netCDF file gives the same Dataset back."""
    pytest.importorskip("xarray")
    from biodyn.results import read_netcdf

    heights = body_heights(synthetic["markers"])
    k = fit_with_kinematics(synthetic["fit"], heights, synthetic["start"])
    df = k.to_pandas()
    assert list(df["force"]) == list(k.force_range_bw)
    for _, row in df.iterrows():
        lo, hi = k.force_range_bw[row["force"]]
        lo0, hi0 = k.force_range_bw_force_only[row["force"]]
        assert (row["lo_bw"], row["hi_bw"]) == (lo, hi)
        assert row["width_ratio"] == pytest.approx((hi - lo) / (hi0 - lo0), rel=1e-12)
    assert df.attrs["r2_force"] == k.r2_force and df.attrs["bodies"] == list(k.bodies)
    ds = k.to_xarray()
    assert ds.attrs["biodyn_result"] == "KinematicFit"
    f = next(iter(k.force_range_bw))
    assert float(ds["hi_bw"].sel(force=f)) == k.force_range_bw[f][1]
    assert read_netcdf(k.to_netcdf(tmp_path / "k.nc")).identical(ds)
    assert k == fit_with_kinematics(synthetic["fit"], heights, synthetic["start"])
