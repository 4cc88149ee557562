"""The heel-strike impact modelled beside walk7: a half-sine pulse per heel strike (issue 21).

On 1-2 kHz overground records the vertical ground force rises through an impact peak in the
first 20-40 ms after heel strike (the heel pad and the shank decelerating), which walk7's
switched leg spring and damper do not produce with admissible forces: more harmonics leave the
heel-strike residual almost where it was (docs/motive_forces.md, "Impacts"). With
``impact_pulse=True`` (``--impact-pulse``) the measured ground force is modelled as walk7's
plus a **separate impact term**, a half-sine pulse starting at each measured heel strike,

    T_k(tau) = T_model,k(tau) + A_k sin(pi (tau - tau_k) / d)   for tau_k <= tau < tau_k + d

(``tau_k``: the heel strike of the foot whose force ``T_k`` is; 0 for T1, the left heel
strike for a measured T2; zero outside the pulse). The pulse is a nuisance term of the
regression, not a motive force: it does not act on the model's bodies, it takes the impact
out of the data the motive forces must explain. Its amplitudes ``A_k`` (N) are fitted by least
squares together with the forces and are not penalized (the Tikhonov problem is solved on the
complement of the pulse columns, which is the joint minimum); a negative amplitude is not an
impact, so such a duration is not used. **Criterion**: among the fit without a pulse and the
joint fits with each duration ``d`` of :data:`IMPACT_DURATIONS_S` (a stated grid, 10-80 ms,
the span of walking impact transients), the one whose residual sum of squares over the
measured samples is smallest (the regularization weight is chosen anew for each, so a pulse
does not always lower it; then the stride has no pulse).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "IMPACT_DURATIONS_S",
    "PulseRows",
    "impact_columns",
    "impact_summary",
    "solve_with_impact",
]

#: The pulse durations tried (s).
IMPACT_DURATIONS_S = (0.01, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05, 0.06, 0.08)


def impact_columns(
    tau: NDArray[np.float64],
    outputs: NDArray[np.intp],
    duration: float,
    strikes: Sequence[float],
    period: float,
) -> NDArray[np.float64]:
    """Unit half-sine pulses (n, n_feet): column k is ``sin(pi s / d)``, ``s = (tau -
    strikes[k]) mod period``, on the rows of output k with ``s < d``, zero elsewhere."""
    tau = np.asarray(tau, dtype=float)
    out = np.zeros((tau.size, len(strikes)))
    for k, t0 in enumerate(strikes):
        s = np.mod(tau - t0, period)
        on = (np.asarray(outputs) == k) & (s < duration)
        out[on, k] = np.sin(np.pi * s[on] / duration)
    return out


@dataclass(frozen=True)
class PulseRows:
    """The pulse columns of a fit's rows: the measured samples (``tau``, ``outputs``), then
    the weighted contact anchors (right foot), and separately the prediction instants."""

    tau: NDArray[np.float64]
    outputs: NDArray[np.intp]
    anchor_tau: NDArray[np.float64]
    anchor_weight: float
    extra_tau: NDArray[np.float64]
    strikes: tuple[float, ...]
    period: float

    def _right(self, t: NDArray[np.float64], d: float) -> NDArray[np.float64]:
        return impact_columns(t, np.zeros(t.size, np.intp), d, self.strikes, self.period)

    def __call__(self, d: float) -> NDArray[np.float64]:
        """Columns (n_data + n_anchors, n_feet) for duration ``d``."""
        c = impact_columns(self.tau, self.outputs, d, self.strikes, self.period)
        return np.vstack([c, self.anchor_weight * self._right(self.anchor_tau, d)])

    def added(self, impact: dict[str, Any] | None) -> NDArray[np.float64]:
        """The fitted pulse at the samples, then at the prediction instants (N; zeros
        without a pulse)."""
        n = self.tau.size + self.extra_tau.size
        if impact is None:
            return np.zeros(n)
        d = impact["duration_s"]
        amp = [impact["amplitude_n"].get(f"T{k + 1}", 0.0) for k in range(len(self.strikes))]
        c = impact_columns(self.tau, self.outputs, d, self.strikes, self.period)
        return np.concatenate([c @ amp, self._right(self.extra_tau, d) @ amp])


def solve_with_impact(
    x: NDArray[np.float64],
    target: NDArray[np.float64],
    columns: Callable[[float], NDArray[np.float64]],
    n_data: int,
    solve: Callable[[NDArray[np.float64], NDArray[np.float64]], Any],
) -> tuple[Any, dict[str, Any] | None]:
    """The joint fit of the forces and an impact pulse (module docstring).

    ``columns(d)`` gives the pulse columns (n_rows, n_feet) of the regression rows for a
    duration ``d`` (the first ``n_data`` rows are measured samples, the rest pseudo-samples);
    ``solve(x, y)`` is the regularized solve. Returns the solution and the pulse
    (``duration_s``, ``amplitude_n``: ``{"T1": ..., "T2": ...}`` for the feet with samples in
    the pulse), or ``(solve(x, target), None)`` when no pulse lowers the residual.
    """
    sol0 = solve(x, target)
    best: tuple[float, Any, dict[str, Any] | None] = (
        float(np.sum((target - x @ sol0.theta)[:n_data] ** 2)),
        sol0,
        None,
    )
    for d in IMPACT_DURATIONS_S:
        c = columns(d)
        used = np.nonzero(np.any(c != 0.0, axis=0))[0]
        c = c[:, used]
        if used.size == 0:
            continue
        q, _ = np.linalg.qr(c)
        sol = solve(x - q @ (q.T @ x), target - q @ (q.T @ target))
        r = target - x @ sol.theta
        amp = np.linalg.lstsq(c, r, rcond=None)[0]
        if np.any(amp <= 0.0):
            continue
        rss = float(np.sum((r - c @ amp)[:n_data] ** 2))
        if rss < best[0]:
            names = [f"T{k + 1}" for k in used]
            best = (
                rss,
                sol,
                {"duration_s": d, "amplitude_n": dict(zip(names, map(float, amp), strict=True))},
            )
    return best[1], best[2]


def impact_summary(fits: Sequence[Any]) -> dict[str, Any]:
    """JSON ``impact_pulse``: per stride the fitted pulse (None without ``impact_pulse``)."""
    if not any(f.options.get("impact_pulse") for f in fits):
        return {"impact_pulse": None}
    got = [(f.options["impact"], float(f.body_weight_n)) for f in fits if f.options.get("impact")]
    t1 = [(p["amplitude_n"].get("T1"), w) for p, w in got]
    return {
        "impact_pulse": {
            "model": "half-sine pulse per heel strike added to the model's ground force (a "
            "nuisance term: it does not act on the bodies); docs/motive_forces.md",
            "n_strides": len(fits),
            "n_strides_with_pulse": len(got),
            "duration_s": [p["duration_s"] for p, _ in got],
            "amplitude_t1_n": [a for a, _ in t1],
            "amplitude_t1_bw": [None if a is None else a / w for a, w in t1],
            "amplitude_t2_n": [p["amplitude_n"].get("T2") for p, _ in got],
            "durations_tried_s": list(IMPACT_DURATIONS_S),
        }
    }
