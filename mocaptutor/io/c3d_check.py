"""Checking a C3D file in Python before ezc3d reads it.

ezc3d is a C++ library. :func:`check_c3d` walks the header and the parameter
section and checks that every count the file declares fits in the bytes it
really has, so that a truncated, random or lying file becomes a
:class:`~mocaptutor.errors.DataError` with a message instead of a huge
allocation, a hang, a silent zero-frame trial or a crash.
"""
from __future__ import annotations

import math
import os
import struct
from dataclasses import dataclass, field


from ..errors import DataError


_PROCESSORS = {84: "Intel", 85: "DEC", 86: "MIPS"}
_MAX_RATE = 1e6  # frames per second; anything above is a corrupt file


@dataclass
class C3DLayout:
    """What :func:`check_c3d` found in a file's header and parameters.

    Attributes
    ----------
    size : int
        File size in bytes.
    processor : str
        ``'Intel'``, ``'DEC'`` or ``'MIPS'``.
    n_points, n_frames : int
        Points per frame and frames, from the header.
    analog_per_frame : int
        Analog samples (all channels) stored with each point frame.
    data_start : int
        Byte offset of the first frame.
    bytes_per_frame : int
    float_data : bool
        True when the data are 4-byte floats (POINT:SCALE < 0).
    params : dict
        ``(GROUP, NAME) -> (type, dims, raw bytes)`` of every parameter.
    """

    size: int
    processor: str
    n_points: int
    n_frames: int
    analog_per_frame: int
    data_start: int
    bytes_per_frame: int
    float_data: bool
    params: dict = field(default_factory=dict)


def _bad(path, msg):
    return DataError(f"{path}: not a readable C3D file: {msg}")


def _scalar(params, key, kind, endian):
    """First value of a numeric parameter, or None."""
    rec = params.get(key)
    if rec is None:
        return None
    typ, dims, raw = rec
    fmt = {1: "b", 2: "h", 4: "f"}.get(typ)
    if fmt is None or len(raw) < abs(typ):
        return None
    if typ == 4 and kind == "DEC":
        return dec_float(raw[:4])
    val = struct.unpack(endian + fmt, raw[: abs(typ)])[0]
    if typ == 2 and kind == "u":
        val &= 0xFFFF
    return val


def dec_float(b: bytes) -> float:
    """A VAX/DEC F single float (4 bytes as stored) as a Python float.

    Its two 16-bit words are in the opposite order to an IEEE little-endian
    float and the exponent is biased by 2 more, hence the division by 4.
    """
    return struct.unpack("<f", b[2:4] + b[0:2])[0] / 4.0


def check_c3d(path) -> C3DLayout:
    """Check that a C3D file's structure is consistent with its size.

    Walks the 512-byte header and every parameter record in Python, without
    reading the frames, and checks: the file is long enough for its header and
    parameter blocks; the processor type is known; each parameter record (name,
    type, dimensions, data) lies inside the parameter blocks; the point and
    analog counts of the header agree with ``POINT:USED`` and ``ANALOG:USED``;
    rates are positive and finite; the frames the header declares fit in the
    bytes after ``DATA_START``.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    C3DLayout

    Raises
    ------
    DataError
        With one line that says what is wrong (empty, truncated, lying counts...).
    """
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            head = f.read(512)
            size = os.fstat(f.fileno()).st_size
            if size == 0:
                raise _bad(path, "the file is empty")
            if len(head) < 512:
                raise _bad(path, f"only {size} bytes, shorter than the 512-byte header")
            pblock = head[0]
            if head[1] != 0x50:
                raise _bad(path, f"byte 2 of the header is {head[1]}, not the C3D key 80")
            if pblock < 2:
                raise _bad(path, f"parameter section at block {pblock}, must be 2 or later")
            pstart = (pblock - 1) * 512
            if pstart + 4 > size:
                raise _bad(path, f"truncated: parameter section at byte {pstart}, file has {size} bytes")
            f.seek(pstart)
            phead = f.read(4)
            n_pblocks, proc = phead[2], phead[3]
            if proc not in _PROCESSORS:
                raise _bad(path, f"unknown processor type {proc} (expected 84, 85 or 86)")
            if proc == 86:
                raise _bad(path, "big-endian (MIPS) C3D files are not supported by ezc3d")
            if n_pblocks == 0:
                raise _bad(path, "the parameter section has 0 blocks")
            pend = pstart + n_pblocks * 512
            if pend > size:
                raise _bad(
                    path,
                    f"truncated: {n_pblocks} parameter blocks end at byte {pend}, "
                    f"file has {size} bytes",
                )
            f.seek(pstart)
            pbytes = f.read(n_pblocks * 512)
    except OSError as exc:
        raise DataError(f"{path}: cannot read: {exc.strerror or exc}") from None

    kind = _PROCESSORS[proc]
    endian = "<"
    params = _walk_parameters(path, pbytes, endian)
    _check_types(path, params)

    w = struct.unpack("<256H", head)
    n_points, analog_total, first, last, data_block = w[1], w[2], w[3], w[4], w[8]
    if kind == "DEC":
        scale = dec_float(head[12:16])
        rate = dec_float(head[20:24])
    else:
        scale = struct.unpack("<f", head[12:16])[0]
        rate = struct.unpack("<f", head[20:24])[0]

    # header first/last are 16-bit; long trials keep the full range in TRIAL.
    start_f = _words(params.get(("TRIAL", "ACTUAL_START_FIELD")))
    end_f = _words(params.get(("TRIAL", "ACTUAL_END_FIELD")))
    if start_f is not None and end_f is not None and end_f >= start_f > 0:
        n_frames = end_f - start_f + 1
    else:
        n_frames = last - first + 1 if last >= first else 0

    if n_frames == 0:
        raise DataError(f"{path}: the file holds 0 frames (header frames {first}-{last}), no trial to read")
    used = _scalar(params, ("POINT", "USED"), "u", endian)
    if used is not None and used != n_points:
        raise _bad(path, f"header says {n_points} points per frame, POINT:USED says {used}")
    p_rate = _scalar(params, ("POINT", "RATE"), kind, endian)
    for label, r in (("header frame rate", rate), ("POINT:RATE", p_rate)):
        if r is not None and not (math.isfinite(r) and 0 < r < _MAX_RATE):
            raise _bad(path, f"{label} is {r!r}, not a positive frame rate")
    a_used = _scalar(params, ("ANALOG", "USED"), "u", endian) or 0
    if a_used:
        a_rate = _scalar(params, ("ANALOG", "RATE"), kind, endian)
        if a_rate is None or not (math.isfinite(a_rate) and 0 < a_rate < _MAX_RATE * 100):
            raise _bad(path, f"ANALOG:RATE is {a_rate!r}, not a positive rate")
        ratio = a_rate / (p_rate or rate)
        if abs(ratio - round(ratio)) > 1e-3 or round(ratio) < 1:
            raise _bad(path, f"analog rate {a_rate:g} is not a multiple of the point rate")
        if a_used * round(ratio) != analog_total:
            raise _bad(
                path,
                f"header says {analog_total} analog samples per frame, ANALOG:USED x rate "
                f"ratio says {a_used} x {round(ratio)}",
            )
    if not math.isfinite(scale) or scale == 0:
        raise _bad(path, f"header point scale is {scale!r}")
    p_scale = _scalar(params, ("POINT", "SCALE"), kind, endian)
    if p_scale is not None and math.isfinite(p_scale) and p_scale != 0 and (p_scale < 0) != (scale < 0):
        raise _bad(path, f"header scale {scale:g} and POINT:SCALE {p_scale:g} disagree on float/integer data")
    float_data = scale < 0
    bpf = (4 * n_points + analog_total) * (4 if float_data else 2)
    if data_block < 1:
        raise _bad(path, "data section at block 0")
    p_start = _scalar(params, ("POINT", "DATA_START"), "u", endian)
    if p_start is not None and p_start != data_block:
        raise _bad(path, f"header says data start at block {data_block}, POINT:DATA_START says {p_start}")
    data_start = (data_block - 1) * 512
    if data_start < pend:
        raise _bad(
            path,
            f"data section (block {data_block}) overlaps the {n_pblocks} parameter blocks "
            f"starting at block {pblock}",
        )
    need = data_start + n_frames * bpf
    if need > size:
        have = max(0, (size - data_start) // bpf) if bpf else 0
        raise _bad(
            path,
            f"truncated: {n_frames} frames of {bpf} bytes need {need} bytes, the file has "
            f"{size} (room for {have} frames)",
        )
    return C3DLayout(size, kind, n_points, n_frames, analog_total, data_start, bpf, float_data, params)


#: Numeric parameters that ezc3d reads for the file's layout: each must be a number with a value.
_LAYOUT_NUMBERS = (("POINT", "USED"), ("POINT", "FRAMES"), ("POINT", "DATA_START"), ("POINT", "SCALE"),
                   ("POINT", "RATE"), ("ANALOG", "USED"), ("ANALOG", "RATE"), ("ANALOG", "GEN_SCALE"))


def _check_types(path, params):
    """Parameter types and dimensions that ezc3d cannot read (it crashes on them).

    - a text (char) parameter with no dimensions: ezc3d expects at least one (the string length);
    - a parameter that gives the layout (``POINT:USED``, ``ANALOG:RATE``, ...) stored as text or
      holding no value.
    """
    for (group, name), (typ, dims, raw) in params.items():
        if typ == -1 and not dims:
            raise _bad(path, f"parameter {group}:{name} is text with 0 dimensions (text needs at least "
                             f"one: its length)")
    for key in _LAYOUT_NUMBERS:
        rec = params.get(key)
        if rec is None:
            continue
        typ, dims, raw = rec
        label = f"{key[0]}:{key[1]}"
        if typ == -1:
            raise _bad(path, f"parameter {label} is stored as text, it must be a number")
        if len(raw) < abs(typ):
            raise _bad(path, f"parameter {label} holds no value (dimensions {dims})")


def _words(rec):
    """A TRIAL:ACTUAL_*_FIELD value (two unsigned 16-bit words) as one int."""
    if rec is None:
        return None
    typ, dims, raw = rec
    if typ != 2 or len(raw) < 4:
        return None
    lo, hi = struct.unpack("<2H", raw[:4])
    return lo + 65536 * hi


def _walk_parameters(path, pb: bytes, endian: str) -> dict:
    """Every parameter record of the section, checked to lie inside it."""
    n = len(pb)
    pos = 4
    groups = {}
    params = {}
    while True:
        if pos >= n:
            break
        if pos + 2 > n:
            if pb[pos] == 0:  # a zero name length in the section's last byte ends it (ezc3d writes this)
                break
            raise _bad(path, f"parameter record at byte {pos} runs past the parameter blocks")
        nch = struct.unpack("b", pb[pos : pos + 1])[0]
        gid = struct.unpack("b", pb[pos + 1 : pos + 2])[0]
        if nch == 0:
            break
        ln = abs(nch)
        op = pos + 2 + ln
        if op + 2 > n:
            raise _bad(path, f"parameter record at byte {pos} runs past the parameter blocks")
        name = pb[pos + 2 : op].decode("latin-1").strip().upper()
        if gid == 0:
            raise _bad(path, f"parameter record {name!r} has group id 0")
        off = struct.unpack(endian + "h", pb[op : op + 2])[0]
        if gid < 0:
            groups[-gid] = name
            body_end = op + 3
            if body_end > n:
                raise _bad(path, f"group {name!r} runs past the parameter blocks")
            body_end += pb[op + 2]
        else:
            if op + 4 > n:
                raise _bad(path, f"parameter {name!r} runs past the parameter blocks")
            typ = struct.unpack("b", pb[op + 2 : op + 3])[0]
            if typ not in (-1, 1, 2, 4):
                raise _bad(path, f"parameter {name!r} has unknown type {typ}")
            nd = pb[op + 3]
            if nd > 7:
                raise _bad(path, f"parameter {name!r} has {nd} dimensions (at most 7)")
            dpos = op + 4 + nd
            if dpos > n:
                raise _bad(path, f"parameter {name!r} runs past the parameter blocks")
            dims = list(pb[op + 4 : dpos])
            count = abs(typ) * (math.prod(dims) if nd else 1)
            if dpos + count + 1 > n:
                raise _bad(
                    path,
                    f"parameter {name!r} declares {count} bytes of data, more than the "
                    f"parameter blocks hold",
                )
            params[(gid, name)] = (typ, dims, pb[dpos : dpos + count])
            body_end = dpos + count + 1 + pb[dpos + count]
        if off == 0:
            break
        nxt = op + off
        if off < 0 or nxt <= pos or nxt < min(body_end, n):
            raise _bad(path, f"parameter record {name!r} points to byte {nxt}, not past itself")
        pos = nxt
    named = {}
    for (gid, name), rec in params.items():
        named[(groups.get(gid, f"GROUP{gid}"), name)] = rec
    return named
