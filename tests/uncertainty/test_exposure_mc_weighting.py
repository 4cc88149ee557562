"""exposure_uncertainty's VDV uses the weighting asked for (m20-sections: dropping it from the
VDV draws survived every test, a VDV silently Wk-weighted). With no spread (sd = 0) every draw is
the nominal set, so the median VDV of the day must be the whole-record VDV of that weighting,
scaled by (T / t)^(1/4) (ISO 2631-1 / Directive 2002/44/EC), and differ from Wk's. The VDV
draws run the digital filters, so the reference is exposure's method="filter", to rounding."""

from __future__ import annotations

import pytest

import biodyn
from biodyn.uncertainty.exposure_mc import exposure_uncertainty
from biodyn.vibration.exposure import exposure, synthetic_plate_record


@pytest.mark.parametrize("weighting", ["Wb", "Wd"])
def test_vdv_of_the_draws_is_weighted_as_asked(weighting):
    model = biodyn.models.fas7()
    rec = synthetic_plate_record(duration_s=4.0, seed=5)
    hours = 2.0
    u = exposure_uncertainty(model, rec, "beta", n=3, sd=0.0, seed=1, weighting=weighting,
                             duration_h=hours)  # fmt: skip
    ref = exposure(model, rec, "beta", weighting=weighting, method="filter")  # as the draws
    wk = exposure(model, rec, "beta", weighting="Wk", method="filter")
    t = rec.acceleration_ms2.size / rec.fs_hz
    for i, loc in enumerate(ref.locations):
        if loc not in u["locations"]:
            continue
        got = u["locations"][loc]["vdv_exposure_ms175"]["median"]
        want = ref.vdv_ms175[i] * (hours * 3600.0 / t) ** 0.25
        assert got == pytest.approx(want, rel=1e-6)
        other = wk.vdv_ms175[i] * (hours * 3600.0 / t) ** 0.25
        assert abs(want - other) > 1e-3 * want  # the test can tell the weightings apart
