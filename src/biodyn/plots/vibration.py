"""Figures of the foot-ankle model: the model in its static posture, and the responses as in
Figures 2-3 of Chadefaux et al. (2020) (magnitude and phase of T1..T5 and the apparent mass)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from biodyn.model import Base, Model, PointMass, Segment, Slider, StandardLinearSolid
from biodyn.results import phase_difference

if TYPE_CHECKING:
    # only for the annotations: a plot reads results by their attributes and imports no
    # analysis module (docs/architecture.md)
    from biodyn.plots.fitting import MeasuredResponse
    from biodyn.vibration.frequency import FrequencyResponse

__all__ = [
    "plot_exposure_compare",
    "plot_frequency_response",
    "plot_magnitudes",
    "plot_model",
    "plot_modes_compare",
    "plot_power_stacked",
    "plot_with_and_without",
]

_TITLES = {
    "rearfoot": "T1 rearfoot",
    "midfoot": "T2 midfoot",
    "forefoot": "T3 forefoot",
    "toes": "T4 toes",
    "ankle": "T5 ankle",
}


def plot_model(model: Model, params: ArrayLike | None = None, *, ax: Any = None) -> Any:
    """Draw the model in its static posture with every element where it attaches.

    Segments are thick lines, point masses squares, sliders circles, the base a hatched bar,
    Kelvin-Voigt elements thin lines, standard linear solids dashed lines, measurement points
    crosses. Upper-body masses are drawn on a compressed vertical scale above the foot.

    Returns the matplotlib Figure.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 4.5))
    else:
        fig = ax.figure
    p = None if params is None else model._as_params(params)
    seg_pts = [
        model.point(f"{b.name}@{f}").position
        for b in model.bodies
        if isinstance(b, Segment)
        for f in ("proximal", "distal")
    ]
    top = max((p[1] for p in seg_pts), default=0.0)
    span = (max(p[0] for p in seg_pts) - min(p[0] for p in seg_pts)) if seg_pts else 0.2
    # Drawing positions: masses far above the foot are stacked just above it (not to scale).
    draw: dict[str, np.ndarray] = {}
    stacked = 0
    for nb in sorted(
        (b for b in model.bodies if not isinstance(b, Segment)), key=lambda b: b.position[1]
    ):
        xy = np.asarray(nb.position, dtype=float)
        if isinstance(nb, PointMass) and seg_pts and xy[1] > top + 0.5 * span:
            stacked += 1
            xy = np.array([xy[0], top + 0.3 * span * stacked])
        draw[nb.name] = xy

    def where(ref: str) -> np.ndarray:
        name, _, _ = ref.partition("@")
        if isinstance(model.body(name), Segment):
            return model.point(ref).position
        return draw[name]

    mats = _mat_spans(model, where)
    base_y = next((b.position[1] for b in model.bodies if isinstance(b, Base)), 0.0)
    for name, (x0, x1) in mats.items():  # a mat on the plate: drawn just above it, centred
        draw[name] = np.array([(x0 + x1) / 2, max(draw[name][1], base_y + 0.012)])

    ax.set_aspect("equal")  # before the labels are placed: their spacing is that of the drawing
    mass_labels = []
    for b in model.bodies:
        if isinstance(b, Segment):
            p0, p1 = where(f"{b.name}@proximal"), where(f"{b.name}@distal")
            ax.plot(*np.c_[p0, p1], lw=6, solid_capstyle="round", color="0.35", zorder=2)
            ax.annotate(
                b.name,
                (p0 + p1) / 2,
                textcoords="offset points",
                xytext=(0, -14),
                ha="center",
                fontsize=8,
            )
        elif isinstance(b, PointMass):
            mass = b.mass  # the default set's, or the vector's when the mass is a parameter
            if p is not None and p.ndim == 1 and b.mass_parameter:
                mass = float(p[model.parameter_names.index(b.mass_parameter)])
            at = draw[b.name]
            if b.name in mats:  # a layer under several foot points: a mat under all of them
                x0, x1 = mats[b.name]
                ax.fill_between([x0, x1], at[1] - 0.004, at[1] + 0.004, color="0.6", ec="k",
                                lw=0.8, zorder=3, gid=f"mat:{b.name}")  # fmt: skip
                at = np.array([x1, at[1]])
            else:
                ax.plot(*at, "s", ms=14, color="0.6", mec="k", zorder=3)
            mass_labels.append(ax.annotate(
                f"{b.name} {mass:.1f} kg",
                at,
                textcoords="offset points",
                xytext=(12, -3),
                fontsize=8,
            ))  # fmt: skip
        elif isinstance(b, Slider):
            ax.plot(*draw[b.name], "o", ms=8, color="w", mec="k", zorder=4)
            ax.annotate(
                b.name, draw[b.name], textcoords="offset points", xytext=(-34, 4), fontsize=8
            )
    xs = [p[0] for p in seg_pts] or [-0.1, 0.1]
    xmin, xmax = min(xs), max(xs)
    ax.fill_between(
        [xmin - 0.02, xmax + 0.02], base_y - 0.008, base_y, color="0.85", hatch="///", lw=0
    )
    labels = _draw_elements(ax, model, where, mats, base_y)
    for o in model.outputs:
        ax.plot(*model.point(o.point).position, "x", color="tab:red", ms=7, mew=2, zorder=5)
    ax.apply_aspect()  # the axes' final box (equal aspect), so that label boxes are measured
    movable = [*((t, _MASS_SPOTS) for t in mass_labels), *((t, _LABEL_SPOTS) for t in labels)]
    # right to left: a label on the right keeps its first spot, its left neighbour makes way
    # (walk7's legs side by side: the left leg's labels go left instead of onto the right's)
    _spread_labels(ax, sorted(movable, key=lambda ts: -ts[0].xy[0]))
    _hold_labels(ax)
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m)")
    set_name = getattr(params, "set_name", "") or (model.default_set if params is None else "")
    ax.set_title(
        f"{model.name}{' ' + set_name if set_name else ''} in its static posture: elements "
        "blue (dashed: standard linear solid), outputs red"
        + ("; upper-body masses not to scale" if stacked else ""),
        fontsize=8,
    )
    return fig


def _draw_elements(
    ax: Any,
    model: Model,
    where: Callable[[str], np.ndarray],
    mats: Mapping[str, tuple[float, float]],
    base_y: float,
) -> list[Any]:
    """Every element as a thin line (dashed: standard linear solid) labelled with its name;
    returns the labels (for :func:`_spread_labels`)."""
    labels = []
    for e in model.elements:
        ends = [where(r) for r in e.between]
        bases = [isinstance(model.body(r.partition("@")[0]), Base) for r in e.between]
        names = [r.partition("@")[0] for r in e.between]
        side_by_side = ends[0][0] != ends[1][0] and all(
            isinstance(model.body(n), PointMass) and n not in mats for n in names
        )
        if e.direction == "vertical" and not side_by_side:
            # vertical elements are drawn straight up from the base (or a mat) to the upper
            # point, or straight down from it; between two point masses apart (walk7's hips
            # to each leg) the line joins them, so that two such elements do not lie on one
            lower = bases[0] or names[0] in mats
            x = ends[1][0] if lower else ends[0][0]
            ends = [
                np.array([x, base_y if bases[0] else ends[0][1]]),
                np.array([x, base_y if bases[1] else ends[1][1]]),
            ]
        style = "--" if isinstance(e, StandardLinearSolid) else "-"
        ax.plot(*np.c_[ends[0], ends[1]], style, lw=1.2, color="tab:blue", zorder=1,
                gid=f"element:{e.name}")  # fmt: skip
        labels.append(ax.annotate(
            e.name,
            (ends[0] + ends[1]) / 2,
            textcoords="offset points",
            xytext=(4, 0),
            color="tab:blue",
            fontsize=9,
        ))  # fmt: skip
    return labels


#: where a point mass's label may go, beside its marker (offset points, alignment)
_MASS_SPOTS = (((12, -3), "left"), ((-12, -3), "right"), ((12, 8), "left"), ((-12, 8), "right"))

#: where an element's label may go, beside the middle of its line (offset points, alignment)
_LABEL_SPOTS = (
    ((4, 0), "left"), ((-4, 0), "right"), ((4, 7), "left"), ((-4, 7), "right"),
    ((4, -9), "left"), ((-4, -9), "right"), ((0, 10), "center"), ((0, -14), "center"),
    ((10, 12), "left"), ((-10, 12), "right"), ((10, -16), "left"), ((-10, -16), "right"),
)  # fmt: skip


def _spread_labels(ax: Any, movable: Sequence[tuple[Any, Sequence[Any]]]) -> None:
    """Move each label of ``movable`` (``(label, spots)`` pairs, in order) to the first of its
    spots (offset points, alignment) where its box, 1.5 points wider on each side, overlaps no
    other text of ``ax`` (the labels a mat brings close together: "e" under "rearfoot"); a
    label with no free spot keeps the first. Needs the figure's renderer (any Agg canvas;
    elsewhere the labels stay put)."""
    try:
        renderer = ax.figure.canvas.get_renderer()
    except AttributeError:
        return
    pad = 1.5 * ax.figure.dpi / 72  # 1.5 points apart: not touching either
    moved = [t for t, _ in movable]
    boxes = [t.get_window_extent(renderer).padded(pad) for t in ax.texts if t not in moved]
    for t, spots in movable:
        for offset, ha in [*spots, spots[0]]:  # the last try: back to the first spot
            t.xyann = offset
            t.set_horizontalalignment(ha)
            box = t.get_window_extent(renderer).padded(pad)
            if not any(box.overlaps(b) for b in boxes):
                break
        boxes.append(box)


def _hold_labels(ax: Any) -> None:
    """Widen the x-limits so that every label lies inside the axes (a narrow drawing such as
    walk7's, its labels beside the legs, would otherwise run onto the tick labels); the scale
    is kept while the height bounds the equal-aspect box. Needs the figure's renderer."""
    try:
        renderer = ax.figure.canvas.get_renderer()
    except AttributeError:
        return
    for _ in range(3):  # the box moves with the limits: measure again
        x0, x1 = ax.get_xlim()
        to_data = ax.transData.inverted()
        xs = [to_data.transform(t.get_window_extent(renderer))[:, 0] for t in ax.texts]
        lo, hi = min([x0, *(x[0] for x in xs)]), max([x1, *(x[1] for x in xs)])
        if lo >= x0 and hi <= x1:
            return
        pad = 0.02 * (hi - lo)
        ax.set_xlim(lo - pad if lo < x0 else x0, hi + pad if hi > x1 else x1)
        ax.apply_aspect()


def _mat_spans(model: Model, where: Callable[[str], np.ndarray]) -> dict[str, tuple[float, float]]:
    """``{point mass: (x from, x to)}`` of every point mass under two or more foot points (a
    layer, :func:`biodyn.model.layers.add_layer`): drawn as a mat spanning them, so that its
    vertical elements stand apart, each under its own point, instead of on one line."""
    under: dict[str, list[float]] = {}
    for e in model.elements:
        if e.direction != "vertical":
            continue
        names = [r.partition("@")[0] for r in e.between]
        for k in (0, 1):
            body, other = model.body(names[k]), model.body(names[1 - k])
            if isinstance(body, PointMass) and isinstance(other, Segment):
                under.setdefault(names[k], []).append(float(where(e.between[1 - k])[0]))
    return {n: (min(xs) - 0.01, max(xs) + 0.01) for n, xs in under.items() if len(xs) >= 2}


def plot_power_stacked(power: Any, *, ax: Any = None, small_percent: float = 5.0) -> Any:
    """Stacked shares of the absorbed power per element, the small elements on their own panel.

    Top panel: every element's share of the absorbed power (stacked areas, 0-100 %). Elements
    whose share averaged over the band is under ``small_percent`` are thin slivers there, so
    they are stacked again on a second panel, smallest at the bottom, on a logarithmic axis,
    in the same colours (no second panel when there are none). ``power`` is one parameter set's
    :class:`~biodyn.vibration.power.AbsorbedPower`. ``ax``: a pair of Axes, or one Axes (the second
    panel is then an inset below it). Returns the Figure.
    """
    import matplotlib.pyplot as plt

    from biodyn.errors import BiodynError

    if power.power.ndim != 2:
        raise BiodynError("plot needs a single parameter set; index the batch first: p[0]")
    f = power.frequency_hz
    share = 100.0 * power.share()
    band = share.mean(axis=0)
    small = band < small_percent
    colours = [f"C{i % 10}" for i in range(len(power.elements))]
    labels = [e if not small[i] else f"{e} (<{small_percent:g} %)" for i, e in
              enumerate(power.elements)]  # fmt: skip
    if ax is None:
        if small.any():
            fig, (top, bottom) = plt.subplots(
                2, 1, figsize=(8, 5.6), sharex=True, gridspec_kw={"height_ratios": [3, 2]},
                layout="constrained",
            )  # fmt: skip
        else:
            fig, top = plt.subplots(figsize=(8, 4), layout="constrained")
            bottom = None
    elif isinstance(ax, list | tuple | np.ndarray):
        top, bottom = np.ravel(ax)[:2]
        fig = top.figure
    else:
        top, fig = ax, ax.figure
        bottom = ax.inset_axes((0.0, -0.95, 1.0, 0.6)) if small.any() else None
    top.stackplot(f, share.T, labels=labels, colors=colours, alpha=0.85)
    top.set_ylim(0, 100)
    top.set_ylabel("share of absorbed power (%)")
    title = f"{power.model_name} {power.label}".strip() or "model"
    top.set_title(f"{title}: power absorbed per element (stacked shares)", fontsize=9)
    # beside the panel: stacked areas fill 0-100 %, so a legend inside would cover them
    top.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    if bottom is not None and small.any():
        # the small elements stacked again, smallest (band average) at the bottom, on a
        # logarithmic axis: each band then spans a visible ratio even where it is 0.01 %
        idx = np.nonzero(small)[0]
        idx = idx[np.argsort(band[idx])]
        part = share[:, idx]
        bottom.stackplot(
            f, part.T, labels=[labels[i] for i in idx],
            colors=[colours[i] for i in idx], alpha=0.85,
        )  # fmt: skip
        bottom.set_yscale("log")
        cum = part.sum(axis=1)
        positive = part[part > 0]
        floor = max(float(np.percentile(positive, 5)) if positive.size else 1e-3, 1e-4)
        bottom.set_ylim(floor, max(float(cum.max()) * 2.0, floor * 10))
        bottom.set_ylabel("share (%), log axis")
        bottom.set_title(
            f"{title}: the elements under {small_percent:g} % of the band, stacked on a log axis",
            fontsize=8,
        )
        bottom.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
        bottom.set_xlabel("frequency (Hz)")
    else:
        top.set_xlabel("frequency (Hz)")
    return fig


def _phase_curve(z: ArrayLike, unwrap: bool) -> np.ndarray:
    ph = np.angle(np.asarray(z))
    return np.unwrap(ph, axis=-1) if unwrap else ph


def _draw_bands(
    ax_m: Any,
    ax_p: Any,
    bands: FrequencyResponse,
    draws: np.ndarray,
    f: np.ndarray,
    phase0: np.ndarray,
    fsel: Callable[[np.ndarray], np.ndarray],
    scale: float,
    color: str = "tab:blue",
    label: str = "95 % of draws",
) -> None:
    """The 2.5-97.5 percentile envelope of a batch's modulus and phase on one location's panels.

    Drawn in ``color`` (blue by default, so that it is never confused with the grey band of
    the measured data).

    The phase envelope is on the first curve's branch: each draw's phase relative to it (wrapped
    to (-pi, pi], :func:`biodyn.results.phase_difference`) added to that curve's (unwrapped)
    phase ``phase0`` (what :func:`biodyn.uncertainty.montecarlo.phase_samples` computes).
    """
    fb = bands.frequency_hz
    sel = fsel(fb)
    lo, hi = np.percentile(np.abs(draws), [2.5, 97.5], axis=0)
    ax_m.fill_between(fb[sel], lo[sel], hi[sel], color=color, alpha=0.25, lw=0,
                      label=label)  # fmt: skip
    nominal = np.interp(fb, f, phase0)
    ref = np.exp(1j * nominal)
    lo, hi = np.percentile(nominal + phase_difference(draws, ref), [2.5, 97.5], axis=0)
    ax_p.fill_between(fb[sel], scale * lo[sel], scale * hi[sel], color=color,
                      alpha=0.25, lw=0)  # fmt: skip


def _draw_measured(
    ax_m: Any,
    ax_p: Any,
    measured: FrequencyResponse | MeasuredResponse,
    mc: np.ndarray,
    sd: ArrayLike | None,
    fsel: Callable[[np.ndarray], np.ndarray],
    scale: float,
    unwrap: bool,
) -> None:
    """Measured curve ``mc`` (grey) on one location's panels, with its +/- 1.96 SD band."""
    fm = measured.frequency_hz
    ok = np.isfinite(mc) & fsel(fm)
    if sd is not None:
        sd = np.asarray(sd, dtype=float)
        ax_m.fill_between(
            fm[ok],
            (np.abs(mc) - 1.96 * sd)[ok],
            (np.abs(mc) + 1.96 * sd)[ok],
            color="0.8",
            lw=0,
            label="measured 95 %",
        )
    ax_m.plot(fm[ok], np.abs(mc)[ok], color="0.55", lw=2, label="measured")
    ax_p.plot(fm[ok], scale * _phase_curve(mc[ok], unwrap), color="0.55", lw=2)


def plot_frequency_response(
    response: FrequencyResponse | Sequence[FrequencyResponse],
    *,
    measured: FrequencyResponse | MeasuredResponse | None = None,
    measured_sd: Mapping[str, ArrayLike] | None = None,
    label: str = "model",
    labels: Sequence[str] | None = None,
    errors: Mapping[str, float] | None = None,
    bands: FrequencyResponse | Sequence[FrequencyResponse] | None = None,
    log_frequency: bool = False,
    unwrap: bool = True,
    phase_unit: str = "rad",
    am_frequency_range: tuple[float, float] | None = None,
    ax: Any = None,
    axes: Any = None,
    style: Mapping[str, Any] | None = None,
) -> Any:
    """Magnitude (top) and phase (bottom) of T1..T5 and the normalized apparent mass.

    Parameters
    ----------
    response : FrequencyResponse or sequence of them
        The modelled curves, one parameter set each; the first is drawn black, the others in
        colours, each with its label (several responses overlaid: ``[r1, r2]``).
    measured : FrequencyResponse or MeasuredResponse, optional
        Measured curves (grey), drawn on their own frequency axis.
    measured_sd : mapping, optional
        Location name (or ``"apparent_mass"``) -> standard deviation of the magnitude, drawn as a
        grey band of +/- 1.96 SD (the paper's 95 % interval).
    label : str
        Legend label of a single response.
    labels : sequence of str, optional
        One legend label per response (overrides ``label``).
    errors : mapping, optional
        Location name -> reconstruction error, printed in each panel as the paper does.
    bands : FrequencyResponse or sequence of them, optional
        A batch (Monte Carlo draws): their 2.5-97.5 percentile envelope is shaded (Figures 4-5),
        in blue (the measured band is grey); a sequence: one batch per response, each shaded
        in its response's colour (several Monte Carlo studies overlaid).
        The phase envelope is that of each draw's phase relative to the first response (wrapped to
        (-pi, pi], :func:`biodyn.uncertainty.montecarlo.phase_samples`) about that response's phase curve.
    log_frequency : bool
        Logarithmic frequency axis (0 Hz points are left out).
    unwrap : bool
        Phase unwrapped along frequency (default); False draws principal values in (-pi, pi].
    phase_unit : {"rad", "deg"}
    am_frequency_range : (float, float), optional
        Frequency range of the apparent-mass panels (default: the whole response).
    ax, axes : array of matplotlib Axes, shape (2, n_locations + 1), optional
        Draw into these (``ax`` is an alias); default: a new figure (constrained layout, so
        that a plain ``savefig`` keeps the title), titled with the model and the labels.
    style : mapping, optional
        Line properties of the modelled curves (``{"lw": 2, "alpha": 0.8}``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from biodyn.errors import BiodynError

    # one response (anything with a frequency axis) or a sequence of them
    responses: list[FrequencyResponse] = (
        [response]  # type: ignore[list-item]
        if hasattr(response, "frequency_hz")
        else list(response)
    )
    if not responses:
        raise BiodynError("plot_frequency_response needs at least one response")
    if any(r.is_batch for r in responses):
        raise BiodynError("plot one parameter set per response; give batches as bands=")
    if labels is None:
        labels = (
            [label] if len(responses) == 1 else [f"{label} {i + 1}" for i in range(len(responses))]
        )
    if len(labels) != len(responses):
        raise BiodynError(f"{len(labels)} labels for {len(responses)} responses; give one each")
    if phase_unit not in ("rad", "deg"):
        raise BiodynError(f"phase_unit {phase_unit!r}: expected rad or deg")
    scale = 180.0 / np.pi if phase_unit == "deg" else 1.0
    first = responses[0]
    band_list: list[FrequencyResponse] = (
        [] if bands is None else [bands] if hasattr(bands, "frequency_hz") else list(bands)  # type: ignore[list-item]
    )
    if len(band_list) > len(responses):
        raise BiodynError(f"{len(band_list)} bands for {len(responses)} responses; one each")
    names = [*list(first.locations), "apparent_mass"]
    grid = axes if axes is not None else ax
    if grid is None:
        fig, grid = plt.subplots(
            2, len(names), figsize=(3.0 * len(names), 5.2), sharex="col", layout="constrained"
        )
    else:
        grid = np.asarray(grid, dtype=object).reshape(2, -1)
        if grid.shape[1] != len(names):
            raise BiodynError(
                f"axes must have shape (2, {len(names)}) for {len(names) - 1} locations and the "
                f"apparent mass; got {grid.shape}"
            )
        fig = grid[0, 0].figure
    colours = ["k", *[f"C{i}" for i in range(10)]]
    if len(band_list) > 1:  # several studies: each curve and its band in one colour
        colours = colours[1:]

    def fsel(f: np.ndarray) -> np.ndarray:
        return f > 0 if log_frequency else np.ones(f.shape, dtype=bool)

    def values(r: FrequencyResponse | MeasuredResponse, name: str) -> np.ndarray:
        return r.apparent_mass if name == "apparent_mass" else r.location(name)

    for j, name in enumerate(names):
        ax_m, ax_p = grid[0, j], grid[1, j]
        f = first.frequency_hz
        for k, b in enumerate(band_list):
            phase0 = _phase_curve(values(responses[k], name), unwrap)
            colour = "tab:blue" if len(band_list) == 1 else colours[k % len(colours)]
            lab = "95 % of draws" if len(band_list) == 1 else f"95 % of draws ({labels[k]})"
            _draw_bands(ax_m, ax_p, b, values(b, name), f, phase0, fsel, scale, colour, lab)
        if measured is not None and (name == "apparent_mass" or name in measured.locations):
            sd = None if measured_sd is None else measured_sd.get(name)
            _draw_measured(ax_m, ax_p, measured, values(measured, name), sd, fsel, scale, unwrap)
        for k, (r, lab) in enumerate(zip(responses, labels, strict=True)):
            z = values(r, name)
            sel = fsel(r.frequency_hz)
            line = {"color": colours[k % len(colours)], "lw": 1.2, **(style or {})}
            ax_m.plot(r.frequency_hz[sel], np.abs(z)[sel], label=lab, **line)
            ax_p.plot(r.frequency_hz[sel], scale * _phase_curve(z, unwrap)[sel], label=lab,
                      **line)  # fmt: skip
        title = "normalized apparent mass" if name == "apparent_mass" else _TITLES.get(name, name)
        if errors is not None and name in errors:
            title += f"\n$\\varepsilon$ = {errors[name]:.2f}"
        ax_m.set_title(title, fontsize=9)
        ax_p.set_xlabel("frequency (Hz)")
        if log_frequency:
            for a in (ax_m, ax_p):
                a.set_xscale("log")
        if name == "apparent_mass" and am_frequency_range is not None:
            ax_p.set_xlim(*am_frequency_range)
            ax_m.set_xlim(*am_frequency_range)
        if not unwrap:
            ax_p.set_ylim(-np.pi * scale, np.pi * scale)
        for a in (ax_m, ax_p):
            a.grid(True, lw=0.3)
    grid[0, 0].set_ylabel("modulus (-)")
    grid[1, 0].set_ylabel(f"phase ({phase_unit}{', unwrapped' if unwrap else ', principal value'})")
    grid[0, -1].legend(fontsize=7, loc="best")
    if axes is None and ax is None:
        # titled with the model and the set(s); callers with more to say replace it
        fig.suptitle(f"{first.model_name} {', '.join(labels)}".strip(), fontsize=10)
    return fig


_SET_STYLES = ("-", "--", ":", "-.")


def plot_magnitudes(
    ax: Any,
    curves: Sequence[tuple[str, FrequencyResponse]],
    *,
    prefix: str = "",
    title: str = "",
    log_frequency: bool = False,
    **style: Any,
) -> Any:
    """Magnitudes of every location and of the apparent mass of named sets on one axis.

    ``curves`` are ``(set name, one-set response)`` pairs. A location keeps its colour (the
    apparent mass is black), a set its line style (one set: solid, the apparent mass dashed);
    line labels are ``prefix + set name + location``. ``style`` goes to every location line.
    Returns the Figure of ``ax``.
    """
    one = len(curves) == 1
    for k, (name, r) in enumerate(curves):
        head = f"{prefix}{'' if one else name + ' '}"
        sel = r.frequency_hz > 0 if log_frequency else slice(None)
        ls = _SET_STYLES[k % len(_SET_STYLES)]
        for i, loc in enumerate(r.locations):
            line = {"color": f"C{i}", "ls": ls, **style}
            ax.plot(r.frequency_hz[sel], np.abs(r.transmissibility[sel, i]),
                    label=f"{head}{loc}", **line)  # fmt: skip
        ax.plot(r.frequency_hz[sel], np.abs(r.apparent_mass[sel]), color="k",
                ls="--" if one else ls, label=f"{head}apparent mass")  # fmt: skip
    if log_frequency:
        ax.set_xscale("log")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|transmissibility|, |normalized apparent mass|")
    ax.set_title(title, fontsize=9)
    if one:
        ax.legend(fontsize=7, ncol=2)
    else:  # an overlay: the legend beside the axes, not over the curves
        ax.legend(fontsize=6, ncol=len(curves), loc="upper left", bbox_to_anchor=(1.01, 1))
    return ax.figure


def plot_with_and_without(
    pairs: Sequence[tuple[str, FrequencyResponse, FrequencyResponse]],
    model_name: str = "",
    *,
    log_frequency: bool = False,
) -> Any:
    """``|T|`` of each set without (solid) and with (dashed) a layer, one panel per set on a
    shared y-axis, a location keeping its colour (``pairs``: ``(name, bare, on the layer)``);
    ``log_frequency`` gives logarithmic frequency axes (0 Hz left out).
    Returns the Figure (constrained layout, the legend beside the last panel)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(pairs), figsize=(6.5 * len(pairs), 3.8), sharey=True,
                             layout="constrained", squeeze=False)  # fmt: skip
    for ax, (name, bare, on) in zip(axes[0], pairs, strict=True):
        b = bare.frequency_hz > 0 if log_frequency else slice(None)
        o = on.frequency_hz > 0 if log_frequency else slice(None)
        for i, loc in enumerate(bare.locations):
            ax.plot(bare.frequency_hz[b], np.abs(bare.transmissibility[b, i]), lw=1,
                    color=f"C{i}", label=loc)  # fmt: skip
            ax.plot(on.frequency_hz[o], np.abs(on.transmissibility[o, i]), "--", lw=1,
                    color=f"C{i}")  # fmt: skip
        if log_frequency:
            ax.set_xscale("log")
        ax.set_xlabel("frequency (Hz)")
        ax.set_title(f"{model_name} {name}: without (solid) and with (dashed)", fontsize=9)
    axes[0, 0].set_ylabel("|transmissibility|")
    axes[0, -1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    return fig


def plot_modes_compare(
    curves: Sequence[tuple[str, Any]],
    *,
    ax: Any = None,
    prefix: str = "",
    log_frequency: bool = False,
    **style: Any,
) -> Any:
    """The modes of named sets overlaid: undamped natural frequency per mode (left) and the
    damping ratio of each damped mode against its frequency (right), one marker line per set.

    ``curves`` are ``(set name, ModalResult)`` pairs; line labels are ``prefix + set name``;
    ``log_frequency`` puts the frequencies (the left y-axis, the right x-axis) on a log scale;
    ``style`` goes to every line. ``ax``: one Axes (the natural frequencies only) or a pair.
    Returns the Figure (constrained layout when it is new).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    else:
        axes = list(np.ravel(np.asarray(ax, dtype=object)))[:2]
        fig = axes[0].figure
    markers = ("o", "s", "^", "D", "v")
    for k, (name, m) in enumerate(curves):
        line = {"marker": markers[k % len(markers)], "ms": 4, "lw": 1, "color": f"C{k % 10}",
                **style}  # fmt: skip
        n = np.arange(1, m.natural_frequencies_hz.size + 1)
        axes[0].plot(n, m.natural_frequencies_hz, label=f"{prefix}{name}", **line)
        if len(axes) > 1:
            # markers only: the damped modes of two sets do not pair up by order
            axes[1].plot(m.damped_natural_frequencies_hz, m.damping_ratios,
                         label=f"{prefix}{name}", **{**line, "ls": "none"})  # fmt: skip
    first = curves[0][1]
    axes[0].set_xlabel("mode")
    axes[0].set_ylabel("undamped natural frequency (Hz)")
    axes[0].set_title(f"{first.model_name}: natural frequencies of {len(curves)} sets", fontsize=9)
    if log_frequency:
        axes[0].set_yscale("log")
    axes[0].legend(fontsize=7)
    if len(axes) > 1:
        axes[1].set_xlabel("damped natural frequency (Hz)")
        axes[1].set_ylabel("damping ratio (-)")
        axes[1].set_title("damping ratio of each damped mode", fontsize=9)
        if log_frequency:
            axes[1].set_xscale("log")
        axes[1].legend(fontsize=7)
    for a in axes:
        a.grid(True, lw=0.3)
    return fig


def plot_exposure_compare(
    results: Sequence[tuple[str, Any]] | Mapping[str, Any],
    *,
    ax: Any = None,
    prefix: str = "",
    **style: Any,
) -> Any:
    """The exposure of named sets side by side: a_w (r.m.s.) and MTVV per location, one bar
    per set in each group, on one shared y-scale (so that the sets compare by eye).

    ``results`` are ``(name, ExposureResult)`` pairs or a mapping name -> result (the same
    locations and weighting each). ``ax``: one Axes (a_w only) or a pair. Bar labels are
    ``prefix + name``; ``style`` goes to the bars. Returns the Figure (constrained layout when
    it is new).
    """
    import matplotlib.pyplot as plt

    from biodyn.errors import BiodynError

    pairs = list(results.items()) if isinstance(results, Mapping) else list(results)
    if not pairs:
        raise BiodynError("plot_exposure_compare needs at least one exposure result")
    first = pairs[0][1]
    for name, r in pairs[1:]:
        if tuple(r.locations) != tuple(first.locations) or r.weighting != first.weighting:
            raise BiodynError(
                f"{name!r}: locations {', '.join(r.locations)} weighted {r.weighting}; expected "
                f"{', '.join(first.locations)} weighted {first.weighting} like {pairs[0][0]!r}"
            )
    if ax is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True, layout="constrained")
    else:
        axes = list(np.ravel(np.asarray(ax, dtype=object)))[:2]
        fig = axes[0].figure
        if len(axes) > 1:
            axes[1].sharey(axes[0])
    x = np.arange(len(first.locations))
    width = 0.8 / len(pairs)
    panels = (("rms_ms2", "$a_w$ (r.m.s.)"), ("mtvv_ms2", "MTVV (1 s)"))
    for a, (key, title) in zip(axes, panels, strict=False):
        for k, (name, r) in enumerate(pairs):
            a.bar(x + (k - (len(pairs) - 1) / 2) * width, getattr(r, key), width,
                  label=f"{prefix}{name}", **{"color": f"C{k % 10}", **style})  # fmt: skip
        a.set_xticks(x, first.locations)
        a.set_title(title, fontsize=9)
        a.grid(True, axis="y", lw=0.3)
    axes[0].set_ylabel(f"{first.weighting}-weighted acceleration (m/s$^2$)")
    axes[-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    src = first.record_source.split(":")[0].rsplit("/", 1)[-1] if first.record_source else ""
    synthetic = " (SYNTHETIC record)" if "synthetic" in first.record_source.lower() else ""
    head = f"{first.model_name}: exposure of {len(pairs)} sets to {src or 'the record'}{synthetic}"
    if ax is None:
        fig.suptitle(head, fontsize=10)
    else:
        axes[0].set_title(f"{head}: {panels[0][1]}", fontsize=9)
    return fig
