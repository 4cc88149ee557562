"""Several parameter sets in one ``monte_carlo`` call: each study gets every option the call was
given (issue 24, mutation part B; the survivors of the first run of ``monte_carlo``'s mutants).

Sources: the documented contract of ``params`` with several sets ("one study per set, all with
the same seed"), so each set's study must equal a one-set call with the same options; the
executor and the bar are observed directly (an executor that records its calls, stderr).
"""

from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from biodyn.models import fas7
from biodyn.uncertainty.montecarlo import monte_carlo

F20 = [20.0]


class _Recording(ThreadPoolExecutor):
    """A thread pool that counts its ``map`` calls (safe after a fork, unlike Dask)."""

    def __init__(self) -> None:
        super().__init__(1)
        self.maps = 0

    def map(self, fn, *iterables, **kw):  # type: ignore[override]
        self.maps += 1
        return super().map(fn, *iterables, **kw)


def test_several_sets_use_the_executor_the_reservoir_and_the_bar(capsys, monkeypatch):
    import tqdm

    monkeypatch.setattr(tqdm.tqdm, "monitor_interval", 0)
    m = fas7()
    with _Recording() as ex:
        s = monte_carlo(m, ["alpha", "beta"], n=5, seed=2, frequencies_hz=F20, chunk_size=2,
                        reservoir=3, executor=ex, progress=True)  # fmt: skip
        assert ex.maps == 2 * 1  # one window of three chunks per set
    err = capsys.readouterr().err
    assert len(re.findall(r"(?:^|\r)montecarlo: ", err)) >= 2, err  # a bar per set
    for name in ("alpha", "beta"):
        one = monte_carlo(m, name, n=5, seed=2, frequencies_hz=F20, chunk_size=2, reservoir=3)
        r = s[name]
        assert r.sample_transmissibility.shape[0] == 3  # the reservoir, not the default 2000
        np.testing.assert_array_equal(r.sample_transmissibility, one.sample_transmissibility)
        np.testing.assert_array_equal(r.cov["sd_over_mean"].t_modulus,
                                      one.cov["sd_over_mean"].t_modulus)  # fmt: skip
    monte_carlo(m, ["alpha", "beta"], n=3, seed=2, frequencies_hz=F20)
    assert capsys.readouterr().err == ""  # no bar unless asked


def test_an_empty_envelope_sample_is_complex():
    """``reservoir=0``: no response is kept for the envelopes; the empty sample keeps the
    responses' complex type (a float array would drop the imaginary part of any later use)."""
    r = monte_carlo(fas7(), "alpha", n=3, seed=0, frequencies_hz=F20, reservoir=0)
    assert r.sample_transmissibility.shape == (0, r.frequency_hz.size, len(r.locations))
    assert r.sample_apparent_mass.shape == (0, r.frequency_hz.size)
    assert r.sample_transmissibility.dtype == np.complex128
    assert r.sample_apparent_mass.dtype == np.complex128
