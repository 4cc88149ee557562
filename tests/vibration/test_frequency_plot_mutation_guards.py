"""What ``FrequencyResponse.plot`` hands to the figure functions, against its docstring (p24-core).

The figure functions are replaced by recorders (a real matplotlib figure, so ``as_plot`` works),
and each call is checked against the documented routing: the figure options given as keywords
(``measured``, ``measured_sd``, ``errors``, ``unwrap``, ``phase_unit``, ``labels``,
``am_frequency_range``, ``axes``, ``bands``) reach ``plot_frequency_response`` unchanged, the
other keywords are the style of the model's lines, ``degrees`` means ``phase_unit="deg"``, a
batch of unnamed rows is drawn as its median (per real and imaginary part) with the batch as
band, and the title is the model's name, the label and the compared names.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

import biodyn.plots.vibration as pv
from biodyn.vibration.frequency import FrequencyResponse

F = np.array([1.0, 2.0, 4.0])


def response(scale: float, name: str = "") -> FrequencyResponse:
    t = scale * np.array([[1 + 1j, 2.0], [3.0, 4 - 1j], [5.0, 6.0]])
    return FrequencyResponse(
        F, ("a", "b"), t, scale * np.array([1.0, 2j, 3.0]), 7.5, "mod", (), name
    )


@pytest.fixture
def calls(monkeypatch):
    seen: list[tuple[str, tuple, dict]] = []

    def frf(*args, **kwargs):
        seen.append(("frf", args, kwargs))
        fig = plt.figure()
        fig.add_subplot()
        return fig

    def mags(*args, **kwargs):
        seen.append(("mags", args, kwargs))

    monkeypatch.setattr(pv, "plot_frequency_response", frf)
    monkeypatch.setattr(pv, "plot_magnitudes", mags)
    yield seen
    plt.close("all")


def test_figure_options_pass_through_and_the_rest_is_style(calls):
    r = response(1.0, "alpha")
    given = {k: object() for k in ("measured", "measured_sd", "errors", "unwrap", "phase_unit",
                                   "labels", "am_frequency_range", "axes", "bands")}  # fmt: skip
    out = r.plot(lw=2.5, color="red", **given)
    ((kind, args, kw),) = calls
    assert kind == "frf" and args == ([r],)
    for key, value in given.items():
        assert kw[key] is value, key
    assert kw["style"] == {"lw": 2.5, "color": "red"}
    assert kw["log_frequency"] is False
    # the title is the model's name and the plot's own label (none here)
    assert out.figure._suptitle.get_text() == "mod"
    assert out.figure._suptitle.get_fontsize() == 10


def test_degrees_log_axis_labels_and_the_compare_title(calls):
    r, other = response(1.0, "alpha"), response(2.0, "beta")
    out = r.plot(label="fit", compare=other, degrees=True, log_frequency=True)
    ((_, args, kw),) = calls
    assert args == ([r, other],)
    assert kw["phase_unit"] == "deg" and kw["log_frequency"] is True
    assert kw["labels"] == ["fit alpha", "fit beta"]
    assert out.figure._suptitle.get_text() == "mod fit: fit alpha, fit beta"
    calls.clear()
    out = r.plot(compare={"B": other})
    ((_, args, kw),) = calls
    assert kw["labels"] == ["alpha", "B"]
    assert "phase_unit" not in kw and kw["style"] == {}
    assert out.figure._suptitle.get_text() == "mod: alpha, B"


def test_one_labelled_curve_is_named_by_the_label(calls):
    out = response(1.0, "alpha").plot(label="fit")
    ((_, _, kw),) = calls
    assert kw["labels"] == ["fit"]
    assert out.figure._suptitle.get_text() == "mod fit"


def test_an_unnamed_batch_is_its_median_with_the_batch_as_band(calls):
    rows = [response(s) for s in (1.0, 3.0, 2.0)]
    batch = FrequencyResponse(
        F, ("a", "b"), np.stack([x.transmissibility for x in rows]),
        np.stack([x.apparent_mass for x in rows]), 7.5, "mod", ("0", "1", "2"), "",
    )  # fmt: skip
    out = batch.plot(lw=1.5)
    ((_, args, kw),) = calls
    (median,) = args
    # the median of 1, 3, 2 times the same curve is 2 times it
    np.testing.assert_array_equal(median.transmissibility, rows[2].transmissibility)
    np.testing.assert_array_equal(median.apparent_mass, rows[2].apparent_mass)
    assert median.static_mass_kg == 7.5 and median.model_name == "mod"
    assert kw["bands"] is batch and kw["label"] == "median of 3 sets"
    assert kw["style"] == {"lw": 1.5}
    assert out.figure._suptitle.get_text() == "mod: 3 parameter sets"


def test_on_one_axis_the_sets_are_named_and_the_options_passed(calls):
    rows = [response(s) for s in (1.0, 2.0)]
    batch = FrequencyResponse(
        F, ("a", "b"), np.stack([x.transmissibility for x in rows]),
        np.stack([x.apparent_mass for x in rows]), 7.5, "mod", ("0", "1"), "",
    )  # fmt: skip
    _, ax = plt.subplots()
    batch.plot(ax, label="x", lw=3.0)
    ((kind, args, kw),) = calls
    assert kind == "mags" and args[0] is ax
    assert [n for n, _ in args[1]] == ["set 0", "set 1"]
    assert kw == {"prefix": "x ", "title": "mod x", "log_frequency": False, "lw": 3.0}
    calls.clear()
    one = response(1.0, "alpha")
    one.plot(ax, compare=[response(2.0, "beta")], log_frequency=True)
    ((_, args, kw),) = calls
    assert [n for n, _ in args[1]] == ["alpha", "beta"] and kw["log_frequency"] is True
