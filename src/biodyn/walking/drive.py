"""Run identified motive forces: drive walk7 with a fit's forces and get its ground force back.

:func:`forces_block` writes what a simulation needs to reproduce one
:class:`~biodyn.walking.motive.MotiveFit` as plain JSON values (the ``"forces"`` key of
``biodyn motive-forces --json``): the Fourier coefficients of the force on every mass, the
period, the gait schedule, the body mass the model was scaled to, the contact law, and the
fitted T1 at the fitted instants. :func:`run_forces` (``biodyn simulate walk7 --forces
FIT.json``) rebuilds the model and the schedule from it, simulates the periodic steady state
driven by those forces **and gravity** directly (no regression, no superposition of unit
responses) and returns the ground force with its largest difference from the fit's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biodyn.errors import BiodynError
from biodyn.walking.gait import GaitSchedule
from biodyn.walking.impact import impact_columns
from biodyn.walking.motive_forms import MASS_LABELS, harmonics
from biodyn.walking.simulation import SwitchedSystem, TimeResponse, periodic_response

__all__ = ["DrivenResponse", "forces_block", "load_forces", "run_forces"]


def forces_block(fit: Any) -> dict[str, Any]:
    """The forces of ``fit`` and what reproduces its ground force (plain JSON values)."""
    coef = fit.form.force_coefficients(fit.theta)  # (n_dof, 2N+1)
    right = fit.data.outputs == 0
    order = np.argsort(fit.data.tau[right], kind="stable")
    return {
        "form": fit.form.form,
        "period_s": float(fit.form.period),
        "n_harmonics": int(fit.form.n_harmonics),
        "coefficient_order": "a0, a1, b1, ..., aN, bN of F(tau) = a0 + sum an cos(2 pi n tau / T)"
        " + bn sin(2 pi n tau / T), tau = time since the right heel strike (N, upward positive)",
        "fourier_coefficients_n": {
            MASS_LABELS[j]: [float(v) for v in coef[j]] for j in range(coef.shape[0])
        },
        "schedule": {
            "boundaries_s": [float(b) for b in fit.schedule.boundaries],
            "supports": list(fit.schedule.supports),
        },
        "body_mass_kg": float(fit.body_mass_kg),
        "contact": str(fit.options.get("contact", "switched")),
        "max_step_s": fit.options.get("max_step", 0.002),
        "time_resolution_s": fit.options.get("time_resolution"),
        "fitted_ground_force": {
            "tau_s": [float(v) for v in fit.data.tau[right][order]],
            "T1_n": [float(v) for v in fit.fitted[right][order]],
        },
        # the heel-strike pulse beside the model (biodyn.walking.impact), added to T1
        "impact_pulse": fit.options.get("impact"),
    }


def load_forces(source: str | Path | dict[str, Any]) -> dict[str, Any]:
    """The forces block of a ``motive-forces --json`` file (its ``"forces"`` key) or a block."""
    if isinstance(source, dict):
        doc = source
    else:
        try:
            doc = json.loads(Path(source).read_text())
        except OSError as exc:
            raise BiodynError(f"--forces {source}: cannot read it ({exc.strerror})") from None
        except json.JSONDecodeError as exc:
            raise BiodynError(
                f"--forces {source}: not JSON ({exc.msg}, line {exc.lineno})"
            ) from None
    block = doc.get("forces", doc) if isinstance(doc, dict) else None
    need = ("fourier_coefficients_n", "period_s", "n_harmonics", "schedule", "body_mass_kg")
    missing = [k for k in need if not isinstance(block, dict) or k not in block]
    if missing:
        raise BiodynError(
            f"--forces {source if not isinstance(source, dict) else '<dict>'}: expected the JSON "
            f"of `biodyn motive-forces --json` (a 'forces' block); missing {', '.join(missing)}"
        )
    return block


@dataclass(frozen=True)
class DrivenResponse:
    """The model driven by identified forces.

    Attributes
    ----------
    response : TimeResponse
        Periodic steady state over one period on the output grid.
    tau_fit, ground_force_fit : ndarray
        The fitted instants (s since heel strike) and the simulated T1 there (N).
    fitted : ndarray
        The fit's own T1 at those instants (N, from the JSON).
    max_difference_n : float
        Largest |simulated - fitted| T1 over the fitted instants (N).
    """

    response: TimeResponse
    tau_fit: NDArray[np.float64]
    ground_force_fit: NDArray[np.float64]
    fitted: NDArray[np.float64]
    max_difference_n: float


def run_forces(
    source: str | Path | dict[str, Any],
    *,
    model: Any = None,
    params: Any = None,
    dt: float = 0.001,
    method: str = "exact",
    max_step: float | None = None,
) -> DrivenResponse:
    """Drive the model with a fit's motive forces (periodic steady state) and compare its T1.

    ``model``/``params`` default to walk7 with Table 1, scaled to the block's body mass as the
    fit was. ``method="rk4"`` (with a small ``max_step``) is an independent integrator.
    """
    from biodyn.models import walk7

    block = load_forces(source)
    mdl = walk7() if model is None else model
    mass = float(block["body_mass_kg"])
    system = SwitchedSystem.from_model(
        mdl, params, mass_scale=mass / float(mdl.static_mass(params))
    )
    per, nh = float(block["period_s"]), int(block["n_harmonics"])
    coef = np.zeros((system.n, 2 * nh + 1))
    for j, name in enumerate(MASS_LABELS[: system.n]):
        coef[j] = block["fourier_coefficients_n"].get(name, coef[j])
    sch = block["schedule"]
    schedule = GaitSchedule(np.asarray(sch["boundaries_s"], float), tuple(sch["supports"]), per)

    def forces(tn: NDArray[np.float64]) -> NDArray[np.float64]:
        return harmonics(tn - schedule.start, per, nh) @ coef.T

    step = block.get("max_step_s") if max_step is None else max_step
    contact = block.get("contact", "switched")
    fg = block.get("fitted_ground_force", {})
    tau_fit = np.asarray(fg.get("tau_s", []), dtype=float)
    res = block.get("time_resolution_s")
    tau_sim = np.round(tau_fit / res) * res if res else tau_fit
    kw: dict[str, Any] = {"max_step": step, "method": method, "contact": contact}
    t1 = np.empty(0)
    if tau_fit.size:  # a block without fitted instants has no ground force to compare
        t_u, inv = np.unique(tau_sim, return_inverse=True)
        at_fit = periodic_response(system, schedule, t_u + schedule.start, forces, **kw)
        t1 = at_fit.ground_forces[0][inv.reshape(-1), 0]
    imp = block.get("impact_pulse")
    if imp:  # a fit with --impact-pulse: its ground force holds the pulse beside the model
        pulse = impact_columns(
            tau_fit, np.zeros(tau_fit.size, np.intp), imp["duration_s"], [0.0], per
        )
        t1 = t1 + pulse[:, 0] * float(imp["amplitude_n"].get("T1", 0.0))
    grid = schedule.start + np.arange(0.0, per, dt)
    resp = periodic_response(system, schedule, grid, forces, peaks=True, **kw)
    fitted = np.asarray(fg.get("T1_n", []), dtype=float)
    diff = float(np.abs(t1 - fitted).max()) if fitted.size else float("nan")
    return DrivenResponse(resp, tau_fit, t1, fitted, diff)
