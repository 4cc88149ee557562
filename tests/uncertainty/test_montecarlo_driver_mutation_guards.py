"""The Monte Carlo driver (``monte_carlo``, ``_draws``, ``_grid``, ``run_chunks``): what a planted
bug would change and the other tests do not read (issue 24, mutation part B).

Sources: the documented progress bar (docs/montecarlo.md: a bar on stderr counting draws), the
documented chunk layout (``SeedSequence(seed).spawn(n_chunks)``, chunks on this process's
threads), messages and memory estimates worked out by hand from ``_grid``'s documented rule,
and the time limit checked between chunks (docs/reliability.md).
"""

from __future__ import annotations

import math
import re
import threading

import numpy as np
import pytest
from tests.uncertainty._guards import refused_quickly

from biodyn._progress import time_limit
from biodyn._validation import memory_budget
from biodyn.errors import BiodynError, ParameterError, ResourceError
from biodyn.models import fas7
from biodyn.uncertainty import mc_chunks
from biodyn.uncertainty.mc_chunks import KEEP_BUDGET_BYTES
from biodyn.uncertainty.mc_stats import COV_AM_FREQUENCIES_HZ, COV_T_FREQUENCIES_HZ
from biodyn.uncertainty.montecarlo import monte_carlo
from biodyn.vibration.frequency import static_mass

F20 = [20.0]
#: frequencies of a study on F20: 20 Hz and the COV frequencies (20 Hz is one of them)
N_F = len({20.0, *COV_T_FREQUENCIES_HZ, *COV_AM_FREQUENCIES_HZ})


def test_the_bar_is_named_montecarlo_and_counts_draws(capsys, monkeypatch):
    import tqdm

    monkeypatch.setattr(tqdm.tqdm, "monitor_interval", 0)
    monte_carlo(fas7(), "alpha", n=6, seed=0, frequencies_hz=F20, chunk_size=3, progress=True)
    err = capsys.readouterr().err
    assert re.search(r"(^|\r)montecarlo: ", err), err  # the description, alone
    assert re.search(r"[0-9?]draws/s\]", err), err  # the unit: draws
    assert "/6 [" in err


def test_the_time_limit_is_checked_after_every_chunk_but_the_last():
    m = fas7()
    with time_limit(0.0):  # already past: the first check stops the run
        # one chunk (or a last chunk completing the draws) is never checked
        monte_carlo(m, "alpha", n=2, seed=0, frequencies_hz=F20, chunk_size=2)
        # chunks of 2 and 1: checked after the first, when 2 of 3 draws are done
        with pytest.raises(ResourceError) as e:
            monte_carlo(m, "alpha", n=3, seed=0, frequencies_hz=F20, chunk_size=2)
    assert str(e.value).startswith("montecarlo stopped after ")
    assert str(e.value).endswith(": 2 of 3 draws done; nothing written")


def test_in_process_chunks_run_on_a_pool_of_threads_no_larger_than_the_chunks(monkeypatch):
    sizes: list[int | None] = []
    real_pool = mc_chunks.thread_pool

    def pool(n=None, **kw):
        sizes.append(n)
        return real_pool(n, **kw)

    names: set[str] = set()
    real_chunk = mc_chunks._mc_chunk

    def chunk(task):
        names.add(threading.current_thread().name)
        return real_chunk(task)

    monkeypatch.setattr(mc_chunks, "thread_pool", pool)
    monkeypatch.setattr(mc_chunks, "_mc_chunk", chunk)
    monkeypatch.setattr(mc_chunks, "thread_count", lambda: 3)
    m = fas7()
    kw = {"seed": 1, "frequencies_hz": F20}
    a = monte_carlo(m, "alpha", n=10, chunk_size=2, **kw)  # 5 chunks, 3 threads
    b = monte_carlo(m, "alpha", n=4, chunk_size=2, **kw)  # 2 chunks: 2 threads
    c = monte_carlo(m, "alpha", n=3, chunk_size=2, **kw)  # 2 chunks (2 + 1)
    assert sizes == [3, 2, 2]
    assert names and all(n.startswith("biodyn") for n in names)
    assert (a.n_chunks, b.n_chunks, c.n_chunks) == (5, 2, 2)
    assert (a.chunk_size, b.chunk_size, c.chunk_size) == (2, 2, 2)
    # an executor given: no pool of our own
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as ex:
        d = monte_carlo(m, "alpha", n=10, chunk_size=2, executor=ex, **kw)
    assert sizes == [3, 2, 2]
    np.testing.assert_array_equal(d.sample_transmissibility, a.sample_transmissibility)
    for key in ("as_printed", "sd_over_mean"):
        np.testing.assert_array_equal(d.cov[key].t_modulus, a.cov[key].t_modulus)


def test_result_fields_of_a_relative_study():
    m = fas7()
    r = monte_carlo(m, "beta", n=7, sd=0.1, seed=3, frequencies_hz=F20, chunk_size=3,
                    reservoir=5, names=["k_a", "c_a"])  # fmt: skip
    assert r.model_name == "fas7" and r.parameter_names == m.parameter_names
    np.testing.assert_array_equal(r.nominal, m.parameters("beta"))
    assert (r.n_draws, r.sd, r.seed, r.chunk_size, r.n_chunks) == (7, 0.1, 3, 3, 3)
    assert r.varied == ("k_a", "c_a") and r.held_fixed == ()
    assert r.source == "relative normal" and r.label == "beta"
    assert r.static_mass_kg == pytest.approx(static_mass(m), rel=1e-15)
    assert r.locations == m.output_names
    # the reservoir: the first 5 draws, over chunks of 3 (3 + 2)
    assert r.sample_transmissibility.shape == (5, r.frequency_hz.size, len(m.output_names))
    assert r.sample_apparent_mass.shape == (5, r.frequency_hz.size)
    assert r.draws is None and r.transmissibility is None and r.apparent_mass is None
    # the ten COV frequencies are added to the grid
    assert set(r.frequency_hz) == {20.0, 40.0, 60.0, 80.0, 100.0, 4.0, 8.0, 12.0, 16.0}
    assert r.frequency_hz.size == N_F == 9
    # the nominal response is that of the nominal set, at every frequency
    from biodyn.vibration.frequency import response_arrays

    t0, am0 = response_arrays(m, r.frequency_hz, m.parameters("beta")[None, :],
                              locations=r.locations)  # fmt: skip
    np.testing.assert_allclose(r.nominal_transmissibility, t0[0], rtol=1e-13)
    np.testing.assert_allclose(r.nominal_apparent_mass, am0[0], rtol=1e-13)
    # only the named parameters move
    k = monte_carlo(m, "beta", n=7, sd=0.1, seed=3, frequencies_hz=F20, chunk_size=3,
                    names=["k_a", "c_a"], keep_responses=True)  # fmt: skip
    moved = np.any(k.draws != m.parameters("beta"), axis=0)
    assert [m.parameter_names[i] for i in np.flatnonzero(moved)] == ["k_a", "c_a"]
    np.testing.assert_array_equal(k.sample_transmissibility, k.transmissibility)
    assert k.transmissibility.shape[0] == 7
    # a vector has no set name; the label is the caller's
    v = monte_carlo(m, m.parameters("beta"), n=2, seed=0, frequencies_hz=F20)
    assert v.label == ""
    assert monte_carlo(m, "beta", n=2, seed=0, frequencies_hz=F20, label="mine").label == "mine"


def test_reservoir_zero_and_keep_with_a_reservoir():
    m = fas7()
    r = monte_carlo(m, "alpha", n=4, seed=0, frequencies_hz=F20, chunk_size=3, reservoir=0)
    assert r.sample_transmissibility.shape[0] == 0
    k = monte_carlo(m, "alpha", n=4, seed=0, frequencies_hz=F20, chunk_size=3, reservoir=1,
                    keep_responses=True)  # fmt: skip
    assert k.sample_transmissibility.shape[0] == 4  # kept: the envelope is every draw


@pytest.mark.parametrize(
    ("kw", "msg"),
    [
        ({"chunk_size": 0}, "chunk_size must be a positive integer; got 0"),
        ({"chunk_size": -3}, "chunk_size must be a positive integer; got -3"),
        ({"chunk_size": 2.5}, "chunk_size must be a positive integer; got 2.5"),
        ({"reservoir": -1}, "reservoir must be an integer >= 0; got -1"),
        ({"reservoir": 1.5}, "reservoir must be an integer >= 0; got 1.5"),
    ],
)
def test_grid_arguments_refused_with_their_message(kw, msg):
    with pytest.raises(BiodynError) as e:
        monte_carlo(fas7(), "alpha", n=3, seed=0, frequencies_hz=F20, **kw)
    assert str(e.value) == msg


def test_chunk_size_one_and_a_float_that_is_an_integer_are_accepted():
    r = monte_carlo(fas7(), "alpha", n=3, seed=0, frequencies_hz=F20, chunk_size=1)
    assert (r.chunk_size, r.n_chunks) == (1, 3)
    r = monte_carlo(fas7(), "alpha", n=3, seed=0, frequencies_hz=F20, chunk_size=2.0)
    assert (r.chunk_size, r.n_chunks) == (2, 2)


def _chunk_bytes(copies: float, n_f: int, n_loc: int, n_par: int, sets: int) -> float:
    return (copies * 16.0 * n_f * (n_loc + 1) + 3 * 8.0 * n_par) * sets


def _refusal(budget: int, **kw) -> str:
    """The message of the ResourceError a study within ``budget`` bytes raises ("" if none):
    later steps have budgets of their own, so a run within the chunk's may still be refused."""
    try:
        with memory_budget(budget):
            monte_carlo(fas7(), "alpha", seed=0, frequencies_hz=F20, **kw)
    except ResourceError as e:
        return str(e)
    return ""


def test_chunk_memory_estimate_by_hand():
    """The documented estimate: 7.6 copies of a chunk's complex responses with the numpy
    reference (fewer sets than the kernels' minimum), plus three copies of its draws."""
    from biodyn import kernels

    m = fas7()
    n_f = N_F
    sets = min(3, kernels.MIN_KERNEL_SETS - 1)
    assert sets >= 2
    need = _chunk_bytes(7.6, n_f, len(m.output_names), len(m.parameter_names), sets)
    what = f"monte_carlo with chunks of {sets} draws would need about "
    assert not _refusal(math.ceil(need), n=sets).startswith(what)
    msg = _refusal(math.ceil(need) - 1, n=sets)
    assert msg.startswith(what) and "; lower chunk_size, or raise the budget" in msg
    if kernels.available():  # at the kernels' minimum: 1.9 copies
        s = kernels.MIN_KERNEL_SETS
        need = _chunk_bytes(1.9, n_f, len(m.output_names), len(m.parameter_names), s)
        what = f"monte_carlo with chunks of {s} draws would need about "
        assert not _refusal(math.ceil(need), n=s, chunk_size=s).startswith(what)
        assert _refusal(math.ceil(need) - 1, n=s, chunk_size=s).startswith(what)


def test_kept_responses_memory_and_budget_by_hand():
    m = fas7()
    n_f, n_loc = N_F, len(m.output_names)
    n = 40  # in chunks of 2
    need = n * n_f * (n_loc + 1) * 16
    chunk = _chunk_bytes(7.6, n_f, n_loc, len(m.parameter_names), 2)
    what = f"monte_carlo with {n} draws kept would need"
    assert need > chunk  # so the kept responses' check is the one that refuses
    assert what not in _refusal(math.ceil(need), n=n, chunk_size=2, keep_responses=True)
    msg = _refusal(math.ceil(need) - 1, n=n, chunk_size=2, keep_responses=True)
    assert msg.startswith(what) and "; drop keep_responses, or raise" in msg
    # the 2 GiB cap of kept responses, worked out by hand: 16 bytes per value
    big = KEEP_BUDGET_BYTES // (n_f * (n_loc + 1) * 16) + 1
    with memory_budget(2**50), pytest.raises(BiodynError) as e, refused_quickly():
        monte_carlo(m, "alpha", n=big, seed=0, frequencies_hz=F20, keep_responses=True,
                    chunk_size=1)  # fmt: skip
    gib = big * n_f * (n_loc + 1) * 16 / 1024**3
    assert str(e.value) == (
        f"keep_responses for {big} draws on {n_f} frequencies needs {gib:.1f} GiB (limit 2 GiB); "
        "drop keep_responses (the statistics are reduced as they go) or lower n"
    )
    with memory_budget(2**50):  # one draw fewer is within the cap
        assert (big - 1) * n_f * (n_loc + 1) * 16 <= KEEP_BUDGET_BYTES


def test_several_sets_refuse_one_label_and_pass_every_option():
    m = fas7()
    with pytest.raises(ParameterError) as e:
        monte_carlo(m, ["alpha", "beta"], n=2, label="x")
    assert str(e.value) == (
        "monte_carlo: label names one set; several sets keep their own names "
        "(a mapping {name: set} gives names of your own)"
    )
    s = monte_carlo(m, {"a": "alpha", "b": "beta"}, n=5, sd=0.1, seed=4, names=["k_a"],
                    frequencies_hz=F20, locations="ankle", chunk_size=2, reservoir=3,
                    keep_responses=True)  # fmt: skip
    assert s.set_names == ("a", "b")
    for name, key in (("a", "alpha"), ("b", "beta")):
        one = monte_carlo(m, key, n=5, sd=0.1, seed=4, names=["k_a"], frequencies_hz=F20,
                          locations="ankle", chunk_size=2, reservoir=3, keep_responses=True)  # fmt: skip
        r = s[name]
        assert r.label == name and r.locations == ("ankle",) and r.chunk_size == 2
        assert (r.n_draws, r.sd, r.varied) == (5, 0.1, ("k_a",))
        np.testing.assert_array_equal(r.draws, one.draws)
        np.testing.assert_array_equal(r.transmissibility, one.transmissibility)
    # a one-dimensional array is one set, a two-dimensional one several
    v = monte_carlo(m, m.parameters("alpha"), n=2, seed=0, frequencies_hz=F20)
    assert type(v).__name__ == "MonteCarloResult"
    w = monte_carlo(m, np.stack([m.parameters("alpha")] * 2), n=2, seed=0, frequencies_hz=F20)
    assert type(w).__name__ == "MonteCarloSets" and len(w.set_names) == 2


def test_checks_between_chunks_and_the_depth_of_the_thread_queue(monkeypatch):
    """The time limit is checked after each chunk but the last, with what is done so far; the
    in-process queue holds a task per thread and one waiting each (two per thread)."""
    checks: list[tuple[str, str]] = []
    monkeypatch.setattr(
        mc_chunks, "check_time_limit", lambda what, done: checks.append((what, done))
    )
    depths: list[int] = []
    real_map = mc_chunks.ordered_map

    def omap(pool, fn, items, depth):
        depths.append(depth)
        return real_map(pool, fn, items, depth)

    monkeypatch.setattr(mc_chunks, "ordered_map", omap)
    monkeypatch.setattr(mc_chunks, "thread_count", lambda: 2)
    r = monte_carlo(fas7(), "alpha", n=5, seed=0, frequencies_hz=F20, chunk_size=2)
    assert checks == [
        ("montecarlo", "2 of 5 draws done; nothing written"),
        ("montecarlo", "4 of 5 draws done; nothing written"),
    ]
    assert depths == [4]
    # kept responses: the envelope arrays are the kept ones, apparent mass included
    k = monte_carlo(fas7(), "alpha", n=5, seed=0, frequencies_hz=F20, chunk_size=2,
                    keep_responses=True)  # fmt: skip
    np.testing.assert_array_equal(k.sample_apparent_mass, k.apparent_mass)
    assert k.apparent_mass.shape == (5, r.frequency_hz.size)
    np.testing.assert_array_equal(k.sample_transmissibility[:5], k.transmissibility)
