"""Motive-force identification over a whole measured record (what ``biodyn motive-forces`` runs).

For a record of one foot's vertical force (the shipped ``walking_vertical_grf.csv`` by
default), or of both feet (two platforms in line, as in the paper, or two columns),
:func:`analyze_record`

1. finds the gait events by a force threshold (:func:`biodyn.walking.gait.detect_events`) and the
   strides (:func:`biodyn.walking.motive.stride_windows`): right heel strike to the next one
   (the last heel strike needs no toe off), or a right and the following left heel strike
   (period twice the step);
2. scales the walk7 model to a body mass: estimated from the record as the mean total force
   over the strides / g (one foot: ``2 mean(F) / g``; default), given in kg, or Table 1's
   80.5 kg (``body_mass="model"``);
3. fits the motive forces on every stride of the window, T1 and T2 together when both are
   measured, with the measured period (fitted only on request; for the paper's form the pulse
   offset is fitted around the linear solve) and every motive force within a bound;
4. predicts each next stride from the fit of the previous one (R^2 on data not fitted);
5. fits all strides of the window at once, both with real time since heel strike and one
   fitted period ("fixed period") and time-normalized to the mean stride ("phase-locked");
6. reports the constant net force an unconstrained fit of Table 1's model needs on the first
   stride (the gap between the record's mean force and Table 1's weight). Forces are upward
   positive, so a heavier subject than the model shows as a negative (downward) net force; over
   the whole record the momentum balance fixes it at ``-(m_implied - m_model) g``
   (``record_net_force_n``).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, cast

import numpy as np
from numpy.typing import NDArray

from biodyn._progress import progress as progress_iter  # `progress` is an argument below
from biodyn._validation import check_int
from biodyn.errors import BiodynError, DataFileError
from biodyn.io.grf import GroundForceRecord
from biodyn.model.model import STANDARD_GRAVITY
from biodyn.results import DataMixin, axes_or_new, json_key_attribute, table_dataset
from biodyn.walking.baselines import baseline_summary, next_stride_baselines
from biodyn.walking.contact_check import record_contact_artefacts
from biodyn.walking.drive import forces_block
from biodyn.walking.gait import GaitEvents
from biodyn.walking.harmonics_choice import choose_harmonics, heel_strike_residual
from biodyn.walking.identifiability import path_band, stride_band
from biodyn.walking.impact import impact_summary
from biodyn.walking.motive import (
    DEFAULT_MAX_FORCE_BW,
    MOTIVE_CONTACTS,
    MotiveFit,
    fit_motive_forces,
    iterative_solve,
)
from biodyn.walking.motive_forms import Form
from biodyn.walking.motive_linear import _r2
from biodyn.walking.motive_record_view import (
    RecordAnalysisTable,
    _plain,
    draw_strides,
    fit_numbers,
    format_record_summary,
    qualitative_results,
    record_html,
    record_repr,
    spread,
)
from biodyn.walking.motive_solve import Regularization
from biodyn.walking.plausibility import (
    check_fit,
    check_implied_mass,
    check_mode,
    check_signal,
    mass_agreement,
)
from biodyn.walking.record_events import Detection as _Detection
from biodyn.walking.record_events import RecordStrides as _RecordStrides
from biodyn.walking.record_events import lead_foot as _lead_foot
from biodyn.walking.record_events import record_strides as _record_strides
from biodyn.walking.simulation import SwitchedSystem
from biodyn.walking.strides import (
    SCHEDULES,
    Schedule,
    StrideSet,
    StrideWindow,
    _samples,
    stride_windows,
    windows_body_mass,
)

__all__ = ["RecordAnalysis", "RecordAnalysisTable", "analyze_record", "format_record_summary"]


#: results whose to_dict() is being computed (the attribute fallback stays out of it)


@dataclass(frozen=True, eq=False)
class RecordAnalysis(DataMixin):
    """Results of :func:`analyze_record`.

    Attributes
    ----------
    events : GaitEvents
        Gait events of the record (the right foot, or the only one measured).
    strides : ndarray of int
        Indices of the fitted strides (their right heel strikes in ``events``).
    stride_fits : list of MotiveFit
        One fit per stride.
    next_stride_r2 : ndarray
        R^2 of predicting stride ``k + 1`` from the fit of stride ``k`` (one per pair).
    fixed_period : MotiveFit or None
        Whole-window fit in real time since heel strike with one period.
    phase_locked : MotiveFit or None
        Whole-window fit with every stride time-normalized to the mean stride.
    body_mass_kg : float
        Mass of the model used.
    implied_body_mass_kg : float
        Body mass implied by the record.
    model_mass_kg : float
        Mass of the unscaled model (paper Table 1: 80.5 kg).
    unconstrained_net_force_n : float or None
        Mean summed motive force of an unconstrained fit with the unscaled model (first stride).
    symmetric_net_force_n : float or None
        The same with the pelvis force constrained to a half-period symmetry, so that the
        unmeasured left foot mirrors the right: the constant net force Table 1's model needs.
    next_stride_r2_time : ndarray
        Next-stride R^2 in real time since heel strike (no use of the next stride's events).
    cross_check : dict or None
        The iterative solve's report (first stride), if asked.
    options : dict
        The options used.
    elapsed_s : float
        Wall time (s).
    left_events : GaitEvents or None
        Gait events of the left foot, when its force is measured.
    windows : list of StrideWindow
        The fitted strides' windows.
    warnings : list of str
        Problems worth telling the user (e.g. the force bound costing fit quality).
    grf : str
        Where the record came from (its file; the ``grf`` key of :meth:`to_dict`).
    """

    events: GaitEvents
    strides: NDArray[np.intp]
    stride_fits: list[MotiveFit]
    next_stride_r2: NDArray[np.float64]
    fixed_period: MotiveFit | None
    phase_locked: MotiveFit | None
    body_mass_kg: float
    implied_body_mass_kg: float
    model_mass_kg: float
    unconstrained_net_force_n: float | None
    symmetric_net_force_n: float | None
    next_stride_r2_time: NDArray[np.float64]
    cross_check: dict[str, Any] | None
    options: dict[str, Any] = field(default_factory=dict)
    elapsed_s: float = 0.0
    left_events: GaitEvents | None = None
    windows: list[StrideWindow] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    grf: str = ""
    baselines: dict[str, Any] | None = None
    contact_artefacts: dict[str, Any] | None = None
    stride_band: dict[str, Any] | None = None
    path_band: dict[str, Any] | None = None

    def __getattr__(self, name: str) -> Any:
        """Every key of :meth:`to_dict` is an attribute too (``a.r2``, ``a.n_strides``,
        ``a.period_s``: the medians over the strides)."""
        return json_key_attribute(self, name, "stride_fits")

    def __len__(self) -> int:
        """Number of fitted strides."""
        return len(self.stride_fits)

    def __bool__(self) -> bool:
        return True

    def __getitem__(self, index: Any) -> Any:
        """Stride ``index``'s :class:`MotiveFit` (``a[k]`` is ``a.stride_fits[k]``); a slice
        gives a list of them."""
        if isinstance(index, slice):
            return list(self.stride_fits[index])
        if isinstance(index, bool) or not hasattr(index, "__index__"):
            raise TypeError(f"index the strides with an int or a slice; got {type(index).__name__}")
        i, n = int(index), len(self.stride_fits)
        if not -n <= i < n:
            raise IndexError(f"stride {i} out of range for {n} fitted strides")
        return self.stride_fits[i]

    def all_fits(self) -> list[MotiveFit]:
        """Stride fits and whole-record fits."""
        return [*self.stride_fits, *(f for f in (self.fixed_period, self.phase_locked) if f)]

    def summary(self) -> str:
        """A few lines of text, as ``biodyn motive-forces`` prints them (the numbers:
        :meth:`to_dict`). Until issue 10 this returned the dict :meth:`to_dict` returns now."""
        return format_record_summary(self.to_dict())

    def __repr__(self) -> str:
        return record_repr(self.to_dict())

    def _repr_html_(self) -> str:
        return record_html(self.to_dict())

    def _has_next(self) -> NDArray[np.bool_]:
        """Per stride: whether its fit predicted a next stride (``next_stride_r2`` entry)."""
        index = {int(k): i for i, k in enumerate(self.strides)}
        out = np.zeros(len(self.stride_fits), dtype=bool)
        if len(self.windows) != len(self.stride_fits):
            out[: self.next_stride_r2.size] = True  # no windows kept: the first ones
            return out
        for i, k in enumerate(self.strides):
            j = index.get(int(k) + 1)
            out[i] = j is not None and self.windows[j].kind == "stride"
        return out

    def to_pandas(self) -> Any:
        """Tidy table: one row per fitted stride.

        Columns ``stride`` (its right heel strike's index in the events), ``kind``
        (``stride`` or ``step``), ``start_s``, ``measured_stride_s``, ``stance_fraction``,
        ``period_s`` (fitted), ``r2``, ``r2_left``, ``rms_error_n``, ``rms_error_left_n``,
        ``max_motive_force_n``, ``max_motive_force_bw``, ``bound_active``,
        ``next_stride_r2`` and ``next_stride_r2_real_time`` (NaN for a stride without a next
        one). ``df.attrs`` holds :meth:`to_dict` (under ``to_dict``; its scalar numbers also
        under their own keys). :meth:`from_pandas` reads it back as a
        :class:`RecordAnalysisTable` (the numbers, text and per-stride plot, not the fits:
        each stride's :class:`MotiveFit` has its own :meth:`~MotiveFit.to_pandas`).
        """
        from biodyn.results import require_pandas

        pd = require_pandas()
        fits = self.stride_fits
        n = len(fits)
        weight = self.body_mass_kg * STANDARD_GRAVITY
        wins = self.windows if len(self.windows) == n else [None] * n
        nxt = np.full(n, np.nan)
        nxt_t = np.full(n, np.nan)
        has = self._has_next()
        nxt[has] = self.next_stride_r2[: int(has.sum())]
        nxt_t[has] = self.next_stride_r2_time[: int(has.sum())]

        def num(x: float | None) -> float:
            return float("nan") if x is None else float(x)

        df = pd.DataFrame(
            {
                "stride": np.asarray(self.strides, dtype=np.int64),
                "kind": [w.kind if w is not None else "" for w in wins],
                "start_s": [w.start if w is not None else np.nan for w in wins],
                "measured_stride_s": [w.period if w is not None else np.nan for w in wins],
                "stance_fraction": [w.stance / w.period if w is not None else np.nan for w in wins],
                "period_s": [f.period_s for f in fits],
                "r2": [f.r2 for f in fits],
                "r2_left": [num(f.r2_left) for f in fits],
                "rms_error_n": [f.rms_error_n for f in fits],
                "rms_error_left_n": [num(f.rms_error_left_n) for f in fits],
                "max_motive_force_n": [f.max_motive_force_n for f in fits],
                "max_motive_force_bw": [f.max_motive_force_n / weight for f in fits],
                "bound_active": [f.bound_active for f in fits],
                "next_stride_r2": nxt,
                "next_stride_r2_real_time": nxt_t,
            }
        )
        d = self.to_dict()
        df.attrs.update({k: v for k, v in d.items() if not isinstance(v, dict | list)})
        df.attrs.update({"result": "RecordAnalysis", "to_dict": d})
        return df

    def to_xarray(self) -> Any:
        """The table of :meth:`to_pandas` over ``stride``; :meth:`to_dict` in attrs."""
        return table_dataset("RecordAnalysis", self.to_pandas(), ["stride"])

    @classmethod
    def from_pandas(cls, df: Any) -> RecordAnalysisTable:
        """Read a :meth:`to_pandas` table back as a :class:`RecordAnalysisTable` (same
        ``to_dict()``, ``summary()``, ``repr`` and ``plot()``; no fits, events or record)."""
        return RecordAnalysisTable(df)

    def plot(self, ax: Any = None) -> Any:
        """R^2 of each stride's fit and of its prediction of the next stride, on ``ax`` (a new
        figure if None); returns a :class:`~biodyn.plots.handle.Plot`. The two-panel figure with the RMS errors is
        :func:`biodyn.plots.walking.plot_strides`."""
        from biodyn.plots.handle import as_plot

        drawn = axes_or_new(ax)
        draw_strides(drawn, self.to_pandas())
        return as_plot(drawn)

    def stride_table(self) -> Any:
        """Every stride time-normalized to 101 points, mean and SD
        (:class:`~biodyn.walking.stride_table.StrideTable`; ``.to_pandas()``, ``.to_csv()``)."""
        from biodyn.walking.stride_table import stride_table

        return stride_table(self)

    def to_dict(self) -> dict[str, Any]:
        """The numbers ``biodyn motive-forces --json`` prints (plain JSON values).

        ``r2``, ``r2_left``, ``rms_error_n``, ``period_s`` and ``next_stride_r2`` are medians
        over the strides (spread in ``per_stride``); ``max_motive_force_n`` is the largest
        over them. ``grf`` names the record (its source).
        """
        return cast(dict[str, Any], json.loads(json.dumps(self._numbers(), default=_plain)))

    def _numbers(self) -> dict[str, Any]:
        r2 = np.array([f.r2 for f in self.stride_fits])
        r2l = np.array([f.r2_left for f in self.stride_fits if f.r2_left is not None])
        rms = np.array([f.rms_error_n for f in self.stride_fits])
        per = np.array([f.period_s for f in self.stride_fits])
        fmax = np.array([f.max_motive_force_n for f in self.stride_fits])
        weight = self.body_mass_kg * STANDARD_GRAVITY

        first = self.stride_fits[0]
        measured = np.array([w.period for w in self.windows])
        stance = np.array([w.stance / w.period for w in self.windows])
        out: dict[str, Any] = {
            "source": "ours: fit of the measured record (see docs/motive_forces.md)",
            "form": first.form.form,
            "n_harmonics": first.form.n_harmonics,
            "n_params": first.form.n_params,
            "regularization": first.solution.rule,
            "schedule": self.options.get("schedule", "events"),
            "period": self.options.get("period", "measured"),
            "contact": self.options.get("contact", "switched"),
            "zero_net_force": bool(self.options.get("zero_net_force")),
            "max_force_bound_bw": self.options.get("max_force_bw"),
            "bound_active": any(f.bound_active for f in self.all_fits()),
            "n_bound_active_strides": int(sum(f.bound_active for f in self.stride_fits)),
            "n_strides": int(self.strides.size),
            "stride_kinds": sorted({w.kind for w in self.windows}),
            "left_measured": self.left_events is not None,
            "r2": float(np.median(r2)),
            "r2_left": float(np.median(r2l)) if r2l.size else None,
            "rms_error_n": float(np.median(rms)),
            "period_s": float(np.median(per)),
            "max_motive_force_n": float(fmax.max()),
            "max_motive_force_over_body_weight": float(fmax.max() / weight),
            "next_stride_r2": (
                float(np.median(self.next_stride_r2)) if self.next_stride_r2.size else None
            ),
            "per_stride": {
                "r2": spread(r2),
                "r2_left": spread(r2l),
                "rms_error_n": spread(rms),
                "period_s": spread(per),
                "max_motive_force_n": spread(fmax),
                "next_stride_r2": spread(self.next_stride_r2),
                "measured_stride_s": spread(measured),
            },
            "whole_record": {
                "fixed_period": fit_numbers(self.fixed_period, weight),
                "phase_locked": fit_numbers(self.phase_locked, weight),
            },
            "body_mass_kg": self.body_mass_kg,
            "implied_body_mass_kg": self.implied_body_mass_kg,
            "model_mass_kg": self.model_mass_kg,
            "body_weight_n": weight,
            "unconstrained_net_force_n": self.unconstrained_net_force_n,
            "symmetric_unconstrained_net_force_n": self.symmetric_net_force_n,
            "record_net_force_n": -(self.implied_body_mass_kg - self.model_mass_kg)
            * STANDARD_GRAVITY,
            "next_stride_r2_real_time": (
                float(np.median(self.next_stride_r2_time))
                if self.next_stride_r2_time.size
                else None
            ),
            "pulse_offset_s": (
                float(np.median([f.form.pulse_offset for f in self.stride_fits]))
                if first.form.form == "paper"
                else None
            ),
            "threshold_n": self.events.threshold_n,
            "stance_fraction": float(np.mean(stance)),
            "condition_number_first_stride": first.solution.condition_number,
            "weak_directions_first_stride": first.solution.weak_directions[:3],
            "qualitative": qualitative_results(first),
            "cross_check": self.cross_check,
            "warnings": list(self.warnings),
            "identifiability": {
                **first.to_dict()["identifiability"],
                "stride": "first",
                "stride_peak_range_bw": (self.stride_band or {}).get("stride_peak_range_bw"),
            },
            "baselines": self.baselines,
            "harmonics_choice": self.options.get("harmonics_choice"),
            **heel_strike_residual(self.stride_fits),
            **impact_summary(self.stride_fits),
            "forces": forces_block(first),  # `biodyn simulate walk7 --forces` runs these
            **(self.contact_artefacts or {}),
            "elapsed_s": self.elapsed_s,
            "grf": self.grf,
            "lead_foot": self.options.get("lead_foot", "right"),
            "event_source": self.options.get("events", "threshold"),
            "threshold_off_n": self.options.get("threshold_off_n"),
            "subject_mass_kg": self.options.get("subject_mass_kg"),
            "record_conversions": self.options.get("record_conversions", []),
            "resample_hz": self.options.get("resample_hz"),
        }
        if out["lead_foot"] == "left" and out["r2_left"] is not None:
            # the fit's T1 is the foot that landed first; report each foot under its own name
            out["r2"], out["r2_left"] = out["r2_left"], out["r2"]
            ps = out["per_stride"]
            ps["r2"], ps["r2_left"] = ps["r2_left"], ps["r2"]
        return out


def analyze_record(
    record: GroundForceRecord,
    *,
    model: Any = None,
    params: Any = None,
    form: Form = "fourier",
    n_harmonics: int | Literal["auto"] | None = None,
    window: tuple[float, float] | None = None,
    body_mass: float | Literal["estimate", "model"] = "estimate",
    zero_net_force: bool | None = None,
    regularization: Regularization = "lcurve",
    threshold_n: float = 50.0,
    whole_record: bool = True,
    max_strides: int | None = None,
    cross_check: bool = False,
    max_force_bw: float | Literal["default"] | None = "default",
    max_step: float | None = 0.0025,
    schedule: Schedule = "events",
    period: Literal["measured", "fit"] = "measured",
    progress: bool | Callable[..., Any] = False,
    contact: str = "switched",
    contact_anchor: float = 1.0,
    plausibility: str = "strict",
    events: Literal["threshold", "file"] | None = None,
    threshold_off_n: float | Literal["default"] | None = "default",
    min_contact_s: float = 0.1,
    impact_pulse: bool = False,
) -> RecordAnalysis:
    """Fit motive forces stride by stride and over the whole record.

    Parameters
    ----------
    record : GroundForceRecord
        The right foot's vertical force (T1), and the left foot's (T2) if measured.
    model : Model, optional
        The walking model (default ``biodyn.models.walk7()``).
    params : array_like or str, optional
        Its parameters (default set: paper Table 1).
    form : {"fourier", "paper"}
        Force form (see :mod:`biodyn.walking.motive`).
    n_harmonics : int, "auto" or None
        Fourier terms (form default if None; "auto": chosen from the record by the criterion
        of :mod:`biodyn.walking.harmonics_choice`, reported as ``harmonics_choice``).
    window : (float, float), optional
        Time span (s) whose strides are fitted (default: the whole record).
    body_mass : "estimate", "model" or float
        Scale the model to the body mass implied by the record, keep Table 1's, or a mass in kg.
    zero_net_force : bool, optional
        Constrain the summed motive force to zero (default True for "fourier", False for
        "paper", whose pulses cannot satisfy it without losing most of their freedom).
    regularization : "lcurve", "gcv", "none" or float
        Tikhonov weight rule.
    threshold_n : float
        Contact threshold for the gait events (N).
    whole_record : bool
        Also run the fixed-period and phase-locked whole-window fits.
    max_strides : int, optional
        Fit at most this many strides (the first ones of the window).
    cross_check : bool
        Run eq 7 as printed (unregularized iterative nonlinear least squares on T1, every
        evaluation a new simulation) on the first stride and report it.
    max_force_bw : float, "default" or None
        Bound on every motive force in body weights, enforced inside the regularization
        choice ("default": :data:`~biodyn.walking.motive.DEFAULT_MAX_FORCE_BW` = 3 for every
        form and body mass; None: unbounded, only on explicit request).
    max_step : float or None
        Largest integration step (s).
    schedule : {"events", "paper"}
        Gait phases from the measured contacts (default) or the paper's half-period schedule.
    period : {"measured", "fit"}
        Period of each fit: the measured stride (default, as the paper) or fitted around it.
    progress : bool
        Show a progress bar (tqdm, on stderr) over the strides.
    contact : {"switched", "zero-force"}
        Ground contact of the model: the paper's switched springs (default) or springs that
        engage at zero force at each heel strike (docs/models/walk7.md); every fit uses it.
    contact_anchor : float
        Weight of the contact anchors of every fit
        (:func:`~biodyn.walking.motive.fit_motive_forces`): 1 by default since issue 21,
        which holds the fitted T1 at touchdown and toe off to the measured force and keeps it
        from pulling the ground on the shipped record; 0: none (the fits before issue 21).
    plausibility : {"strict", "warn"}
        What the checks of :mod:`biodyn.walking.plausibility` do with clearly impossible
        input (implied mass outside 20-250 kg, a force that swings both ways, R^2 < 0):
        refuse it (default) or only warn.
    events : {"threshold", "file"}, optional
        Gait events from the force thresholds, or the file's own events (C3D ``EVENT``
        group) for the contacts the thresholds find; default: the file's when it has them.
    threshold_off_n : float, "default" or None
        Toe-off threshold (N) at most ``threshold_n``, for two thresholds with hysteresis;
        ``"default"``: :data:`~biodyn.walking.gait.CONTACT_OFF_N` (10 N, from the gait
        literature; at most ``threshold_n``); None: ``threshold_n`` (one threshold).
    min_contact_s : float
        Shortest contact (and gap) kept (s).
    impact_pulse : bool
        Model the heel-strike impact as a half-sine pulse beside walk7
        (:mod:`biodyn.walking.impact`; JSON ``impact_pulse``).

    Returns
    -------
    RecordAnalysis

    Raises
    ------
    DataFileError
        The record (or the window) holds no stride; the message says what is missing.
    """
    t_start = time.perf_counter()
    auto = isinstance(n_harmonics, str) and n_harmonics == "auto"
    _check_record_options(None if auto else n_harmonics, schedule, period, contact)  # type: ignore[arg-type]
    if events not in (None, "threshold", "file"):
        raise BiodynError(f"events must be 'threshold' or 'file'; got {events!r}")
    from biodyn.models import walk7

    mdl = walk7() if model is None else model
    mode = check_mode(plausibility)
    detect = _Detection.of(threshold_n, threshold_off_n, min_contact_s, events)
    record, lead, src, notes = _checked_record(record, mode, detect)
    rec = _record_strides(record, detect, window, max_strides, schedule, notes, lead)
    wins = rec.selected
    h_choice = None
    if auto:
        n_harmonics, h_choice = choose_harmonics(rec.t, rec.f, wins)
    ks = np.array([w.index for w in wins], dtype=np.intp)
    implied, model_mass, mass = _masses(rec, lead, body_mass, record, mdl, params, src, mode, notes)
    zn = (form == "fourier") if zero_net_force is None else bool(zero_net_force)
    bound = DEFAULT_MAX_FORCE_BW if max_force_bw == "default" else max_force_bw
    system = SwitchedSystem.from_model(mdl, params, mass_scale=mass / model_mass)
    kw: dict[str, Any] = {
        "form": form,
        "n_harmonics": n_harmonics,
        "regularization": regularization,
        "zero_net_force": zn,
        "max_step": max_step,
        "max_force_bw": bound,
        "period": period,
        "contact": contact,
        "impact_pulse": bool(impact_pulse),  # a heel-strike pulse (biodyn.walking.impact)
    }
    # not with the paper's schedule (it lifts the foot at T/2 whatever the record) nor on
    # two-plate trials (anchoring T1 alone there costs 0.04 of R^2: measured, issue 21)
    if contact_anchor and schedule != "paper" and rec.fl is None:
        kw["contact_anchor"] = contact_anchor
    show = bool(progress) and len(wins) >= 10
    fits, nxt, nxt_time, first = _fit_strides(system, rec, ks, kw, show)
    fixed = phase = None
    if whole_record and ks.size > 1:
        d_time = rec.samples(ks, alignment="time")
        fixed = fit_motive_forces(system, d_time, **kw)
        d_phase = rec.samples(ks, alignment="phase")
        phase = fit_motive_forces(system, d_phase, **{**kw, "period": d_phase.period})
    # how much constant net force an unconstrained fit of the unscaled model needs: free, and
    # with a half-period-symmetric pelvis force (then T2 is T1 shifted and the mean is pinned);
    # on the first stride, whose samples the stride fits already took
    sys0 = SwitchedSystem.from_model(mdl, params)
    kw0 = {**kw, "zero_net_force": False, "period": first.period}  # period = the stride's length
    free0 = fit_motive_forces(sys0, first, **kw0)
    sym0 = fit_motive_forces(sys0, first, **kw0, symmetric_pelvis=True)
    check = None
    if cross_check:
        _, check = iterative_solve(fits[0], objective="eq7", max_nfev=400)
    stance = np.array([w.stance / w.period for w in wins])
    check_fit(np.array([f.r2 for f in fits]), stance, src, mode, notes)
    notes += _bound_warnings(fits, bound, mass, body_mass)
    base = _baselines(rec, ks, np.asarray(nxt, dtype=float))
    return RecordAnalysis(
        events=rec.events,
        strides=ks,
        stride_fits=fits,
        next_stride_r2=np.asarray(nxt, dtype=float),
        fixed_period=fixed,
        phase_locked=phase,
        body_mass_kg=mass,
        implied_body_mass_kg=implied,
        model_mass_kg=model_mass,
        unconstrained_net_force_n=free0.mean_net_force_n,
        symmetric_net_force_n=sym0.mean_net_force_n,
        next_stride_r2_time=np.asarray(nxt_time, dtype=float),
        cross_check=check,
        options={
            **kw,
            "body_mass": body_mass,
            "threshold_n": threshold_n,
            "window": window,
            "schedule": schedule,
            "harmonics_choice": h_choice,
            "threshold_off_n": detect.off,
            "min_contact_s": min_contact_s,
            "events": rec.event_source,
            "lead_foot": lead,
            "plausibility": mode,
            **_record_meta(record),
        },
        elapsed_s=time.perf_counter() - t_start,
        left_events=rec.left_events,
        windows=wins,
        warnings=notes,
        grf=str(getattr(record, "source", "") or ""),
        baselines=base,
        contact_artefacts=record_contact_artefacts(fits),
        stride_band=stride_band(fits),
        path_band=path_band(fits[0]),
    )


def _masses(
    rec: Any, lead: str, body_mass: Any, record: GroundForceRecord, mdl: Any, params: Any,
    src: str, mode: Literal["strict", "warn"], notes: list[str],
) -> tuple[float, float, float]:  # fmt: skip
    """The body mass the record implies (checked, and compared with the file's and the given
    one), the model's, and the mass the fits scale the model to."""
    feet = (lead, "right" if lead == "left" else "left")  # T1's foot, then T2's
    implied = windows_body_mass(rec.t, rec.f, rec.selected, rec.fl, notes=notes, feet=feet)
    check_implied_mass(implied, src, mode, notes)
    mass_agreement(implied, body_mass, getattr(record, "subject_mass_kg", None), notes)
    model_mass = float(mdl.static_mass(params))  # masses may be parameters of the vector
    return implied, model_mass, _body_mass(body_mass, implied, model_mass)


def _record_meta(record: GroundForceRecord) -> dict[str, Any]:
    """What the reader says of the record: the file's subject mass, its conversions, the
    resampling rate (JSON ``subject_mass_kg``, ``record_conversions``, ``resample_hz``)."""
    return {
        "subject_mass_kg": getattr(record, "subject_mass_kg", None),
        "record_conversions": list(getattr(record, "conversions", ()) or ()),
        "resample_hz": getattr(record, "resample_hz", None),
    }


def _checked_record(
    record: GroundForceRecord, mode: Literal["strict", "warn"], detect: _Detection
) -> tuple[GroundForceRecord, str, str, list[str]]:
    """The record's force signals checked (:mod:`biodyn.walking.plausibility`), its lead foot.

    Returns the record with the foot that lands first as T1, that foot's name, the source
    prefix of messages and the notes (the record's own, then the checks').
    """
    notes: list[str] = list(getattr(record, "notes", ()) or ())
    src = f"{record.source}: " if record.source else ""
    why = record.uneven_sampling if record.t.size > 2 else None
    if why is not None:  # the readers' one rule; read_grf refuses such a file already
        raise DataFileError(
            f"{src}{why}; resample it onto a uniform grid first "
            "(biodyn.io.grf.resample_record(record, HZ), --resample HZ)"
        )
    check_signal(record.force, src, "force", mode, notes)
    if record.force_left is not None:
        check_signal(record.force_left, src, "left force", mode, notes)
    record, lead = _lead_foot(record, detect)
    return record, lead, src, notes


def _baselines(rec: _RecordStrides, ks: NDArray[np.intp], model_r2: NDArray[np.float64]) -> Any:
    """The next-stride baselines on the pairs the model predicted (the same as ``_fit_strides``)."""
    index = {int(k): i for i, k in enumerate(ks)}
    pairs = [
        int(k)
        for k in ks
        if index.get(int(k) + 1) is not None and rec.selected[index[int(k) + 1]].kind == "stride"
    ]
    right = {w.index: w for w in stride_windows(rec.events)}
    pool = {k: w for k, w in right.items() if k in index}
    return baseline_summary(model_r2, next_stride_baselines(rec.t, rec.f, pool, pairs))


def _check_record_options(
    n_harmonics: int | None, schedule: str, period: str, contact: str
) -> None:
    if n_harmonics is not None:  # before any array is sized by it
        check_int("n_harmonics", n_harmonics, low=1, high=200)
    if schedule not in SCHEDULES:
        raise BiodynError(f"schedule must be one of {', '.join(SCHEDULES)}; got {schedule!r}")
    if period not in ("measured", "fit"):
        raise BiodynError(f"period must be 'measured' or 'fit'; got {period!r}")
    if contact not in MOTIVE_CONTACTS:
        raise BiodynError(
            f"contact must be one of {', '.join(MOTIVE_CONTACTS)} for the motive-force fit "
            f"('unilateral' is nonlinear); got {contact!r}"
        )


def _body_mass(
    body_mass: float | Literal["estimate", "model"], implied: float, model_mass: float
) -> float:
    if body_mass == "estimate":
        return implied
    if body_mass == "model":
        return model_mass
    mass = float(body_mass) if isinstance(body_mass, int | float) else math.nan
    if not (np.isfinite(mass) and mass > 0):
        raise BiodynError(
            f"body_mass must be 'estimate', 'model' or a positive mass in kg; got {body_mass}"
        )
    return mass


def _fit_strides(
    system: SwitchedSystem,
    rec: _RecordStrides,
    ks: NDArray[np.intp],
    kw: dict[str, Any],
    show: bool,
) -> tuple[list[MotiveFit], list[float], list[float], StrideSet]:
    """Fit every stride, predicting the next one; returns the fits, the two next-stride R^2
    lists (phase, real time) and the first stride's samples."""
    wins = rec.selected
    fits = []
    nxt, nxt_time = [], []
    index = {int(k): i for i, k in enumerate(ks)}
    first: StrideSet | None = None
    right_wins: dict[int, StrideWindow] | None = None
    for k in progress_iter(ks, "motive-forces", total=len(wins), enabled=show, unit="stride"):
        d = rec.samples([int(k)])
        first = d if first is None else first
        # the next stride's T1 predicted in the same simulation run as the fit: its samples
        # time-normalized onto the fit's period (phase) and in real time since heel strike
        j = index.get(int(k) + 1)
        if j is not None and wins[j].kind == "stride":
            if right_wins is None:  # the right foot's strides alone, found once
                right_wins = {w.index: w for w in stride_windows(rec.events)}
            nd = _samples(rec.t, rec.f, right_wins, [int(k) + 1])
            w1 = wins[j]

            def extra(per: float, nd: Any = nd, w1: Any = w1) -> list[NDArray[np.float64]]:
                return [nd.tau / w1.period * per, nd.tau]

            fit = fit_motive_forces(system, d, **kw, predict_tau=extra)
            nxt.append(_r2(nd.y, fit.predictions[0]))
            nxt_time.append(_r2(nd.y, fit.predictions[1]))
        else:
            fit = fit_motive_forces(system, d, **kw)
        fits.append(fit)
    assert first is not None  # there is at least one stride
    return fits, nxt, nxt_time, first


#: R^2 a bound may cost before the fit counts as "not fitted within the bound".
BOUND_R2_LOSS = 0.01


def _bound_warnings(
    fits: list[MotiveFit], bound: float | None, mass: float, body_mass: Any
) -> list[str]:
    """A warning when the force bound costs more than :data:`BOUND_R2_LOSS` of R^2."""
    if bound is None:
        return []
    losses = []
    for fit in fits:
        if not fit.bound_active:
            continue
        y = fit.data.y
        sst = float(np.sum((y - y.mean()) ** 2))
        losses.append((fit.solution.rss - fit.solution.unbounded_rss) / sst)
    bad = [x for x in losses if x > BOUND_R2_LOSS]
    if not bad:
        return []
    hint = (
        f" (the model's mass {mass:.1f} kg may not be the subject's: try --body-mass estimate)"
        if body_mass != "estimate"
        else ""
    )
    return [
        f"the motive forces reach the {bound:g} body-weight bound on {len(losses)} of "
        f"{len(fits)} strides and it costs up to {max(bad):.3f} of R^2 on {len(bad)}: the data "
        f"cannot be fitted within the bound{hint}; check --force-unit and --body-mass, or "
        "allow larger forces with --max-force-bw"
    ]
