"""Command ``motive-forces`` (the walking model, walk7).

``biodyn modes walk7 --support right|left|double --json`` is the generic ``modes`` command of
:mod:`biodyn.cli.vibration` with the model's support configurations.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from biodyn.cli._common import (
    check_budget,
    check_input_file,
    check_outputs,
    finish,
    print_json,
    resolve_model,
    resolve_params,
)
from biodyn.cli._options import (
    add_int_option,
    add_json_option,
    add_model_argument,
    add_params_argument,
    add_plot_option,
    add_quiet_option,
)
from biodyn.demo.walk import write_motive_plots  # the figures of --plot, shared with demo
from biodyn.errors import BiodynError

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg,unused-ignore]
    """Add the ``motive-forces`` command (``simulate`` is :mod:`biodyn.cli.simulate`)."""
    _add_motive_forces(sub)


def _add_motive_forces(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg,unused-ignore]
    p = sub.add_parser(
        "motive-forces",
        help="identify walking motive forces from a measured vertical ground force",
        description="Fit walk7's motive forces to a measured one-foot vertical force (time in "
        "s, force in N) stride by stride and over the whole record.",
    )
    p.add_argument(
        "--grf",
        metavar="FILE",
        default=None,
        help="force record: a CSV with time (s) and vertical force (N; header row optional), "
        "or a .c3d file with force platforms (needs pip install 'biodyn[c3d]') "
        "(default: the shipped example record)",
    )
    _add_record_options(p)
    _add_motive_fit_options(p)
    _add_motive_solver_options(p)
    p.add_argument(
        "--strides-out",
        metavar="FILE.csv",
        default=None,
        help="write the stride table: measured and fitted T1 and F3..F7 (N) of every stride "
        "time-normalized to 101 points (0-100 %%), with mean and SD rows; one row per "
        "quantity and stride, columns quantity,row,stride,p0..p100 (spm1d reads a J x 101 "
        "array per quantity)",
    )
    _add_marker_options(p)
    add_quiet_option(p, "no progress bar (warnings are still printed)")
    add_model_argument(p, "walk7", option=True)
    add_params_argument(p)
    add_json_option(p, "the results")
    add_plot_option(p)
    p.set_defaults(func=_motive_forces)


def _add_record_options(p: argparse.ArgumentParser) -> None:
    """How ``motive-forces`` reads its force record (columns, plates, unit, sign)."""
    p.add_argument(
        "--delimiter",
        default="auto",
        help="column separator: auto (default), ',', ';', 'tab' or 'space'",
    )
    p.add_argument(
        "--time-column",
        default="1",
        metavar="N|NAME",
        help="time column: its number counted from 1 (default 1) or its header name",
    )
    p.add_argument(
        "--time-unit",
        choices=("s", "ms"),
        default="s",
        help="unit of the time column (default s; a record sampled below 10 Hz in s is refused)",
    )
    p.add_argument(
        "--force-column",
        default=None,
        metavar="N|NAME",
        help="force column: number counted from 1 or header name, e.g. ground_force_vy "
        "(default 2; in an OpenSim .mot/.sto file its vertical columns by name): the right "
        "foot's when --left-force-column is given",
    )
    p.add_argument(
        "--left-force-column",
        default=None,
        metavar="N|NAME",
        help="column (number from 1 or name) of the left foot's force (two plates in line, as "
        "the paper, or a split-belt treadmill): T1 and T2 are then fitted together",
    )
    p.add_argument(
        "--resample",
        type=float,
        default=None,
        metavar="HZ",
        help="resample the record onto a uniform grid at HZ by linear interpolation (for a "
        "record whose samples are truly uneven, which is refused otherwise; JSON resample_hz)",
    )
    p.add_argument(
        "--plate",
        metavar="NAME",
        default=None,
        help="C3D: the right foot's force platform(s), by number (1-based), platform label or "
        "the label of its vertical analog channel; several are summed: --plate 4,1 "
        "(default: assigned by the file's foot-strike events, else by the centre of pressure, "
        "else platform 1; docs/records.md)",
    )
    p.add_argument(
        "--left-plate",
        metavar="NAME",
        default=None,
        help="C3D: the left foot's force platform, chosen like --plate",
    )
    p.add_argument(
        "--force-unit",
        choices=("N", "kN", "BW"),
        default=None,
        help="unit of the force columns: N (default for CSV), kN, or BW (body weights; "
        "needs --body-mass KG or model); C3D files give their own units",
    )
    p.add_argument(
        "--invert-force",
        action="store_true",
        help="flip the sign of the forces (an override: C3D plates are read as the upward "
        "reaction force already)",
    )
    p.add_argument(
        "--events",
        choices=("file", "threshold"),
        default=None,
        help="gait events: the file's own (C3D EVENT group; default when it has them) or the "
        "force thresholds",
    )
    p.add_argument(
        "--threshold-off",
        type=float,
        default=None,
        metavar="N",
        help="toe-off threshold (N) at most --threshold: two thresholds with hysteresis "
        "(default 10, or --threshold if lower: toe off needs 10 N or less, Tirosh & Sparrow "
        "2003; docs/records.md); give the --threshold value for one threshold",
    )
    p.add_argument(
        "--min-contact",
        type=float,
        default=0.1,
        metavar="S",
        help="shortest contact and gap kept (s, default 0.1)",
    )
    p.add_argument(
        "--plausibility",
        choices=("strict", "warn"),
        default="strict",
        help="clearly impossible records (implied mass outside 20-250 kg, a shear column, "
        "R^2 < 0): refuse (default) or only warn",
    )


def _add_motive_fit_options(p: argparse.ArgumentParser) -> None:
    """What ``motive-forces`` fits: schedule, period, contact, force form, window, mass."""
    p.add_argument(
        "--schedule",
        choices=("events", "paper"),
        default="events",
        help="gait phases: from the measured contacts (default) or the paper's half-period "
        "schedule (right single support for T/2, then left)",
    )
    p.add_argument(
        "--period",
        choices=("measured", "fit"),
        default="measured",
        help="stride period of each fit: measured between heel strikes (default, as the "
        "paper) or fitted within +-6 %% of it",
    )
    p.add_argument(
        "--contact",
        choices=("switched", "zero-force"),
        default="switched",
        help="ground contact of the model: 'switched' = the paper's springs unstretched at "
        "y = 0 (default); 'zero-force' = each foot's springs start from zero compression at "
        "its heel strike (still linear; 'unilateral' is not, so it cannot be fitted)",
    )
    p.add_argument(
        "--form",
        choices=("fourier", "paper"),
        default="fourier",
        help="force form: free Fourier coefficients (default) or the paper's four "
        "smoothed pulses (eqs 4-6)",
    )
    add_int_option(
        p,
        "--harmonics",
        1,
        None,
        "Fourier terms N (default 12 for fourier, 20 for paper)",
        high=200,
    )
    p.add_argument(
        "--contact-anchor",
        type=float,
        default=1.0,
        metavar="W",
        help="weight of the contact anchors: pseudo-samples holding the fitted T1 at heel "
        "strike and toe off to the measured force, each worth W^2 times the stride's samples "
        "(default 1: no touchdown jump beyond the measured force, no pull on the ground; "
        "0: none, the fit before issue 21)",
    )
    p.add_argument(
        "--auto-harmonics",
        action="store_true",
        help="choose N from the record: the smallest N whose Fourier series of the mean "
        "stride leaves a residual no larger than the stride-to-stride SD (8 <= N <= 40 and "
        "samples per stride / 6; JSON harmonics_choice)",
    )
    p.add_argument(
        "--impact-pulse",
        action="store_true",
        help="model the heel-strike impact beside walk7: a half-sine pulse per heel strike "
        "added to the model's ground force, amplitude fitted, duration 10-80 ms chosen by the "
        "residual (JSON impact_pulse; docs/motive_forces.md)",
    )
    p.add_argument(
        "--window",
        nargs=2,
        type=float,
        metavar=("T0", "T1"),
        default=None,
        help="fit only the complete strides inside [T0, T1] s",
    )
    p.add_argument(
        "--body-mass",
        default="estimate",
        help="'estimate' (2 mean force / g, default), 'model' (Table 1, 80.5 kg) or kg",
    )


def _add_motive_solver_options(p: argparse.ArgumentParser) -> None:
    """How ``motive-forces`` solves: net force, regularization, bounds, strides, checks."""
    net = p.add_mutually_exclusive_group()
    net.add_argument(
        "--zero-net",
        dest="zero_net",
        action="store_true",
        default=None,
        help="constrain the motive forces to sum to zero (default for fourier)",
    )
    net.add_argument(
        "--free-net",
        dest="zero_net",
        action="store_false",
        help="leave the net force free (default for paper)",
    )
    p.add_argument(
        "--regularization",
        default="lcurve",
        help="Tikhonov weight rule: lcurve (default), gcv, none, or a number",
    )
    p.add_argument(
        "--max-force-bw",
        default="default",
        help="bound on every motive force in body weights, enforced inside the "
        "regularization choice ('default': 3 for every form; 'none' for no bound)",
    )
    p.add_argument(
        "--threshold",
        type=float,
        default=50.0,
        help="heel-strike threshold, N (default 50: any of 0-50 N predicts heel contact, "
        "Tirosh & Sparrow 2003, and 50 N stays above plate noise); toe off: --threshold-off",
    )
    add_int_option(p, "--max-strides", 2, None, "fit at most this many strides of the window")
    p.add_argument(
        "--no-whole-record",
        action="store_true",
        help="skip the fixed-period and phase-locked whole-record fits",
    )
    p.add_argument(
        "--cross-check",
        action="store_true",
        help="also run eq 7 as printed (unregularized iterative nonlinear least squares on "
        "T1, re-simulating at every step) on the first stride and report it",
    )


def _delimiter(text: str) -> str | None:
    table = {"auto": "auto", ",": ",", ";": ";", "tab": "\t", "\\t": "\t", "space": None}
    if text not in table:
        raise BiodynError(f"--delimiter must be auto, ',', ';', tab or space; got {text!r}")
    return table[text]


def _read_record(args: argparse.Namespace) -> Any:
    from biodyn.data import walking_grf_path
    from biodyn.io.grf import read_grf

    path = args.grf if args.grf is not None else walking_grf_path()
    if args.grf is not None:
        check_input_file(path, "force file (CSV or C3D)", "--grf")
    if str(path).lower().endswith(".c3d"):
        from biodyn.io.c3d import read_c3d
        from biodyn.io.grf import resample_record

        rec = read_c3d(
            path,
            plate=getattr(args, "plate", None),
            left_plate=getattr(args, "left_plate", None),
            unit=getattr(args, "force_unit", None),
        )
        hz = getattr(args, "resample", None)
        return rec if hz is None else resample_record(rec, hz)
    if getattr(args, "plate", None) or getattr(args, "left_plate", None):
        raise BiodynError("--plate and --left-plate choose platforms of a .c3d file")
    delim = _delimiter(getattr(args, "delimiter", "auto"))
    tc, fc = getattr(args, "time_column", "1"), getattr(args, "force_column", None)
    lc = getattr(args, "left_force_column", None)
    for value in (tc, fc, lc):
        if isinstance(value, str) and value.strip().lstrip("+-").isdigit() and int(value) < 1:
            raise BiodynError(
                "--time-column, --force-column and --left-force-column are 1-based; give 1 or "
                "more (or a column name)"
            )
    # biodyn.io.grf.read_grf counts columns from 1, as these options do, or takes names
    return read_grf(
        path,
        delimiter=delim,
        time_column=tc,
        force_column=fc,
        left_force_column=lc,
        time_unit=getattr(args, "time_unit", "s"),
        resample=getattr(args, "resample", None),
    )


def _record_in_newtons(args: argparse.Namespace, rec: Any, mass: Any, model: Any) -> Any:
    """Unit conversion, sign and plausibility of the force record (one-line errors)."""
    from biodyn.io.grf import check_force_signal, to_newtons
    from biodyn.model.model import STANDARD_GRAVITY

    unit = args.force_unit or "N"
    if unit == "BW":
        if mass == "estimate":
            raise BiodynError(
                "forces in body weights (--force-unit BW) carry no mass: give --body-mass KG "
                "or --body-mass model"
            )
        kg = float(model.total_mass) if mass == "model" else float(mass)
        rec = to_newtons(rec, "BW", kg * STANDARD_GRAVITY)
    elif not str(rec.source).lower().endswith(".c3d"):
        rec = to_newtons(rec, unit)
    if args.invert_force:
        rec = rec.scaled(-1.0)
    try:
        check_force_signal(rec, unit="N" if args.force_unit in (None, "N") else "N (converted)")
    except BiodynError as exc:
        if args.invert_force and "mostly negative" in str(exc):
            raise BiodynError(
                f"{exc}: --invert-force was given and made it so (C3D plates are already read "
                "as the upward reaction force): drop --invert-force"
            ) from None
        raise
    return rec


def _check_positive(name: str, value: float) -> None:
    if not (np.isfinite(value) and value > 0):
        raise BiodynError(f"{name} must be a positive number; got {value}")


def _motive_budget(args: argparse.Namespace, rec: Any) -> None:
    """Memory of the motive-force regressions, calibrated on the shipped record.

    The whole-record fits regress every sample of the window on ``1 + 3 (2N + 1)`` unit-force
    responses of the 7 coordinates (about 4 x 8 B x 7 x (6N + 4) a sample); the per-stride
    fits add about 14 MB a harmonic. Measured peaks (shared machine): 329 MB for N = 12 and 497
    MB for N = 12 on the record repeated 3 times (formula 343 and 532 MB, with 80 MB for Python
    and NumPy), 738 MB for N = 40 (formula 944 MB).
    """
    n_h = args.harmonics if args.harmonics is not None else (20 if args.form == "paper" else 12)
    if args.auto_harmonics:
        if args.harmonics is not None:
            raise BiodynError("give --harmonics N or --auto-harmonics, not both")
        n_h = 40  # the criterion's largest N
    t = np.asarray(rec.t)
    if args.window:
        t = t[(t >= args.window[0]) & (t <= args.window[1])]
    rows = 0 if args.no_whole_record else t.size
    check_budget(
        args,
        4.0 * 8 * 7 * (6 * n_h + 4) * rows + 14.0 * 2**20 * n_h,
        f"motive-forces with {n_h} harmonics on {t.size} samples",
        "lower --harmonics, fit a --window, or add --no-whole-record",
    )


def _regularization(text: str) -> Any:
    if text in ("lcurve", "gcv", "none"):
        return text
    try:
        value = float(text)
    except ValueError:
        raise BiodynError(
            f"--regularization must be lcurve, gcv, none or a number; got {text!r}"
        ) from None
    if not (np.isfinite(value) and value >= 0):
        raise BiodynError(f"--regularization weight must be >= 0; got {text}")
    return value


def _keyword_or_positive(
    option: str, text: str, keywords: tuple[str, ...], what: str, positive: str = "positive"
) -> Any:
    """``text`` if it is one of ``keywords``, else a positive finite number (one-line errors)."""
    if text in keywords:
        return text
    allowed = ", ".join(f"'{k}'" for k in keywords)
    try:
        value = float(text)
    except ValueError:
        raise BiodynError(f"{option} must be {allowed} or {what}; got {text!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise BiodynError(f"{option} must be {positive}; got {text}")
    return value


def _body_mass(text: str) -> Any:
    return _keyword_or_positive(
        "--body-mass", text, ("estimate", "model"), "a mass in kg", "a positive mass in kg"
    )


def _motive_forces(args: argparse.Namespace) -> int:
    from biodyn.walking.motive_record import analyze_record

    check_outputs(files=[("--strides-out", args.strides_out)], dirs=[("--plot", args.plot)])
    rec = _read_record(args)
    heights = _read_heights(args)  # before the fit: a bad marker file fails at once
    _motive_budget(args, rec)
    model = resolve_model(args.model)
    params, _ = resolve_params(model, args.params)
    reg = _regularization(args.regularization)
    mass = _body_mass(args.body_mass)
    rec = _record_in_newtons(args, rec, mass, model)
    peak = float(np.max(rec.force)) if np.size(rec.force) else 0.0
    if 0 < peak < 100.0:  # after the unit and sign are applied
        raise BiodynError(
            f"{rec.source}: the largest force is {peak:.3g} N, below 100 N, too small for a "
            "walking record (a 10 kg body); if the record is in kN, declare it with "
            "--force-unit kN (or --force-unit BW for body weights)"
        )
    bound: Any = _keyword_or_positive(
        "--max-force-bw", args.max_force_bw, ("default", "none"), "a number of body weights"
    )
    if bound == "none":
        bound = None
    if args.threshold <= 0 or not np.isfinite(args.threshold):
        raise BiodynError(f"--threshold must be a positive force in N; got {args.threshold}")
    off = args.threshold_off
    if off is not None and not (np.isfinite(off) and 0 < off <= args.threshold):
        raise BiodynError(
            f"--threshold-off must be a positive force in N at most --threshold "
            f"({args.threshold:g}); got {off}"
        )
    if not (np.isfinite(args.min_contact) and 0 < args.min_contact < 2):
        raise BiodynError(
            f"--min-contact must be a duration in s in (0, 2); got {args.min_contact}"
        )
    with _single_threaded_blas():
        analysis = _run_analysis(args, analyze_record, rec, model, params, reg, mass, bound)
    summary = analysis.to_dict()
    summary["grf"] = str(rec.source)
    if heights is not None:
        summary["kinematics"] = _kinematics_block(args, analysis, heights)
    for note in analysis.warnings:
        print(f"biodyn: warning: {note}", file=sys.stderr)
    name = Path(str(rec.source)).name
    writes: list[Callable[[], Any]] = (
        [lambda: write_motive_plots(analysis, Path(args.plot), name)] if args.plot else []
    )
    if args.strides_out:
        from biodyn.walking.stride_table import stride_table

        table = stride_table(analysis)  # computed before anything is written
        writes.append(lambda: table.to_csv(args.strides_out))

    def show() -> None:
        if args.json:
            print_json(json.loads(json.dumps(summary, default=_jsonable)))
        else:
            print(format_summary(summary))
            if "kinematics" in summary:
                print(_kinematics_lines(summary["kinematics"]))

    return finish(writes, show)


def _add_marker_options(p: argparse.ArgumentParser) -> None:
    """``--markers`` and its options (kinematics as data, issue 21)."""
    g = p.add_argument_group("kinematics (marker trajectories as data)")
    g.add_argument(
        "--markers",
        metavar="FILE",
        default=None,
        help="marker trajectories (.c3d POINT data or OpenSim .trc, on the force record's "
        "clock; 'same' for the --grf C3D file): every stride's motive forces are also "
        "identified from the ground force and the bodies' heights together (JSON 'kinematics')",
    )
    g.add_argument(
        "--marker-set",
        choices=("plug-in-gait", "cast", "helen-hayes", "gait2354"),
        default="plug-in-gait",
        help="how walk7's bodies are placed from the markers: Vicon Plug-in Gait, the CAST "
        "landmarks as Qualisys/Visual3D name them, Helen Hayes (Davis), or OpenSim "
        "Gait2354's .trc names (docs/motive_forces.md)",
    )
    g.add_argument(
        "--vertical-axis",
        metavar="AXIS",
        default=None,
        help="the lab's vertical axis, X, Y or Z with an optional sign (default: the file's, "
        "C3D POINT:Y_SCREEN; .trc: Y)",
    )
    g.add_argument(
        "--marker-bodies",
        metavar="LIST",
        default=None,
        help="comma-separated bodies whose heights are used (head, trunk, pelvis, right_thigh, "
        "left_thigh, right_leg, left_leg; default every body the markers place)",
    )
    g.add_argument(
        "--height-sigma-mm",
        type=float,
        default=5.0,
        metavar="MM",
        help="stated uncertainty of a body height from markers (mm; the force rows use 20 N): "
        "the weight of the kinematic rows (default 5)",
    )


def _read_heights(args: argparse.Namespace) -> Any:
    """The bodies' heights of ``--markers`` (None without it)."""
    src = getattr(args, "markers", None)
    if src is None:
        return None
    from biodyn.io.markers import body_heights, read_markers

    if src == "same":
        if args.grf is None or not str(args.grf).lower().endswith(".c3d"):
            raise BiodynError("--markers same needs --grf FILE.c3d (the markers of that file)")
        src = args.grf
    check_input_file(src, "marker file (.c3d or .trc)", "--markers")
    sigma = args.height_sigma_mm
    if not (np.isfinite(sigma) and sigma > 0):
        raise BiodynError(f"--height-sigma-mm must be positive (a length in mm); got {sigma}")
    return body_heights(read_markers(src, vertical_axis=args.vertical_axis), args.marker_set)


def _kinematics_block(args: argparse.Namespace, analysis: Any, heights: Any) -> dict[str, Any]:
    """The joint fit of every stride (:mod:`biodyn.walking.motive_kinematics`); the block's
    top level is the first fitted stride's, as before every stride was fitted."""
    from biodyn.walking.motive_kinematics import record_kinematics_all

    bodies = None
    if args.marker_bodies:
        bodies = [b.strip() for b in args.marker_bodies.split(",") if b.strip()]
    rk = record_kinematics_all(
        analysis, heights, bodies=bodies, sigma_height_m=args.height_sigma_mm * 1e-3
    )
    block = rk.to_dict()
    notes = []
    for i, k in zip(rk.strides, rk.fits, strict=True):
        for body, why in k.dropped.items():
            print(
                f"biodyn: warning: --markers: stride {i + 1}: the {body} is not used ({why})",
                file=sys.stderr,
            )
        notes += _unfollowed(i, k.r2_heights)
    for note in notes:
        print(f"biodyn: warning: --markers: {note}", file=sys.stderr)
    block["warnings"] = notes
    for i, why in rk.skipped.items():
        print(f"biodyn: warning: --markers: stride {i + 1} not fitted ({why})", file=sys.stderr)
    block["stride"] = "first"
    block["markers"] = str(args.grf if args.markers == "same" else args.markers)
    block["marker_set"] = args.marker_set
    return block


def _unfollowed(stride: int, r2_heights: dict[str, float]) -> list[str]:
    """The warning for a stride whose model heights miss a body's markers (R^2 below 0: worse
    than the stride's mean height), which makes the joint fit no result."""
    bad = {b: v for b, v in r2_heights.items() if not v >= 0}
    if not bad:
        return []
    listing = ", ".join(f"{b} {v:.2f}" for b, v in bad.items())
    return [
        f"stride {stride + 1}: the model does not follow the markers (heights R^2 {listing}, "
        "below 0), so its ranges are not a result; check that each plate's foot is the "
        "markers' side (the file's events may name the wrong foot) and that the marker and "
        "force files share one clock, or fit fewer bodies (--marker-bodies)"
    ]


def _kinematics_lines(block: dict[str, Any]) -> str:
    """Text lines of the kinematics block."""
    lines = [
        f"kinematics ({block['marker_set']}, stride {block.get('stride_index', 0) + 1}): ground-force R^2 "
        f"{block['r2_force']:.4f} (force only {block['r2_force_only']:.4f}); heights R^2 "
        + ", ".join(f"{b} {v:.3f}" for b, v in block["r2_heights"].items())
    ]
    for name, (lo, hi) in block["force_range_bw"].items():
        lo0, hi0 = block["force_range_bw_force_only"][name]
        lines.append(
            f"  {name} peak range {lo:.2f}-{hi:.2f} BW with kinematics, {lo0:.2f}-{hi0:.2f} without"
        )
    rec = block.get("record")
    if rec and rec["n_strides"] > 1:
        lines.append(f"  over the record ({rec['n_strides']} strides fitted with kinematics):")
        for name, (lo, hi) in rec["force_range_bw"].items():
            lo0, hi0 = rec["force_range_bw_force_only"][name]
            lines.append(
                f"  {name} peak range {lo:.2f}-{hi:.2f} BW with kinematics, {lo0:.2f}-{hi0:.2f} "
                f"without (median width ratio {rec['median_width_ratio'][name]:.2f})"
            )
    return "\n".join(lines)


def _single_threaded_blas() -> Any:
    """Limit BLAS to one thread: the matrices here are small (14 x 105), and threads only add
    overhead (about twice the CPU time on a shared 2-core machine)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a declared dependency; speed only
        import contextlib

        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _run_analysis(
    args: argparse.Namespace,
    analyze_record: Any,
    rec: Any,
    model: Any,
    params: Any,
    reg: Any,
    mass: Any,
    bound: Any,
) -> Any:
    return analyze_record(
        rec,
        model=model,
        params=params,
        form=args.form,
        n_harmonics="auto" if args.auto_harmonics else args.harmonics,
        contact_anchor=args.contact_anchor,
        window=tuple(args.window) if args.window else None,
        body_mass=mass,
        zero_net_force=args.zero_net,
        regularization=reg,
        threshold_n=args.threshold,
        whole_record=not args.no_whole_record,
        max_strides=args.max_strides,
        cross_check=args.cross_check,
        max_force_bw=bound,
        schedule=args.schedule,
        period=args.period,
        contact=args.contact,
        plausibility=args.plausibility,
        events=args.events,
        threshold_off_n="default" if args.threshold_off is None else args.threshold_off,
        min_contact_s=args.min_contact,
        impact_pulse=args.impact_pulse,
        progress=not args.quiet and sys.stderr.isatty() and (not args.json or sys.stdout.isatty()),
    )


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serializable: {type(x).__name__}")


def format_summary(s: dict[str, Any]) -> str:
    """Human-readable lines of a motive-force summary (``RecordAnalysis.to_dict()``)."""
    from biodyn.walking.motive_record import format_record_summary

    return format_record_summary(s)
