"""Command ``report``: one self-contained HTML page for a study."""

from __future__ import annotations

import argparse
import os
import shlex
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from biodyn.cli._common import check_input_file, check_outputs, float_type, resolve_model
from biodyn.cli._options import (
    add_int_option,
    add_layer_argument,
    add_out_option,
    add_params_argument,
    add_seed_option,
)
from biodyn.errors import BiodynError
from biodyn.io.output import protected_inputs

__all__ = ["register"]

#: the report's bound on exposure draws (biodyn.report_exposure.MAX_EXPOSURE_DRAWS; not imported
#: here so that ``biodyn --help`` loads no analysis module)
_MAX_DRAWS = 10_000


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg,unused-ignore]
    """Add the ``report`` command."""
    p = sub.add_parser(
        "report",
        help="one self-contained HTML page for a study (figures inline, provenance of every number)",
        description="CONFIG.toml describes the study (see biodyn.report); a model name runs its "
        "standard study: drawing, responses, modes, absorbed power, exposure to the example record.",
    )
    p.add_argument("study", metavar="CONFIG.toml|MODEL", help="report configuration or model name")
    add_params_argument(p, compare=True)
    add_layer_argument(p)
    p.add_argument("--accel", metavar="FILE", help="plate acceleration for the exposure section")
    p.add_argument(
        "--duration-h",
        type=float_type("--duration-h", 0.0, low_open=True),
        default=None,
        metavar="H",
        help="daily exposure duration in hours for the exposure section (Directive verdicts, "
        "A(8)); overrides [exposure] duration_h",
    )
    add_int_option(
        p,
        "--n",
        2,
        None,
        "exposure with uncertainty: N parameter draws for the exposure section (needs a "
        "duration); overrides [exposure] n",
        high=_MAX_DRAWS,
    )
    add_seed_option(p, "any random step", default=None, default_text="default: config or 0")
    add_out_option(p, "FILE.html", "where to write the page", required=True)
    p.set_defaults(func=_report)


def _report(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from biodyn.report import STANDARD, ReportConfig, load_config, write_report

    named = os.path.lexists(args.study) and not os.path.isfile(args.study)
    if args.study.endswith(".toml") or named:
        # a folder, FIFO or device is named as such, never "does not exist"
        check_input_file(args.study, "report configuration (.toml)", "report configuration")
        if args.params or args.layer or args.accel:
            raise BiodynError(
                "with a configuration file give the parameters, layer and record in it"
            )
        cfg = load_config(args.study)
        if args.seed is not None:
            cfg = replace(cfg, seed=args.seed)
        cfg = replace(cfg, exposure=_exposure_overrides(args, cfg.exposure, cfg.sections))
    else:
        if args.accel:
            check_input_file(args.accel, "plate acceleration file (CSV or C3D)", "--accel")
        model = resolve_model(args.study)
        # a model without foot outputs (walk7) has no responses or exposure at the foot: its
        # standard study is the drawing, modes, absorbed power and the walking record
        sections: tuple[str, ...] = (
            STANDARD if model.output_names else ("model", "modes", "power", "walking")
        )
        sections += ("layer",) if args.layer else ()
        cfg = ReportConfig(
            model=args.study,
            params=tuple(args.params or ()),
            seed=args.seed or 0,
            sections=sections,
            layer=tuple(args.layer) if args.layer else None,
            exposure=_exposure_overrides(
                args, {"record": args.accel} if args.accel else {}, sections
            ),
        )
    command = shlex.join(_argv(args))
    with protected_inputs(_config_inputs(cfg)):  # the page never replaces a file it reads
        check_outputs(files=[("--out", args.out)])
        out = write_report(args.out, cfg, command_line=command)
    print(out)
    return 0


def _exposure_overrides(
    args: argparse.Namespace, exposure: Mapping[str, Any], sections: tuple[str, ...]
) -> dict[str, Any]:
    """``[exposure]`` with ``--duration-h`` and ``--n`` put over the configuration's values."""
    out = dict(exposure)
    given = [o for o, v in (("--duration-h", args.duration_h), ("--n", args.n)) if v is not None]
    if not given:
        return out
    if "exposure" not in sections:
        raise BiodynError(
            f"{given[0]} sets the exposure section, which this study does not have (sections: "
            f'{", ".join(sections)}); add "exposure" to [report] sections'
        )
    if args.duration_h is not None:
        out["duration_h"] = float(args.duration_h)
    if args.n is not None:
        out["n"] = int(args.n)
    if out.get("n") is not None and out.get("duration_h") is None:
        raise BiodynError(
            "--n (exposure with uncertainty) needs the daily exposure in hours for A(8) and the "
            "VDV of the day: give --duration-h H (or [exposure] duration_h)"
        )
    return out


def _config_inputs(cfg: object) -> list[tuple[str, str]]:
    """The files a configuration names (model, parameter files, records, curves)."""
    base = Path(getattr(cfg, "base_dir", "."))
    named = [("model file", getattr(cfg, "model", ""))]
    named += [("parameter file", p) for p in getattr(cfg, "params", ())]
    for table in ("exposure", "walking", "fit"):
        for key in ("record", "data", "from_fit"):
            value = getattr(cfg, table, {}).get(key)
            if isinstance(value, str):
                named.append((f"[{table}] {key}", value))
    out = []
    for label, name in named:
        p = Path(name) if Path(name).is_absolute() else base / name
        for q in (p, Path(name)):
            if q.exists():
                out.append((label, str(q)))
    return out


def _argv(args: argparse.Namespace) -> list[str]:
    """The command as run, rebuilt from the parsed arguments (for the provenance table)."""
    out = ["biodyn", "report", args.study]
    for p in args.params or ():
        out += ["--params", p]
    if args.layer:
        out += ["--layer", *(f"{v:g}" for v in args.layer)]
    if args.accel:
        out += ["--accel", args.accel]
    if args.duration_h is not None:
        out += ["--duration-h", repr(args.duration_h)]
    if args.n is not None:
        out += ["--n", str(args.n)]
    if args.seed is not None:
        out += ["--seed", str(args.seed)]
    out += ["--out", args.out]
    return out
