"""Guards of biodyn.uncertainty.exposure_mc that the behaviour tests leave open: the fit
JSON's edge cases (defaults of ``determined``/``at_bound``, null standard errors, NaN
correlations), the one-parameter draws against the closed form ``log10 p + scale se z``, the
argument checks, and the exposure's per-draw aggregation against the same draws summed here
(A(8) ``a_w sqrt(T/8)``, the day's VDV ``vdv (T/t)^(1/4)``, the Directive's values).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import biodyn
from biodyn.errors import BiodynError
from biodyn.io.acceleration import AccelerationRecord
from biodyn.uncertainty.exposure_mc import FitCovariance, exposure_uncertainty, fit_draws
from biodyn.uncertainty.mc_draws import draw_parameters
from biodyn.vibration.directive import WHOLE_BODY
from biodyn.vibration.exposure import synthetic_plate_record
from biodyn.vibration.exposure_stream import vdv_draws
from biodyn.vibration.layer_design import weighted_rms_spectral


@pytest.fixture(scope="module")
def fas7():
    return biodyn.models.fas7()


@pytest.fixture(scope="module")
def record():
    return synthetic_plate_record(duration_s=2.0, seed=3)


def _fit(model, free, se, corr, **unc_extra):
    values = dict(zip(model.parameter_names, map(float, model._as_params("beta")), strict=True))
    unc = {n: {"se_log10": s, **unc_extra.get(n, {})} for n, s in zip(free, se, strict=True)}
    return {"model": "fas7", "parameters": values, "uncertainty": unc,
            "correlation": {"names": list(free), "matrix": np.asarray(corr).tolist()}}  # fmt: skip


# ------------------------------------------------------------------------ FitCovariance
def test_defaults_null_se_and_nan_correlations(fas7):
    """No ``determined``/``at_bound`` key: drawn; a null se: held; a NaN correlation with a
    held parameter does not hold the drawn one, a NaN between two drawn ones holds both."""
    nan = float("nan")
    corr = [[1.0, 0.5, nan, 0.0, 0.0], [0.5, 1.0, 0.0, 0.0, 0.0], [nan, 0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0, nan], [0.0, 0.0, 0.0, nan, 1.0]]  # fmt: skip
    d = _fit(fas7, ["k_c", "k_d", "c_a", "c_c", "k_a"], [0.1, 0.2, None, 0.3, 0.4], corr)
    fc = FitCovariance.of(d)
    assert fc.names == ("k_c", "k_d") and fc.held == ("c_a", "c_c", "k_a")
    # correlation x se x se of the drawn block: 0.1^2, 0.5 x 0.1 x 0.2, 0.2^2
    np.testing.assert_allclose(fc.cov_log10, [[0.01, 0.01], [0.01, 0.04]], rtol=1e-14)
    assert fc.model_name == "fas7" and fc.source == ""
    assert all(type(v) is float for v in fc.values.values())
    assert FitCovariance.of(fc) is fc
    del d["model"]
    assert FitCovariance.of(d).model_name == ""


def test_determined_false_and_at_bound_true_are_held(fas7):
    d = _fit(fas7, ["k_c", "k_d", "c_a"], [0.1, 0.2, 0.3], np.eye(3),
             k_c={"determined": False}, k_d={"at_bound": True},
             c_a={"determined": True, "at_bound": False})  # fmt: skip
    fc = FitCovariance.of(d)
    assert fc.names == ("c_a",) and fc.held == ("k_c", "k_d")
    np.testing.assert_allclose(fc.cov_log10, [[0.09]], rtol=1e-15)


def test_fit_errors_name_the_problem(fas7, tmp_path):
    d = _fit(fas7, ["k_c", "k_d"], [0.1, 0.2], np.eye(3))
    with pytest.raises(BiodynError, match=r"^fit : correlation matrix is not 2 x 2$"):
        FitCovariance.of(d)
    d = _fit(fas7, ["k_c"], [None], np.eye(1))
    with pytest.raises(BiodynError, match=r"^fit : no parameter is determined by the data with "
                       r"a finite standard error; nothing to draw from it$"):  # fmt: skip
        FitCovariance.of(d)
    with pytest.raises(BiodynError, match=r"^fit list: expected the output of `biodyn fit "
                       r"--json` \(keys parameters, uncertainty, correlation\)$"):  # fmt: skip
        FitCovariance.of([1])
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(BiodynError, match=rf"^fit file {bad}: cannot read the JSON of biodyn fit"):
        FitCovariance.of(bad)
    bad.write_text('{"parameters": {}}')
    with pytest.raises(BiodynError, match=rf"^fit {bad}: expected the output"):
        FitCovariance.of(str(bad))


def test_from_a_result_with_to_dict_and_a_path(fas7, tmp_path):
    d = _fit(fas7, ["k_c", "k_d"], [0.1, 0.2], np.eye(2))

    class Result:
        def to_dict(self):
            return d

    assert FitCovariance.of(Result()).names == ("k_c", "k_d")
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(d))
    fc = FitCovariance.of(path)
    assert fc.source == str(path) and fc.names == ("k_c", "k_d")
    np.testing.assert_allclose(fc.cov_log10, np.diag([0.01, 0.04]), rtol=1e-15)


def test_nominal_is_the_fit_over_the_default_set(fas7):
    d = _fit(fas7, ["k_c"], [0.1], np.eye(1))
    d["parameters"] = {"k_c": 123.0, "c_a": 4.5}
    p = FitCovariance.of(d).nominal(fas7)
    ref = np.array(fas7.parameters(fas7.default_set), dtype=float)
    ref[fas7.parameter_names.index("k_c")] = 123.0
    ref[fas7.parameter_names.index("c_a")] = 4.5
    np.testing.assert_array_equal(p, ref)
    d["parameters"]["k_x"] = 1.0
    d["parameters"]["k_y"] = 1.0
    with pytest.raises(BiodynError, match=r"^fit fas7: k_x, k_y are not parameters of model "
                       r"fas7 \(the fit is of fas7\)$"):  # fmt: skip
        FitCovariance.of(d).nominal(fas7)
    del d["model"]
    with pytest.raises(BiodynError, match=r"\(the fit is of another model\)$"):
        FitCovariance.of(d).nominal(fas7)


# ---------------------------------------------------------------------------- fit_draws
@pytest.mark.parametrize("scale", [1.0, 2.5, 0.0])
def test_one_parameter_draws_are_the_closed_form(fas7, scale):
    """One drawn parameter: log10(draw / p) = +-scale se z, z the generator's normals."""
    d = _fit(fas7, ["k_c"], [0.07], np.eye(1))
    draws = fit_draws(fas7, d, 50, seed=8, scale=scale)
    i = fas7.parameter_names.index("k_c")
    p = d["parameters"]["k_c"]
    z = np.random.default_rng(8).standard_normal((50, 1))[:, 0]
    np.testing.assert_allclose(np.abs(np.log10(draws[:, i] / p)), scale * 0.07 * np.abs(z),
                               rtol=1e-12, atol=1e-15)  # fmt: skip
    others = np.delete(draws, i, axis=1)
    assert np.all(others == np.delete(FitCovariance.of(d).nominal(fas7), i))


def test_perfectly_correlated_pair_moves_together(fas7):
    """Correlation 1 (a singular covariance, eigenvalue 0 to rounding, may be -1e-18): the
    draws stay finite and log10 of the second is exactly twice the first's deviation."""
    d = _fit(fas7, ["k_c", "k_d"], [0.05, 0.1], [[1.0, 1.0], [1.0, 1.0]])
    draws = fit_draws(fas7, d, 200, seed=1)
    names = fas7.parameter_names
    a = np.log10(draws[:, names.index("k_c")] / d["parameters"]["k_c"])
    b = np.log10(draws[:, names.index("k_d")] / d["parameters"]["k_d"])
    assert np.all(np.isfinite(draws))
    np.testing.assert_allclose(b, 2.0 * a, atol=1e-12)
    assert np.std(a) == pytest.approx(0.05, rel=0.2)  # 200 draws: SD of the SD 5 %


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"n": 1}, r"^n must be an integer >= 2; got 1$"),
        ({"n": 2.5}, r"^n must be an integer >= 2; got 2.5$"),
        ({"n": 3, "scale": -0.1}, r"^scale must be a finite number >= 0; got -0.1$"),
        ({"n": 3, "scale": float("inf")}, r"^scale must be a finite number >= 0; got inf$"),
        ({"n": 3, "scale": float("nan")}, r"^scale must be a finite number >= 0; got nan$"),
    ],
)
def test_fit_draws_checks(fas7, kw, message):
    d = _fit(fas7, ["k_c"], [0.1], np.eye(1))
    with pytest.raises(BiodynError, match=message):
        fit_draws(fas7, d, seed=0, **kw)


def test_two_draws_is_enough(fas7):
    d = _fit(fas7, ["k_c"], [0.1], np.eye(1))
    assert fit_draws(fas7, d, 2, seed=0).shape == (2, len(fas7.parameter_names))


# ------------------------------------------------------------------ exposure_uncertainty
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_duration_must_be_positive_hours(fas7, record, bad):
    with pytest.raises(BiodynError, match=r"^duration_h must be a positive number of hours"):
        exposure_uncertainty(fas7, record, "alpha", n=2, duration_h=bad)


def _by_hand(model, record, draws, duration_h, weighting="Wk"):
    aw = weighted_rms_spectral(model, record, draws, weighting)
    vd = vdv_draws(model, [record.acceleration_ms2], record.fs_hz, draws, weighting=weighting)
    return aw * np.sqrt(duration_h / 8.0), vd * (duration_h * 3600.0 / record.duration_s) ** 0.25


def _band(v):
    return dict(zip(("p05", "median", "p95"), np.percentile(v, [5, 50, 95]), strict=True))


def test_more_than_200_draws_and_the_bands_and_probabilities(fas7, record):
    """201 draws (two batches of the spectral route) against the same draws summed here; the
    record is scaled so that both A(8) and the VDV straddle the action values (each of them
    alone decides some draws)."""
    n, T = 201, 6.0
    draws = draw_parameters(fas7, "alpha", n, 0.3, 4)
    a8, vd = _by_hand(fas7, record, draws, T)
    j = fas7.output_names.index("toes")
    g = WHOLE_BODY["a8_action"] / np.median(a8[:, j])  # nominal A(8) at the action value
    rec = AccelerationRecord.from_array(record.acceleration_ms2 * g, record.fs_hz)
    a8, vd = a8 * g, vd * g
    u = exposure_uncertainty(fas7, rec, "alpha", n=n, sd=0.3, seed=4, duration_h=T)
    assert {k: u[k] for k in ("n", "sd", "seed", "duration_h", "weighting", "draws")} == {
        "n": 201, "sd": 0.3, "seed": 4, "duration_h": T, "weighting": "Wk",
        "draws": "relative normal"}  # fmt: skip
    assert "from_fit" not in u and list(u["locations"]) == list(fas7.output_names)
    for k, name in enumerate(fas7.output_names):
        loc = u["locations"][name]
        for key, v in (("a8_ms2", a8[:, k]), ("vdv_exposure_ms175", vd[:, k])):
            assert loc[key] == pytest.approx(_band(v), rel=1e-9)
        act = (a8[:, k] > WHOLE_BODY["a8_action"]) | (vd[:, k] > WHOLE_BODY["vdv_action"])
        lim = (a8[:, k] > WHOLE_BODY["a8_limit"]) | (vd[:, k] > WHOLE_BODY["vdv_limit"])
        assert loc["p_exceeds_action"] == pytest.approx(act.mean(), abs=1e-12)
        assert loc["p_exceeds_limit"] == pytest.approx(lim.mean(), abs=1e-12)
    a_only = a8[:, j] > WHOLE_BODY["a8_action"]
    act = a_only | (vd[:, j] > WHOLE_BODY["vdv_action"])
    assert 0.2 < a_only.mean() < 0.8 and act.mean() > a_only.mean()  # the VDV adds draws


def test_without_vdv_probabilities_use_a8_alone_and_another_weighting(fas7, record):
    draws = draw_parameters(fas7, "beta", 5, 0.2, 7)
    aw = weighted_rms_spectral(fas7, record, draws, "Wb")
    g = 1.2 / np.median(aw)  # draws either side of the limit value at 8 h
    rec = AccelerationRecord.from_array(record.acceleration_ms2 * g, record.fs_hz)
    u = exposure_uncertainty(fas7, rec, "beta", n=5, sd=0.2, seed=7, weighting="Wb", vdv=False)
    assert u["weighting"] == "Wb" and u["duration_h"] == 8.0
    for k, name in enumerate(fas7.output_names):
        loc = u["locations"][name]
        assert set(loc) == {"a8_ms2", "p_exceeds_action", "p_exceeds_limit"}
        assert loc["a8_ms2"] == pytest.approx(_band(aw[:, k] * g), rel=1e-9)
        assert loc["p_exceeds_action"] == np.mean(aw[:, k] * g > WHOLE_BODY["a8_action"])
        assert loc["p_exceeds_limit"] == np.mean(aw[:, k] * g > WHOLE_BODY["a8_limit"])


def test_from_a_fit_dictionary_names_no_file(fas7, record):
    d = _fit(fas7, ["k_c", "k_d"], [0.05, None], np.eye(2))
    u = exposure_uncertainty(fas7, record, "alpha", n=3, sd=0.9, seed=2, fit=d, vdv=False)
    assert u["draws"] == "fit covariance" and u["sd"] is None
    assert u["from_fit"] == {"drawn": ["k_c"], "held": ["k_d"]}
    aw = weighted_rms_spectral(fas7, record, fit_draws(fas7, d, 3, seed=2), "Wk")
    for k, name in enumerate(fas7.output_names):
        assert u["locations"][name]["a8_ms2"] == pytest.approx(_band(aw[:, k]), rel=1e-9)
