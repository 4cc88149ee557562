"""The identification part of ``biodyn demo``: a fit to the shipped SYNTHETIC curves and a
Monte Carlo about the fitted values (about 10 s on a 2-core machine)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from biodyn.fitting.identification import fit
from biodyn.io.curves import read_curves
from biodyn.models import fas7
from biodyn.uncertainty.montecarlo import monte_carlo

__all__ = ["fit_demo"]


def fit_demo(out: Path) -> list[str]:
    """Fit fas7 (weights beta) to ``fas7_synthetic_beta.csv``, then 100 Monte Carlo draws.

    Writes ``fas7_fit_beta.png`` (Figure 3), ``fas7_montecarlo_fit.png`` (Figure 5) and
    ``fas7_cov_sd_over_mean_fit.png`` (Figure 6) to ``out``; returns summary lines.
    """
    from biodyn.plots import save_figure
    from biodyn.plots.fitting import plot_cov, plot_fit, plot_monte_carlo

    model = fas7()
    path = Path(str(resources.files("biodyn.data").joinpath("fas7_synthetic_beta.csv")))
    curves = read_curves(path, model.output_names)
    result = fit(model, curves, "beta", seed=0)
    mc = monte_carlo(model, result.parameters, n=100, sd=0.2, seed=0, label="fit")
    save_figure(plot_fit(result, model, curves), out / "fas7_fit_beta.png")
    save_figure(plot_monte_carlo(mc, curves), out / "fas7_montecarlo_fit.png")
    save_figure(plot_cov(mc), out / "fas7_cov_sd_over_mean_fit.png")
    und = [n for n, d in zip(result.free, result.determined, strict=True) if not d]
    tab = mc.cov["sd_over_mean"]
    m_mod, s_mod = tab.overall("modulus")
    return [
        f"fas7 fit to SYNTHETIC curves ({path.name}, weights beta, start {result.start_label}): "
        f"eq 3 = {result.objective:.4f}, mean modulus error {result.errors.t_modulus_mean:.4f}, "
        f"{result.generations} generations in {result.elapsed_s:.1f} s; undetermined: "
        + (", ".join(und) if und else "none"),
        f"Monte Carlo about the fit (100 draws, SD 20 %): COV of |T| (SD/mean) "
        f"{100 * m_mod:.0f} +/- {100 * s_mod:.0f} % over locations and 20-100 Hz",
    ]
