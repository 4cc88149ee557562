"""Fast guards of biodyn.report_exposure: the exposure section's parts called directly, not
through a whole report (no CLI, no Chromium).

Independent sources: the Directive 2002/44/EC values (Article 3: whole-body 0.5 / 1.15 m/s^2
A(8) and 9.1 / 21 m/s^1.75, hand-arm 2.5 / 5 m/s^2, "exceeds" strict); a pure sinusoid of ``m``
whole cycles, whose weighted r.m.s. at the plate is ``|W(f)| A / sqrt 2`` and at a location
``|T(f) W(f)| A / sqrt 2`` (``T`` from a one-frequency ``frequency_response``), ``A(8) = a_w
sqrt(T_e / 8 h)``; transmission factors and differences of hand-made results written out here.
The page prints ``%.4g``: values are chosen with 4 significant digits, or compared at 5e-4.
"""

from __future__ import annotations

import hashlib
import html
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from tests.test_report_exposure_cli import _fit_file as _fit_bytes

import biodyn
from biodyn import report_exposure as rx
from biodyn.errors import BiodynError
from biodyn.io.acceleration import AccelerationRecord
from biodyn.vibration.frequency import frequency_response
from biodyn.vibration.weighting import frequency_weighting

REL = 5e-4
LOCS = ("plate", "rearfoot", "toes")


def _tables(parts: list[str]) -> list[tuple[str, list[str], list[list[str]]]]:
    """(caption, header, rows of unescaped cells) of every table in the section's parts."""
    out = []
    for t in "".join(parts).split("<table>")[1:]:
        cap = re.search(r"<caption>(.*?)</caption>", t)
        head = [html.unescape(h) for h in re.findall(r"<th>(.*?)</th>", t)]
        body = t.split("<tbody>")[1]
        rows = [[html.unescape(c) for c in re.findall(r"<td>(.*?)</td>", r)]
                for r in re.findall(r"<tr>(.*?)</tr>", body)]  # fmt: skip
        out.append((html.unescape(cap.group(1)) if cap else "", head, rows))
    return out


def _findings(parts: list[str]) -> list[str]:
    return [html.unescape(x) for x in re.findall(r"<li>(.*?)</li>", "".join(parts), re.S)]


def _res(rms=None, a8=None, vdv=None, locations=LOCS):
    """A hand-made exposure result: only the fields the section reads."""
    f = lambda v: None if v is None else np.asarray(v, dtype=float)  # noqa: E731
    return SimpleNamespace(locations=locations, rms_ms2=f(rms), a8_ms2=f(a8),
                           vdv_exposure_ms175=f(vdv))  # fmt: skip


def _st(exposure=None, *, seed=3, config_file=None, base_dir="."):
    cfg = SimpleNamespace(exposure=dict(exposure or {}), seed=seed, config_file=config_file,
                          base_dir=base_dir)  # fmt: skip
    return SimpleNamespace(cfg=cfg, provenance=[])


def _sine(f0=8.0, amp=1.0, fs=1000.0, cycles=32):
    """A pure sinusoid of whole cycles (one DFT bin): its a_w is |W(f0)| amp / sqrt 2."""
    n = round(cycles * fs / f0)
    t = np.arange(n) / fs
    return AccelerationRecord(t, amp * np.sin(2 * np.pi * f0 * t), fs, "sine test record")


def _fas7_sine():
    """fas7 beta under a 16 Hz sine of 0.863 m/s2 amplitude (4 s, 64 cycles), 8 h a day: the
    closed forms A(8) = |T W| A / sqrt 2 and VDV of the day = |T W| A (3 T_e / 8)^(1/4) at the
    plate (T = 1) and each location, which put locations on both sides of 0.5 m/s2 and 9.1."""
    fas7 = biodyn.models.fas7()
    p = fas7._as_params("beta")
    rec = _sine(16.0, 0.863, cycles=64)
    w = abs(frequency_weighting("Wk", np.array([16.0]))[0])
    t = np.abs(np.asarray(frequency_response(fas7, np.array([16.0]), p).transmissibility))[0]
    peak = w * np.concatenate([[1.0], t]) * 0.863
    return fas7, p, rec, peak / np.sqrt(2), peak * (3 * 8 * 3600.0 / 8) ** 0.25


# ------------------------------------------------------------------ check_exposure_config
@pytest.mark.parametrize(
    "value",
    [{"n": 2, "duration_h": 8.0}, {"n": 10_000, "duration_h": 1.0, "sd": 0.0},
     {"duration_h": 0.5}, {}, {"n": 5, "duration_h": 8.0, "from_fit": "f.json"}],
)  # fmt: skip
def test_config_accepted_at_the_bounds(value):
    assert rx.check_exposure_config(Path("s.toml"), value) is None
    assert rx.MAX_EXPOSURE_DRAWS == 10_000


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ({"n": 1, "duration_h": 8.0}, "s.toml: [exposure] n must be 2..10000; got 1"),
        ({"n": 10_001, "duration_h": 8.0}, "s.toml: [exposure] n must be 2..10000; got 10001"),
        ({"n": 4}, "s.toml: [exposure] n (exposure with uncertainty) needs duration_h, the daily "
                   "exposure in hours, for A(8) and the VDV of the day"),
        ({"n": 4, "duration_h": 8.0, "sd": -0.01},
         "s.toml: [exposure] sd must be a relative SD >= 0; got -0.01"),
        ({"n": 4, "duration_h": 8.0, "sd": float("nan")},
         "s.toml: [exposure] sd must be a relative SD >= 0; got nan"),
        ({"duration_h": 0.0}, "s.toml: [exposure] duration_h must be a positive number of hours; "
                              "got 0.0"),
        ({"sd": 0.2, "duration_h": 8.0},
         "s.toml: [exposure] sd and from_fit describe the draws of n: give n"),
        ({"from_fit": "f.json"}, "s.toml: [exposure] sd and from_fit describe the draws of n: give n"),
    ],
)  # fmt: skip
def test_config_refused_with_its_message(value, message):
    with pytest.raises(BiodynError) as e:
        rx.check_exposure_config(Path("s.toml"), value)
    assert str(e.value) == message


# ------------------------------------------------------------------ Directive verdicts
def test_whole_body_verdicts_at_the_directive_values():
    """Article 3(2): above 0.5 m/s2 A(8) or 9.1 m/s1.75 the action value is exceeded, above
    1.15 or 21 the limit; a value equal to the action or limit value does not exceed it."""
    a = _res(a8=[0.5, 0.5001, 1.15], vdv=[9.1, 1.0, 21.0])
    b = _res(a8=[1.151, 0.1, 0.2], vdv=[1.0, 9.101, 21.01])
    parts = rx._verdicts("Wk", 4.0, [("alpha", "no layer", None, None, a),
                                     ("beta", "layer", None, None, b)])  # fmt: skip
    assert parts[0] == "<h3>Directive 2002/44/EC verdicts</h3>"
    ((cap, head, rows),) = _tables(parts)
    assert cap == ("Daily exposure and verdicts (whole-body, Article 3(2): action 0.5 m/s2 A(8) "
                   "or 9.1 m/s1.75, limit 1.15 m/s2 or 21 m/s1.75)")  # fmt: skip
    assert head == ["set", "variant", "location", "basis", "A(8) for 4 h (m/s2)",
                    "VDV of the day (m/s1.75)", "exceeds action", "exceeds limit"]  # fmt: skip
    assert rows == [
        ["alpha", "no layer", "plate", "z (k=1)", "0.5", "9.1", "no", "no"],
        ["alpha", "no layer", "rearfoot", "z (k=1)", "0.5001", "1", "yes", "no"],
        ["alpha", "no layer", "toes", "z (k=1)", "1.15", "21", "yes", "no"],
        ["beta", "layer", "plate", "z (k=1)", "1.151", "1", "yes", "yes"],
        ["beta", "layer", "rearfoot", "z (k=1)", "0.1", "9.101", "yes", "no"],
        ["beta", "layer", "toes", "z (k=1)", "0.2", "21.01", "yes", "yes"],
    ]
    assert parts[2] == (
        '<p class="note">The record is one axis, vertical: the basis is that axis (k = 1); the '
        "Directive takes the highest of 1.4 A_x(8), 1.4 A_y(8) and A_z(8), so horizontal "
        "vibration not in this record could raise it (biodyn exposure --axes x,y,z).</p>"
    )
    assert _findings(parts) == [
        "above the action value: alpha (no layer) rearfoot, alpha (no layer) toes, "
        "beta (layer) plate, beta (layer) rearfoot, beta (layer) toes"
    ]


def test_no_location_above_the_action_value_is_said():
    parts = rx._verdicts("Wd", 8.0, [("s", "no layer", None, None,
                                     _res(a8=[0.5, 0.4, 0.1], vdv=[9.1, 9.0, 1.0]))])  # fmt: skip
    assert _findings(parts) == ["no location of any set reaches the action value on this record"]
    assert [r[6:] for r in _tables(parts)[0][2]] == [["no", "no"]] * 3


def test_hand_arm_verdicts_use_the_hand_arm_values_and_no_vdv():
    """Article 3(1): hand-arm 2.5 / 5 m/s2 A(8), no VDV; the basis is the vector sum of the one
    (vertical) axis, i.e. that axis's A(8)."""
    r = _res(a8=[2.5, 2.501, 5.001], vdv=[50.0, 50.0, 50.0])  # a VDV is not a hand-arm value
    parts = rx._verdicts("Wh", 2.0, [("s", "no layer", None, None, r)])
    ((cap, head, rows),) = _tables(parts)
    assert (
        cap == "Daily exposure and verdicts (hand-arm, Article 3(1): action 2.5, limit 5 m/s2 A(8))"
    )
    assert head[4] == "A(8) for 2 h (m/s2)"
    assert rows == [
        ["s", "no layer", "plate", "a_hv, vector sum of z (W_h)", "2.5", "", "no", "no"],
        ["s", "no layer", "rearfoot", "a_hv, vector sum of z (W_h)", "2.501", "", "yes", "no"],
        ["s", "no layer", "toes", "a_hv, vector sum of z (W_h)", "5.001", "", "yes", "yes"],
    ]


@pytest.mark.parametrize("w", ["Wb", "Wc", "We", "Wf", "Wj", "Wm", "none"])
def test_no_verdict_for_weightings_the_directive_does_not_name(w):
    parts = rx._verdicts(
        w, 8.0, [("s", "no layer", None, None, _res(a8=[9.0] * 3, vdv=[99.0] * 3))]
    )
    assert parts == [
        '<p class="note">No Directive 2002/44/EC verdict: the Directive\'s values are for the '
        f"whole-body weightings (Wk, Wd) and the hand-arm weighting (Wh), not {w}.</p>"
    ]


def test_verdicts_of_a_sinusoid_by_its_closed_form():
    """A real exposure() of the sine: the table's A(8) and VDV of the day are the closed forms
    (within the time response's start from rest and its 0.6 % interpolation bound), and the
    verdicts those of the Directive's values applied by hand."""
    from biodyn.vibration.exposure import exposure

    fas7, p, rec, a8, vdv = _fas7_sine()
    res = exposure(fas7, rec, p, duration_h=8.0)
    rows = _tables(rx._verdicts("Wk", 8.0, [("beta", "no layer", fas7, p, res)]))[0][2]
    assert [r[2] for r in rows] == ["plate", *fas7.output_names]
    for r, a, v in zip(rows, a8, vdv, strict=True):
        assert float(r[4]) == pytest.approx(a, rel=1e-2)
        assert float(r[5]) == pytest.approx(v, rel=2e-2)
        assert r[6] == ("yes" if a > 0.5 or v > 9.1 else "no")
        assert r[7] == ("yes" if a > 1.15 or v > 21 else "no")
    assert {r[6] for r in rows} == {"yes", "no"}  # the sine puts locations on both sides


# ------------------------------------------------------------------ uncertainty
def test_uncertainty_at_zero_spread_is_the_sines_closed_form():
    """sd = 0: every draw is the nominal set, so median = 5 % = 95 % = the closed form (A(8) by
    Parseval on one bin: exact but for the |T|^2 grid's interpolation; the VDV from the causal
    filter's time response from rest: 2 %), and P(> action) is 0 or 1 as the values are."""
    fas7, p, rec, a8, vdv = _fas7_sine()
    st = _st({"n": 3, "sd": 0.0}, seed=5)
    parts = rx._uncertainty(st, rec, "Wk", 8.0, [("beta", "no layer", fas7, p, None)])
    assert parts[0] == "<h3>Exposure with uncertainty</h3>"
    ((cap, head, rows),) = _tables(parts)
    assert cap == ("A(8) (m/s2) and VDV of the day (m/s1.75) over 3 parameter draws (relative SD "
                   "0, seed 5), 8 h a day; P: share of draws above the Directive's whole-body "
                   "value (A(8) or VDV)")  # fmt: skip
    assert head == ["set", "variant", "location", "A(8) median", "A(8) 5 %", "A(8) 95 %",
                    "VDV median", "VDV 5 %", "VDV 95 %", "P(> action)", "P(> limit)"]  # fmt: skip
    assert [r[:3] for r in rows] == [["beta", "no layer", loc] for loc in fas7.output_names]
    for r, a, v in zip(rows, a8[1:], vdv[1:], strict=True):
        np.testing.assert_allclose([float(x) for x in r[3:6]], [a, a, a], rtol=1e-3)
        np.testing.assert_allclose([float(x) for x in r[6:9]], [v, v, v], rtol=2e-2)
        assert float(r[9]) == (1.0 if a > 0.5 or v > 9.1 else 0.0)
        assert float(r[10]) == (1.0 if a > 1.15 or v > 21 else 0.0)
    assert {r[9] for r in rows} == {"1", "0"}
    assert parts[2] == (
        "<p class=\"note\">The draws' A(8) is by Parseval's theorem, the record taken as one period "
        "of a periodic vibration; the A(8) of the tables above starts the foot at rest. On a short "
        "record the two differ by the foot's start-up transient (falling as 1 / record length; "
        "see docs/exposure.md). The draws' VDV is the causal weighting filter's from rest.</p>"
    )


def test_uncertainty_uses_the_configured_draws_seed_weighting_and_duration():
    """sd, n, seed, the weighting and the duration reach exposure_uncertainty: the table is
    that function's answer for those arguments (and not for its defaults)."""
    from biodyn.uncertainty.exposure_mc import exposure_uncertainty

    fas7, p, rec, _, _ = _fas7_sine()
    st = _st({"n": 4, "sd": 0.3}, seed=11)
    rows = _tables(rx._uncertainty(st, rec, "Wd", 3.0, [("beta", "layer", fas7, p, None)]))[0][2]
    u = exposure_uncertainty(fas7, rec, p, n=4, sd=0.3, seed=11, weighting="Wd", duration_h=3.0)
    for r in rows:
        v = u["locations"][r[2]]
        a, d = v["a8_ms2"], v["vdv_exposure_ms175"]
        want = [a["median"], a["p05"], a["p95"], d["median"], d["p05"], d["p95"],
                v["p_exceeds_action"], v["p_exceeds_limit"]]  # fmt: skip
        np.testing.assert_allclose([float(x) for x in r[3:]], want, rtol=REL, atol=5e-5)
        assert a["p05"] < a["p95"]  # the spread is not zero
    # the default sd (0.2) when none is configured
    rows2 = _tables(rx._uncertainty(_st({"n": 4}, seed=11), rec, "Wd", 3.0,
                                    [("beta", "layer", fas7, p, None)]))  # fmt: skip
    assert "relative SD 0.2," in rows2[0][0]
    u2 = exposure_uncertainty(fas7, rec, p, n=4, sd=0.2, seed=11, weighting="Wd", duration_h=3.0)
    for r in rows2[0][2]:
        assert float(r[5]) == pytest.approx(u2["locations"][r[2]]["a8_ms2"]["p95"], rel=REL)


def _fit_file(path: Path) -> Path:
    """A fit file of beta with one determined parameter (``test_report_exposure_cli``'s)."""
    _fit_bytes(path)
    return path


@pytest.mark.parametrize("how", ["relative", "absolute", "no config file"])
def test_draws_from_a_fit_file_resolved_and_recorded(tmp_path, monkeypatch, how):
    """from_fit relative to the configuration's folder (or the working folder without a
    configuration file, or absolute); its sha256 in the provenance; the caption says the draws'
    origin as exposure_uncertainty does."""
    from biodyn.uncertainty.exposure_mc import exposure_uncertainty

    fas7, p, rec, _, _ = _fas7_sine()
    sub = tmp_path / "cfgdir"
    sub.mkdir()
    full = _fit_file(sub / "fit.json")
    if how == "relative":
        st = _st(
            {"n": 3, "from_fit": "fit.json"}, config_file=str(sub / "s.toml"), base_dir=str(sub)
        )
    elif how == "absolute":
        st = _st({"n": 3, "from_fit": str(full)}, config_file=str(tmp_path / "s.toml"),
                 base_dir=str(tmp_path))  # fmt: skip
    else:
        monkeypatch.chdir(sub)
        st = _st({"n": 3, "from_fit": "fit.json"}, config_file=None, base_dir=str(tmp_path))
    want_path = str(full) if how != "no config file" else "fit.json"  # as the user wrote it
    parts = rx._uncertainty(st, rec, "Wk", 8.0, [("beta", "no layer", fas7, p, None)])
    digest = hashlib.sha256(full.read_bytes()).hexdigest()
    assert st.provenance == [("exposure draws: fit", f"{want_path} sha256 {digest}")]
    u = exposure_uncertainty(fas7, rec, p, n=3, seed=3, duration_h=8.0, fit=want_path)
    ((cap, _, rows),) = _tables(parts)
    assert f"over 3 parameter draws ({u['draws']}, seed 3)" in cap
    assert "fit covariance (" in cap and "relative SD" not in cap
    for r in rows:
        assert float(r[3]) == pytest.approx(u["locations"][r[2]]["a8_ms2"]["median"], rel=REL)


def test_extras_choose_their_parts():
    """Verdicts only with a duration, uncertainty only with n, transmission only with a layer."""
    fas7, p, rec, _, _ = _fas7_sine()
    r = _res(rms=[1.0, 2.0, 3.0], a8=[0.1, 0.2, 0.3], vdv=[1.0, 1.0, 1.0])
    bare = [("s", "no layer", fas7, p, r)]
    assert rx.exposure_extras(_st(), rec, "Wk", None, bare) == []
    heads = [
        x for x in rx.exposure_extras(_st({"n": 2}), rec, "Wk", 8.0, bare) if x.startswith("<h3>")
    ]
    assert heads == ["<h3>Directive 2002/44/EC verdicts</h3>", "<h3>Exposure with uncertainty</h3>"]
    rec2 = SimpleNamespace(source="rec")
    both = [*bare, ("s", "layer", fas7, p, _res(rms=[1.0, 1.0, 1.0]))]
    heads = [x for x in rx.exposure_extras(_st(), rec2, "Wk", None, both) if x.startswith("<h3>")]
    assert heads == ["<h3>Footwear transmission factors</h3>"]
    # all three, in this order, each with the section's weighting
    parts = rx.exposure_extras(_st({"n": 2}), rec, "Wd", 8.0, [*both[:1], (*both[1][:4], r)])
    heads = [x for x in parts if x.startswith("<h3>")]
    assert heads == ["<h3>Directive 2002/44/EC verdicts</h3>", "<h3>Exposure with uncertainty</h3>",
                     "<h3>Footwear transmission factors</h3>"]  # fmt: skip
    assert [c for c, _, _ in _tables(parts)][-1].startswith(
        "a_w with the layer over a_w without, Wd-weighted, on sine test record"
    )
    # n without a duration (refused by check_exposure_config first): not a silent 0 h answer
    with pytest.raises(BiodynError, match="duration_h must be a positive number of hours"):
        rx.exposure_extras(_st({"n": 2}), rec, "Wk", None, bare)


# ------------------------------------------------------------------ transmission factors
def test_transmission_factors_with_over_without_per_set():
    """a_w with over without, the plate left out, per set (a layer of a set without a bare
    result is skipped), and the findings: direction, least and most."""
    rec = SimpleNamespace(source="my record")
    results = [
        ("a", "no layer", None, None, _res(rms=[1.0, 2.0, 4.0])),
        ("a", "layer", None, None, _res(rms=[9.0, 1.0, 5.0])),  # 0.5 and 1.25
        ("b", "no layer", None, None, _res(rms=[1.0, 4.0, 2.0])),
        ("b", "layer", None, None, _res(rms=[1.0, 1.0, 1.5])),  # 0.25 and 0.75
        ("c", "layer", None, None, _res(rms=[1.0, 1.0, 1.0])),  # no bare c: skipped
    ]
    parts = rx._transmission("Wd", rec, results)
    assert parts[0] == "<h3>Footwear transmission factors</h3>"
    ((cap, head, rows),) = _tables(parts)
    assert cap == ("a_w with the layer over a_w without, Wd-weighted, on my record (the analogue "
                   "of a seat's SEAT value; below 1: the layer attenuates)")  # fmt: skip
    assert head == ["set", "location", "a_w without (m/s2)", "a_w with the layer (m/s2)",
                    "transmission factor"]  # fmt: skip
    assert rows == [
        ["a", "rearfoot", "2", "1", "0.5"],
        ["a", "toes", "4", "5", "1.25"],
        ["b", "rearfoot", "4", "1", "0.25"],
        ["b", "toes", "2", "1.5", "0.75"],
    ]
    assert _findings(parts) == [
        "the layer raises a_w at 1 of 2 locations for a",
        "for a the layer passes 0.5 of the Wd-weighted a_w at the rearfoot (least) and 1.25 at "
        "the toes (most)",
        "the layer lowers a_w at every location for b",
        "for b the layer passes 0.25 of the Wd-weighted a_w at the rearfoot (least) and 0.75 at "
        "the toes (most)",
    ]


def test_transmission_least_and_most_are_found_anywhere():
    """The least and the most passing locations by value, not by position."""
    locs = ("plate", "rearfoot", "midfoot", "toes")
    results = [("s", "no layer", None, None, _res(rms=[1, 1, 1, 1], locations=locs)),
               ("s", "layer", None, None, _res(rms=[5, 2, 0.25, 1.5], locations=locs))]  # fmt: skip
    f = _findings(rx._transmission("Wk", SimpleNamespace(source="r"), results))
    assert f == ["the layer raises a_w at 2 of 3 locations for s",
                 "for s the layer passes 0.25 of the Wk-weighted a_w at the midfoot (least) and "
                 "2 at the rearfoot (most)"]  # fmt: skip


@pytest.mark.parametrize(
    ("tf", "want"),
    [([1.5, 2.0], "raises a_w at every location"), ([1.0, 1.0], "lowers a_w at every location"),
     ([1.0001, 1.0], "raises a_w at 1 of 2 locations")],
)  # fmt: skip
def test_direction_at_one(tf, want):
    assert rx._direction("x", tf) == f"the layer {want} for x"


# ------------------------------------------------------------------ side by side
def test_side_by_side_of_two_sets_with_layers():
    rec = SimpleNamespace(source="rec.csv")
    results = [
        ("a", "no layer", None, None, _res(rms=[1.0, 2.0, 3.0])),
        ("a", "layer", None, None, _res(rms=[1.0, 1.5, 3.5])),
        ("b", "no layer", None, None, _res(rms=[1.0, 2.5, 2.0])),
        ("b", "layer", None, None, _res(rms=[1.0, 2.0, 2.5])),
    ]
    ((cap, head, rows),) = _tables(rx.exposure_side_by_side("Wk", rec, results))
    assert cap == "a_w side by side (m/s2), Wk-weighted, rec.csv"
    assert head == ["location", "a (no layer)", "a (layer)", "b (no layer)", "b (layer)",
                    "b - a", "a: layer - no layer", "b: layer - no layer"]  # fmt: skip
    assert rows == [
        ["plate", "1", "1", "1", "1", "0", "0", "0"],
        ["rearfoot", "2", "1.5", "2.5", "2", "0.5", "-0.5", "-0.5"],
        ["toes", "3", "3.5", "2", "2.5", "-1", "0.5", "0.5"],
    ]


def test_side_by_side_without_layers_and_of_one_set():
    rec = SimpleNamespace(source="r")
    two = [("a", "no layer", None, None, _res(rms=[1.0, 2.0, 3.0])),
           ("b", "no layer", None, None, _res(rms=[1.0, 2.25, 2.0]))]  # fmt: skip
    ((_, head, rows),) = _tables(rx.exposure_side_by_side("Wd", rec, two))
    assert head == ["location", "a", "b", "b - a"]
    assert rows[1] == ["rearfoot", "2", "2.25", "0.25"]
    ((_, head, rows),) = _tables(rx.exposure_side_by_side("Wd", rec, two[:1]))
    assert head == ["location", "a"] and rows[2] == ["toes", "3"]
