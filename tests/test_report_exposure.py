"""The report's exposure section: Directive verdicts, uncertainty bands, transmission factors.

The page is read back and every number compared with the library's own functions on the same
record (the page prints 4 significant digits: half a unit of the 4th digit is 5e-4 relative).
"""

from __future__ import annotations

import html
import re
from pathlib import Path

import numpy as np
import pytest

import biodyn
from biodyn.cli import main
from biodyn.model import add_layer
from biodyn.uncertainty.exposure_mc import exposure_uncertainty
from biodyn.vibration.exposure import exposure, synthetic_plate_record, write_acceleration

REL = 5e-4  # the page's %.4g
LAYER = (5e4, 200.0, 0.5)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """A report of beta on a mat, 8 h a day, a record scaled to put some locations above the
    whole-body action value (0.5 m/s2 A(8)) and others below, with 30 draws."""
    tmp = tmp_path_factory.mktemp("rep")
    rec = synthetic_plate_record(duration_s=4.0, seed=7)
    rec = type(rec).from_array(rec.acceleration_ms2 * 1.5, rec.fs_hz, source="scaled")
    write_acceleration(tmp / "plate.csv", rec, header="SYNTHETIC test record")
    (tmp / "study.toml").write_text(
        '[report]\nparams = ["beta"]\nsections = ["exposure"]\nseed = 4\n'
        f"[layer]\nstiffness = {LAYER[0]}\ndamping = {LAYER[1]}\nmass = {LAYER[2]}\n"
        '[exposure]\nrecord = "plate.csv"\nduration_h = 8.0\nn = 30\nsd = 0.2\n'
    )
    out = tmp / "r.html"
    assert main(["report", str(tmp / "study.toml"), "--out", str(out)]) == 0
    from biodyn.vibration.exposure import read_acceleration

    return out, out.read_text(encoding="utf-8"), read_acceleration(tmp / "plate.csv")


def _tables(page: str) -> dict[str, list[list[str]]]:
    """Every table of the page by its caption: rows of unescaped cell texts."""
    out = {}
    for cap, body in re.findall(r"<table><caption>(.*?)</caption>(.*?)</table>", page, re.S):
        rows = re.findall(r"<tr>(.*?)</tr>", body, re.S)
        cells = [[html.unescape(c) for c in re.findall(r"<t[dh]>(.*?)</t[dh]>", r)] for r in rows]
        out[html.unescape(cap)] = cells[1:]  # without the header row
    return out


def _one(tables, start):
    hits = [v for k, v in tables.items() if k.startswith(start)]
    assert len(hits) == 1, list(tables)
    return hits[0]


def _library(record):
    fas7 = biodyn.models.fas7()
    layered = add_layer(fas7, stiffness=LAYER[0], damping=LAYER[1], mass=LAYER[2])
    p = fas7._as_params("beta")
    # beta on the layer: the foot's values and the layer's stiffness and damping
    if "beta" in layered.parameter_set_names:
        pl = np.asarray(layered.parameters("beta"), dtype=float)
    else:
        pl = np.concatenate([p, LAYER[:2]])
    return {
        "no layer": (fas7, p, exposure(fas7, record, p, duration_h=8.0)),
        "layer": (layered, pl, exposure(layered, record, pl, duration_h=8.0)),
    }


def test_directive_verdicts_are_the_librarys(page):
    _, text, record = page
    rows = _one(_tables(text), "Daily exposure and verdicts")
    lib = _library(record)
    assert len(rows) == 2 * 6  # two variants, the plate and five locations
    seen = set()
    for s, tag, loc, basis, a8, vdv, act, lim in rows:
        res = lib[tag][2]
        i = res.locations.index(loc)
        assert s == "beta" and basis == "z (k=1)"
        want_a8, want_vdv = res.a8_ms2[i], res.vdv_exposure_ms175[i]
        assert float(a8) == pytest.approx(want_a8, rel=REL)
        assert float(vdv) == pytest.approx(want_vdv, rel=REL)
        # the verdict by hand: Directive Article 3(2), 0.5 / 1.15 m/s2 or 9.1 / 21 m/s1.75
        assert act == ("yes" if want_a8 > 0.5 or want_vdv > 9.1 else "no")
        assert lim == ("yes" if want_a8 > 1.15 or want_vdv > 21.0 else "no")
        seen.add(act)
    assert seen == {"yes", "no"}  # the record puts locations on both sides of the action value


def test_uncertainty_bands_are_the_librarys(page):
    _, text, record = page
    rows = _one(_tables(text), "A(8) (m/s2) and VDV of the day (m/s1.75) over 30")
    lib = _library(record)
    got = {(r[1], r[2]): [float(x) for x in r[3:]] for r in rows}
    for tag, (mdl, prm, _) in lib.items():
        u = exposure_uncertainty(mdl, record, prm, n=30, sd=0.2, seed=4, duration_h=8.0)
        for loc, v in u["locations"].items():
            a, d = v["a8_ms2"], v["vdv_exposure_ms175"]
            want = [a["median"], a["p05"], a["p95"], d["median"], d["p05"], d["p95"]]
            np.testing.assert_allclose(got[tag, loc][:6], want, rtol=REL)
            assert got[tag, loc][6:] == pytest.approx(
                [v["p_exceeds_action"], v["p_exceeds_limit"]], abs=5e-5
            )
            assert a["p05"] <= a["median"] <= a["p95"]


def test_transmission_factors_are_with_over_without(page):
    _, text, record = page
    rows = _one(_tables(text), "a_w with the layer over a_w without")
    lib = _library(record)
    bare, on = lib["no layer"][2], lib["layer"][2]
    assert [r[1] for r in rows] == list(bare.locations[1:])  # no plate row
    for _, loc, without, with_, tf in rows:
        i = bare.locations.index(loc)
        assert float(without) == pytest.approx(bare.rms_ms2[i], rel=REL)
        assert float(with_) == pytest.approx(on.rms_ms2[i], rel=REL)
        assert float(tf) == pytest.approx(on.rms_ms2[i] / bare.rms_ms2[i], rel=REL)


def test_without_duration_or_draws_the_section_is_as_before(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text('[report]\nparams = ["beta"]\nsections = ["exposure"]\n')
    out = tmp_path / "r.html"
    assert main(["report", str(cfg), "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert "Directive 2002/44/EC verdicts" not in text and "with uncertainty" not in text
    assert "transmission factors" not in text


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("n = 10\n", "needs duration_h"),
        ("duration_h = 8.0\nn = 1\n", "n must be 2..10000"),
        ("duration_h = 8.0\nsd = 0.2\n", "give n"),
        ("duration_h = -1.0\n", "positive number of hours"),
        ('duration_h = 8.0\nn = "many"\n', "n must be an integer"),
    ],
)
def test_bad_exposure_config_is_one_line(tmp_path, capsys, extra, message):
    cfg = tmp_path / "s.toml"
    cfg.write_text(f'[report]\nsections = ["exposure"]\n[exposure]\n{extra}')
    out = tmp_path / "r.html"
    assert main(["report", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and not out.exists()


def test_the_exposure_section_in_headless_chromium(chromium, page, tmp_path):
    from test_report import _chromium, _console_messages

    log, shot = _chromium(chromium, Path(page[0]), tmp_path)
    assert _console_messages(log) == []
    assert shot.stat().st_size > 0


def test_draws_from_a_fit_in_the_report(tmp_path):
    # [exposure] from_fit: the fit's covariance draws (relative to the configuration file), its
    # sha256 in the provenance, the bands those of exposure_uncertainty(fit=...)
    import hashlib
    import json

    from biodyn.vibration.exposure import example_record

    fas7 = biodyn.models.fas7()
    values = dict(zip(fas7.parameter_names, map(float, fas7._as_params("beta")), strict=True))
    free = ["k_c", "c_a"]
    fit = {"model": "fas7", "parameters": values,
           "uncertainty": {n: {"se_log10": 0.05, "determined": True, "at_bound": False}
                           for n in free},
           "correlation": {"names": free, "matrix": [[1.0, 0.3], [0.3, 1.0]]}}  # fmt: skip
    (tmp_path / "fit.json").write_text(json.dumps(fit))
    cfg = tmp_path / "s.toml"
    cfg.write_text('[report]\nparams = ["beta"]\nsections = ["exposure"]\nseed = 2\n'
                   '[exposure]\nduration_h = 8.0\nn = 12\nfrom_fit = "fit.json"\n')  # fmt: skip
    out = tmp_path / "r.html"
    assert main(["report", str(cfg), "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    digest = hashlib.sha256((tmp_path / "fit.json").read_bytes()).hexdigest()
    assert digest in text
    rows = _one(_tables(text), "A(8) (m/s2) and VDV of the day (m/s1.75) over 12")
    u = exposure_uncertainty(fas7, example_record(), fas7._as_params("beta"), n=12, seed=2,
                             duration_h=8.0, fit=tmp_path / "fit.json")  # fmt: skip
    for r in rows:
        assert float(r[3]) == pytest.approx(u["locations"][r[2]]["a8_ms2"]["median"], rel=REL)


def test_findings_say_whether_the_layer_raises_or_lowers_a_w(page):
    """The findings' summary is counted from the library's factors (with over without, above 1:
    raised), not from the page's rounded cells."""
    _, text, record = page
    lib = _library(record)
    bare, on = lib["no layer"][2], lib["layer"][2]
    tf = np.asarray(on.rms_ms2[1:]) / np.asarray(bare.rms_ms2[1:])
    up = int(np.sum(tf > 1.0))
    if up == tf.size:
        want = "the layer raises a_w at every location for beta"
    elif up == 0:
        want = "the layer lowers a_w at every location for beta"
    else:
        want = f"the layer raises a_w at {up} of {tf.size} locations for beta"
    assert f"<li>{want}</li>" in text


@pytest.mark.parametrize(
    ("tf", "want"),
    [
        ([1.03, 1.06, 1.01], "raises a_w at every location"),
        ([0.5, 0.9, 0.99], "lowers a_w at every location"),
        ([0.5, 1.2, 1.0], "raises a_w at 1 of 3 locations"),  # 1.0 exactly: not raised
    ],
)
def test_direction_of_the_layer_counts_factors_above_one(tf, want):
    from biodyn.report_exposure import _direction

    assert _direction("alpha", tf) == f"the layer {want} for alpha"


def test_side_by_side_a_w_table_of_two_sets_and_a_mat(tmp_path):
    """The side-by-side table: a row per location, a column per set and variant, and the
    differences beta - alpha (no layer) and layer - no layer per set, each recomputed here from
    exposure() on the same record (the page's %.4g: REL, and half a unit of the 4th digit of the
    larger term for a difference)."""
    rec = synthetic_plate_record(duration_s=3.0, seed=3)
    write_acceleration(tmp_path / "plate.csv", rec, header="SYNTHETIC test record")
    (tmp_path / "study.toml").write_text(
        '[report]\nparams = ["alpha", "beta"]\nsections = ["exposure"]\n'
        f"[layer]\nstiffness = {LAYER[0]}\ndamping = {LAYER[1]}\nmass = {LAYER[2]}\n"
        '[exposure]\nrecord = "plate.csv"\n'
    )
    out = tmp_path / "r.html"
    assert main(["report", str(tmp_path / "study.toml"), "--out", str(out)]) == 0
    rows = _one(_tables(out.read_text(encoding="utf-8")), "a_w side by side")
    from biodyn.vibration.exposure import read_acceleration

    record = read_acceleration(tmp_path / "plate.csv")
    fas7 = biodyn.models.fas7()
    layered = add_layer(fas7, stiffness=LAYER[0], damping=LAYER[1], mass=LAYER[2])
    aw = {}
    for name in ("alpha", "beta"):
        p = fas7._as_params(name)
        aw[name, "no layer"] = exposure(fas7, record, p).rms_ms2
        aw[name, "layer"] = exposure(layered, record, np.concatenate([p, LAYER[:2]])).rms_ms2
    locs = exposure(fas7, record, fas7._as_params("alpha")).locations
    assert [r[0] for r in rows] == list(locs)
    order = [("alpha", "no layer"), ("alpha", "layer"), ("beta", "no layer"), ("beta", "layer")]
    for i, r in enumerate(rows):
        got = [float(c) for c in r[1:]]
        want = [aw[k][i] for k in order]
        want += [aw["beta", "no layer"][i] - aw["alpha", "no layer"][i]]
        want += [aw[n, "layer"][i] - aw[n, "no layer"][i] for n in ("alpha", "beta")]
        scale = max(abs(w) for w in want[:4])
        np.testing.assert_allclose(got[:4], want[:4], rtol=REL)
        np.testing.assert_allclose(got[4:], want[4:], rtol=REL, atol=2 * REL * scale)
