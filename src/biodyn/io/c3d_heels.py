"""Which foot stands on each force platform of a C3D trial, from the file's foot markers.

Used by :func:`biodyn.io.c3d.read_c3d` to check the platforms a user names (``--plate``,
``--left-plate``) and the file's events, and to assign the platforms when neither the events
nor the centre-of-pressure rule (:mod:`biodyn.io.c3d_feet`) can. The rule (docs/records.md,
"Platforms checked against the foot markers"):

1. a contact is a run of vertical force above 50 N for at least 0.1 s (the rule of
   :mod:`biodyn.io.c3d_feet`); its mid-stance is the samples where the force exceeds half the
   contact's peak, each matched to the marker frame it falls in (the analog samples per frame
   are the file's samples over its frames);
2. the foot markers are those of :data:`FOOT_MARKERS`: heel, toe and ankle of each side under
   the Plug-in Gait / Helen Hayes names (``RHEE``, ``RTOE``, ``RANK``, ``L...``) or the CAST
   names of Qualisys' and Visual3D's templates (``R_FCC``, ``R_FM1``, ``R_FM5``, ``R_FAL``,
   ``L_...``); the first set whose markers the file holds is used;
3. **with a centre of pressure** (the platform's moments, as ezc3d computes it; a CoP that
   moves less than 1 mm over mid-stance is a platform without moment channels): in every
   mid-stance sample, the floor-plane distance from the CoP to the nearest marker of each foot;
   the contact's distance for a foot is its mean over the samples where that foot was seen.
   The foot nearer by at least :data:`NEAR_MM` stands on the plate;
4. **without one** (a file with the vertical force alone): the foot whose heel marker is lower
   by at least :data:`LOWER_MM` (mean height above the plate's surface over mid-stance) and
   inside the plate's ``FORCE_PLATFORM:CORNERS`` in the floor plane for most of mid-stance;
5. the floor's normal is the lab axis along which the platforms' corners do not vary; up is
   the side of the plates the markers are on;
6. a platform stepped on several times must carry the same foot each time.

It cannot say (and says why) when the file has no foot markers, when a foot's markers were not
seen during a contact, when both feet are about equally near, or when the corners are missing.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biodyn.io.c3d_feet import _LOADED_N, _MIN_CONTACT_S, _platform_data, _points_to_mm, _runs

__all__ = [
    "FOOT_MARKERS",
    "LOWER_MM",
    "NEAR_MM",
    "MarkerFeet",
    "PlateFoot",
    "assign_by_markers",
    "feet_on_plates",
]

#: Foot marker sets: per side, the heel marker first, then toe(s) and ankle.
FOOT_MARKERS: dict[str, dict[str, tuple[str, ...]]] = {
    "plug-in-gait": {"right": ("RHEE", "RTOE", "RANK"), "left": ("LHEE", "LTOE", "LANK")},
    "cast": {
        "right": ("R_FCC", "R_FM1", "R_FM5", "R_FAL"),
        "left": ("L_FCC", "L_FM1", "L_FM5", "L_FAL"),
    },
}
#: How much nearer to the centre of pressure (mm) the standing foot's markers must be: the
#: standing foot's nearest marker is 30-50 mm from it, the other foot's 300-450 mm on the
#: public Plug-in Gait trials (docs/records.md), half a step width (50-100 mm) at the least.
NEAR_MM = 50.0
#: How much lower (mm) the standing foot's heel must be than the other (standing heel 30-60 mm
#: above the plate, the swinging one 110-140 mm on the same trials).
LOWER_MM = 30.0
_SIDES = ("right", "left")


@dataclass(frozen=True)
class PlateFoot:
    """The answer for one loaded platform.

    Attributes
    ----------
    platform : int
        Platform number (from 1).
    foot : str or None
        ``"right"``, ``"left"``, or None when the markers cannot say (``why``).
    right_mm, left_mm : float
        The right and left foot's measure (mm): distance from the centre of pressure (rule
        ``"centre of pressure"``) or heel height above the plate (``"heel height"``); NaN when
        not seen.
    rule : str
        ``"centre of pressure"`` or ``"heel height"``.
    why : str
        Why the markers cannot say ("" when ``foot`` is set).
    """

    platform: int
    foot: str | None
    right_mm: float
    left_mm: float
    rule: str
    why: str = ""

    def measures(self) -> str:
        """The two feet's measures, for a message."""
        what = "from the centre of pressure" if self.rule == "centre of pressure" else "high"
        kind = "markers" if self.rule == "centre of pressure" else "heel"
        return (
            f"the right foot's {kind} {self.right_mm:.0f} mm {what}, the left's "
            f"{self.left_mm:.0f} mm"
        )

    def describe(self) -> str:
        """One clause: the platform, the foot and the measures."""
        return f"platform {self.platform}: {self.foot or 'cannot say'} ({self.measures()})"


@dataclass(frozen=True)
class MarkerFeet:
    """The foot markers' answer for a trial's loaded platforms.

    Attributes
    ----------
    plates : tuple of PlateFoot
        One per loaded platform, by number (empty when ``why`` says the rule cannot be used).
    marker_set : str
        The key of :data:`FOOT_MARKERS` used ("" when none).
    why : str
        Why no platform can be judged ("" otherwise).
    """

    plates: tuple[PlateFoot, ...]
    marker_set: str = ""
    why: str = ""

    def foot_of(self, platform: int) -> PlateFoot | None:
        """The answer for one platform (None when it is not loaded or not judged)."""
        return next((x for x in self.plates if x.platform == platform), None)

    @property
    def right(self) -> list[int]:
        """Platforms the markers put the right foot on."""
        return [x.platform for x in self.plates if x.foot == "right"]

    @property
    def left(self) -> list[int]:
        """Platforms the markers put the left foot on."""
        return [x.platform for x in self.plates if x.foot == "left"]


def _foot_set(labels: list[str]) -> str:
    """The first marker set of which the file holds a heel marker of both sides."""
    low = {s.strip().upper() for s in labels}
    for name, sides in FOOT_MARKERS.items():
        if all(sides[s][0] in low for s in _SIDES):
            return name
    return ""


def _mean_seen(x: NDArray[np.float64]) -> float:
    """Mean of the finite values (NaN when none)."""
    ok = np.isfinite(x)
    return float(np.mean(x[ok])) if ok.any() else float("nan")


def _inside(quad: NDArray[np.float64], pts: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether floor points (n, 2) lie inside the convex quadrilateral (4, 2) of corners."""
    edge = np.roll(quad, -1, axis=0) - quad
    rel = pts[:, np.newaxis, :] - quad[np.newaxis]
    cross = edge[np.newaxis, :, 0] * rel[..., 1] - edge[np.newaxis, :, 1] * rel[..., 0]
    return np.asarray(np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1))


def _judge(
    number: int,
    right: float,
    left: float,
    rule: str,
    inside: tuple[bool, bool] = (True, True),
) -> PlateFoot:
    """The nearer (CoP rule) or lower (heel rule) foot by the margin, or why not."""
    if not (np.isfinite(right) and np.isfinite(left)):
        side = "right" if not np.isfinite(right) else "left"
        why = f"the {side} foot's markers were not seen during its contact"
        return PlateFoot(number, None, right, left, rule, why)
    margin = NEAR_MM if rule == "centre of pressure" else LOWER_MM
    if abs(right - left) < margin:
        why = f"both feet are within {margin:.0f} mm of each other"
        return PlateFoot(number, None, right, left, rule, why)
    foot = "right" if right < left else "left"
    if not inside[_SIDES.index(foot)]:
        why = f"the lower heel ({foot}) is not inside the platform's corners"
        return PlateFoot(number, None, right, left, rule, why)
    return PlateFoot(number, foot, right, left, rule)


def _contact(
    number: int,
    mid: NDArray[np.intp],
    frames: NDArray[np.intp],
    feet: dict[str, NDArray[np.float64]],
    cop: NDArray[np.float64] | None,
    quad: NDArray[np.float64],
    up: int,
    up_sign: float,
    level: float,
) -> PlateFoot:
    """One contact judged: ``feet`` maps a side to its markers (frames, markers, 3) in mm."""
    horiz = [k for k in range(3) if k != up]
    c = np.empty((0, 2)) if cop is None else cop[horiz][:, mid].T  # (samples, 2)
    seen = np.isfinite(c).all(axis=1)
    c = c[seen]
    # a CoP that does not move is no CoP (a platform without moment channels gives its origin)
    if c.shape[0] and np.ptp(c, axis=0).max() >= 1.0:
        dist = []
        for side in _SIDES:
            m = feet[side][frames[seen]][..., horiz]  # (samples, markers, 2)
            d = np.hypot(m[..., 0] - c[:, np.newaxis, 0], m[..., 1] - c[:, np.newaxis, 1])
            dist.append(_mean_seen(np.fmin.reduce(d, axis=1)))
        return _judge(number, dist[0], dist[1], "centre of pressure")
    heights, inside = [], []
    for side in _SIDES:
        heel = feet[side][frames, 0]  # (samples, 3)
        seen = np.isfinite(heel).all(axis=1)
        heights.append(_mean_seen(up_sign * (heel[:, up] - level)))
        inside.append(
            bool(np.mean(_inside(quad, heel[seen][:, horiz])) > 0.5) if seen.any() else False
        )
    return _judge(number, heights[0], heights[1], "heel height", (inside[0], inside[1]))


def feet_on_plates(
    forces: list[NDArray[np.float64]],
    rate: float,
    feet: dict[str, NDArray[np.float64]],
    corners: NDArray[np.float64],
    cops: list[NDArray[np.float64]] | None = None,
) -> tuple[PlateFoot, ...]:
    """Every loaded platform's foot, from arrays.

    ``forces``: upward vertical forces (N) at ``rate`` (Hz); ``feet``: per side
    (``"right"``, ``"left"``) the foot markers (frames, markers, 3) in mm, heel first;
    ``corners``: (3, 4, platforms) in mm; ``cops``: per platform (3, samples) in mm, or None.
    """
    up = int(np.argmin(np.ptp(corners.reshape(3, -1), axis=1)))
    level = float(np.mean(corners[up]))
    n_frames = feet["right"].shape[0]
    heel_up = _mean_seen(np.concatenate([feet[s][:, 0, up] for s in _SIDES]))
    up_sign = 1.0 if not heel_up < level else -1.0
    horiz = [k for k in range(3) if k != up]
    out = []
    for i, f in enumerate(forces):
        runs = [(a, b) for a, b in _runs(f > _LOADED_N) if (b - a) / rate >= _MIN_CONTACT_S]
        per = max(round(f.size / n_frames), 1)  # analog samples per marker frame
        said = []
        for a, b in runs:
            mid = np.arange(a, b)[f[a:b] > 0.5 * np.max(f[a:b])]
            frames = np.minimum(mid // per, n_frames - 1)
            cop = None if cops is None else cops[i]
            quad = corners[horiz][:, :, i].T
            said.append(_contact(i + 1, mid, frames, feet, cop, quad, up, up_sign, level))
        if not said:
            continue
        feet_said = {x.foot for x in said}
        if len(feet_said) > 1:
            first = said[0]
            why = "its contacts are of different feet (or some cannot say)"
            said = [PlateFoot(i + 1, None, first.right_mm, first.left_mm, first.rule, why)]
        out.append(said[0])
    return tuple(out)


def assign_by_markers(
    path: str | Path, forces: list[NDArray[np.float64]], rate: float
) -> MarkerFeet:
    """Which foot stands on each loaded platform of a C3D file, from its foot markers.

    ``forces`` are the platforms' upward vertical forces (N) as :func:`~biodyn.io.c3d.read_c3d`
    reads them, at ``rate`` (Hz). Returns the answers with the measures for the messages, or
    why the markers cannot say (no foot markers, no corners).
    """
    got = _platform_data(Path(path))
    cops: list[NDArray[np.float64]] | None
    if isinstance(got, str):  # ezc3d refuses platforms it cannot process: the heel rule alone
        import ezc3d

        c: Any = ezc3d.c3d(str(path))
        cops = None
    else:
        c, cops, _ = got
    params = c["parameters"]
    labels = [str(s).strip().upper() for s in params["POINT"]["LABELS"]["value"]]
    name = _foot_set(labels)
    if not name:
        return MarkerFeet((), "", "the file has no foot markers (RHEE/LHEE or R_FCC/L_FCC)")
    try:
        corners = np.asarray(params["FORCE_PLATFORM"]["CORNERS"]["value"], dtype=float)
        corners = corners.reshape(3, 4, -1)
    except (KeyError, ValueError):
        corners = np.empty((3, 4, 0))
    if corners.shape[2] < len(forces) or (cops is not None and len(cops) != len(forces)):
        return MarkerFeet((), name, "the platforms' corners are missing")
    to_mm = _points_to_mm(params)
    pts = np.asarray(c["data"]["points"], dtype=float)[:3] * to_mm  # (3, markers, frames)
    feet = {}
    for side in _SIDES:
        idx = [labels.index(m) for m in FOOT_MARKERS[name][side] if m in labels]
        feet[side] = np.moveaxis(pts[:, idx, :], (0, 1, 2), (2, 1, 0))  # (frames, markers, 3)
    scaled = None if cops is None else [x * to_mm for x in cops]
    plates = feet_on_plates(forces, rate, feet, corners[:, :, : len(forces)] * to_mm, scaled)
    return MarkerFeet(plates, name)
