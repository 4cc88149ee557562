"""Tune the fas7 parameter sets ``alpha`` and ``beta`` (OUR fit, not the paper's Table 2).

The paper's Table 2 (fitted stiffness and damping) and its measured curves are missing from our
copy, so biodyn ships documented *estimates* labelled as ours. This tool tunes both sets and the
split ``m_b : m_c`` (shared: the masses are the body's, not the fit's) at once so that the
checkable statements of the paper hold (the claims catalogue, ``docs/models/fas7_claims.md``),
inside the plausible range of every element from the literature (``RANGES``; sources in
``docs/models/fas7.md``).

Method: ``scipy.optimize.minimize(method="COBYLA")`` with every statement an inequality
constraint (COBYLA keeps constraints apart from the objective: a violated claim is never traded
silently against it), restarted with shrinking trust regions (``RESTART_RHO``) from a hand-made
physical start (``START_*``) and seeded perturbations of it; the start with the smallest total
violation, then the smallest objective, wins. The result and every violated constraint, with its
margin, are printed to stderr: where claims cannot hold together the output is the best
trade-off and says which ones conflict and by how much.

Constraints (each a claim or an already-holding requirement; quotes in the catalogue), both sets:
transmissibility peaks (largest |T| over 10-200 Hz, parabolic interpolation on a log grid) in
the Goggins et al. (2019) bands ankle 16-39, midfoot 51-84, toes 99-147 Hz, 2 % (log) inside,
with a modulus in 1.2-3.5 (ours) and no out-of-band local maximum above 0.9 x the peak; no peak
carried by a dashpot (``biodyn.vibration.energy``); Monte Carlo (64 common random draws, 20 % SD
on the sixteen k and c) SD of |T| below the experimental 0.52 at the worst location; every tissue
loss factor w c / k at 31.6 Hz inside its measured range (``LOSS``: the dampings of b..g are
searched as loss factors, so this is a bound); x1.5 on every k and c but the ligaments' dampings
moves |T| (10-100 Hz) or |AM| (2-20 Hz) by >= 0.02 rms (alpha's k_h, c_h reported, not enforced:
``ALPHA_REPORTED``); the arch ligaments b, c stiffer than the soles e, f; D4 in its sole reading
(k_f > k_e, c_f below c_e and c_g); the heel pad e carrying more than half of the sole force over
2-20 Hz; the total sole stiffness within a decade of 2.4e5 N/m (Subashi et al. 2008). Beta:
apparent-mass peak in 4.5-6.5 Hz with modulus 1.3-2.5 (ours), the undamped mode nearest it with
more than half of its strain energy in a and h (section 2's 5 Hz mechanism), k_g the stiffest
sole element, k_c > k_b, k_h within a decade of ``REF_K`` (``--d7prime``: k_a, c_a, c_h above
``REF_K``, ``REF_C`` too). Alpha: k_e = 9.6 kN/m (paper section 4), apparent-mass peak below 1 Hz,
m_b and m_c moving as one in that mode, k_a and c_a below ``REF_K``, ``REF_C``, k_h and c_e
above beta's, every other stiffness and damping below beta's (3 % margins), and substituting
alpha's k_c and k_g into beta changes beta's midfoot |T| by >= 0.05 rms and its |AM| by >= 0.01
rms. The Monte Carlo ordering "modulus COV above phase COV" (both sets) leads the objective (its
shortfall, weight 10), so that it is pushed as far as the constraints allow and reported if it
cannot hold. ``--random N`` starts COBYLA from the best of N seeded random candidates per set
(batched), which the shipped sets used (``--random 8192``).

Issue 18, second review: c_a and c_h are searched as standing-body damping ratios (claim U1,
``biodyn.uncertainty.claims.ZETA_BODY``) and no mode below 100 Hz, alone or on the documented
mats, may be damped under ``ZETA_MODE_MIN`` (claim Z1). COBYLA then ends far from feasible, so
``--local N`` runs a seeded batched local search on the total violation instead (beta, then
alpha against that beta); the shipped sets came from it (docs/models/fas7.md, "Parameter sets").

k18-sets: ``--project N`` moves each set (beta, then alpha against it) to the nearest point where
every constraint holds with a clearance (linear programs on linearizations; deterministic). The
shipped sets are regenerated, byte for byte, by (docs/models/fas7.md, "Parameter sets")::

    python tools/tune_fas7_sets.py --from-previous --project 30 \
        --drop "alpha: k_a x1.5" --drop "beta > alpha" --drop "alpha > beta" \
        --drop "alpha: substitution" --write

which starts from the sets of issue 18's second review (``PREVIOUS``). ``--write`` writes the
sets into ``src/biodyn/model/builtin/fas7.toml`` (between the PARAMETER_SETS markers); without
it they are printed. ``--split-table`` prints how the shipped sets' peaks move with the m_b share.
The older paths (COBYLA, ``--random``, ``--local``) are seeded by ``--seed``.
``--alpha-only --project N`` moves the shipped alpha only, against the shipped beta, and prints
it: the trade-off candidates of docs/models/fas7_claims.md ("Conflicts and trade-offs").
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

import biodyn
from biodyn.fitting.objective import phase_difference
from biodyn.uncertainty._claim_damping import on_documented_mats, with_layer_values
from biodyn.uncertainty.claims import (
    F_MODE_MAX,
    ZETA_BODY,
    ZETA_MODE_MIN,
    body_damping_ratios,
    mode_damping,
)
from biodyn.vibration.frequency import displacements, response_arrays

ROOT = Path(__file__).resolve().parents[1]
TOML = ROOT / "src" / "biodyn" / "model" / "builtin" / "fas7.toml"
BANDS = {"ankle": (16.0, 39.0), "midfoot": (51.0, 84.0), "toes": (99.0, 147.0)}
# 0.23 % steps (0.41 % for the apparent mass) with parabolic interpolation. The 160- and
# 140-point grids of issue 18 (1.9 %, 3.9 % steps) put beta's peaks up to 0.6 % (log) away from
# the claims check's own grids, more than the margins the sets sit on (k18-sets)
F_T = np.geomspace(10.0, 200.0, 1280)
F_AM = np.geomspace(0.1, 20.0, 1280)
F_FORCE = np.arange(2.0, 20.5, 1.0)
F_COV = np.array([20.0, 40.0, 60.0, 80.0, 100.0])
F_MC_GRID = np.arange(2.0, 101.0)  # the grid of biodyn.uncertainty.montecarlo.monte_carlo
K_E_ALPHA = 9.6e3  # N/m, paper section 4
MC_N, MC_SD, MC_SEED = 64, 0.2, 12  # the paper's 100 draws and 20 %; common random numbers
EXP_VARIABILITY = 0.52  # paper abstract: interparticipant variability of the modulus
SUBASHI_FOOT = 2.4e5  # N/m, Subashi et al. (2008) via the paper, section 4
# single-degree-of-freedom body of the paper's half mass (35.05 kg) at the standing resonance
# 5 Hz (paper) with damping ratio 0.475 (Fairley and Griffin 1989, seated SDOF, as quoted in the
# Biomedical Engineering and Design Handbook): our stand-in for Matsumoto and Griffin's values
M_HALF = 35.05
REF_K = (2 * np.pi * 5.0) ** 2 * M_HALF  # 3.46e4 N/m
REF_C = 2 * 0.475 * np.sqrt(REF_K * M_HALF)  # 1.04e3 N s/m
# r_d (standard-linear-solid reading only): 40 % stress relaxation of the plantar aponeurosis
# (Comput. Math. Methods Med. 2014, 530242): relaxed / instantaneous = 1 / (1 + r_d) = 0.6
R_D = 0.6667
UPPER = M_HALF - 0.96037  # m_b + m_c: half the body mass less the foot (kg)
SPLIT = (0.09, 0.38)  # m_b share: shank (4.33 %) .. shank + thigh (18.49 %) of body mass / UPPER

# plausible ranges (N/m, N s/m); sources and reasoning in docs/models/fas7.md. The dampings
# are bounded widely here: what bounds them is the loss factor of each tissue (LOSS below)
RANGES = {
    "k_a": (
        1.0e2,
        1.0e7,
    ),  # ankle-leg (the model file bound); alpha's < 1 Hz body mode forces the low end
    "k_b": (1.0e5, 1.0e7),  # midfoot ligaments (ours: stiffer than the soles)
    "k_c": (1.0e5, 1.0e7),
    "k_d": (
        1.03e5,
        3.04e5,
    ),  # plantar aponeurosis: Kitaoka et al. 1994, 203.7 +/- 50.5 N/mm (2 SD), inside
    "k_e": (5.0e3, 1.0e6),  # heel pad
    "k_f": (5.0e3, 1.0e6),  # sole under the metatarsal heads
    "k_g": (5.0e3, 1.0e6),  # sole under the toes
    "k_h": (1.0e4, 1.0e6),  # upper body
    "c_a": (1.0e1, 5.0e3),
    "c_b": (1.0e0, 3.0e3),
    "c_c": (1.0e0, 3.0e3),
    "c_d": (1.0e0, 3.0e3),
    "c_e": (1.0e0, 7.0e3),
    "c_f": (1.0e0, 7.0e3),
    "c_g": (1.0e0, 7.0e3),
    "c_h": (1.0e1, 5.0e3),
}
KC = tuple(RANGES)
# set-to-set statements: beta above alpha for these, alpha above beta for k_h and c_e
BETA_HIGHER = (
    "k_a",
    "k_b",
    "k_c",
    "k_d",
    "k_e",
    "k_f",
    "k_g",
    *(n for n in KC if n.startswith("c_") and n != "c_e"),
)
ALPHA_HIGHER = ("k_h", "c_e")
DROPPED: list[str] = []
# reported, not enforced: alpha's upper body hangs on its soft k_a (R6) with m_b, m_c moving as
# one (D11), so k_h and c_h cannot move alpha's outputs; a conflict of the paper's own statements
ALPHA_REPORTED = (
    "alpha: k_h x1.5 moves an output by 0.02 rms",
    "alpha: c_h x1.5 moves an output by 0.02 rms",
)  # constraints left out (--drop), to map which claims conflict
D7PRIME = [False]  # enforce beta's k_a, c_a, c_h above the standing-body reference (--d7prime)
COV_WEIGHT = [10.0]  # weight of the COV-ordering shortfall in the objective (--cov-weight)
COV_RATIO = 1.1  # modulus COV at least 10 % above phase COV (paper: 15 % vs 11 %)
RESTART_RHO = (0.3, 0.15, 0.08, 0.04)  # trust-region radii (log10) of the COBYLA restarts
PEAK_MAX = 3.5  # largest admitted peak modulus (ours: moderately damped resonances)
DASHPOT_LOSS = (
    10.0  # loss factor w c / k above which a dashpot "carries" a body (biodyn.vibration.energy)
)
MARGIN = 0.03  # log margin on orderings (3 %), so that rounding to 4 digits keeps them
# tissue loss factors w c / k of a Kelvin-Voigt element at the log-centre of 10-100 Hz:
# biodyn.uncertainty.claims.LOSS_FACTOR_RANGES (0.1244-0.8313 soles, 0.0462-0.1337 ligaments)
# rounded inwards; sources in docs/models/fas7.md
F_LOSS = float(np.sqrt(10.0 * 100.0))
LOSS = {
    **{e: (0.126, 0.83) for e in "efg"},  # heel pad / plantar tissue, 18-79 % energy loss
    **{e: (0.046, 0.134) for e in "bcd"},  # ligament, tendon, fascia, 7-19 % energy loss
}
IDENT_MIN = 0.02  # x1.5 of a k or c must move |T| (10-100 Hz) or |AM| (2-20 Hz) by this rms
IDENT = tuple(n for n in KC if n not in ("c_b", "c_c", "c_d"))
F_ID_T = np.arange(10.0, 101.0)
F_ID_AM = np.arange(2.0, 21.0)
OUT_OF_BAND = 0.9  # no out-of-band local maximum above 0.9 x the in-band peak
BODY_DAMPING = ("c_a", "c_h")  # searched as standing-body damping ratios (ZETA_BODY, claim U1)


def _peak_frequency(f: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Peak frequency with parabolic interpolation of log|.| on the log-frequency grid."""
    i = np.clip(np.argmax(a, axis=-1), 1, f.size - 2)
    la = np.log(a)
    y0, y1, y2 = (np.take_along_axis(la, (i + k)[..., None], -1)[..., 0] for k in (-1, 0, 1))
    den = y0 - 2 * y1 + y2
    delta = np.where(den < 0, 0.5 * (y0 - y2) / np.where(den < 0, den, -1.0), 0.0)
    step = np.log(f[1] / f[0])
    return np.exp(np.log(f[i]) + np.clip(delta, -0.5, 0.5) * step)


class Evaluator:
    """All metrics of a batch of full parameter vectors, cached on the last batch."""

    def __init__(self, model: biodyn.Model):
        self.m = model
        self.names = model.parameter_names
        self.ix = {n: i for i, n in enumerate(self.names)}
        self.loc = model.output_names
        rng = np.random.default_rng(MC_SEED)
        self.z = rng.standard_normal((MC_N, len(KC)))
        self.kc_idx = np.array([self.ix[n] for n in KC])
        d = model.element_deformation_matrix()
        self.d = d
        self.sole = [model.element_names.index(e) for e in "efg"]
        out_f, _ = model.output_matrix()
        n = model.n_dof
        rows = [out_f[i] for i in range(out_f.shape[0])]
        for c in ("y_B", "y_C"):
            r = np.zeros(n)
            r[model.coordinate_names.index(c)] = 1.0
            rows.append(r)
        self.point_rows = np.array(rows)  # vertical displacement of points from r_dof
        from biodyn.model.components import PointMass, Segment

        bm, self.body_names, self.mass_cols, self.mass_coord = [], [], [], {}
        for b in model.bodies:
            if isinstance(b, PointMass):
                i = model.coordinate_names.index(b.coordinate)
                mm = np.zeros((n, n))
                mm[i, i] = b.mass
                if b.mass_parameter:
                    self.mass_cols.append((len(bm), self.ix[b.mass_parameter]))
                    self.mass_coord[len(bm)] = i
                bm.append(mm)
                self.body_names.append(b.name)
            elif isinstance(b, Segment):
                jac = model.point(f"{b.name}@{b.com_fraction!r}").jacobian[:, :n]
                mm = b.mass * jac.T @ jac
                i = model.coordinate_names.index(b.coordinate)
                mm[i, i] += b.moment_of_inertia
                bm.append(mm)
                self.body_names.append(b.name)
        self.body_m = np.array(bm)
        self.adjacent = np.array(
            [
                [any(r.split("@")[0] == bn for r in e.between) for e in model.elements]
                for bn in self.body_names
            ]
        )
        self._key = None
        self._val: dict[str, np.ndarray] = {}
        self.mats = on_documented_mats(model)

    def __call__(self, p: np.ndarray) -> dict[str, np.ndarray]:
        key = p.tobytes()
        if key != self._key:
            self._val = self._compute(p)
            self._key = key
        return self._val

    def _compute(self, p: np.ndarray) -> dict[str, np.ndarray]:
        m = self.m
        out: dict[str, np.ndarray] = {}
        t, _ = response_arrays(m, F_T, p)
        for n, (lo, hi) in BANDS.items():
            a = np.abs(t[..., self.loc.index(n)])
            out[f"f_{n}"] = _peak_frequency(F_T, a)
            out[f"h_{n}"] = a.max(axis=-1)
            inner = a[:, 1:-1]
            is_max = (inner > a[:, :-2]) & (inner >= a[:, 2:])
            outside = ((F_T[1:-1] < lo) | (F_T[1:-1] > hi))[None]
            out[f"out_{n}"] = np.where(is_max & outside, inner, 1e-9).max(axis=-1)
        _, am = response_arrays(m, F_AM, p)
        out["f_am"] = _peak_frequency(F_AM, np.abs(am))
        out["h_am"] = np.abs(am).max(axis=-1)
        # sole forces 2-20 Hz: share of the heel pad e
        w = 2 * np.pi * F_FORCE
        _, h = displacements(m, w, p)
        n = m.n_dof
        delta = h @ self.d[:, :n].T + self.d[:, n]
        k = m.element_stiffness(p)[:, None, :]
        c = m.element_damping(p)[:, None, :]
        force = np.abs((k + 1j * w[None, :, None] * c) * delta)[..., self.sole]
        out["heel_share"] = (force[..., 0] / force.sum(axis=-1)).min(axis=-1)
        # undamped modes (batched): participation of each peak's location in the nearest mode,
        # and the coupling of m_b and m_c in the lowest mode
        mats = m.matrices(p)
        chol = np.linalg.cholesky(mats.M_FF)
        li = np.linalg.inv(chol)
        a_sym = li @ mats.K_FF @ np.swapaxes(li, -1, -2)
        lam, v = np.linalg.eigh(a_sym)
        phi = np.swapaxes(li, -1, -2) @ v  # (S, n, modes)
        fn = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
        # kinetic energy per body in each mode (S, bodies, modes)
        kin = np.einsum("sim,bij,sjm->sbm", phi, self.body_m, phi)
        for j, col in self.mass_cols:
            kin[:, j] = p[:, col, None] * phi[:, self.mass_coord[j]] ** 2
        kin /= kin.sum(axis=1, keepdims=True)
        eta = m.element_damping(p) / m.element_stiffness(p)  # loss factor / w
        disp = np.abs(self.point_rows @ phi)  # (S, points, modes)
        rows = np.arange(p.shape[0])
        for n_ in BANDS:
            fp = out[f"f_{n_}"]
            i_mode = np.argmin(np.abs(np.log(fn / fp[:, None])), axis=-1)
            share = kin[rows, :, i_mode]  # (S, bodies)
            top = share == share.max(axis=1, keepdims=True)  # the mode's dominant body
            carried = top[:, :, None] & self.adjacent[None]  # (S, bodies, elements)
            loss = 2 * np.pi * fp[:, None, None] * eta[:, None, :]
            out[f"carry_{n_}"] = np.where(carried, loss, 0.0).max(axis=(1, 2))
            sel = disp[rows, :, i_mode]  # (S, points): vertical motion of points in that mode
            out[f"part_{n_}"] = sel[:, self.loc.index(n_)] / sel.max(axis=-1)
        # strain energy per element of the mode nearest the apparent-mass peak (5 Hz mechanism)
        strain = m.element_stiffness(p)[:, :, None] * (self.d[:, :n] @ phi) ** 2
        i_am = np.argmin(np.abs(np.log(np.maximum(fn, 1e-9) / out["f_am"][:, None])), axis=-1)
        st = strain[rows, :, i_am]
        ea, eh = m.element_names.index("a"), m.element_names.index("h")
        out["am_mode_ah"] = (st[:, ea] + st[:, eh]) / st.sum(axis=-1)
        out["ident"] = self._identifiability(p)
        out["zeta_min"] = self._least_mode_damping(p)
        ib, ic = m.coordinate_names.index("y_B"), m.coordinate_names.index("y_C")
        low = phi[..., 0]
        out["bc_coupling"] = np.abs(low[:, ib] - low[:, ic]) / np.abs(low[:, ic])
        # Monte Carlo with common random numbers
        s = p.shape[0]
        draws = np.repeat(p[:, None, :], MC_N, axis=1)
        draws[..., self.kc_idx] *= np.clip(1.0 + MC_SD * self.z, 1e-3, None)
        batch = np.vstack([p, draws.reshape(-1, p.shape[1])])
        tt, _ = response_arrays(m, F_COV, batch)
        t_nom, t_mc = tt[:s], tt[s:].reshape(s, MC_N, F_COV.size, -1)
        mod = np.abs(t_mc)
        cov_mod = mod.std(axis=1, ddof=1) / mod.mean(axis=1)
        # as biodyn.uncertainty.montecarlo: the nominal phase unwrapped along 2, 3, ..., 100 Hz plus each
        # draw's phase difference from the nominal, wrapped (phase_difference)
        t_grid, _ = response_arrays(m, F_MC_GRID, p)
        ph_nom = np.unwrap(np.angle(t_grid), axis=1)[:, np.searchsorted(F_MC_GRID, F_COV)]
        ph = ph_nom[:, None] + phase_difference(t_mc, t_nom[:, None])
        cov_ph = ph.std(axis=1, ddof=1) / np.abs(ph.mean(axis=1))
        out["cov_mod"] = cov_mod.mean(axis=(1, 2))
        out["cov_ph"] = cov_ph.mean(axis=(1, 2))
        out["mc_sd_mod"] = mod.std(axis=1, ddof=1).mean(axis=1).max(axis=-1)  # worst location
        out["k"] = p
        return out

    def _least_mode_damping(self, p: np.ndarray) -> np.ndarray:
        """(S,): smallest damping ratio of a mode below F_MODE_MAX, alone or on a documented mat
        (claim Z1)."""
        worst = np.full(p.shape[0], np.inf)
        for mdl in (self.m, *self.mats):
            q = p if mdl is self.m else with_layer_values(mdl, p)
            f, z = mode_damping(mdl, q)
            z = np.where(np.nan_to_num(f, nan=np.inf) < F_MODE_MAX, z, np.inf)
            worst = np.minimum(worst, np.nan_to_num(z, nan=np.inf).min(axis=-1))
        return worst

    def _identifiability(self, p: np.ndarray) -> np.ndarray:
        """(S, len(IDENT)): largest rms change of |T| or |AM| when one k or c is x1.5."""
        s, n_id = p.shape[0], len(IDENT)
        pert = np.repeat(p[:, None, :], n_id + 1, axis=1)
        for j, name in enumerate(IDENT):
            pert[:, j + 1, self.ix[name]] *= 1.5
        flat = pert.reshape(-1, p.shape[1])
        t, _ = response_arrays(self.m, F_ID_T, flat)
        _, am = response_arrays(self.m, F_ID_AM, flat)
        t = np.abs(t).reshape(s, n_id + 1, F_ID_T.size, -1)
        am = np.abs(am).reshape(s, n_id + 1, F_ID_AM.size)
        d_t = np.sqrt(np.mean((t[:, 1:] - t[:, :1]) ** 2, axis=2)).max(axis=-1)
        d_am = np.sqrt(np.mean((am[:, 1:] - am[:, :1]) ** 2, axis=2))
        return np.maximum(d_t, d_am)


def common_constraints(v: dict[str, np.ndarray], p: np.ndarray, ix: dict[str, int]) -> list:
    g = []
    for n, (lo, hi) in BANDS.items():
        f = v[f"f_{n}"]
        g += [
            np.log(f / lo) - 0.02,
            np.log(hi / f) - 0.02,
            v[f"h_{n}"] - 1.2,
            PEAK_MAX - v[f"h_{n}"],
        ]
        g.append(np.log(DASHPOT_LOSS / np.maximum(v[f"carry_{n}"], 1e-12)))
        g.append(np.log(OUT_OF_BAND * v[f"h_{n}"] / v[f"out_{n}"]))
    g.append(v["cov_mod"] / v["cov_ph"] - COV_RATIO)
    g.append(EXP_VARIABILITY - v["mc_sd_mod"])
    lg = np.log(p)
    for mid in ("k_b", "k_c"):
        for sole in ("k_e", "k_f"):
            g.append(lg[:, ix[mid]] - lg[:, ix[sole]] - MARGIN)
    w = 2 * np.pi * F_LOSS
    for el, (lo, hi) in LOSS.items():
        eta = w * p[:, ix[f"c_{el}"]] / p[:, ix[f"k_{el}"]]
        g += [np.log(eta / lo) - 0.02, np.log(hi / eta) - 0.02]
    g += list(np.log(np.maximum(v["ident"], 1e-12) / IDENT_MIN).T)
    # D4, sole reading: the midfoot contact f stiffer and less damped than the heel e and toes g
    g += [lg[:, ix["k_f"]] - lg[:, ix["k_e"]] - MARGIN]
    g += [
        lg[:, ix["c_e"]] - lg[:, ix["c_f"]] - MARGIN,
        lg[:, ix["c_g"]] - lg[:, ix["c_f"]] - MARGIN,
    ]
    g.append(v["heel_share"] - 0.5)
    ksole = p[:, ix["k_e"]] + p[:, ix["k_f"]] + p[:, ix["k_g"]]
    g += [np.log10(ksole / SUBASHI_FOOT) + 1.0, 1.0 - np.log10(ksole / SUBASHI_FOOT)]
    g.append(np.log(v["zeta_min"] / ZETA_MODE_MIN) - 0.02)
    return g


NAMES_COMMON = (
    [
        f"{n} peak {s}"
        for n in BANDS
        for s in (
            "above band low",
            "below band high",
            "|T| > 1.2",
            "|T| < 3.5",
            "not dashpot-carried",
            "no out-of-band local max within 10 %",
        )
    ]
    + ["COV mod > 1.1 COV phase", "MC SD|T| < 0.52 (worst location)"]
    + [f"{a} > {b}" for a in ("k_b", "k_c") for b in ("k_e", "k_f")]
    + [f"loss factor {e} {s}" for e in LOSS for s in ("above range", "below range")]
    + [f"{n} x1.5 moves an output by 0.02 rms" for n in IDENT]
    + ["D4 sole: k_f > k_e", "D4 sole: c_f < c_e", "D4 sole: c_f < c_g"]
    + ["heel share > 0.5", "sole sum > 2.4e4", "sole sum < 2.4e6"]
    + ["Z1: no mode below 100 Hz with zeta < 0.023 (alone, on the mats)"]
)


class Stage:
    """Decision vector (log10 values, plus the split for beta) -> constraints and objective."""

    def __init__(
        self, which: str, model: biodyn.Model, beta_p: np.ndarray | None, split: float | None
    ):
        self.which, self.m = which, model
        self.ev = Evaluator(model)
        self.ix = self.ev.ix
        self.beta_p = beta_p
        self.split = split
        self.free = [n for n in KC if not (which == "alpha" and n == "k_e")]
        # the tissue dampings c_b..c_g are searched as log10 loss factors at F_LOSS (inside their
        # measured ranges, 2 % clear of the ends): the loss-factor constraints become bounds
        # c_a and c_h are searched as log10 damping ratios (a carrying m_b + m_c, h carrying m_c)
        # inside the standing-body range ZETA_BODY (claim U1), 2 % clear of the ends
        self.bounds = [
            tuple(np.log10(LOSS[n[2]]) + np.array([0.009, -0.009]))
            if n[2:] in LOSS and n.startswith("c_")
            else tuple(np.log10(ZETA_BODY) + np.array([0.009, -0.009]))
            if n in BODY_DAMPING
            else tuple(np.log10(RANGES[n]))
            for n in self.free
        ]
        if which == "alpha":
            self.bounds[self.free.index("k_a")] = (2.0, np.log10(1.3e3))  # body mode < 1 Hz
        else:
            self.bounds[self.free.index("k_e")] = (np.log10(K_E_ALPHA * 1.05), 6.0)
            self.bounds.append(SPLIT)
        self.base = model.parameters("beta")

    def full(self, x: np.ndarray) -> np.ndarray:
        lo, hi = np.array(self.bounds).T
        x = np.clip(np.atleast_2d(x), lo, hi)  # COBYLA may step outside the bounds
        p = np.tile(self.base, (x.shape[0], 1))
        for j, n in enumerate(self.free):
            p[:, self.ix[n]] = 10 ** x[:, j]
        if self.which == "alpha":
            p[:, self.ix["k_e"]] = K_E_ALPHA
            share = np.full(x.shape[0], self.split)
        else:
            share = x[:, len(self.free)]
        w = 2 * np.pi * F_LOSS
        for el in LOSS:  # loss factor -> damping coefficient
            p[:, self.ix[f"c_{el}"]] *= p[:, self.ix[f"k_{el}"]] / w
        p[:, self.ix["m_b"]] = share * UPPER
        p[:, self.ix["m_c"]] = (1 - share) * UPPER
        p[:, self.ix["r_d"]] = R_D
        mb, mc = p[:, self.ix["m_b"]], p[:, self.ix["m_c"]]
        p[:, self.ix["c_a"]] *= 2 * np.sqrt(p[:, self.ix["k_a"]] * (mb + mc))  # ratio -> c
        p[:, self.ix["c_h"]] *= 2 * np.sqrt(p[:, self.ix["k_h"]] * mc)
        return p

    def constraint_rows(self, x: np.ndarray) -> tuple[list[str], np.ndarray]:
        p = self.full(x)
        v = self.ev(p)
        ix = self.ix
        g = common_constraints(v, p, ix)
        names = list(NAMES_COMMON)
        lg = np.log(p)
        if self.which == "beta":
            g += [np.log(v["f_am"] / 4.5) - 0.02, np.log(6.5 / v["f_am"]) - 0.02]
            g += [v["h_am"] - 1.3, 2.5 - v["h_am"]]
            names += ["AM peak > 4.5 Hz", "AM peak < 6.5 Hz", "|AM| peak > 1.3", "|AM| peak < 2.5"]
            g += [
                lg[:, ix["k_g"]] - lg[:, ix["k_e"]] - MARGIN,
                lg[:, ix["k_g"]] - lg[:, ix["k_f"]] - MARGIN,
            ]
            g += [lg[:, ix["k_c"]] - lg[:, ix["k_b"]] - MARGIN]
            names += ["k_g > k_e", "k_g > k_f", "k_c > k_b"]
            g += [v["am_mode_ah"] - 0.5]
            names += ["5 Hz mode: strain in a + h > 0.5"]
            if D7PRIME[0]:  # "k_a, c_a and c_h were higher" than the standing-body reference
                g += [lg[:, ix["k_a"]] - np.log(REF_K), lg[:, ix["c_a"]] - np.log(REF_C)]
                g += [lg[:, ix["c_h"]] - np.log(REF_C)]
                names += ["k_a > ref", "c_a > ref", "c_h > ref"]
            kh = np.log10(p[:, ix["k_h"]] / REF_K)
            g += [kh + 1.0, 1.0 - kh]  # "same order of magnitude": within a factor 10
            names += ["k_h same order as ref (low)", "k_h same order as ref (high)"]
            # "k_a, c_a and c_h were higher [than Matsumoto and Griffin's]": their values are not
            # in our sources, so this is not enforced; REF_K, REF_C are a seated stand-in and
            # c_h > REF_C would overdamp the ankle peak (see the claims catalogue)
        else:
            g += [np.log(0.95 / v["f_am"])]
            names += ["AM peak < 1 Hz"]
            g += [0.1 - v["bc_coupling"]]
            names += ["m_b, m_c move as one"]
            # (issue 18, second review) the old "m_b on k_h above the ankle band" requirement is
            # gone: h is now damped like a standing body (U1), so its mode cannot pose as a
            # narrow ankle peak, and G-ankle and I7 still test the peak itself
            g += [
                np.log(REF_K) - lg[:, ix["k_a"]] - MARGIN,
                np.log(REF_C) - lg[:, ix["c_a"]] - MARGIN,
            ]
            names += ["k_a < ref", "c_a < ref"]
            b = np.log(self.beta_p)
            for n in BETA_HIGHER:
                if n == "k_e":
                    continue
                g.append(b[ix[n]] - lg[:, ix[n]] - MARGIN)
                names.append(f"{n} beta > alpha")
            for n in ALPHA_HIGHER:
                g.append(lg[:, ix[n]] - b[ix[n]] - MARGIN)
                names.append(f"{n} alpha > beta")
            # substitution of alpha's k_c and k_g into beta (paper discussion)
            sub = np.tile(self.beta_p, (p.shape[0], 1))
            sub[:, ix["k_c"]] = p[:, ix["k_c"]]
            sub[:, ix["k_g"]] = p[:, ix["k_g"]]
            f_mid = np.arange(10.0, 101.0)
            t_b, _ = response_arrays(self.m, f_mid, self.beta_p)
            t_s, _ = response_arrays(self.m, f_mid, sub)
            _, am_s = response_arrays(self.m, np.arange(2.0, 21.0), sub)
            _, am_b2 = response_arrays(self.m, np.arange(2.0, 21.0), self.beta_p)
            li = self.m.output_names.index("midfoot")
            d_mid = np.sqrt(np.mean((np.abs(t_s[..., li]) - np.abs(t_b[:, li])) ** 2, axis=-1))
            d_am = np.sqrt(np.mean((np.abs(am_s) - np.abs(am_b2)) ** 2, axis=-1))
            g += [d_mid - 0.05, d_am - 0.01]
            names += ["substitution: midfoot rms >= 0.05", "substitution: AM rms >= 0.01"]
        return names, np.array(g)

    def constraints(self, xt: np.ndarray) -> np.ndarray:
        names, g = self.constraint_rows(xt.T)
        return np.delete(g, names.index("COV mod > 1.1 COV phase"), axis=0)  # in the objective

    def objective(self, xt: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(xt.T)
        if x.shape[0] == 0:  # DE evaluates the objective only on feasible members
            return np.zeros(0)
        p = self.full(x)
        v = self.ev(p)
        # the COV ordering is the hardest claim: its shortfall leads the objective, so that if it
        # cannot hold the result is the best trade-off (reported), with every other claim held
        cov_gap = np.clip(np.log(COV_RATIO * v["cov_ph"] / v["cov_mod"]), 0, None)
        return COV_WEIGHT[0] * cov_gap + 0.1 * self._secondary(x, p, v)

    def _secondary(self, x: np.ndarray, p: np.ndarray, v: dict[str, np.ndarray]) -> np.ndarray:
        if self.which == "beta":
            pos = []
            for j, n in enumerate(self.free):
                lo, hi = self.bounds[j]
                u = (x[:, j] - lo) / (hi - lo)
                if n in BETA_HIGHER:
                    pos.append(1 - u)
                elif n in ALPHA_HIGHER:
                    pos.append(u)
            return np.mean(pos, axis=0)
        return sum(np.log(v[f"f_{n}"] / np.sqrt(lo * hi)) ** 2 for n, (lo, hi) in BANDS.items())


class Joint:
    """Both sets at once: x = [log10 beta (16), m_b share, log10 alpha (15)]."""

    def __init__(self, model: biodyn.Model):
        self.beta = Stage("beta", model, None, None)
        self.alpha = Stage("alpha", model, model.parameters("beta"), 0.2)
        self.nb = len(self.beta.bounds)
        self.bounds = self.beta.bounds + self.alpha.bounds
        self.which = "alpha+beta"

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xb, xa = x[: self.nb], x[self.nb :]
        self.alpha.beta_p = self.beta.full(xb)[0]
        self.alpha.split = float(np.clip(xb[-1], *SPLIT))
        return xb, xa

    def constraint_rows(self, x: np.ndarray) -> tuple[list[str], np.ndarray]:
        x = np.ravel(x)
        xb, xa = self._split(x)
        nb, gb = self.beta.constraint_rows(xb[None])
        na, ga = self.alpha.constraint_rows(xa[None])
        return [f"beta: {n}" for n in nb] + [f"alpha: {n}" for n in na], np.vstack([gb, ga])

    def constraints(self, xt: np.ndarray) -> np.ndarray:
        names, g = self.constraint_rows(xt[:, 0])
        keep = [
            i
            for i, n in enumerate(names)
            if not n.endswith("COV mod > 1.1 COV phase")
            and not any(d in n for d in DROPPED)
            and n not in ALPHA_REPORTED
        ]
        return g[keep]

    def objective(self, xt: np.ndarray) -> np.ndarray:
        xb, xa = self._split(np.ravel(xt[:, 0]))
        ob = self.beta.objective(xb[:, None])
        oa = self.alpha.objective(xa[:, None])
        return ob + oa

    def full(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xb, xa = self._split(np.ravel(x))
        return self.beta.full(xb)[0], self.alpha.full(xa)[0]


def run_stage(stage: Stage, x0: np.ndarray, seed: int, starts: int, maxiter: int) -> np.ndarray:
    """Seeded multistart of COBYLA (constraints handled as constraints) from ``x0``."""
    lo = np.array([b[0] for b in stage.bounds])
    hi = np.array([b[1] for b in stage.bounds])
    rng = np.random.default_rng(seed)
    inits = [np.clip(x0, lo, hi)]
    for _ in range(starts - 1):
        inits.append(np.clip(x0 + 0.15 * (hi - lo) * rng.standard_normal(x0.size) / 3, lo, hi))
    best = None
    for k, xs in enumerate(inits):
        x = xs
        for rho in RESTART_RHO:  # COBYLA restarted with a fresh trust region from its own result
            res = minimize(
                lambda x: float(stage.objective(x[:, None])[0]),
                x,
                method="COBYLA",
                constraints=[
                    {"type": "ineq", "fun": lambda x: stage.constraints(x[:, None])[:, 0]}
                ],
                bounds=list(zip(lo, hi, strict=True)),
                options={"maxiter": maxiter, "rhobeg": rho},
            )
            x = np.clip(res.x, lo, hi)
        g = stage.constraints(x[:, None])[:, 0]
        viol = float(np.clip(-g, 0, None).sum())
        obj = float(stage.objective(x[:, None])[0])
        score = (viol > 1e-9, viol, obj)
        print(
            f"{stage.which} start {k}: violation {viol:.3g}, objective {obj:.4g}", file=sys.stderr
        )
        if best is None or score < best[0]:
            best = (score, x)
    assert best is not None
    x = best[1]
    names, g = stage.constraint_rows(x[None, :])
    bad = [(n, float(v[0])) for n, v in zip(names, g, strict=True) if v[0] < 0]
    print(
        f"{stage.which}: "
        + (
            "all constraints hold"
            if not bad
            else "VIOLATED: " + ", ".join(f"{n} ({v:.3g})" for n, v in bad)
        ),
        file=sys.stderr,
    )
    return x


def fmt_set(model: biodyn.Model, name: str, p: np.ndarray, note: str) -> str:
    p = p.copy()
    ib, ic = model.parameter_names.index("m_b"), model.parameter_names.index("m_c")
    p[ib] = round(float(p[ib]), 4)
    p[ic] = round(UPPER - p[ib], 4)  # the sum stays half the body mass less the foot
    vals = ", ".join(
        f"{n} = {float(f'{v:.4g}') if not n.startswith('m_') else float(v)!r}"
        for n, v in zip(model.parameter_names, p, strict=True)
    )
    src = (
        "ours: tuned by tools/tune_fas7_sets.py to the paper's checkable statements "
        "(docs/models/fas7_claims.md) inside cited ranges and tissue loss factors; NOT the paper's Table 2 (missing from our copy)"
    )
    sources = {
        "r_d": "ours (not given by the paper; used only by the standard-linear-solid reading of d)",
        "m_b": "ours: split tuned within shank .. shank + thigh (Zatsiorsky 2002 as adjusted by de Leva 1996); sum = half the body mass less the foot (paper)",
        "m_c": "ours: half the body mass less the foot (paper) minus m_b",
    }
    if name == "alpha":
        sources["k_e"] = "paper section 4 (k_e = 9.6 kN/m, set alpha)"
    srcs = ", ".join(f'{k} = "{v}"' for k, v in sources.items())
    return (
        f"[parameter_sets.{name}]\n"
        f'source = "{src}"\n'
        f'description = "{note}"\n'
        f"values = {{ {vals} }}\n"
        f"sources = {{ {srcs} }}\n"
    )


# Start (ours). The physical design (issue 18, second review; docs/models/fas7.md, "Parameter
# sets"): with h damped like a standing body (U1) m_b can no longer bounce on k_h to make the
# ankle peak, so beta carries m_b on a stiff leg spring k_a (m_b rides on the foot: the ankle
# peak is foot + m_b on the soles) and the body mode is m_c on k_h; alpha hangs the body on a
# soft k_a (< 1 Hz) and the foot vibrates on its sole springs. The dampings start mid-range.
START_BETA = dict(  # issue 18, second review: m_b rides on the foot (stiff k_a), m_c on k_h
    k_a=1.0e06,
    k_b=6.0e05,
    k_c=6.0e06,
    k_d=2.6e05,
    k_e=4.4e04,
    k_f=5.6e04,
    k_g=5.8e04,
    k_h=3.4e04,
)
START_SPLIT = 0.09
START_ALPHA = dict(
    k_a=800.0,
    k_b=2.9e05,
    k_c=3.3e06,
    k_d=2.5e05,
    k_f=4.0e04,
    k_g=3.5e04,
    k_h=6.0e04,
)


def joint_start(joint: Joint) -> np.ndarray:
    """The start in the decision variables (tissue dampings as loss factors, mid-range)."""

    def x(stage: Stage, start: dict[str, float]) -> list[float]:
        out = []
        for n, (lo, hi) in zip(stage.free, stage.bounds, strict=False):
            mid = (n.startswith("c_") and n[2:] in LOSS) or n in BODY_DAMPING
            out.append(0.5 * (lo + hi) if mid else np.log10(start[n]))
        return out

    return np.array([*x(joint.beta, START_BETA), START_SPLIT, *x(joint.alpha, START_ALPHA)])


# The sets of issue 18's second review (main before branch k18-sets, 4 digits as shipped then):
# the start of the documented command that regenerates the shipped sets (``--from-previous``;
# docs/models/fas7.md, "Parameter sets"). They came from an exploratory path that is not shipped.
PREVIOUS = {
    "alpha": dict(
        k_a=172.1, k_b=463400.0, k_c=4772000.0, k_d=304000.0, k_e=9600.0, k_f=41400.0,
        k_g=36700.0, k_h=42720.0, c_a=34.87, c_b=138.6, c_c=1201.0, c_d=80.66, c_e=39.28,
        c_f=35.18, c_g=40.35, c_h=517.8, r_d=0.6667, m_b=7.8657, m_c=26.2239,
    ),
    "beta": dict(
        k_a=1766000.0, k_b=346700.0, k_c=884100.0, k_d=272400.0, k_e=88880.0, k_f=91530.0,
        k_g=93990.0, k_h=29670.0, c_a=3735.0, c_b=81.96, c_c=209.3, c_d=64.93, c_e=64.96,
        c_f=59.26, c_g=97.49, c_h=567.9, r_d=0.6667, m_b=7.8657, m_c=26.2239,
    ),
}  # fmt: skip


def shipped_start(
    joint: Joint, model: biodyn.Model, sets: dict[str, dict[str, float]] | None = None
) -> np.ndarray:
    """The shipped sets (or ``sets``, e.g. :data:`PREVIOUS`) in the decision variables (to
    refine them, ``--from-shipped``, ``--from-previous``)."""
    w = 2 * np.pi * F_LOSS

    def x(stage: Stage, p: np.ndarray) -> list[float]:
        v = dict(zip(model.parameter_names, p, strict=True))
        out = []
        for n in stage.free:
            if n.startswith("c_") and n[2:] in LOSS:
                out.append(float(np.log10(w * v[n] / v[f"k_{n[2:]}"])))
            elif n in BODY_DAMPING:
                zb = body_damping_ratios(v)[n[2]]
                lo, hi = stage.bounds[stage.free.index(n)]
                out.append(float(np.clip(np.log10(zb), lo, hi)))
            else:
                out.append(float(np.log10(v[n])))
        return out

    if sets is None:
        pb, pa = model.parameters("beta"), model.parameters("alpha")
    else:
        pb, pa = (np.array([sets[s][n] for n in model.parameter_names]) for s in ("beta", "alpha"))
    share = float(pb[model.parameter_names.index("m_b")] / UPPER)
    return np.array([*x(joint.beta, pb), share, *x(joint.alpha, pa)])


def _violation(stage: Stage, x: np.ndarray) -> np.ndarray:
    names, g = stage.constraint_rows(x)
    keep = [
        i
        for i, n in enumerate(names)
        if not n.endswith("COV mod > 1.1 COV phase")
        and not any(d in n or d in f"{stage.which}: {n}" for d in DROPPED)
        and f"{stage.which}: {n}" not in ALPHA_REPORTED
    ]
    return np.clip(-g[keep], 0, None).sum(axis=0)


def random_start(joint: Joint, x0: np.ndarray, n: int, seed: int) -> np.ndarray:
    """Seeded random search (batched) for a start of small total violation, beta then alpha."""
    rng = np.random.default_rng(seed)
    nb = joint.nb
    parts = []
    for stage, x_s in ((joint.beta, x0[:nb]), (joint.alpha, x0[nb:])):
        lo, hi = np.array(stage.bounds).T
        best_x, best_v = x_s, float(_violation(stage, x_s[None])[0])
        for _ in range(max(n // 256, 1)):
            u = lo + (hi - lo) * rng.random((256, lo.size))
            near = best_x + 0.25 * (hi - lo) * rng.standard_normal((256, lo.size))
            cand = np.clip(np.vstack([u[:64], near[64:]]), lo, hi)
            v = _violation(stage, cand)
            i = int(np.argmin(v))
            if v[i] < best_v:
                best_x, best_v = cand[i], float(v[i])
        print(f"{stage.which}: random start, violation {best_v:.3g}", file=sys.stderr)
        parts.append(best_x)
        if stage is joint.beta:
            joint.alpha.beta_p = joint.beta.full(best_x)[0]
            joint.alpha.split = float(best_x[-1])
    return np.concatenate(parts)


def local_search(
    stage: Stage, x0: np.ndarray, iters: int, seed: int, sigma0: float = 0.1
) -> np.ndarray:
    """Seeded batched local search on the total violation (issue 18, second review).

    COBYLA spreads the violation over many constraints when the start is far from feasible; this
    search moves 40 % of the coordinates of 128 candidates per step by a normal step of
    ``sigma`` times the bound width, keeps the best, widens ``sigma`` (x1.3, up to 0.3) on
    success and narrows it (x0.7, down to 0.005) otherwise.
    """
    rng = np.random.default_rng(seed)
    lo, hi = np.array(stage.bounds).T
    best = np.clip(x0, lo, hi)
    bv = float(_violation(stage, best[None])[0])
    sig = sigma0
    for _ in range(iters):
        step = sig * (hi - lo) * rng.standard_normal((128, lo.size))
        cand = np.clip(best + step * (rng.random((128, lo.size)) < 0.4), lo, hi)
        v = _violation(stage, cand)
        i = int(np.argmin(v))
        if v[i] < bv - 1e-9:
            best, bv, sig = cand[i], float(v[i]), min(sig * 1.3, 0.3)
        else:
            sig = max(sig * 0.7, 0.005)
        if bv <= 0:
            break
    print(f"{stage.which}: local search, violation {bv:.3g}", file=sys.stderr)
    return best


def _kept_rows(stage: Stage, x: np.ndarray) -> tuple[list[str], np.ndarray]:
    """The constraint rows :func:`_violation` sums (names, values ``(rows, S)``)."""
    names, g = stage.constraint_rows(x)
    keep = [
        i
        for i, n in enumerate(names)
        if not n.endswith("COV mod > 1.1 COV phase")
        and not any(d in n or d in f"{stage.which}: {n}" for d in DROPPED)
        and f"{stage.which}: {n}" not in ALPHA_REPORTED
    ]
    return [names[i] for i in keep], g[keep]


def project(
    stage: Stage,
    x0: np.ndarray,
    steps: int,
    clear: dict[str, float],
    radius: float = 0.02,
    default: float = 0.0,
) -> np.ndarray:
    """Move ``x0`` to the nearest point (L1, log10 units) where every constraint holds with the
    extra clearance ``clear`` (constraint name -> margin; ``default`` for the others), by linear programs on central-difference
    linearizations (issue 18, k18-sets; deterministic).

    Each step linearizes every kept constraint at the current point (all ``2 n`` perturbed points
    in one batched evaluation), solves ``min sum |dx|`` subject to ``g + J dx >= clearance`` and
    ``|dx| <= radius`` (inside the bounds), and takes the step only if the total shortfall (the
    violation below the clearances) falls; otherwise the radius halves.
    """
    from scipy.optimize import linprog

    lo, hi = np.array(stage.bounds).T
    x = np.clip(x0, lo, hi)
    n = x.size
    h = 1e-4
    names, _ = _kept_rows(stage, x[None])
    t = np.array([clear.get(nm, default) for nm in names])

    def shortfall(g: np.ndarray) -> np.ndarray:
        return np.clip(t[:, None] - g, 0, None).sum(axis=0)

    for k in range(steps):
        pts = np.vstack([x[None], x + h * np.eye(n), x - h * np.eye(n)])
        _, g = _kept_rows(stage, pts)
        g0, jac = g[:, 0], (g[:, 1 : n + 1] - g[:, n + 1 :]) / (2 * h)
        s0 = float(shortfall(g0[:, None])[0])
        print(f"{stage.which}: projection step {k}, shortfall {s0:.4g}", file=sys.stderr)
        if s0 <= 0:
            break
        # variables dx = u - v, u, v >= 0; minimize sum(u + v); -J (u - v) <= g0 - t
        a_ub = np.hstack([-jac, jac])
        b_ub = g0 - t
        bounds = [(0, max(min(radius, hi[i] - x[i]), 0)) for i in range(n)] + [
            (0, max(min(radius, x[i] - lo[i]), 0)) for i in range(n)
        ]
        res = linprog(np.ones(2 * n), A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if res.status != 0:  # infeasible within the radius: reduce the shortfall instead
            res = linprog(
                np.concatenate([1e-3 * np.ones(2 * n), np.ones(t.size)]),
                A_ub=np.hstack([a_ub, -np.eye(t.size)]),
                b_ub=b_ub,
                bounds=bounds + [(0, None)] * t.size,
                method="highs",
            )
        dx = res.x[:n] - res.x[n : 2 * n]
        x_new = np.clip(x + dx, lo, hi)
        s_new = float(shortfall(_kept_rows(stage, x_new[None])[1])[0])
        if s_new < s0:
            x = x_new
        else:
            radius /= 2
    return x


#: clearances of the projection (k18-sets): the peak frequencies the claims check reads on its own
#: grids (4000 points over 10-200 Hz: steps of 0.075 %; the apparent mass on 0.01 Hz: 0.2 % at
#: 4.6 Hz) get 0.0015 beyond the constraint, every other constraint 0.0005, so that the claims
#: hold after the values are rounded to 4 digits
PROJECT_CLEAR = {
    "ankle peak above band low": 0.0015,
    "midfoot peak above band low": 0.0015,
    "AM peak > 4.5 Hz": 0.0015,
}
PROJECT_DEFAULT = 0.0005


def project_joint(joint: Joint, x0: np.ndarray, steps: int) -> np.ndarray:
    """:func:`project` on beta, then on alpha against that beta (``--project N``)."""
    xb = project(joint.beta, x0[: joint.nb], steps, PROJECT_CLEAR, default=PROJECT_DEFAULT)
    joint.alpha.beta_p = joint.beta.full(xb)[0]
    joint.alpha.split = float(xb[-1])
    xa = project(joint.alpha, x0[joint.nb :], steps, PROJECT_CLEAR, default=PROJECT_DEFAULT)
    return np.concatenate([xb, xa])


def alpha_candidate(model: biodyn.Model, steps: int) -> np.ndarray:
    """``--alpha-only``: the shipped alpha projected (:func:`project`) against the shipped beta,
    which stays as it is, keeping the constraints not ``--drop``-ped: a trade-off candidate of
    the catalogue (docs/models/fas7_claims.md, "Conflicts and trade-offs"), not a shipped set."""
    joint = Joint(model)
    x0 = shipped_start(joint, model)
    joint.alpha.beta_p = model.parameters("beta")
    joint.alpha.split = float(x0[joint.nb - 1])
    xa = project(joint.alpha, x0[joint.nb :], steps, PROJECT_CLEAR, default=PROJECT_DEFAULT)
    names, g = _kept_rows(joint.alpha, xa[None])
    bad = [(n, float(v[0])) for n, v in zip(names, g, strict=True) if v[0] < 0]
    print("VIOLATED: " + ", ".join(f"{n} ({v:.3g})" for n, v in bad), file=sys.stderr)
    return joint.alpha.full(xa)[0]


def local_joint(joint: Joint, x0: np.ndarray, iters: int, seed: int) -> np.ndarray:
    """:func:`local_search` on beta, then on alpha against that beta."""
    xb = local_search(joint.beta, x0[: joint.nb], iters, seed)
    joint.alpha.beta_p = joint.beta.full(xb)[0]
    joint.alpha.split = float(xb[-1])
    xa = local_search(joint.alpha, x0[joint.nb :], iters, seed + 1)
    return np.concatenate([xb, xa])


def split_table(model: biodyn.Model) -> str:
    """How the peaks of the shipped sets move when the m_b share runs over SPLIT (markdown)."""
    ix = model.parameter_names.index
    lines = [
        "| set | m_b share | m_b (kg) | ankle (Hz, abs T) | midfoot | toes | AM peak (Hz, abs AM) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in ("alpha", "beta"):
        for share in np.linspace(SPLIT[0], SPLIT[1], 5):
            p = model.parameters(name).copy()
            p[ix("m_b")], p[ix("m_c")] = share * UPPER, (1 - share) * UPPER
            t, am = response_arrays(model, F_T, p)
            _, am = response_arrays(model, F_AM, p)
            cells = []
            for n in BANDS:
                a = np.abs(t[:, model.output_names.index(n)])
                cells.append(f"{_peak_frequency(F_T, a[None])[0]:.1f}, {a.max():.2f}")
            a = np.abs(am)
            cells.append(f"{_peak_frequency(F_AM, a[None])[0]:.2f}, {a.max():.2f}")
            lines.append(
                f"| {name} | {share:.3f} | {share * UPPER:.2f} | " + " | ".join(cells) + " |"
            )
    return "\n".join(lines)


DESCRIPTIONS = {
    "alpha": "OUR transmissibility-driven estimate (weights alpha): Goggins peak bands, k_e = 9.6 kN/m, apparent-mass resonance below 1 Hz, tissue-like loss factors, upper body damped like a standing body (U1); which of the paper's statements hold: biodyn claims fas7 --params alpha (docs/models/fas7_claims.md)",
    "beta": "OUR transmissibility + apparent-mass estimate (weights beta): Goggins peak bands, apparent-mass resonance in 4.5-6.5 Hz carried by the upper body, tissue-like loss factors, upper body damped like a standing body (U1); which of the paper's statements hold: biodyn claims fas7 --params beta (docs/models/fas7_claims.md)",
}


def sets_block(model: biodyn.Model, alpha: np.ndarray, beta: np.ndarray) -> str:
    """The PARAMETER_SETS block of fas7.toml for these two sets (what ``--write`` writes)."""
    return (
        "# PARAMETER_SETS_BEGIN (written by tools/tune_fas7_sets.py)\n"
        + fmt_set(model, "alpha", alpha, DESCRIPTIONS["alpha"])
        + "\n"
        + fmt_set(model, "beta", beta, DESCRIPTIONS["beta"])
        + "# PARAMETER_SETS_END"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the sets into fas7.toml")
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--maxiter", type=int, default=4000, help="COBYLA evaluations per restart")
    ap.add_argument("--starts", type=int, default=2, help="seeded starts")
    ap.add_argument(
        "--from-shipped",
        action="store_true",
        help="start from the sets in fas7.toml (to refine them) instead of the hand-made start",
    )
    ap.add_argument(
        "--from-previous",
        action="store_true",
        help="start from the sets of issue 18's second review (PREVIOUS; the documented command)",
    )
    ap.add_argument(
        "--random", type=int, default=0, help="seeded random-search samples per set for the start"
    )
    ap.add_argument(
        "--local",
        type=int,
        default=0,
        help="batched local-search steps per set (instead of COBYLA; issue 18, second review)",
    )
    ap.add_argument(
        "--project",
        type=int,
        default=0,
        help="linear-programming projection steps per set onto the constraints with clearances "
        "(deterministic; the shipped sets, k18-sets)",
    )
    ap.add_argument(
        "--drop",
        action="append",
        default=[],
        help="leave out constraints whose name contains this (conflict analysis); repeatable",
    )
    ap.add_argument(
        "--cov-weight", type=float, default=10.0, help="weight of the COV ordering in the objective"
    )
    ap.add_argument(
        "--d7prime",
        action="store_true",
        help="enforce beta's k_a, c_a, c_h above the standing-body reference (D7')",
    )
    ap.add_argument(
        "--c-joint", default="tarsometatarsal", help="reading of element c (biodyn.models.fas7)"
    )
    ap.add_argument(
        "--alpha-only",
        action="store_true",
        help="with --project N: move alpha only, against the shipped beta, and print it (the "
        "trade-off candidates of docs/models/fas7_claims.md; never written)",
    )
    ap.add_argument(
        "--split-table",
        action="store_true",
        help="print how the shipped sets' peaks move with the m_b share",
    )
    args = ap.parse_args()
    COV_WEIGHT[0] = args.cov_weight
    D7PRIME[0] = args.d7prime
    DROPPED.extend(args.drop)
    model = biodyn.models.fas7(c_joint=args.c_joint)
    if args.split_table:
        print(split_table(model))
        return
    if args.alpha_only:
        note = "trade-off candidate (tune_fas7_sets.py --alpha-only); not shipped"
        print(fmt_set(model, "alpha", alpha_candidate(model, args.project), note))
        return
    joint = Joint(model)
    if args.from_previous:
        x0 = shipped_start(joint, model, PREVIOUS)
    elif args.from_shipped:
        x0 = shipped_start(joint, model)
    else:
        x0 = joint_start(joint)
    if args.random:
        x0 = random_start(joint, x0, args.random, args.seed)
    if args.local or args.project:
        x = local_joint(joint, x0, args.local, args.seed) if args.local else x0
        if args.project:
            x = project_joint(joint, x, args.project)
        names, g = joint.constraint_rows(x)
        bad = [(n, float(v[0])) for n, v in zip(names, g, strict=True) if v[0] < 0]
        print("VIOLATED: " + ", ".join(f"{n} ({v:.3g})" for n, v in bad), file=sys.stderr)
    else:
        x = run_stage(joint, x0, args.seed, args.starts, args.maxiter)
    beta, alpha = joint.full(x)
    block = sets_block(model, alpha, beta)
    print(block)
    if args.write:
        text = TOML.read_text()
        text = re.sub(
            r"# PARAMETER_SETS_BEGIN.*# PARAMETER_SETS_END", lambda _: block, text, flags=re.S
        )
        TOML.write_text(text)
        print(f"written to {TOML}", file=sys.stderr)


if __name__ == "__main__":
    main()
