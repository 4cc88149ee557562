"""The drawing of a model (``plot_model``): no two labels overlap, on a mat too.

Issue 20: on fas7 with a mat the label of element "e" (the mat's spring under the rearfoot point,
a line 15 mm long) touched the segment label "rearfoot". The check reads every text's bounding
box back from the Agg renderer after a draw (what ``savefig`` draws, at two resolutions: the
boxes scale with the dpi, overlaps must not appear at either) and also that each moved label
still names the line it sits beside (its anchor is the middle of the element's line).
"""

from __future__ import annotations

import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn
from biodyn.plots.vibration import plot_model

FAS7 = biodyn.models.fas7()
MODELS = {
    "fas7": FAS7,
    "fas7 on a mat": biodyn.add_layer(FAS7, stiffness=2e5, damping=400.0, mass=0.3, name="mat"),
    "fas7 on a thick mat": biodyn.add_layer(FAS7, stiffness=5e4, damping=300.0, mass=1.5),
}


def _overlaps(fig, gap_points: float = 0.0) -> list[tuple[str, str]]:
    """Pairs of labels closer than ``gap_points`` (0: overlapping boxes)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    pad = gap_points / 2 * fig.dpi / 72
    boxes = [(t.get_text(), t.get_window_extent(renderer).padded(pad)) for t in fig.axes[0].texts]
    return [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2) if ba.overlaps(bb)]


@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize("dpi", [72, 150])
def test_no_two_labels_overlap(name, dpi):
    fig = plot_model(MODELS[name])
    fig.set_dpi(dpi)
    assert _overlaps(fig) == []
    assert _overlaps(fig, gap_points=1.0) == []  # not touching either (the issue's "touches")
    plt.close(fig)


def test_the_mat_case_of_the_issue_moved_e_and_kept_it_on_its_line():
    m = MODELS["fas7 on a mat"]
    fig = plot_model(m)
    ax = fig.axes[0]
    texts = {t.get_text(): t for t in ax.texts}
    e = texts["e"]
    line = next(ln for ln in ax.get_lines() if ln.get_gid() == "element:e")
    x, y = line.get_xdata(), line.get_ydata()
    np.testing.assert_allclose(e.xy, [np.mean(x), np.mean(y)], atol=1e-12)  # still beside e
    # the default spot (4 points right of the middle) is where it touched "rearfoot"
    e.xyann = (4, 0)
    e.set_horizontalalignment("left")
    assert ("rearfoot", "e") in _overlaps(fig)
    plt.close(fig)
