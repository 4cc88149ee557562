"""Force platforms assigned to the feet from the centre of pressure (issue 17).

Synthetic walkways written with ezc3d: plates in a line, one contact each, the feet landing
80 mm either side of the line of progression; ezc3d computes the CoP from the written moments
(x = -My / Fz, y = Mx / Fz in the plate frame), so the known side of each foot is the
independent answer. Real trials: the CoP rule against the file's own heel markers (the foot
whose heel is nearest the CoP at mid-stance), on the public sample files found in the folder
``$BIODYN_SAMPLE_C3D`` (skipped when it is not set; docs/records.md names the files).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from tests.io_files.c3d_heels_synth import add_platforms

from biodyn.io.c3d import read_c3d
from biodyn.io.c3d_feet import assign_by_cop

ezc3d = pytest.importorskip("ezc3d")
RATE = 1000.0


def _walkway(
    path: Path,
    feet: str,
    *,
    up: str = "z",
    direction: int = 1,
    step: float = 0.5,
    lateral_mm: float = 80.0,
    sides: list[int] | None = None,
    events: str | None = None,
) -> Path:
    """Contact k on plate k at 0.2 + k * step s; ``feet`` ("RLRL") says whose; plates 600 mm
    long along the walk (+-y in a Z-up lab, +-z in a Y-up lab)."""
    n_pl, stance = len(feet), 0.62
    n = int((0.5 + (n_pl - 1) * step + stance) * RATE) // 10 * 10
    t = np.arange(n) / RATE
    analogs = np.zeros((6 * n_pl, n))
    corners = np.zeros((3, 4, n_pl))
    along = 1 if up == "z" else 2  # the lab axis of progression
    for k, foot in enumerate(feet):
        u = np.clip((t - (0.2 + k * step)) / stance, 0.0, 1.0)
        f = 700.0 * (np.sin(np.pi * u) + 0.18 * np.sin(3 * np.pi * u))
        # right of the direction of travel, d x up: +x walking +y in Z up, -x walking +z in Y up
        right_x = direction * (1 if up == "z" else -1)
        side = sides[k] if sides is not None else (1 if foot == "R" else -1)
        x_cop = side * right_x * lateral_mm
        fz = -f  # the force on the plate, negative under load, as vendors store it
        analogs[6 * k + 2] = fz
        analogs[6 * k + 3] = 100.0 * fz  # Mx: CoP 100 mm along the plate
        analogs[6 * k + 4] = -x_cop * fz  # My
        corners[0, :, k] = np.array([1, -1, -1, 1]) * 200.0
        corners[along, :, k] = direction * k * 600.0 + np.array([1, 1, -1, -1]) * 300.0
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["m1"]
    pts = np.zeros((4, 1, n // 10))
    pts[3] = 1
    c["data"]["points"] = pts
    add_platforms(c, analogs, corners, RATE, events, step)
    c.write(str(path))
    return path


def _expected(feet: str) -> tuple[list[int], list[int]]:
    return (
        [k + 1 for k, f in enumerate(feet) if f == "R"],
        [k + 1 for k, f in enumerate(feet) if f == "L"],
    )


@pytest.mark.parametrize(
    ("feet", "up", "direction"),
    [
        ("RLRL", "z", 1),
        ("LRLR", "z", 1),
        ("RLR", "z", -1),  # walking towards -y: the right side is -x
        ("LRL", "y", 1),  # a Y-up lab (BTS, OpenSim): the right side of +z is -x
        ("RL", "z", 1),  # two contacts: the line through the plates' centres
        ("LR", "y", -1),
    ],
)
def test_plates_to_feet_from_the_centre_of_pressure(tmp_path, feet, up, direction):
    p = _walkway(tmp_path / "walkway.c3d", feet, up=up, direction=direction)
    right, left = _expected(feet)
    rec = read_c3d(p)
    how = [c for c in rec.conversions if "centre of pressure" in c]
    assert how and f"right {','.join(map(str, right))}," in how[0]
    assert f"left {','.join(map(str, left))} " in how[0]
    assert rec.notes == ()
    # the summed forces: each foot's plates, one contact per plate, 0.2 + k * 0.5 s apart
    f = rec.force
    for k in range(len(feet)):
        at = int((0.2 + k * 0.5 + 0.31) * RATE)  # mid-stance of contact k
        mine, other = (rec.force, rec.force_left) if feet[k] == "R" else (rec.force_left, f)
        assert mine[at] == pytest.approx(700.0 * (1 - 0.18), rel=1e-3)  # closed form at u = 1/2
        assert other[at] < mine[at] / 2


@pytest.mark.parametrize(
    ("case", "why"),
    [
        ("standing", "do not follow one another"),
        ("crossing", "do not alternate"),
    ],
)
def test_no_assignment_when_the_rule_does_not_hold(tmp_path, case, why):
    if case == "standing":  # both plates loaded at once: a static trial, not a walk
        p = _walkway(tmp_path / "s.c3d", "RL", step=0.05)
    else:  # the second contact lands on the first one's side: a crossing step
        p = _walkway(tmp_path / "x.c3d", "RLRL", sides=[1, 1, -1, 1])
    rec = read_c3d(p)
    assert not any("centre of pressure" in c for c in rec.conversions)
    assert rec.force_left is None
    assert len(rec.notes) == 1 and why in rec.notes[0] and "--plate" in rec.notes[0]


def _heel_side(c: dict, plate: int, cop: np.ndarray, mid: np.ndarray) -> str | None:
    """'R' or 'L': whose heel marker is nearest the plate's mid-stance CoP (None: no markers)."""
    labels = [str(x).strip().lower() for x in c["parameters"]["POINT"]["LABELS"]["value"]]
    pts = c["data"]["points"]
    ratio = max(c["data"]["analogs"].shape[2] // pts.shape[2], 1)
    heel = {}
    for side, names in (("R", ("rhee", "r heel")), ("L", ("lhee", "l heel"))):
        idx = [i for i, lab in enumerate(labels) if lab.split(":")[-1] in names]
        if not idx:
            return None
        frames = np.unique(mid // ratio)
        frames = frames[frames < pts.shape[2]]
        dist = np.linalg.norm(pts[:3, idx[0]][:, frames] - cop[:, None], axis=0)
        dist = dist[np.isfinite(dist)]
        if dist.size == 0:
            return None
        heel[side] = float(np.mean(dist))
    return min(heel, key=heel.get)


@pytest.mark.skipif(not os.environ.get("BIODYN_SAMPLE_C3D"), reason="BIODYN_SAMPLE_C3D not set")
def test_real_trials_centre_of_pressure_agrees_with_the_heel_markers():
    from biodyn.io import c3d as c3d_module

    checked = 0
    for path in sorted(Path(os.environ["BIODYN_SAMPLE_C3D"]).glob("*.c3d")):
        try:
            c = ezc3d.c3d(str(path), extract_forceplat_data=True)
            plates, _, units = c3d_module._platforms(path, c)
        except Exception:
            continue
        an = np.asarray(c["data"]["analogs"], dtype=float)[0]
        rate = float(c["parameters"]["ANALOG"]["RATE"]["value"][0])
        forces = [c3d_module._plate_force(path, c, pl, an, units, None, [], []) for pl in plates]
        got = assign_by_cop(path, forces, rate)
        if isinstance(got, str):
            continue
        right, left, _ = got
        for number, foot in [(n, "R") for n in right] + [(n, "L") for n in left]:
            f = forces[number - 1]
            mid = np.nonzero(f > 0.5 * f.max())[0]
            cp = c["data"]["platform"][number - 1]["center_of_pressure"][:, mid]
            cop = np.mean(cp[:, np.all(np.isfinite(cp), axis=0)], axis=1)
            side = _heel_side(c, number, cop, mid)
            if side is not None:
                assert side == foot, f"{path.name}: platform {number}"
                checked += 1
    assert checked >= 6  # measured: 22 platforms on 10 trials (docs/records.md)


def test_events_that_contradict_the_centre_of_pressure_are_used_and_warned(tmp_path):
    # the file's events say the feet the other way round (as FunctionalWalk.c3d's do)
    p = _walkway(tmp_path / "ev.c3d", "RLR", events="LRL")
    rec = read_c3d(p)
    assert any(
        "from the file's foot-strike events: right 2, left 1,3" in c for c in rec.conversions
    )
    warn = [n for n in rec.notes if "centres of pressure say right 1,3, left 2" in n]
    assert len(warn) == 1 and "--plate" in warn[0]
    agree = read_c3d(_walkway(tmp_path / "ok.c3d", "RLR", events="RLR"))
    assert agree.notes == ()


def test_line_of_progression_is_directed_by_the_order_of_contact():
    # the same three CoPs walked one way and the other: the least-squares line is the same
    # (its SVD sign arbitrary), the direction of travel is not, so every lateral offset turns
    # sign; walking +y in a Z-up lab, +x is right of travel (d x up = y x z = x): negative
    from biodyn.io.c3d_feet import _sides

    cops = [np.array([80.0, 0.0, 0.0]), np.array([-80.0, 600.0, 0.0]), np.array([80.0, 1200.0, 0])]
    centres = np.zeros((3, 3))
    forward = _sides([(k + 1, 0.5 * k, p) for k, p in enumerate(cops)], centres, 2)
    backward = _sides([(3 - k, 0.5 * k, p) for k, p in enumerate(cops[::-1])], centres, 2)
    assert isinstance(forward, np.ndarray) and isinstance(backward, np.ndarray)
    # offsets from the line x = 80/3 mm: -53.3, +106.7, -53.3 (closed form)
    np.testing.assert_allclose(forward, [-160 / 3, 320 / 3, -160 / 3], atol=1e-9)
    np.testing.assert_allclose(backward, [160 / 3, -320 / 3, 160 / 3], atol=1e-9)


def test_two_platforms_side_by_side_are_not_a_line_of_progression():
    from biodyn.io.c3d_feet import _sides

    # plates side by side across the walk (centres 500 mm apart in x), the CoPs moving in y
    centres = np.array([[-250.0, 250.0], [0.0, 0.0], [0.0, 0.0]])
    contacts = [(1, 0.0, np.array([-250.0, 0.0, 0.0])), (2, 0.5, np.array([250.0, 700.0, 0.0]))]
    assert "not laid along" in _sides(contacts, centres, 2)
    # 29 degrees off the plates' line is still along it; 31 degrees is not
    for deg, ok in ((29.0, True), (31.0, False)):
        a = np.radians(deg)
        centres = np.array([[0.0, 0.0], [0.0, 600.0], [0.0, 0.0]])
        far = np.array([600.0 * np.sin(a), 600.0 * np.cos(a), 0.0])
        got = _sides([(1, 0.0, np.zeros(3)), (2, 0.5, far)], centres, 2)
        assert isinstance(got, np.ndarray) == ok
