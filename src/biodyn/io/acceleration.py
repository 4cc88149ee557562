"""Plate-acceleration records: one or three axes, read whole or chunk by chunk.

A text record (``.csv``, ``.txt``, ``.tsv``: comma, tab, semicolon or whitespace separated) has the
time in seconds in its first column and one or more acceleration columns in m/s^2; lines starting
with ``#`` are comments and one header line may name the columns (``time_s,ax,ay,az``). A C3D
record is read with ezc3d (optional dependency), one analog channel per axis.

Channels are chosen by name (a header name or a C3D analog label) or by number counted from 1 (the
file's column number, the time being column 1; for C3D the analog channel number). An unknown name
is refused with the available names listed. A record with more than one acceleration column and
no channel named is refused: guessing one is how a triaxial file silently gave the x axis for z.

Uniform sampling is judged with a tolerance tied to the printed precision of the time column: times
written to ``d`` decimals carry a rounding of half a unit of ``10^-d`` each, so intervals may differ
from their median by up to one unit (``10^-d``) and still be uniform (1024, 2048, 2560, 5120 or
12800 Hz written to microseconds pass); anything beyond ``max(10^-d, 1e-3 h)`` is refused as
uneven. A time column that looks like milliseconds (a name such as ``time_ms``, or intervals that
would mean a sample rate under 10 Hz while a rate a thousand times higher is a usual one) is refused
with that guess named.

:class:`AccelerationReader` reads a text record chunk by chunk (the sample rate from the first
chunk, every later chunk checked against it), so a record of any length streams through
:func:`biodyn.vibration.exposure_stream.exposure_stream` in bounded memory;
:func:`read_acceleration` reads a record whole.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import re
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn._validation import api_checks
from biodyn.errors import BiodynError, DataFileError
from biodyn.io.columns import UNIFORM_RTOL, is_number, uneven_sampling, worst_interval
from biodyn.io.columns import printed_decimals as _decimals

__all__ = [
    "AXIS_NAMES",
    "AccelerationReader",
    "AccelerationRecord",
    "read_acceleration",
    "read_axes",
]

FloatArray = NDArray[np.float64]

#: rows per chunk when a record is read chunk by chunk
CHUNK_ROWS = 1 << 16
#: the axis letters of a triaxial record
AXIS_NAMES = ("x", "y", "z")


@dataclass(frozen=True)
class AccelerationRecord:
    """A uniformly sampled plate acceleration along one axis.

    Attributes
    ----------
    time_s : ndarray (n,)
    acceleration_ms2 : ndarray (n,)
    fs_hz : float
        Sample rate.
    source : str
        File path (and channel) or description (``SYNTHETIC ...`` for generated records).
    sha256 : str
        Checksum of the file read ("" for records made in memory).
    """

    time_s: FloatArray
    acceleration_ms2: FloatArray
    fs_hz: float
    source: str = ""
    sha256: str = ""

    @property
    def duration_s(self) -> float:
        """Number of samples over the sample rate."""
        return self.acceleration_ms2.size / self.fs_hz

    @classmethod
    def from_array(
        cls, acceleration_ms2: ArrayLike, fs_hz: float, *, source: str = ""
    ) -> AccelerationRecord:
        """A record from samples and a sample rate (time starts at 0)."""
        a = np.asarray(acceleration_ms2, dtype=float)
        if a.ndim != 1 or a.size < 2:
            raise DataFileError("acceleration must be a 1-D array of at least 2 samples")
        if not np.all(np.isfinite(a)):
            raise DataFileError("acceleration contains NaN or infinite values")
        if not (np.isfinite(fs_hz) and fs_hz > 0):
            raise DataFileError(f"sample rate must be positive; got {fs_hz!r}")
        return cls(np.arange(a.size) / fs_hz, a, float(fs_hz), source)

    def __repr__(self) -> str:
        return (
            f"AccelerationRecord({self.acceleration_ms2.size} samples at {self.fs_hz:g} Hz, "
            f"{self.duration_s:g} s, source={self.source!r})"
        )


def sha256_file(path: Path) -> str:
    """Checksum of a file, read in blocks (a 1 GiB record is never held whole)."""
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _split(line: str, delim: str | None) -> list[str]:
    if delim is None:
        return line.split()
    return [s.strip() for s in next(csv.reader([line], delimiter=delim))]


def _sniff_delimiter(line: str) -> str | None:
    for d in (",", "\t", ";"):
        if d in line:
            return d
    return None


class AccelerationReader:
    """A text acceleration record opened for reading chunk by chunk.

    Parameters
    ----------
    path : str or Path
    channels : sequence of str, optional
        The columns to read, each a header name or a column number from 1 (the time is column 1).
        Default: the one acceleration column of a two-column record.
    chunk_rows : int
        Rows per chunk.

    Attributes
    ----------
    names : list of str
        The file's column names (``column 1``... without a header).
    columns : list of int
        0-based indices of the chosen columns; ``labels`` their names.
    fs_hz : float
        Sample rate from the first chunk.
    """

    def __init__(
        self,
        path: str | Path,
        channels: Sequence[str] | None = None,
        *,
        chunk_rows: int = CHUNK_ROWS,
    ) -> None:
        self.path = p = Path(path)
        if not p.is_file():
            raise DataFileError(f"acceleration file {p} does not exist")
        self.chunk_rows = int(chunk_rows)
        try:
            self._fh: TextIO = p.open(newline="", encoding="utf-8")
        except OSError as exc:
            raise DataFileError(f"cannot read acceleration file {p}: {exc}") from None
        try:
            self._setup(channels)
        except BaseException:
            self._fh.close()
            raise

    def _setup(self, channels: Sequence[str] | None) -> None:
        p = self.path
        try:
            first, header = self._first_rows()
        except (OSError, UnicodeDecodeError) as exc:
            raise DataFileError(f"cannot read acceleration file {p}: {exc}") from None
        ncol = len(_split(first[0], self._delim))
        if ncol < 2:
            raise DataFileError(f"{p}: need at least two columns (time s, acceleration m/s^2)")
        self.names = (
            header if header and len(header) == ncol else [f"column {i + 1}" for i in range(ncol)]
        )
        self.columns = self._choose(channels)
        self.labels = [self.names[c] for c in self.columns]
        self._pending = first
        self._decimals = max(_decimals(_split(r, self._delim)[0]) for r in first[:1000])
        self._n_read = 0
        t = self._parse(first)[:, 0]
        if t.size < 2:
            raise DataFileError(f"{p}: fewer than 2 samples")
        self._check_time_unit(t)
        self.fs_hz = (t.size - 1) / (t[-1] - t[0]) if t[-1] > t[0] else float("nan")
        self._h = 1.0 / self.fs_hz
        self._t0 = float(t[0])

    # -- set-up ------------------------------------------------------------------------------
    def _first_rows(self) -> tuple[list[str], list[str] | None]:
        header: list[str] | None = None
        self._delim: str | None = None
        self._lineno = 0
        for line in self._fh:
            self._lineno += 1
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            self._delim = _sniff_delimiter(s)
            fields = _split(s, self._delim)
            if not all(is_number(f) for f in fields if f):
                header = fields
                rows = self._read_lines()
            else:
                self._linenos = [self._lineno]
                rows = [s, *self._read_lines(self.chunk_rows - 1)]
                self._linenos += self._more_linenos
            break
        else:
            rows = []
        if not rows:
            raise DataFileError(f"{self.path}: no numeric rows")
        return rows, header

    def _read_lines(self, limit: int | None = None) -> list[str]:
        """Up to ``limit`` (default chunk_rows) data lines, their file line numbers kept.

        Comment and blank lines do not count: a chunk of them alone is not the end of the file."""
        out: list[str] = []
        nums: list[int] = []
        limit = self.chunk_rows if limit is None else limit
        more = True
        while more and len(out) < limit:
            more = False
            for line in itertools.islice(self._fh, limit - len(out)):
                more = True
                self._lineno += 1
                s = line.strip()
                if s and not s.startswith("#"):
                    out.append(s)
                    nums.append(self._lineno)
        self._more_linenos = nums
        if not hasattr(self, "_linenos") or not self._linenos:
            self._linenos = nums
        return out

    def _choose(self, channels: Sequence[str] | None) -> list[int]:
        ncol = len(self.names)
        listing = ", ".join(f"{i + 1}: {n}" for i, n in enumerate(self.names))
        if channels is None:
            if ncol == 2:
                return [1]
            raise DataFileError(
                f"{self.path} has {ncol - 1} acceleration columns ({listing}); choose one with "
                "--channel NAME|N (channel=...), or all three axes with --axes x,y,z"
            )
        out = []
        for ch in channels:
            c = str(ch).strip()
            if c in self.names:
                idx = self.names.index(c)
            elif c.lower() in [n.lower() for n in self.names]:
                idx = [n.lower() for n in self.names].index(c.lower())
            elif c.lstrip("+-").isdigit():
                num = int(c)
                if not 1 <= num <= ncol:
                    raise DataFileError(
                        f"{self.path}: column {num} does not exist; columns count from 1 ({listing})"
                    )
                idx = num - 1
            else:
                raise DataFileError(f"{self.path} has no column {c!r}; columns are {listing}")
            if idx == 0:
                raise DataFileError(
                    f"{self.path}: column 1 ({self.names[0]}) is the time; choose an acceleration "
                    f"column ({listing})"
                )
            out.append(idx)
        return out

    def _check_time_unit(self, t: FloatArray) -> None:
        name = self.names[0].lower()
        if re.search(r"(^|[^a-z])(ms|msec|millisec\w*)([^a-z]|$)", name):
            raise DataFileError(
                f"{self.path}: the time column {self.names[0]!r} looks like milliseconds; biodyn "
                "reads time in seconds: divide it by 1000 (and rename it time_s)"
            )
        dt = np.diff(t)
        if dt.size and np.all(dt > 0):
            fs = 1.0 / float(np.median(dt))
            # under 10 Hz, a thousand times higher stays under 1e4 Hz: no upper bound to test
            if fs < 10.0 and 1000.0 * fs >= 100.0:
                raise DataFileError(
                    f"{self.path}: the time column looks like milliseconds (intervals of "
                    f"{1 / fs:g} give {fs:g} Hz if seconds, {1000 * fs:g} Hz if milliseconds); "
                    "biodyn reads time in seconds: divide it by 1000"
                )

    # -- reading -----------------------------------------------------------------------------
    def _parse(self, lines: list[str]) -> FloatArray:
        cols = [0, *self.columns]
        try:  # numpy's compiled parser; the slow path below only to name the bad line
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                out = np.loadtxt(lines, delimiter=self._delim, usecols=cols, ndmin=2, comments=None)
            if out.shape == (len(lines), len(cols)):
                return out
        except (ValueError, IndexError, UserWarning):
            pass
        need = max(cols) + 1
        out = np.empty((len(lines), len(cols)))
        for i, line in enumerate(lines):
            r = _split(line, self._delim)
            n = self._linenos[i]
            if len(r) < need:
                raise DataFileError(f"{self.path}, line {n}: has {len(r)} columns; need {need}")
            try:
                out[i] = [float(r[c]) for c in cols]
            except ValueError:
                raise DataFileError(
                    f"{self.path}, line {n}: not a number: {','.join(r[c] for c in cols)!r}"
                ) from None
        return out

    def _check(self, data: FloatArray, prev_t: float | None) -> None:
        t = data[:, 0]
        if not np.all(np.isfinite(data)):
            raise DataFileError(f"{self.path}: NaN or infinite values near row {self._n_read + 1}")
        dt = np.diff(t) if prev_t is None else np.diff(np.concatenate([[prev_t], t]))
        if np.any(dt <= 0):
            i = int(np.argmax(dt <= 0)) + (1 if prev_t is None else 0)
            raise DataFileError(
                f"{self.path}, line {self._linenos[i]}: time must increase; it does not"
            )
        self._t_last = float(t[-1])
        why = uneven_sampling(dt, self._h, 10.0 ** (-self._decimals), UNIFORM_RTOL)
        if why is not None:
            i = worst_interval(dt, self._h)
            j = i + (0 if prev_t is not None else 1)  # the row that ends the worst interval
            t_a = prev_t if (prev_t is not None and i == 0) else float(t[j - 1])
            raise DataFileError(
                f"{self.path}, line {self._linenos[j]}: {why}: the worst interval is "
                f"{dt[i]:.6g} s, from {t_a:.9g} to {t[j]:.9g} s; resample the record to a "
                "constant rate first"
            )

    def chunks(self) -> Iterator[FloatArray]:
        """Chunks of shape ``(m, len(columns))`` (accelerations only), in order, each checked."""
        prev_t: float | None = None
        rows = self._pending
        self._pending = []
        try:
            while rows:
                data = self._parse(rows)
                self._check(data, prev_t)
                prev_t = float(data[-1, 0])
                self._n_read += data.shape[0]
                yield data[:, 1:]
                self._linenos = []
                rows = self._read_lines()
        finally:
            self._fh.close()

    def close(self) -> None:
        """Close the file."""
        self._fh.close()

    def fs_whole(self) -> float:
        """Sample rate from the first and last times of the whole record (after reading it)."""
        return (self._n_read - 1) / (self._t_last - self._t0)

    @property
    def n_samples(self) -> int:
        """Samples read so far."""
        return self._n_read

    def sha256(self) -> str:
        """Checksum of the file."""
        return sha256_file(self.path)

    def __enter__(self) -> AccelerationReader:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


@api_checks(model=(), paths={"path": ()})
def read_acceleration(path: str | Path, *, channel: str | int | None = None) -> AccelerationRecord:
    """Read one plate-acceleration channel whole: a text column or a C3D analog channel.

    Parameters
    ----------
    path : str or Path
        Text record (time s, then acceleration columns in m/s^2; ``#`` comments and one header
        line allowed) or ``.c3d`` (ezc3d, optional dependency; the file's units must be m/s^2).
    channel : str or int, optional
        A column name or number from 1 (text; the time is column 1), or a C3D analog label or
        number from 1. Default: the only acceleration column or channel (a C3D channel whose
        label contains "acc" if there is one such).

    Raises
    ------
    DataFileError
        Unreadable file, text in numbers, unknown channel (names listed), several channels and
        none chosen, non-uniform sampling, a time column that looks like milliseconds.
    """
    p = Path(path)
    if p.suffix.lower() == ".c3d":
        return read_c3d_channels(p, None if channel is None else [str(channel)])[0]
    with AccelerationReader(p, None if channel is None else [str(channel)]) as reader:
        a = np.concatenate(list(reader.chunks()))[:, 0]
    fs = reader.fs_whole()
    t = reader._t0 + np.arange(a.size) / fs
    return AccelerationRecord(
        t, a, fs, f"{p}:{reader.labels[0]}" if len(reader.names) > 2 else str(p), sha256_file(p)
    )


def axis_channels(names: Sequence[str], axes: Sequence[str], what: str) -> list[str]:
    """The channel of each axis letter among ``names``: ``x``, ``ax``, ``acc_x``, ``accel x`` ..."""
    norm = [re.sub(r"[\s_\-.]|\(.*?\)|\[.*?\]", "", n.lower()) for n in names]
    out = []
    for axis in axes:
        hits = [
            names[i]
            for i, n in enumerate(norm)
            if i > 0
            and n in (axis, f"a{axis}", f"acc{axis}", f"accel{axis}", f"acceleration{axis}")
        ]
        if len(hits) != 1:
            raise DataFileError(
                f"{what}: {'no' if not hits else 'more than one'} column for axis {axis} "
                f"(columns: {', '.join(names)}); name the three with --channel X,Y,Z"
            )
        out.append(hits[0])
    return out


def read_axes(
    path: str | Path, axes: Sequence[str] = AXIS_NAMES, channels: Sequence[str] | None = None
) -> dict[str, AccelerationRecord]:
    """Read several axes of one record whole: ``{axis: AccelerationRecord}``.

    ``channels`` names (or numbers) the channel of each axis in order; without it each axis
    letter is looked up among the column names (``x``, ``ax``, ``acc_x``...).
    """
    p = Path(path)
    bad = [a for a in axes if a not in AXIS_NAMES]
    if bad or len(set(axes)) != len(axes) or not axes:
        raise BiodynError(f"axes must be distinct letters among x, y, z; got {','.join(axes)}")
    if channels is not None and len(channels) != len(axes):
        raise BiodynError(
            f"give one channel per axis: {len(axes)} axes ({','.join(axes)}), {len(channels)} channels"
        )
    if p.suffix.lower() == ".c3d":
        if channels is None:
            channels = axis_channels(["time", *c3d_labels(p)], axes, str(p))
        recs = read_c3d_channels(p, list(channels))
        return dict(zip(axes, recs, strict=True))
    if channels is None:
        probe = AccelerationReader(p, ["2"], chunk_rows=2)
        probe.close()
        channels = axis_channels(probe.names, axes, str(p))
    with AccelerationReader(p, list(channels)) as reader:
        data = np.concatenate(list(reader.chunks()))
    fs = reader.fs_whole()
    t = reader._t0 + np.arange(data.shape[0]) / fs
    sha = sha256_file(p)
    return {
        a: AccelerationRecord(t, data[:, i].copy(), fs, f"{p}:{reader.labels[i]}", sha)
        for i, a in enumerate(axes)
    }


# ---------------------------------------------------------------------------- C3D
def c3d_labels(p: Path) -> list[str]:
    """The analog labels of a C3D file (its parameter section alone is read)."""
    from biodyn.io.c3d_analog import C3DAnalogReader

    return C3DAnalogReader(p, []).labels


def c3d_reader(p: Path, channels: Sequence[str] | None) -> Any:
    """A :class:`biodyn.io.c3d_analog.C3DAnalogReader` of the chosen analog channels (by label
    or number from 1; default the one channel, or the one whose label contains "acc")."""
    from biodyn.io.c3d_analog import C3DAnalogReader

    labels = c3d_labels(p)
    if not labels:
        raise DataFileError(f"C3D file {p} has no analog channels")
    listing = ", ".join(f"{i + 1}: {s}" for i, s in enumerate(labels))
    if channels is None:
        acc = [i for i, s in enumerate(labels) if "acc" in s.lower()]
        if len(labels) == 1:
            idxs = [0]
        elif len(acc) == 1:
            idxs = [acc[0]]
        else:
            raise DataFileError(
                f"C3D file {p} has analog channels {listing}; name one with --channel"
            )
    else:
        idxs = []
        for channel in channels:
            if channel in labels:
                idxs.append(labels.index(channel))
            elif str(channel).strip().lstrip("+-").isdigit():
                # a channel number counts from 1, as C3D's FORCE_PLATFORM:CHANNEL and --plate do
                num = int(channel)
                if not 1 <= num <= len(labels):
                    raise DataFileError(
                        f"C3D file {p}: analog channel {num} does not exist; channels count "
                        f"from 1 ({listing})"
                    )
                idxs.append(num - 1)
            else:
                raise DataFileError(
                    f"C3D file {p} has no analog channel {channel!r}; has {listing}"
                )
    return C3DAnalogReader(p, idxs)


def read_c3d_channels(p: Path, channels: Sequence[str] | None) -> list[AccelerationRecord]:
    """C3D analog channels as records (by label or number from 1; default the one channel).

    Read by biodyn's own C3D reader (:mod:`biodyn.io.c3d_analog`, block by block, the chosen
    channels only; equal to ezc3d's values, tested), so no optional package is needed."""
    rd = c3d_reader(p, channels)
    parts = list(rd.chunks())
    data = np.concatenate(parts) if parts else np.zeros((0, len(rd.indices)))
    sha = sha256_file(p)
    out = []
    for k, idx in enumerate(rd.indices):
        a = np.ascontiguousarray(data[:, k])
        if a.size < 2 or not np.all(np.isfinite(a)):
            raise DataFileError(
                f"C3D file {p}: channel {rd.labels[idx]} has NaN/inf or < 2 samples"
            )
        out.append(AccelerationRecord(np.arange(a.size) / rd.fs_hz, a, rd.fs_hz,
                                      f"{p}:{rd.labels[idx]}", sha))  # fmt: skip
    return out
