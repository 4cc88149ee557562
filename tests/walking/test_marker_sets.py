"""The Helen Hayes and OpenSim Gait2354 marker sets (issue 21): body heights from known markers.

Independent sources: a ``.trc`` file written here with markers placed at known heights (the
rules of docs/motive_forces.md worked by hand), and the Plug-in Gait rules on the same geometry
under the other set's names.
"""

from __future__ import annotations

import numpy as np
import pytest
from tests.walking.test_motive_kinematics import _markers_from_bodies

from biodyn.errors import BiodynError
from biodyn.io.markers import MARKER_SETS, MarkerData, body_heights, read_markers

G2354 = {
    "head": ("R.Temple", "L.Temple", "Top.Head"),
    "trunk": ("Sternum", "R.Acromium", "L.Acromium"),
    "pelvis": ("R.ASIS", "L.ASIS", "V.Sacral"),
    "right_thigh": ("R.Thigh.Upper", "R.Thigh.Front", "R.Thigh.Rear"),
    "left_thigh": ("L.Thigh.Upper", "L.Thigh.Front", "L.Thigh.Rear"),
    "right_leg": ("R.Shank.Upper", "R.Shank.Front", "R.Shank.Rear"),
    "left_leg": ("L.Shank.Upper", "L.Shank.Front", "L.Shank.Rear"),
}
#: the bodies' mean heights (m) and their vertical motion amplitudes (m) in the file below
LEVEL = {"head": 1.65, "trunk": 1.35, "pelvis": 0.98, "right_thigh": 0.72, "left_thigh": 0.71}
LEVEL |= {"right_leg": 0.36, "left_leg": 0.35}
AMP = {"head": 0.02, "trunk": 0.021, "pelvis": 0.022, "right_thigh": 0.03, "left_thigh": 0.031}
AMP |= {"right_leg": 0.05, "left_leg": 0.052}


def _write_trc(path, n=60, rate=60.0):
    """A Gait2354 .trc (mm, Y up) whose three markers of each body sit at that body's known
    height + (-12, +4, +8) mm: their centroid is the body's height exactly."""
    t = np.arange(n) / rate
    names = [m for ms in G2354.values() for m in ms]
    cols = []
    for body, markers in G2354.items():
        y = LEVEL[body] + AMP[body] * np.sin(2 * np.pi * t + len(body))
        for k, _ in enumerate(markers):
            dy = (-0.012, 0.004, 0.008)[k]
            cols.append(np.column_stack([0.1 * k + t, y + dy, np.full(n, 0.05 * k)]))
    xyz = np.stack(cols, axis=1) * 1e3  # mm
    head = [
        f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{rate:.2f}\t{rate:.2f}\t{n}\t{len(names)}\tmm\t{rate:.2f}\t1\t{n}",
        "Frame#\tTime\t" + "\t\t\t".join(names),
        "\t\t" + "\t".join(f"{a}{i + 1}" for i in range(len(names)) for a in "XYZ"),
        "",
    ]
    rows = [
        f"{i + 1}\t{t[i]:.6f}\t" + "\t".join(f"{v:.6f}" for v in xyz[i].reshape(-1))
        for i in range(n)
    ]
    path.write_text("\n".join(head + rows) + "\n")
    return t


def test_gait2354_trc_gives_the_known_heights(tmp_path):
    assert "gait2354" in MARKER_SETS and "helen-hayes" in MARKER_SETS
    t = _write_trc(tmp_path / "walk.trc")
    h = body_heights(read_markers(tmp_path / "walk.trc"), marker_set="gait2354")
    assert h.estimated == (0, 1, 2, 3, 4, 5, 6)
    for j, body in enumerate(G2354):
        want = LEVEL[body] + AMP[body] * np.sin(2 * np.pi * t + len(body))
        # the file holds 6 decimals of mm: 1e-9 m
        assert h.height[:, j] == pytest.approx(want, abs=1e-8), body
    assert h.rules["right_thigh"] == (
        "centroid of the cluster R.Thigh.Upper, R.Thigh.Front, R.Thigh.Rear"
    )
    assert h.rules["pelvis"] == "mean of R.ASIS, L.ASIS, V.Sacral"
    assert h.rules["head"] == "mean of R.Temple, L.Temple, Top.Head"


def test_gait2354_without_clusters_places_the_pelvis_only(tmp_path):
    _write_trc(tmp_path / "w.trc")
    m = read_markers(tmp_path / "w.trc")
    keep = [i for i, lab in enumerate(m.labels) if lab in G2354["pelvis"]]
    sub = MarkerData(
        m.t, tuple(m.labels[i] for i in keep), m.positions[:, keep], 60.0, "mm", 1, 1.0, "p"
    )
    h = body_heights(sub, marker_set="gait2354")
    assert h.estimated == (2,)
    with pytest.raises(BiodynError, match=r"R\.ASIS, L\.ASIS, V\.Sacral"):
        body_heights(
            MarkerData(m.t, ("X",), m.positions[:, :1], 60.0, "mm", 1, 1.0, "x"), "gait2354"
        )


def _helen_hayes(m: MarkerData, sacrum: str) -> MarkerData:
    """The Plug-in Gait geometry under Helen Hayes names: the PSIS pair replaced by one sacrum
    marker at their midpoint, the joint centres as the lateral KNE/ANK markers."""
    rename = {"RKJC": "RKNE", "LKJC": "LKNE", "RAJC": "RANK", "LAJC": "LANK"}
    labels, cols = [], []
    for lab in m.labels:
        if lab in ("RPSI", "LPSI"):
            continue
        labels.append(rename.get(lab, lab))
        cols.append(m.marker(lab))
    labels.append(sacrum)
    cols.append(0.5 * (m.marker("RPSI") + m.marker("LPSI")))
    return MarkerData(m.t, tuple(labels), np.stack(cols, 1), 100.0, "m", 2, 1.0, "hh")


@pytest.mark.parametrize("sacrum", ["SACR", "VSAC"])
def test_helen_hayes_gives_the_known_heights(sacrum):
    n = 50
    t = np.arange(n) * 0.01
    y = np.zeros((n, 7))
    for j in range(2, 7):
        y[:, j] = 0.01 * (j + 1) * np.sin(2 * np.pi * t * (1 + 0.1 * j))
    pig = _markers_from_bodies(t, y)
    h = body_heights(_helen_hayes(pig, sacrum), marker_set="helen-hayes")
    assert h.estimated == (2, 3, 4, 5, 6)
    d = h.height[:, 2:] - y[:, 2:]
    # the pelvis mean moves with its markers: ASIS and the sacrum all rise by y_pelvis
    assert np.ptp(d, axis=0).max() < 1e-9
    assert h.rules["pelvis"] == f"mean of RASI, LASI, {sacrum}"
    assert h.rules["right_leg"] == "RKNE + 0.606 (RANK - RKNE)"
    assert "Harrington" in h.rules["left_thigh"]
    with pytest.raises(BiodynError, match="none of walk7's bodies"):
        body_heights(pig, marker_set="gait2354")
