"""``biodyn.plots.handle``: behaviours the mutation run of 24 Dec 2026 found untested.

- the notebook's PNG (``_repr_png_``) is a PNG whatever ``savefig.format`` a user's matplotlibrc
  sets, and is cropped to the drawn content, as Jupyter's inline backend does
  (``bbox_inches="tight"``): an Axes in the middle of a large empty figure gives a small image;
- dunder lookups are not forwarded to the Figure (a Plot must not pass for the Figure to a
  protocol: ``vars(p)`` is not the Figure's ``__dict__``);
- ``as_plot(sequence_of_axes, axes)`` keeps the ``axes`` it is given.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pytest

from biodyn.plots.handle import Plot, as_plot


@pytest.fixture
def small_axes():
    fig = plt.figure(figsize=(6, 4), dpi=50)
    ax = fig.add_axes((0.4, 0.4, 0.2, 0.2))
    ax.set_axis_off()
    ax.plot([0, 1], [0, 1])
    yield fig, ax
    plt.close(fig)


def test_the_notebook_png_is_a_png_even_when_savefig_format_is_not(small_axes):
    fig, _ = small_axes
    with plt.rc_context({"savefig.format": "svg"}):
        png = Plot(fig)._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_notebook_png_is_cropped_to_what_is_drawn(small_axes):
    fig, _ = small_axes
    with plt.rc_context({"savefig.bbox": None}):
        png = Plot(fig)._repr_png_()
    h, w = plt.imread(io.BytesIO(png)).shape[:2]
    # the figure is 300 x 200 px; the drawn line spans 20 % of each side (60 x 40 px), and the
    # tight box adds 0.1 inch (5 px) of padding on each side: about 70 x 50 px
    assert w <= 0.3 * 6 * 50 and h <= 0.3 * 4 * 50
    assert w >= 0.2 * 6 * 50 - 2 and h >= 0.2 * 4 * 50 - 2


def test_dunder_names_are_not_forwarded_to_the_figure(small_axes):
    fig, _ = small_axes
    p = Plot(fig)
    assert hasattr(fig, "__dict__")
    with pytest.raises(AttributeError):
        p.__dict__  # noqa: B018 - a slotted Plot has none; the Figure's is not its own
    with pytest.raises(TypeError):
        vars(p)
    assert p.get_dpi() == fig.get_dpi()  # a plain name still is


def test_as_plot_of_a_sequence_keeps_the_axes_given():
    fig, (a, b) = plt.subplots(1, 2)
    assert as_plot([a, b], [b]).axes == (b,)
    assert as_plot((a, b)).axes == (a, b) and as_plot([a, b], [b]).figure is fig
    plt.close(fig)
