"""Stride windows and stride sets of a ground-reaction record, for the motive-force fits.

A stride is right heel strike to the next one (:func:`stride_windows`); :func:`stride_samples`
stacks the samples of chosen strides against the time since their heel strike, with the gait
schedule the regression is computed on. Split out of :mod:`biodyn.walking.motive`, which
re-exports every public name.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import BiodynError, DataFileError
from biodyn.model.model import STANDARD_GRAVITY
from biodyn.walking.gait import GaitEvents, GaitSchedule, detect_events

Schedule = Literal["events", "paper"]
SCHEDULES: tuple[Schedule, ...] = ("events", "paper")


# ----------------------------------------------------------------------------- data
@dataclass(frozen=True)
class StrideSet:
    """Measured samples mapped onto one model period.

    Attributes
    ----------
    tau : ndarray
        Model time of each sample since its stride's right heel strike (s).
    y : ndarray
        Measured force (N).
    stride : ndarray of int
        Index of the stride (its right heel strike in the record's events) of each sample.
    period : float
        Model period (s): the measured stride (mean over the strides).
    stance : float
        Right-foot stance duration used for the schedule (s, in model time).
    left_strike : float or None
        Model time of the left heel strike (s). ``None`` (left foot not measured): half the
        period, the mirror of the right foot, moving with the period when it is fitted.
    output : ndarray of int or None
        Which ground force each sample is: 0 = T1 (right foot), 1 = T2 (left foot). ``None``:
        all T1.
    left_stance : float or None
        Left-foot stance duration (s); ``None``: the right one (symmetric gait).
    schedule_kind : {"events", "paper"}
        ``"events"``: contacts from the measured events; ``"paper"``: the paper's half-period
        schedule (right single support for T/2, then left), whatever the events.
    """

    tau: NDArray[np.float64]
    y: NDArray[np.float64]
    stride: NDArray[np.intp]
    period: float
    stance: float
    left_strike: float | None
    output: NDArray[np.intp] | None = None
    left_stance: float | None = None
    schedule_kind: Schedule = "events"

    @property
    def outputs(self) -> NDArray[np.intp]:
        """Output index of each sample (0 = T1, 1 = T2)."""
        return np.zeros(self.y.size, dtype=np.intp) if self.output is None else self.output

    @property
    def has_left(self) -> bool:
        """Whether T2 samples are present."""
        return bool(self.output is not None and np.any(self.output == 1))

    def left_strike_at(self, period: float | None = None) -> float:
        """Left heel strike (s) for a model period (half of it when not measured)."""
        per = self.period if period is None else period
        return 0.5 * per if self.left_strike is None else float(self.left_strike)

    def schedule(self, period: float | None = None) -> GaitSchedule:
        """Periodic gait schedule: right stance from 0, left stance from the left heel strike.

        The contact durations are those of the data; ``period`` (default ``self.period``) sets
        the wrap-around, and the unmeasured left heel strike at half of it.
        """
        per = self.period if period is None else period
        if self.schedule_kind == "paper":
            return GaitSchedule.half_period(per)
        stance = min(self.stance, 0.98 * per)
        lst = stance if self.left_stance is None else min(self.left_stance, 0.98 * per)
        left = self.left_strike_at(per)
        return GaitSchedule.from_contacts(per, [[0.0, stance]], [[left, left + lst]])

    def with_schedule(self, kind: Schedule) -> StrideSet:
        """The same samples with another schedule kind."""
        if kind not in SCHEDULES:
            raise BiodynError(f"schedule must be one of {', '.join(SCHEDULES)}; got {kind!r}")
        return StrideSet(
            self.tau,
            self.y,
            self.stride,
            self.period,
            self.stance,
            self.left_strike,
            self.output,
            self.left_stance,
            kind,
        )


@dataclass(frozen=True)
class StrideWindow:
    """One stride of a record: from a right heel strike over one period.

    Attributes
    ----------
    index : int
        Index of its right heel strike in the right foot's events.
    start : float
        The right heel strike (s).
    period : float
        Stride time (s): to the next right heel strike, or twice the step to the left heel
        strike when only that follows (the paper's two platforms: "one complete period for the
        right and left foot contact in succession").
    stance : float
        Right stance (s).
    left_strike : float or None
        Left heel strike after ``start`` (s after it), if the left foot is measured.
    left_stance : float or None
        Its stance (s), if its toe off is in the record.
    kind : {"stride", "step"}
        ``"stride"``: two right heel strikes; ``"step"``: a right and a left heel strike.
    """

    index: int
    start: float
    period: float
    stance: float
    left_strike: float | None
    left_stance: float | None
    kind: Literal["stride", "step"]


#: Longest step (right heel strike to left heel strike) accepted as walking (s).
MAX_STEP_S = 1.5


def stride_windows(right: GaitEvents, left: GaitEvents | None = None) -> list[StrideWindow]:
    """The strides of a record: each right heel strike followed by the next right one, or
    (two-plate trial) by a left heel strike within :data:`MAX_STEP_S`.

    A right heel strike whose stance is cut by the end of the record only ends the previous
    stride.
    """
    hs, to = right.heel_strikes, right.toe_offs
    lhs = np.empty(0) if left is None else left.heel_strikes
    lto = np.empty(0) if left is None else left.toe_offs
    out = []
    for k in range(hs.size):
        if not np.isfinite(to[k]):
            continue
        after = np.nonzero((lhs > hs[k]) & (lhs - hs[k] < MAX_STEP_S))[0]
        if k + 1 < hs.size:
            per, kind = float(hs[k + 1] - hs[k]), cast(Literal["stride", "step"], "stride")
            after = after[lhs[after] < hs[k + 1]]
        elif after.size:
            per, kind = float(2 * (lhs[after[0]] - hs[k])), cast(Literal["stride", "step"], "step")
        else:
            continue
        ls = lst = None
        if after.size:
            j = int(after[0])
            ls = float(lhs[j] - hs[k])
            lst = float(lto[j] - lhs[j]) if np.isfinite(lto[j]) else None
        out.append(StrideWindow(k, float(hs[k]), per, float(to[k] - hs[k]), ls, lst, kind))
    return out


def stride_samples(
    t: NDArray[np.float64],
    force: NDArray[np.float64],
    events: GaitEvents,
    strides: Sequence[int] | NDArray[np.integer[Any]],
    *,
    alignment: Literal["time", "phase"] = "time",
    period: float | None = None,
    left_force: NDArray[np.float64] | None = None,
    left_events: GaitEvents | None = None,
    schedule: Schedule = "events",
) -> StrideSet:
    """Samples of the given strides (right heel strike ``k`` over one stride).

    ``alignment="time"`` keeps real time since heel strike (samples beyond the model period wrap
    around); ``"phase"`` time-normalizes each stride to the model period (phase-locked).
    ``period`` defaults to the mean length of the chosen strides. With ``left_force`` (and its
    events) the left foot's samples from its heel strike over one stride are added as T2
    samples (before its heel strike the left foot may stand beside the plate).
    """
    wins = {w.index: w for w in stride_windows(events, left_events)}
    return _samples(t, force, wins, strides, alignment, period, left_force, schedule)


def _samples(
    t: NDArray[np.float64],
    force: NDArray[np.float64],
    wins: dict[int, StrideWindow],
    strides: Sequence[int] | NDArray[np.integer[Any]],
    alignment: Literal["time", "phase"] = "time",
    period: float | None = None,
    left_force: NDArray[np.float64] | None = None,
    schedule: Schedule = "events",
) -> StrideSet:
    """:func:`stride_samples` from the record's stride windows by index (found once)."""
    ks = [int(k) for k in np.asarray(strides, dtype=int)]
    if not ks or any(k not in wins for k in ks):
        raise BiodynError(
            f"stride indices must be among {sorted(wins)} (right heel strikes that start a "
            f"stride); got {ks}"
        )
    ws = [wins[k] for k in ks]
    lengths = np.array([w.period for w in ws])
    per = float(np.mean(lengths)) if period is None else float(period)
    taus, ys, ids, outs = [], [], [], []
    for w in ws:
        scale = per / w.period if alignment == "phase" else 1.0
        sel = (t >= w.start) & (t < w.start + w.period)
        taus.append((t[sel] - w.start) * scale)
        ys.append(force[sel])
        ids.append(np.full(int(sel.sum()), w.index))
        outs.append(np.zeros(int(sel.sum()), dtype=np.intp))
        if left_force is not None and w.left_strike is not None:
            l0 = w.start + w.left_strike
            sel = (t >= l0) & (t < l0 + w.period)
            taus.append(np.mod(t[sel] - w.start, w.period) * scale)
            ys.append(left_force[sel])
            ids.append(np.full(int(sel.sum()), w.index))
            outs.append(np.ones(int(sel.sum()), dtype=np.intp))
    has_left = all(w.left_strike is not None for w in ws) and left_force is not None
    if alignment == "phase":
        stance = float(np.mean([w.stance / w.period for w in ws]) * per)
        left = (
            float(np.mean([(w.left_strike or 0.0) / w.period for w in ws]) * per)
            if has_left
            else None
        )
        lsts = [w.left_stance / w.period for w in ws if w.left_stance is not None]
        lstance = float(np.mean(lsts) * per) if has_left and lsts else None
    else:
        stance = float(np.mean([w.stance for w in ws]))
        left = float(np.mean([w.left_strike or 0.0 for w in ws])) if has_left else None
        lsts = [w.left_stance for w in ws if w.left_stance is not None]
        lstance = float(np.mean(lsts)) if has_left and lsts else None
    output = np.concatenate(outs)
    return StrideSet(
        np.concatenate(taus),
        np.concatenate(ys),
        np.concatenate(ids),
        per,
        stance,
        left,
        output if np.any(output == 1) else None,
        lstance,
        schedule,
    )


def implied_body_mass(
    t: ArrayLike, force: ArrayLike, events: GaitEvents, g: float = STANDARD_GRAVITY
) -> float:
    """Body mass implied by one foot's record: ``2 mean(F) / g`` over whole strides (kg).

    Over a periodic gait the mean total vertical ground force equals the weight (motive forces
    are internal); with one foot measured, the other is assumed to carry the same mean. The
    mean is the trapezoidal integral from the first to the last complete stride's end over that
    time.
    """
    tt, ff = np.asarray(t, dtype=float), np.asarray(force, dtype=float)
    hs = events.heel_strikes
    if hs.size < 2:
        raise BiodynError("a body mass from one foot's record needs two heel strikes")
    a, b = hs[0], hs[-1]
    return float(2.0 * _mean_between(tt, ff, a, b) / g)


def _mean_between(t: NDArray[np.float64], f: NDArray[np.float64], a: float, b: float) -> float:
    """Trapezoidal mean of ``f`` over ``[a, b]`` (zero outside the samples)."""
    grid = np.concatenate([[a], t[(t > a) & (t < b)], [b]])
    fg = np.interp(grid, t, f, left=0.0, right=0.0)
    return float(np.trapezoid(fg, grid) / (b - a))


def _loaded_at(t: NDArray[np.float64], f: NDArray[np.float64], t0: float) -> bool:
    """Whether ``f`` carries load (above 50 N) within 50 ms after ``t0`` (double support)."""
    sel = (t >= t0) & (t <= t0 + 0.05)
    return bool(sel.any() and float(np.max(f[sel])) > 50.0)


#: Largest relative difference of the two contacts' vertical impulses of a one-step window
#: read as gait. Measured on the public trials of docs/records.md: 0-5 % over whole strides,
#: 2-21 % over one step with both feet on their plates by the heel and toe markers (21 %:
#: ``PlugInC3D.c3d``), 40 % with a heel 190 mm off its plate (``PiG_Motion-FlatFoot-Hole.c3d``).
#: Beyond it a foot is taken to be partly off its plate (a heel or toe on the floor).
STEP_IMPULSE_MISMATCH = 0.3


def windows_body_mass(
    t: NDArray[np.float64],
    force: NDArray[np.float64],
    windows: Sequence[StrideWindow],
    left_force: NDArray[np.float64] | None = None,
    g: float = STANDARD_GRAVITY,
    notes: list[str] | None = None,
    feet: tuple[str, str] = ("right", "left"),
) -> float:
    """Body mass implied by the strides: mean total vertical ground force over them / g.

    One foot measured: twice its mean over the strides (the other foot assumed to carry the
    same). Both measured: the right foot's mean over each stride plus the left foot's over one
    stride from its heel strike (its force outside the record is swing, zero), averaged over
    the strides weighted by their length; when the left contact is cut by the end of the record
    and the left foot is measured through the stride (loaded just after the right heel strike),
    both feet over the same stride.

    A one-step window (``kind == "step"``: one contact of each foot, each on its own plate)
    whose two contacts' impulses differ by more than :data:`STEP_IMPULSE_MISMATCH` has a foot
    partly off its plate: a plate can miss part of a foot's load but never add to it, so the
    larger contact stands for both feet, and a warning saying so is appended to ``notes``
    (``feet`` names the feet of ``force`` and ``left_force`` in it).
    """
    tot, span = 0.0, 0.0
    for w in windows:
        right = _mean_between(t, force, w.start, w.start + w.period)
        if (
            left_force is not None
            and w.left_strike is not None
            and w.left_stance is None
            and _loaded_at(t, left_force, w.start)
        ):
            # the left contact is cut by the end of the record and the left foot is measured
            # through the stride (it is seen loaded in the double support after the right heel
            # strike: OpenSim, treadmill): both feet over the same stride; a two-plate trial
            # (left foot unmeasured before its plate) keeps the rule below
            both = right + _mean_between(t, left_force, w.start, w.start + w.period)
        elif left_force is not None and w.left_strike is not None:
            l0 = w.start + w.left_strike
            left = _mean_between(t, left_force, l0, l0 + w.period)
            both = right + left
            if w.kind == "step" and w.left_stance is not None:
                both = _step_pair(right, left, w, g, notes, feet)
        else:
            both = 2.0 * right
        tot += both * w.period
        span += w.period
    return float(tot / span / g)


def _step_pair(
    right: float,
    left: float,
    w: StrideWindow,
    g: float,
    notes: list[str] | None,
    feet: tuple[str, str],
) -> float:
    """Mean total force of a one-step window from its two contacts' mean forces."""
    small, large = sorted((right, left))
    if not large > 0 or small >= (1.0 - STEP_IMPULSE_MISMATCH) * large:
        return right + left
    low = feet[0] if right < left else feet[1]
    high = feet[1] if right < left else feet[0]
    if notes is not None:
        notes.append(
            f"one step (one contact of each foot): the {low} foot's contact carries "
            f"{100 * (1 - small / large):.0f} % less vertical impulse than the {high} foot's "
            f"({small * w.period:.0f} against {large * w.period:.0f} N s), more than one step "
            f"of gait shows ({100 * STEP_IMPULSE_MISMATCH:.0f} %): the {low} foot is likely partly "
            f"off its plate (a heel or toe on the floor), so the implied mass is taken from the "
            f"{high} foot's contact ({2 * large / g:.1f} kg; both contacts: "
            f"{(small + large) / g:.1f} kg); one step also assumes equal steps: check the "
            "plates, or give --body-mass"
        )
    return 2.0 * large


def events_for(
    t: NDArray[np.float64], force: NDArray[np.float64], threshold_n: float = 50.0
) -> GaitEvents:
    """Gait events of a record, with the error the command line reports."""
    try:
        return detect_events(t, force, threshold_n=threshold_n)
    except DataFileError:
        raise
    except BiodynError as exc:  # pragma: no cover - shape problems
        raise DataFileError(str(exc)) from None
