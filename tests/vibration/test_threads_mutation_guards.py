"""Guards of ``biodyn.kernels._threads`` (issue 24): each rule of its module docstring on fresh
state, where ``test_threads.py`` checks the numbers on threads and the sources' order.

Sources: the module docstring (the order of the thread count's sources, "the cores this process
may run on (os.sched_getaffinity, else os.cpu_count)", "the first exception raised by any block
is raised here", "Returns the number of threads used") and ``run_split``'s block rule
``min(threads, n_items // min_per_thread)``, counted by hand.
"""

from __future__ import annotations

import os
import threading

import pytest

from biodyn.kernels import _threads


@pytest.fixture(autouse=True)
def _fresh(monkeypatch):
    """No process setting and none of the environment variables, restored after."""
    monkeypatch.setitem(_threads._SETTING, "n", None)
    for name in _threads.ENV_VARS:
        monkeypatch.delenv(name, raising=False)


def test_cores_are_the_affinity_set_else_the_cpu_count(monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 3, 5}, raising=False)
    assert _threads._cores() == 3
    assert _threads.thread_count() == 3  # no setting, no environment: the cores
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(), raising=False)
    assert _threads._cores() == 1  # never below one

    def refuse(pid):
        raise OSError("no affinity here")

    monkeypatch.setattr(os, "sched_getaffinity", refuse, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 6)
    assert _threads._cores() == 6
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)  # not on Linux
    assert _threads._cores() == 6
    monkeypatch.setattr(os, "cpu_count", lambda: None)  # unknown: one
    assert _threads._cores() == 1


def test_environment_values_below_one_are_skipped_for_the_next_variable(monkeypatch):
    monkeypatch.setenv("BIODYN_THREADS", "0")
    monkeypatch.setenv("NUMBA_NUM_THREADS", " 4 ")  # surrounding blanks are allowed
    monkeypatch.setenv("OMP_NUM_THREADS", "9")
    assert _threads._from_env() == 4
    monkeypatch.setenv("NUMBA_NUM_THREADS", "")  # set but empty: not a value
    assert _threads._from_env() == 9
    monkeypatch.setenv("OMP_NUM_THREADS", "-2")
    assert _threads._from_env() is None
    monkeypatch.setattr(_threads, "_cores", lambda: 5)
    assert _threads.thread_count() == 5


def test_set_threads_none_goes_back_to_the_environment(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    _threads.set_threads(6)
    assert _threads.thread_count() == 6
    _threads.set_threads(None)
    assert _threads._SETTING["n"] is None and _threads.thread_count() == 3
    with pytest.raises(ValueError) as err:
        _threads.set_threads(2.5)
    assert str(err.value) == "threads must be a positive integer or None; got 2.5"
    assert _threads._SETTING["n"] is None  # a refused value changes nothing


def test_threads_and_serial_restore_the_previous_state_after_an_exception():
    _threads.set_threads(4)
    with pytest.raises(KeyError), _threads.threads(2):
        assert _threads.thread_count() == 2
        raise KeyError("inside")
    assert _threads._SETTING["n"] == 4
    with _threads.threads(None):
        assert _threads._SETTING["n"] is None
    assert _threads._SETTING["n"] == 4
    with pytest.raises(KeyError), _threads.serial():
        with _threads.serial():
            assert _threads._LOCAL.serial == 2
        assert _threads._LOCAL.serial == 1
        raise KeyError("inside")
    assert getattr(_threads._LOCAL, "serial", 0) == 0
    assert _threads.thread_count() == 4


@pytest.mark.parametrize(
    ("n_items", "min_per_thread", "used", "parts"),
    [
        (10, 1, 4, [(0, 3), (3, 6), (6, 8), (8, 10)]),
        (10, 3, 3, [(0, 4), (4, 7), (7, 10)]),  # 10 // 3 = 3 blocks
        (10, 0, 4, [(0, 3), (3, 6), (6, 8), (8, 10)]),  # a minimum below one counts as one
        (5, 5, 1, [(0, 5)]),
        (9, 5, 1, [(0, 9)]),  # 9 // 5 = 1: one block
        (0, 1, 1, [(0, 0)]),  # nothing to do: one call on the calling thread
    ],
)
def test_run_split_blocks_and_threads_used(n_items, min_per_thread, used, parts):
    seen = []
    lock = threading.Lock()

    def fn(lo, hi):
        with lock:
            seen.append((lo, hi))

    with _threads.threads(4):
        assert _threads.run_split(fn, n_items, min_per_thread=min_per_thread) == used
    assert sorted(seen) == parts


def test_run_split_raises_the_first_blocks_exception():
    # blocks 1 and 2 both fail; the one of the lower block is raised, whichever finished first
    done = threading.Event()

    def fn(lo, hi):
        if lo == 0:
            return
        if lo == 4:  # the second block waits until the third has failed
            done.wait(5.0)
            raise ValueError("block at 4")
        try:
            raise IndexError("block at 7")
        finally:
            done.set()

    with _threads.threads(3), pytest.raises(ValueError, match=r"^block at 4$"):
        _threads.run_split(fn, 10)


def test_a_failing_first_block_still_joins_the_others():
    finished = []

    def fn(lo, hi):
        if lo == 0:
            raise RuntimeError("first")
        finished.append(lo)

    before = threading.active_count()
    with _threads.threads(3), pytest.raises(RuntimeError, match=r"^first$"):
        _threads.run_split(fn, 9)
    assert sorted(finished) == [3, 6]
    assert threading.active_count() == before


def test_a_new_thread_is_not_serial_and_one_thread_is_one():
    # a thread that never entered a serial region uses the process setting (it is not serial by
    # default, and has no "serial" attribute yet); a setting of 1 gives exactly 1
    _threads.set_threads(3)
    seen = []
    t = threading.Thread(target=lambda: seen.append(_threads.thread_count()))
    t.start()
    t.join()
    assert seen == [3]
    _threads.set_threads(1)
    assert _threads.thread_count() == 1


def test_run_split_by_default_gives_every_item_its_own_thread_if_there_are_enough():
    # min_per_thread defaults to 1: three items on four threads run as three blocks of one
    seen = []
    lock = threading.Lock()

    def fn(lo, hi):
        with lock:
            seen.append((lo, hi))

    with _threads.threads(4):
        assert _threads.run_split(fn, 3) == 3
        assert _threads.run_split(lambda lo, hi: None, 3, min_per_thread=1) == 3
    assert sorted(seen) == [(0, 1), (1, 2), (2, 3)]
