"""Vibration exposure at the foot: what of a measured plate vibration reaches each location.

Two steps, each a plain function:

1. :func:`foot_acceleration`: the vertical acceleration at every output of a base-excited model
   (fas7: rearfoot, midfoot, forefoot, toes, ankle) for a measured plate acceleration, by an
   exact discretization of the linear model (below).
2. :func:`exposure`: frequency weighting (:mod:`biodyn.vibration.weighting`) and the exposure values of
   ISO 2631-1:1997 at the plate and at every location.

Exact time response
-------------------
Written relative to a rigid vertical translation ``s`` of the whole model with the plate,
``r = q + s u``, the equations of motion lose the plate displacement and velocity (a rigid
translation deforms no element, so ``K s = 0`` and ``C s = 0``; checked at run time) and keep
only the plate acceleration ``a``: with ``x = [q, dq/dt, z]`` (``z``: Maxwell-arm strokes),
``dx/dt = A x - [0; s_F; 0] a`` and the absolute acceleration of an output with vertical
displacement row ``J = [J_F, J_C]`` is ``J_F (A x)_v + J_C a``. No double integration of the
measured acceleration, hence no drift. The system is discretized exactly for an input that
is linear between samples (first-order hold, ``scipy.signal.cont2discrete(method="foh")``, one
matrix exponential); the recurrence then runs in the eigenbasis of the discrete system, one
compiled first-order recursion (``scipy.signal.lfilter``) per state, checked against the plain
loop over samples.
For a sampled sinusoid of frequency ``f`` the discrete response is exactly
``sum_m H(f + m fs) sinc^2((f + m fs) / fs)``, which the tests check against
:func:`biodyn.frequency_response` on a multisine.

Exposure values (ISO 2631-1:1997)
---------------------------------
With ``a_w(t)`` the frequency-weighted acceleration over a measurement of duration ``T``:

- weighted r.m.s. acceleration (clause 6.1): ``a_w = [1/T int_0^T a_w(t)^2 dt]^(1/2)`` (m/s^2);
- running r.m.s. (clause 6.3.1, linear integration): ``a_w(t0) = [1/tau int_{t0-tau}^{t0}
  a_w(t)^2 dt]^(1/2)`` with ``tau = 1 s``; the maximum transient vibration value
  ``MTVV = max_t0 a_w(t0)``;
- vibration dose value (clause 6.3.2): ``VDV = [int_0^T a_w(t)^4 dt]^(1/4)`` (m/s^1.75);
- crest factor (clause 6.2.1): peak ``|a_w|`` over ``a_w``.

Daily exposure, for an exposure of ``T_e`` hours a day to vibration like the record's:
``A(8) = a_w sqrt(T_e / 8 h)`` (Directive 2002/44/EC Annex A.1 for hand-arm and B.1 for
whole-body vibration, with ``k = 1`` for the vertical axis; ISO 5349-1:2001 eq. 2), and the
dose of the whole exposure ``VDV_e = VDV (T_e / T)^(1/4)`` (the fourth-power dose is additive
in time). The integrals are evaluated as sums over samples (rectangle rule), as a digital
vibration meter does.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn._validation import api_checks, location_names
from biodyn.errors import BiodynError, DataFileError
from biodyn.io.acceleration import AccelerationRecord, read_acceleration
from biodyn.model import Model
from biodyn.model.base_excited import relative_system as _relative_system
from biodyn.results import (
    DataMixin,
    ResultMixin,
    exposure_dataset,
    history_dataset,
    history_frame,
    require_pandas,
)
from biodyn.vibration.weighting import get_weighting, weight_signal

__all__ = [
    "AccelerationRecord",
    "ExposureResult",
    "FootAcceleration",
    "crest_factor",
    "daily_exposure",
    "example_record",
    "exposure",
    "foot_acceleration",
    "read_acceleration",
    "rms",
    "running_rms",
    "synthetic_plate_record",
    "vdv",
]

FloatArray = NDArray[np.float64]


# ---------------------------------------------------------------------------- records
def synthetic_plate_record(
    *, duration_s: float = 10.0, fs_hz: float = 1000.0, seed: int = 2020
) -> AccelerationRecord:
    """A SYNTHETIC plate acceleration (not measured), the shipped example record.

    Gaussian noise band-passed to 5-200 Hz (4th-order Butterworth, zero phase) scaled to
    1.0 m/s^2 r.m.s., plus a 40 Hz tone of 1.5 m/s^2 amplitude and its 80 Hz harmonic at
    0.5 m/s^2, amplitude-modulated at 0.5 Hz (on/off bursts, like a percussive tool running on
    a platform). Every number is our choice for illustration, not a measurement.
    """
    import scipy.signal  # imported here: scipy.signal takes ~1 s to import

    rng = np.random.default_rng(seed)
    n = round(duration_s * fs_hz)
    t = np.arange(n) / fs_hz
    sos = scipy.signal.butter(4, [5.0, 200.0], btype="bandpass", fs=fs_hz, output="sos")
    noise = scipy.signal.sosfiltfilt(sos, rng.standard_normal(n))
    noise *= 1.0 / np.sqrt(np.mean(noise**2))
    envelope = 0.5 * (1 - np.cos(2 * np.pi * 0.5 * t))
    tone = envelope * (1.5 * np.sin(2 * np.pi * 40 * t) + 0.5 * np.sin(2 * np.pi * 80 * t + 0.3))
    src = (
        f"SYNTHETIC plate acceleration (not measured): biodyn.vibration.exposure.synthetic_plate_record("
        f"duration_s={duration_s:g}, fs_hz={fs_hz:g}, seed={seed})"
    )
    return AccelerationRecord(t, noise + tone, float(fs_hz), src)


EXAMPLE_FILE = "plate_acceleration_synthetic.csv"


def example_record() -> AccelerationRecord:
    """The shipped example plate acceleration (SYNTHETIC; see :func:`synthetic_plate_record`)."""
    from dataclasses import replace

    from biodyn.data import data_path

    rec = read_acceleration(data_path(EXAMPLE_FILE))
    return replace(rec, source=f"SYNTHETIC example record biodyn/data/{EXAMPLE_FILE}")


def write_acceleration(path: str | Path, record: AccelerationRecord, *, header: str = "") -> None:
    """Write a record as CSV (``#`` comment lines, then ``time_s,acceleration_ms2`` rows)."""
    p = Path(path)
    lines = [f"# {line}" for line in header.splitlines() if line] + ["time_s,acceleration_ms2"]
    lines += [
        f"{t:.6f},{a:.6g}" for t, a in zip(record.time_s, record.acceleration_ms2, strict=True)
    ]
    from biodyn.io.output import atomic_write

    atomic_write(p, "\n".join(lines) + "\n", option="acceleration file")


# ---------------------------------------------------------------------------- time response
@dataclass(frozen=True, eq=False)
class FootAcceleration(DataMixin):
    """Vertical acceleration at the plate and at each output of a model.

    Attributes
    ----------
    time_s : ndarray (n_t,)
    locations : tuple of str
        ``("plate", *outputs)``: the columns of ``acceleration_ms2``.
    acceleration_ms2 : ndarray (n_t, n_locations)
    fs_hz : float
    model_name : str
    """

    time_s: FloatArray
    locations: tuple[str, ...]
    acceleration_ms2: FloatArray
    fs_hz: float
    model_name: str = ""

    def location(self, name: str) -> FloatArray:
        """Acceleration at one location, shape ``(n_t,)``."""
        if name not in self.locations:
            raise BiodynError(f"unknown location {name!r}; known: {', '.join(self.locations)}")
        return self.acceleration_ms2[:, self.locations.index(name)]

    def to_pandas(self) -> Any:
        """One row per instant: ``time_s`` and ``{location}_ms2`` (plate first)."""
        return history_frame(self)

    def to_xarray(self) -> Any:
        """``acceleration`` (m/s^2) over ``time`` (s) and ``location``."""
        return history_dataset(self)


@api_checks(one_set=("params",))
def foot_acceleration(
    model: Model,
    record: AccelerationRecord | ArrayLike,
    params: ArrayLike | str | None = None,
    *,
    fs_hz: float | None = None,
    locations: tuple[str, ...] | str | None = None,
    oversample: int = 4,
) -> FootAcceleration:
    """Acceleration at each output of a base-excited model driven by a plate acceleration.

    Parameters
    ----------
    model : Model
        A model with one base (fas7, or fas7 on a layer from :func:`biodyn.model.add_layer`).
    record : AccelerationRecord or array_like
        The plate acceleration (m/s^2); an array needs ``fs_hz``.
    params : array_like, str or None
        One parameter vector, a set name, or None (default set).
    fs_hz : float, optional
        Sample rate for an array ``record``.
    locations : tuple of str, optional
        Outputs (default all).
    oversample : int
        Band-limited interpolation of the record by this factor before the exact
        first-order-hold recurrence (``scipy.signal.resample_poly``), the output taken back at
        the record's samples. The hold's only error is that it joins samples by straight
        lines, which scales a component of frequency ``f`` by ``sinc^2(f / fs)`` (8 % at
        fs / 6); interpolating by 4 first brings that below 0.6 % up to fs / 6. ``1`` gives the
        plain recurrence on the record's samples.

    Returns
    -------
    FootAcceleration
        Columns ``plate`` then the outputs. The model starts at rest relative to the plate.
    """
    import scipy.signal  # imported here: scipy.signal takes ~1 s to import

    rec = _as_record(record, fs_hz)
    if len(model.base_names) != 1 or not model.outputs:
        raise BiodynError(
            f"model {model.name} is not a base-excited model with measurement points (it has "
            f"{len(model.base_names)} bases and {len(model.outputs)} outputs); exposure needs "
            "one vibrating plate and outputs, as fas7"
        )
    names = location_names(locations, model.output_names)
    for nm in names:
        model.output(nm)
    p = model._as_params(params)
    if p.ndim != 1:
        raise BiodynError("foot_acceleration takes one parameter set; loop over a batch")
    if not (isinstance(oversample, int | np.integer) and oversample >= 1):
        raise BiodynError(f"oversample must be a positive integer; got {oversample!r}")
    a_mat, b, c, d = _relative_system(model, p, names)
    h = 1.0 / (rec.fs_hz * oversample)
    ad, bd, cd, dd, _ = scipy.signal.cont2discrete((a_mat, b, c, d), h, method="foh")
    u = rec.acceleration_ms2
    if oversample > 1:
        u = scipy.signal.resample_poly(u, oversample, 1)
    y = _recurrence(ad, bd[:, 0], cd, dd[:, 0], u)
    if oversample > 1:
        y = y[::oversample]
        y[:, 0] = rec.acceleration_ms2  # the plate column is the record itself
    return FootAcceleration(rec.time_s, ("plate", *names), y, rec.fs_hz, model.name)


def _recurrence(
    ad: FloatArray, bd: FloatArray, cd: FloatArray, dd: FloatArray, u: FloatArray,
    *, method: Literal["auto", "modal", "loop"] = "auto",
) -> FloatArray:  # fmt: skip
    """Outputs of ``x_{k+1} = Ad x_k + bd u_k``, ``y_k = Cd x_k + dd u_k`` from rest.

    ``"modal"``: in the eigenvector basis of ``Ad`` every state is a first-order recursion,
    run by ``scipy.signal.lfilter`` in compiled code (one call per state, none per sample);
    ``"loop"``: the plain recurrence in Python, one matrix product per sample. ``"auto"``
    takes the modal route unless the eigenvector matrix is ill conditioned (above 1e8), as
    for a defective ``Ad``. The two agree to rounding (tested).
    """
    import scipy.signal  # imported here: scipy.signal takes ~1 s to import

    if method not in ("auto", "modal", "loop"):
        raise BiodynError(f"method must be 'auto', 'modal' or 'loop'; got {method!r}")
    if method != "loop":
        lam, vec = np.linalg.eig(ad)
        if method == "modal" or np.linalg.cond(vec) < 1e8:
            g = np.linalg.solve(vec, bd.astype(complex))
            out_rows = cd @ vec  # (n_out, n_states)
            y = np.zeros((u.size, cd.shape[0]))
            for i in range(lam.size):  # one compiled recursion per state
                z = scipy.signal.lfilter([0.0, g[i]], [1.0, -lam[i]], u.astype(complex))
                y += (z[:, None] * out_rows[:, i]).real
            return y + u[:, None] * dd
    x = np.zeros(ad.shape[0])
    states = np.empty((u.size, x.size))
    for k in range(u.size):  # the recurrence over samples (every state advances at once)
        states[k] = x
        x = ad @ x + bd * u[k]
    return states @ cd.T + u[:, None] * dd


def _as_record(record: AccelerationRecord | ArrayLike, fs_hz: float | None) -> AccelerationRecord:
    if isinstance(record, AccelerationRecord):
        return record
    if fs_hz is None:
        raise BiodynError("give fs_hz (sample rate) with an acceleration array")
    return AccelerationRecord.from_array(record, fs_hz)


# ---------------------------------------------------------------------------- metrics
def rms(a_w: ArrayLike, axis: int = 0) -> FloatArray:
    """Weighted r.m.s. acceleration (ISO 2631-1:1997, 6.1), along ``axis``."""
    a = np.asarray(a_w, dtype=float)
    return np.sqrt(np.mean(a**2, axis=axis))


def running_rms(a_w: ArrayLike, fs_hz: float, *, tau_s: float = 1.0, axis: int = 0) -> FloatArray:
    """Running r.m.s. with linear integration over ``tau_s`` (ISO 2631-1:1997, 6.3.1).

    Returns the values at every sample from the first full window on (``n - N + 1`` values,
    ``N = round(tau_s fs_hz)``).
    """
    a = np.moveaxis(np.asarray(a_w, dtype=float), axis, 0)
    n_win = round(tau_s * fs_hz)
    if n_win < 1:
        raise BiodynError(f"running r.m.s. window of {tau_s:g} s is shorter than one sample")
    if a.shape[0] < n_win:
        raise BiodynError(
            f"the record ({a.shape[0] / fs_hz:g} s) is shorter than the running r.m.s. window "
            f"({tau_s:g} s); give a longer record"
        )
    c = np.concatenate([np.zeros((1, *a.shape[1:])), np.cumsum(a**2, axis=0)])
    ms = (c[n_win:] - c[:-n_win]) / n_win
    return np.moveaxis(np.sqrt(np.clip(ms, 0.0, None)), 0, axis)


def vdv(a_w: ArrayLike, fs_hz: float, axis: int = 0) -> FloatArray:
    """Vibration dose value ``[int a_w^4 dt]^(1/4)`` in m/s^1.75 (ISO 2631-1:1997, 6.3.2)."""
    a = np.asarray(a_w, dtype=float)
    return (np.sum(a**4, axis=axis) / fs_hz) ** 0.25


def crest_factor(a_w: ArrayLike, axis: int = 0) -> FloatArray:
    """Peak over r.m.s. of the weighted acceleration (ISO 2631-1:1997, 6.2.1)."""
    a = np.asarray(a_w, dtype=float)
    r = rms(a, axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(r > 0, np.max(np.abs(a), axis=axis) / r, 0.0)


def daily_exposure(a_w_rms: ArrayLike, duration_h: float) -> FloatArray:
    """``A(8) = a_w sqrt(T / 8 h)`` (Directive 2002/44/EC; ISO 5349-1:2001 eq. 2)."""
    if not (np.isfinite(duration_h) and duration_h > 0):
        raise BiodynError(
            f"exposure duration must be a positive number of hours; got {duration_h!r}"
        )
    return np.asarray(a_w_rms, dtype=float) * np.sqrt(duration_h / 8.0)


# ---------------------------------------------------------------------------- exposure
@dataclass(frozen=True, eq=False)
class ExposureResult(ResultMixin):
    """Exposure values at the plate and at each location of a model.

    Arrays are indexed like ``locations`` (``"plate"`` first).

    Attributes
    ----------
    weighting : str
        Frequency weighting (``"Wk"``, ``"Wh"``..., ``"none"``).
    method : str
        How it was applied: ``"fft"`` (exact ``H_w``), ``"filter"`` (bilinear IIR) or ``"none"``.
    locations : tuple of str
    rms_ms2, mtvv_ms2, vdv_ms175, crest_factor : ndarray (n_locations,)
    duration_s : float
        Length of the record.
    exposure_duration_h : float or None
        Daily exposure duration, if given: then ``a8_ms2`` and ``vdv_exposure_ms175`` are set.
    a8_ms2, vdv_exposure_ms175 : ndarray or None
    time_s : ndarray
        Time axis of ``weighted_ms2``.
    weighted_ms2 : ndarray (n_t, n_locations)
        The weighted accelerations.
    model_name, params_label, record_source : str
        Provenance.
    """

    weighting: str
    method: str
    locations: tuple[str, ...]
    rms_ms2: FloatArray
    mtvv_ms2: FloatArray
    vdv_ms175: FloatArray
    crest_factor: FloatArray
    duration_s: float
    exposure_duration_h: float | None
    a8_ms2: FloatArray | None
    vdv_exposure_ms175: FloatArray | None
    time_s: FloatArray = field(repr=False)
    weighted_ms2: FloatArray = field(repr=False)
    model_name: str = ""
    params_label: str = ""
    record_source: str = ""

    def _values(self, i: int) -> dict[str, float]:
        out = {
            "rms_ms2": float(self.rms_ms2[i]),
            "vdv_ms175": float(self.vdv_ms175[i]),
            "mtvv_ms2": float(self.mtvv_ms2[i]),
            "crest_factor": float(self.crest_factor[i]),
            "rms_over_plate": float(self.rms_ms2[i] / self.rms_ms2[0])
            if self.rms_ms2[0] > 0
            else 0.0,
        }
        if self.a8_ms2 is not None and self.vdv_exposure_ms175 is not None:
            out["a8_ms2"] = float(self.a8_ms2[i])
            out["vdv_exposure_ms175"] = float(self.vdv_exposure_ms175[i])
        return out

    def to_dict(self) -> dict[str, Any]:
        """The ``biodyn exposure --json`` layout."""
        return {
            "weighting": self.weighting,
            "method": self.method,
            "model": self.model_name,
            "params": self.params_label,
            "record": self.record_source,
            "duration_s": self.duration_s,
            "exposure_duration_h": self.exposure_duration_h,
            "plate": self._values(0),
            "locations": {n: self._values(i) for i, n in enumerate(self.locations) if i > 0},
        }

    def summary(self) -> str:
        """A table of the exposure values, one line per location."""
        head = (
            f"exposure of {self.model_name} ({self.params_label}) to {self.record_source}\n"
            f"weighting {self.weighting} ({self.method}), record {self.duration_s:g} s"
        )
        cols = "location        a_w m/s2   MTVV m/s2  VDV m/s1.75  crest  a_w/plate"
        if self.a8_ms2 is not None:
            head += f", daily exposure {self.exposure_duration_h:g} h"
            cols += "   A(8) m/s2"
        lines = [head, cols]
        for i, n in enumerate(self.locations):
            v = self._values(i)
            line = (
                f"{n:<14s} {v['rms_ms2']:10.4g} {v['mtvv_ms2']:11.4g} {v['vdv_ms175']:12.4g} "
                f"{v['crest_factor']:6.2f} {v['rms_over_plate']:10.3f}"
            )
            if "a8_ms2" in v:
                line += f" {v['a8_ms2']:11.4g}"
            lines.append(line)
        return "\n".join(lines)

    def __repr__(self) -> str:
        i = int(np.argmax(self.rms_ms2[1:])) + 1 if len(self.locations) > 1 else 0
        return (
            f"<ExposureResult {self.model_name} {self.weighting}: plate a_w "
            f"{self.rms_ms2[0]:.3g} m/s2, highest {self.locations[i]} {self.rms_ms2[i]:.3g} m/s2>"
        )

    def _title(self) -> str:
        return f"ExposureResult {self.model_name} {self.params_label} ({self.weighting})"

    def _summary_rows(self) -> list[tuple[str, str]]:
        rows = [("record", f"{self.record_source} ({self.duration_s:g} s)")]
        for i, n in enumerate(self.locations):
            v = self._values(i)
            text = (
                f"a_w {v['rms_ms2']:.4g} m/s2, MTVV {v['mtvv_ms2']:.4g} m/s2, "
                f"VDV {v['vdv_ms175']:.4g} m/s1.75"
            )
            if "a8_ms2" in v:
                text += f", A(8) {v['a8_ms2']:.4g} m/s2"
            rows.append((n, text))
        return rows

    def to_pandas(self) -> Any:
        """One row per location (``plate`` first): the exposure values, units in the names.

        ``df.attrs`` keeps weighting, method, durations and provenance; the weighted time
        histories are not included (``weighted_ms2``). :meth:`from_pandas` inverts it.
        """
        pd = require_pandas()
        nan = np.full(len(self.locations), np.nan)
        df = pd.DataFrame(
            {
                "location": list(self.locations),
                "rms_ms2": self.rms_ms2,
                "mtvv_ms2": self.mtvv_ms2,
                "vdv_ms175": self.vdv_ms175,
                "crest_factor": self.crest_factor,
                "a8_ms2": self.a8_ms2 if self.a8_ms2 is not None else nan,
                "vdv_exposure_ms175": self.vdv_exposure_ms175
                if self.vdv_exposure_ms175 is not None
                else nan,
            }
        )
        df.attrs.update(
            {
                "weighting": self.weighting,
                "method": self.method,
                "duration_s": self.duration_s,
                "exposure_duration_h": self.exposure_duration_h,
                "model_name": self.model_name,
                "params_label": self.params_label,
                "record_source": self.record_source,
            }
        )
        return df

    def to_xarray(self) -> Any:
        """The values of :meth:`to_pandas` over ``location`` and the weighted histories
        ``weighted_acceleration`` over ``time`` and ``location`` (when kept)."""
        return exposure_dataset(self)

    @classmethod
    def from_pandas(cls, df: Any) -> ExposureResult:
        """Rebuild the exposure values from :meth:`to_pandas` output (no time histories)."""
        a = df.attrs
        has_daily = a.get("exposure_duration_h") is not None
        return cls(
            weighting=str(a.get("weighting", "")),
            method=str(a.get("method", "")),
            locations=tuple(df["location"]),
            rms_ms2=df["rms_ms2"].to_numpy(),
            mtvv_ms2=df["mtvv_ms2"].to_numpy(),
            vdv_ms175=df["vdv_ms175"].to_numpy(),
            crest_factor=df["crest_factor"].to_numpy(),
            duration_s=float(a.get("duration_s", np.nan)),
            exposure_duration_h=a.get("exposure_duration_h"),
            a8_ms2=df["a8_ms2"].to_numpy() if has_daily else None,
            vdv_exposure_ms175=df["vdv_exposure_ms175"].to_numpy() if has_daily else None,
            time_s=np.zeros(0),
            weighted_ms2=np.zeros((0, len(df))),
            model_name=str(a.get("model_name", "")),
            params_label=str(a.get("params_label", "")),
            record_source=str(a.get("record_source", "")),
        )

    def plot(self, ax: Any = None, *, label: str = "", compare: Any = None, **style: Any) -> Any:
        """Bar chart of a_w and MTVV per location (title: model, set and record).

        The same keywords work with and without ``ax``: ``label`` prefixes the bar labels
        (and follows the model's name in the title), ``style`` (``color``, ``alpha``,
        ``hatch``...) goes to the bars. With ``compare`` (other ``ExposureResult`` objects, a
        list or a mapping name -> result, same locations and weighting): the sets side by
        side instead, a_w and MTVV per location on one shared y-scale, one bar per set
        (:func:`biodyn.plots.vibration.plot_exposure_compare`; with ``ax``, a_w on it); this
        result is named by its ``params_label``. Returns a :class:`~biodyn.plots.handle.Plot`.
        """
        import matplotlib.pyplot as plt

        from biodyn.plots.handle import as_plot

        prefix = f"{label} " if label else ""
        if compare is not None:
            from biodyn.plots.vibration import plot_exposure_compare

            fig = plot_exposure_compare(self._named_sets(compare), ax=ax, prefix=prefix, **style)
            return as_plot(fig if ax is None else ax)
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
        x = np.arange(len(self.locations))
        ax.bar(x - 0.2, self.rms_ms2, 0.4, **{"label": f"{prefix}$a_w$ (r.m.s.)", **style})
        ax.bar(x + 0.2, self.mtvv_ms2, 0.4, **{"label": f"{prefix}MTVV (1 s)", **style})
        ax.set_xticks(x, self.locations)
        ax.set_ylabel(f"{self.weighting}-weighted acceleration (m/s$^2$)")
        rec = Path(self.record_source.split(":")[0]).name if self.record_source else "record"
        synthetic = " (SYNTHETIC record)" if "synthetic" in self.record_source.lower() else ""
        head = f"{self.model_name} {label or self.params_label}".strip()
        ax.set_title(f"{head}: exposure to {rec}{synthetic}", fontsize=9)
        ax.legend(fontsize=8)
        return as_plot(ax)

    def _named_sets(self, compare: Any) -> list[tuple[str, ExposureResult]]:
        """``(name, result)`` of this result and of ``compare`` (see :meth:`plot`)."""
        if isinstance(compare, ExposureResult):
            compare = [compare]
        extra = compare.items() if isinstance(compare, dict) else [(None, r) for r in compare]
        out: list[tuple[str, ExposureResult]] = [(self.params_label or "model", self)]
        for name, r in extra:
            if not isinstance(r, ExposureResult):
                raise BiodynError(f"compare takes ExposureResult objects; got {type(r).__name__}")
            out.append((str(name) if name is not None else r.params_label or f"set {len(out)}", r))
        return out


@api_checks(one_set=("params",))
def exposure(
    model: Model,
    record: AccelerationRecord | ArrayLike,
    params: ArrayLike | str | None = None,
    *,
    weighting: str = "Wk",
    method: Literal["auto", "filter", "fft"] = "fft",
    duration_h: float | None = None,
    fs_hz: float | None = None,
    tau_s: float = 1.0,
    params_label: str | None = None,
) -> ExposureResult:
    """Weighted r.m.s., MTVV, VDV (and A(8)) at the plate and each location of a model.

    Parameters
    ----------
    model : Model
        fas7, or fas7 on a layer (:func:`biodyn.model.add_layer`).
    record : AccelerationRecord or array_like
        Plate acceleration (m/s^2); an array needs ``fs_hz``.
    params : array_like, str or None
        One parameter vector, set name or None (default set).
    weighting : str
        ``"Wk"`` (ISO 2631-1 vertical, the standing default), ``"Wh"`` (ISO 5349-1), any of
        :data:`biodyn.vibration.weighting.WEIGHTINGS`, or ``"none"``.
    method : {"fft", "filter", "auto"}
        ``"fft"`` (default): the exact analog weighting applied in the frequency domain;
        ``"filter"``: the causal bilinear IIR filter of a vibration meter.
    duration_h : float, optional
        Daily exposure duration for A(8) and the exposure VDV.
    fs_hz : float, optional
        Sample rate of an array ``record``.
    tau_s : float
        Running r.m.s. integration time (1 s as ISO 2631-1 recommends for MTVV).
    params_label : str, optional
        Label of the parameter set in the result (default: the set name or "custom").

    Returns
    -------
    ExposureResult
    """
    rec = _as_record(record, fs_hz)
    if str(weighting).lower() not in ("none", "unweighted"):
        weighting = get_weighting(weighting).name
    else:
        weighting = "none"
    resp = foot_acceleration(model, rec, params)
    aw, used = weight_signal(resp.acceleration_ms2.T, rec.fs_hz, weighting, method=method)
    aw = aw.T
    with np.errstate(invalid="ignore", over="ignore"):  # non-finite values refused below
        r = rms(aw)
        run = running_rms(aw, rec.fs_hz, tau_s=tau_s)
        v = vdv(aw, rec.fs_hz)
        cf = crest_factor(aw)
    bad = [k for k, x in (("rms_ms2", r), ("mtvv_ms2", run), ("vdv_ms175", v), ("crest", cf))
           if not np.all(np.isfinite(x))]  # fmt: skip
    if bad:
        raise DataFileError(
            f"the exposure values ({', '.join(bad)}) are not finite: the record reaches "
            f"{np.abs(rec.acceleration_ms2).max():.3g} m/s^2, beyond what double precision can "
            "square; check the unit of the acceleration (m/s^2) and the channel"
        )
    a8 = vexp = None
    if duration_h is not None:
        a8 = daily_exposure(r, duration_h)
        vexp = v * (duration_h * 3600.0 / rec.duration_s) ** 0.25
    if params_label is None:
        if isinstance(params, str):
            params_label = params
        elif params is None:
            params_label = model.default_set or ""
        else:
            params_label = "custom"
    return ExposureResult(
        weighting=weighting,
        method=used,
        locations=resp.locations,
        rms_ms2=r,
        mtvv_ms2=run.max(axis=0),
        vdv_ms175=v,
        crest_factor=cf,
        duration_s=rec.duration_s,
        exposure_duration_h=duration_h,
        a8_ms2=a8,
        vdv_exposure_ms175=vexp,
        time_s=rec.time_s,
        weighted_ms2=aw,
        model_name=model.name,
        params_label=params_label,
        record_source=rec.source,
    )
