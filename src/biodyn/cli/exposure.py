"""Command ``exposure``: weighted vibration at the plate and at each location of the foot."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from biodyn.cli._common import (
    check_input_file,
    check_outputs,
    finish,
    float_type,
    print_json,
    resolve_model,
    resolve_params,
)
from biodyn.cli._options import (
    add_int_option,
    add_json_option,
    add_layer_argument,
    add_model_argument,
    add_params_argument,
    add_plot_option,
    add_seed_option,
)
from biodyn.errors import BiodynError
from biodyn.io.output import figure_path

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg,unused-ignore]
    """Add the ``exposure`` command."""
    from biodyn.vibration.weighting import WEIGHTINGS

    p = sub.add_parser(
        "exposure",
        help="weighted r.m.s., MTVV, VDV and A(8) at the plate and each foot location",
        description="Drives the model with a measured plate acceleration (exact linear time "
        "response) and evaluates ISO 2631-1 exposure values; see docs/exposure.md.",
    )
    add_model_argument(p)
    p.add_argument(
        "--accel",
        metavar="FILE",
        default=None,
        help="plate acceleration: CSV (time s, acceleration m/s^2) or C3D analog channel "
        "(default: the shipped SYNTHETIC example record)",
    )
    p.add_argument(
        "--channel",
        metavar="NAME|N[,...]",
        help="the acceleration column (CSV header name or column number from 1, the time being "
        "column 1) or C3D analog channel (label or number from 1); with --axes one per axis",
    )
    p.add_argument(
        "--axes",
        metavar="x,y,z",
        default=None,
        help="several axes of the record (columns found by name: x, ax, acc_x, ...; or named "
        "with --channel): z through the model, x and y at the plate (Wd), and the Directive "
        "2002/44/EC daily exposure and verdicts with --duration-h",
    )
    add_params_argument(p, compare=True)  # repeated: the sets compared (cli.exposure_sets)
    add_layer_argument(p)
    p.add_argument(
        "--weighting",
        default="Wk",
        metavar="|".join([*WEIGHTINGS, "none"]),
        help="frequency weighting (default Wk, ISO 2631-1 vertical; Wh: ISO 5349-1)",
    )
    p.add_argument(
        "--method",
        choices=("fft", "filter"),
        default=None,
        help="apply the weighting exactly in the frequency domain (fft, default; the record is "
        "held whole) or as the causal bilinear filter of a vibration meter (filter; the record "
        "streams chunk by chunk in bounded memory, and --axes always does)",
    )
    p.add_argument(
        "--duration-h",
        type=float,
        default=None,
        metavar="H",
        help="daily exposure duration in hours: adds A(8) and the exposure VDV",
    )
    add_int_option(
        p,
        "--n",
        2,
        None,
        "exposure with uncertainty: N parameter draws (Monte Carlo engine); adds the median and "
        "5-95 %% of A(8) and VDV per location and the probability of exceeding the action and "
        "limit values (needs --duration-h)",
    )
    p.add_argument(
        "--sd",
        type=float_type("--sd", 0.0),
        default=0.2,
        help="relative SD of the draws (default 0.2)",
    )
    p.add_argument(
        "--from-fit",
        metavar="FIT.json",
        default=None,
        help="with --n: draw the parameters from this fit's covariance (the output of biodyn fit "
        "--json; log-normal on log10 of the parameters, as the fit's intervals) instead of --sd",
    )
    add_seed_option(p, "the draws", default=None, default_text="default: fresh entropy")
    add_json_option(p, "the exposure values")
    add_plot_option(p, "a bar chart")
    p.set_defaults(func=_exposure)


def _exposure(args: argparse.Namespace) -> int:
    check_outputs(dirs=[("--plot", args.plot)])  # before any work (docs/reliability.md)
    if args.duration_h is not None and not args.duration_h > 0:
        raise BiodynError(f"--duration-h must be a positive number of hours; got {args.duration_h}")
    model = resolve_model(args.model, args.layer)
    if args.params and len(args.params) > 1:  # several sets compared on the whole record
        from biodyn.cli.exposure_sets import exposure_of_sets

        return exposure_of_sets(args, model, _check_whole_fits)
    params, label = resolve_params(model, args.params[0] if args.params else None)
    if args.accel:  # a folder, FIFO or device is named as such, never "does not exist"
        check_input_file(args.accel, "plate acceleration file (CSV or C3D)", "--accel")
    if args.from_fit is not None:
        check_input_file(args.from_fit, "fit result (biodyn fit --json)", "--from-fit")
        if args.n is None:
            raise BiodynError("--from-fit gives the draws of --n: give --n N as well")
        if args.params is not None:
            raise BiodynError("--from-fit sets the parameters (the fit's): drop --params")
        from biodyn.uncertainty.exposure_mc import FitCovariance

        args.from_fit = FitCovariance.of(args.from_fit)
        params, label = args.from_fit.nominal(model), f"fit {args.from_fit.source}"
    if args.n is not None and (args.axes is not None or args.method == "filter"):
        raise BiodynError(
            "--n (exposure with uncertainty) works on the whole record (the spectrum of every "
            "draw): drop --axes and --method filter"
        )
    if args.axes is not None:
        return _exposure_axes(args, model, params, label)
    if args.method == "filter":
        return _exposure_streamed(args, model, params, label)
    return _exposure_whole(args, model, params, label)


def _exposure_whole(args: argparse.Namespace, model: Any, params: Any, label: str) -> int:
    from biodyn.vibration.exposure import example_record, exposure, read_acceleration

    if args.accel:
        _check_whole_fits(Path(args.accel))
        record = read_acceleration(args.accel, channel=args.channel)
    else:
        record = example_record()
    result = exposure(
        model,
        record,
        params,
        weighting=args.weighting,
        method=args.method or "fft",
        duration_h=args.duration_h,
        params_label=label,
    )
    extra = _uncertainty(args, model, record, params)
    return _emit(args, result, model, label, record.sha256, extra)


def _uncertainty(args: argparse.Namespace, model: Any, record: Any, params: Any) -> dict[str, Any]:
    """``{"uncertainty": ...}`` with ``--n``, else nothing."""
    if args.n is None:
        return {}
    if args.duration_h is None:
        raise BiodynError("--n (exposure with uncertainty) needs --duration-h for A(8) and VDV")
    from biodyn.uncertainty.exposure_mc import exposure_uncertainty

    u = exposure_uncertainty(
        model, record, params, n=args.n, sd=args.sd, seed=args.seed,
        weighting=args.weighting, duration_h=args.duration_h, fit=args.from_fit,
    )  # fmt: skip
    return {"uncertainty": u}


def _check_whole_fits(path: Path) -> None:
    """Refuse up front a record the whole-record (FFT) route cannot hold in the memory budget."""
    from biodyn._validation import check_memory

    if path.suffix.lower() == ".c3d" or not path.is_file():
        return
    with path.open("rb") as fh:
        head = fh.read(1 << 16)
    lines = max(head.count(b"\n"), 1)
    n_est = path.stat().st_size / (len(head) / lines)
    # measured: 1.4 GB for a 30-minute 1 kHz record (1.8 M samples), about 800 B a sample
    check_memory(
        n_est * 800.0,
        None,
        f"the whole-record exposure of {path} (about {n_est:.3g} samples, --method fft)",
        "use --method filter, which streams the record chunk by chunk in bounded memory",
    )


def _chunks(args: argparse.Namespace, channels: list[str] | None) -> tuple[Any, float, str, str]:
    """(chunk iterator, fs, source, sha256) of the record, text and C3D streamed."""
    from biodyn.io.acceleration import AccelerationReader, c3d_reader, sha256_file

    p = Path(args.accel)
    if p.suffix.lower() == ".c3d":
        rd = c3d_reader(p, channels)
        source = ",".join(f"{p}:{rd.labels[i]}" for i in rd.indices)
        chunks = (c if c.shape[1] > 1 else c[:, 0] for c in rd.chunks())
        return chunks, rd.fs_hz, source, sha256_file(p)
    reader = AccelerationReader(p, channels)
    src = str(p) if len(reader.names) == 2 else f"{p}:{','.join(reader.labels)}"
    return reader.chunks(), reader.fs_hz, src, reader.sha256()


def _exposure_streamed(args: argparse.Namespace, model: Any, params: Any, label: str) -> int:
    from biodyn.vibration.exposure import example_record
    from biodyn.vibration.exposure_stream import exposure_stream

    if args.accel:
        chunks, fs, source, sha = _chunks(args, None if args.channel is None else [args.channel])
    else:
        rec = example_record()
        chunks, fs, source, sha = [rec.acceleration_ms2], rec.fs_hz, rec.source, ""
    result = exposure_stream(
        model, chunks, fs, params, weighting=args.weighting, duration_h=args.duration_h,
        params_label=label, source=source,
    )  # fmt: skip
    return _emit(args, result, model, label, sha)


def _exposure_axes(args: argparse.Namespace, model: Any, params: Any, label: str) -> int:
    from biodyn.io.acceleration import axis_channels
    from biodyn.vibration.directive import exposure_axes

    if args.method == "fft":
        raise BiodynError(
            "--axes streams the record with the causal weighting filter; drop --method fft "
            "(or give --method filter)"
        )
    axes = [a.strip().lower() for a in args.axes.split(",") if a.strip()]
    if not args.accel:
        raise BiodynError("--axes needs a record with several axes: give --accel FILE")
    channels = None if args.channel is None else [c.strip() for c in args.channel.split(",")]
    if channels is None:
        from biodyn.io.acceleration import AccelerationReader, c3d_labels

        p = Path(args.accel)
        if p.suffix.lower() == ".c3d":
            names = ["time", *c3d_labels(p)]
        else:
            with AccelerationReader(p, ["2"], chunk_rows=4) as probe:
                names = probe.names
        channels = axis_channels(names, axes, str(p))
    elif len(channels) != len(axes):
        raise BiodynError(
            f"--channel names {len(channels)} channels for {len(axes)} axes ({args.axes}); "
            "give one per axis, in the order of --axes"
        )
    chunks, fs, source, sha = _chunks(args, channels)
    result = exposure_axes(
        model, chunks, fs, params, axes=axes, weighting=args.weighting,
        duration_h=args.duration_h, params_label=label, source=source,
    )  # fmt: skip
    return _emit(args, result, model, label, sha)


def _emit(
    args: argparse.Namespace, result: Any, model: Any, label: str, sha: str,
    extra: dict[str, Any] | None = None,
) -> int:  # fmt: skip
    from biodyn.vibration.exposure import ExposureResult

    vertical: ExposureResult = getattr(result, "vertical", result)
    writes = []
    if args.plot:
        from biodyn.plots import save_figure

        fig = figure_path(args.plot, model.name, "exposure", label, vertical.weighting)
        writes = [lambda: save_figure(vertical.plot(), fig)]

    def show() -> None:
        if args.json:
            out = result.to_dict()
            if sha:
                out["record_sha256"] = sha
            print_json({**out, **(extra or {})})
        else:
            print(result.summary())
            if extra:
                print(_uncertainty_table(extra["uncertainty"]))

    return finish(writes, show)  # the result is printed even if the figure fails


def _uncertainty_table(u: dict[str, Any]) -> str:
    lines = [
        "",
        f"with uncertainty: {u['n']} draws, "
        + (f"relative SD {u['sd']:g}" if u["sd"] is not None else f"from the {u['draws']}")
        + f", seed {u['seed']}, "
        f"{u['duration_h']:g} h a day (median [5-95 %]; P: share of draws above the value)",
        "location        A(8) m/s2                 VDV m/s1.75               P action  P limit",
    ]
    for name, v in u["locations"].items():
        a, d = v["a8_ms2"], v["vdv_exposure_ms175"]
        lines.append(
            f"{name:<14s} {a['median']:.4g} [{a['p05']:.4g}-{a['p95']:.4g}]".ljust(41)
            + f"{d['median']:.4g} [{d['p05']:.4g}-{d['p95']:.4g}]".ljust(26)
            + f"{v['p_exceeds_action']:8.3f} {v['p_exceeds_limit']:8.3f}"
        )
    nom = ", ".join(f"{k} {x:.4g}" for k, x in u["nominal_a8_ms2"].items())
    lines.append(
        f"A(8) of the draws by Parseval (the record taken as periodic; the nominal set so: {nom}); "
        "the A(8) above starts the foot at rest: on a short record they differ by the start-up "
        "transient (docs/exposure.md)"
    )
    if "vdv_route" in u:
        lines.append("VDV of the draws by the causal weighting filter, as --method filter")
    return "\n".join(lines)
