"""The report's absorbed-power section compares: two sets or more are overlaid on shared axes.

Before, each set had only its own stacked figure (issue 20: "each set gets its own figures").
The check captures the figures the section draws (``biodyn.report._figure``) and reads the
overlay's lines back: one line per element and set (plus each set's input power), the y data
equal to ``absorbed_power`` of that set computed on its own, the sets told apart by line style.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import biodyn
import biodyn.report
from biodyn.cli import main


def _figures(monkeypatch):
    drawn = []
    real = biodyn.report._figure

    def keep(fig, alt):
        drawn.append((alt, fig))
        return real(fig, alt)

    monkeypatch.setattr(biodyn.report, "_figure", keep)
    return drawn


def test_two_sets_are_overlaid_in_the_power_section(tmp_path, monkeypatch):
    drawn = _figures(monkeypatch)
    cfg = tmp_path / "r.toml"
    cfg.write_text('[report]\nmodel = "fas7"\nparams = ["alpha", "beta"]\nsections = "power"\n')
    out = tmp_path / "r.html"
    assert main(["report", str(cfg), "--out", str(out)]) == 0
    alts = [a for a, _ in drawn]
    assert alts[0] == "fas7 alpha, beta: power absorbed per element"
    assert len(alts) == 3  # the overlay, then each set's stacked shares
    ax = drawn[0][1].axes[0]
    model = biodyn.models.fas7()
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    styles = {}
    for name in ("alpha", "beta"):
        f = np.asarray(lines[f"{name} {model.element_names[0]}"].get_xdata())
        alone = biodyn.absorbed_power(model, f, name)
        for i, e in enumerate(model.element_names):
            ln = lines[f"{name} {e}"]
            np.testing.assert_allclose(ln.get_ydata(), alone.power[:, i], rtol=1e-12)
        np.testing.assert_allclose(
            lines[f"{name} input (plate)"].get_ydata(), alone.input_power, rtol=1e-12
        )
        styles[name] = lines[f"{name} {model.element_names[0]}"].get_linestyle()
    assert styles["alpha"] != styles["beta"] and ax.get_yscale() == "log"
    assert out.read_text(encoding="utf-8").count("<img") == 3
    plt.close("all")


def test_one_set_has_no_overlay(tmp_path, monkeypatch):
    drawn = _figures(monkeypatch)
    cfg = tmp_path / "r.toml"
    cfg.write_text('[report]\nmodel = "fas7"\nparams = "beta"\nsections = "power"\n')
    assert main(["report", str(cfg), "--out", str(tmp_path / "r.html")]) == 0
    assert [a for a, _ in drawn] == [
        "fas7 beta: power absorbed per element (stacked shares; the elements under 5 % again "
        "on a log axis)"
    ]
    plt.close("all")
