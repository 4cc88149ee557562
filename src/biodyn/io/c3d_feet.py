"""Force platforms of a C3D walking trial assigned to the feet from the centre of pressure.

Used by :func:`biodyn.io.c3d.read_c3d` when the user names no platform and the file holds no
gait events. The rule (docs/records.md, "Platforms to feet"):

1. every loaded platform (vertical force above 50 N for at least 0.1 s) must carry exactly one
   contact, as on an overground walkway (a plate stepped on twice, or a treadmill, cannot be
   told apart by this rule: no assignment), and each contact must start after the middle of
   the previous one (stepping, not standing on two plates);
2. the contact's position is its mean centre of pressure while the force exceeds half its peak
   (mid-stance, where the CoP is well defined), as ezc3d computes it from the platform's
   channels, ``FORCE_PLATFORM:CORNERS`` and ``ORIGIN`` (the vendors' formula, in the lab frame);
3. the floor's normal is the lab axis along which the platforms' corners do not vary, and
   its positive direction is up (Z up in Vicon, Qualisys, Motion Lab; Y up in BTS and
   OpenSim labs);
4. the line of progression is the least-squares line through the contacts' CoPs (three or
   more contacts) or the line through the two platforms' centres (two contacts, plates laid
   along the walkway), directed by the order of contact in time;
5. a foot lands on its own side of that line: a contact right of the direction of travel is
   the right foot. Feet alternate, so the side of the first contact follows from all of them
   (``sum_k (-1)^k offset_k``); any contact more than :data:`SIDE_MM` on the wrong side of the
   alternation means the rule does not hold (crossing steps, a turn): no assignment.

Limits: it needs the platforms' moments (a file with the vertical force alone has no CoP),
a straight walk, and the lab's vertical axis pointing up; a trial with one loaded platform
cannot say which foot it is.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["SIDE_MM", "assign_by_cop"]

#: Lateral offset from the line of progression (mm) beyond which a contact's side counts: the
#: feet land about 50-100 mm either side of it (half a step width).
SIDE_MM = 15.0
_LOADED_N = 50.0
_MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "m": 1000.0}
_MIN_CONTACT_S = 0.1


def _runs(on: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Start and end (exclusive) indices of the runs of True."""
    d = np.diff(np.concatenate([[0], on.astype(np.int8), [0]]))
    return list(zip(np.nonzero(d == 1)[0].tolist(), np.nonzero(d == -1)[0].tolist(), strict=True))


def _contacts(
    forces: list[NDArray[np.float64]], cops: list[NDArray[np.float64]], rate: float
) -> list[tuple[int, float, NDArray[np.float64]]] | str:
    """(platform number, onset s, mean mid-stance CoP) of every loaded platform, in time
    order, or why the rule cannot be used."""
    out = []
    for i, (f, cop) in enumerate(zip(forces, cops, strict=True)):
        runs = [(a, b) for a, b in _runs(f > _LOADED_N) if (b - a) / rate >= _MIN_CONTACT_S]
        if not runs:
            continue
        if len(runs) > 1:
            return f"platform {i + 1} carries {len(runs)} contacts (one foot each time?)"
        a, b = runs[0]
        mid = np.arange(a, b)[f[a:b] > 0.5 * np.max(f[a:b])]
        p = cop[:, mid]
        p = p[:, np.all(np.isfinite(p), axis=0)]
        if p.shape[1] == 0:
            return f"platform {i + 1} has no centre of pressure"
        out.append((i + 1, a / rate, np.mean(p, axis=1), b / rate))
    if len(out) < 2:
        return "fewer than two platforms are loaded"
    out.sort(key=lambda c: c[1])
    for (_, on0, _, off0), (_, on1, _, _) in itertools.pairwise(out):
        if on1 <= 0.5 * (on0 + off0):  # standing on two plates, not stepping from one
            return "the contacts do not follow one another (standing rather than walking?)"
    return [(n, on, cop) for n, on, cop, _ in out]


def _sides(
    contacts: list[tuple[int, float, NDArray[np.float64]]],
    centres: NDArray[np.float64],
    up: int,
) -> NDArray[np.float64] | str:
    """Signed lateral offsets (mm; negative: right of the direction of travel)."""
    horiz = [k for k in range(3) if k != up]
    pts = np.array([c[2][horiz] for c in contacts])
    times = np.array([c[1] for c in contacts])
    if len(contacts) >= 3:
        ref = pts
    else:  # two contacts: the line through their platforms' centres
        ref = np.array([centres[horiz, c[0] - 1] for c in contacts])
    c0 = ref.mean(axis=0)
    _, _, vt = np.linalg.svd(ref - c0)
    d = vt[0]
    if np.dot(pts[-1] - pts[0], d) * (times[-1] - times[0]) < 0:
        d = -d
    travel = pts[-1] - pts[0]
    if len(contacts) == 2 and abs(np.dot(travel, d)) < np.cos(np.radians(30)) * np.hypot(*travel):
        return "the two platforms are not laid along the direction of travel"
    rel = pts - c0
    # cross(d, r) . up with the floor axes in ascending order: (x, y) under z and (y, z) under
    # x are right-handed, (x, z) under y is not (x cross z = -y)
    sign = -1.0 if up == 1 else 1.0
    return np.asarray(sign * (d[0] * rel[:, 1] - d[1] * rel[:, 0]), dtype=float)


def _platform_data(path: Path) -> tuple[Any, list[NDArray[np.float64]], NDArray[np.float64]] | str:
    """The file as ezc3d reads it with its platforms' data: ``(c3d, centres of pressure
    (3, samples) per platform, corners (3, 4, platforms))`` in the file's point units, or why
    ezc3d cannot compute them (the reason for a message)."""
    try:
        import ezc3d

        c: Any = ezc3d.c3d(str(path), extract_forceplat_data=True)
        plats = c["data"]["platform"]
        cops = [np.asarray(pf["center_of_pressure"], dtype=float) for pf in plats]
        corners = np.stack([np.asarray(pf["corners"], dtype=float) for pf in plats], axis=2)
    except Exception as exc:  # ezc3d refuses platforms it cannot process (types, parameters)
        return f"ezc3d cannot compute the centres of pressure ({str(exc)[:80]})"
    return c, cops, corners


def _points_to_mm(params: Any) -> float:
    """Millimetres per unit of the file's point coordinates (``POINT:UNITS`` mm, cm or m, the
    units :mod:`biodyn.io.markers` reads; mm when absent or other, the C3D default)."""
    units = params.get("POINT", {}).get("UNITS", {}).get("value") or ["mm"]
    return _MM_PER_UNIT.get(str(units[0]).strip().lower(), 1.0)


def assign_by_cop(
    path: Path, forces: list[NDArray[np.float64]], rate: float
) -> tuple[list[int], list[int], str] | str:
    """Right and left platforms (numbers from 1) and the sentence that says how, or why not.

    ``forces`` are the platforms' upward vertical forces (N) as :func:`~biodyn.io.c3d.read_c3d`
    reads them, sampled at ``rate`` (Hz).
    """
    got = _platform_data(path)
    if isinstance(got, str):
        return got
    c, cops, corners = got
    if len(cops) != len(forces) or corners.shape[:2] != (3, 4):
        return "the platforms' corners are missing"
    to_mm = _points_to_mm(c["parameters"])
    up = int(np.argmin(np.ptp(corners.reshape(3, -1), axis=1)))
    found = _contacts(forces, [x * to_mm for x in cops], rate)
    if isinstance(found, str):
        return found
    side = _sides(found, corners.mean(axis=1) * to_mm, up)
    if isinstance(side, str):
        return side
    alt = (-1.0) ** np.arange(side.size)
    first_right = float(np.sum(alt * side)) < 0
    expect = -alt if first_right else alt  # the sign each contact's offset should have
    wrong = np.nonzero((side * expect < 0) & (np.abs(side) > SIDE_MM))[0]
    if wrong.size or not np.any(np.abs(side) > SIDE_MM):
        return "the centres of pressure do not alternate sides of the line of progression"
    right = [n for (n, _, _), e in zip(found, expect, strict=True) if e < 0]
    left = [n for (n, _, _), e in zip(found, expect, strict=True) if e > 0]
    order = ", ".join(str(n) for n, _, _ in found)
    offs = ", ".join(f"{x:+.0f}" for x in side)
    note = (
        f"platforms assigned to the feet from the centre of pressure: contacts in time order on "
        f"platforms {order}, {offs} mm from the line of progression (right of it: the right "
        f"foot): right {','.join(map(str, right))}, left {','.join(map(str, left))} "
        "(--plate and --left-plate choose them)"
    )
    return right, left, note
