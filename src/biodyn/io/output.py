"""The one output writer of biodyn: checked targets, unique temporaries, fsync, atomic rename.

Every file biodyn writes (``--out`` tables and parameter files, figures, checkpoints) goes
through :func:`atomic_open` / :func:`atomic_write`:

* the target is checked first (:func:`check_output_file`): it must be a regular file or a new
  name in an existing, writable folder; a directory, a device (``/dev/full``), a FIFO, a socket
  or -- unless ``follow_symlinks`` -- a symbolic link is refused with one
  :class:`~biodyn.errors.OutputError` line and left untouched;
* the data go to a unique temporary file in the target's folder (a random name created with ``O_EXCL``, so
  two processes writing the same target never share a temporary), are flushed and fsynced, and
  the temporary is renamed over the target with :func:`os.replace` (atomic on POSIX): a reader
  sees the old file or the new one, never half of one;
* on every failure path -- an exception while producing the data, ``KeyboardInterrupt``
  (SIGINT), a full disk (``ENOSPC``), a file-size limit (``EFBIG``, ``ulimit -f``) -- the
  temporary is removed and the target is left as it was; OS errors become one ``OutputError``
  line.

The command line checks every output path with :func:`check_output_file` /
:func:`check_output_dir` before any long computation starts (``docs/reliability.md``).
"""

from __future__ import annotations

import contextvars
import errno
import os
import re
import secrets
import stat
import unicodedata
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from biodyn.errors import OutputError

_O_BINARY = getattr(os, "O_BINARY", 0)  # Windows: no newline translation by the OS

__all__ = [
    "atomic_open",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "describe",
    "figure_path",
    "follow_symlinks",
    "protected_inputs",
    "safe_name",
    "same_file",
]

#: default of ``follow_symlinks`` where a call leaves it ``None`` (set by ``--follow-symlinks``)
_FOLLOW: contextvars.ContextVar[bool] = contextvars.ContextVar("biodyn_follow", default=False)


@contextmanager
def follow_symlinks(enabled: bool = True) -> Iterator[None]:
    """Within the block, writers follow a symbolic-link target instead of refusing it."""
    token = _FOLLOW.set(bool(enabled))
    try:
        yield
    finally:
        _FOLLOW.reset(token)


#: the inputs of the running command: (label, resolved path, (device, inode) or None)
_INPUTS: contextvars.ContextVar[tuple[tuple[str, str, tuple[int, int] | None], ...]] = (
    contextvars.ContextVar("biodyn_inputs", default=())
)


def _identity(path: str | Path) -> tuple[str, tuple[int, int] | None]:
    """A file's resolved path and, if it exists, its (device, inode): symlinks and hard links
    to one file give the same identity."""
    real = os.path.realpath(os.fspath(path))
    try:
        st = os.stat(real)
    except OSError:
        return real, None
    return real, (st.st_dev, st.st_ino)


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether ``a`` and ``b`` are one file: the same resolved path or device+inode."""
    ra, ia = _identity(a)
    rb, ib = _identity(b)
    return ra == rb or (ia is not None and ia == ib)


@contextmanager
def protected_inputs(inputs: Iterable[tuple[str, str | Path]]) -> Iterator[None]:
    """Within the block no writer of this module replaces one of ``inputs``.

    ``inputs`` are ``(label, path)`` pairs (``("--data", "c.csv")``); a folder stands for the
    regular files directly inside it (a population's curve files). Every output target is then
    compared with every input by resolved path and by device+inode, so an output that names an
    input -- directly, through a symbolic link or through a hard link -- is refused with one
    :class:`~biodyn.errors.OutputError` line before anything is written.
    """
    items = list(_INPUTS.get())
    for label, path in inputs:
        p = Path(os.fspath(path))
        if p.is_dir():
            try:
                inside = sorted(q for q in p.iterdir() if q.is_file())[:100_000]
            except OSError:
                inside = []
            items += [(f"{label} file", str(q), _identity(q)[1]) for q in inside]
        elif p.exists():
            real, ident = _identity(p)
            items.append((label, str(p), ident))
            if ident is None:  # pragma: no cover - exists() but stat failed: compare by name
                items[-1] = (label, real, None)
    token = _INPUTS.set(tuple(items))
    try:
        yield
    finally:
        _INPUTS.reset(token)


def check_not_input(path: str | Path, option: str = "output") -> None:
    """Refuse ``path`` as an output if it is one of the :func:`protected_inputs`."""
    real, ident = _identity(path)
    for label, shown, other in _INPUTS.get():
        same_path = os.path.realpath(shown) == real
        if same_path or (ident is not None and ident == other):
            how = "" if same_path else " (a hard link to it)"
            raise OutputError(
                f"{option} {path} is the input {label} {shown}{how}; writing it would destroy "
                "the input: give another output name (nothing was written)"
            )


#: characters kept in a file name made from a name in a file (model, set, participant names)
_UNSAFE = re.compile(r"[^\w.+-]+")


def safe_name(text: object, *, max_len: int = 80) -> str:
    """``text`` reduced to a safe file-name part: letters, digits, ``_ . + -`` only.

    Names that come from files (a model's ``[model] name``, a parameter set, a participant)
    are never used as paths as they are: separators (``/``, ``\\``), ``..``, control and
    other characters become ``_``, accents are dropped (NFKD), leading dots are removed (no
    hidden files, no ``..``), and a long name is cut to ``max_len`` characters with a short
    hash of the whole name, so that two long names stay distinct. Never empty.
    """
    import hashlib

    raw = str(text)
    ascii_ = unicodedata.normalize("NFKD", raw).encode("ascii", "ignore").decode("ascii")
    name = re.sub(r"\.{2,}", "_", _UNSAFE.sub("_", ascii_)).strip("._") or "unnamed"
    if len(name) > max_len:
        digest = hashlib.sha256(raw.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        name = f"{name[: max_len - 9]}_{digest}"
    return name


def figure_path(folder: str | Path, *parts: object, suffix: str = ".png") -> Path:
    """``folder / "<part1>_<part2>...png"`` with every part through :func:`safe_name`.

    The result is always directly inside ``folder`` (checked), whatever the names hold.
    """
    name = "_".join(safe_name(p) for p in parts if str(p) != "") + suffix
    if os.sep in name or (os.altsep and os.altsep in name) or name.startswith("."):
        raise OutputError(
            f"figure name {name!r} would leave the folder {folder}"
        )  # pragma: no cover
    return Path(folder) / name


def describe(exc: OSError, path: str | Path) -> str:
    """One line for an OS error met while writing ``path``."""
    code = exc.errno
    if code == errno.ENOSPC:
        return f"no space left on the device while writing {path}; free space or write elsewhere"
    if code == errno.EFBIG:
        return (
            f"file size limit reached while writing {path} (ulimit -f); raise the limit or "
            "write a smaller output"
        )
    if code == errno.EDQUOT:
        return f"disk quota exceeded while writing {path}; free space or write elsewhere"
    if code in (errno.EACCES, errno.EPERM):
        return f"permission denied writing {path}; choose a folder you can write to"
    if code == errno.EROFS:
        return f"{path} is on a read-only file system; write elsewhere"
    return f"cannot write {path}: {exc.strerror or exc}"


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISREG(mode):
        return "a file"
    return "not a regular file"


def check_output_file(
    path: str | Path, *, option: str = "output", follow_symlinks: bool | None = None
) -> Path:
    """Check that ``path`` may be written as a file; returns the path to write.

    Accepted: an existing regular file (it will be replaced) or a new name in an existing,
    writable folder. A symbolic link is refused unless ``follow_symlinks`` (then its final
    target is checked and returned). Nothing is created or changed.

    Raises
    ------
    OutputError
        One line naming ``option``, the path and the problem.
    """
    if follow_symlinks is None:
        follow_symlinks = _FOLLOW.get()
    p = Path(os.fspath(path))
    if not str(p) or str(path).endswith(os.sep):
        raise OutputError(f"{option} {str(path)!r} names a folder; give a file name")
    try:
        st: os.stat_result | None = os.lstat(p)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise OutputError(f"{option} {p}: {exc.strerror}") from None
    if st is not None and stat.S_ISLNK(st.st_mode):
        if not follow_symlinks:
            raise OutputError(
                f"{option} {p} is a symbolic link; give a regular file, or add "
                "--follow-symlinks to write to the file it points to"
            )
        p = Path(os.path.realpath(p))
        try:
            st = os.stat(p)
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise OutputError(f"{option} {p}: {exc.strerror}") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        what = _kind(st.st_mode)
        hint = "give a file name" if stat.S_ISDIR(st.st_mode) else "give a regular file"
        raise OutputError(f"{option} {p} is {what}; {hint} (nothing was written)")
    check_not_input(p, option)
    if st is not None and not os.access(p, os.W_OK):
        raise OutputError(f"{option} {p} is read-only; make it writable or write elsewhere")
    parent = p.parent
    if not parent.exists():
        raise OutputError(f"{option} {p}: folder {parent} does not exist; create it first")
    if not parent.is_dir():
        raise OutputError(f"{option} {p}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {p}: folder {parent} is not writable")
    return p


def check_output_dir(path: str | Path, *, option: str = "output folder") -> Path:
    """Check that ``path`` is a writable folder, or can be created as one (nothing is created).

    Raises
    ------
    OutputError
        If ``path`` exists and is not a folder, or the nearest existing folder above it is not
        writable.
    """
    p = Path(os.fspath(path))
    if p.exists() or p.is_symlink():
        try:
            st = os.stat(p)
        except OSError as exc:  # a dangling symlink
            raise OutputError(f"{option} {p}: {exc.strerror}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{option} {p} is {_kind(st.st_mode)}, not a folder; give a folder")
        if not os.access(p, os.W_OK | os.X_OK):
            raise OutputError(f"{option} {p}: folder is not writable")
        return p
    anc = p.parent
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise OutputError(f"{option} {p}: {anc} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {p}: cannot create it, folder {anc} is not writable")
    return p


@contextmanager
def atomic_open(
    path: str | Path,
    mode: str = "w",
    *,
    encoding: str | None = "utf-8",
    newline: str | None = None,
    follow_symlinks: bool | None = None,
    option: str = "output",
) -> Iterator[IO[Any]]:
    """Open a unique temporary next to ``path``; on success fsync and rename it to ``path``.

    Use as ``with atomic_open(p, "w") as fh: fh.write(...)``. ``mode`` is ``"w"`` (text) or
    ``"wb"``. The file gets the permissions a plain ``open`` would give (or the replaced
    file's). On any exception, including ``KeyboardInterrupt``, the temporary is removed, the
    target is untouched, and OS errors are raised as :class:`~biodyn.errors.OutputError`.
    """
    if mode not in ("w", "wb"):
        raise ValueError("atomic_open mode must be 'w' or 'wb'")
    target = check_output_file(path, option=option, follow_symlinks=follow_symlinks)
    try:
        old_mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        old_mode = 0o666 & ~umask
    tmp: str | None = None
    try:
        # the name is bound before the file exists, so an interrupt (SIGINT) that lands just
        # after the file is created still finds it in ``finally`` (mkstemp's name comes back
        # only after the file exists: a SIGINT there left the temporary behind)
        while True:
            tmp = str(target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp")
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _O_BINARY, 0o600)
                break
            except FileExistsError:  # another writer's temporary: never ours to remove
                tmp = None
        kwargs: dict[str, Any] = {} if "b" in mode else {"encoding": encoding, "newline": newline}
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, old_mode)
        os.replace(tmp, target)
        tmp = None
    except OSError as exc:
        if isinstance(exc, OutputError):  # pragma: no cover - OutputError is not an OSError
            raise
        raise OutputError(describe(exc, target)) from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def atomic_write(
    path: str | Path,
    data: str | bytes,
    *,
    follow_symlinks: bool | None = None,
    option: str = "output",
) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` with :func:`atomic_open`."""
    mode = "wb" if isinstance(data, bytes | bytearray) else "w"
    with atomic_open(path, mode, follow_symlinks=follow_symlinks, option=option) as fh:
        fh.write(data)
    return Path(path)
