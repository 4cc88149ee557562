"""Guards of biodyn.report_sections for the survivors of the 24 Dec 2026 rerun (n20-rep).

What the first guards (``test_report_sections_mutation_guards.py``) left open: the PNG format
and resolution whatever the user's matplotlib configuration, the figures' set names (legend,
titles, the mat drawing's set), a peak equal in both sets ("higher" is strict), the refusal of
a layer section without a layer, and ``layer_finding``'s refusal of unequal lengths.
Every study is built in its test (mutmut credits only the first user of a shared fixture);
the figures are caught before ``_figure`` turns them into PNGs.
"""

from __future__ import annotations

import base64
import html
import re
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches
import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn
from biodyn import report_sections as rs
from biodyn.errors import BiodynError
from biodyn.report import ReportConfig, _study

GRID = (1.0, 40.0, 0.5)
LAYER = (2e5, 300.0, 0.5)


def _png(out: str) -> bytes:
    return base64.b64decode(re.search(r"base64,([^\"]+)\"", out).group(1))


def _size(png: bytes) -> tuple[int, int]:
    """Width and height from the PNG's IHDR chunk (PNG specification, section 11.2.2)."""
    return int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")


def _caught(monkeypatch):
    figs: list = []
    monkeypatch.setattr(rs, "_figure", lambda fig, alt: figs.append(getattr(fig, "figure", fig)))
    return figs


def _legend(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


# ------------------------------------------------------------------------------ _figure
@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_figure_is_a_png_whatever_the_configured_savefig_format(fmt):
    """The page embeds ``data:image/png``: the format is given, not left to ``savefig.format``
    (a user's matplotlibrc may say svg or pdf)."""
    with matplotlib.rc_context({"savefig.format": fmt}):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        png = _png(rs._figure(fig, "x"))
    assert png[:8] == b"\x89PNG\r\n\x1a\n"  # the PNG signature


def test_figure_resolution_is_90_dpi_to_the_pixel():
    """A 4 in square on a 6 x 5 in figure: (4 + 2 x 0.1 pad) in x 90 dpi = 378 pixels; 91 dpi
    would give 382 and 100 dpi 420 (edge pixels: +-2)."""
    fig = plt.figure(figsize=(6, 5))
    fig.patches.append(
        matplotlib.patches.Rectangle((1 / 6, 0.1), 4 / 6, 0.8, transform=fig.transFigure)
    )
    w, h = _size(_png(rs._figure(fig, "box")))
    assert abs(w - 378) <= 2 and abs(h - 378) <= 2


# -------------------------------------------------------------------- responses section
@pytest.mark.parametrize("params", [("alpha", "beta"), ("beta",)])
def test_response_figure_names_its_sets(monkeypatch, params):
    """Legend, line labels and title name the sets as configured: "alpha", "beta" (no prefix)
    for two, the one set's name for one."""
    figs = _caught(monkeypatch)
    rs._responses_section(_study(ReportConfig(model="fas7", params=params, frequency=GRID), "t"))
    (fig,) = figs
    # FrequencyResponse.plot's titles: "model: set, set" for an overlay, "model set" for one
    title = "fas7: alpha, beta" if len(params) == 2 else "fas7 beta"
    assert fig._suptitle.get_text() == title
    assert _legend(fig.axes[5]) == list(params)  # the apparent mass panel holds the legend
    for ax in fig.axes:  # one line per set in every panel, labelled with its set
        assert [ln.get_label() for ln in ax.get_lines()] == list(params)
    plt.close(fig)


def test_equal_peaks_are_not_higher():
    """Two sets with the same numbers under two names: every peak difference is exactly 0,
    so the second set has the higher peak at 0 of 5 locations."""
    cfg = ReportConfig(model="fas7", params=("alpha",), frequency=GRID)
    st = _study(cfg, "t")
    a = st.sets[0]
    same = a.replace(**{a.names[0]: float(a[0])})  # the same values, named "alpha*"
    assert same.set_name == "alpha*" and np.array_equal(np.asarray(same), np.asarray(a))
    body = rs._responses_section(SimpleNamespace(model=st.model, sets=[a, same], f=st.f, df=st.df))
    plt.close("all")
    items = [html.unescape(t) for t in re.findall(r"<li>(.*?)</li>", body[3])]
    assert items[1] == "alpha* has the higher peak at 0 of 5 locations"
    diff = [r for r in re.findall(r"<tr>(.*?)</tr>", body[2].split("<tbody>")[1])]
    assert all(d.endswith("<td>0</td>") for d in diff)


# ------------------------------------------------------------------------ layer section
def test_layer_figures_name_the_model_and_the_first_set(monkeypatch):
    """With beta first: the mat drawing is beta's on the layered model (its title and mass
    labels, as ``plot_model`` draws that set), the with/without panels are titled per set."""
    figs = _caught(monkeypatch)
    cfg = ReportConfig(model="fas7", params=("beta", "alpha"), frequency=GRID, layer=LAYER)
    st = _study(cfg, "t")
    rs._layer_section(st)
    drawing, both = figs
    from biodyn.plots.vibration import plot_model

    mat = biodyn.add_layer(st.model, stiffness=LAYER[0], damping=LAYER[1], mass=LAYER[2])
    ref = plot_model(mat, mat.parameters("beta"))
    assert drawing.axes[0].get_title() == ref.axes[0].get_title()
    assert drawing.axes[0].get_title().startswith("fas7+layer beta in its static posture")
    assert [t.get_text() for t in drawing.axes[0].texts] == [
        t.get_text() for t in ref.axes[0].texts
    ]
    assert [ax.get_title() for ax in both.axes] == [
        "fas7 beta: without (solid) and with (dashed)",
        "fas7 alpha: without (solid) and with (dashed)",
    ]
    plt.close("all")


@pytest.mark.parametrize("which", ["cfg", "model"])
def test_layer_section_without_a_layer_is_refused(which):
    st = _study(ReportConfig(model="fas7", params=("alpha",), frequency=GRID, layer=LAYER), "t")
    if which == "cfg":
        st.cfg = ReportConfig(model="fas7", params=("alpha",), frequency=GRID)
    else:
        st.layered = None
    with pytest.raises(BiodynError, match=r"^no \[layer\] in the report configuration$"):
        rs._layer_section(st)


# ------------------------------------------------------------------------ layer_finding
def test_layer_finding_refuses_unequal_lengths():
    """Three locations and two peaks: refused (zip strict), not a sentence on the first two."""
    with pytest.raises(ValueError, match="zip"):
        rs.layer_finding("S", ["a", "b", "c"], np.array([1.0, 2.0]), np.array([1.5, 2.5]))
    with pytest.raises(ValueError, match="zip"):
        rs.layer_finding("S", ["a", "b"], np.array([1.0, 2.0]), np.array([1.5, 2.5, 3.0]))
