"""Streaming exposure: a record of any length, chunk by chunk, in bounded memory.

:func:`exposure_stream` computes what :func:`biodyn.vibration.exposure.exposure` computes with
``method="filter"`` (the causal weighting of a vibration meter) without ever holding the record:
every stage keeps its state from one chunk to the next, so the result is the whole-record result to
rounding wherever the chunk boundaries fall (tested):

1. the 4x band-limited interpolation of :func:`biodyn.vibration.exposure.foot_acceleration` is the
   polyphase form of ``scipy.signal.resample_poly`` (same Kaiser FIR, one compiled FIR per phase,
   its state carried; the filter's delay is absorbed at the start and flushed with zeros at the end,
   as ``resample_poly`` pads);
2. the exact first-order-hold recurrence runs in the eigenbasis of the discrete system, one
   compiled first-order recursion per complex-conjugate pair of modes (``scipy.signal.lfilter`` with
   its state ``zi``), the outputs formed only at the record's own samples;
3. the weighting's second-order sections run with their state (``scipy.signal.sosfilt`` ``zi``);
4. the metrics accumulate: sums of ``a_w^2`` and ``a_w^4``, the peak, and the running r.m.s. over
   the last ``tau`` seconds from a carried tail of squared samples (MTVV).

Memory is a few chunks of (samples x locations), whatever the record's length. The FFT weighting
(``method="fft"``) treats the record as one period and cannot stream: it stays whole-record.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn._validation import location_names
from biodyn.errors import BiodynError, DataFileError
from biodyn.model import Model
from biodyn.model.base_excited import relative_system as _relative_system
from biodyn.vibration.exposure import ExposureResult
from biodyn.vibration.weighting import check_tolerances, digital_filter, get_weighting

__all__ = [
    "MetricsAccumulator",
    "exposure_stream",
    "foot_acceleration_stream",
    "require_tolerances",
    "vdv_draws",
]

FloatArray = NDArray[np.float64]


def _phases(up: int) -> tuple[list[FloatArray], int]:
    """Polyphase taps of ``scipy.signal.resample_poly(x, up, 1)`` and its delay in fine samples.

    ``resample_poly`` convolves the zero-stuffed input with a Kaiser FIR (one sample of zero
    pre-padding) and drops the first ``10 up + 1`` outputs; fine sample ``up m + r`` of the full
    convolution is phase ``r``'s FIR (taps ``h[r::up]``) at input sample ``m``.
    """
    if up == 1:
        return [np.ones(1)], 0
    import scipy.signal

    half_len = 10 * up
    h = scipy.signal.firwin(2 * half_len + 1, 1.0 / up, window=("kaiser", 5.0)) * up
    hp = np.concatenate([[0.0], h])
    return [hp[r::up] for r in range(up)], half_len + 1


class _SystemStream:
    """The oversampled first-order-hold recurrence, evaluated at the record's own samples.

    With ``u`` the interpolated input (fine samples ``up k + j``) and ``Z`` the modal states, the
    fine recursion ``Z <- lam Z + g u`` over one record interval is
    ``Z_{k+1} = lam^up Z_k + g sum_j lam^(up-1-j) u_{up k + j}``: one compiled first-order
    recursion per mode at the record's rate (conjugate pairs once), the fine input formed from the
    polyphase FIR outputs. Equal to the fine-rate recurrence to rounding (tested).
    """

    def __init__(self, ad: FloatArray, bd: FloatArray, cd: FloatArray, dd: FloatArray, up: int):
        self.up, self.dd = up, dd
        self.taps, skip = _phases(up)
        self.fir_zi = [np.zeros(t.size - 1) for t in self.taps]
        # fine sample up k + j of the input is phase src[j] at record sample k + off[j]
        self.src = [(j + skip) % up for j in range(up)]
        self.off = np.array([(j + skip) // up for j in range(up)])
        self.lookahead = int(self.off.max())
        self.pbuf = np.zeros((0, up))  # phase outputs from record sample k_next on
        self.k_next = 0
        lam, vec = np.linalg.eig(ad)
        self.modal = bool(np.linalg.cond(vec) < 1e8)
        if not self.modal:  # ill-conditioned eigenbasis: the plain recurrence
            self.ad, self.bd, self.cd = ad, bd, cd
            self.x = np.zeros(ad.shape[0])
            return
        g = np.linalg.solve(vec, bd.astype(complex))
        rows = cd @ vec
        keep = [i for i in range(lam.size) if lam[i].imag >= 0]  # one of each conjugate pair
        weight = np.array([2.0 if lam[i].imag > 0 else 1.0 for i in keep])
        lam, g = lam[keep], g[keep]
        self.rows = (rows[:, keep] * weight).T  # (n_keep, n_out)
        self.w = g[None, :] * lam[None, :] ** (up - 1 - np.arange(up))[:, None]  # (up, n_keep)
        self.lam_up = lam**up
        self.zi = [np.zeros(1, complex) for _ in keep]

    def push(self, x: FloatArray) -> FloatArray:
        """Feed record samples; returns the outputs at every record sample now determined."""
        return self.respond(self.fine_input(x))

    def fine_input(self, x: FloatArray) -> FloatArray:
        """Feed record samples; returns ``d (n_k, up)``, the interpolated input of every record
        interval now determined (``d[:, j]``: fine sample ``up k + j``). It depends on the record
        alone, so many parameter sets share it (:func:`vdv_draws`)."""
        import scipy.signal

        p = np.empty((x.size, self.up))
        for r, b in enumerate(self.taps):
            p[:, r], self.fir_zi[r] = scipy.signal.lfilter(b, [1.0], x, zi=self.fir_zi[r])
        self.pbuf = np.concatenate([self.pbuf, p]) if self.pbuf.size else p
        n_k = max(self.pbuf.shape[0] - self.lookahead, 0)
        d = np.empty((n_k, self.up))  # d[:, j]: fine input up k + j
        for j in range(self.up):
            d[:, j] = self.pbuf[self.off[j] : self.off[j] + n_k, self.src[j]]
        self.pbuf = self.pbuf[n_k:]
        self.k_next += n_k
        return d

    def respond(self, d: FloatArray) -> FloatArray:
        """The outputs at the record samples of ``d`` (from :meth:`fine_input`), the modal
        states carried."""
        import scipy.signal

        n_k = d.shape[0]
        if n_k == 0:
            return np.zeros((0, self.dd.size))
        if not self.modal:
            u = d.reshape(-1)
            states = np.empty((n_k, self.x.size))
            xs = self.x
            for i in range(u.size):
                if i % self.up == 0:
                    states[i // self.up] = xs
                xs = self.ad @ xs + self.bd * u[i]
            self.x = xs
            return states @ self.cd.T + d[:, :1] * self.dd
        # real products (a complex product of these thin matrices is several times slower)
        v = np.empty((n_k, self.lam_up.size), complex)
        v.real, v.imag = d @ self.w.real, d @ self.w.imag
        zr = np.empty(v.shape)
        zi = np.empty(v.shape)
        for i in range(v.shape[1]):
            z, self.zi[i] = scipy.signal.lfilter(
                [0.0, 1.0], [1.0, -self.lam_up[i]], v[:, i], zi=self.zi[i]
            )
            zr[:, i], zi[:, i] = z.real, z.imag
        return zr @ self.rows.real - zi @ self.rows.imag + d[:, :1] * self.dd


@dataclass
class MetricsAccumulator:
    """a_w, MTVV, VDV and crest factor of weighted signals fed chunk by chunk.

    ``n_win`` is the running r.m.s. window in samples (``round(tau fs)``); the sums follow
    ISO 2631-1:1997 6.1, 6.3.1 (linear integration) and 6.3.2 as
    :func:`biodyn.vibration.exposure.rms`, ``running_rms`` and ``vdv`` evaluate them whole.
    """

    n_cols: int
    n_win: int
    n: int = 0
    sum2: FloatArray = field(default_factory=lambda: np.zeros(0))
    sum4: FloatArray = field(default_factory=lambda: np.zeros(0))
    peak: FloatArray = field(default_factory=lambda: np.zeros(0))
    mtvv_ms: FloatArray = field(default_factory=lambda: np.zeros(0))
    tail: FloatArray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        z = np.zeros(self.n_cols)
        self.sum2, self.sum4, self.peak, self.mtvv_ms = z.copy(), z.copy(), z.copy(), z - 1.0
        self.tail = np.zeros((0, self.n_cols))

    def push(self, aw: FloatArray) -> None:
        """Add weighted samples, shape ``(m, n_cols)``."""
        with np.errstate(over="ignore", invalid="ignore"):  # refused in values()
            self._push(aw)

    def _push(self, aw: FloatArray) -> None:
        sq = aw * aw
        self.sum2 += sq.sum(axis=0)
        self.sum4 += np.einsum("ij,ij->j", sq, sq)
        if aw.size:
            # |a_w| itself, not the root of its square: 1e200 is named as such, not as inf
            self.peak = np.maximum(self.peak, np.abs(aw).max(axis=0))
        ext = np.concatenate([self.tail, sq])
        if ext.shape[0] >= self.n_win:
            c = np.concatenate([np.zeros((1, self.n_cols)), np.cumsum(ext, axis=0)])
            ms = (c[self.n_win :] - c[: -self.n_win]) / self.n_win
            self.mtvv_ms = np.maximum(self.mtvv_ms, ms.max(axis=0))
        self.tail = ext[-(self.n_win - 1) :] if self.n_win > 1 else ext[:0]
        self.n += aw.shape[0]

    def values(self, fs_hz: float) -> dict[str, FloatArray]:
        """``rms_ms2``, ``mtvv_ms2``, ``vdv_ms175``, ``crest_factor`` of everything pushed."""
        if self.n < self.n_win:
            raise BiodynError(
                f"the record ({self.n / fs_hz:g} s) is shorter than the running r.m.s. window "
                f"({self.n_win / fs_hz:g} s); give a longer record"
            )
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            r = np.sqrt(self.sum2 / self.n)
            crest = np.where(r > 0, self.peak / r, 0.0)
            out = {
                "rms_ms2": r,
                "mtvv_ms2": np.sqrt(np.clip(self.mtvv_ms, 0.0, None)),
                "vdv_ms175": (self.sum4 / fs_hz) ** 0.25,
                "crest_factor": crest,
            }
        bad = [k for k, v in out.items() if not np.all(np.isfinite(v))]
        if bad:
            raise DataFileError(
                f"the exposure values ({', '.join(bad)}) are not finite: the record reaches "
                f"{float(self.peak.max()):.3g} m/s^2 weighted, beyond what double precision can "
                "square; check the unit of the acceleration (m/s^2) and the channel"
            )
        return out


def _discrete(
    model: Model, params: ArrayLike | str | None, names: tuple[str, ...], fs_hz: float, up: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    import scipy.signal

    if len(model.base_names) != 1 or not model.outputs:
        raise BiodynError(
            f"model {model.name} is not a base-excited model with measurement points; exposure "
            "needs one vibrating plate and outputs, as fas7"
        )
    for nm in names:
        model.output(nm)
    p = model._as_params(params)
    if p.ndim != 1:
        raise BiodynError("exposure_stream takes one parameter set; loop over a batch")
    a_mat, b, c, d = _relative_system(model, p, names)
    ad, bd, cd, dd, _ = scipy.signal.cont2discrete((a_mat, b, c, d), 1.0 / (fs_hz * up), "foh")
    return ad, bd[:, 0], cd, dd[:, 0]


def foot_acceleration_stream(
    model: Model,
    chunks: Iterable[ArrayLike],
    fs_hz: float,
    params: ArrayLike | str | None = None,
    *,
    locations: tuple[str, ...] | None = None,
    oversample: int = 4,
) -> Iterable[FloatArray]:
    """Chunks of ``(m, 1 + n_locations)`` accelerations (plate first), as foot_acceleration.

    The model's response lags the input by the interpolation filter's half length, so each output
    chunk covers the samples known so far; after the last input chunk the rest is flushed. The
    concatenated chunks equal :func:`biodyn.vibration.exposure.foot_acceleration` to rounding.
    """
    if not (isinstance(oversample, int | np.integer) and oversample >= 1):
        raise BiodynError(f"oversample must be a positive integer; got {oversample!r}")
    up = int(oversample)
    names = location_names(locations, model.output_names)
    sys = _SystemStream(*_discrete(model, params, names, fs_hz, up), up)
    plate: list[FloatArray] = []  # record samples waiting for their response
    n_in = 0
    for chunk in chunks:
        x = np.asarray(chunk, dtype=float).reshape(-1)
        if not np.all(np.isfinite(x)):
            raise DataFileError("the acceleration contains NaN or infinite values")
        if x.size == 0:  # a piece of no samples (scipy's filters refuse an empty input)
            continue
        n_in += x.size
        plate.append(x)
        y = sys.push(x)
        if y.shape[0]:
            yield _with_plate(y, plate, up)
    if n_in and sys.lookahead:  # resample_poly pads the end with zeros
        y = sys.push(np.zeros(sys.lookahead))
        yield _with_plate(y, plate, up)


def _with_plate(y: FloatArray, plate: list[FloatArray], up: int) -> FloatArray:
    m = y.shape[0]
    buf = np.concatenate(plate) if len(plate) > 1 else plate[0]
    plate[:] = [buf[m:]]
    if up > 1:
        y[:, 0] = buf[:m]  # the plate column is the record itself, as foot_acceleration
    return y


def require_tolerances(name: str, fs_hz: float) -> None:
    """Refuse a sample rate at which the weighting filter misses ISO 8041-1's tolerances."""
    if name not in ("Wb", "Wc", "Wd", "We", "Wf", "Wh", "Wj", "Wk", "Wm"):
        return
    digital_filter(name, fs_hz)  # the corner rule first (its message names the corner)
    chk = check_tolerances(name, fs_hz)
    if not chk["passes"]:
        raise BiodynError(
            f"{chk['reason']}; the causal filter cannot weight this record as an ISO 8041-1 "
            "instrument must: resample to a higher rate, or use the exact weighting (--method fft)"
        )


def exposure_stream(
    model: Model,
    chunks: Iterable[ArrayLike],
    fs_hz: float,
    params: ArrayLike | str | None = None,
    *,
    weighting: str = "Wk",
    duration_h: float | None = None,
    tau_s: float = 1.0,
    params_label: str | None = None,
    source: str = "",
    oversample: int = 4,
) -> ExposureResult:
    """Exposure values of a record fed chunk by chunk (the causal ``"filter"`` weighting).

    Parameters
    ----------
    model, params, weighting, duration_h, tau_s, params_label
        As :func:`biodyn.vibration.exposure.exposure`.
    chunks : iterable of array_like
        Consecutive pieces of the plate acceleration (m/s^2), any lengths.
    fs_hz : float
        Sample rate.
    source : str
        The record's description.

    Returns
    -------
    ExposureResult
        ``method="filter"``; no time histories (``weighted_ms2`` is empty).
    """
    import scipy.signal

    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise BiodynError(f"sample rate must be a positive number; got {fs_hz!r}")
    names = model.output_names
    n_win = round(tau_s * fs_hz)
    if n_win < 1:
        raise BiodynError(f"running r.m.s. window of {tau_s:g} s is shorter than one sample")
    none = str(weighting).lower() in ("none", "unweighted")
    wname = "none" if none else get_weighting(weighting).name
    if not none:
        require_tolerances(wname, fs_hz)
    sos = None if none else digital_filter(wname, fs_hz)
    zi = None if sos is None else np.zeros((sos.shape[0], 2, 1 + len(names)))
    acc = MetricsAccumulator(1 + len(names), n_win)
    for y in foot_acceleration_stream(model, chunks, fs_hz, params, oversample=oversample):
        if sos is not None:
            y, zi = scipy.signal.sosfilt(sos, y, axis=0, zi=zi)
        acc.push(y)
    v = acc.values(fs_hz)
    duration_s = acc.n / fs_hz
    a8 = vexp = None
    if duration_h is not None:
        if not (np.isfinite(duration_h) and duration_h > 0):
            raise BiodynError(
                f"exposure duration must be a positive number of hours; got {duration_h!r}"
            )
        a8 = v["rms_ms2"] * np.sqrt(duration_h / 8.0)
        vexp = v["vdv_ms175"] * (duration_h * 3600.0 / duration_s) ** 0.25
    if params_label is None:
        params_label = (
            params
            if isinstance(params, str)
            else (model.default_set or "" if params is None else "custom")
        )
    return ExposureResult(
        weighting=wname,
        method="none" if none else "filter",
        locations=("plate", *names),
        rms_ms2=v["rms_ms2"],
        mtvv_ms2=v["mtvv_ms2"],
        vdv_ms175=v["vdv_ms175"],
        crest_factor=v["crest_factor"],
        duration_s=duration_s,
        exposure_duration_h=duration_h,
        a8_ms2=a8,
        vdv_exposure_ms175=vexp,
        time_s=np.zeros(0),
        weighted_ms2=np.zeros((0, 1 + len(names))),
        model_name=model.name,
        params_label=params_label,
        record_source=source,
    )


def vdv_draws(
    model: Model,
    chunks: Iterable[ArrayLike],
    fs_hz: float,
    draws: ArrayLike,
    *,
    weighting: str = "Wk",
    oversample: int = 4,
) -> FloatArray:
    """VDV of the record at every location for many parameter sets, the record read once.

    The same causal route as :func:`exposure_stream` (``VDV = (sum a_w^4 / fs)^(1/4)``, equal to
    it per set to rounding, tested), batched over the sets: the record's interpolation, the
    weighting filter's design and its tolerance check are done once and shared; per chunk and
    set only the modal recursion, the outputs and the weighting's sections run (compiled, over
    the whole chunk), each set's states carried. Memory: a chunk and the sets' states.

    Parameters
    ----------
    model : Model
    chunks : iterable of array_like
        Consecutive pieces of the plate acceleration (m/s^2).
    fs_hz : float
    draws : array_like, shape (n_sets, n_params)
    weighting : str
        As :func:`exposure_stream` (``"none"``: unweighted).

    Returns
    -------
    ndarray, shape (n_sets, n_locations)
        VDV of the record (m/s^1.75) at each of ``model.output_names`` (the plate left out).
    """
    import scipy.signal

    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise BiodynError(f"sample rate must be a positive number; got {fs_hz!r}")
    if not (isinstance(oversample, int | np.integer) and oversample >= 1):
        raise BiodynError(f"oversample must be a positive integer; got {oversample!r}")
    sets = np.asarray(draws, dtype=float)
    if sets.ndim != 2 or sets.shape[0] < 1:
        raise BiodynError(f"draws must be an array (n_sets, n_params); got shape {sets.shape}")
    up, names = int(oversample), model.output_names
    none = str(weighting).lower() in ("none", "unweighted")
    sos = None
    if not none:
        wname = get_weighting(weighting).name
        require_tolerances(wname, fs_hz)
        sos = digital_filter(wname, fs_hz)
    systems = [_SystemStream(*_discrete(model, p, names, fs_hz, up), up) for p in sets]
    shared = systems[0]  # its interpolation feeds every set
    n_out = 1 + len(names)
    zis = [None if sos is None else np.zeros((sos.shape[0], 2, n_out)) for _ in systems]
    sum4 = np.zeros((len(systems), n_out))
    kernel = _KernelBatch.of(systems, sos, n_out)
    n_in = 0

    def feed(x: FloatArray) -> None:
        d = shared.fine_input(x)
        if d.shape[0] == 0:
            return
        if kernel is not None:
            kernel.run(d, sum4)
            return
        for i, sy in enumerate(systems):
            y = sy.respond(d)
            if sos is not None:
                y, zis[i] = scipy.signal.sosfilt(sos, y, axis=0, zi=zis[i])
            sq = y * y
            sum4[i] += np.einsum("ij,ij->j", sq, sq)

    with np.errstate(over="ignore", invalid="ignore"):
        for chunk in chunks:
            x = np.asarray(chunk, dtype=float).reshape(-1)
            if not np.all(np.isfinite(x)):
                raise DataFileError("the acceleration contains NaN or infinite values")
            if x.size == 0:  # a piece of no samples (scipy's filters refuse an empty input)
                continue
            n_in += x.size
            feed(x)
        if n_in and shared.lookahead:  # resample_poly pads the end with zeros
            feed(np.zeros(shared.lookahead))
        out = (sum4[:, 1:] / fs_hz) ** 0.25
    if n_in == 0:
        raise BiodynError("the record is empty")
    if not np.all(np.isfinite(out)):
        raise DataFileError(
            "the VDV is not finite: the record is beyond what double precision can raise to "
            "the fourth power; check the unit of the acceleration (m/s^2) and the channel"
        )
    return out


class _KernelBatch:
    """The sets' modal systems as the arrays of the compiled kernel (sets last, modes padded
    with zeros)."""

    def __init__(self, fn: Any, systems: list[_SystemStream], sos: FloatArray | None, n_out: int):
        n_modes = max(sy.lam_up.size for sy in systems)
        n, up = len(systems), systems[0].up
        self.fn = fn
        w = np.zeros((n_modes, up, n), complex)
        mu = np.zeros((n_modes, n), complex)
        rows = np.zeros((n_modes, n_out, n), complex)
        for s, sy in enumerate(systems):
            m = sy.lam_up.size
            w[:m, :, s], mu[:m, s], rows[:m, :, s] = sy.w.T, sy.lam_up, sy.rows
        c = np.ascontiguousarray
        self.arrays = (c(w.real), c(w.imag), c(mu.real), c(mu.imag), c(rows.real), c(rows.imag),
                       c(np.array([sy.dd for sy in systems], dtype=float).T))  # fmt: skip
        self.sos = np.zeros((0, 6)) if sos is None else c(sos / sos[:, 3:4])
        self.zr, self.zi = np.zeros((n_modes, n)), np.zeros((n_modes, n))
        self.zs = np.zeros((self.sos.shape[0], 2, n_out, n))
        self.sum4 = np.zeros((n_out, n))

    @classmethod
    def of(
        cls, systems: list[_SystemStream], sos: FloatArray | None, n_out: int
    ) -> _KernelBatch | None:
        """The batch, or None when numba is not used or a set has no well-conditioned modes."""
        from biodyn.vibration.exposure_kernel import modal_vdv_kernel

        fn = modal_vdv_kernel()
        if fn is None or not all(sy.modal for sy in systems):
            return None
        return cls(fn, systems, sos, n_out)

    def run(self, d: FloatArray, sum4: FloatArray) -> None:
        """Advance every set over ``d``; ``sum4`` (n_sets, n_out) becomes the sums of ``y^4``."""
        self.fn(np.ascontiguousarray(d), *self.arrays, self.sos, self.zr, self.zi, self.zs,
                self.sum4)  # fmt: skip
        sum4[:] = self.sum4.T
