"""Fast guards of biodyn.report_sections: the comparing sections called on a small study
(fas7 alpha/beta on a coarse grid, built once per module), not through a whole report.

Every number on the sections' tables and findings is checked against an independent path:
one-set ``frequency_response`` calls (not the batch the section makes), ``np.max``/``argmax``
of ``|T|`` written out here, and the layer model built here with ``add_layer``; the HTML
helpers against hand-made inputs.
"""

from __future__ import annotations

import base64
import html
import re
from types import SimpleNamespace

import matplotlib.patches
import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn
from biodyn import report_sections as rs
from biodyn.report import ReportConfig, _study

F = (1.0, 40.0, 0.5)
LAYER = (2e5, 300.0, 0.5)


def _rows(table: str) -> list[list[str]]:
    body = table.split("<tbody>")[1]
    return [re.findall(r"<td>(.*?)</td>", r) for r in re.findall(r"<tr>(.*?)</tr>", body)]


def _header(table: str) -> list[str]:
    return [html.unescape(h) for h in re.findall(r"<th>(.*?)</th>", table)]


def _peaks(model, f, p):
    """Peak |T| per location and its frequency, from a one-set call (not the section's batch)."""
    mag = np.abs(biodyn.frequency_response(model, f, p).transmissibility)
    return mag.max(axis=0), f[mag.argmax(axis=0)]


@pytest.fixture(scope="module")
def study():
    cfg = ReportConfig(model="fas7", params=("alpha", "beta"), frequency=F, layer=LAYER)
    return _study(cfg, "guards")


@pytest.fixture(scope="module")
def responses(study):
    return rs._responses_section(study)


@pytest.fixture(scope="module")
def layer(study):
    return rs._layer_section(study)


# ------------------------------------------------------------------------- HTML helpers
def test_table_formats_floats_to_four_digits_and_escapes_the_rest():
    t = rs._table(["a<b", "c"], [[np.float64(1.234567), "x&y"], [2.0, 7]], "cap <1>")
    assert t.startswith("<table><caption>cap &lt;1&gt;</caption><thead><tr>")
    assert "<th>a&lt;b</th><th>c</th>" in t
    assert _rows(t) == [["1.235", "x&amp;y"], ["2", "7"]]  # '%.4g'; an int is printed as is
    assert t.endswith(
        "<tbody><tr><td>1.235</td><td>x&amp;y</td></tr><tr><td>2</td><td>7</td></tr></tbody></table>"
    )
    # no caption: no empty caption element, nothing between <table> and <thead>
    assert rs._table(["a"], [[1]]) == (
        "<table><thead><tr><th>a</th></tr></thead><tbody><tr><td>1</td></tr></tbody></table>"
    )
    assert rs._table(["a"], [[12345.678]]).count("<td>1.235e+04</td>") == 1


def test_findings_list_is_escaped():
    assert rs._findings(["a < b", "c"]) == '<ul class="findings"><li>a &lt; b</li><li>c</li></ul>'
    assert rs._findings([]) == '<ul class="findings"></ul>'


def test_figure_is_an_inline_png_and_closes_the_figure():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    out = rs._figure(SimpleNamespace(figure=fig), 'a "b" <c>')  # a Plot-like handle
    assert not plt.fignum_exists(fig.number)
    alt = html.escape('a "b" <c>')
    assert out.startswith(f'<figure><img alt="{alt}" src="data:image/png;base64,')
    assert out.endswith(f"<figcaption>{alt}</figcaption></figure>")
    data = re.search(r"base64,([^\"]+)\"", out).group(1)
    assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    fig2, _ = plt.subplots()
    assert rs._figure(fig2, "plain").count("<img ") == 1  # a bare Figure works too
    assert not plt.fignum_exists(fig2.number)


def test_figure_is_90_dpi_cropped_to_its_content():
    """A 4 x 3 in figure whose only content is a 1 x 1 in box, at 90 dpi: the PNG (IHDR
    width/height) is 1.2 in x 90 dpi square, far from the whole 360 x 270 canvas (no
    cropping) or the 120 pixels of 100 dpi."""
    fig = plt.figure(figsize=(4, 3))
    fig.patches.append(
        matplotlib.patches.Rectangle((0.25, 1 / 3), 0.25, 1 / 3, transform=fig.transFigure)
    )
    keep = plt.figure()  # another figure, the current one: it must stay open
    out = rs._figure(fig, "box")
    assert plt.fignum_exists(keep.number) and not plt.fignum_exists(fig.number)
    plt.close(keep)
    png = base64.b64decode(re.search(r"base64,([^\"]+)\"", out).group(1))
    w, h = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    # 1 in plus savefig's default pad_inches 0.1 on each side, at 90 dpi: 108 (+- edge pixels)
    assert abs(w - 108) <= 2 and abs(h - 108) <= 2


# ----------------------------------------------------------------------- layer_finding
@pytest.mark.parametrize(
    ("before", "after", "what", "tail"),
    [
        ([1.0, 2.0, 4.0], [1.5, 2.2, 4.4], "raises the peak |T| at every location",
         "a, 1 -> 1.5 (+50 %)"),
        ([1.0, 2.0, 4.0], [0.9, 1.0, 3.6], "lowers the peak |T| at every location",
         "b, 2 -> 1 (-50 %)"),
        ([1.0, 2.0, 4.0], [1.1, 2.0, 1.0], "raises the peak |T| at a and lowers it elsewhere",
         "c, 4 -> 1 (-75 %)"),
        ([1.0, 2.0, 4.0], [1.1, 2.6, 3.0], "raises the peak |T| at a, b and lowers it elsewhere",
         "b, 2 -> 2.6 (+30 %)"),
    ],
)  # fmt: skip
def test_layer_finding_sentences(before, after, what, tail):
    """Up/down classification by hand, the largest |relative change| by hand (equal is not up)."""
    got = rs.layer_finding("S", ["a", "b", "c"], np.array(before), np.array(after))
    assert got == f"for S the layer {what}; largest change: {tail}"


# --------------------------------------------------------------------- responses section
def test_responses_table_has_independent_peaks_and_the_difference(study, responses):
    assert responses[0] == "<h2>Frequency responses</h2>"
    assert len(responses) == 4 and responses[1].count("<img ") == 1
    assert "fas7 alpha, beta: transmissibility and apparent mass" in responses[1]
    table = responses[2]
    assert "<caption>Peak transmissibility, 1-40 Hz step 0.5 Hz</caption>" in table
    assert _header(table) == ["location", "peak |T| alpha", "at (Hz)", "peak |T| beta",
                              "at (Hz)", "beta - alpha"]  # fmt: skip
    m, f = study.model, study.f
    pa, fa = _peaks(m, f, "alpha")
    pb, fb = _peaks(m, f, "beta")
    rows = _rows(table)
    assert [r[0] for r in rows] == list(m.output_names)
    for i, r in enumerate(rows):
        assert [float(x) for x in r[1:]] == pytest.approx(
            [pa[i], fa[i], pb[i], fb[i], pb[i] - pa[i]],
            rel=6e-4,  # 4 significant digits
        )
    # the findings, in this test: mutation testing ties a module fixture to its first user
    d = pb - pa
    j = int(np.argmax(np.abs(d)))
    assert np.sort(np.abs(d))[-1] > 1.2 * np.sort(np.abs(d))[-2]  # the largest is clear-cut
    loc = m.output_names[j]
    items = [html.unescape(t) for t in re.findall(r"<li>(.*?)</li>", responses[3])]
    assert items == [
        f"largest difference of the peak |T| between alpha and beta: {loc}, "
        f"{pa[j]:.3g} (alpha) against {pb[j]:.3g} (beta)",
        f"beta has the higher peak at {int((d > 0).sum())} of 5 locations",
    ]
    assert 0 < (d > 0).sum() < 5  # the count is informative on this grid


def test_one_set_has_no_difference_column_and_no_findings(study):
    st = SimpleNamespace(model=study.model, sets=study.sets[:1], f=study.f, df=study.df)
    body = rs._responses_section(st)
    assert len(body) == 3 and "fas7 alpha: transmissibility" in body[1]
    assert _header(body[2]) == ["location", "peak |T| alpha", "at (Hz)"]
    pa, fa = _peaks(study.model, study.f, "alpha")
    got = np.array([[float(x) for x in r[1:]] for r in _rows(body[2])])
    np.testing.assert_allclose(got, np.c_[pa, fa], rtol=6e-4)


def test_three_sets_compare_the_first_two_only(study):
    m = study.model
    third = study.sets[0].replace(**{m.parameter_names[0]: 1.5 * study.sets[0][0]})
    st = SimpleNamespace(model=m, sets=[*study.sets, third], f=study.f, df=study.df)
    body = rs._responses_section(st)
    header = _header(body[2])
    assert header[-1] == "at (Hz)" and len(header) == 7  # no difference column for three
    assert all(len(r) == 7 for r in _rows(body[2]))
    pc, fc = _peaks(m, study.f, third)
    got = np.array([[float(x) for x in r[5:]] for r in _rows(body[2])])
    np.testing.assert_allclose(got, np.c_[pc, fc], rtol=6e-4)
    assert "between alpha and beta" in html.unescape(body[3])  # findings: still a and b


# ------------------------------------------------------------------------- layer section
def test_layer_section_numbers_against_add_layer(study, layer):
    assert layer[0] == "<h2>Layer comparison</h2>"
    assert layer[1] == (
        "<p>Layer: stiffness 200000 N/m, damping 300 N s/m, mass 0.5 kg "
        "(values from the report configuration).</p>"
    )
    assert "the model on the layer" in layer[2] and "with and without the layer" in layer[3]
    assert "<caption>Peak transmissibility without and with the layer</caption>" in layer[4]
    assert _header(layer[4]) == ["set", "location", "peak |T| without", "with the layer",
                                 "change (%)"]  # fmt: skip
    m, f = study.model, study.f
    mat = biodyn.add_layer(m, stiffness=LAYER[0], damping=LAYER[1], mass=LAYER[2])
    rows = _rows(layer[4])
    assert len(rows) == 2 * len(m.output_names)
    items = [html.unescape(t) for t in re.findall(r"<li>(.*?)</li>", layer[5])]
    for k, name in enumerate(("alpha", "beta")):
        p0, _ = _peaks(m, f, name)
        on = np.concatenate([np.asarray(m.parameters(name)), LAYER[:2]])
        p1, _ = _peaks(mat, f, on)
        for i, r in enumerate(rows[5 * k : 5 * k + 5]):
            assert r[:2] == [name, m.output_names[i]]
            assert [float(x) for x in r[2:]] == pytest.approx(
                [p0[i], p1[i], 100 * (p1[i] / p0[i] - 1)], rel=6e-4
            )
        assert items[k] == rs.layer_finding(name, m.output_names, p0, p1)
    assert len(items) == 2
