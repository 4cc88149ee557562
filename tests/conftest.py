"""Shared fixtures: small models with closed-form answers."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

SDOF_TOML = """
[model]
name = "sdof"
default_set = "nominal"

[[bodies]]
type = "point_mass"
name = "mass"
coordinate = "y"
mass = {mass}
position = [0.0, 1.0]

[[bodies]]
type = "base"
name = "plate"
coordinate = "u"

[[elements]]
type = "kelvin_voigt"
name = "spring"
between = ["plate", "mass"]
stiffness = "k"
damping = "c"

[[outputs]]
name = "mass"
point = "mass"

[parameters.k]
unit = "N/m"
lower = 1.0
upper = 1.0e9
[parameters.c]
unit = "N s/m"
lower = 1.0e-3
upper = 1.0e6

[parameter_sets.nominal]
source = "test"
values = {{ k = 4.0e4, c = 120.0 }}
"""


@pytest.fixture
def sdof_toml(tmp_path):
    """Write a single-DOF base-excited oscillator model file; returns a factory(mass)."""

    def make(mass: float = 10.0, name: str = "sdof.toml"):
        p = tmp_path / name
        p.write_text(SDOF_TOML.format(mass=mass))
        return p

    return make


@pytest.fixture
def saved_figures(monkeypatch):
    # The figures handed to biodyn.plots.save_figure, by file name (still written to disk), so
    # that a test can check what a command drew (the data of its lines, titles, labels) and not
    # only that a file appeared. Commands import save_figure from biodyn.plots when they plot.
    from pathlib import Path

    import biodyn.plots

    figures = {}
    real = biodyn.plots.save_figure

    def keep(fig, path, **kw):
        figures[Path(path).name] = fig
        return real(fig, path, **kw)

    monkeypatch.setattr(biodyn.plots, "save_figure", keep)
    return figures
