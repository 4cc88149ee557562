"""An interrupt that lands the instant the temporary file is created (the window that
`test_sigint_real_signal_during_simulate` hit under load: the file existed, its name was not yet
known to the writer) leaves no temporary and the target untouched."""

from __future__ import annotations

import os

import pytest

from biodyn.io.output import atomic_open, atomic_write


def _interrupt_after_create(monkeypatch, folder):
    real = os.open

    def open_then_interrupt(path, flags, *args, **kwargs):
        fd = real(path, flags, *args, **kwargs)
        if str(path).startswith(str(folder)) and str(path).endswith(".tmp"):
            os.close(fd)
            raise KeyboardInterrupt  # after the file exists, before the caller has its name
        return fd

    monkeypatch.setattr(os, "open", open_then_interrupt)


@pytest.mark.parametrize("old", [None, "old content\n"])
def test_interrupt_right_after_the_temporary_exists(monkeypatch, tmp_path, old):
    target = tmp_path / "s.csv"
    if old is not None:
        target.write_text(old)
    _interrupt_after_create(monkeypatch, tmp_path)
    with pytest.raises(KeyboardInterrupt), atomic_open(target, "w") as fh:
        fh.write("never")
    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, "never\n")
    monkeypatch.undo()
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == ([] if old is None else ["s.csv"])
    if old is not None:
        assert target.read_text() == old


def test_an_existing_temporary_name_is_skipped_and_kept(monkeypatch, tmp_path):
    """Another writer's temporary of the same name is never reused nor removed."""
    import biodyn.io.output as out

    names = iter(["aaaaaaaa", "bbbbbbbb"])
    monkeypatch.setattr(out.secrets, "token_hex", lambda n: next(names))
    other = tmp_path / ".s.csv.aaaaaaaa.tmp"
    other.write_text("another writer's")
    atomic_write(tmp_path / "s.csv", "mine\n")
    assert other.read_text() == "another writer's"
    assert (tmp_path / "s.csv").read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".s.csv.aaaaaaaa.tmp", "s.csv"]
