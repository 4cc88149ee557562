"""The exposure section's verdicts, uncertainty bands and transmission factors (``biodyn report``).

Called by :func:`biodyn.report._exposure_section` after its table of exposure values, with the
results it computed; adds, from the same record and the same library functions as ``biodyn
exposure``:

- with ``duration_h``: the Directive 2002/44/EC daily exposure per set, variant and location
  (:func:`biodyn.vibration.directive.directive_verdict`): basis, A(8), VDV of the day, and whether
  it exceeds the action or limit value. The record is one (vertical) axis, so the basis is that
  axis (``z (k=1)``; with ``Wh`` the hand-arm rule on that axis alone); the horizontal axes are
  not in the record, which the page says;
- with ``n`` (and ``sd``, or ``from_fit``): the distribution of A(8) and of the day's VDV over
  ``n`` parameter draws (:func:`biodyn.uncertainty.exposure_mc.exposure_uncertainty`, seeded with
  the report's seed): median, 5-95 % and the share of draws above the action and limit values;
- with a ``[layer]``: the footwear transmission factor per set and location, ``a_w`` with the layer
  over ``a_w`` without on this record (as ``biodyn design-layer`` reports it).

Configuration keys of ``[exposure]`` read here: ``n`` (2..10000), ``sd`` (default 0.2),
``from_fit`` (a ``biodyn fit --json`` file, relative to the configuration).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from biodyn.errors import BiodynError
from biodyn.report_sections import _findings, _table

__all__ = ["MAX_EXPOSURE_DRAWS", "check_exposure_config", "exposure_extras"]

#: most exposure draws a report runs (a page; `biodyn exposure --n` for a campaign)
MAX_EXPOSURE_DRAWS = 10_000
#: weightings the Directive's whole-body rule applies to (ISO 2631-1 health) and hand-arm's
_WHOLE_BODY_W = ("Wk", "Wd")


def check_exposure_config(p: Path, value: Mapping[str, Any]) -> None:
    """One-line errors for the uncertainty keys of ``[exposure]``, before any work."""
    n = value.get("n")
    if n is not None and not 2 <= n <= MAX_EXPOSURE_DRAWS:
        raise BiodynError(f"{p}: [exposure] n must be 2..{MAX_EXPOSURE_DRAWS}; got {n}")
    if n is not None and value.get("duration_h") is None:
        raise BiodynError(
            f"{p}: [exposure] n (exposure with uncertainty) needs duration_h, the daily exposure "
            "in hours, for A(8) and the VDV of the day"
        )
    sd = value.get("sd")
    if sd is not None and not sd >= 0:
        raise BiodynError(f"{p}: [exposure] sd must be a relative SD >= 0; got {sd}")
    if value.get("duration_h") is not None and not value["duration_h"] > 0:
        raise BiodynError(
            f"{p}: [exposure] duration_h must be a positive number of hours; got "
            f"{value['duration_h']}"
        )
    if ("sd" in value or "from_fit" in value) and n is None:
        raise BiodynError(f"{p}: [exposure] sd and from_fit describe the draws of n: give n")


def exposure_extras(
    st: Any, record: Any, weighting: str, duration_h: float | None,
    results: Sequence[tuple[str, str, Any, Any, Any]],
) -> list[str]:  # fmt: skip
    """The verdict, uncertainty and transmission-factor parts of the exposure section.

    ``results``: ``(set name, variant, model, parameters, ExposureResult)`` for every set and
    variant (``"no layer"``, ``"layer"``) of the section's table.
    """
    body: list[str] = []
    if duration_h is not None:
        body += _verdicts(weighting, float(duration_h), results)
    if st.cfg.exposure.get("n") is not None:
        body += _uncertainty(st, record, weighting, float(duration_h or 0.0), results)
    if any(tag == "layer" for _, tag, *_ in results):
        body += _transmission(weighting, record, results)
    return body


def _verdicts(weighting: str, dur: float, results: Sequence[tuple[str, str, Any, Any, Any]]) -> list[str]:  # fmt: skip
    from biodyn.vibration.directive import HAND_ARM, WHOLE_BODY, directive_verdict

    if weighting not in (*_WHOLE_BODY_W, "Wh"):
        return [
            f'<p class="note">No Directive 2002/44/EC verdict: the Directive\'s values are for the '
            f"whole-body weightings (Wk, Wd) and the hand-arm weighting (Wh), not {weighting}.</p>"
        ]
    hand = weighting == "Wh"
    rows, over = [], []
    for name, tag, _, _, res in results:
        for i, loc in enumerate(res.locations):
            v = directive_verdict(
                {"z": float(res.a8_ms2[i])}, {"z": float(res.vdv_exposure_ms175[i])},
                hand_arm=hand,
            )  # fmt: skip
            vdv = "" if v["vdv_ms175"] is None else float(v["vdv_ms175"])
            rows.append([name, tag, loc, v["basis"], float(v["a8_ms2"]), vdv,
                         _yes(v["exceeds_action"]), _yes(v["exceeds_limit"])])  # fmt: skip
            if v["exceeds_action"]:
                over.append(f"{name} ({tag}) {loc}")
    values = HAND_ARM if hand else WHOLE_BODY
    rule = (
        f"hand-arm, Article 3(1): action {values['a8_action']:g}, limit {values['a8_limit']:g} "
        "m/s2 A(8)"
        if hand
        else f"whole-body, Article 3(2): action {values['a8_action']:g} m/s2 A(8) or "
        f"{values['vdv_action']:g} m/s1.75, limit {values['a8_limit']:g} m/s2 or "
        f"{values['vdv_limit']:g} m/s1.75"
    )
    cols = ["set", "variant", "location", "basis", f"A(8) for {dur:g} h (m/s2)",
            "VDV of the day (m/s1.75)", "exceeds action", "exceeds limit"]  # fmt: skip
    return [
        "<h3>Directive 2002/44/EC verdicts</h3>",
        _table(cols, rows, f"Daily exposure and verdicts ({rule})"),
        '<p class="note">The record is one axis, vertical: the basis is that axis (k = 1); the '
        "Directive takes the highest of 1.4 A_x(8), 1.4 A_y(8) and A_z(8), so horizontal "
        "vibration not in this record could raise it (biodyn exposure --axes x,y,z).</p>",
        _findings(
            [f"above the action value: {', '.join(over)}"]
            if over
            else ["no location of any set reaches the action value on this record"]
        ),
    ]


def _yes(b: bool) -> str:
    return "yes" if b else "no"


def _uncertainty(
    st: Any, record: Any, weighting: str, dur: float,
    results: Sequence[tuple[str, str, Any, Any, Any]],
) -> list[str]:  # fmt: skip
    from biodyn.uncertainty.exposure_mc import exposure_uncertainty

    ex = st.cfg.exposure
    n, sd, fit = int(ex["n"]), float(ex.get("sd", 0.2)), ex.get("from_fit")
    if fit is not None:
        q = Path(str(fit))  # relative to the configuration file, as every file it names
        fit = str(q if q.is_absolute() or not st.cfg.config_file else Path(st.cfg.base_dir) / q)
        digest = hashlib.sha256(Path(fit).read_bytes()).hexdigest()
        st.provenance.append(("exposure draws: fit", f"{fit} sha256 {digest}"))
    rows = []
    how = ""
    for name, tag, mdl, prm, _ in results:
        u = exposure_uncertainty(mdl, record, prm, n=n, sd=sd, seed=st.cfg.seed,
                                 weighting=weighting, duration_h=dur, fit=fit)  # fmt: skip
        how = f"relative SD {sd:g}" if u["sd"] is not None else u["draws"]
        for loc, v in u["locations"].items():
            a, d = v["a8_ms2"], v["vdv_exposure_ms175"]
            rows.append([name, tag, loc, a["median"], a["p05"], a["p95"], d["median"], d["p05"],
                         d["p95"], v["p_exceeds_action"], v["p_exceeds_limit"]])  # fmt: skip
    cols = ["set", "variant", "location", "A(8) median", "A(8) 5 %", "A(8) 95 %", "VDV median",
            "VDV 5 %", "VDV 95 %", "P(> action)", "P(> limit)"]  # fmt: skip
    return [
        "<h3>Exposure with uncertainty</h3>",
        _table(
            cols,
            rows,
            f"A(8) (m/s2) and VDV of the day (m/s1.75) over {n} parameter draws "
            f"({how}, seed {st.cfg.seed}), {dur:g} h a day; P: share of draws above the "
            "Directive's whole-body value (A(8) or VDV)",
        ),
        "<p class=\"note\">The draws' A(8) is by Parseval's theorem, the record taken as one period "
        "of a periodic vibration; the A(8) of the tables above starts the foot at rest. On a short "
        "record the two differ by the foot's start-up transient (falling as 1 / record length; "
        "see docs/exposure.md). The draws' VDV is the causal weighting filter's from rest.</p>",
    ]


def exposure_side_by_side(
    weighting: str, record: Any, results: Sequence[tuple[str, str, Any, Any, Any]]
) -> list[str]:
    """a_w of every set and variant side by side, a row per location, with the differences a
    reader compares: the second set minus the first (without the layer) and, per set, the
    layer minus no layer."""
    keys = [(name, tag) for name, tag, *_ in results]
    res = {(name, tag): r for name, tag, _, _, r in results}
    names = list(dict.fromkeys(name for name, _ in keys))
    layered = any(tag == "layer" for _, tag in keys)
    cols = ["location"] + [f"{n} ({t})" if layered else n for n, t in keys]
    diffs: list[tuple[str, tuple[str, str], tuple[str, str]]] = []
    if len(names) >= 2:
        diffs.append((f"{names[1]} - {names[0]}", (names[1], "no layer"), (names[0], "no layer")))
    if layered:
        diffs += [(f"{n}: layer - no layer", (n, "layer"), (n, "no layer")) for n in names]
    cols += [d[0] for d in diffs]
    locations = res[keys[0]].locations
    rows = []
    for i, loc in enumerate(locations):
        row: list[Any] = [loc] + [float(res[k].rms_ms2[i]) for k in keys]
        row += [float(res[a].rms_ms2[i] - res[b].rms_ms2[i]) for _, a, b in diffs]
        rows.append(row)
    return [_table(cols, rows, f"a_w side by side (m/s2), {weighting}-weighted, {record.source}")]


def _direction(name: str, tf: Sequence[float]) -> str:
    """Whether the layer raises or lowers a_w, said over all foot locations (a factor above 1
    raises it: a mat can amplify near its own resonance)."""
    up = sum(t > 1.0 for t in tf)
    if up == len(tf):
        return f"the layer raises a_w at every location for {name}"
    if up == 0:
        return f"the layer lowers a_w at every location for {name}"
    return f"the layer raises a_w at {up} of {len(tf)} locations for {name}"


def _transmission(
    weighting: str, record: Any, results: Sequence[tuple[str, str, Any, Any, Any]]
) -> list[str]:
    bare = {name: res for name, tag, _, _, res in results if tag == "no layer"}
    rows, findings = [], []
    for name, tag, _, _, res in results:
        if tag != "layer" or name not in bare:
            continue
        b = bare[name]
        for i, loc in enumerate(res.locations):
            if loc == "plate":
                continue
            rows.append([name, loc, float(b.rms_ms2[i]), float(res.rms_ms2[i]),
                         float(res.rms_ms2[i] / b.rms_ms2[i])])  # fmt: skip
        tf = [float(r[4]) for r in rows if r[0] == name]
        locs = [r[1] for r in rows if r[0] == name]
        lo, hi = min(range(len(tf)), key=tf.__getitem__), max(range(len(tf)), key=tf.__getitem__)
        findings.append(_direction(name, tf))
        findings.append(
            f"for {name} the layer passes {tf[lo]:.3g} of the {weighting}-weighted a_w at the "
            f"{locs[lo]} (least) and {tf[hi]:.3g} at the {locs[hi]} (most)"
        )
    return [
        "<h3>Footwear transmission factors</h3>",
        _table(
            [
                "set",
                "location",
                "a_w without (m/s2)",
                "a_w with the layer (m/s2)",
                "transmission factor",
            ],
            rows,
            f"a_w with the layer over a_w without, {weighting}-weighted, on {record.source} "
            "(the analogue of a seat's SEAT value; below 1: the layer attenuates)",
        ),
        _findings(findings),
    ]
