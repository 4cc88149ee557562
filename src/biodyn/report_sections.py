"""The report's sections that compare sets (responses, layer), and the page's HTML helpers.

Split from :mod:`biodyn.report` (which builds the page and holds the other sections) to keep
modules under 800 lines; the sections read the study object of :mod:`biodyn.report` by its
attributes (model, sets, f, df, layered, cfg, on_layer).
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__: list[str] = []

#: the upper end of the apparent-mass panels (Hz): the paper fits the apparent mass between 2
#: and 20 Hz on data measured over a 1-30 Hz sweep (Tarabini et al. 2013), its transmissibility
#: between 10 and 100 Hz (a 10-200 Hz sweep); the report's frequency axes are logarithmic, so
#: both bands get room on the report's default 1-200 Hz grid (the CLI's ``--log-frequency``)
_AM_BAND_HZ = 30.0


def _am_range(f: Any) -> tuple[float, float] | None:
    """The apparent-mass panels' frequency range on the grid ``f``: from its lowest positive
    frequency to ``_AM_BAND_HZ`` (or the grid's end if lower); None (the whole grid) when
    the grid starts at or above that band."""
    f = np.asarray(f, dtype=float)
    lo = float(f[f > 0].min())
    if lo >= _AM_BAND_HZ:
        return None
    return lo, min(float(f.max()), _AM_BAND_HZ)


def _figure(fig: Any, alt: str) -> str:
    """A matplotlib figure (or a result's :class:`~biodyn.plots.handle.Plot`) as an inline PNG
    ``<figure>`` (the figure is closed)."""
    import matplotlib.pyplot as plt

    fig = getattr(fig, "figure", fig)  # a Plot: its Figure
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return (
        f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{html.escape(alt)}</figcaption></figure>"
    )


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = "") -> str:
    def cell(v: Any) -> str:
        if isinstance(v, float | np.floating):
            return f"{float(v):.4g}"
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _findings(items: list[str]) -> str:
    """A short list of what the numbers say (computed, never written by hand)."""
    return '<ul class="findings">' + "".join(f"<li>{html.escape(t)}</li>" for t in items) + "</ul>"


def _responses_section(st: Any) -> list[str]:
    """The sets' transmissibility and apparent mass overlaid on shared axes, and the peaks
    side by side (with the difference of two sets)."""
    from biodyn.vibration.frequency import frequency_response

    model, sets, f, df = st.model, st.sets, st.f, st.df
    names = [s.set_name for s in sets]
    body: list[str] = ["<h2>Frequency responses</h2>"]
    resp = frequency_response(model, f, dict(zip(names, sets, strict=True)) if len(sets) > 1
                              else sets[0])  # fmt: skip
    one = [(names[0], resp)] if len(sets) == 1 else resp.items()
    fig = resp.plot(label=names[0] if len(sets) == 1 else "", log_frequency=True,
                    am_frequency_range=_am_range(f))  # fmt: skip
    body.append(_figure(fig, f"{model.name} {', '.join(names)}: transmissibility and apparent "
                             "mass (log frequency axes)"))  # fmt: skip
    peaks = {n: r.peaks() for n, r in one}
    header = ["location"]
    for n in names:
        header += [f"peak |T| {n}", "at (Hz)"]
    if len(sets) == 2:
        header.append(f"{names[1]} - {names[0]}")
    rows = []
    for i, loc in enumerate(resp.locations):
        row: list[Any] = [loc]
        for n in names:
            row += [float(peaks[n][0][i]), float(peaks[n][1][i])]
        if len(sets) == 2:
            row.append(float(peaks[names[1]][0][i] - peaks[names[0]][0][i]))
        rows.append(row)
    caption = f"Peak transmissibility, {f[0]:g}-{f[-1]:g} Hz step {df:g} Hz"
    body.append(_table(header, rows, caption))
    if len(sets) >= 2:
        a, b = names[0], names[1]
        d = peaks[b][0] - peaks[a][0]
        j = int(np.argmax(np.abs(d)))
        body.append(_findings([
            f"largest difference of the peak |T| between {a} and {b}: {resp.locations[j]}, "
            f"{peaks[a][0][j]:.3g} ({a}) against {peaks[b][0][j]:.3g} ({b})",
            f"{b} has the higher peak at {int((d > 0).sum())} of {d.size} locations",
        ]))  # fmt: skip
    return body


def _layer_section(st: Any) -> list[str]:
    """Transmissibility of every set with and without the layer on shared axes, the peaks
    side by side with the change, and what the layer does (computed findings)."""
    from biodyn.errors import BiodynError
    from biodyn.vibration.frequency import frequency_response

    model, sets, f, layered = st.model, st.sets, st.f, st.layered
    if st.cfg.layer is None or layered is None:  # build_report runs it only with a layer
        raise BiodynError("no [layer] in the report configuration")
    lk, lc, lm = st.cfg.layer
    body: list[str] = ["<h2>Layer comparison</h2>"]
    body.append(
        f"<p>Layer: stiffness {lk:g} N/m, damping {lc:g} N s/m, "
        f"mass {lm:g} kg (values from the report configuration).</p>"
    )
    from biodyn.plots.vibration import plot_model, plot_with_and_without

    body.append(_figure(plot_model(layered, st.on_layer(sets[0])),
                        f"{layered.name}: the model on the layer (the mat under the foot)"))  # fmt: skip
    rows, findings, pairs = [], [], []
    for s in sets:
        bare = frequency_response(model, f, s)
        on = frequency_response(layered, f, st.on_layer(s))
        pairs.append((s.set_name, bare, on))
        (p0, _), (p1, _) = bare.peaks(), on.peaks()
        rows += [[s.set_name, loc, float(p0[i]), float(p1[i]), float(100 * (p1[i] / p0[i] - 1))]
                 for i, loc in enumerate(bare.locations)]  # fmt: skip
        findings.append(layer_finding(s.set_name, bare.locations, p0, p1))
    fig = plot_with_and_without(pairs, model.name, log_frequency=True)
    body.append(_figure(fig, f"{model.name}: transmissibility with and without the layer"))
    body.append(_table(["set", "location", "peak |T| without", "with the layer", "change (%)"],
                       rows, "Peak transmissibility without and with the layer"))  # fmt: skip
    body.append(_findings(findings))
    return body


def layer_finding(name: str, locations: Sequence[str], before: Any, after: Any) -> str:
    """One sentence on what a layer does to one set's peak ``|T|`` (``before``/``after`` per
    location): raised or lowered at every location, or where, and the largest change."""
    up = [loc for loc, a, b in zip(locations, before, after, strict=True) if b > a]
    if len(up) == len(locations):
        what = "raises the peak |T| at every location"
    elif not up:
        what = "lowers the peak |T| at every location"
    else:
        what = f"raises the peak |T| at {', '.join(up)} and lowers it elsewhere"
    change = np.asarray(after) / np.asarray(before) - 1.0
    j = int(np.argmax(np.abs(change)))
    return (
        f"for {name} the layer {what}; largest change: {locations[j]}, "
        f"{before[j]:.3g} -> {after[j]:.3g} ({100 * change[j]:+.0f} %)"
    )
