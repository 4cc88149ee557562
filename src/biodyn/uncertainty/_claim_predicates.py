"""The predicates of the claims check: one function per group of statements.

Each returns :class:`~biodyn.uncertainty.claims.Claim` rows; :func:`biodyn.uncertainty.claims.check_claims`
puts them together.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from biodyn.uncertainty._claim_types import (
    BAND_CLEARANCE,
    BANDS,
    EXP_VARIABILITY,
    F_LOSS,
    IDENT_MIN,
    LAG_THRESHOLD,
    LIGAMENTS,
    LOSS_FACTOR_RANGES,
    M_HALF,
    OUT_OF_BAND,
    REF_C,
    REF_K,
    STIFFNESS_RANGES,
    SUBASHI_FOOT,
    Claim,
    FloatArray,
    _c,
    _Set,
    local_maxima,
)
from biodyn.uncertainty.montecarlo import MonteCarloResult, monte_carlo
from biodyn.uncertainty.phase import restricted_cov
from biodyn.vibration.energy import modal_energy, peak_energy
from biodyn.vibration.frequency import displacements, frequency_response


def _goggins(s: _Set, applies: str) -> list[Claim]:
    f = np.geomspace(10.0, 200.0, 4000)
    t = np.abs(frequency_response(s.m, f, s.p, locations=tuple(BANDS)).transmissibility)
    out = []
    for j, (loc, (lo, hi)) in enumerate(BANDS.items()):
        a = t[:, j]
        i = int(np.argmax(a))
        fp, hp = float(f[i]), float(a[i])
        outside = local_maxima(a) & ((f < lo) | (f > hi))
        io = int(np.argmax(np.where(outside, a, -1.0)))
        ho = float(a[io]) if outside.any() else 0.0
        m = min(
            np.log(fp / lo) - BAND_CLEARANCE,
            np.log(hi / fp) - BAND_CLEARANCE,
            np.log(OUT_OF_BAND * hp / max(ho, 1e-12)),
            np.log(hp),
        )
        other = f"largest out-of-band local max {ho:.3g} at {f[io]:.1f} Hz" if ho else "none"
        out.append(
            _c(
                f"G-{loc}",
                f"{loc} resonance in the Goggins et al. (2019) band {lo:g}-{hi:g} Hz",
                m,
                f"largest |T| over 10-200 Hz at {fp:.1f} Hz (|T| {hp:.3g}), at least 2 % (log) "
                f"inside the band, |T| > 1, and no out-of-band local max above 0.9 x it ({other}). "
                "margin: smallest of the log clearances",
                applies,
            )
        )
    return out


def _ranges(s: _Set) -> list[Claim]:
    out = []
    worst, txt = np.inf, []
    for n, (lo, hi) in STIFFNESS_RANGES.items():
        m = min(np.log(s[n] / lo), np.log(hi / s[n]))
        worst = min(worst, m)
        txt.append(f"{n} {s[n]:.3g}")
    out.append(
        _c(
            "C1-k",
            "The stiffness and damping parameters of the model were in accordance with literature values",
            worst,
            "every foot stiffness inside its cited range (k_d: Kitaoka et al. 1994, 1.03e5-3.05e5 "
            "N/m; soles 5e3-1e6 N/m; arch ligaments 1e5-1e7 N/m, ours): "
            + ", ".join(txt)
            + ". margin: log distance inside the nearest bound",
            "both",
        )
    )
    for cid, els, what in (
        ("L-sole", "efg", "heel pad / plantar tissue"),
        ("L-ligament", LIGAMENTS, "ligament, tendon, fascia"),
    ):
        worst, txt = np.inf, []
        for e in els:
            lo, hi = LOSS_FACTOR_RANGES[e]
            eta = s.loss(e)
            worst = min(worst, np.log(eta / lo), np.log(hi / eta))
            txt.append(f"{e} {eta:.3g} ({s.loss(e, 10.0):.3g}-{s.loss(e, 100.0):.3g})")
        lo, hi = LOSS_FACTOR_RANGES[els[0]]
        out.append(
            _c(
                cid,
                "(C1, tissue-like elements) the sole is viscoelastic tissue that returns most of the "
                "energy it stores"
                if cid == "L-sole"
                else "(C1, tissue-like elements) ligaments and tendon are lightly damped",
                worst,
                f"loss factor w c / k at {F_LOSS:.1f} Hz (the log-centre of 10-100 Hz) within the "
                f"measured {what} range {lo:.3f}-{hi:.3f}: "
                + ", ".join(txt)
                + " (in brackets at 10 and 100 Hz). margin: log distance inside the range",
                "both",
            )
        )
    return out


def _identifiability(s: _Set) -> dict[str, float]:
    names = [n for n in s.m.parameter_names if n[:2] in ("k_", "c_")]
    batch = np.repeat(s.p[None], len(names) + 1, axis=0)
    for j, n in enumerate(names):
        batch[j + 1, s.m.parameter_names.index(n)] *= 1.5
    ft, fa = np.arange(10.0, 101.0), np.arange(2.0, 21.0)
    t = np.abs(frequency_response(s.m, ft, batch).transmissibility)
    am = np.abs(frequency_response(s.m, fa, batch).apparent_mass)
    d_t = np.sqrt(np.mean((t[1:] - t[:1]) ** 2, axis=1)).max(axis=-1)
    d_am = np.sqrt(np.mean((am[1:] - am[:1]) ** 2, axis=1))
    return {n: float(v) for n, v in zip(names, np.maximum(d_t, d_am), strict=True)}


def _mechanisms(s: _Set, role: str, ident: dict[str, float]) -> list[Claim]:
    out = []
    relevant = {n: v for n, v in ident.items() if n not in ("c_b", "c_c", "c_d")}
    weakest = min(relevant, key=relevant.__getitem__)
    dead = [n for n, v in relevant.items() if v < IDENT_MIN]
    out.append(
        _c(
            "I1",
            "(mechanism) every stiffness and every damping but the ligaments' matters",
            float(np.log(relevant[weakest] / IDENT_MIN)),
            "x1.5 on each k and c (but c_b, c_c, c_d) moves |T| over 10-100 Hz (worst location) or "
            f"|AM| over 2-20 Hz by >= {IDENT_MIN} rms; weakest {weakest} {relevant[weakest]:.3g}"
            + (f"; below: {', '.join(dead)}" if dead else "")
            + "; ligament dampings (reported, not required): "
            + ", ".join(f"{n} {ident[n]:.3g}" for n in ("c_b", "c_c", "c_d"))
            + ". margin: log(weakest / 0.02)",
            "both",
        )
    )
    if role == "alpha":
        out.append(
            _c(
                "D2-matters",
                "k_e = 9.6 kN.m-1 ... describing the rearfoot sole stiffness (set alpha)",
                float(np.log(ident["k_e"] / IDENT_MIN)),
                f"the paper's one element value changes the response: k_e x1.5 moves an output by "
                f"{ident['k_e']:.3g} rms (>= {IDENT_MIN}). margin: log(effect / 0.02)",
                "alpha",
            )
        )
    if role == "beta":
        f_am, _ = s.am_peak()
        me = modal_energy(s.m, s.p)
        i = int(np.argmin(np.abs(np.log(me.natural_frequencies_hz / f_am))))
        st = dict(zip(me.elements, me.strain[i].tolist(), strict=True))
        ah = st["a"] + st["h"]
        top = max(st, key=st.__getitem__)
        out.append(
            _c(
                "M3",
                "The two masses account for the flexibility of the upper body and allow the "
                "replication of the main whole-body resonance around 5 Hz",
                ah - 0.5,
                f"the undamped mode nearest the apparent-mass peak ({me.natural_frequencies_hz[i]:.2f} "
                f"Hz) stores more than half of its strain energy in a and h: {ah:.2f} (largest: "
                f"{top} {st[top]:.2f}). margin: share - 0.5",
                "beta",
            )
        )
    out.append(_dashpot(s))
    return out


def _dashpot(s: _Set) -> Claim:
    carried = []
    for loc in BANDS:
        pe = peak_energy(s.m, s.p, loc, (10.0, 200.0))
        if pe.dashpot_carried:
            carried.append(f"{loc} via {','.join(pe.carrying_elements)}")
    return _c(
        "I7",
        "(issue 7) no peak exists only because a dashpot carries a mass on a far too soft spring",
        -1.0 if carried else 1.0,
        "no ankle, midfoot or toe peak dashpot-carried (biodyn.vibration.energy.peak_energy: an "
        "element on the peak mode's dominant body with w c / k > 10)"
        + (f"; carried: {'; '.join(carried)}" if carried else "")
        + ". margin: +1 holds, -1 fails",
        "both",
    )


def _sole_forces(s: _Set) -> float:
    w = 2 * np.pi * np.arange(2.0, 21.0)
    _, h = displacements(s.m, w, s.p[None])
    d = s.m.element_deformation_matrix()
    n = s.m.n_dof
    delta = (h @ d[:, :n].T + d[:, n])[0]
    k, c = s.m.element_stiffness(s.p), s.m.element_damping(s.p)
    force = np.abs((k + 1j * w[:, None] * c) * delta)
    sole = [s.m.element_names.index(e) for e in "efg"]
    return float((force[:, sole[0]] / force[:, sole].sum(axis=1)).min())


def _log_order(a: float, b: float) -> float:
    """log(a / b): positive when a > b."""
    return float(np.log(a / b))


def _elements(s: _Set, role: str) -> list[Claim]:
    out: list[Claim] = []
    ks = s["k_e"] + s["k_f"] + s["k_g"]
    out.append(
        _c(
            "D3",
            "Subashi et al. (2008), reported a foot stiffness of 2.4e5 N/m, comparable to the "
            "values reported in this study",
            1.0 - abs(np.log10(ks / SUBASHI_FOOT)),
            f"k_e + k_f + k_g = {ks:.3g} N/m within a decade of 2.4e5. margin: 1 - |log10 ratio|",
            "both",
        )
    )
    sole = [
        ("k_f > k_e", _log_order(s["k_f"], s["k_e"])),
        ("k_f > k_g", _log_order(s["k_f"], s["k_g"])),
        ("c_f < c_e", _log_order(s["c_e"], s["c_f"])),
        ("c_f < c_g", _log_order(s["c_g"], s["c_f"])),
    ]
    d4 = "the midfoot was stiffer and had lower absorbing capability than the rearfoot and the forefoot (Table 2)"
    out.append(
        _c(
            "D4-sole",
            d4,
            min(m for _, m in sole),
            "sole reading (the plantar tissue in contact: midfoot contact f against the rearfoot e "
            "and the toes g; absorbing capability = the damping coefficient, the Table 2 quantity): "
            + ", ".join(f"{n} {m:+.2f}" for n, m in sole)
            + ". margin: smallest log ratio",
            "both",
        )
    )
    lig = [(f"k_{a} > k_{b}", _log_order(s[f"k_{a}"], s[f"k_{b}"])) for a in "bc" for b in "ef"] + [
        (f"c_{a} < c_{b}", _log_order(s[f"c_{b}"], s[f"c_{a}"])) for a in "bc" for b in "ef"
    ]
    out.append(
        _c(
            "D4-ligament",
            d4,
            min(m for _, m in lig),
            "the project's old reading (midfoot = the arch ligaments b, c against the soles e, f): "
            + ", ".join(f"{n} {m:+.2f}" for n, m in lig)
            + ". margin: smallest log ratio",
            "both",
        )
    )
    skin = [
        (
            "min k_efg > max k_bcd",
            _log_order(min(s[f"k_{e}"] for e in "efg"), max(s[f"k_{e}"] for e in "bcd")),
        ),
        (
            "max c_efg < min c_bcd",
            _log_order(min(s[f"c_{e}"] for e in "bcd"), max(s[f"c_{e}"] for e in "efg")),
        ),
    ]
    out.append(
        _c(
            "D4b",
            "the present study is in accordance with HTV models where the stiffness values are "
            "higher and the damping values are lower at the skin directly in contact with the "
            "vibrating sources",
            min(m for _, m in skin),
            "the sole elements in contact (e, f, g) stiffer and less damped than the foot's inner "
            "elements (b, c, d): "
            + ", ".join(f"{n} {m:+.2f}" for n, m in skin)
            + ". margin: smallest log ratio",
            "both",
        )
    )
    out.append(
        _c(
            "D8",
            "the apparent mass is mainly concentrated on the talus (Tarabini et al. 2014)",
            _sole_forces(s) - 0.5,
            f"heel pad e carries more than half of the sole force at every 2-20 Hz: min share "
            f"{_sole_forces(s):.2f}. margin: share - 0.5",
            "both",
        )
    )
    tot = float(s.m.static_mass(s.p))
    out.append(
        _c(
            "M2",
            "Masses m_b and m_c were computed ... considering half of the whole-body mass",
            2e-4 - abs(tot - M_HALF),
            f"static mass of the model {tot:.4f} kg = 70.1 / 2 kg to 2e-4 kg. margin: kg",
            "both",
        )
    )
    out += _upper_body(s, role)
    return out


def _upper_body(s: _Set, role: str) -> list[Claim]:
    out = []
    ref = {"k_a": REF_K, "k_h": REF_K, "c_a": REF_C, "c_h": REF_C}
    ratio = {n: s[n] / r for n, r in ref.items()}
    which = ("k_h", "c_h") if role == "alpha" else tuple(ref)
    stand = (
        f"standing-body stand-in REF_K {REF_K:.3g} N/m, REF_C {REF_C:.3g} N s/m (half the body "
        "mass at 5 Hz, damping ratio 0.475 of Fairley and Griffin 1989; Matsumoto and Griffin's "
        "own values are not in our sources)"
    )
    out.append(
        _c(
            "D5",
            "The parameters describing the connection between the ankle, mass m_b and m_c were "
            "comparable to ones in Matsumoto and Griffin (2003)",
            min(1.0 - abs(np.log10(ratio[n])) for n in which),
            f"{', '.join(which)} within a decade of the {stand}: "
            + ", ".join(f"{n} {ratio[n]:.3g} x ref" for n in which)
            + (" (alpha's k_a, c_a are lower: D6)" if role == "alpha" else "")
            + ". margin: 1 - largest |log10 ratio|",
            "both",
        )
    )
    if role == "alpha":
        out.append(
            _c(
                "D6",
                "Set alpha, had lower stiffness k_a and damping c_a values, compared to values in "
                "Matsumoto and Griffin (2003)",
                min(-np.log(ratio["k_a"]), -np.log(ratio["c_a"])),
                f"k_a {ratio['k_a']:.3g} x ref, c_a {ratio['c_a']:.3g} x ref, both < 1 ({stand}). "
                "margin: smallest log ratio",
                "alpha",
            )
        )
    else:
        out.append(
            _c(
                "D7",
                "using the Set beta, k_h was of the same order of magnitude than in Matsumoto and "
                "Griffin (2003)",
                1.0 - abs(np.log10(ratio["k_h"])),
                f"k_h {ratio['k_h']:.3g} x REF_K, within a decade. margin: 1 - |log10 ratio|",
                "beta",
            )
        )
        out.append(
            _c(
                "D7'",
                "while k_a, c_a and c_h were higher",
                min(np.log(ratio[n]) for n in ("k_a", "c_a", "c_h")),
                ", ".join(f"{n} {ratio[n]:.3g} x ref" for n in ("k_a", "c_a", "c_h"))
                + f", all > 1 ({stand}). margin: smallest log ratio",
                "beta",
            )
        )
        parts = [
            ("k_g > k_e", _log_order(s["k_g"], s["k_e"])),
            ("k_g > k_f", _log_order(s["k_g"], s["k_f"])),
            ("k_c > k_b", _log_order(s["k_c"], s["k_b"])),
        ]
        out.append(
            _c(
                "D15",
                "forefoot and toes (that are rigidly connected to the supporting surface, as shown "
                "by the stiffnesses k_c and k_g",
                min(m for _, m in parts),
                ", ".join(f"{n} {m:+.2f}" for n, m in parts) + ". margin: smallest log ratio",
                "beta",
            )
        )
    return out


def _apparent_mass(s: _Set, role: str) -> list[Claim]:
    f, a = s.am_peak()
    if role == "alpha":
        return [
            _c(
                "R6",
                "the body's main resonance was estimated below 1 Hz while it was expected around 5 Hz",
                float(np.log(1.0 / f)),
                f"normalized apparent-mass peak at {f:.2f} Hz (0.01 Hz grid) below 1 Hz. "
                "margin: log(1 Hz / peak)",
                "alpha",
            )
        ]
    return [
        _c(
            "R8",
            "the apparent mass modelling reproduces the main body resonance at 5 Hz",
            min(np.log(f / 4.5), np.log(6.5 / f), np.log(a / 1.3), np.log(2.5 / a)),
            f"apparent-mass peak {f:.2f} Hz in 4.5-6.5 Hz (standing subjects) with modulus "
            f"{a:.2f} in 1.3-2.5 (ours: a damped resonance). margin: smallest log clearance",
            "beta",
        )
    ]


def _cov_cells(mc: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
    """SD/|mean| COV of modulus and phase per (location, COV frequency), and the nominal lag."""
    tab = mc.cov["sd_over_mean"]
    f = mc.frequency_hz
    idx = np.searchsorted(f, tab.t_frequency_hz)
    lag = -np.unwrap(np.angle(mc.nominal_transmissibility), axis=0)[idx].T  # (L, 5)
    return np.asarray(tab.t_modulus), np.asarray(tab.t_phase), lag


def _monte_carlo(s: _Set, role: str, n: int, seed: int) -> list[Claim]:
    mc = monte_carlo(s.m, s.p, n=n, sd=0.2, seed=seed)
    assert isinstance(mc, MonteCarloResult)  # one vector: one study (typed for an array's ndim)
    f = mc.frequency_hz
    band = (f >= 10.0) & (f <= 100.0)
    sd = mc.t_spread.modulus_sd[band].mean(axis=0)  # per location
    worst = int(np.argmax(sd))
    out = [
        _c(
            "R9",
            "a variation of 20 % of the stiffness and damping led to a variation of the modelled "
            "transmissibility lower than the experimental variability",
            EXP_VARIABILITY - float(sd[worst]),
            "per location, the mean over 10-100 Hz of the SD of |T| over "
            f"{n} draws (seed {seed}) below 0.52: "
            + ", ".join(f"{loc} {v:.3f}" for loc, v in zip(mc.locations, sd, strict=True))
            + ". margin: 0.52 - worst",
            "both",
        )
    ]
    mod, ph, lag = _cov_cells(mc)
    r_mod, r_ph = restricted_cov(mod, -lag, LAG_THRESHOLD), restricted_cov(ph, -lag, LAG_THRESHOLD)
    sel = r_ph.mask
    cm, cp = float(mod.mean()), float(ph.mean())
    lm, lp = r_mod.mean, r_ph.mean
    all_txt = f"all {mod.size} cells: modulus {100 * cm:.1f} %, phase {100 * cp:.1f} %"
    lag_txt = (
        f"{int(sel.sum())} cells with nominal lag > {LAG_THRESHOLD} rad: modulus {100 * lm:.1f} %, "
        f"phase {100 * lp:.1f} %"
    )
    est = "mean COV (SD/|mean|, phase relative to the nominal, biodyn.uncertainty.montecarlo)"
    lag_m = None if not sel.any() else float(np.log(lm / (1.02 * lp)))
    if role == "alpha":
        q = "The transmissibility modulus was more affected by the model parameters variations than the phase"
        out.append(
            _c(
                "R10",
                q,
                float(np.log(cm / (1.02 * cp))),
                f"{est}, modulus > 1.02 x phase; {all_txt}. margin: log ratio",
                "alpha",
            )
        )
        out.append(
            _c(
                "R10-lag",
                q,
                lag_m,
                f"as R10 on the cells where the phase is not near 0; {lag_txt}. margin: log ratio",
                "alpha",
            )
        )
    else:
        q = "Considering the Set beta, similar results were obtained: COV_T^arg = 23 +/- 14 %, and COV_T^mod = 10 +/- 8 %"
        out.append(
            _c(
                "R11-literal",
                q,
                float(np.log(cp / (1.02 * cm))),
                f"labels as printed: phase COV > 1.02 x modulus COV; {all_txt}. margin: log ratio",
                "beta",
            )
        )
        out.append(
            _c(
                "R11-swapped",
                q,
                float(np.log(cm / (1.02 * cp))),
                f"'similar results' (labels swapped): modulus > 1.02 x phase; {all_txt}. margin: log ratio",
                "beta",
            )
        )
        out.append(
            _c(
                "R11-lag",
                q,
                lag_m,
                f"as R11-swapped on the cells where the phase is not near 0; {lag_txt}. margin: log ratio",
                "beta",
            )
        )
    return out


def _cross(a: _Set, b: _Set) -> list[Claim]:
    """Statements comparing alpha and beta."""
    out = []

    def ratios(names: tuple[str, ...]) -> list[tuple[str, float]]:
        return [(n, float(np.log(b[n] / a[n]) - np.log(1.001))) for n in names]

    def claim(cid: str, q: str, parts: list[tuple[str, float]], how: str) -> Claim:
        return _c(
            cid,
            q,
            min(m for _, m in parts),
            how
            + ": "
            + ", ".join(f"{n} {np.exp(m) * 1.001:.3g}" for n, m in parts)
            + " (beta / alpha). margin: smallest log ratio beyond 1.001",
            "alpha+beta",
        )

    out.append(
        claim(
            "R2",
            "Using the apparent mass in the optimization function led to a generalized increase of stiffness (Table 2)",
            ratios(("k_a", "k_b", "k_c", "k_d", "k_e", "k_f", "k_g")),
            "every stiffness but k_h (higher in alpha by D11) higher in beta",
        )
    )
    out.append(
        claim(
            "R3",
            "the damping obtained ... (Set beta) were higher than those obtained by fitting the transmissibility (Set alpha), but for the rearfoot",
            ratios(("c_a", "c_b", "c_c", "c_d", "c_f", "c_g", "c_h")),
            "every damping but the heel pad's higher in beta",
        )
    )
    r3e = float(np.log(a["c_e"] / b["c_e"]) - np.log(1.001))
    out.append(
        _c(
            "R3'",
            "... but for the rearfoot",
            r3e,
            f"c_e (the rearfoot sole) lower in beta: beta / alpha {b['c_e'] / a['c_e']:.3g}. margin: log ratio",
            "alpha+beta",
        )
    )
    out.append(
        claim(
            "D9",
            "Comparing the two sets ..., the stiffness and damping of the ligaments and tendons increased",
            ratios(("k_b", "k_c", "k_d", "c_b", "c_c", "c_d")),
            "b, c (ligaments) and d (plantar aponeurosis) stiffer and more damped in beta",
        )
    )
    me = modal_energy(a.m, a.p)
    phi = me.mode_shapes[:, 0]
    ib, ic = a.m.coordinate_names.index("y_B"), a.m.coordinate_names.index("y_C")
    rel = float(abs(phi[ib] - phi[ic]) / abs(phi[ic]))
    kh = float(np.log(a["k_h"] / b["k_h"]) - np.log(1.001))
    out.append(
        _c(
            "D11",
            "the reconstruction of the apparent mass is an approximation of the main resonance of the human body. This behaviour is due to the high connection stiffness between masses m_c and m_b",
            min(kh, float(np.log(0.1 / rel))),
            f"k_h(alpha) / k_h(beta) {a['k_h'] / b['k_h']:.3g} > 1 and m_b, m_c moving as one in alpha's lowest mode (relative motion {rel:.3g} < 0.1). margin: smallest log ratio",
            "alpha+beta",
        )
    )
    fa, _ = a.am_peak()
    fb, _ = b.am_peak()
    d12 = min(np.log(1.0 / fa), np.log(fb / 4.5), np.log(6.5 / fb))
    out.append(
        _c(
            "D12",
            "Using the coefficient Set beta, the FAS model was able to reproduce better the apparent mass",
            float(d12),
            f"beta's peak {fb:.2f} Hz in 4.5-6.5 Hz, alpha's {fa:.2f} Hz below 1 Hz (R6, R8). margin: smallest log clearance",
            "alpha+beta",
        )
    )
    sub = b.p.copy()
    for n in ("k_c", "k_g"):
        sub[b.m.parameter_names.index(n)] = a[n]
    ft, fam = np.arange(10.0, 101.0), np.arange(2.0, 21.0)
    tb = frequency_response(b.m, ft, b.p).location("midfoot")
    ts = frequency_response(b.m, ft, sub).location("midfoot")
    ab = frequency_response(b.m, fam, b.p).apparent_mass
    as_ = frequency_response(b.m, fam, sub).apparent_mass
    dm = float(np.sqrt(np.mean((np.abs(ts) - np.abs(tb)) ** 2)))
    da = float(np.sqrt(np.mean((np.abs(as_) - np.abs(ab)) ** 2)))
    out.append(
        _c(
            "D16",
            "the substitution of k_c and k_g derived from Set alpha (by keeping all other parameters of Set beta) worsen the reconstructed transmissibility at the midfoot and the apparent mass",
            min(np.log(dm / 0.05), np.log(da / 0.01)),
            f"the substitution moves beta's midfoot |T| by {dm:.3g} rms (>= 0.05) and |AM| by {da:.3g} rms (>= 0.01) (beta's curves stand in for the data it fits). margin: smallest log ratio",
            "alpha+beta",
        )
    )
    return out
