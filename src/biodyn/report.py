"""A study as one self-contained HTML page a reader can trust.

:func:`build_report` runs the sections a study asks for and returns the page: every figure is
an inline PNG (``data:`` URI), there are no scripts, fonts or other external resources, and
every number carries its provenance: the model file and every parameter or data file with
their sha256, the biodyn and library versions, the seed and the command line. The page is
tested in a real headless Chromium (no console messages, figures rendered).

The study is described by a :class:`ReportConfig`, from a TOML file (``biodyn report
CONFIG.toml``) or from the command line's standard study (``biodyn report fas7 --params
beta``: model drawing, responses, modes, absorbed power and exposure to the example record).

Configuration file (every table and key optional; a file without ``[report]`` reports fas7's
default set with the five standard sections)::

    [report]
    title = "fas7 on a mat"           # optional
    model = "fas7"                    # built-in name or model file
    params = ["alpha", "beta"]        # set names or parameter files
    seed = 0
    sections = ["model", "responses", "modes", "power", "exposure"]  # default: these five

    [frequency]                       # grid of responses and power (Hz)
    fmin = 1.0
    fmax = 200.0
    df = 1.0

    [layer]                           # adds a layer comparison (and exposure with the layer)
    stiffness = 5e4
    damping = 200.0
    mass = 0.5

    [exposure]
    record = "plate.csv"              # default: the shipped SYNTHETIC example record
    weighting = "Wk"
    duration_h = 4.0                  # adds the Directive 2002/44/EC verdicts
    n = 200                           # with duration_h: A(8)/VDV bands over n draws (sd = 0.2,
                                      # or from_fit = "fit.json"); biodyn.report_exposure

    [montecarlo]                      # section "montecarlo"
    n = 200
    sd = 0.2

    [fit]                             # section "fit"
    data = "curves.csv"
    weights = "alpha"
    maxiter = 30                      # also popsize, ls_max_nfev (least-squares budget)

    [walking]                         # section "walking"
    record = "grf.csv"                # default: the shipped real walking record
    time_column = 1                   # columns count from 1, as everywhere in biodyn
    force_column = 2
    max_strides = 3
    window = [534.0, 541.0]           # optional: the part of the record fitted (s)
    whole_record = true               # also the whole-window fits (default true)
    form = "fourier"
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import html
import platform
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from biodyn.errors import BiodynError

__all__ = ["ReportConfig", "build_report", "load_config", "write_report"]

SECTIONS = (
    "model",
    "responses",
    "modes",
    "power",
    "layer",
    "exposure",
    "montecarlo",
    "fit",
    "walking",
)
STANDARD = ("model", "responses", "modes", "power", "exposure")


@dataclass(frozen=True)
class ReportConfig:
    """What a report contains (see the module docstring for the file form)."""

    model: str = "fas7"
    params: tuple[str, ...] = ()
    title: str = ""
    seed: int = 0
    sections: tuple[str, ...] = STANDARD
    frequency: tuple[float, float, float] = (1.0, 200.0, 1.0)
    layer: tuple[float, float, float] | None = None
    exposure: Mapping[str, Any] = field(default_factory=dict)
    montecarlo: Mapping[str, Any] = field(default_factory=dict)
    fit: Mapping[str, Any] = field(default_factory=dict)
    walking: Mapping[str, Any] = field(default_factory=dict)
    config_file: str = ""
    base_dir: str = "."


_NUM = (int, float)
#: most Monte Carlo draws a report runs (a page, not a campaign: use `biodyn montecarlo`)
MAX_REPORT_DRAWS = 100_000
#: every key of the configuration file and the TOML types it accepts
_TYPES: dict[str, dict[str, tuple[type, ...]]] = {
    "report": {
        "title": (str,),
        "model": (str,),
        "params": (str, list),
        "seed": (int,),
        "sections": (str, list),
    },
    "frequency": {"fmin": _NUM, "fmax": _NUM, "df": _NUM},
    "layer": {"stiffness": _NUM, "damping": _NUM, "mass": _NUM},
    "exposure": {
        "record": (str,),
        "weighting": (str,),
        "duration_h": _NUM,
        "channel": (str, int),
        "n": (int,),
        "sd": _NUM,
        "from_fit": (str,),
    },
    "montecarlo": {"n": (int,), "sd": _NUM},
    "fit": {
        "data": (str,),
        "weights": (str,),
        "maxiter": (int,),
        "popsize": (int,),
        "ls_max_nfev": (int,),
    },
    "walking": {
        "record": (str,),
        "max_strides": (int,),
        "form": (str,),
        "window": (list,),
        "whole_record": (bool,),
        "time_column": (int,),
        "force_column": (int,),
    },
}
_KEYS = {table: set(keys) for table, keys in _TYPES.items()}
_TYPE_NAMES = {str: "a string", int: "an integer", float: "a number", list: "a list",
               bool: "true or false"}  # fmt: skip


def _check_types(p: Path, table: str, value: Mapping[str, Any]) -> None:
    """One-line error for a key of the wrong TOML type (before any work is done)."""
    for key, v in value.items():
        want = _TYPES[table][key]
        ok = isinstance(v, want) and not (isinstance(v, bool) and bool not in want)
        if not ok:
            shown = (float,) if float in want else want  # an int is a number too
            names = " or ".join(_TYPE_NAMES[t] for t in shown)
            raise BiodynError(f"{p}: [{table}] {key} must be {names}; got {v!r}")
    window = value.get("window") if table == "walking" else None
    if window is not None and not (
        len(window) == 2 and all(isinstance(x, _NUM) and not isinstance(x, bool) for x in window)
    ):
        raise BiodynError(f"{p}: [walking] window must be [t0, t1] in seconds; got {window!r}")
    n = value.get("n") if table == "montecarlo" else None
    if n is not None and not 2 <= n <= MAX_REPORT_DRAWS:  # a page, not a campaign
        raise BiodynError(f"{p}: [montecarlo] n must be 2..{MAX_REPORT_DRAWS}; got {n}")
    if table == "exposure":  # the keys of the verdicts and uncertainty (biodyn.report_exposure)
        from biodyn.report_exposure import check_exposure_config

        check_exposure_config(p, value)
    if table == "layer":
        missing = [k for k in ("stiffness", "damping", "mass") if k not in value]
        if missing:
            raise BiodynError(
                f"{p}: [layer] needs stiffness (N/m), damping (N s/m) and mass (kg); "
                f"missing {', '.join(missing)}"
            )


def load_config(path: str | Path) -> ReportConfig:
    """Read a report configuration (TOML); relative file names are relative to it."""
    from biodyn.model.schema import read_toml  # kind, size, encoding, depth checked first

    p = Path(path)
    data = read_toml(p, "report configuration")
    for table, value in data.items():
        if table not in _KEYS:
            raise BiodynError(f"{p}: unknown table [{table}]; known: {', '.join(_KEYS)}")
        if not isinstance(value, dict):
            raise BiodynError(f"{p}: [{table}] must be a table")
        unknown = sorted(set(value) - _KEYS[table])
        if unknown:
            raise BiodynError(
                f"{p}: [{table}] has unknown key {unknown[0]!r}; allowed: "
                f"{', '.join(sorted(_KEYS[table]))}"
            )
        _check_types(p, table, value)
    rep = data.get("report", {})
    params = rep.get("params", [])
    params = [params] if isinstance(params, str) else list(params)
    sections_in = rep.get("sections", STANDARD)
    # a single section may be given as a string (not split into letters)
    sections = (sections_in,) if isinstance(sections_in, str) else tuple(sections_in)
    bad = [s for s in sections if s not in SECTIONS]
    if bad:
        raise BiodynError(f"{p}: unknown section {bad[0]!r}; known: {', '.join(SECTIONS)}")
    fr = data.get("frequency", {})
    lay = data.get("layer")
    if lay is not None and "layer" not in sections:
        sections = (*sections, "layer")
    for t in ("montecarlo", "fit", "walking"):
        if t in data and t not in sections:
            sections = (*sections, t)
    return ReportConfig(
        model=str(rep.get("model", "fas7")),
        params=tuple(str(x) for x in params),
        title=str(rep.get("title", "")),
        seed=int(rep.get("seed", 0)),
        sections=sections,
        frequency=(
            float(fr.get("fmin", 1.0)),
            float(fr.get("fmax", 200.0)),
            float(fr.get("df", 1.0)),
        ),
        layer=None
        if lay is None
        else (float(lay["stiffness"]), float(lay["damping"]), float(lay["mass"])),
        exposure=data.get("exposure", {}),
        montecarlo=data.get("montecarlo", {}),
        fit=data.get("fit", {}),
        walking=data.get("walking", {}),
        config_file=str(p),
        base_dir=str(p.parent),
    )


# ---------------------------------------------------------------------------- helpers
def _sha256(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _pre(text: str) -> str:
    return f"<pre>{html.escape(text)}</pre>"


def _resolve(cfg: ReportConfig, name: str) -> str:
    """A file named in the configuration, relative to the configuration file."""
    p = Path(name)
    if not p.is_absolute() and cfg.config_file:
        p = Path(cfg.base_dir) / p
    return str(p)


from biodyn.report_sections import (  # noqa: E402 - the comparing sections and the helpers
    _figure,
    _layer_section,
    _responses_section,
    _table,
)

_CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0;font-size:.85em}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#f2f2f2}
caption{text-align:left;font-weight:bold;padding:2px 0}
figure{margin:.8em 0}img{max-width:100%;height:auto}
figcaption{font-size:.85em;color:#555}pre{background:#f7f7f7;padding:.5em;overflow-x:auto;
font-size:.8em}.prov td{text-align:left;font-family:monospace;font-size:.95em}
.note{font-size:.85em;color:#555}
.findings{background:#f4f8ff;border-left:3px solid #4a7bd0;padding:.4em 1.4em}
.notes{font-size:.8em;color:#555}
"""


# ---------------------------------------------------------------------------- the page
@dataclass
class _Study:
    """What every section reads: the model, the parameter sets, the grid, the optional layer,
    and the provenance rows the sections add to (in section order)."""

    cfg: ReportConfig
    model: Any
    model_file: str
    sets: list[Any]
    f: np.ndarray
    df: float
    provenance: list[tuple[str, str]]
    layered: Any = None

    def on_layer(self, s: Any) -> Any:
        """The parameters of set ``s`` on the layered model."""
        if self.layered is None or self.cfg.layer is None:  # pragma: no cover - layer only
            raise BiodynError("no [layer] in the report configuration")
        if s.set_name in self.layered.parameter_set_names:
            return self.layered.parameters(s.set_name)
        lk, lc, _ = self.cfg.layer
        return np.concatenate([np.asarray(s), [lk, lc]])


def _study(cfg: ReportConfig, command_line: str) -> _Study:
    """Load the model and the sets, check the grid, start the provenance, build the layer."""
    import matplotlib
    import scipy

    from biodyn._version import __version__
    from biodyn.model import add_layer
    from biodyn.models import builtin_path, get

    # a model file is relative to the configuration file (resolved before it is read)
    model_file = _resolve(cfg, cfg.model) if cfg.model.endswith(".toml") else ""
    model = get(model_file or cfg.model)
    model_file = model_file or str(builtin_path(cfg.model))
    names = cfg.params or ((model.default_set,) if model.default_set else ())
    if not names:
        raise BiodynError(f"model {model.name} has no default parameter set; give --params")
    sets = []
    provenance: list[tuple[str, str]] = [
        ("biodyn", __version__),
        (
            "python / numpy / scipy / matplotlib",
            f"{platform.python_version()} / {np.__version__} "
            f"/ {scipy.__version__} / {matplotlib.__version__}",
        ),
        ("command line", command_line or "(Python API)"),
        ("generated (UTC)", _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S")),
        ("seed", str(cfg.seed)),
        ("model", f"{model.name}: {model_file}"),
        ("model file sha256", _sha256(model_file)),
    ]
    if cfg.config_file:
        provenance.append(("configuration", f"{cfg.config_file} sha256 {_sha256(cfg.config_file)}"))
    for n in names:
        if n in model.parameter_set_names:
            p = model.parameters(n)
            provenance.append(
                (f"parameters {n}", f"set {n} of {model_file} ({model.parameter_set(n).source})")
            )
        else:
            path = _resolve(cfg, n)
            if not Path(path).is_file():
                known = ", ".join(model.parameter_set_names)
                raise BiodynError(
                    f"--params {n!r} is neither a set of {model.name} ({known}) nor a file"
                )
            p = model.parameters(Path(path))
            provenance.append((f"parameters {p.set_name}", f"{path} sha256 {_sha256(path)}"))
        sets.append(p)

    f0, f1, df = cfg.frequency
    if not (0 <= f0 < f1 and df > 0):
        raise BiodynError(f"frequency grid needs 0 <= fmin < fmax and df > 0; got {cfg.frequency}")
    f = f0 + df * np.arange(int(np.floor((f1 - f0) / df + 1e-9)) + 1)
    layered = None
    if cfg.layer is not None:
        lk, lc, lm = cfg.layer
        layered = add_layer(model, stiffness=lk, damping=lc, mass=lm, source="report [layer]")
    return _Study(cfg, model, model_file, sets, f, df, provenance, layered)


def _model_section(st: _Study) -> list[str]:
    """The model drawing and the parameter table."""
    from biodyn.plots.vibration import plot_model

    model, sets = st.model, st.sets
    body: list[str] = []
    body.append("<h2>Model</h2>")
    body.append(f"<p>{html.escape(model.description)}</p>")
    body.append(_figure(plot_model(model, sets[0]), f"{model.name} in its static posture"))
    # each distinct source once, as a numbered note (not the same long text on every row)
    notes: dict[str, int] = {}
    rows = []
    for i, n in enumerate(model.parameter_names):
        marks = []
        for src in dict.fromkeys(sd.sources[i] for sd in sets):
            marks.append(str(notes.setdefault(src, len(notes) + 1)))
        rows.append(
            [n, sets[0].units[i], *(float(np.asarray(sd)[i]) for sd in sets), ", ".join(marks)]
        )
    body.append(
        _table(
            ["parameter", "unit", *(sd.set_name for sd in sets), "source (note)"],
            rows,
            "Parameter values",
        )
    )
    body.append(
        '<ol class="notes">'
        + "".join(f"<li>{html.escape(src or 'not given')}</li>" for src in notes)
        + "</ol>"
    )
    return body


def _modes_section(st: _Study) -> list[str]:
    """Damped modes of each set: table and mode shapes."""
    from biodyn.vibration.modal import modes

    model, sets = st.model, st.sets
    body: list[str] = []
    body.append("<h2>Modes</h2>")
    rows = []
    found = {}
    for s in sets:
        m = found[s.set_name] = modes(model, s)
        for j, (fd, z) in enumerate(
            zip(m.damped_natural_frequencies_hz, m.damping_ratios, strict=True)
        ):
            rows.append([s.set_name, j + 1, float(fd), float(z)])
        body.append(_figure(m.plot(), f"{model.name} {s.set_name}: undamped mode shapes"))
    if len(found) > 1:  # the sets' modes overlaid on shared axes
        from biodyn.plots.vibration import plot_modes_compare

        body.append(_figure(plot_modes_compare(list(found.items())),
                            f"{model.name} {', '.join(found)}: modes compared"))  # fmt: skip
    body.append(
        _table(
            ["set", "mode", "damped natural frequency (Hz)", "damping ratio"],
            rows,
            "Damped modes",
        )
    )
    return body


def _power_section(st: _Study) -> list[str]:
    """Absorbed power per element of each set: the sets overlaid on shared axes (two sets or
    more), each set's stacked shares, and the table."""
    from biodyn.vibration.power import absorbed_power

    model, sets, f_pos = st.model, st.sets, st.f[st.f > 0]
    body: list[str] = []
    body.append("<h2>Absorbed power</h2>")
    if len(sets) > 1:  # one element one colour, one set one line style, on one power axis
        both = absorbed_power(model, f_pos, {s.set_name: s for s in sets})
        names = ", ".join(s.set_name for s in sets)
        body.append(_figure(both.plot(), f"{model.name} {names}: power absorbed per element"))
    rows = []
    for s in sets:
        pw = absorbed_power(model, f_pos, s)
        body.append(
            _figure(
                pw.plot(kind="stacked"),
                f"{model.name} {s.set_name}: power absorbed per element (stacked shares; "
                "the elements under 5 % again on a log axis)",
            )
        )
        total = pw.power.sum(axis=0)
        share = total / total.sum()
        rows.append([s.set_name, *(f"{100 * x:.2f} %" for x in share)])
    body.append(
        _table(
            ["set", *model.element_names],
            rows,
            "Share of the absorbed power per element (sum over the grid)",
        )
    )
    return body


def _exposure_section(st: _Study) -> list[str]:
    """Weighted exposure of each set (and on the layer) to the record."""
    cfg, model, sets, layered, provenance = st.cfg, st.model, st.sets, st.layered, st.provenance
    on_layer = st.on_layer
    body: list[str] = []
    from biodyn.vibration.exposure import example_record, exposure, read_acceleration

    body.append("<h2>Exposure</h2>")
    ex = cfg.exposure
    if "record" in ex:
        path = _resolve(cfg, str(ex["record"]))
        chan = ex.get("channel")  # a label, or a channel number counted from 1
        record = read_acceleration(path, channel=None if chan is None else str(chan))
        provenance.append(("exposure record", f"{path} sha256 {record.sha256}"))
    else:
        record = example_record()
        from biodyn.data import data_path
        from biodyn.vibration.exposure import EXAMPLE_FILE

        provenance.append(
            ("exposure record", f"{record.source} sha256 {_sha256(data_path(EXAMPLE_FILE))}")
        )
    weighting = str(ex.get("weighting", "Wk"))
    dur = ex.get("duration_h")
    rows, done = [], []
    drawn: dict[str, Any] = {}  # every set and variant: one figure, one y-scale
    for s in sets:
        variants: list[tuple[str, Any, Any]] = [("no layer", model, s)]
        if layered is not None:
            variants.append(("layer", layered, on_layer(s)))
        for tag, mdl, prm in variants:
            res = exposure(
                mdl, record, prm, weighting=weighting, duration_h=dur, params_label=s.set_name
            )
            done.append((s.set_name, tag, mdl, prm, res))
            for i, loc in enumerate(res.locations):
                row = [
                    s.set_name,
                    tag,
                    loc,
                    float(res.rms_ms2[i]),
                    float(res.mtvv_ms2[i]),
                    float(res.vdv_ms175[i]),
                ]
                if res.a8_ms2 is not None:
                    row.append(float(res.a8_ms2[i]))
                rows.append(row)
            drawn[f"{s.set_name} ({tag})" if layered is not None else s.set_name] = res
    from biodyn.plots.vibration import plot_exposure_compare

    body.append(
        _figure(
            plot_exposure_compare(drawn),
            f"{model.name} {', '.join(drawn)}: {weighting}-weighted exposure on one scale",
        )
    )
    from biodyn.report_exposure import exposure_side_by_side

    body += exposure_side_by_side(weighting, record, done)
    cols = ["set", "variant", "location", "a_w (m/s2)", "MTVV (m/s2)", "VDV (m/s1.75)"]
    if dur is not None:
        cols.append(f"A(8) for {float(dur):g} h (m/s2)")
    body.append(
        _table(
            cols,
            rows,
            f"{weighting}-weighted exposure (ISO 2631-1:1997 6.1, 6.3.1, 6.3.2) to {record.source}",
        )
    )
    from biodyn.report_exposure import exposure_extras  # verdicts, uncertainty, transmission

    body += exposure_extras(st, record, weighting, dur, done)
    body.append('<p class="note">A record labelled SYNTHETIC is not a measurement.</p>')
    return body


def _montecarlo_section(st: _Study) -> list[str]:
    """Monte Carlo envelope of each set's responses."""
    cfg, model, sets = st.cfg, st.model, st.sets
    body: list[str] = []
    from biodyn.plots.fitting import plot_monte_carlo
    from biodyn.uncertainty.montecarlo import monte_carlo

    mc_cfg = cfg.montecarlo
    body.append("<h2>Monte Carlo</h2>")
    for s in sets:
        mc = monte_carlo(
            model,
            s,
            n=int(mc_cfg.get("n", 100)),
            sd=float(mc_cfg.get("sd", 0.2)),
            seed=cfg.seed,
            label=s.set_name,
        )
        body.append(
            _figure(plot_monte_carlo(mc), f"{model.name} {s.set_name}: {mc.n} Monte Carlo draws")
        )
    body.append(f'<p class="note">Draws seeded with {cfg.seed}.</p>')
    return body


def _fit_section(st: _Study) -> list[str]:
    """A fit to measured curves from the first set."""
    cfg, model, sets, provenance = st.cfg, st.model, st.sets, st.provenance
    body: list[str] = []
    from biodyn.fitting.identification import fit
    from biodyn.io.curves import read_curves
    from biodyn.plots.fitting import plot_fit

    fc = cfg.fit
    if "data" not in fc:
        raise BiodynError("the fit section needs [fit] data = 'curves.csv'")
    path = _resolve(cfg, str(fc["data"]))
    curves = read_curves(path)
    provenance.append(("fit data", f"{path} sha256 {_sha256(path)}"))
    settings: dict[str, Any] = {
        "weights": str(fc.get("weights", "alpha")),
        "maxiter": int(fc.get("maxiter", 30)),
        "popsize": int(fc.get("popsize", 4)),
        "ls_max_nfev": int(fc.get("ls_max_nfev", 60)),
    }
    provenance.append(
        (
            "fit settings",
            f"start {sets[0].set_name}, seed {cfg.seed}, "
            + ", ".join(f"{k} {v}" for k, v in settings.items()),
        )
    )
    fit_res = fit(
        model,
        curves,
        settings["weights"],
        start=sets[0],
        seed=cfg.seed,
        maxiter=settings["maxiter"],
        popsize=settings["popsize"],
        ls_max_nfev=settings["ls_max_nfev"],
    )
    body.append("<h2>Fit</h2>")
    kind = "SYNTHETIC curves" if curves.synthetic else "curves"
    body.append(
        f"<p>Fit of {html.escape(model.name)} to the {kind} of "
        f"{html.escape(Path(path).name)}, started from {html.escape(sets[0].set_name)} "
        f"(differential evolution seeded with {cfg.seed}, then least squares).</p>"
    )
    body.append(
        _figure(
            plot_fit(fit_res, model, curves),
            f"{model.name}: fit to {Path(path).name} ({kind})",
        )
    )
    body.append(_pre(fit_res.summary()))
    return body


def _walking_section(st: _Study) -> list[str]:
    """walk7's motive forces fitted to a walking force record."""
    cfg, provenance = st.cfg, st.provenance
    body: list[str] = []
    from biodyn.plots.walking import plot_fit as plot_walk_fit
    from biodyn.plots.walking import plot_force_profiles_gait, plot_strides
    from biodyn.walking.api import fit_motive_forces, read_grf

    wk = cfg.walking
    if "record" in wk:
        path = _resolve(cfg, str(wk["record"]))
    else:
        from biodyn.data import walking_grf_path

        path = str(walking_grf_path())
    if not Path(path).is_file():
        raise BiodynError(f"[walking] record {path} does not exist; give a force file")
    provenance.append(("walking record", f"{path} sha256 {_sha256(path)}"))
    window = wk.get("window")
    if window is not None and not (
        isinstance(window, list | tuple) and len(window) == 2
    ):  # a one-line error rather than a TypeError deep in the fit
        raise BiodynError(f"[walking] window must be [t0, t1] in seconds; got {window!r}")
    opts: dict[str, Any] = {
        "max_strides": int(wk.get("max_strides", 3)),
        "form": str(wk.get("form", "fourier")),
        "whole_record": bool(wk.get("whole_record", True)),
    }
    if window is not None:
        opts["window"] = (float(window[0]), float(window[1]))
    columns = {
        "time_column": int(wk.get("time_column", 1)),
        "force_column": int(wk.get("force_column", 2)),
    }
    provenance.append(
        (
            "walking fit settings",
            ", ".join(f"{k} {v}" for k, v in {**columns, **opts}.items())
            + " (columns counted from 1)",
        )
    )
    grf = read_grf(path, time_column=columns["time_column"], force_column=columns["force_column"])
    analysis = fit_motive_forces(grf, **opts)
    name = Path(path).name
    body.append("<h2>Walking fit</h2>")
    body.append(
        f"<p>walk7's motive forces fitted stride by stride to the measured vertical force "
        f"of {html.escape(name)} (our fit; see docs/motive_forces.md).</p>"
    )
    body.append(
        _figure(
            plot_walk_fit(analysis.stride_fits[0], record=name),
            f"walk7: measured and simulated T1, first stride of {name}",
        )
    )
    body.append(
        _figure(
            plot_force_profiles_gait(analysis.stride_fits[0], record=name),
            f"walk7: motive forces of the first stride of {name}",
        )
    )
    body.append(_figure(plot_strides(analysis, record=name), f"walk7: per-stride fit to {name}"))
    import json

    data = analysis.to_dict()  # the --json numbers; summary() is text (issue 10)
    keys = [
        ("n_strides", "strides fitted"),
        ("r2", "R^2 (median over strides)"),
        ("rms_error_n", "RMS error (N, median)"),
        ("period_s", "stride period (s, median)"),
        ("next_stride_r2", "next-stride prediction R^2 (median)"),
        ("max_motive_force_over_body_weight", "largest motive force (body weights)"),
        ("body_mass_kg", "body mass of the model (kg)"),
    ]
    body.append(
        _table(
            ["quantity", "value"],
            [[label, data[k]] for k, label in keys if data.get(k) is not None],
            f"walk7 motive-force fit to {name} (ours; biodyn motive-forces --json)",
        )
    )
    body.append(_pre(json.dumps(data, indent=1, default=float)))
    return body


#: the section builders, in page order (which is also the order of their provenance rows)
_BUILDERS = {
    "model": _model_section,
    "responses": _responses_section,
    "modes": _modes_section,
    "power": _power_section,
    "layer": _layer_section,
    "exposure": _exposure_section,
    "montecarlo": _montecarlo_section,
    "fit": _fit_section,
    "walking": _walking_section,
}


def _page(title: str, provenance: list[tuple[str, str]], body: list[str]) -> str:
    """The page template: title, provenance table, then the sections."""
    prov = _table(["item", "value"], provenance, "Provenance of every number on this page")
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
        f"<h1>{html.escape(title)}</h1>"
        f'<div class="prov">{prov}</div>' + "".join(body) + "</body></html>\n"
    )


def build_report(cfg: ReportConfig, *, command_line: str = "") -> str:
    """Run the study of ``cfg`` and return the HTML page (a str)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    st = _study(cfg, command_line)
    title = cfg.title or f"{st.model.name} study: {', '.join(s.set_name for s in st.sets)}"
    body: list[str] = []
    for name, builder in _BUILDERS.items():
        if name in cfg.sections and (name != "layer" or st.layered is not None):
            body += builder(st)
    return _page(title, st.provenance, body)


def write_report(path: str | Path, cfg: ReportConfig, *, command_line: str = "") -> Path:
    """Build the report and write it atomically (biodyn.io.output: checked target, unique
    temporary, fsync, rename; the temporary removed on any failure)."""
    from biodyn.io.output import atomic_write, check_output_file

    p = Path(path)
    check_output_file(p, option="--out")  # before the (long) build: a bad target costs nothing
    page = build_report(cfg, command_line=command_line)
    atomic_write(p, page, option="--out")
    return p
