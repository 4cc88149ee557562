"""Fast checks of biodyn.uncertainty.sensitivity that a planted bug would fail (issue 24).

Each against a source that does not share the code under test: a result built by hand and read
back entry by entry, SALib's own sample and analysis called directly, the normal quantile of the
confidence level, budgets worked out by hand, and the moduli of ``biodyn.frequency_response``
for the features. No Dask here (a forked mutmut child cannot use the parent's loop thread).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm

import biodyn
from biodyn._progress import time_limit
from biodyn.errors import BiodynError, ResourceError
from biodyn.uncertainty import sensitivity as sens
from biodyn.uncertainty.sensitivity import (
    AM_GRID_HZ,
    T_GRID_HZ,
    Factor,
    SensitivityResult,
    analyze_samples,
    feature_names,
    sensitivity,
    sobol_indices,
)

COEF = np.array([1.0, -2.0, 0.5])
LO, HI = np.array([0.0, 1.0, -1.0]), np.array([1.0, 1.5, 3.0])
FS = [Factor(f"x{i}", LO[i], HI[i], (i,), 0.5 * (LO[i] + HI[i])) for i in range(3)]
PROBLEM = {
    "num_vars": 3,
    "names": ["x0", "x1", "x2"],
    "bounds": [[lo, hi] for lo, hi in zip(LO, HI, strict=True)],
}


def linear(x, coef):
    return (x @ coef)[:, None]


def two_features(x, coef):
    y = x @ coef
    return np.column_stack([y, y**2])


def _hand_result(method: str = "sobol") -> SensitivityResult:
    fs = (Factor("k_a", 8.0, 12.0, (3,), 10.0), Factor("m_a:m_b", 0.1, 0.9, (0, 1), 0.5))
    keys = ("S1", "S1_conf", "ST", "ST_conf") if method == "sobol" else (
        "mu_star", "mu_star_conf", "sigma", "mu")  # fmt: skip
    ind = {
        "f1": {k: np.array([0.1 + i, 0.2 + i]) for i, k in enumerate(keys)},
        "f2_hz": {k: np.array([np.nan, 5.0 + i]) for i, k in enumerate(keys)},
    }
    return SensitivityResult(
        method=method, factors=fs, features=("f1", "f2_hz"), indices=ind, n_base=16,
        n_evaluations=64, seed=7, feature_mean=np.array([1.5, np.nan]),
        feature_sd=np.array([0.25, 2.0]), model_name="fas7", label="alpha", conf_level=0.9,
    )  # fmt: skip


def test_to_dict_problem_keys_by_hand():
    r = _hand_result()
    assert r.keys == ("S1", "S1_conf", "ST", "ST_conf")
    assert _hand_result("morris").keys == ("mu_star", "mu_star_conf", "sigma", "mu")
    assert r.problem == {"num_vars": 2, "names": ["k_a", "m_a:m_b"],
                         "bounds": [[8.0, 12.0], [0.1, 0.9]]}  # fmt: skip
    d = r.to_dict()
    assert {k: d[k] for k in ("model", "params", "method", "n_base", "n_evaluations", "seed",
                              "conf_level")} == {
        "model": "fas7", "params": "alpha", "method": "sobol", "n_base": 16,
        "n_evaluations": 64, "seed": 7, "conf_level": 0.9}  # fmt: skip
    assert d["factors"] == [
        {"name": "k_a", "lower": 8.0, "upper": 12.0, "nominal": 10.0},
        {"name": "m_a:m_b", "lower": 0.1, "upper": 0.9, "nominal": 0.5},
    ]
    assert list(d["features"]) == ["f1", "f2_hz"]
    f1 = d["features"]["f1"]
    assert f1["mean"] == 1.5 and f1["sd"] == 0.25
    assert f1["S1"] == {"k_a": 0.1, "m_a:m_b": 0.2}
    assert f1["ST_conf"] == {"k_a": 3.1, "m_a:m_b": 3.2}
    f2 = d["features"]["f2_hz"]
    assert f2["mean"] is None and f2["sd"] == 2.0  # NaN becomes null
    assert f2["S1"] == {"k_a": None, "m_a:m_b": 5.0}
    assert f2["S1_conf"] == {"k_a": None, "m_a:m_b": 6.0}


def test_summary_repr_and_html_by_hand():
    r = _hand_result()
    lines = r.summary(top=1).splitlines()
    assert lines[0] == (
        "sobol sensitivity of fas7 (alpha): 2 factors, 64 model evaluations, seed 7"
    )
    # f1: ST = (2.1, 2.2): m_a:m_b first; S1 = 0.2
    assert lines[1] == f"  {'f1':24s} mean 1.5 sd 0.25: m_a:m_b ST=2.200 S1=0.200"
    # f2_hz: ST = (NaN, 7): the NaN sorts last
    assert lines[2] == f"  {'f2_hz':24s} mean nan sd 2: m_a:m_b ST=7.000 S1=5.000"
    assert len(r.summary().splitlines()) == 3
    two = r.summary(top=2).splitlines()[1]
    assert two.endswith("m_a:m_b ST=2.200 S1=0.200; k_a ST=2.100 S1=0.100")
    m = _hand_result("morris")
    # morris: mu_star = (0.1, 0.2), sigma = (2.1, 2.2)
    assert m.summary(top=1).splitlines()[1].endswith("m_a:m_b mu*=0.2 sigma=2.2")
    assert repr(r) == (
        "<SensitivityResult sobol of fas7 (alpha): 2 factors, 2 features, 64 evaluations, seed 7>"
    )
    h = r._repr_html_()
    assert h.startswith("<table><caption>&lt;SensitivityResult sobol of fas7")
    assert "<th>feature</th><th>top factor</th><th>ST</th>" in h
    assert "<tr><td>f1</td><td>m_a:m_b</td><td>2.2</td></tr>" in h
    assert "<tr><td>f2_hz</td><td>m_a:m_b</td><td>7</td></tr>" in h
    assert "<th>mu_star</th>" in m._repr_html_()
    assert "<tr><td>f1</td><td>m_a:m_b</td><td>0.2</td></tr>" in m._repr_html_()


def test_repr_html_lists_at_most_twenty_features():
    fs = (Factor("a", 0.0, 1.0, (0,), 0.5),)
    names = tuple(f"g{i}" for i in range(25))
    ind = {n: {k: np.array([1.0]) for k in ("S1", "S1_conf", "ST", "ST_conf")} for n in names}
    r = SensitivityResult("sobol", fs, names, ind, 1, 3, 0, np.zeros(25), np.zeros(25))
    h = r._repr_html_()
    assert h.count("<tr><td>") == 20 and "g19" in h and "g20" not in h


@pytest.mark.parametrize("method", ["sobol", "morris"])
def test_to_pandas_rows_and_attrs_and_back(method):
    r = _hand_result(method)
    df = r.to_pandas()
    assert list(df.columns) == ["feature", "factor", *r.keys, "feature_mean", "feature_sd"]
    assert list(df["feature"]) == ["f1", "f1", "f2_hz", "f2_hz"]
    assert list(df["factor"]) == ["k_a", "m_a:m_b", "k_a", "m_a:m_b"]
    for key in r.keys:
        want = np.concatenate([r.indices["f1"][key], r.indices["f2_hz"][key]])
        np.testing.assert_array_equal(df[key].to_numpy(), want)
    np.testing.assert_array_equal(df["feature_mean"].to_numpy(), [1.5, 1.5, np.nan, np.nan])
    np.testing.assert_array_equal(df["feature_sd"].to_numpy(), [0.25, 0.25, 2.0, 2.0])
    a = df.attrs
    assert a["result"] == "SensitivityResult" and a["method"] == method
    assert a["factors"][1] == {"name": "m_a:m_b", "lower": 0.1, "upper": 0.9, "index": [0, 1],
                               "nominal": 0.5}  # fmt: skip
    assert a["features"] == ["f1", "f2_hz"]
    assert (a["n_base"], a["n_evaluations"], a["seed"]) == (16, 64, 7)
    assert (a["model_name"], a["label"], a["conf_level"]) == ("fas7", "alpha", 0.9)
    back = SensitivityResult.from_pandas(df)
    assert back == r
    assert back.factors[1].index == (0, 1) and isinstance(back.factors[1].index[0], int)


def test_from_pandas_defaults_and_missing_attrs():
    df = _hand_result().to_pandas()
    for k in ("n_evaluations", "model_name", "label", "conf_level"):
        del df.attrs[k]
    back = SensitivityResult.from_pandas(df)
    assert (back.n_evaluations, back.model_name, back.label, back.conf_level) == (0, "", "", 0.95)
    del df.attrs["seed"], df.attrs["n_base"]
    with pytest.raises(BiodynError) as e:
        SensitivityResult.from_pandas(df)
    assert str(e.value) == (
        "SensitivityResult.from_pandas needs the attrs SensitivityResult.to_pandas writes "
        "(missing n_base, seed); keep them (DataFrame.to_pickle, or biodyn.results.to_csv / "
        "read_csv; plain CSV drops them)"
    )


def test_empty_result_to_pandas_and_back():
    r = SensitivityResult("morris", (), (), {}, 2, 0, 1, np.zeros(0), np.zeros(0))
    df = r.to_pandas()
    assert len(df) == 0 and list(df.columns)[2:6] == list(r.keys)
    back = SensitivityResult.from_pandas(df)
    assert back.features == () and back.feature_mean.size == 0 and back.feature_sd.size == 0


def test_to_xarray_values_and_attrs():
    pytest.importorskip("xarray")
    r = _hand_result()
    ds = r.to_xarray()
    for key in r.keys:
        np.testing.assert_array_equal(
            ds[key].values, np.array([r.indices["f1"][key], r.indices["f2_hz"][key]])
        )
        assert ds[key].dims == ("feature", "factor") and ds[key].attrs["units"] == "1"
    np.testing.assert_array_equal(ds["feature_sd"].values, [0.25, 2.0])
    np.testing.assert_array_equal(ds["factor_lower"].values, [8.0, 0.1])
    np.testing.assert_array_equal(ds["factor_upper"].values, [12.0, 0.9])
    np.testing.assert_array_equal(ds["factor_nominal"].values, [10.0, 0.5])
    assert list(ds["factor"].values) == ["k_a", "m_a:m_b"]
    assert list(ds["feature"].values) == ["f1", "f2_hz"]
    assert ds.attrs["method"] == "sobol" and ds.attrs["n_evaluations"] == 64
    assert ds.attrs["seed"] == 7 and ds.attrs["conf_level"] == 0.9 and ds.attrs["label"] == "alpha"
    m = _hand_result("morris").to_xarray()
    assert m["mu_star"].attrs["units"] == "units of the feature"


def test_feature_names_by_hand():
    assert feature_names(("ankle", "toe")) == (
        "T_ankle_peak_hz", "T_ankle_peak", "T_toe_peak_hz", "T_toe_peak", "am_peak_hz", "am_peak"
    )  # fmt: skip
    got = feature_names(("a",), (20.0, 12.5), True)
    assert got[4:] == ("T_a_at_20Hz", "am_at_20Hz", "T_a_at_12.5Hz", "am_at_12.5Hz", "eps_T",
                       "eps_AM")  # fmt: skip
    assert feature_names(("a",), (), (True, False))[-1] == "eps_T"
    assert feature_names(("a",), (), (False, True))[-2:] == ("am_peak", "eps_AM")
    assert len(feature_names(("a",), (), False)) == 4


def test_peaks_at_the_edges_and_on_several_axes():
    f = np.arange(10.0, 20.0)
    mag = np.zeros((2, 3, f.size)) + 1.0
    mag[0, 0, 0] = 5.0  # at the first point: not refined
    mag[0, 1, -1] = 4.0  # at the last point
    mag[1, 2] = np.exp(-((f - 13.25) ** 2) / 4.0)  # interior Gaussian: refinement exact
    fp, vp = sens._peaks(f, mag)
    assert fp.shape == (2, 3)
    assert (fp[0, 0], vp[0, 0]) == (10.0, 5.0)
    assert (fp[0, 1], vp[0, 1]) == (19.0, 4.0)
    np.testing.assert_allclose((fp[1, 2], vp[1, 2]), (13.25, 1.0), rtol=1e-12)
    # the first of a plateau: the parabola through (0, ln 1), (1, ln 2), (2, ln 2) peaks at 1.5
    # with ln v = ln 2 + (ln 2)^2 / 8 / ln 2, so v = 2^(9/8)
    flat = np.array([[1.0, 2.0, 2.0, 2.0, 1.0]])
    fp, vp = sens._peaks(np.arange(5.0) * 2.0, flat)  # a 2 Hz step
    np.testing.assert_allclose((fp[0], vp[0]), (3.0, 2.0**1.125), rtol=1e-14)
    # a zero modulus next to the peak is floored, not log(0)
    fp, vp = sens._peaks(np.arange(3.0), np.array([[0.0, 1.0, 0.0]]))
    assert fp[0] == 1.0 and np.isfinite(vp[0])


def test_model_features_equal_frequency_response_by_a_second_path():
    m = biodyn.models.fas7()
    base = m.parameters("alpha")
    fs = [f for f in sens.parse_factors(m, base, "k_a,c_h")]
    r = sensitivity(m, "alpha", factors="k_a,c_h", n=2, seed=1, at_hz=(20.0, 7.5),
                    num_resamples=3)  # fmt: skip
    assert r.features == feature_names(m.output_names, (20.0, 7.5))
    # rebuild the features of two parameter sets from biodyn.frequency_response
    x = np.array([[fs[0].lower, fs[1].upper], [fs[0].upper * 0.99, fs[1].lower * 1.01]])
    f_all = np.unique(np.concatenate([T_GRID_HZ, AM_GRID_HZ, [20.0, 7.5]]))
    ctx = sens.FeatureContext(
        m, base, tuple(fs), f_all, m.output_names, np.searchsorted(f_all, T_GRID_HZ),
        np.searchsorted(f_all, AM_GRID_HZ), np.searchsorted(f_all, [20.0, 7.5]), (20.0, 7.5),
    )  # fmt: skip
    got = sens.model_features(x, ctx)
    ik, ic = m.parameter_names.index("k_a"), m.parameter_names.index("c_h")
    for s in range(2):
        p = base.copy()
        p[ik], p[ic] = x[s]
        fr = biodyn.frequency_response(m, f_all, p)
        t, am = np.abs(np.asarray(fr.transmissibility)), np.abs(np.asarray(fr.apparent_mass))
        row = []
        for j in range(len(m.output_names)):
            mt = t[np.searchsorted(f_all, T_GRID_HZ), j]
            k = int(np.argmax(mt))
            row += [T_GRID_HZ[k], mt[k]]  # grid peak: the refinement moves it < 1 step
        ma = am[np.searchsorted(f_all, AM_GRID_HZ)]
        ka = int(np.argmax(ma))
        row += [AM_GRID_HZ[ka], ma[ka]]
        for fz in (20.0, 7.5):
            i = int(np.searchsorted(f_all, fz))
            row += [*t[i], am[i]]
        row = np.array(row)
        n_pk = 2 * len(m.output_names) + 2
        hz = np.arange(0, n_pk, 2)
        # peak frequencies within half a grid step of the grid maximum; the refined peak value
        # at least the grid maximum and within 5 % of it (1 Hz and 0.5 Hz steps)
        assert np.all(np.abs(got[s, hz] - row[hz]) <= np.r_[[0.5] * (n_pk // 2 - 1), 0.25])
        assert np.all(got[s, hz + 1] >= row[hz + 1] * (1 - 1e-12))
        assert np.all(got[s, hz + 1] <= row[hz + 1] * 1.05)
        np.testing.assert_allclose(got[s, n_pk:], row[n_pk:], rtol=1e-10)


def test_factor_values_set_their_parameter():
    m = biodyn.models.fas7()
    base = m.parameters("alpha")
    fs = sens.parse_factors(m, base, "k_a")
    ctx = sens.FeatureContext(m, base, tuple(fs), np.array([1.0]), (), *(np.zeros(0, int),) * 3, ())
    p = ctx.params(np.array([[3.0], [4.0]]))
    i = m.parameter_names.index("k_a")
    assert p.shape == (2, base.size)
    np.testing.assert_array_equal(p[:, i], [3.0, 4.0])
    np.testing.assert_array_equal(np.delete(p, i, axis=1), np.delete(np.tile(base, (2, 1)), i, 1))


def test_confidence_half_widths_scale_with_the_normal_quantile():
    from SALib.sample import sobol as sobol_sample

    x = sobol_sample.sample(PROBLEM, 256, calc_second_order=False, seed=4)
    y = x @ COEF + 0.3 * x[:, 0] * x[:, 2]
    a = sobol_indices(3, y, num_resamples=20, conf_level=0.95, seed=3)
    b = sobol_indices(3, y, num_resamples=20, conf_level=0.5, seed=3)
    ratio = norm.ppf(0.975) / norm.ppf(0.75)  # 1.95996 / 0.67449
    for key in ("S1_conf", "ST_conf"):
        assert np.all(a[key] > 0)
        np.testing.assert_allclose(a[key] / b[key], ratio, rtol=1e-12)
    for key in ("S1", "ST"):
        np.testing.assert_array_equal(a[key], b[key])
    with pytest.raises(BiodynError, match=r"^11 outputs are not N \(D \+ 2\) for D = 3$"):
        sobol_indices(3, np.arange(11.0))


def test_sample_sizes_mean_sd_and_chunking_against_salib():
    from SALib.sample import morris as morris_sample
    from SALib.sample import sobol as sobol_sample

    r = analyze_samples("sobol", FS, ["y"], linear, COEF, n=5, seed=2, num_resamples=5)
    assert (r.n_base, r.n_evaluations) == (8, 8 * 5)
    y = linear(sobol_sample.sample(PROBLEM, 8, calc_second_order=False, seed=2), COEF)[:, 0]
    np.testing.assert_allclose(r.feature_mean, [y.mean()], rtol=1e-13)
    np.testing.assert_allclose(r.feature_sd, [y.std(ddof=1)], rtol=1e-13)
    c = analyze_samples("sobol", FS, ["y"], linear, COEF, n=5, seed=2, num_resamples=5,
                        chunk_size=7)  # fmt: skip
    for key in r.keys:
        np.testing.assert_array_equal(c.indices["y"][key], r.indices["y"][key])
    m = analyze_samples("morris", FS, ["y", "y2"], two_features, COEF, n=3, seed=2,
                        num_resamples=5, num_levels=6)  # fmt: skip
    assert (m.n_base, m.n_evaluations) == (3, 3 * 4)
    x = morris_sample.sample(PROBLEM, 3, num_levels=6, seed=2)
    from SALib.analyze import morris as morris_analyze

    y2 = two_features(x, COEF)[:, 1]
    ref = morris_analyze.analyze(PROBLEM, x, y2, num_resamples=5, num_levels=6, seed=2)
    for key in m.keys:
        np.testing.assert_allclose(m.indices["y2"][key], ref[key], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(m.feature_sd[1], y2.std(ddof=1), rtol=1e-13)
    one = analyze_samples("sobol", FS[:1], ["y"], linear, COEF[:1], n=1, seed=0,
                          num_resamples=2)  # fmt: skip
    assert one.n_base == 1 and one.n_evaluations == 3 and one.feature_sd.shape == (1,)


def test_a_feature_without_variance_and_bad_features():
    const = lambda x, _c: np.ones((x.shape[0], 1))  # noqa: E731
    s = analyze_samples("sobol", FS, ["c"], const, None, n=4, seed=0, num_resamples=3)
    for key in s.keys:
        assert s.indices["c"][key].shape == (3,) and np.all(np.isnan(s.indices["c"][key]))
    mo = analyze_samples("morris", FS, ["c"], const, None, n=2, seed=0, num_resamples=3)
    for key in mo.keys:
        np.testing.assert_array_equal(mo.indices["c"][key], np.zeros(3))
    assert s.feature_sd[0] == 0.0 and s.feature_mean[0] == 1.0
    nan = lambda x, _c: np.where(x[:, :1] > 0.5, np.nan, 1.0)  # noqa: E731
    with pytest.raises(BiodynError, match=r"^feature bad is not finite for some parameter sets$"):
        analyze_samples("sobol", FS, ["bad"], nan, None, n=4)
    wide = lambda x, _c: np.ones((x.shape[0], 2))  # noqa: E731
    with pytest.raises(BiodynError, match=r"^features have shape \(20, 2\); expected \(20, 1\)$"):
        analyze_samples("sobol", FS, ["y"], wide, None, n=4)


@pytest.mark.parametrize(
    ("kw", "msg"),
    [
        ({"method": "fast", "n": 4}, "unknown method 'fast'; use sobol or morris"),
        ({"method": "sobol", "n": 0}, "--n must be a positive integer; got 0"),
        ({"method": "sobol", "n": 2.0}, "--n must be a positive integer; got 2.0"),
        ({"method": "morris", "n": 1}, "Morris needs at least 2 trajectories (--n 2)"),
    ],
)
def test_analyze_samples_refuses_with_its_message(kw, msg):
    with pytest.raises(BiodynError) as e:
        rest = {k: v for k, v in kw.items() if k != "method"}
        analyze_samples(kw["method"], FS, ["y"], linear, COEF, **rest)
    assert str(e.value) == msg


def test_morris_with_two_trajectories_and_numpy_integers_run():
    r = analyze_samples("morris", FS, ["y"], linear, COEF, n=np.int64(2), seed=0, num_resamples=2)
    np.testing.assert_allclose(r.indices["y"]["mu_star"], np.abs(COEF) * (HI - LO), rtol=1e-12)


def test_time_limit_is_checked_between_chunks_only():
    with time_limit(0.0):  # past at once: one chunk is the whole run, nothing is checked
        analyze_samples("sobol", FS, ["y"], linear, COEF, n=4, chunk_size=100, num_resamples=2)
        with pytest.raises(ResourceError, match=r"1 of 4 chunks done; nothing written"):
            analyze_samples("sobol", FS, ["y"], linear, COEF, n=4, chunk_size=5, num_resamples=2)


def test_memory_budget_from_the_environment(monkeypatch):
    monkeypatch.delenv("BIODYN_MEMORY_GB", raising=False)
    monkeypatch.setenv("BIODYN_MEMORY_BUDGET", "3GiB")
    assert sens.memory_budget_bytes() == 3 * 2**30
    monkeypatch.setenv("BIODYN_MEMORY_GB", "0.5")
    assert sens.memory_budget_bytes() == 2**29
    monkeypatch.setenv("BIODYN_MEMORY_GB", "8")  # the lower of the two
    assert sens.memory_budget_bytes() == 3 * 2**30
    monkeypatch.setenv("BIODYN_MEMORY_GB", "lots")
    with pytest.raises(BiodynError) as e:
        sens.memory_budget_bytes()
    assert str(e.value) == "BIODYN_MEMORY_GB must be a number; got 'lots'"


def test_next_power_of_two():
    assert [sens._next_pow2(n) for n in (1, 2, 3, 4, 5, 1000, 1024, 1025)] == [
        1, 2, 4, 4, 8, 1024, 1024, 2048]  # fmt: skip


def test_sample_budget_by_hand(monkeypatch):
    how = sens._Analysis("sobol", 0, 2, 0.95, 4)
    # N = 5 -> 8, 8 (3 + 2) = 40 evaluations, 40 (3 x 3 + 2 features) x 8 bytes = 3520
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: 3520)
    x, n_base = sens._sample(how, PROBLEM, 5, 2)
    assert x.shape == (40, 3) and n_base == 8
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: 3519)
    with pytest.raises(BiodynError) as e:
        sens._sample(how, PROBLEM, 5, 2)
    assert str(e.value) == (
        "--n 5 means 40 evaluations and about 0.0 GiB for the sample and features, above the "
        "budget of 0.0 GiB; lower --n"
    )
    morris = sens._Analysis("morris", 0, 2, 0.95, 4)
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: 5 * 4 * 11 * 8)  # 5 (3 + 1)
    x, n_base = sens._sample(morris, PROBLEM, 5, 2)
    assert x.shape == (20, 3) and n_base == 5


def test_study_budget_by_hand(monkeypatch):
    m = biodyn.models.fas7()
    width = 2 * len(m.output_names) + 1 + m.n_dof + 1
    # sobol, n = 5 -> 8, d = 3: 40 evaluations; 6 features, 7 resamples, chunk 16, 9 frequencies
    need = 8 * 40 * (3 + 6) * 3 + 16 * 7 * 8 + 16 * 16 * 9 * width
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need)
    sens._check_budget(m, "sobol", 5, 3, 6, 7, 16, 9)
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need - 1)
    with pytest.raises(BiodynError) as e:
        sens._check_budget(m, "sobol", 5, 3, 6, 7, 16, 9)
    assert str(e.value) == (
        "--n 5 means 40 evaluations and about 0.0 GiB (the sample, features, bootstrap and one "
        "chunk of 16 responses), above the budget of 0.0 GiB; lower --n (or --resamples), or "
        "raise --memory-budget"
    )
    # morris, n = 5: 20 evaluations, a chunk larger than the study holds all 20
    need = 8 * 20 * (3 + 6) * 3 + 16 * 7 * 5 + 16 * 20 * 9 * width
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need)
    sens._check_budget(m, "morris", 5, 3, 6, 7, 100, 9)
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need - 1)
    with pytest.raises(BiodynError, match="chunk of 20 responses"):
        sens._check_budget(m, "morris", 5, 3, 6, 7, 100, 9)
    # sobol, n = 8 exactly a power of two: 8, not 16
    need = 8 * 40 * (3 + 6) * 3 + 16 * 7 * 8 + 16 * 40 * 9 * width
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need)
    sens._check_budget(m, "sobol", 8, 3, 6, 7, 10**6, 9)
    assert math.isfinite(need)


def test_sensitivity_arguments(tmp_path):
    m = biodyn.models.fas7()
    kw = dict(factors="k_a", n=2, num_resamples=2)
    r = sensitivity(m, **kw)
    assert r.label == m.default_set and r.model_name == "fas7" and r.method == "sobol"
    f = r.factors[0]
    nominal = m.parameters()[m.parameter_names.index("k_a")]
    np.testing.assert_allclose((f.lower, f.upper), (0.8 * nominal, 1.2 * nominal), rtol=1e-15)
    assert sensitivity(m, "beta", **kw).label == "beta"
    assert sensitivity(m, m.parameters("beta"), label="mine", **kw).label == "mine"
    assert sensitivity(m, "alpha", spread=0.1, **kw).factors[0].upper == pytest.approx(
        1.1 * m.parameters("alpha")[m.parameter_names.index("k_a")], rel=1e-15
    )
    assert r.seed == 0 and r.conf_level == 0.95 and r.n_base == 2
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(BiodynError) as e:
            sensitivity(m, at_hz=(bad,), **kw)
        assert str(e.value) == f"--at frequencies must be >= 0 Hz; got {bad!r}"
    assert "T_ankle_at_0Hz" in sensitivity(m, at_hz=(0,), **kw).features
    out = tmp_path / "am_only.csv"
    out.write_text("frequency_hz,quantity,magnitude,phase_rad\n200,apparent_mass,1,0\n")
    with pytest.raises(BiodynError) as e:
        sensitivity(m, data=out, **kw)
    assert str(e.value).endswith(
        ": no transmissibility (10-100 Hz) nor apparent-mass (2-20 Hz) points to compute fit "
        "errors from"
    )
