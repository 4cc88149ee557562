"""Figures say what they show: titled with their set or record, readable units (issue 10 E)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import biodyn
from biodyn.exposure import exposure, synthetic_plate_record

M = biodyn.models.fas7()


def test_response_power_and_exposure_figures_name_their_set():
    f = np.arange(2.0, 60.0, 4.0)
    fig = biodyn.frequency_response(M, f, "beta").plot(label="beta")
    assert fig._suptitle.get_text() == "fas7 beta"
    pw = biodyn.absorbed_power(M, f, M.parameters("beta"))
    assert "fas7 beta" in pw.plot().axes[0].get_title()
    ex = exposure(M, synthetic_plate_record(duration_s=2.0), "alpha")
    title = ex.plot().axes[0].get_title()
    assert "fas7 alpha" in title and "SYNTHETIC" in title
    plt.close("all")


def test_model_sketch_labels_the_vectors_masses():
    # m_b and m_c are parameters: the sketch of a vector labels its masses, not the default's
    from biodyn.plots.fas import plot_model

    p = M.parameter_vector({"m_b": 20.0, "m_c": 4.5}, base=M.parameters("beta"))
    texts = {t.get_text() for t in plot_model(M, p).axes[0].texts}
    assert {"m_b 20.0 kg", "m_c 4.5 kg"} <= texts
    texts = {t.get_text() for t in plot_model(M).axes[0].texts}
    assert {"m_b 7.7 kg", "m_c 26.4 kg"} <= texts  # the default set (beta and alpha: 7.703)
    plt.close("all")


def test_motive_force_profiles_in_body_weights_over_the_gait_cycle():
    from biodyn.data import walking_grf_path
    from biodyn.plots.walk import plot_force_profiles_gait

    analysis = biodyn.fit_motive_forces(walking_grf_path(), max_strides=2, whole_record=False)
    fit = analysis.stride_fits[0]
    fig = plot_force_profiles_gait(fit, record="walking_vertical_grf.csv")
    ax = fig.axes[0]
    assert "%" in fig.axes[-1].get_xlabel() and "body weights" in ax.get_ylabel()
    assert "walking_vertical_grf.csv" in fig._suptitle.get_text()
    # the curve is the fitted force over the body weight against 100 tau / T
    tau, forces = fit.force_profiles(481)
    x, y = ax.lines[0].get_data()
    np.testing.assert_allclose(x, 100 * tau / fit.period_s)
    np.testing.assert_allclose(y, forces[:, 2] / fit.body_weight_n)
    labels = {p.get_label() for p in ax.patches}
    assert {"right support", "left support", "double support"} <= labels
    # double support covers the start of the cycle (right heel strike while left still down)
    stance = fit.data.stance / fit.period_s
    assert stance > 0.5
    plt.close("all")
