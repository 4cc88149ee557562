"""Read vertical ground reaction forces of force platforms from C3D files (optional: ezc3d).

C3D is the motion-capture laboratories' file format. Its force platforms are described by the
``FORCE_PLATFORM`` parameter group (``USED``, ``TYPE``, ``CHANNEL``: the 1-based analog channels
of each platform, ``ZERO``: the unloaded frames of the baseline) and their signals are analog
channels (``ANALOG:LABELS``, ``ANALOG:UNITS``, ``ANALOG:RATE``; ezc3d returns them already
multiplied by their scale factors, offsets and ``GEN_SCALE`` applied). The vertical force of a
platform is its third channel (Fz) for platform types 1, 2 and 4, and the sum of its four
vertical channels (5-8) for type 3 (Kistler-style).

What this reader does, as the vendors' own tools do (docs/records.md):

- **Parameters cross-checked** before use (``USED`` against ``CHANNEL`` and ``TYPE``, channels
  inside ``ANALOG:LABELS``), and a **truncated file** (fewer frames read than its header
  announces) refused: one line, no traceback.
- **Units** read per channel: ``N``, ``nt``, ``Newton``, ``kN``, ``lbf``; a channel marked ``V``
  whose values exceed any analog input range (more than 20 in magnitude) holds calibrated
  newtons (Qualisys writes ``V`` on them) and is read so with a note; any other unit is refused
  and ``--force-unit`` declares it.
- **Baseline**: the mean over the ``FORCE_PLATFORM:ZERO`` frames is removed (``[0, 0]`` or an
  empty range: none).
- **Sign**: C3D stores the force *on* the plate in the plate's frame, so the vertical force of
  a loaded plate is negative on most files (Vicon, Motion Lab/AMTI, BTS, Qualisys). The
  reaction force upward is what is fitted: a plate whose loaded excursion is negative is
  negated (a note says so); ``--invert-force`` flips the result once more (an override).
- **Several plates per foot** (``plate="4,1"``) are summed; the same plate for both feet is
  refused.
- **Metadata**: the subject's mass (``PROCESSING:Bodymass``, ``SUBJECT:WEIGHT``, ``SUBJECTS:WEIGHT``,
  kept when 20-250 kg) and the gait events (``EVENT:CONTEXTS/LABELS/TIMES``: "Left/Right Foot
  Strike/Off", or ``LHS``/``RTO``-style labels) are kept on the record.
- **Platforms to feet** (none named): the events, else the centre of pressure
  (:mod:`biodyn.io.c3d_feet`), else the foot markers (:mod:`biodyn.io.c3d_heels`); platforms
  named, or assigned by events, are checked against the foot markers (a warning).

Numbering: platforms and analog channels count from 1, as the file's ``FORCE_PLATFORM:CHANNEL``
entries do and as every column option of biodyn does.

Install the reader with ``pip install biodyn[c3d]`` (it is the maintained ezc3d package).
"""

from __future__ import annotations

import struct
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biodyn.errors import DataFileError
from biodyn.io.grf import FORCE_UNITS, GroundForceRecord

__all__ = ["C3D_FORCE_UNITS", "file_events", "plate_names", "read_c3d"]

#: Unit spellings of force channels in C3D files and their factor to newtons.
C3D_FORCE_UNITS = {
    "n": 1.0,
    "nt": 1.0,
    "newton": 1.0,
    "newtons": 1.0,
    "kn": 1000.0,
    "lbf": FORCE_UNITS["lbf"],
    "lb": FORCE_UNITS["lbf"],
}

#: Largest magnitude an analog input in volts can reach (ADC ranges are +-10 V at most).
_VOLT_RANGE = 20.0


def _ezc3d() -> Any:
    try:
        import ezc3d
    except ImportError:
        raise DataFileError(
            "reading C3D files needs the ezc3d package: pip install 'biodyn[c3d]' (or pip "
            "install ezc3d)"
        ) from None
    return ezc3d


def _value(params: Any, group: str, name: str) -> Any:
    try:
        return params[group][name]["value"]
    except (KeyError, TypeError):
        return None


def _first_number(v: Any) -> float | None:
    try:
        a = np.asarray(v, dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    return float(a[0]) if a.size and np.isfinite(a[0]) else None


def _platforms(path: Path, c: Any) -> tuple[list[dict[str, Any]], list[str], list[str]]:
    """The platforms of the file, every parameter cross-checked (one-line errors)."""
    params = c["parameters"]
    labels = [str(x).strip() for x in (_value(params, "ANALOG", "LABELS") or [])]
    units = [str(x).strip() for x in (_value(params, "ANALOG", "UNITS") or [])]
    used = _first_number(_value(params, "FORCE_PLATFORM", "USED"))
    n_used = int(used) if used is not None and used > 0 else 0
    chan = _value(params, "FORCE_PLATFORM", "CHANNEL")
    if n_used < 1 or chan is None or np.size(chan) == 0:
        raise DataFileError(
            f"{path}: the C3D file describes no force platform (FORCE_PLATFORM:USED is "
            f"{n_used}); it holds no ground reaction force to fit"
        )
    try:
        chan = np.asarray(chan, dtype=int)
        if chan.ndim == 1:
            chan = chan.reshape(-1, n_used, order="F")
    except (TypeError, ValueError):
        raise DataFileError(
            f"{path}: FORCE_PLATFORM:CHANNEL holds {np.size(chan)} entries, which do not divide "
            f"into FORCE_PLATFORM:USED = {n_used} platforms; the file's parameters disagree"
        ) from None
    if chan.ndim != 2 or chan.shape[1] < n_used:
        raise DataFileError(
            f"{path}: FORCE_PLATFORM:USED = {n_used} but FORCE_PLATFORM:CHANNEL describes "
            f"{chan.shape[-1] if chan.ndim else 0} platform(s); the file's parameters disagree"
        )
    try:
        types = np.asarray(_value(params, "FORCE_PLATFORM", "TYPE"), dtype=int).ravel()
    except (TypeError, ValueError):
        types = np.empty(0, dtype=int)
    names = _value(params, "FORCE_PLATFORM", "LABELS")
    plates = []
    for i in range(n_used):
        ptype = int(types[i]) if i < types.size else 2
        vertical = [4, 5, 6, 7] if ptype == 3 else [2]
        if chan.shape[0] <= max(vertical):
            raise DataFileError(
                f"{path}: force platform {i + 1} (type {ptype}) needs {max(vertical) + 1} "
                f"channels in FORCE_PLATFORM:CHANNEL, the file gives {chan.shape[0]}; the "
                "file's parameters disagree"
            )
        idx = [int(chan[v, i]) - 1 for v in vertical]
        if any(j < 0 or j >= len(labels) for j in idx):
            raise DataFileError(
                f"{path}: force platform {i + 1} names analog channel(s) "
                f"{[j + 1 for j in idx]} but the file has {len(labels)} analog channels "
                "(ANALOG:LABELS); the file's parameters disagree"
            )
        label = str(names[i]).strip() if isinstance(names, list) and i < len(names) else ""
        plates.append(
            {
                "number": i + 1,
                "label": label,
                "type": ptype,
                "channels": idx,
                "channel_labels": [labels[j] for j in idx],
            }
        )
    return plates, labels, units


def plate_names(path: str | Path) -> list[str]:
    """Names by which the platforms of a C3D file can be chosen (number: vertical channel)."""
    p = Path(path)
    c = _open(p)
    plates, _, _ = _platforms(p, c)
    return [f"{pl['number']}: {'+'.join(pl['channel_labels'])}" for pl in plates]


def _header_frames(p: Path) -> int | None:
    """Frames the file's own header announces (None when it cannot say: > 65535 frames)."""
    try:
        with p.open("rb") as fh:
            head = fh.read(512)
            block = head[0]
            fh.seek(max(block - 1, 0) * 512)
            phead = fh.read(4)
    except OSError:
        return None
    if len(head) < 10 or len(phead) < 4:
        return None
    fmt = ">" if phead[3] == 86 else "<"  # 84 Intel, 85 DEC (little-endian words), 86 MIPS
    first, last = struct.unpack(fmt + "2H", head[6:10])
    if last == 65535 or last < first:
        return None
    return int(last - first + 1)


def _open(p: Path) -> Any:
    ezc3d = _ezc3d()
    if not p.is_file():
        raise DataFileError(f"C3D file {p} does not exist; give the path of a .c3d file")
    try:
        return ezc3d.c3d(str(p))
    except Exception as exc:  # ezc3d raises plain RuntimeError/ValueError on a bad file
        raise DataFileError(f"{p}: not a readable C3D file ({exc})") from None


def _match(path: Path, plates: list[dict[str, Any]], key: str) -> int | None:
    """The platform a name means: its number or label, else the label of one of its analog
    channels, exactly, else ignoring case; a name two platforms answer to is refused."""
    if not key:
        return None
    low = key.lower()
    rules = (
        lambda pl: key in (str(pl["number"]), pl["label"]),
        lambda pl: key in pl["channel_labels"],
        lambda pl: low in (lab.lower() for lab in pl["channel_labels"]),
    )
    for rule in rules:
        hits = [pl["number"] for pl in plates if rule(pl)]
        if len(hits) > 1:
            raise DataFileError(
                f"{path}: {key!r} names platforms {' and '.join(map(str, hits))}; "
                "choose one by its number (--plate N)"
            )
        if hits:
            return int(hits[0])
    return None


def _choose(path: Path, plates: list[dict[str, Any]], labels: list[str], name: str) -> list[int]:
    """Numbers (1-based) of the platforms named by ``name`` (``"4"``, ``"4,1"``, a label)."""
    out: list[int] = []
    for key in (k.strip() for k in str(name).split(",")):
        found = _match(path, plates, key)
        if found is None:
            avail = ", ".join(
                f"{pl['number']} ({'+'.join(pl['channel_labels'])})"
                + (f" {pl['label']}" if pl["label"] else "")
                for pl in plates
            )
            if key.lstrip("+-").isdigit():
                raise DataFileError(
                    f"{path}: no force platform {key}; platforms are numbered from 1 (1 to "
                    f"{len(plates)}): {avail}"
                )
            raise DataFileError(
                f"{path}: no force platform or analog channel named {key!r}; platforms: {avail}"
            )
        if found in out:
            raise DataFileError(f"{path}: platform {found} is named twice in {name!r}")
        out.append(found)
    return out


def _unit_factor(
    p: Path, label: str, u: str, values: NDArray[np.float64], notes: list[str]
) -> float:
    key = u.strip().lower()
    if key in C3D_FORCE_UNITS:
        return C3D_FORCE_UNITS[key]
    peak = float(np.max(np.abs(values))) if values.size else 0.0
    if key in ("v", "volt", "volts") and peak > _VOLT_RANGE:
        notes.append(
            f"analog channel {label!r} is marked {u!r} but reaches {peak:.0f}, beyond any "
            f"analog input range (+-10 V): read as calibrated newtons (declare the unit with "
            "--force-unit to silence this)"
        )
        return 1.0
    raise DataFileError(
        f"{p}: analog channel {label!r} of a force platform has unit {u!r}, not a force "
        "(N, nt, kN or lbf): calibrate the channel in the lab's software or declare its unit "
        "with --force-unit N|kN"
    )


def _zero_slice(c: Any, n: int) -> slice | None:
    """Analog samples of the ``FORCE_PLATFORM:ZERO`` frames (None: no baseline given)."""
    z = _value(c["parameters"], "FORCE_PLATFORM", "ZERO")
    try:
        a = np.asarray(z, dtype=int).ravel()
    except (TypeError, ValueError):
        return None
    if a.size < 2 or a[0] < 1 or a[1] < a[0]:
        return None
    frames = int(np.asarray(c["data"]["points"]).shape[2]) or n
    ratio = max(round(n / frames), 1)  # analog samples per frame
    lo, hi = (int(a[0]) - 1) * ratio, int(a[1]) * ratio
    return slice(lo, hi) if hi <= n else None


def _cal_row(c: Any, plate: dict[str, Any]) -> tuple[list[int], NDArray[np.float64]] | None:
    """Type 4 platform: its six channels and the Fz row of ``FORCE_PLATFORM:CAL_MATRIX``
    (dimensions 6 x 6 x platforms, rows = outputs Fx Fy Fz Mx My Mz), or None."""
    params = c["parameters"]
    try:
        cal = np.asarray(_value(params, "FORCE_PLATFORM", "CAL_MATRIX"), dtype=float)
        chan = np.asarray(_value(params, "FORCE_PLATFORM", "CHANNEL"), dtype=int)
    except (TypeError, ValueError):
        return None
    k = int(plate["number"]) - 1
    if cal.ndim != 3 or cal.shape[:2] != (6, 6) or cal.shape[2] <= k or chan.ndim != 2:
        return None
    six = [int(chan[r, k]) - 1 for r in range(6)]
    n_ch = np.asarray(c["data"]["analogs"]).shape[1]
    if any(j < 0 or j >= n_ch for j in six) or not np.all(np.isfinite(cal[:, :, k])):
        return None
    return six, cal[2, :, k]


def _plate_force(
    p: Path,
    c: Any,
    plate: dict[str, Any],
    analogs: NDArray[np.float64],
    units: list[str],
    unit: str | None,
    notes: list[str],
    done: list[str],
) -> NDArray[np.float64]:
    """One platform's vertical force in newtons: units, ZERO baseline, reaction sign."""
    n = analogs.shape[1]
    out = np.zeros(n)
    cal = _cal_row(c, plate) if plate["type"] == 4 else None
    if cal is not None:  # type 4: Fz = row 3 of the calibration matrix times the 6 channels
        six, weights = cal
        out = np.asarray(weights @ analogs[six], dtype=float)
        if unit is not None and unit != "BW":
            out = out * FORCE_UNITS[unit]
        done.append(f"platform {plate['number']}: type 4, FORCE_PLATFORM:CAL_MATRIX applied")
    for j, lab in zip(plate["channels"], plate["channel_labels"], strict=True):
        if cal is not None:
            break
        x = analogs[j]
        if unit == "BW":
            out += x
        elif unit is not None:
            out += x * FORCE_UNITS[unit]
        else:
            out += x * _unit_factor(p, lab, units[j] if j < len(units) else "", x, notes)
    if not np.all(np.isfinite(out)):
        raise DataFileError(f"{p}: the vertical force of platform {plate['number']} has NaN")
    zs = _zero_slice(c, n)
    if zs is not None:
        base = float(np.mean(out[zs]))
        out = out - base
        if abs(base) > 1.0:
            done.append(
                f"platform {plate['number']}: FORCE_PLATFORM:ZERO baseline {base:.1f} removed"
            )
    p_lo, p_hi = np.percentile(out, [0.5, 99.5])
    if -p_lo > 2.0 * max(p_hi, 0.0):
        out = -out
        done.append(
            f"platform {plate['number']}: the file stores the force on the plate (negative "
            "under load); read as the upward reaction force"
        )
    return np.asarray(out, dtype=float)


def _subject_mass(params: Any) -> float | None:
    for group, name in (
        ("PROCESSING", "Bodymass"),
        ("PROCESSING", "BodyMass"),
        ("SUBJECT", "WEIGHT"),
        ("SUBJECT", "MASS"),
        ("SUBJECTS", "WEIGHT"),
    ):
        v = _first_number(_value(params, group, name))
        if v is not None and 20.0 <= v <= 250.0:
            return v
    return None


def file_events(c: Any) -> dict[str, NDArray[np.float64]]:
    """Gait events of an opened C3D file (``EVENT`` group), by foot and kind, in seconds.

    Keys ``right_strike``, ``right_off``, ``left_strike``, ``left_off`` (sorted times, empty
    when absent). Contexts come from ``EVENT:CONTEXTS`` ("Right"/"Left") or from the label's
    first letter (``RHS``, ``LTO``); kinds from "Strike"/"HS"/"Contact" and "Off"/"TO".
    """
    params = c["parameters"]
    out: dict[str, list[float]] = {
        k: [] for k in ("right_strike", "right_off", "left_strike", "left_off")
    }
    labels = _value(params, "EVENT", "LABELS") or []
    contexts = _value(params, "EVENT", "CONTEXTS") or []
    try:
        times = np.asarray(_value(params, "EVENT", "TIMES"), dtype=float)
    except (TypeError, ValueError):
        times = np.empty((2, 0))
    if times.ndim == 2 and times.shape[0] == 2:
        secs = times[0] * 60.0 + times[1]
    else:
        secs = times.ravel()
    for i, lab in enumerate(labels if isinstance(labels, list) else []):
        if i >= secs.size or not np.isfinite(secs[i]):
            continue
        text = str(lab).strip().lower()
        ctx = str(contexts[i]).strip().lower() if i < len(contexts) else ""
        side = ctx if ctx in ("right", "left") else {"r": "right", "l": "left"}.get(text[:1], "")
        if "strike" in text or "contact" in text or text.endswith("hs") or text.endswith("fs"):
            kind = "strike"
        elif "off" in text or text.endswith("to") or text.endswith("fo"):
            kind = "off"
        else:
            continue
        if side:
            out[f"{side}_{kind}"].append(float(secs[i]))
    return {k: np.sort(np.asarray(v, dtype=float)) for k, v in out.items()}


def _assign_by_events(
    p: Path,
    c: Any,
    plates: list[dict[str, Any]],
    analogs: NDArray[np.float64],
    t: NDArray[np.float64],
    units: list[str],
    unit: str | None,
    events: dict[str, NDArray[np.float64]],
) -> tuple[list[int], list[int]] | None:
    """Loaded platforms matched to the feet by the file's foot strikes (None: cannot say)."""
    if not (events["right_strike"].size or events["left_strike"].size):
        return None
    right: list[int] = []
    left: list[int] = []
    for pl in plates:
        try:
            f = _plate_force(p, c, pl, analogs, units, unit, [], [])
        except DataFileError:
            continue
        loaded = np.nonzero(f > 50.0)[0]
        if loaded.size == 0 or float(np.max(f)) < 100.0:
            continue
        onset = float(t[loaded[0]])
        best = min(
            (
                (abs(x - onset), side)
                for side in ("right", "left")
                for x in events[f"{side}_strike"]
            ),
            default=(np.inf, ""),
        )
        if best[0] <= 0.1:
            (right if best[1] == "right" else left).append(int(pl["number"]))
    if not right:  # no right foot on a plate: the default (platform 1) stands
        return None
    return right, left


def _cop(
    p: Path,
    c: Any,
    plates: list[dict[str, Any]],
    analogs: NDArray[np.float64],
    units: list[str],
    unit: str | None,
    rate: float,
) -> tuple[list[NDArray[np.float64]], tuple[list[int], list[int], str] | str]:
    """Every platform's vertical force and :func:`biodyn.io.c3d_feet.assign_by_cop`'s answer."""
    from biodyn.io.c3d_feet import assign_by_cop

    forces = _plate_forces(p, c, plates, analogs, units, unit)
    return forces, assign_by_cop(p, forces, rate)


def _plate_forces(
    p: Path,
    c: Any,
    plates: list[dict[str, Any]],
    analogs: NDArray[np.float64],
    units: list[str],
    unit: str | None,
) -> list[NDArray[np.float64]]:
    """Every platform's upward vertical force (zeros for one whose channels cannot be read),
    for the rules that assign platforms to feet."""
    forces = []
    for pl in plates:
        try:
            forces.append(_plate_force(p, c, pl, analogs, units, unit, [], []))
        except DataFileError:
            forces.append(np.zeros(analogs.shape[1]))
    return forces


def _events_against_cop(
    p: Path,
    c: Any,
    plates: list[dict[str, Any]],
    analogs: NDArray[np.float64],
    units: list[str],
    unit: str | None,
    rate: float,
    by_events: tuple[list[int], list[int]],
    notes: list[str],
) -> None:
    """A warning when the centre of pressure assigns the platforms otherwise than the file's
    events (on BTKData's FunctionalWalk.c3d the events' sides contradict the heel markers,
    which agree with the centre of pressure)."""
    _, got = _cop(p, c, plates, analogs, units, unit, rate)
    if isinstance(got, str):
        return
    if (sorted(got[0]), sorted(got[1])) != (sorted(by_events[0]), sorted(by_events[1])):
        notes.append(
            "the file's events put platforms "
            f"{','.join(map(str, by_events[0]))} under the right foot and "
            f"{','.join(map(str, by_events[1])) or '-'} under the left, but the centres of "
            f"pressure say right {','.join(map(str, got[0]))}, left {','.join(map(str, got[1]))}"
            ": check the events' Left/Right contexts, or name the platforms with --plate and "
            "--left-plate"
        )


def _by_markers(
    p: Path,
    c: Any,
    plates: list[dict[str, Any]],
    analogs: NDArray[np.float64],
    units: list[str],
    unit: str | None,
    rate: float,
    forces: list[NDArray[np.float64]] | None = None,
) -> Any:
    """:func:`biodyn.io.c3d_heels.assign_by_markers`' answer (None: no foot markers, the file
    is not reopened); ``forces`` when the caller has read them already."""
    from biodyn.io.c3d_heels import _foot_set, assign_by_markers

    if not _foot_set([str(s) for s in (_value(c["parameters"], "POINT", "LABELS") or [])]):
        return None
    if forces is None:
        forces = _plate_forces(p, c, plates, analogs, units, unit)
    return assign_by_markers(p, forces, rate)


def _against_markers(
    feet: Any,
    right_n: list[int],
    left_n: list[int],
    named: str,
    notes: list[str],
    given: str = "named for",
) -> None:
    """A warning naming every platform ``named`` for one foot that the foot markers put the
    other foot on, with the measures and the fix (nothing when the markers cannot say)."""
    if feet is None:
        return
    wrong = []
    for side, numbers in (("right", right_n), ("left", left_n)):
        for n in numbers:
            got = feet.foot_of(n)
            if got is not None and got.foot is not None and got.foot != side:
                wrong.append(
                    f"platform {n} is {given} the {side} foot, the markers put the "
                    f"{got.foot} foot on it ({got.measures()})"
                )
    if not wrong:
        return
    fix = (
        f"--plate {','.join(map(str, feet.right))} --left-plate {','.join(map(str, feet.left))}"
        if feet.right and feet.left
        else "--plate N --left-plate M"
    )
    notes.append(
        f"the foot markers contradict the platforms {named}: {'; '.join(wrong)}. If the "
        f"markers are right, name the platforms {fix}"
    )


def _assign_by_cop(
    p: Path,
    c: Any,
    plates: list[dict[str, Any]],
    analogs: NDArray[np.float64],
    units: list[str],
    unit: str | None,
    rate: float,
    notes: list[str],
) -> tuple[list[int], list[int]]:
    """Platforms to feet from the centre of pressure (:mod:`biodyn.io.c3d_feet`); when the
    rule does not apply, platform 1 alone with a note saying why. On success the last note is
    the sentence that says how (the caller moves it to the conversions)."""
    forces, got = _cop(p, c, plates, analogs, units, unit, rate)
    feet = (
        _by_markers(p, c, plates, analogs, units, unit, rate, forces)
        if isinstance(got, str)
        else None
    )
    if feet is not None and feet.right and feet.left:
        notes.append(
            f"platforms assigned to the feet from the foot markers ({feet.marker_set} names; "
            f"the centre of pressure cannot say: {got}): "
            f"{'; '.join(x.describe() for x in feet.plates)}: right "
            f"{','.join(map(str, feet.right))}, left {','.join(map(str, feet.left))} "
            "(--plate and --left-plate choose them)"
        )
        return feet.right, feet.left
    if isinstance(got, str):
        if sum(float(np.max(f)) > 100.0 for f in forces) > 1:
            notes.append(
                f"{len(plates)} platforms are loaded and none is named: platform 1 is read as "
                f"the right foot ({got}); name them with --plate and --left-plate"
            )
        return [1], []
    right, left, note = got
    feet = _by_markers(p, c, plates, analogs, units, unit, rate, forces)
    _against_markers(feet, right, left, "the centre of pressure assigns", notes, "assigned to")
    notes.append(note)
    return right, left


def read_c3d(
    path: str | Path,
    *,
    plate: str | None = None,
    left_plate: str | None = None,
    unit: str | None = None,
) -> GroundForceRecord:
    """Read the upward vertical reaction force of platforms of a C3D file.

    Parameters
    ----------
    path : str or Path
        The C3D file.
    plate : str, optional
        The right foot's platform(s): a number (1-based), a ``FORCE_PLATFORM:LABELS`` entry,
        the label of its vertical analog channel (e.g. ``"Fz1"``), or several separated by
        commas (``"4,1"``: summed, for a foot that lands across two plates). Default: when
        neither plate is given and the file has foot-strike events, the loaded platforms are
        assigned to the feet by the events (a plate whose first contact starts within 0.1 s
        of a right or left foot strike); without events, from the centre of pressure
        (:func:`biodyn.io.c3d_feet.assign_by_cop`: one contact per plate, alternating sides
        of the line of progression); otherwise from the foot markers
        (:func:`biodyn.io.c3d_heels.assign_by_markers`: the foot whose markers are nearest the
        mid-stance centre of pressure, or whose heel is lower); otherwise platform 1 (with a
        warning when several platforms are loaded). Platforms named here, and those the
        file's events assign, are checked against the foot markers: a contradiction is a
        warning in ``notes`` (with the distances and the fix), never a swap.
    left_plate : str, optional
        The left foot's platform(s), chosen the same way; none of them may be the right's.
    unit : str, optional
        Override the file's units (``N``, ``kN``, ``lbf``; ``BW`` leaves the values for the
        caller to convert).

    Returns
    -------
    GroundForceRecord
        Forces in newtons, upward positive, baseline removed; ``subject_mass_kg``,
        ``file_events`` from the file, ``conversions`` (sign, baseline: the documented rules)
        and ``notes`` (doubtful readings: warnings).

    Raises
    ------
    DataFileError
        Disagreeing parameters, a truncated file, a unit that is not a force, a platform not
        found or named for both feet (one line each).
    """
    p = Path(path)
    c = _open(p)
    plates, labels, units = _platforms(p, c)
    analogs = np.asarray(c["data"]["analogs"], dtype=float)  # (1, n_channels, n_frames)
    if analogs.ndim != 3 or analogs.shape[2] < 2:
        raise DataFileError(f"{p}: the C3D file holds fewer than two analog frames")
    n_points = int(np.asarray(c["data"]["points"]).shape[2])
    announced = _header_frames(p)
    if announced is not None and n_points and n_points < announced:
        raise DataFileError(
            f"{p}: the header announces {announced} frames but the file holds {n_points}: "
            "it is truncated (cut while copying or writing?); export it again"
        )
    rate = _first_number(_value(c["parameters"], "ANALOG", "RATE"))
    if rate is None or not rate > 0:
        raise DataFileError(f"{p}: ANALOG:RATE is missing or not positive")
    first = int(c["header"]["analogs"].get("first_frame", 0))
    t = (first + np.arange(analogs.shape[2])) / rate
    if unit is not None and unit not in FORCE_UNITS and unit != "BW":
        raise DataFileError(f"force unit {unit!r} is not known; use one of N, kN, lbf, BW")
    notes: list[str] = []
    done: list[str] = []
    events = file_events(c)
    right_n = [1] if plate is None else _choose(p, plates, labels, plate)
    left_n = [] if left_plate is None else _choose(p, plates, labels, left_plate)
    if plate is None and left_plate is None:
        auto = _assign_by_events(p, c, plates, analogs[0], t, units, unit, events)
        if auto is not None:
            right_n, left_n = auto
            done.append(
                "platforms assigned to the feet from the file's foot-strike events: right "
                f"{','.join(map(str, right_n)) or '-'}, left {','.join(map(str, left_n)) or '-'}"
                " (--plate and --left-plate choose them)"
            )
            _events_against_cop(p, c, plates, analogs[0], units, unit, rate, auto, notes)
            feet = _by_markers(p, c, plates, analogs[0], units, unit, rate)
            _against_markers(feet, right_n, left_n, "the file's events name", notes)
        elif len(plates) > 1:
            right_n, left_n = _assign_by_cop(p, c, plates, analogs[0], units, unit, rate, notes)
            if left_n:
                done.append(notes.pop())
    else:  # platforms the user named: checked, never swapped
        feet = _by_markers(p, c, plates, analogs[0], units, unit, rate)
        _against_markers(feet, right_n, left_n, "named with --plate/--left-plate", notes)
    both = sorted(set(right_n) & set(left_n))
    if both:
        raise DataFileError(
            f"{p}: platform {', '.join(map(str, both))} is named for both feet (--plate "
            f"{plate}, --left-plate {left_plate}); a plate measures one foot at a time: name "
            "different platforms"
        )

    def total(numbers: list[int]) -> NDArray[np.float64]:
        f = np.zeros(analogs.shape[2])
        for k in numbers:
            f = f + _plate_force(p, c, plates[k - 1], analogs[0], units, unit, notes, done)
        return f

    right = total(right_n)
    left = total(left_n) if left_n else None
    rec = GroundForceRecord(t, right, str(p), left)
    return replace(
        rec,
        subject_mass_kg=_subject_mass(c["parameters"]),
        file_events=events,
        notes=tuple(notes),
        conversions=tuple(done),
    )
