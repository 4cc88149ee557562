"""A progress bar in a forked child never waits for a tqdm lock it inherited held.

tqdm's write lock is class-wide and made once per process tree (a ``threading`` RLock and a
``multiprocessing`` semaphore shared by every fork). Two ways a child inherits it held, both
reproduced here, each in a fresh interpreter (so that a failure cannot leave this process's
lock held). Before ``biodyn._progress`` gave each forked child a lock of its own, both children
hung until their alarm: the "Monte Carlo mutants hang" of docs/testing.md was the second case,
a mutmut child forked after a sibling had been killed by its CPU limit while writing a bar.

* a thread of the parent (tqdm's monitor takes the lock every 10 s) holds it at the fork: the
  thread is not copied, so nothing releases the lock in the child;
* a sibling process was killed (SIGKILL) while it held the shared semaphore.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="POSIX fork only")

#: the parent process: makes tqdm's lock, sets up the case, forks a child that draws a bar
#: under a 20 s alarm (it takes milliseconds) and prints how the child ended
_PARENT = """
import os, signal, sys, threading
from biodyn._progress import progress_bar
from tqdm import tqdm

bar = progress_bar(1, "parent", enabled=True)  # tqdm's lock is made here, before any fork
bar.close()
release = threading.Event()
{setup}
pid = os.fork()
if pid == 0:
    signal.alarm(20)
    bar = progress_bar(3, "child", enabled=True)
    bar.update(3)
    bar.close()
    os._exit(0)
_, status = os.waitpid(pid, 0)
release.set()
print("exit", os.WEXITSTATUS(status) if os.WIFEXITED(status) else -os.WTERMSIG(status))
print("parent lock kept", tqdm.get_lock() is lock_before)
"""

_THREAD_HOLDS = """
lock_before = tqdm.get_lock()
held = threading.Event()
def hold():
    with tqdm.get_lock():  # as tqdm's monitor thread does every 10 s
        held.set()
        release.wait(60)
threading.Thread(target=hold, daemon=True).start()
assert held.wait(10)
"""

_SIBLING_KILLED = """
lock_before = tqdm.get_lock()
pid = os.fork()
if pid == 0:  # a sibling killed while it holds the lock (mutmut's CPU limit)
    tqdm.get_lock().acquire()
    os.kill(os.getpid(), signal.SIGKILL)
_, first = os.waitpid(pid, 0)
assert os.WIFSIGNALED(first) and os.WTERMSIG(first) == signal.SIGKILL
"""


def _run(setup: str) -> str:
    src = os.path.join(os.path.dirname(__file__), os.pardir, "src")
    env = {**os.environ, "PYTHONPATH": os.path.abspath(src)}
    code = _PARENT.format(setup=textwrap.indent(setup, ""))
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def test_a_child_forked_while_a_thread_holds_the_lock_still_draws_a_bar() -> None:
    out = _run(_THREAD_HOLDS)
    assert "exit 0\n" in out, out  # before the fix: "exit -14" (SIGALRM: hung)
    assert "parent lock kept True" in out


def test_a_sibling_killed_while_writing_does_not_block_the_next_child() -> None:
    out = _run(_SIBLING_KILLED)
    assert "exit 0\n" in out, out  # before the fix: "exit -14" (SIGALRM: hung)
    assert "parent lock kept True" in out


def test_without_tqdm_imported_the_hook_does_nothing() -> None:
    from biodyn import _progress

    saved = sys.modules.pop("tqdm.std", None)
    try:
        _progress._fresh_tqdm_lock_after_fork()  # tqdm never imported: nothing to replace
        assert "tqdm.std" not in sys.modules
    finally:
        if saved is not None:
            sys.modules["tqdm.std"] = saved
