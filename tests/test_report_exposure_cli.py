"""``biodyn report --duration-h H --n N``: the exposure section's duration and draws from the
command line, over the configuration file; and ``[exposure] from_fit`` protected as an input.

The page's numbers are checked against the library on the same record: A(8) against the closed
form a_w sqrt(H / 8 h) of the exposure without a duration (Directive 2002/44/EC Annex B), the
bands against :func:`exposure_uncertainty` with the same n, seed and duration. The page prints
4 significant digits: half a unit of the 4th digit is 5e-4 relative.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import biodyn
from biodyn.cli import main
from biodyn.uncertainty.exposure_mc import exposure_uncertainty
from biodyn.vibration.exposure import example_record, exposure
from test_report import _provenance
from test_report_exposure import _one, _tables

REL = 5e-4  # the page's %.4g
STUDY = '[report]\nparams = ["beta"]\nsections = ["exposure"]\nseed = 3\n[exposure]\n'


def _run(tmp_path, *extra, body=""):
    cfg = tmp_path / "s.toml"
    cfg.write_text(STUDY + body)
    out = tmp_path / "r.html"
    assert main(["report", str(cfg), *extra, "--out", str(out)]) == 0
    return cfg, out, out.read_text(encoding="utf-8")


def test_duration_and_draws_from_the_command_line(tmp_path):
    # the file has neither: the options alone add the verdicts and the bands
    cfg, out, text = _run(tmp_path, "--duration-h", "2", "--n", "12")
    fas7 = biodyn.models.fas7()
    p, rec = fas7._as_params("beta"), example_record()
    bare = exposure(fas7, rec, p)  # no duration: a_w only
    rows = _one(_tables(text), "Daily exposure and verdicts")
    assert [r[2] for r in rows] == list(bare.locations)
    for r in rows:
        i = bare.locations.index(r[2])
        # A(8) = a_w sqrt(T / 8 h), T = 2 h: half the a_w
        assert float(r[4]) == pytest.approx(bare.rms_ms2[i] * math.sqrt(2 / 8), rel=REL)
    assert "A(8) for 2 h (m/s2)" in text
    bands = _one(_tables(text), "A(8) (m/s2) and VDV of the day (m/s1.75) over 12")
    u = exposure_uncertainty(fas7, rec, p, n=12, sd=0.2, seed=3, duration_h=2.0)
    for r in bands:
        a = u["locations"][r[2]]["a8_ms2"]
        np.testing.assert_allclose([float(x) for x in r[3:6]],
                                   [a["median"], a["p05"], a["p95"]], rtol=REL)  # fmt: skip
    # the provenance shows the command as run, options included
    assert _provenance(text)["command line"] == (
        f"biodyn report {cfg} --duration-h 2.0 --n 12 --out {out}"
    )


def test_the_options_override_the_file(tmp_path):
    _, _, text = _run(tmp_path, "--duration-h", "8", "--n", "5", body="duration_h = 1.0\nn = 7\n")
    tables = _tables(text)
    assert any(k.startswith("A(8) (m/s2) and VDV of the day (m/s1.75) over 5 ") for k in tables)
    assert not any(" over 7 " in k for k in tables)
    assert "8 h a day" in text and "A(8) for 8 h (m/s2)" in text and "for 1 h" not in text
    # 8 h: A(8) is a_w itself
    fas7 = biodyn.models.fas7()
    bare = exposure(fas7, example_record(), fas7._as_params("beta"))
    rows = _one(tables, "Daily exposure and verdicts")
    for r in rows:
        assert float(r[4]) == pytest.approx(bare.rms_ms2[bare.locations.index(r[2])], rel=REL)


def test_one_option_keeps_the_other_from_the_file(tmp_path):
    # --n with the file's duration: draws for 4 h
    _, _, text = _run(tmp_path, "--n", "4", body="duration_h = 4.0\n")
    assert any(
        k.startswith("A(8) (m/s2) and VDV of the day (m/s1.75) over 4 ") and "4 h a day" in k
        for k in _tables(text)
    )


def test_the_standard_study_takes_them_too(tmp_path, monkeypatch):
    # `biodyn report fas7 ...` builds its configuration from the options: the exposure table it
    # gets is the one a configuration file with the same keys gives (the other sections are
    # not this test's subject and are skipped by running only the exposure section)
    import biodyn.report as rep

    seen = {}
    real = rep.write_report

    def spy(out, cfg, **kw):
        seen["exposure"] = dict(cfg.exposure)
        seen["sections"] = cfg.sections
        from dataclasses import replace

        return real(out, replace(cfg, sections=("exposure",)), **kw)

    monkeypatch.setattr(rep, "write_report", spy)
    out = tmp_path / "r.html"
    args = ["report", "fas7", "--params", "beta", "--duration-h", "3", "--n", "6", "--seed", "1"]
    assert main([*args, "--out", str(out)]) == 0
    assert seen["exposure"] == {"duration_h": 3.0, "n": 6}
    assert "exposure" in seen["sections"]
    assert " over 6 parameter draws" in out.read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("study", "extra", "message"),
    [
        ("cfg", ["--n", "10"], "--n (exposure with uncertainty) needs the daily exposure"),
        ("cfg", ["--n", "1"], "--n"),
        ("cfg", ["--n", "10001"], "--n"),
        ("cfg", ["--duration-h", "0"], "--duration-h must be > 0"),
        ("cfg", ["--duration-h", "-2"], "--duration-h must be > 0"),
        ("cfg", ["--duration-h", "nan"], "--duration-h must be a finite number"),
        ("walk7", ["--duration-h", "8"], "--duration-h sets the exposure section"),
        ("nosec", ["--n", "5", "--duration-h", "1"], "--duration-h sets the exposure section"),
    ],
)
def test_bad_options_are_one_line(tmp_path, capsys, study, extra, message):
    cfg = tmp_path / "s.toml"
    if study == "nosec":
        cfg.write_text('[report]\nsections = ["modes"]\n')
    else:
        cfg.write_text(STUDY)
    out = tmp_path / "r.html"
    target = "walk7" if study == "walk7" else str(cfg)
    assert main(["report", target, *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    # argparse's own refusals name the command ("biodyn report: error: ")
    assert re.match(r"biodyn( report)?: error: ", err) and message in err and err.count("\n") == 1
    assert not out.exists()


def test_the_cli_bound_is_the_reports(capsys):
    # the option's bound (kept in cli/report.py so `biodyn --help` imports no analysis module)
    # is the configuration file's
    from biodyn.cli.report import _MAX_DRAWS
    from biodyn.report_exposure import MAX_EXPOSURE_DRAWS

    assert _MAX_DRAWS == MAX_EXPOSURE_DRAWS


def _fit_file(path):
    fas7 = biodyn.models.fas7()
    values = dict(zip(fas7.parameter_names, map(float, fas7._as_params("beta")), strict=True))
    fit = {"model": "fas7", "parameters": values,
           "uncertainty": {"k_c": {"se_log10": 0.05, "determined": True, "at_bound": False}},
           "correlation": {"names": ["k_c"], "matrix": [[1.0]]}}  # fmt: skip
    path.write_text(json.dumps(fit))
    return path.read_bytes()


@pytest.mark.parametrize("how", ["same name", "hard link"])
def test_the_page_never_replaces_the_fit_it_reads(tmp_path, capsys, how):
    import os

    before = _fit_file(tmp_path / "fit.json")
    cfg = tmp_path / "s.toml"
    cfg.write_text(STUDY + 'duration_h = 8.0\nn = 3\nfrom_fit = "fit.json"\n')
    out = tmp_path / "fit.json"
    if how == "hard link":
        out = tmp_path / "page.html"
        os.link(tmp_path / "fit.json", out)
    assert main(["report", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "[exposure] from_fit" in err and "would destroy the input" in err
    assert err.count("\n") == 1
    assert (tmp_path / "fit.json").read_bytes() == before
