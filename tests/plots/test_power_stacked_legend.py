"""The stacked-shares figure keeps its legends off the stacked areas (issue 20: the report's
legends covered the curves). Read back from the drawn figure: each legend's window extent lies
outside its panel's, and every element is named once per panel it is drawn on."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn
from biodyn.plots.vibration import plot_power_stacked


@pytest.mark.parametrize("name", ["alpha", "beta"])
def test_legends_lie_beside_the_stacked_panels(name):
    model = biodyn.models.fas7()
    power = biodyn.absorbed_power(model, np.arange(2.0, 201.0, 2.0), name)
    fig = plot_power_stacked(power)
    try:
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        panels = [a for a in fig.axes if a.get_legend() is not None]
        assert panels, "no legend drawn"
        for a in panels:
            box, leg = a.get_window_extent(r), a.get_legend().get_window_extent(r)
            assert leg.x0 >= box.x1, (leg, box)  # entirely to the right of the panel
            assert leg.x1 <= fig.bbox.x1 + 0.5  # and inside the canvas (constrained layout)
        names = [t.get_text().split(" (")[0] for t in panels[0].get_legend().get_texts()]
        assert names == list(power.elements)
    finally:
        plt.close(fig)
