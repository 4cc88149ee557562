"""Guard tests of ``sensitivity(..., data=...)``: the fit errors (eqs 1, 2) as features.

Each draw's ``eps_T`` and ``eps_AM`` are recomputed by hand from ``biodyn.frequency_response`` at
the measured frequencies and the file's complex values (eqs 1, 2 written out: the root mean square
of the complex residuals over the measured points inside 10-100 Hz and 2-20 Hz), and compared with
the features the study computed, with its feature means and SDs, and with the fit objective's
``ObjectiveData.eps`` on the same responses. The curve files use a subset of the locations in an
order other than the model's, frequencies off the feature grids, and points outside the bands, so
that a wrong frequency index, location index or band shows as a wrong number.
"""

from __future__ import annotations

import numpy as np
import pytest

import biodyn
from biodyn.fitting.objective import ObjectiveData
from biodyn.io.curves import read_curves
from biodyn.uncertainty import sensitivity as sens
from biodyn.uncertainty.sensitivity import feature_names, sensitivity

# (frequency Hz, quantity, magnitude, phase rad): ankle before midfoot (not model order), T points
# off the 1 Hz grid and outside 10-100 Hz, AM points off the 0.5 Hz grid and outside 2-20 Hz
T_ROWS = [
    (12.3, "ankle", 0.9, -0.2),
    (47.7, "ankle", 0.4, -1.1),
    (5.0, "ankle", 1.0, 0.0),  # below the T band: not used
    (15.0, "midfoot", 1.2, -0.3),
    (33.3, "midfoot", 0.7, -0.9),
    (88.8, "midfoot", 0.3, -2.0),
    (150.0, "midfoot", 0.1, -2.5),  # above the T band: not used
]
AM_ROWS = [
    (2.2, "apparent_mass", 70.0, -0.05),
    (7.3, "apparent_mass", 60.0, -0.4),
    (13.1, "apparent_mass", 20.0, -1.2),
    (1.0, "apparent_mass", 75.0, 0.0),  # below the AM band: not used
    (30.0, "apparent_mass", 5.0, -2.0),  # above the AM band: not used
]
T_BAND, AM_BAND = (10.0, 100.0), (2.0, 20.0)


def _write(path, rows):
    lines = ["frequency_hz,quantity,magnitude,phase_rad"]
    lines += [f"{f},{q},{mag},{ph}" for f, q, mag, ph in sorted(rows, key=lambda r: (r[1], r[0]))]
    path.write_text("\n".join(lines) + "\n")
    return path


def _by_hand(m, p, rows):
    """(eps_T, eps_AM) of one parameter set ``p``, eqs 1 and 2 written out; None: no points."""
    sq_t, sq_am = [], []
    for f, q, mag, ph in rows:
        fr = biodyn.frequency_response(m, [f], p)
        meas = mag * np.exp(1j * ph)
        if q == "apparent_mass":
            if AM_BAND[0] <= f <= AM_BAND[1]:
                sq_am.append(abs(complex(np.asarray(fr.apparent_mass)[0]) - meas) ** 2)
        elif T_BAND[0] <= f <= T_BAND[1]:
            j = m.output_names.index(q)
            sq_t.append(abs(complex(np.asarray(fr.transmissibility)[0, j]) - meas) ** 2)
    e_t = float(np.sqrt(np.mean(sq_t))) if sq_t else None
    e_am = float(np.sqrt(np.mean(sq_am))) if sq_am else None
    return e_t, e_am


def _run_recorded(monkeypatch, m, **kw):
    """Run ``sensitivity`` and record every chunk's factor values and features."""
    seen = []

    def recording(x, ctx):
        y = sens.model_features(x, ctx)
        seen.append((np.array(x), y, ctx))
        return y

    monkeypatch.setattr(sens, "analyze_samples", _wrap(sens.analyze_samples, recording))
    r = sensitivity(m, **kw)
    x = np.concatenate([s[0] for s in seen])
    y = np.concatenate([s[1] for s in seen])
    return r, x, y, seen[0][2]


def _wrap(real, recording):
    def analyze(method, fs, names, _fn, ctx, **kw):
        return real(method, fs, names, recording, ctx, **kw)

    return analyze


def _params(m, base, factor_names, x):
    p = np.tile(base, (x.shape[0], 1))
    for j, name in enumerate(factor_names):
        p[:, m.parameter_names.index(name)] = x[:, j]
    return p


@pytest.mark.parametrize("as_object", [False, True])
def test_fit_errors_of_each_draw_by_hand(tmp_path, monkeypatch, as_object):
    m = biodyn.models.fas7()
    path = _write(tmp_path / "curves.csv", T_ROWS + AM_ROWS)
    data = read_curves(path, m.output_names) if as_object else path
    r, x, y, ctx = _run_recorded(monkeypatch, m, params="beta", factors="k_a,c_h", n=2,
                                 seed=3, data=data, num_resamples=3, chunk_size=5)  # fmt: skip
    assert r.features == feature_names(m.output_names, (), True)
    assert r.features[-2:] == ("eps_T", "eps_AM")
    assert x.shape == (r.n_evaluations, 2) and y.shape == (r.n_evaluations, len(r.features))
    # the measured frequencies are evaluated: every in-band one is in the context's grid
    used = [f for f, q, *_ in T_ROWS if T_BAND[0] <= f <= T_BAND[1]]
    used += [f for f, q, *_ in AM_ROWS if AM_BAND[0] <= f <= AM_BAND[1]]
    assert set(used) <= set(ctx.frequency_hz.tolist())
    np.testing.assert_array_equal(ctx.frequency_hz[ctx.data_idx], np.unique(used))
    assert ctx.data.locations == ("midfoot", "ankle")  # model order
    assert [m.output_names[i] for i in ctx.data_loc] == ["midfoot", "ankle"]
    p = _params(m, m.parameters("beta"), ("k_a", "c_h"), x)
    want = np.array([_by_hand(m, p[s], T_ROWS + AM_ROWS) for s in range(p.shape[0])], dtype=float)
    # the same sums of a few squares by two orders of evaluation: agreement to rounding
    np.testing.assert_allclose(y[:, -2:], want, rtol=1e-10)
    np.testing.assert_allclose(r.feature_mean[-2:], want.mean(axis=0), rtol=1e-10)
    np.testing.assert_allclose(r.feature_sd[-2:], want.std(axis=0, ddof=1), rtol=1e-9)
    assert np.all(r.feature_sd[-2:] > 0)  # the draws move the errors: the indices mean something
    # and the fit objective's own eqs 1, 2 on the same responses (a second path)
    od = ObjectiveData.from_curves(read_curves(path, m.output_names), m.output_names)
    fr = biodyn.frequency_response(m, od.frequency_hz, p)
    e_am, e_t = od.eps(np.asarray(fr.transmissibility)[..., [1, 4]], np.asarray(fr.apparent_mass))
    np.testing.assert_allclose(y[:, -2], e_t, rtol=1e-10)
    np.testing.assert_allclose(y[:, -1], e_am, rtol=1e-10)


def test_transmissibility_only_and_apparent_mass_only(tmp_path, monkeypatch):
    m = biodyn.models.fas7()
    kw = dict(params="alpha", factors="k_a", n=2, seed=1, num_resamples=2)
    rows_t = [*T_ROWS, AM_ROWS[-1]]  # the one AM point is out of band: no eps_AM
    r, x, y, _ = _run_recorded(monkeypatch, m, data=_write(tmp_path / "t.csv", rows_t), **kw)
    assert r.features == feature_names(m.output_names, (), (True, False))
    assert r.features[-1] == "eps_T" and "eps_AM" not in r.features
    p = _params(m, m.parameters("alpha"), ("k_a",), x)
    want = [_by_hand(m, p[s], rows_t)[0] for s in range(p.shape[0])]
    np.testing.assert_allclose(y[:, -1], want, rtol=1e-10)
    monkeypatch.undo()
    rows_am = [*AM_ROWS, T_ROWS[2]]  # the one T point is out of band: no eps_T
    r, x, y, ctx = _run_recorded(monkeypatch, m, data=_write(tmp_path / "am.csv", rows_am), **kw)
    assert r.features == feature_names(m.output_names, (), (False, True))
    assert r.features[-1] == "eps_AM" and "eps_T" not in r.features
    assert ctx.data.locations == () and ctx.data_loc.size == 0
    p = _params(m, m.parameters("alpha"), ("k_a",), x)
    want = [_by_hand(m, p[s], rows_am)[1] for s in range(p.shape[0])]
    np.testing.assert_allclose(y[:, -1], want, rtol=1e-10)
    np.testing.assert_allclose(r.feature_mean[-1], np.mean(want), rtol=1e-10)


def test_a_quantity_that_is_not_a_location_is_refused(tmp_path):
    m = biodyn.models.fas7()
    path = _write(tmp_path / "bad.csv", [*T_ROWS, (20.0, "knee", 1.0, 0.0)])
    with pytest.raises(biodyn.errors.BiodynError) as e:
        sensitivity(m, factors="k_a", n=2, num_resamples=2, data=path)
    assert "knee" in str(e.value)


def test_one_point_of_each_quantity_is_enough(tmp_path, monkeypatch):
    # one T point and one AM point: eqs 1, 2 reduce to the modulus of one residual
    m = biodyn.models.fas7()
    rows = [T_ROWS[0], AM_ROWS[1]]
    r, x, y, _ = _run_recorded(monkeypatch, m, params="alpha", factors="k_a", n=2, seed=2,
                               data=_write(tmp_path / "one.csv", rows), num_resamples=2)  # fmt: skip
    assert r.features[-2:] == ("eps_T", "eps_AM")
    p = _params(m, m.parameters("alpha"), ("k_a",), x)
    want = np.array([_by_hand(m, p[s], rows) for s in range(p.shape[0])], dtype=float)
    np.testing.assert_allclose(y[:, -2:], want, rtol=1e-10)


def test_study_arguments_reach_the_analysis(tmp_path, monkeypatch, capfd):
    from concurrent.futures import ThreadPoolExecutor

    from SALib.analyze import morris as morris_analyze

    class Counting(ThreadPoolExecutor):
        calls = 0

        def submit(self, *a, **k):
            Counting.calls += 1
            return super().submit(*a, **k)

    m = biodyn.models.fas7()
    path = _write(tmp_path / "curves.csv", T_ROWS + AM_ROWS)
    with Counting(max_workers=1) as ex:
        r, x, y, _ = _run_recorded(monkeypatch, m, params="alpha", method="morris",
                                   factors="k_a,c_h", n=3, seed=7, data=path, num_resamples=5,
                                   conf_level=0.8, chunk_size=4, executor=ex)  # fmt: skip
    n_eval = 3 * (2 + 1)
    assert r.n_evaluations == n_eval and r.seed == 7 and r.conf_level == 0.8
    assert Counting.calls == -(-n_eval // 4)  # one task per chunk of 4, on the executor given
    assert capfd.readouterr().err == ""  # no progress bar unless asked
    # SALib's Morris analysis called directly on the same sample and features
    problem = {"num_vars": 2, "names": [f.name for f in r.factors],
               "bounds": [[f.lower, f.upper] for f in r.factors]}  # fmt: skip
    for k, name in enumerate(r.features):
        if np.ptp(y[:, k]) == 0.0:
            continue
        si = morris_analyze.analyze(problem, x, y[:, k], num_resamples=5, conf_level=0.8,
                                    num_levels=4, seed=7)  # fmt: skip
        for key in ("mu_star", "mu_star_conf", "sigma", "mu"):
            np.testing.assert_allclose(r.indices[name][key], si[key], rtol=1e-12, err_msg=name)
    # the defaults: 100 resamples of the bootstrap, no bar
    monkeypatch.undo()
    r, x, y, _ = _run_recorded(monkeypatch, m, method="morris", factors="k_a,c_h", n=2, seed=1)
    assert capfd.readouterr().err == ""
    problem = {"num_vars": 2, "names": [f.name for f in r.factors],
               "bounds": [[f.lower, f.upper] for f in r.factors]}  # fmt: skip
    for k in range(4):  # the peaks of the first two locations: conf > 0, moved by the resamples
        si = morris_analyze.analyze(problem, x, y[:, k], num_resamples=100, conf_level=0.95,
                                    num_levels=4, seed=1)  # fmt: skip
        assert np.all(si["mu_star_conf"] > 0)
        np.testing.assert_allclose(r.indices[r.features[k]]["mu_star_conf"], si["mu_star_conf"],
                                   rtol=1e-12)  # fmt: skip


def test_default_sobol_base_size_is_1024():
    m = biodyn.models.fas7()
    r = sensitivity(m, factors="k_a", num_resamples=2)
    assert r.n_base == 1024 and r.n_evaluations == 1024 * (1 + 2)


def test_study_budget_counts_the_sobol_base_rounded_up(tmp_path, monkeypatch):
    # sobol n = 5 -> 8 base points, d = 1: 24 evaluations; the estimate of _check_budget's
    # docstring worked out by hand, with the features of a study without data or at_hz
    m = biodyn.models.fas7()
    n_feat = len(feature_names(m.output_names))
    n_f = np.unique(np.concatenate([sens.T_GRID_HZ, sens.AM_GRID_HZ])).size
    width = 2 * len(m.output_names) + 1 + m.n_dof + 1
    need = 8 * 24 * (1 + n_feat) * 3 + 16 * 2 * 8 + 16 * 24 * n_f * width
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need - 1)
    with pytest.raises(biodyn.errors.BiodynError, match="means 24 evaluations"):
        sensitivity(m, factors="k_a", n=5, num_resamples=2)
    monkeypatch.setattr(sens, "memory_budget_bytes", lambda: need)
    assert sensitivity(m, factors="k_a", n=5, num_resamples=2).n_evaluations == 24
