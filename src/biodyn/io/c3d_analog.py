"""C3D analog channels read chunk by chunk, without ezc3d and without holding the record.

ezc3d (the reader of :mod:`biodyn.io.c3d`) reads a whole C3D file at once, every 3D point and
analog sample of it, as float64: about 8 bytes per stored value, plus the file's own (measured in
docs/exposure.md). An exposure needs one to three analog channels of a record that may last a
shift, so :class:`C3DAnalogReader` parses the C3D header and parameter section itself (the
format of c3d.org's "The C3D File Format: A Technical User Guide") and reads the data section a
block of frames at a time, keeping only the analog channels asked for:

- header (first 512-byte block): parameter block, points per frame, analog values per frame,
  first and last frame, the POINT scale (negative: floating-point data), the data start block,
  analog samples per frame;
- parameter section: processor type (84 Intel, 85 DEC, 86 MIPS: byte order and float format),
  then the groups and parameters (``ANALOG:USED``, ``LABELS``, ``RATE``, ``SCALE``, ``OFFSET``,
  ``GEN_SCALE``, ``FORMAT``, ``POINT:DATA_START``, ``POINT:FRAMES``);
- data: per frame ``4 x points`` values then ``samples x channels`` analog values (16-bit integers,
  signed or ``UNSIGNED``, or 32-bit floats), each analog value
  ``(raw - OFFSET) x SCALE x GEN_SCALE``, as ezc3d returns it (tested against ezc3d on integer,
  floating-point, DEC and big-endian files).

Memory: one block of frames (``chunk_frames``, default 4096) at a time, whatever the record's
length.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biodyn.errors import DataFileError

__all__ = ["C3DAnalogReader", "c3d_parameters", "check_offsets"]

FloatArray = NDArray[np.float64]
_INTEL, _DEC, _MIPS = 84, 85, 86


def _floats(raw: bytes, proc: int) -> NDArray[np.float32]:
    """32-bit floats of the file's processor (DEC: words swapped, exponent 2 higher)."""
    b = np.frombuffer(raw, dtype=np.uint8)
    if proc == _MIPS:
        return b.view(">f4").astype(np.float32)
    if proc == _DEC:
        q = b.reshape(-1, 4)[:, [2, 3, 0, 1]].copy()
        return (q.reshape(-1).view("<f4") / np.float32(4.0)).astype(np.float32)
    return b.view("<f4").astype(np.float32)


def _int16(raw: bytes, proc: int, unsigned: bool = False) -> NDArray[Any]:
    code = "u2" if unsigned else "i2"
    return np.frombuffer(raw, dtype=(">" if proc == _MIPS else "<") + code)


def c3d_parameters(path: str | Path) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """The header fields and the parameters (``{GROUP: {NAME: value}}``) of a C3D file."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            head = fh.read(512)
            if len(head) < 512 or head[1] != 0x50:
                raise DataFileError(f"{p} is not a C3D file (no C3D header)")
            fh.seek((head[0] - 1) * 512)
            start = fh.read(4)
            if len(start) < 4:
                raise DataFileError(f"C3D file {p} is truncated (no parameter section)")
            proc = start[3]
            if proc not in (_INTEL, _DEC, _MIPS):
                raise DataFileError(f"C3D file {p}: unknown processor type {proc}")
            body = fh.read(max(start[2], 1) * 512 - 4)
    except OSError as exc:
        raise DataFileError(f"cannot read C3D file {p}: {exc}") from None
    w = _int16(head[:24], proc)
    header = {
        "processor": proc,
        "points": int(w[1]),
        "analog_per_frame": int(w[2]),
        "first_frame": int(w[3]) & 0xFFFF,
        "last_frame": int(w[4]) & 0xFFFF,
        "point_scale": float(_floats(head[12:16], proc)[0]),
        "data_start": int(w[8]) & 0xFFFF,
        "samples_per_frame": int(w[9]),
        "frame_rate": float(_floats(head[20:24], proc)[0]),
    }
    return header, _parse(body, proc, p)


def _parse(body: bytes, proc: int, p: Path) -> dict[str, dict[str, Any]]:
    groups: dict[int, str] = {}
    params: dict[int, dict[str, Any]] = {}
    i = 0
    end = ">" if proc == _MIPS else "<"
    while i + 2 <= len(body):
        nchar, gid = struct.unpack("bb", body[i : i + 2])
        if nchar == 0:
            break
        name = body[i + 2 : i + 2 + abs(nchar)].decode("latin-1").strip().upper()
        j = i + 2 + abs(nchar)
        try:
            (offset,) = struct.unpack(end + "h", body[j : j + 2])
            if gid < 0:
                groups[-gid] = name
            else:
                params.setdefault(gid, {})[name] = _value(body, j + 2, proc, end)
        except (struct.error, ValueError, IndexError):
            raise DataFileError(
                f"C3D file {p}: its parameter section ends inside {name!r} (the file is "
                "truncated, or the section's header counts too few 512-byte blocks)"
            ) from None
        if offset <= 0:
            break
        i = j + offset
    if not groups:
        raise DataFileError(f"C3D file {p} has no parameter groups")
    return {groups[g]: params.get(g, {}) for g in groups}


def _value(body: bytes, k: int, proc: int, end: str) -> Any:
    (typ,), ndim = struct.unpack("b", body[k : k + 1]), body[k + 1]
    dims = list(body[k + 2 : k + 2 + ndim])
    k += 2 + ndim
    count = int(np.prod(dims)) if dims else 1
    size = abs(typ) * count
    raw = body[k : k + size]
    if len(raw) < size:
        raise ValueError("the value runs past the parameter section")
    if typ == -1:  # characters: dims[0] the length of each string
        if not dims:
            return [raw.decode("latin-1").rstrip()]
        n = dims[0]
        if n == 0 or not raw:
            return []
        return [raw[s : s + n].decode("latin-1").rstrip() for s in range(0, len(raw), n)]
    if typ == 1:
        return np.frombuffer(raw, dtype=np.uint8).astype(float)
    if typ == 2:
        return _int16(raw, proc).astype(float)
    return _floats(raw, proc).astype(float)


class C3DAnalogReader:
    """Chunks of chosen analog channels of a C3D file, in m/s^2 as stored (scaled as ezc3d).

    Parameters
    ----------
    path : path
    indices : sequence of int
        Analog channel indices from 0 (:meth:`labels` gives their names).
    chunk_frames : int
        Frames per block read (each ``samples_per_frame`` analog samples).
    """

    def __init__(self, path: str | Path, indices: Sequence[int], *, chunk_frames: int = 4096):
        self.path = Path(path)
        self.header, self.params = c3d_parameters(self.path)
        an = self.params.get("ANALOG", {})
        self.labels = [str(s) for s in an.get("LABELS", [])]
        used = int(_first(an.get("USED"), len(self.labels)))
        self.labels = self.labels[:used]
        h = self.header
        self.spf = max(h["samples_per_frame"], 1)
        if used * self.spf != h["analog_per_frame"] and h["analog_per_frame"]:
            self.spf = h["analog_per_frame"] // max(used, 1)
        self.n_analog = used
        rate = _first(an.get("RATE"), h["frame_rate"] * self.spf)
        self.fs_hz = float(rate)
        gen = float(_first(an.get("GEN_SCALE"), 1.0))
        scale = _per_channel(an.get("SCALE"), used, 1.0)
        offset = _per_channel(an.get("OFFSET"), used, 0.0)
        self.indices = list(indices)
        missing = [i for i in self.indices if not 0 <= i < len(self.labels)]
        if missing:
            raise DataFileError(
                f"C3D file {self.path}: no analog channel {missing[0]} (channels count from 0 "
                f"here, {len(self.labels)} labelled of ANALOG:USED {used})"
            )
        check_offsets(self.path, [self.labels[i] for i in self.indices], offset[self.indices])
        self.scale = (scale * gen)[self.indices]
        self.offset = offset[self.indices]
        self.floating = h["point_scale"] < 0
        fmt = an.get("FORMAT", ["SIGNED"])
        self.unsigned = bool(fmt) and str(fmt[0]).strip().upper() == "UNSIGNED"
        word = 4 if self.floating else 2
        self.point_bytes = 4 * h["points"] * word
        self.frame_bytes = self.point_bytes + used * self.spf * word
        self.word = word
        start = int(_first(self.params.get("POINT", {}).get("DATA_START"), h["data_start"]))
        self.data_offset = (start - 1) * 512
        self.n_frames = self._frames()
        self.chunk_frames = int(chunk_frames)

    def _frames(self) -> int:
        """Frames in the record: ``TRIAL:ACTUAL_START/END_FIELD`` (32-bit, long records), else
        ``POINT:FRAMES`` (a 16-bit word, read unsigned), else the header's first and last frame;
        the 16-bit sentinel 65535 means "more", and then the whole frames in the file count. A
        file shorter than its count is refused as truncated (never read in part)."""
        h = self.header
        size = self.path.stat().st_size - self.data_offset
        in_file = max(size, 0) // self.frame_bytes if self.frame_bytes else 0
        trial = self.params.get("TRIAL", {})
        start, end = trial.get("ACTUAL_START_FIELD"), trial.get("ACTUAL_END_FIELD")
        if start is not None and end is not None and len(start) >= 2 and len(end) >= 2:
            lo = lambda w: int(w) & 0xFFFF  # noqa: E731 - a 16-bit word, unsigned
            n = lo(end[0]) + 65536 * lo(end[1]) - (lo(start[0]) + 65536 * lo(start[1])) + 1
        else:
            counted = _first(self.params.get("POINT", {}).get("FRAMES"), None)
            if counted is None:
                counted = h["last_frame"] - h["first_frame"] + 1
            n = int(counted) & 0xFFFF if counted < 0 else int(counted)
            if n == 0xFFFF:  # the 16-bit count overflowed: the frames the file holds
                n = int(in_file) - self._padding(int(in_file))
        pad = 512 // self.frame_bytes + 1 if self.frame_bytes else 0
        if n < in_file - pad:  # more data than the count and its block padding
            raise DataFileError(
                f"C3D file {self.path}: its parameters count {n} frames but the data section "
                f"holds {in_file}: a 16-bit frame count that wrapped? (a record over 65,535 "
                "frames needs TRIAL:ACTUAL_START_FIELD and ACTUAL_END_FIELD, or POINT:FRAMES "
                "65535)"
            )
        if n > in_file:
            raise DataFileError(
                f"C3D file {self.path} is truncated: its parameters count {n} frames, the data "
                f"section holds {in_file}"
            )
        return n

    def _padding(self, in_file: int) -> int:
        """Whole frames of zero bytes at the end that fit in the file's last 512-byte block: the
        padding a writer adds to fill the block, not data (a count of 65535 does not say)."""
        k_max = min(in_file, 511 // self.frame_bytes)
        if k_max == 0:
            return 0
        with self.path.open("rb") as fh:
            fh.seek(self.data_offset + (in_file - k_max) * self.frame_bytes)
            tail = np.frombuffer(fh.read(k_max * self.frame_bytes), dtype=np.uint8)
        zero: NDArray[np.bool_] = ~np.any(tail.reshape(k_max, self.frame_bytes), axis=1)
        k = 0
        while k < k_max and zero[k_max - 1 - k]:
            k += 1
        return k

    @property
    def n_samples(self) -> int:
        """Analog samples per channel."""
        return self.n_frames * self.spf

    def chunks(self) -> Iterator[FloatArray]:
        """Blocks ``(samples, len(indices))`` of the scaled analog values, in order."""
        proc = self.header["processor"]
        with self.path.open("rb") as fh:
            fh.seek(self.data_offset)
            left = self.n_frames
            while left > 0:
                m = min(self.chunk_frames, left)
                raw = fh.read(m * self.frame_bytes)
                if len(raw) < m * self.frame_bytes:
                    raise DataFileError(f"C3D file {self.path} is truncated in its data section")
                left -= m
                frames = np.frombuffer(raw, dtype=np.uint8).reshape(m, self.frame_bytes)
                block = frames[:, self.point_bytes :].reshape(-1).tobytes()
                if self.floating:
                    vals = _floats(block, proc).astype(float)
                else:
                    vals = _int16(block, proc, self.unsigned).astype(float)
                vals = vals.reshape(m * self.spf, self.n_analog)[:, self.indices]
                yield (vals - self.offset) * self.scale


def check_offsets(path: Path, labels: Sequence[str], offsets: Any) -> None:
    """Refuse a channel with a negative ``ANALOG:OFFSET``: ezc3d subtracts its absolute value
    (measured: raw 100, OFFSET -3 gives 97 x SCALE), the C3D guide the value itself (103 x SCALE),
    so the two readers would give different accelerations; no number is better than a wrong one."""
    bad = [f"{lab} ({int(o)})" for lab, o in zip(labels, np.asarray(offsets), strict=True) if o < 0]
    if bad:
        raise DataFileError(
            f"C3D file {path}: channel {', '.join(bad)} has a negative ANALOG:OFFSET, whose sign "
            "C3D readers disagree on (ezc3d subtracts its absolute value); rewrite the channel "
            "with offset 0 (or a positive offset) to use it"
        )


def _first(v: Any, default: Any) -> Any:
    if v is None:
        return default
    try:
        return float(np.asarray(v, dtype=float).reshape(-1)[0])
    except (IndexError, ValueError, TypeError):
        return default


def _per_channel(v: Any, n: int, default: float) -> FloatArray:
    a = np.full(n, default)
    if v is not None:
        vals = np.asarray(v, dtype=float).reshape(-1)[:n]
        a[: vals.size] = vals
    return a
