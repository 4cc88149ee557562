"""Marker trajectories (C3D POINT data, OpenSim ``.trc`` text) and walk7's body heights.

:func:`read_markers` reads a file's markers into :class:`MarkerData`: times (s), labels and
positions in metres (the file's unit, ``mm`` or ``m``, converted), NaN where a marker was not
seen, and the lab's vertical axis (C3D: ``POINT:Y_SCREEN``, the axis Vicon, Qualisys and Motion
Lab files draw upwards; ``.trc``: Y, OpenSim's convention), unless ``vertical_axis`` states it.
C3D files are read with the one import of ezc3d in :mod:`biodyn.io.c3d`.

:func:`body_heights` turns the markers into the vertical positions (m) of walk7's seven bodies
with a documented marker set (:data:`MARKER_SETS`). ``"plug-in-gait"`` (Vicon Plug-in Gait, lower
body and trunk), with the segment-centre rule of each body (the other sets below):

============  =========================================================================
body          centre (vertical coordinate)
============  =========================================================================
m1 head       mean of LFHD, RFHD, LBHD, RBHD (full-body set only)
m2 trunk      mean of C7, T10, CLAV, STRN (full-body set only)
m3 pelvis     mean of LASI, RASI, LPSI, RPSI (SACR for the two PSIS when they are absent)
m4/m5 thigh   hip joint centre + 0.433 (knee joint centre - hip joint centre): Dempster's
              thigh fraction from the hip (Winter 2009, Biomechanics and Motor Control of
              Human Movement, 4th ed., Table 4.1)
m6/m7 leg     knee joint centre + 0.606 (ankle joint centre - knee joint centre): Dempster's
              "foot and leg" fraction from the knee (same table; walk7's m6/m7 are the leg
              with the foot)
============  =========================================================================

``"cast"``: the anatomical landmarks of the CAST protocol (Cappozzo et al. 1995, Clin Biomech
10:171-178) under the names of Qualisys' and Visual3D's templates: head L_HDF, R_HDF, L_HDB,
R_HDB; trunk CV7, TV8, SNJ, SXS; pelvis L_IAS, R_IAS, L_IPS, R_IPS; the knee centre the midpoint
of the epicondyles {R,L}_FLE/_FME and the ankle centre that of the malleoli {R,L}_FAL/_TAM (the
ISB definitions, Wu et al. 2002, J Biomech 35:543-548), with the same fractions.

``"helen-hayes"``: the Helen Hayes (Davis et al. 1991, Hum Mov Sci 10:575-587; Kadaba et al.
1990, J Orthop Res 8:383-392) lower-body set, Plug-in Gait's ancestor: pelvis mean of RASI, LASI
and the sacrum marker (SACR, or VSAC as some Vicon files name it); the hip centre by Harrington
with the sacrum for the mid-PSIS; the knee and ankle centres the lateral KNE and ANK markers;
the same fractions (no head or trunk).

``"gait2354"``: the marker names of OpenSim's Gait2354 example (``subject01_walk1.trc``):
head mean of R.Temple, L.Temple, Top.Head; trunk mean of Sternum, R.Acromium, L.Acromium;
pelvis mean of R.ASIS, L.ASIS, V.Sacral. The set has no knee or ankle markers, only
segment-fixed clusters, so the thigh is the centroid of {R,L}.Thigh.Upper/Front/Rear and the
leg the centroid of {R,L}.Shank.Upper/Front/Rear: points fixed in the segment near its middle,
whose vertical motion stands for that of its centre of mass (they differ by the segment's
rotation times the distance between them, a few mm in walking).

The hip joint centre is Harrington et al. (2007, J Biomech 40:595-602) in the pelvis frame
(origin mid-ASIS; z to the right ASIS, x anterior from mid-PSIS, y up): x = -0.24 PD - 9.9 mm,
y = -0.30 PW - 10.9 mm, z = +-(0.33 PW + 7.3 mm), PW the ASIS distance and PD the mid-ASIS to
mid-PSIS depth. The knee and ankle joint centres are Plug-in Gait's own modelled points
(``LKJC``/``RKJC``, ``LAJC``/``RAJC``) when the file carries them, else the lateral markers
``KNE``/``ANK`` (whose vertical offset from the joint centre changes only with the segment's
rotation about the mediolateral axis). The heights must put the pelvis above the leg centres, or
the vertical axis is refused (some writers' ``POINT:Y_SCREEN`` points down: the ezc3d test file
``Qualisys.c3d`` says ``-Z`` with its head at +1.46 m on Z). Only vertical *motion* is used by the fit (each body's
mean over a stride is removed), so constant offsets of these rules do not matter.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biodyn.errors import BiodynError, DataFileError

__all__ = [
    "BODIES",
    "MARKER_SETS",
    "BodyHeights",
    "MarkerData",
    "body_heights",
    "read_markers",
]

#: walk7's bodies in coordinate order (m1..m7).
BODIES = ("head", "trunk", "pelvis", "right_thigh", "left_thigh", "right_leg", "left_leg")
#: Marker sets :func:`body_heights` supports.
MARKER_SETS = ("plug-in-gait", "cast", "helen-hayes", "gait2354")
_UNITS = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}
_AXES = {"X": 0, "Y": 1, "Z": 2}
#: Dempster's centre-of-mass fractions from the proximal joint (Winter 2009, Table 4.1).
THIGH_FRACTION = 0.433
LEG_FOOT_FRACTION = 0.606


@dataclass(frozen=True)
class MarkerData:
    """Marker trajectories of one file.

    Attributes
    ----------
    t : ndarray (n_frames,)
        Frame times (s) on the file's clock: a C3D file's frame number (its header's first
        frame on) over the rate, as :func:`biodyn.io.c3d.read_c3d` times the forces; a
        ``.trc`` file's Time column.
    labels : tuple of str
        Marker labels as in the file.
    positions : ndarray (n_frames, n_markers, 3)
        Lab coordinates (m); NaN where the marker was not seen.
    rate_hz : float
        Frame rate (Hz).
    unit : str
        The file's length unit (``"mm"``, ``"cm"`` or ``"m"``; positions are converted to m).
    vertical_axis : int
        Index (0, 1, 2 = X, Y, Z) of the lab's vertical axis.
    vertical_sign : float
        +1 when that axis points up, -1 when it points down.
    source : str
        The file.
    """

    t: NDArray[np.float64]
    labels: tuple[str, ...]
    positions: NDArray[np.float64]
    rate_hz: float
    unit: str
    vertical_axis: int
    vertical_sign: float
    source: str

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.t.size)

    def has(self, label: str) -> bool:
        """Whether the file has a marker of this label with at least one seen frame."""
        i = self._index(label)
        return i is not None and bool(np.isfinite(self.positions[:, i, 0]).any())

    def _index(self, label: str) -> int | None:
        low = [s.strip().lower() for s in self.labels]
        key = label.strip().lower()
        return low.index(key) if key in low else None

    def marker(self, label: str) -> NDArray[np.float64]:
        """Positions (n_frames, 3) of one marker (m); labels match without case."""
        i = self._index(label)
        if i is None:
            raise BiodynError(
                f"{self.source}: no marker {label!r}; the file has "
                f"{', '.join(self.labels[:40])}{' ...' if len(self.labels) > 40 else ''}"
            )
        return self.positions[:, i, :]

    def height(self, label: str) -> NDArray[np.float64]:
        """Vertical coordinate (m, up positive) of one marker."""
        return self.vertical_sign * self.marker(label)[:, self.vertical_axis]


def _axis(spec: str) -> tuple[int, float]:
    s = spec.strip().upper()
    sign = -1.0 if s.startswith("-") else 1.0
    s = s.lstrip("+-")
    if s not in _AXES:
        raise BiodynError(f"vertical_axis must be X, Y or Z with an optional sign; got {spec!r}")
    return _AXES[s], sign


def _unit(unit: str, path: Path) -> float:
    u = unit.strip().lower()
    if u not in _UNITS:
        raise DataFileError(
            f"{path}: marker unit {unit!r} is not a length unit (expected mm, cm or m)"
        )
    return _UNITS[u]


def _read_c3d(path: Path, vertical_axis: str | None) -> MarkerData:
    from biodyn.io import c3d as c3d_io

    c = c3d_io._open(path)
    params = c["parameters"]
    pts = np.asarray(c["data"]["points"], dtype=float)  # (4, n_markers, n_frames)
    labels = tuple(str(s) for s in (c3d_io._value(params, "POINT", "LABELS") or []))
    rate = c3d_io._first_number(c3d_io._value(params, "POINT", "RATE"))
    if pts.shape[1] == 0 or not labels:
        raise DataFileError(f"{path}: the file holds no marker trajectories (POINT:USED is 0)")
    if rate is None or rate <= 0:
        raise DataFileError(f"{path}: POINT:RATE is missing or not positive")
    units = c3d_io._value(params, "POINT", "UNITS")
    unit = str(units[0] if isinstance(units, (list, tuple)) and units else units or "mm")
    factor = _unit(unit, path)
    screen = c3d_io._value(params, "POINT", "Y_SCREEN")
    if vertical_axis is None:
        if not screen:
            raise DataFileError(
                f"{path}: the file does not say which axis is vertical (no POINT:Y_SCREEN); "
                "state it (--vertical-axis Z, vertical_axis='Z')"
            )
        vertical_axis = str(screen[0] if isinstance(screen, (list, tuple)) else screen)
    ax, sign = _axis(vertical_axis)
    n = min(pts.shape[1], len(labels))
    xyz = np.moveaxis(pts[:3, :n, :], (0, 1, 2), (2, 1, 0)) * factor  # (frames, markers, 3)
    # an unseen marker (negative residual in the file) is NaN as ezc3d reads it
    first = int(c["header"]["points"].get("first_frame", 0))  # the clock of biodyn.io.c3d
    t = (first + np.arange(xyz.shape[0])) / rate
    return MarkerData(t, labels[:n], xyz, float(rate), unit, ax, sign, str(path))


def _read_trc(path: Path, vertical_axis: str | None) -> MarkerData:
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise DataFileError(f"{path}: cannot be read ({exc})") from None
    if len(lines) < 6 or not lines[0].startswith("PathFileType"):
        raise DataFileError(f"{path}:1: not a .trc file (its first line must be PathFileType ...)")
    keys = lines[1].split("\t")
    vals = lines[2].split("\t")
    head = {k.strip(): v.strip() for k, v in zip(keys, vals, strict=False)}
    try:
        rate = float(head["DataRate"])
        n_markers = int(head["NumMarkers"])
    except (KeyError, ValueError):
        raise DataFileError(f"{path}:3: DataRate and NumMarkers must be numbers") from None
    factor = _unit(head.get("Units", ""), path)
    names = [s.strip() for s in lines[3].split("\t")[2:] if s.strip()]
    if len(names) < n_markers:
        raise DataFileError(f"{path}:4: {len(names)} marker names for NumMarkers {n_markers}")
    rows, times = [], []
    for k, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        cells = line.split("\t")
        try:
            times.append(float(cells[1]))
            vals_k = [float(c) if c.strip() else np.nan for c in cells[2 : 2 + 3 * n_markers]]
        except (ValueError, IndexError):
            raise DataFileError(f"{path}:{k}: a frame must hold numbers") from None
        vals_k += [np.nan] * (3 * n_markers - len(vals_k))
        rows.append(vals_k)
    if not rows:
        raise DataFileError(f"{path}: no frames")
    t = np.asarray(times)
    if np.any(np.diff(t) <= 0):
        raise DataFileError(f"{path}: frame times do not increase")
    xyz = np.asarray(rows).reshape(len(rows), n_markers, 3) * factor
    ax, sign = _axis(vertical_axis or "Y")
    unit = head.get("Units", "").strip()
    return MarkerData(t, tuple(names[:n_markers]), xyz, rate, unit, ax, sign, str(path))


def read_markers(path: str | Path, *, vertical_axis: str | None = None) -> MarkerData:
    """Read the marker trajectories of a ``.c3d`` or ``.trc`` file.

    Parameters
    ----------
    path : str or Path
        The file; its extension chooses the reader.
    vertical_axis : str, optional
        ``"X"``, ``"Y"`` or ``"Z"``, optionally signed (``"-Y"``). Default: the file's
        (C3D ``POINT:Y_SCREEN``; ``.trc``: ``"Y"``, OpenSim's convention).
    """
    p = Path(path)
    if not p.is_file():
        raise DataFileError(f"marker file {p} does not exist")
    ext = p.suffix.lower()
    if ext == ".c3d":
        return _read_c3d(p, vertical_axis)
    if ext == ".trc":
        return _read_trc(p, vertical_axis)
    raise DataFileError(
        f"{p}: markers are read from .c3d or .trc files; got {ext or 'no extension'}"
    )


@dataclass(frozen=True)
class BodyHeights:
    """Vertical positions of walk7's bodies estimated from markers.

    Attributes
    ----------
    t : ndarray (n_frames,)
        Frame times (s).
    height : ndarray (n_frames, 7)
        Height of the centre of m1..m7 (m, up positive); a column of NaN for a body the
        marker set cannot place with the file's markers.
    marker_set : str
        The rule used.
    rules : dict
        Per estimated body, the markers and the rule (for the JSON).
    """

    t: NDArray[np.float64]
    height: NDArray[np.float64]
    marker_set: str
    rules: dict[str, str]

    @property
    def estimated(self) -> tuple[int, ...]:
        """Indices (0-based) of the bodies with an estimate."""
        return tuple(int(j) for j in np.nonzero(np.isfinite(self.height).any(axis=0))[0])


@dataclass(frozen=True)
class _SetSpec:
    """Marker names of one set (``{s}``: the side letter or prefix of that set)."""

    head: tuple[str, ...]
    trunk: tuple[str, ...]
    asis: tuple[str, str]  # right, left
    psis: tuple[str, ...]  # right, left (or none)
    sacrum: tuple[str, ...]  # the names a sacrum marker may have, the first present used
    knee: tuple[tuple[str, ...], ...]  # options per side, "{s}" replaced; the mean of each
    ankle: tuple[tuple[str, ...], ...]
    sides: tuple[str, str]  # right, left
    # segment-fixed clusters whose centroid stands for the thigh / the leg (no joint markers)
    thigh_cluster: tuple[str, ...] = ()
    leg_cluster: tuple[str, ...] = ()


_SETS = {
    "plug-in-gait": _SetSpec(
        head=("LFHD", "RFHD", "LBHD", "RBHD"),
        trunk=("C7", "T10", "CLAV", "STRN"),
        asis=("RASI", "LASI"),
        psis=("RPSI", "LPSI"),
        sacrum=("SACR",),
        knee=(("{s}KJC",), ("{s}KNE",)),
        ankle=(("{s}AJC",), ("{s}ANK",)),
        sides=("R", "L"),
    ),
    "cast": _SetSpec(
        head=("L_HDF", "R_HDF", "L_HDB", "R_HDB"),
        trunk=("CV7", "TV8", "SNJ", "SXS"),
        asis=("R_IAS", "L_IAS"),
        psis=("R_IPS", "L_IPS"),
        sacrum=(),
        knee=(("{s}_FLE", "{s}_FME"),),
        ankle=(("{s}_FAL", "{s}_TAM"),),
        sides=("R", "L"),
    ),
    "helen-hayes": _SetSpec(
        head=(),
        trunk=(),
        asis=("RASI", "LASI"),
        psis=(),
        sacrum=("SACR", "VSAC"),
        knee=(("{s}KNE",),),
        ankle=(("{s}ANK",),),
        sides=("R", "L"),
    ),
    "gait2354": _SetSpec(
        head=("R.Temple", "L.Temple", "Top.Head"),
        trunk=("Sternum", "R.Acromium", "L.Acromium"),
        asis=("R.ASIS", "L.ASIS"),
        psis=(),
        sacrum=("V.Sacral",),
        knee=(),
        ankle=(),
        sides=("R", "L"),
        thigh_cluster=("{s}.Thigh.Upper", "{s}.Thigh.Front", "{s}.Thigh.Rear"),
        leg_cluster=("{s}.Shank.Upper", "{s}.Shank.Front", "{s}.Shank.Rear"),
    ),
}


def _mean_of(m: MarkerData, names: tuple[str, ...]) -> NDArray[np.float64] | None:
    if not names or not all(m.has(n) for n in names):
        return None
    return np.mean([m.marker(n) for n in names], axis=0)


def _hip_centres(
    m: MarkerData, spec: _SetSpec | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """Right and left hip joint centres (n_frames, 3) by Harrington et al. 2007."""
    spec = _SETS["plug-in-gait"] if spec is None else spec
    if not (m.has(spec.asis[0]) and m.has(spec.asis[1])):
        return None
    rasi, lasi = m.marker(spec.asis[0]), m.marker(spec.asis[1])
    psis = _mean_of(m, spec.psis)
    sacrum = _sacrum(m, spec)
    if psis is None and sacrum is not None:
        psis = _mean_of(m, (sacrum,))
    if psis is None:
        return None
    mid = 0.5 * (rasi + lasi)
    z = rasi - lasi
    pw = np.linalg.norm(z, axis=1, keepdims=True)
    z = z / pw
    x = mid - psis
    pd = np.linalg.norm(x, axis=1, keepdims=True)
    x = x - np.sum(x * z, axis=1, keepdims=True) * z
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    pw_mm, pd_mm = pw * 1e3, pd * 1e3
    hx, hy, hz = -0.24 * pd_mm - 9.9, -0.30 * pw_mm - 10.9, 0.33 * pw_mm + 7.3
    right = mid + 1e-3 * (hx * x + hy * y + hz * z)
    left = mid + 1e-3 * (hx * x + hy * y - hz * z)
    return right, left


def _sacrum(m: MarkerData, spec: _SetSpec) -> str | None:
    """The set's sacrum marker the file has (the first of its names), if any."""
    return next((n for n in spec.sacrum if m.has(n)), None)


def _joint(
    m: MarkerData, side: str, options: tuple[tuple[str, ...], ...]
) -> tuple[NDArray[np.float64], str] | None:
    """The first option whose markers the file has: their mean, and its description."""
    for names in options:
        full = tuple(n.format(s=side) for n in names)
        c = _mean_of(m, full)
        if c is not None:
            return c, full[0] if len(full) == 1 else "mid " + "/".join(full)
    return None


def _check_up(m: MarkerData, h: NDArray[np.float64]) -> None:
    """The vertical axis must put the pelvis above the legs (a wrong sign inverts the motion)."""
    if not (np.isfinite(h[:, 2]).any() and np.isfinite(h[:, 5:]).any()):
        return
    if np.nanmean(h[:, 2]) > np.nanmean(h[:, 5:]):
        return
    gap = np.nanmean(h[:, 5:]) - np.nanmean(h[:, 2])
    axis = "-+"[int(m.vertical_sign > 0)] + "XYZ"[m.vertical_axis]
    flip = "+-"[int(m.vertical_sign > 0)] + "XYZ"[m.vertical_axis]
    raise BiodynError(
        f"{m.source}: along the vertical axis used ({axis}) the pelvis lies {gap:.2f} m below "
        f"the leg centres: that axis points down; state the vertical axis ({flip}?) with "
        "--vertical-axis (vertical_axis=)"
    )


def body_heights(markers: MarkerData, marker_set: str = "plug-in-gait") -> BodyHeights:
    """Heights (m) of walk7's bodies from markers by a marker set (module docstring)."""
    if marker_set not in MARKER_SETS:
        raise BiodynError(f"marker_set must be one of {', '.join(MARKER_SETS)}; got {marker_set!r}")
    m, spec = markers, _SETS[marker_set]
    ax, sign = m.vertical_axis, m.vertical_sign
    h = np.full((m.n_frames, 7), np.nan)
    rules: dict[str, str] = {}
    for j, names in ((0, spec.head), (1, spec.trunk)):
        c = _mean_of(m, names)
        if c is not None:
            h[:, j] = sign * c[:, ax]
            rules[BODIES[j]] = "mean of " + ", ".join(names)
    pelvis_names: tuple[str, ...] = (*spec.asis, *spec.psis)
    pel = _mean_of(m, pelvis_names) if spec.psis else None
    sacrum = _sacrum(m, spec)
    if pel is None and sacrum is not None:
        pelvis_names = (*spec.asis, sacrum)
        pel = _mean_of(m, pelvis_names)
    if pel is not None:
        h[:, 2] = sign * pel[:, ax]
        rules["pelvis"] = "mean of " + ", ".join(pelvis_names)
    hips = _hip_centres(m, spec)
    for k, side in enumerate(spec.sides):
        for j, cluster in ((3 + k, spec.thigh_cluster), (5 + k, spec.leg_cluster)):
            names = tuple(n.format(s=side) for n in cluster)
            c = _mean_of(m, names)
            if c is not None:
                h[:, j] = sign * c[:, ax]
                rules[BODIES[j]] = "centroid of the cluster " + ", ".join(names)
        knee = _joint(m, side, spec.knee)
        ankle = _joint(m, side, spec.ankle)
        if hips is not None and knee is not None:
            hip = hips[k]
            h[:, 3 + k] = sign * (hip + THIGH_FRACTION * (knee[0] - hip))[:, ax]
            rules[BODIES[3 + k]] = (
                f"hip centre (Harrington 2007) + {THIGH_FRACTION} ({knee[1]} - hip centre)"
            )
        if knee is not None and ankle is not None:
            h[:, 5 + k] = sign * (knee[0] + LEG_FOOT_FRACTION * (ankle[0] - knee[0]))[:, ax]
            rules[BODIES[5 + k]] = f"{knee[1]} + {LEG_FOOT_FRACTION} ({ankle[1]} - {knee[1]})"
    if not rules:
        joints = (*spec.knee[:1], *spec.ankle[:1], spec.thigh_cluster, spec.leg_cluster)
        need = ", ".join(
            (*spec.asis, *spec.psis, *spec.sacrum[:1], *(n for j in joints for n in j))
        )
        raise BiodynError(
            f"{m.source}: none of walk7's bodies can be placed with the {marker_set} marker set "
            f"(it needs {need.replace('{s}', 'R/L ')})"
        )
    _check_up(m, h)
    return BodyHeights(m.t, h, marker_set, rules)
