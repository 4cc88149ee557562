"""The drawing of walk7 (``plot_model``): its left and right legs side by side, no two labels
overlapping (issue 20: the legs' mass and element labels were drawn on top of each other).

As ``test_model_drawing_labels.py`` does for the mat: every text's box is read back from the
Agg renderer after a draw, at 72 and 150 dpi; here the tick labels and axis labels count too
(walk7's drawing is narrow: its labels once ran over the x tick labels), and each label must
still name what it sits beside (its anchor: the mass's point, the middle of the element's line,
with the line's ends at the masses the model's element joins).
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

WALK7 = biodyn.models.walk7()


def _texts(fig):
    """Every visible, non-empty text of the drawing's axes with its box (after a draw)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    ticks = [*ax.get_xticklabels(), *ax.get_yticklabels()]
    texts = [*ax.texts, *ticks, ax.xaxis.label, ax.yaxis.label]
    return [
        (t.get_text(), t.get_window_extent(renderer))
        for t in texts
        if t.get_visible() and t.get_text()
    ]


def _overlaps(fig, gap_points: float = 0.0) -> list[tuple[str, str]]:
    """Pairs of texts closer than ``gap_points`` (0: overlapping boxes), at least one of them a
    label of the drawing (two tick labels are matplotlib's business: they may touch)."""
    pad = gap_points / 2 * fig.dpi / 72
    drawn = {t.get_text() for t in fig.axes[0].texts}
    boxes = [(s, b.padded(pad)) for s, b in _texts(fig)]
    return [
        (a, b)
        for (a, ba), (b, bb) in itertools.combinations(boxes, 2)
        if (a in drawn or b in drawn) and ba.overlaps(bb)
    ]


@pytest.mark.parametrize("dpi", [72, 150])
def test_no_two_labels_of_walk7_overlap(dpi):
    fig = plot_model(WALK7)
    fig.set_dpi(dpi)
    assert _overlaps(fig) == []
    assert _overlaps(fig, gap_points=1.0) == []  # not touching either
    every = _texts(fig)  # the tick labels do not overlap one another either
    assert len(every) > 7 + 8 + 2
    assert not any(a.overlaps(b) for (_, a), (_, b) in itertools.combinations(every, 2))
    # and every label inside the axes (none over the tick labels or cut at the figure's edge)
    ax_box = fig.axes[0].get_window_extent()
    for t in fig.axes[0].texts:
        b = t.get_window_extent()
        assert ax_box.x0 <= b.x0 and b.x1 <= ax_box.x1, t.get_text()
        assert ax_box.y0 <= b.y0 and b.y1 <= ax_box.y1, t.get_text()
    plt.close(fig)


def test_every_label_stays_beside_what_it_names():
    fig = plot_model(WALK7)
    ax = fig.axes[0]
    texts = {t.get_text(): t for t in ax.texts}
    assert len(texts) == len(ax.texts) == 7 + 8  # one per mass, one per element
    pos = {b.name: np.asarray(b.position, dtype=float) for b in WALK7.bodies}
    for b in WALK7.bodies[1:]:  # the point masses (the ground has no label)
        t = texts[f"{b.name} {b.mass:.1f} kg"]
        np.testing.assert_allclose(
            t.xy, pos[b.name], atol=1e-12
        )  # at the mass (all drawn to scale)
    lines = {ln.get_gid(): ln for ln in ax.get_lines() if ln.get_gid()}
    for e in WALK7.elements:
        x, y = lines[f"element:{e.name}"].get_data()
        np.testing.assert_allclose(texts[e.name].xy, [np.mean(x), np.mean(y)], atol=1e-12)
        lower = pos[e.between[1]]  # every walk7 element hangs its second body under its first
        assert (x[1], y[1]) == pytest.approx(tuple(lower), abs=1e-12)
    # the hips join the pelvis m3 to each leg: two lines, not one drawn twice
    for hip, leg in (("right_hip", "m4"), ("left_hip", "m5")):
        x, y = lines[f"element:{hip}"].get_data()
        np.testing.assert_allclose(np.c_[x, y], [pos["m3"], pos[leg]], atol=1e-12)
    # the legs' labels: the right leg's (x < 0) left of its line, the left leg's right of it
    for name in ("right_knee", "right_foot", "m4 9.0 kg", "m6 6.0 kg"):
        assert texts[name].get_window_extent().x1 < ax.transData.transform(texts[name].xy)[0]
    for name in ("left_knee", "left_foot", "m5 9.0 kg", "m7 6.0 kg"):
        assert texts[name].get_window_extent().x0 > ax.transData.transform(texts[name].xy)[0]
    plt.close(fig)


def test_the_old_layout_is_what_the_test_catches():
    """Put the legs' labels back at the first spots of the old drawing (everything to the right):
    the overlap check finds the stacked pairs the issue reported."""
    fig = plot_model(WALK7)
    for t in fig.axes[0].texts:
        t.xyann = (12, -3) if t.get_text().startswith("m") else (4, 0)
        t.set_horizontalalignment("left")
    found = set(_overlaps(fig))
    assert {("m4 9.0 kg", "m5 9.0 kg"), ("m6 6.0 kg", "m7 6.0 kg")} <= found
    assert {("right_knee", "left_knee"), ("right_foot", "left_foot")} <= found
    plt.close(fig)


def test_the_title_says_not_to_scale_only_where_masses_were_moved():
    # fas7's upper-body masses stand far above the foot and are drawn just above it; walk7's
    # bodies are all drawn where the model places them
    fas7 = biodyn.models.fas7()
    for model, moved in ((fas7, True), (WALK7, False)):
        fig = plot_model(model)
        assert ("upper-body masses not to scale" in fig.axes[0].get_title()) is moved
        plt.close(fig)
