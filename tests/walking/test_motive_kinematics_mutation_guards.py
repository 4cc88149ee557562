"""Fast guards of biodyn.walking.motive_kinematics (no fit of a record: walk7 with 2 harmonics).

A stride of walk7 (T = 1.1 s, right stance 0.66 s, the left one mirrored) is driven by known
motive forces (a random direction of the zero-net-force space, scaled to a 0.3 body-weight
peak); its ground force T1 at 55 instants is the record and its body displacements every
10 ms are the markers' heights (plus a constant per body: the lab floor's offset). The force-
only fit is ``fit_motive_forces`` on that record with a fixed weight ``lam = 1e-8``.

The second method the joint fit is checked against: walk7 run directly (``periodic_response``)
under gravity alone and under each of the 10 free force directions (an orthonormal basis of the
zero-net space from ``scipy.linalg.null_space``), so the ground force and the centred heights
are affine in the direction coordinates; the weighted least-squares problem of the module's
docstring is then solved with ``numpy.linalg.lstsq``. Its fitted values are unique even where
the forces are not (a constant internal force pair changes neither T1 nor the centred heights),
so the joint fit's ground force and heights, simulated directly from its forces, must equal
them.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import null_space

import biodyn
from biodyn.errors import BiodynError
from biodyn.io.markers import BODIES, BodyHeights
from biodyn.walking.identifiability import R2_TOLERANCE, identifiability
from biodyn.walking.motive import fit_motive_forces
from biodyn.walking.motive_forms import harmonics
from biodyn.walking.motive_kinematics import (
    SIGMA_FORCE_N,
    SIGMA_HEIGHT_M,
    KinematicFit,
    RecordKinematics,
    body_regression,
    fit_with_kinematics,
    force_ranges,
    record_kinematics,
    record_kinematics_all,
)
from biodyn.walking.simulation import SwitchedSystem, periodic_response
from biodyn.walking.strides import StrideSet

T = 1.1
NH = 2
STEP = 0.002
START = 3.0  # the stride's heel strike on the markers' clock
TAU = np.round(np.arange(0.0, T, 0.02) / 1e-5) * 1e-5  # the 55 record instants
# marker frames from 0.1 s before the stride to 0.1 s after it, at START + k / 100 exactly
FRAMES = np.arange(290, 421) / 100.0
INSIDE = (FRAMES >= START) & (FRAMES < START + T)  # 300..409: 110 frames
OFFSETS = np.array([0.0, 0.0, 1.0, 0.8, 0.8, 0.4, 0.4])
RULES = {b: f"rule of the {b}" for b in BODIES[2:]} | {"head": "not placed"}


@cache
def _model():
    sys7 = SwitchedSystem.from_model(biodyn.models.walk7())
    data = StrideSet(
        tau=TAU.copy(), y=np.full(TAU.size, 800.0), stride=np.zeros(TAU.size, np.intp),
        period=T, stance=0.66, left_strike=None,
    )  # fmt: skip
    fit0 = fit_motive_forces(sys7, data, n_harmonics=NH, regularization=1e-6)
    nb = null_space(fit0.form.net_constraint())
    return sys7, data, fit0.form, fit0.schedule, nb


def _run(coef):
    """T1 at TAU and displacements at the frames inside the stride, walk7 run directly."""
    sys7, _, _, sch, _ = _model()

    def forces(tn):
        return harmonics(tn - sch.start, T, NH) @ coef.T

    t = np.concatenate([TAU, FRAMES[INSIDE] - START])
    uniq, inv = np.unique(np.round(t / 1e-5) * 1e-5, return_inverse=True)
    r = periodic_response(sys7, sch, uniq + sch.start, forces, max_step=STEP)
    t1 = r.ground_forces[0][inv.reshape(-1), 0]
    disp = r.displacement[0][inv.reshape(-1)]
    return t1[: TAU.size], disp[TAU.size :]


def _outputs(theta):
    ff = _model()[2]
    return _run(ff.force_coefficients(np.asarray(theta)))


@cache
def _truth(seed, peak_bw=0.3):
    sys7, _, ff, _, nb = _model()
    theta = nb @ np.random.default_rng(seed).normal(size=nb.shape[1])
    peak = np.abs(ff.forces(theta, np.linspace(0.0, T, 241))).max()
    return theta * peak_bw * sys7.total_weight / peak


@cache
def _directions():
    """The direct runs: T1 and displacements under gravity, and per free direction."""
    nb = _model()[4]
    g = _run(np.zeros((7, 2 * NH + 1)))
    cols = [_outputs(nb[:, i]) for i in range(nb.shape[1])]
    a_f = np.column_stack([c[0] - g[0] for c in cols])
    a_k = np.stack([c[1] - g[1] for c in cols], axis=-1)  # (frames, 7, 10)
    return g, a_f, a_k


@cache
def _force_fit(seed, reg=1e-8, peak_bw=0.3, noise_n=0.0, **options):
    """The force-only fit of the record simulated under the seed's forces (plus a known
    deterministic noise of ``noise_n`` N r.m.s.)."""
    _, data, _, _, _ = _model()
    y = _outputs(_truth(seed, peak_bw))[0]
    y = y + noise_n * np.random.default_rng(99).normal(size=y.size)
    sys7 = _model()[0]
    return fit_motive_forces(
        sys7, dataclasses.replace(data, y=y), n_harmonics=NH, regularization=reg, **options
    )


@cache
def _cached_fit(seed, reg=1e-8, peak_bw=0.3, noise_n=0.0):
    return _force_fit(seed, reg, peak_bw, noise_n)


def _heights(seed, frames=FRAMES, nan_cols=(0, 1), peak_bw=0.3):
    """Body heights on the markers' clock: the displacements under the seed's forces inside
    the stride plus the offsets, and 5 m (wrong on purpose) outside it."""
    h = np.full((frames.size, 7), 5.0)
    inside = (frames >= START) & (frames < START + T)
    assert np.array_equal(frames[inside], FRAMES[INSIDE])
    h[inside] = _outputs(_truth(seed, peak_bw))[1] + OFFSETS
    h[:, list(nan_cols)] = np.nan
    return BodyHeights(frames.copy(), h, "syn", dict(RULES))


def _lstsq(fit, z, use, s):
    """The weighted stacked problem by the direct runs: fitted T1 and centred heights."""
    g, a_f, a_k = _directions()
    ak = a_k[:, use, :]
    akc = ak - ak.mean(axis=0)
    gk = g[1][:, use]
    bk = (z - z.mean(axis=0)) - (gk - gk.mean(axis=0))
    a = np.vstack([a_f, s * akc.reshape(-1, akc.shape[2])])
    b = np.concatenate([fit.data.y - g[0], s * bk.reshape(-1)])
    x = np.linalg.lstsq(a, b, rcond=1e-12)[0]
    return g[0] + a_f @ x, akc @ x, bk, a, b


def _joint_checks(k, fit, z, use, s):
    t1, disp = _outputs(k.theta)
    want_t1, want_hc, *_ = _lstsq(fit, z, use, s)
    scale = np.abs(fit.data.y - fit.data.y.mean()).max()
    np.testing.assert_allclose(t1, want_t1, atol=1e-6 * scale)
    dc = disp[:, use] - disp[:, use].mean(axis=0)
    gk = _directions()[0][1][:, use]
    model_c = dc - (gk - gk.mean(axis=0))  # the heights the forces add to gravity's
    np.testing.assert_allclose(model_c, want_hc, atol=1e-6 * np.abs(want_hc).max())
    return t1, dc


def test_consistent_heights_and_force_are_both_followed():
    fit = _cached_fit(1)
    h = _heights(1)
    k = fit_with_kinematics(fit, h, START)
    use = [2, 3, 4, 5, 6]
    assert k.bodies == tuple(BODIES[j] for j in use)
    assert k.rules == {b: RULES[b] for b in BODIES[2:]}  # not the head's
    assert k.dropped == {}
    n_f, n_z = TAU.size, int(INSIDE.sum()) * 5
    assert k.n_height_samples == n_z == 550
    s = SIGMA_FORCE_N / SIGMA_HEIGHT_M * np.sqrt(n_f / n_z)
    assert k.weight == pytest.approx(s, rel=1e-14) and (SIGMA_FORCE_N, SIGMA_HEIGHT_M) == (
        20.0,
        0.005,
    )
    assert k.sigma_force_n == 20.0 and k.sigma_height_m == 0.005
    z = h.height[INSIDE][:, use]
    _, dc = _joint_checks(k, fit, z, use, s)
    # the heights and the force are the model's own: both followed exactly
    zc = z - z.mean(axis=0)
    for i, name in enumerate(k.bodies):
        assert k.r2_heights[name] == pytest.approx(1.0, abs=1e-9)
        assert k.rms_height_mm[name] == pytest.approx(0.0, abs=1e-6)
        assert np.abs(dc[:, i] - zc[:, i]).max() < 1e-9
    assert k.r2_force == pytest.approx(1.0, abs=1e-9)


def _r2_direct(y, pred):
    return 1.0 - np.sum((y - pred) ** 2) / np.sum((y - y.mean()) ** 2)


def test_conflicting_heights_weigh_by_their_sigmas():
    # the record from seed 1's forces, the heights from seed 2's: the answer depends on the
    # weight s, and every number of the fit follows from the direct runs
    fit = _cached_fit(1)
    h = _heights(2)
    use = [2, 3, 5]
    names = [BODIES[j] for j in use]
    k = fit_with_kinematics(fit, h, START, bodies=names, sigma_force_n=10.0, sigma_height_m=0.002)
    assert k.bodies == tuple(names) and set(k.rules) == set(names)
    n_z = int(INSIDE.sum()) * 3
    s = 10.0 / 0.002 * np.sqrt(TAU.size / n_z)
    assert k.weight == pytest.approx(s, rel=1e-14) and k.n_height_samples == n_z
    assert k.sigma_force_n == 10.0 and k.sigma_height_m == 0.002
    z = h.height[INSIDE][:, use]
    t1, dc = _joint_checks(k, fit, z, use, s)
    zc = z - z.mean(axis=0)
    gk = _directions()[0][1][:, use]
    pred = dc  # heights of the joint fit about their mean (gravity's share included)
    for i, name in enumerate(names):
        res = zc[:, i] - pred[:, i]
        assert k.r2_heights[name] == pytest.approx(
            1 - np.sum(res**2) / np.sum(zc[:, i] ** 2), abs=1e-8
        )
        assert k.rms_height_mm[name] == pytest.approx(np.sqrt(np.mean(res**2)) * 1e3, rel=1e-6)
    assert gk.shape == zc.shape
    y = fit.data.y
    assert k.r2_force == pytest.approx(_r2_direct(y, t1), abs=1e-9)
    assert k.r2_force < 1 - 1e-7  # the heights pull the force off (5e-6 here)
    t1_only = _outputs(fit.theta)[0]
    assert k.r2_force_only == pytest.approx(_r2_direct(y, t1_only), abs=1e-9)
    # the largest motive force of the joint fit, F3..F7 on the 241-point grid
    f = fit.form.forces(k.theta, np.linspace(0.0, T, 241))[:, 2:]
    assert k.max_force_bw == pytest.approx(np.abs(f).max() / fit.body_weight_n, rel=1e-12)
    # without kinematics: exactly the identifiability block's ranges
    ref = identifiability(fit)["force_range_bw"]
    for name, r in k.force_range_bw_force_only.items():
        assert r == pytest.approx(ref[name], rel=1e-10)
    _check_joint_ranges(k, fit, z, use, s)


def _check_joint_ranges(k, fit, z, use, s, lstsq=None):
    """The block's rule over the joint path, its R^2 from the direct runs."""
    _, _, _, a, b = (lstsq or _lstsq)(fit, z, use, s)
    nb = _model()[4]
    y = fit.data.y
    zc = z - z.mean(axis=0)
    path = np.vstack([k.solution.path.theta, k.theta[None, :]])
    x = path @ nb  # coordinates of the (zero-net) solutions in the orthonormal basis
    np.testing.assert_allclose(x @ nb.T, path, atol=1e-9 * np.abs(path).max())
    sst = np.sum((y - y.mean()) ** 2) + s**2 * np.sum(zc**2)
    r2 = 1.0 - np.sum((b[None, :] - x @ a.T) ** 2, axis=1) / sst
    grid = np.linspace(0.0, T, 241)
    peaks = np.array([np.abs(fit.form.forces(th, grid)[:, 2:]).max(axis=0) for th in path])
    ok = peaks.max(axis=1) <= fit.max_force_bound_n * (1 + 1e-9)
    ok[-1] = True
    acc = ok & (r2 >= r2[ok].max() - R2_TOLERANCE)
    acc[-1] = True
    sel = peaks[acc] / fit.body_weight_n
    for i, name in enumerate(["F3", "F4", "F5", "F6", "F7"]):
        assert k.force_range_bw[name] == pytest.approx([sel[:, i].min(), sel[:, i].max()], rel=1e-7)
    return acc


def test_a_tiny_height_sigma_follows_the_heights_a_tiny_force_sigma_the_force():
    fit = _cached_fit(1)
    h = _heights(2)
    kh = fit_with_kinematics(fit, h, START, sigma_height_m=1e-7)
    assert min(kh.r2_heights.values()) > 1 - 1e-6
    kf = fit_with_kinematics(fit, h, START, sigma_force_n=1e-3)
    assert kf.r2_force > 1 - 1e-6
    assert max(kf.r2_heights.values()) < 0.999


def test_a_body_with_a_gap_is_dropped_or_refused_when_named():
    fit = _cached_fit(1)
    h = _heights(1)
    height = h.height.copy()
    first = int(np.nonzero(INSIDE)[0][0])
    height[first + 10 : first + 13, 5] = np.nan  # right leg: 3 frames of the stride unseen
    height[0:5, 3] = np.nan  # right thigh: a gap before the stride (not in it)
    gap = BodyHeights(h.t, height, h.marker_set, h.rules)
    k = fit_with_kinematics(fit, gap, START)
    assert k.bodies == ("pelvis", "right_thigh", "left_thigh", "left_leg")
    assert k.dropped == {"right_leg": "markers missing in 3 of 110 frames of the stride"}
    assert k.n_height_samples == 440 and "right_leg" not in k.rules
    assert k.to_dict()["dropped_bodies"] == k.dropped
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(fit, gap, START, bodies=["pelvis", "right_leg"])
    assert str(e.value) == "bodies: right_leg: markers missing in 3 of 110 frames of the stride"


def test_the_stride_window_needs_four_frames():
    fit = _cached_fit(1)
    h = _heights(1)
    # the frames from 1.1 s before the stride's end: the last four are inside (4.06..4.09)
    four = BodyHeights(h.t[-15:], h.height[-15:], h.marker_set, h.rules)
    assert int(((four.t >= START) & (four.t < START + T)).sum()) == 4
    k = fit_with_kinematics(fit, four, START)
    assert k.n_height_samples == 4 * 5
    three = BodyHeights(h.t[-14:], h.height[-14:], h.marker_set, h.rules)
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(fit, three, START)
    assert str(e.value) == (
        "no body height over the stride 3.000-4.100 s: the markers cover 4.070-4.200 s (the "
        "marker and force files must share one clock)"
    )


def _stub(**options):
    return SimpleNamespace(options=options, period_s=T)


def test_refusals_before_any_solve():
    h = _heights(1)
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(_stub(contact="zero-force"), h, START)
    assert str(e.value) == (
        "kinematics are fitted with the switched contact only (with zero-force contact the "
        "body's height drifts over a period); got contact='zero-force'"
    )
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(_stub(impact_pulse=True), h, START)
    assert str(e.value) == (
        "kinematics are not fitted together with the impact pulse (impact_pulse / "
        "--impact-pulse): fit the markers without it"
    )
    for sf, sz in ((0.0, 0.005), (20.0, 0.0), (-1.0, 0.005), (20.0, -1.0)):
        with pytest.raises(BiodynError) as e:
            fit_with_kinematics(_stub(), h, START, sigma_force_n=sf, sigma_height_m=sz)
        assert str(e.value) == (
            f"sigma_force_n and sigma_height_m must be positive; got {sf}, {sz}"
        )
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(_stub(), h, START, bodies=["pelvis", "neck"])
    assert str(e.value) == (
        "bodies: 'neck' is not one of walk7's bodies (head, trunk, pelvis, right_thigh, "
        "left_thigh, right_leg, left_leg)"
    )
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(_stub(), h, START, bodies=["pelvis", "head"])
    assert str(e.value) == (
        "bodies: the markers do not place the head (they place pelvis, right_thigh, "
        "left_thigh, right_leg, left_leg)"
    )


def test_body_regression_is_the_direct_run():
    from biodyn.walking.motive_forms import channel_patterns

    sys7, _, _, sch, _ = _model()
    # instants out of order, one a period later, off the 1 ms resolution
    tau = np.array([0.5004, 0.1, T + 0.2, 0.0])
    yg, basis = body_regression(sys7, sch, tau, T, NH, [2, 5], time_resolution=1e-3)
    assert yg.shape == (4, 2) and basis.shape == (4, 2, 3, 2 * NH + 1)
    at = np.array([0.5, 0.1, 0.2, 0.0])  # rounded to 1 ms and folded into the period
    pat = channel_patterns(NH, 7)

    def run(u):
        r = periodic_response(sys7, sch, np.sort(at) + sch.start, u, max_step=STEP)
        return r.displacement[0][np.argsort(np.argsort(at))][:, [2, 5]]

    g = run(None)
    np.testing.assert_allclose(yg, g, rtol=1e-9, atol=1e-12)
    for c, hh in ((0, 0), (1, 3), (2, 4)):

        def unit(tn, c=c, hh=hh):
            return harmonics(tn - sch.start, T, NH)[:, hh : hh + 1] * pat[c, :, hh][None, :]

        d = run(unit) - g
        np.testing.assert_allclose(basis[:, :, c, hh], d, rtol=1e-7, atol=1e-9 * np.abs(d).max())
    # without a time resolution the instants are used as given (0.5004 is not 0.5)
    _, basis2 = body_regression(sys7, sch, tau, T, NH, [2, 5])
    assert np.abs(basis2[0] - basis[0]).max() > 1e-3 * np.abs(basis[0]).max()
    # the other instants agree up to the integration grid (its nodes include the instants)
    np.testing.assert_allclose(basis2[1:], basis[1:], rtol=1e-6, atol=1e-15)


def _kfit(ranges, ranges0, **kw):
    base = dict(
        theta=np.zeros(3),
        solution=SimpleNamespace(effective_dof=np.float64(4.5), rule="lcurve"),
        bodies=("pelvis", "right_leg"),
        r2_force=0.99,
        r2_force_only=0.98,
        r2_heights={"pelvis": 0.9, "right_leg": 0.8},
        rms_height_mm={"pelvis": 1.5, "right_leg": 2.5},
        force_range_bw=ranges,
        force_range_bw_force_only=ranges0,
        max_force_bw=0.75,
        n_height_samples=20,
        weight=12.5,
        sigma_force_n=20.0,
        sigma_height_m=0.005,
        rules={"pelvis": "ASIS/PSIS", "right_leg": "knee/ankle"},
        dropped={"left_leg": "markers missing in 2 of 10 frames of the stride"},
    )
    return KinematicFit(**(base | kw))


R1 = {"F3": [0.25, 0.75], "F4": [0.5, 0.625], "F5": [0.5, 0.5]}
R0 = {"F3": [0.0, 1.0], "F4": [0.5, 1.0], "F5": [0.5, 0.5]}


def test_kinematic_fit_ratios_and_json():
    k = _kfit(R1, R0)
    ratio = k.shrink()
    assert ratio["F3"] == 0.5 and ratio["F4"] == 0.25 and np.isnan(ratio["F5"])
    assert list(ratio) == ["F3", "F4", "F5"] and type(ratio["F3"]) is float
    d = k.to_dict()
    assert list(d) == [
        "bodies", "rules", "dropped_bodies", "r2_force", "r2_force_only", "r2_heights",
        "rms_height_mm", "force_range_bw", "force_range_bw_force_only", "range_width_ratio",
        "max_force_bw", "effective_parameters", "n_height_samples", "sigma_force_n",
        "sigma_height_m", "kinematic_weight_n_per_m", "regularization",
    ]  # fmt: skip
    assert d["bodies"] == ["pelvis", "right_leg"] and d["rules"] == k.rules
    assert d["dropped_bodies"] == k.dropped and d["r2_force"] == 0.99
    assert d["r2_force_only"] == 0.98 and d["r2_heights"] == k.r2_heights
    assert d["rms_height_mm"] == k.rms_height_mm and d["force_range_bw"] == R1
    assert d["force_range_bw_force_only"] == R0 and d["max_force_bw"] == 0.75
    assert d["effective_parameters"] == 4.5 and type(d["effective_parameters"]) is float
    assert d["n_height_samples"] == 20 and d["sigma_force_n"] == 20.0
    assert d["sigma_height_m"] == 0.005 and d["kinematic_weight_n_per_m"] == 12.5
    assert d["regularization"] == "lcurve"
    assert d["range_width_ratio"]["F4"] == 0.25
    assert d["rules"] is not k.rules and d["r2_heights"] is not k.r2_heights  # copies


def test_kinematic_fit_table_and_dataset():
    pytest.importorskip("pandas")
    k = _kfit(R1, R0)
    df = k.to_pandas()
    cols = ["force", "lo_bw", "hi_bw", "lo_bw_force_only", "hi_bw_force_only", "width_ratio"]
    assert list(df.columns) == cols
    assert df.iloc[0].tolist() == ["F3", 0.25, 0.75, 0.0, 1.0, 0.5]
    assert df.iloc[1].tolist() == ["F4", 0.5, 0.625, 0.5, 1.0, 0.25]
    assert np.isnan(df.iloc[2]["width_ratio"])
    want = k.to_dict()
    for key in ("force_range_bw", "force_range_bw_force_only", "range_width_ratio"):
        want.pop(key)
    assert df.attrs == want
    pytest.importorskip("xarray")
    ds = k.to_xarray()
    assert ds.attrs["biodyn_result"] == "KinematicFit" and ds.attrs["max_force_bw"] == 0.75
    assert list(ds["force"].values) == ["F3", "F4", "F5"]
    assert float(ds["hi_bw"].sel(force="F4")) == 0.625


def test_record_ranges_union_and_median():
    k1 = _kfit(R1, R0)
    r1b = {"F3": [0.125, 0.5], "F4": [0.5, 0.75], "F5": [0.5, 0.5]}
    r0b = {"F3": [0.25, 1.5], "F4": [0.25, 0.75], "F5": [0.5, 0.5]}
    k2 = _kfit(r1b, r0b, bodies=("pelvis",))
    rk = RecordKinematics((k1, k2), (0, 2), (3.0, 4.5), {1: "no marker frame"})
    rr = rk.record_ranges()
    assert rr["force_range_bw"] == {"F3": [0.125, 0.75], "F4": [0.5, 0.75], "F5": [0.5, 0.5]}
    assert rr["force_range_bw_force_only"] == {
        "F3": [0.0, 1.5], "F4": [0.25, 1.0], "F5": [0.5, 0.5],
    }  # fmt: skip
    assert rr["range_width_ratio"]["F3"] == 0.625 / 1.5
    assert rr["range_width_ratio"]["F4"] == 0.25 / 0.75
    assert np.isnan(rr["range_width_ratio"]["F5"])
    # the strides' own ratios: F3 0.5 and 0.375 / 1.25 = 0.3; F4 0.25 and 0.5
    assert rr["median_width_ratio"]["F3"] == pytest.approx((0.5 + 0.3) / 2, rel=1e-15)
    assert rr["median_width_ratio"]["F4"] == pytest.approx(0.375, rel=1e-15)
    d = rk.to_dict()
    assert d["bodies"] == ["pelvis", "right_leg"] and d["stride_index"] == 0
    assert d["skipped_strides"] == {"1": "no marker frame"}
    assert d["record"]["n_strides"] == 2
    assert d["record"]["force_range_bw"] == rr["force_range_bw"]
    assert [s["stride"] for s in d["strides"]] == [0, 2]
    assert [s["start_s"] for s in d["strides"]] == [3.0, 4.5]
    assert d["strides"][1]["bodies"] == ["pelvis"]
    assert set(d["strides"][1]) == {
        "stride", "start_s", "bodies", "force_range_bw", "force_range_bw_force_only",
        "range_width_ratio", "r2_force", "r2_force_only", "r2_heights", "rms_height_mm",
        "max_force_bw",
    }  # fmt: skip
    assert d["strides"][1]["force_range_bw"] == r1b


def test_record_table_and_dataset():
    pytest.importorskip("pandas")
    k1, k2 = _kfit(R1, R0), _kfit(R0, R1)
    rk = RecordKinematics((k1, k2), (0, 2), (3.0, 4.5), {1: "no marker frame"})
    df = rk.to_pandas()
    assert list(df.columns[:3]) == ["stride", "start_s", "force"]
    assert df["stride"].tolist() == [0, 0, 0, 2, 2, 2]
    assert df["start_s"].tolist() == [3.0] * 3 + [4.5] * 3
    assert df["lo_bw"].tolist() == [0.25, 0.5, 0.5, 0.0, 0.5, 0.5]
    assert df.index.tolist() == list(range(6))
    assert df.attrs == {"n_strides": 2, "skipped_strides": '{"1": "no marker frame"}'}
    pytest.importorskip("xarray")
    ds = rk.to_xarray()
    assert ds.attrs["biodyn_result"] == "RecordKinematics"
    assert float(ds["hi_bw"].sel(stride=2, force="F3")) == 1.0


def _analysis(starts, n_fits=None):
    fit = _cached_fit(1)
    n = len(starts) if n_fits is None else n_fits
    wins = [SimpleNamespace(start=s) for s in starts]
    # a RecordAnalysis keeps its options (the lead foot among them: right here)
    return SimpleNamespace(stride_fits=[fit] * n, windows=wins, options={"lead_foot": "right"})


def test_record_kinematics_one_stride():
    h = _heights(1)
    a = _analysis([100.0, START, 50.0])
    k = record_kinematics(a, h, stride=1, sigma_force_n=10.0)
    assert k.sigma_force_n == 10.0 and k.r2_force == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(BiodynError, match=r"no body height over the stride 100\.000"):
        record_kinematics(a, h)  # the first stride by default
    for bad in (3, -1):
        with pytest.raises(BiodynError) as e:
            record_kinematics(a, h, stride=bad)
        assert str(e.value) == f"stride must be 0..2 of the analysis; got {bad}"
    with pytest.raises(BiodynError, match=r"^stride must be 0\.\.2 of the analysis; got 0$"):
        record_kinematics(_analysis([START, START], n_fits=3), h)


def test_record_kinematics_every_stride():
    h = _heights(1)
    rk = record_kinematics_all(_analysis([START, 100.0, START]), h, sigma_height_m=0.01)
    assert rk.strides == (0, 2) and rk.starts == (START, START)
    assert type(rk.starts[0]) is float
    assert all(f.sigma_height_m == 0.01 for f in rk.fits) and len(rk.fits) == 2
    assert list(rk.skipped) == [1]
    assert rk.skipped[1].startswith("no body height over the stride 100.000-101.100 s")
    # no stride served: the first stride's error
    with pytest.raises(BiodynError, match=r"^no body height over the stride 100\.000-101\.100 s"):
        record_kinematics_all(_analysis([100.0, 200.0]), h)
    for starts, n in (([START], 2), ([], 0)):
        with pytest.raises(BiodynError) as e:
            record_kinematics_all(_analysis(starts, n_fits=n), h)
        assert str(e.value) == (
            f"the analysis keeps {len(starts)} stride windows for {n} stride fits: "
            "kinematics need each stride's heel strike"
        )


def _peak_stub(bound):
    """identifiability guards' stand-in form: F3 = a cos, F4 = b cos, F5 = b sin, F6 = c."""
    from tests.walking.test_identifiability_mutation_guards import _fit

    f = _fit([0.0, 0.0, 0.0, 0.0], bound=bound)
    return f


def test_force_ranges_rule_by_hand():
    fit = _peak_stub(bound=6.0)
    w = fit.body_weight_n
    edge = 6.0 * (1 + 1e-9)
    theta = np.array(
        [
            [10.0, 1.0, 1.0, 0.0],  # over the bound, best R^2
            [4.0, 2.0, 1.0, 0.0],  # the best admissible
            [5.0, 3.0, 1.0, 0.0],  # exactly R2_TOLERANCE below it
            [edge, 2.0, 1.0, 0.0],  # at the bound's margin
            [3.0, 2.0, 1.0, 0.0],  # too poor
            [1.0, 1.0, 1.0, 50.0],  # m1's force is no motive force: admissible
            [4.5, 2.5, 2.0, 0.0],  # the chosen fit, poor: counts anyway
        ]
    )
    best = 0.5
    r2 = np.array([1.0, best, best - R2_TOLERANCE, best, best - 0.0021, best - 0.001, 0.1])
    got = force_ranges(fit, theta, r2)
    a, b, c = [4.0, 5.0, edge, 1.0, 4.5], [2.0, 3.0, 2.0, 1.0, 2.5], [1.0, 1.0, 1.0, 1.0, 2.0]
    assert got["F3"] == pytest.approx([1.0 / w, edge / w], rel=1e-15)
    assert got["F4"] == got["F5"] == pytest.approx([min(b) / w, max(b) / w], rel=1e-15)
    assert got["F6"] == pytest.approx([min(c) / w, max(c) / w], rel=1e-15)
    assert got["F7"] == [0.0, 0.0] and list(got) == ["F3", "F4", "F5", "F6", "F7"]
    assert min(a) == 1.0
    # no bound: the 10 N row is admissible and the best; only the chosen fit joins it
    fit.max_force_bound_n = None
    got = force_ranges(fit, theta, r2)
    assert got["F3"] == pytest.approx([4.5 / w, 10.0 / w], rel=1e-15)
    # the chosen fit over the bound with the best R^2 still sets the tolerance
    fit.max_force_bound_n = 6.0
    th = np.array([[2.0, 1.0, 1.0, 0.0], [3.0, 1.0, 1.0, 0.0], [1.0, 1.0, 7.0, 0.0]])
    got = force_ranges(fit, th, np.array([0.499, 0.4975, 0.5]))
    assert got["F3"] == pytest.approx([1.0 / w, 2.0 / w], rel=1e-15)


def test_where_the_r2_tolerance_cuts_the_path():
    # forces of 1 body weight and a force record with 5 N of noise: along the path the R^2
    # falls by more than R2_TOLERANCE, so the rule keeps only part of it (with and without
    # kinematics), and the force-only fit's R^2 is clearly below 1
    fit = _cached_fit(1, 1e-8, 1.0, 5.0)
    h = _heights(2, peak_bw=1.0)
    use = [2, 3, 5]
    k = fit_with_kinematics(fit, h, START, bodies=[BODIES[j] for j in use])
    z = h.height[INSIDE][:, use]
    s = k.weight
    _joint_checks(k, fit, z, use, s)
    acc = _check_joint_ranges(k, fit, z, use, s)
    assert 2 < acc.sum() < acc.size - 10  # the tolerance cuts the path
    y = fit.data.y
    r2_only = _r2_direct(y, _outputs(fit.theta)[0])
    assert r2_only < 0.99995  # 0.99993
    assert k.r2_force_only == pytest.approx(r2_only, abs=1e-9)
    ref = identifiability(fit)["force_range_bw"]
    for name, r in k.force_range_bw_force_only.items():
        assert r == pytest.approx(ref[name], rel=1e-10)
    # the force-only path is cut too: its range is narrower than over the whole path
    full = force_ranges(fit, np.vstack([fit.solution.path.theta, fit.theta[None]]), np.ones(82))
    assert k.force_range_bw_force_only["F3"][0] > 10 * full["F3"][0]


RES, STEP2, SHIFT = 1e-3, 1e-3, 3e-4  # the options test: resolution, step, instants off grid
START2 = 3.0004


def _run_at(coef, tau_f, tau_k, step):
    """T1 at the model times ``tau_f`` and displacements at ``tau_k``, walk7 run directly."""
    sys7, _, _, sch, _ = _model()

    def forces(tn):
        return harmonics(tn - sch.start, T, NH) @ coef.T

    t = np.concatenate([tau_f, tau_k])
    uniq, inv = np.unique(t, return_inverse=True)
    inv = inv.reshape(-1)
    r = periodic_response(sys7, sch, uniq + sch.start, forces, max_step=step)
    return r.ground_forces[0][inv[: tau_f.size], 0], r.displacement[0][inv[tau_f.size :]]


def test_the_fit_options_reach_the_rows():
    # the force-only fit with its own time resolution (1 ms), step (1 ms) and contact anchors:
    # record instants 0.3 ms off the resolution, a stride starting 0.4 ms off it; the direct
    # runs use the rounded instants, the anchors (T1 at heel strike and at 0.66 - 1e-4 s,
    # rounded, equal to the first and last stance samples, weight sqrt(55)) and the 1 ms step
    sys7, data, ff, _, nb = _model()
    tau = TAU + SHIFT
    frames = FRAMES[(FRAMES >= START2) & (FRAMES < START2 + T)]
    tk = np.round((frames - START2) / RES) * RES
    tf = np.round(tau / RES) * RES
    ta = np.round(np.array([0.0, 0.66 - 1e-4]) / RES) * RES
    t_f = np.concatenate([tf, ta])
    y = _run_at(ff.force_coefficients(_truth(1)), t_f, tk, STEP2)[0][: tau.size]
    fit = fit_motive_forces(
        sys7, dataclasses.replace(data, tau=tau, y=y), n_harmonics=NH, regularization=1e-8,
        time_resolution=RES, max_step=STEP2, contact_anchor=1.0,
    )  # fmt: skip
    zk = _run_at(ff.force_coefficients(_truth(2)), t_f, tk, STEP2)[1]
    height = np.full((FRAMES.size, 7), np.nan)
    inside = (FRAMES >= START2) & (FRAMES < START2 + T)
    height[inside, 2:] = zk[:, 2:] + OFFSETS[2:]
    use = [2, 4, 6]
    h = BodyHeights(FRAMES.copy(), height, "syn", dict(RULES))
    k = fit_with_kinematics(fit, h, START2, bodies=[BODIES[j] for j in use])
    assert k.n_height_samples == 110 * 3
    s = SIGMA_FORCE_N / SIGMA_HEIGHT_M * np.sqrt(55 / 330)
    assert k.weight == pytest.approx(s, rel=1e-14)
    # the weighted stacked problem from the direct runs
    g_f, g_k = _run_at(np.zeros((7, 2 * NH + 1)), t_f, tk, STEP2)
    cols = [_run_at(ff.force_coefficients(nb[:, i]), t_f, tk, STEP2) for i in range(nb.shape[1])]
    a_all = np.column_stack([c[0] - g_f for c in cols])
    a_k = np.stack([c[1][:, use] - g_k[:, use] for c in cols], axis=-1)
    a_kc = a_k - a_k.mean(axis=0)
    z = height[inside][:, use]
    b_k = (z - z.mean(axis=0)) - (g_k[:, use] - g_k[:, use].mean(axis=0))
    w = np.sqrt(55.0)
    a_y = y[[0, int(np.nonzero(tau < 0.66)[0][-1])]]  # the first and last stance samples
    n = tau.size
    a = np.vstack([a_all[:n], w * a_all[n:], s * a_kc.reshape(-1, a_kc.shape[2])])
    b = np.concatenate([y - g_f[:n], w * (a_y - g_f[n:]), s * b_k.reshape(-1)])
    x = np.linalg.lstsq(a, b, rcond=1e-12)[0]
    t1_k, disp_k = _run_at(ff.force_coefficients(k.theta), t_f, tk, STEP2)
    scale = np.abs(y - y.mean()).max()
    np.testing.assert_allclose(t1_k, g_f + a_all @ x, atol=1e-6 * scale)
    dk = disp_k[:, use] - g_k[:, use]
    want = a_kc @ x
    np.testing.assert_allclose(dk - dk.mean(axis=0), want, atol=1e-6 * np.abs(want).max())


def test_the_constraints_of_the_fit_are_kept():
    sys7, data, ff, _, _ = _model()
    # no zero-net constraint: a truth with a net force is followed, force and heights
    rng = np.random.default_rng(7)
    theta = rng.normal(size=ff.n_params)
    theta *= 0.3 * sys7.total_weight / np.abs(ff.forces(theta, np.linspace(0.0, T, 241))).max()
    t1, disp = _outputs(theta)
    assert np.abs(ff.net_constraint() @ theta).max() > 1.0
    fit = fit_motive_forces(
        sys7, dataclasses.replace(data, y=t1), n_harmonics=NH, regularization=1e-8,
        zero_net_force=False,
    )  # fmt: skip
    height = np.full((FRAMES.size, 7), np.nan)
    height[INSIDE, 2:] = disp[:, 2:]
    h = BodyHeights(FRAMES.copy(), height, "syn", dict(RULES))
    k = fit_with_kinematics(fit, h, START)
    t1_k, disp_k = _outputs(k.theta)
    assert np.abs(t1_k - t1).max() < 1e-6 * np.abs(t1 - t1.mean()).max()
    dc = disp_k[:, 2:] - disp_k[:, 2:].mean(axis=0)
    zc = disp[:, 2:] - disp[:, 2:].mean(axis=0)
    assert np.abs(dc - zc).max() < 1e-6 * np.abs(zc).max()
    # the odd-pelvis constraint of a symmetric fit holds for the joint forces too (alone: with
    # the zero-net constraint the pelvis has no odd harmonic anyway), though the heights' forces
    # break it
    assert np.abs(ff.odd_pelvis_constraint() @ theta).max() > 1.0
    fit_s = _force_fit(1, zero_net_force=False, symmetric_pelvis=True)
    k_s = fit_with_kinematics(fit_s, h, START)
    assert np.abs(ff.odd_pelvis_constraint() @ k_s.theta).max() < 1e-9 * np.abs(k_s.theta).max()
    assert np.abs(ff.net_constraint() @ k_s.theta).max() > 1.0  # no zero-net constraint


def test_the_force_bound_holds_for_the_joint_fit():
    # heights of a motion that needs 3.5 body weights: the joint forces stop at the 3-body-
    # weight bound of the fit
    fit = _cached_fit(1)
    bound_bw = fit.max_force_bound_n / fit.body_weight_n
    assert bound_bw == pytest.approx(3.0)
    k = fit_with_kinematics(fit, _heights(2, peak_bw=3.5), START, sigma_height_m=1e-4)
    # active, and held exactly on the solver's 481-point grid, of which the 241 points of
    # max_force_bw are every second node (measured 3 - 4e-14)
    assert k.max_force_bw == pytest.approx(bound_bw, rel=1e-9)


def test_two_gaps_in_named_bodies_are_both_said():
    fit = _cached_fit(1)
    h = _heights(1)
    height = h.height.copy()
    first = int(np.nonzero(INSIDE)[0][0])
    height[first + 10 : first + 13, 5] = np.nan
    height[first + 20 : first + 21, 6] = np.nan
    gap = BodyHeights(h.t, height, h.marker_set, h.rules)
    with pytest.raises(BiodynError) as e:
        fit_with_kinematics(fit, gap, START, bodies=["right_leg", "pelvis", "left_leg"])
    assert str(e.value) == (
        "bodies: right_leg: markers missing in 3 of 110 frames of the stride; "
        "left_leg: markers missing in 1 of 110 frames of the stride"
    )


def test_a_force_fit_without_a_path_is_its_own_range():
    fit = _cached_fit(1)
    bare = dataclasses.replace(fit, solution=dataclasses.replace(fit.solution, path=None))
    k = fit_with_kinematics(bare, _heights(2), START)
    peaks = np.abs(fit.form.forces(fit.theta, np.linspace(0.0, T, 241))[:, 2:]).max(axis=0)
    for i, name in enumerate(["F3", "F4", "F5", "F6", "F7"]):
        p = peaks[i] / fit.body_weight_n
        assert k.force_range_bw_force_only[name] == pytest.approx([p, p], rel=1e-12)


def test_heavy_heights_set_the_scale_of_the_tolerance():
    # with sigma_height 0.1 mm the heights hold most of the joint total sum of squares, so the
    # R^2 the tolerance is applied to is mostly theirs (the cut moves with it)
    fit = _cached_fit(1, 1e-8, 1.0, 5.0)
    h = _heights(2, peak_bw=1.0)
    use = [2, 3, 5]
    k = fit_with_kinematics(fit, h, START, bodies=[BODIES[j] for j in use], sigma_height_m=1e-4)
    z = h.height[INSIDE][:, use]
    s = k.weight
    y = fit.data.y
    assert s**2 * np.sum((z - z.mean(axis=0)) ** 2) > 3 * np.sum((y - y.mean()) ** 2)
    acc = _check_joint_ranges(k, fit, z, use, s)
    assert 2 < acc.sum() < acc.size - 10


def test_left_foot_samples_are_t2_rows():
    # a record of T1 and T2 samples (outputs 0 and 1) from the seed's forces, with its heights:
    # the joint forces reproduce both ground forces (walk7 run directly)
    sys7, data, ff, sch, _ = _model()
    coef = ff.force_coefficients(_truth(1))

    def forces(tn):
        return harmonics(tn - sch.start, T, NH) @ coef.T

    r = periodic_response(sys7, sch, TAU + sch.start, forces, max_step=STEP)
    out = (np.arange(TAU.size) % 2).astype(np.intp)
    y = r.ground_forces[0][np.arange(TAU.size), out]
    d2 = dataclasses.replace(data, y=y, output=out)
    fit = fit_motive_forces(sys7, d2, n_harmonics=NH, regularization=1e-8)
    k = fit_with_kinematics(fit, _heights(1), START)
    r_k = periodic_response(
        sys7, sch, TAU + sch.start, lambda tn: harmonics(tn - sch.start, T, NH)
        @ ff.force_coefficients(k.theta).T, max_step=STEP,
    )  # fmt: skip
    got = r_k.ground_forces[0][np.arange(TAU.size), out]
    assert np.abs(got - y).max() < 1e-6 * np.abs(y - y.mean()).max()
    assert k.r2_force == pytest.approx(1.0, abs=1e-9)


def test_body_regression_on_a_schedule_that_starts_later():
    # the same stride with its heel strike at 0.3 s on the schedule's clock: the instants are
    # taken from that heel strike (both in the run and in the forces)
    from biodyn.walking.gait import GaitSchedule
    from biodyn.walking.motive_forms import channel_patterns

    sys7, _, _, sch0, _ = _model()
    sch = GaitSchedule(np.asarray(sch0.boundaries) + 0.3, tuple(sch0.supports), T)
    tau = np.array([0.05, 0.4, 0.9])
    yg, basis = body_regression(sys7, sch, tau, T, NH, [2, 6])
    pat = channel_patterns(NH, 7)

    def unit(tn):
        return harmonics(tn - sch.start, T, NH)[:, 1:2] * pat[1, :, 1][None, :]

    g = periodic_response(sys7, sch, tau + sch.start, None, max_step=STEP).displacement[0]
    d = periodic_response(sys7, sch, tau + sch.start, unit, max_step=STEP).displacement[0] - g
    np.testing.assert_allclose(yg, g[:, [2, 6]], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(
        basis[:, :, 1, 1], d[:, [2, 6]], rtol=1e-7, atol=1e-9 * np.abs(d).max()
    )
