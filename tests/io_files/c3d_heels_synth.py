"""C3D trials with foot markers on known platforms, written with ezc3d (tests of io/c3d_heels.py).

Plate k is 400 x 600 mm, centred at ``centres[k]`` (mm, Z up, the plate frame along the lab's),
and carries one contact of ``feet[k]`` ("R"/"L") at 0.2 + 0.7 k s (0.62 s long). ezc3d computes the centre of
pressure from the written moments (x = -My / Fz, y = Mx / Fz in the plate frame): during the
contact it sits at the plate's centre + (``side * 80``, 100 + 5 cos) mm (right of the direction
of travel +y is +x). Each foot's markers sit at fixed offsets from the CoP point of the plate of
its latest contact (its first before it; a foot on no plate at (+-250, -800)): heel (0, -60), toe (0, +100), ankle (+-40 outwards, -30) mm; its heel is 40 mm
high during its own contact and 120 mm otherwise. So the truth is known by construction: the
standing foot's nearest marker is its ankle, hypot(40, 30 -+ 5) ~ 50 mm from the CoP.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

RATE = 1000.0
FRAME_RATE = 100.0
STANCE = 0.62
#: contact k starts at 0.2 + k STEP s: the contacts do not overlap
STEP = 0.7
#: marker offsets from the foot's CoP point (mm), ankle x outwards (times the side)
OFFSETS = {"HEE": (0.0, -60.0), "TOE": (0.0, 100.0), "ANK": (40.0, -30.0)}


def cop_point(centre: tuple[float, float], foot: str, lateral: float = 80.0) -> np.ndarray:
    """Mean floor-plane CoP (mm) of a contact of ``foot`` on a plate centred at ``centre``."""
    side = 1.0 if foot == "R" else -1.0
    return np.array([centre[0] + side * lateral, centre[1] + 100.0])


def write_trial(
    path: Path,
    feet: str,
    centres: list[tuple[float, float]] | None = None,
    *,
    names: str = "pig",
    moments: bool = True,
    gaps: dict[str, tuple[float, float]] | None = None,
    events: str | None = None,
    with_feet: bool = True,
) -> Path:
    """Write the trial; ``gaps`` maps a marker label to a time span (s) it was not seen."""
    import ezc3d

    n_pl = len(feet)
    centres = centres or [(0.0, 600.0 * k) for k in range(n_pl)]
    n = int((0.5 + (n_pl - 1) * STEP + STANCE) * RATE) // 10 * 10
    t = np.arange(n) / RATE
    tf = np.arange(n // 10) / FRAME_RATE
    analogs = np.zeros((6 * n_pl, n))
    corners = np.zeros((3, 4, n_pl))
    markers: dict[str, np.ndarray] = {}
    for k, foot in enumerate(feet):
        u = np.clip((t - (0.2 + k * STEP)) / STANCE, 0.0, 1.0)
        f = 700.0 * (np.sin(np.pi * u) + 0.18 * np.sin(3 * np.pi * u))
        cx, cy = cop_point(centres[k], foot) - np.asarray(centres[k])
        fz = -f
        analogs[6 * k + 2] = fz
        if moments:
            analogs[6 * k + 3] = (cy + 5.0 * np.cos(2 * np.pi * u)) * fz  # Mx
            analogs[6 * k + 4] = -cx * fz  # My
        corners[0, :, k] = centres[k][0] + np.array([1, -1, -1, 1]) * 200.0
        corners[1, :, k] = centres[k][1] + np.array([1, 1, -1, -1]) * 300.0
    for foot in "RL":
        side = 1.0 if foot == "R" else -1.0
        mine = [k for k, f in enumerate(feet) if f == foot]
        base = np.tile(np.array([[side * 250.0], [-800.0]]), tf.size)  # a foot on no plate
        on = np.zeros(tf.size, dtype=bool)
        for k in mine:  # over the plate of its latest contact (its first one before)
            base[:, (tf >= 0.2 + k * STEP) | (k == mine[0])] = cop_point(centres[k], foot)[:, None]
            on |= (tf >= 0.2 + k * STEP) & (tf <= 0.2 + k * STEP + STANCE)
        prefix = {"pig": foot, "cast": f"{foot}_"}[names]
        for mk, (dx, dy) in OFFSETS.items():
            label = (
                prefix + {"pig": mk, "cast": {"HEE": "FCC", "TOE": "FM1", "ANK": "FAL"}[mk]}[names]
            )
            xyz = np.zeros((3, tf.size))
            xyz[0] = base[0] + (dx * side if mk == "ANK" else dx)
            xyz[1] = base[1] + dy
            xyz[2] = np.where(on, 40.0, 120.0) + {"HEE": 0.0, "TOE": -10.0, "ANK": 40.0}[mk]
            if gaps and label in gaps:
                lo, hi = gaps[label]
                xyz[:, (tf >= lo) & (tf <= hi)] = np.nan
            markers[label] = xyz
    labels = list(markers) if with_feet else ["m1"]
    pts = np.ones((4, len(labels), tf.size))
    for i, lab in enumerate(labels):
        if with_feet:
            pts[:3, i] = markers[lab]
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [FRAME_RATE]
    c["parameters"]["POINT"]["LABELS"]["value"] = labels
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c["data"]["points"] = pts
    add_platforms(c, analogs, corners, RATE, events, STEP)
    c.write(str(path))
    return path


def add_platforms(c, analogs, corners, rate, events=None, step=0.0):
    """Type-2 force platforms (six channels each: Fx Fy Fz Mx My Mz, in N and N mm) on an
    ezc3d object, with foot-strike events at 0.2 + k step s of the sides ``events`` ("RLRL").
    Shared by the C3D writers of test_c3d_feet.py and this module."""
    import ezc3d

    n_pl = corners.shape[2]
    c["parameters"]["ANALOG"]["RATE"]["value"] = [rate]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = [
        f"{a}{k + 1}" for k in range(n_pl) for a in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
    ]
    c["parameters"]["ANALOG"]["UNITS"]["value"] = ["N"] * 6 * n_pl
    c["data"]["analogs"] = analogs[np.newaxis]
    ints = {
        "USED": [n_pl],
        "TYPE": [2] * n_pl,
        "CHANNEL": [[6 * k + 1 + r for k in range(n_pl)] for r in range(6)],
        "ZERO": [0, 0],
    }
    for name, v in ints.items():  # ezc3d writes lists as floats; its CoP needs INT here
        c.add_parameter("FORCE_PLATFORM", name, v)
        c["parameters"]["FORCE_PLATFORM"][name]["type"] = ezc3d.ezc3d.INT
    c.add_parameter("FORCE_PLATFORM", "CORNERS", corners)
    c.add_parameter("FORCE_PLATFORM", "ORIGIN", np.zeros((3, n_pl)))
    if events is not None:  # foot strikes at the contacts, with these sides
        times = [0.2 + k * step for k in range(n_pl)]
        c.add_parameter("EVENT", "LABELS", ["Foot Strike"] * n_pl)
        c.add_parameter("EVENT", "CONTEXTS", ["Right" if e == "R" else "Left" for e in events])
        c.add_parameter("EVENT", "TIMES", [[0.0] * n_pl, times])
