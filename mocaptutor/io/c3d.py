"""C3D files in and out, with ezc3d.

Reading gives a :class:`~mocaptutor.trial.Trial`: captured markers (and the
virtual points a capture program such as Vicon Nexus stored with them) go to
``trial.markers``; points that the file lists as model outputs (``POINT:ANGLES``,
``FORCES``, ``MOMENTS``, ``POWERS``, ...) go to ``trial.outputs``.

ezc3d is a C++ library. Before a file is handed to it, :func:`check_c3d` walks
the header and the parameter section in Python and checks that every count the
file declares fits in the bytes it really has, so that a truncated, random or
lying file becomes a :class:`~mocaptutor.errors.DataError` with a message
instead of a huge allocation, a silent zero-frame trial or a crash.

Writing (:func:`write_trial`, :func:`write_c3d`) always goes through
:mod:`mocaptutor.io.safe`: a temporary file in the output's directory is
renamed into place, and an output that is one of the inputs is refused.
"""
from __future__ import annotations

import math
import os
import re
import struct
from dataclasses import dataclass, field

import numpy as np

from ..errors import DataError
from ..trial import Event, Trial, normalize_units, unit_scale
from .safe import atomic_output

#: POINT parameters whose labels are model outputs rather than positions.
OUTPUT_GROUPS = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")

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
        return _dec_float(raw[:4])
    val = struct.unpack(endian + fmt, raw[: abs(typ)])[0]
    if typ == 2 and kind == "u":
        val &= 0xFFFF
    return val


def _dec_float(b: bytes) -> float:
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

    w = struct.unpack("<256H", head)
    n_points, analog_total, first, last, data_block, analog_spf = (
        w[1], w[2], w[3], w[4], w[8], w[9],
    )
    if kind == "DEC":
        scale = _dec_float(head[12:16])
        rate = _dec_float(head[20:24])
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


# --------------------------------------------------------------------------- reading


def read_c3d(path, units: str | None = None) -> Trial:
    """Read a C3D file into a Trial.

    Parameters
    ----------
    path : str or os.PathLike
    units : str, optional
        Convert the marker positions to these units (``'mm'``, ``'cm'``,
        ``'m'``, ``'in'``). Model outputs are never converted.

    Returns
    -------
    Trial
        ``markers`` name -> (F, 3) positions; gaps (NaN, negative residual or a
        point that is exactly (0, 0, 0)) are NaN. Subject prefixes such as
        ``SteveWalk:`` are stripped from the labels and kept on ``prefix``.
        ``outputs`` name -> (F, 3) for points listed in POINT:ANGLES, FORCES,
        MOMENTS, POWERS... ``subject`` holds the numeric PROCESSING parameters,
        ``events`` the EVENT group (times in seconds as stored in the file,
        i.e. counted from the start of the capture: the event is at frame
        number ``round(time * rate) + 1``).

    Raises
    ------
    DataError
        The file is missing, empty, truncated or inconsistent.

    Examples
    --------
    >>> trial = read_c3d("data/real/btk_pig_lowerbody/PiG_Motion3_FF.c3d")  # doctest: +SKIP
    >>> trial.rate, trial.units, trial.first_frame                          # doctest: +SKIP
    (100.0, 'mm', 725)
    """
    import ezc3d

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise DataError(f"{path}: no such file")
    check_c3d(path)
    try:
        c = ezc3d.c3d(path)
    except Exception as exc:  # ezc3d raises RuntimeError, OSError, ValueError...
        raise DataError(f"{path}: ezc3d could not read it: {exc}") from None
    try:
        return _trial_from_ezc3d(c, path, units)
    except DataError:
        raise
    except (KeyError, ValueError, IndexError, TypeError) as exc:
        raise DataError(f"{path}: unexpected C3D content: {exc}") from None


def _param(c, group, name, default=None):
    try:
        return c["parameters"][group][name]["value"]
    except KeyError:
        return default


def _strings(v) -> list:
    if v is None:
        return []
    if isinstance(v, str):
        return [v]
    return [str(s) for s in v]


def point_labels(c) -> list:
    """All point labels of an ezc3d object, LABELS then LABELS2, LABELS3..., stripped."""
    labels = _strings(_param(c, "POINT", "LABELS", []))
    k = 2
    while True:
        more = _param(c, "POINT", f"LABELS{k}")
        if more is None:
            break
        labels += _strings(more)
        k += 1
    return [s.strip() for s in labels]


def _prefixes(c, labels) -> list:
    """Subject label prefixes declared in SUBJECTS, or one common ``name:`` prefix."""
    declared = [p.strip() for p in _strings(_param(c, "SUBJECTS", "LABEL_PREFIXES", [])) if p.strip()]
    if declared:
        return declared
    with_colon = [s for s in labels if ":" in s]
    if with_colon and len(with_colon) == len([s for s in labels if s]):
        heads = {s.split(":", 1)[0] + ":" for s in with_colon}
        if len(heads) == 1:
            return list(heads)
    return []


def _strip(label, prefixes):
    for p in prefixes:
        if label.startswith(p):
            return label[len(p) :]
    return label


def _unique(names):
    seen = {}
    out = []
    for i, n in enumerate(names):
        n = n or f"point{i + 1}"
        base = n
        k = 2
        while n in seen:
            n = f"{base}_{k}"
            k += 1
        seen[n] = True
        out.append(n)
    return out


def _first_frame(c) -> int:
    v = _param(c, "TRIAL", "ACTUAL_START_FIELD")
    if v is not None and len(v) >= 2:
        ff = int(v[0]) % 65536 + 65536 * (int(v[1]) % 65536)
        if ff > 0:
            return ff
    return int(c["header"]["points"]["first_frame"]) + 1


def _trial_from_ezc3d(c, path, units) -> Trial:
    labels = point_labels(c)
    pts = np.asarray(c["data"]["points"], dtype=float)
    n_pts = pts.shape[1]
    if len(labels) < n_pts:
        labels += [""] * (n_pts - len(labels))
    labels = labels[:n_pts]
    prefixes = _prefixes(c, labels)
    names = _unique([_strip(s, prefixes) for s in labels])

    output_labels = set()
    groups = set(OUTPUT_GROUPS)
    for g in _strings(_param(c, "POINT", "TYPE_GROUPS", [])):
        g = g.strip().upper()
        if g and isinstance(_param(c, "POINT", g), list):
            groups.add(g)
    for g in groups:
        for s in _strings(_param(c, "POINT", g, [])):
            output_labels.add(_strip(s.strip(), prefixes))

    try:
        res = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)[0]
    except (KeyError, IndexError):
        res = np.zeros(pts.shape[1:])
    xyz = pts[:3]
    missing = np.isnan(xyz).any(axis=0) | (res < 0) | np.all(xyz == 0, axis=0)  # (P, F)

    markers, outputs = {}, {}
    for i, name in enumerate(names):
        a = np.asfortranarray(xyz[:, i, :].T)  # a copy, one contiguous run per coordinate
        if name in output_labels:
            outputs[name] = a
        else:
            a[missing[i]] = np.nan
            markers[name] = a

    u = _strings(_param(c, "POINT", "UNITS", ["mm"]))
    try:
        file_units = normalize_units(u[0] if u and u[0].strip() else "mm")
    except ValueError:
        raise DataError(f"{path}: POINT:UNITS is {u[0]!r}, not a length unit") from None

    rate = _param(c, "POINT", "RATE")
    rate = float(rate[0]) if rate is not None and len(rate) else float(c["header"]["points"]["frame_rate"])

    subject = {}
    for name, p in c["parameters"].get("PROCESSING", {}).items():
        if not isinstance(p, dict) or "value" not in p:
            continue
        v = p["value"]
        if isinstance(v, np.ndarray) and v.size == 1 and np.issubdtype(v.dtype, np.number):
            subject[name] = float(v.reshape(-1)[0])

    events = []
    used = _param(c, "EVENT", "USED")
    n_ev = int(used[0]) if used is not None and len(used) else 0
    if n_ev:
        ev_labels = _strings(_param(c, "EVENT", "LABELS", []))
        ev_ctx = _strings(_param(c, "EVENT", "CONTEXTS", []))
        times = np.asarray(_param(c, "EVENT", "TIMES", np.zeros((2, 0))), dtype=float).reshape(2, -1)
        for k in range(min(n_ev, times.shape[1])):
            events.append(
                Event(
                    label=ev_labels[k].strip() if k < len(ev_labels) else "",
                    time=float(times[0, k] * 60.0 + times[1, k]),
                    context=ev_ctx[k].strip() if k < len(ev_ctx) else "",
                )
            )

    up = None  # the lab's vertical, as the file's 3D viewer settings give it ("+Z" in Vicon files)
    ys = _strings(_param(c, "POINT", "Y_SCREEN", []))
    if ys and ys[0].strip().upper() in ("+X", "+Y", "+Z", "-X", "-Y", "-Z"):
        up = ys[0].strip()[1].lower()

    trial = Trial(
        markers=markers,
        rate=rate,
        units=file_units,
        up=up,
        first_frame=_first_frame(c),
        subject=subject,
        outputs=outputs,
        events=events,
        prefix=prefixes[0] if prefixes else "",
        source=path,
    )
    if units is not None:
        trial = trial.to_units(units)
    return trial


# --------------------------------------------------------------------------- writing


def _set_param(c, group, name, value, description=""):
    """Add or replace a parameter with the right C3D type (int lists stay int16)."""
    from ezc3d import ezc3d as core

    p = core.Parameter(name, description)
    if isinstance(value, str):
        p.set(value)
    elif isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        p.set(core.VecString(list(value)))
    elif isinstance(value, (list, tuple)) and len(value) == 0:
        p.set(core.VecString([]))
    elif isinstance(value, (list, tuple)) and all(isinstance(v, (int, np.integer)) for v in value):
        p.set(core.VecInt([int(v) for v in value]))
    elif isinstance(value, (int, np.integer)):
        p.set(int(value))
    else:
        arr = np.asarray(value, dtype=float)
        if arr.ndim <= 1:
            p.set(core.VecDouble(arr.reshape(-1).tolist()))
        else:
            p.set(core.VecDouble(arr.reshape(-1, order="F").tolist()), core.VecUInt(list(arr.shape)))
    c._storage["parameters"].add_parameter(group, p)


def _ezc3d_from_points(
    points: dict,
    rate: float,
    units: str,
    first_frame: int,
    angle_labels=(),
    descriptions: dict | None = None,
    subject: dict | None = None,
    events=(),
    prefix: str = "",
):
    """Build an ezc3d object from name -> (F, 3) arrays (NaN = gap)."""
    import ezc3d

    names = list(points)
    n_frames = 0
    for a in points.values():
        n_frames = a.shape[0]
        break
    for name in names:
        if len(name) > 255:
            raise DataError(f"point label {name[:20]!r}... is longer than 255 characters")
    c = ezc3d.c3d()
    data = np.zeros((4, len(names), n_frames))
    for i, name in enumerate(names):
        a = np.asarray(points[name], dtype=float)
        data[:3, i, :] = a.T
        data[3, i, :] = 1.0
    c["parameters"]["POINT"]["RATE"]["value"] = [float(rate)]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(prefix + n for n in names)
    descriptions = descriptions or {}
    if len(names) <= 255:
        # ezc3d 1.7 writes a broken file when more than 255 points have descriptions
        c["parameters"]["POINT"]["DESCRIPTIONS"]["value"] = tuple(descriptions.get(n, "") for n in names)
    c["data"]["points"] = data
    c["header"]["points"]["first_frame"] = max(int(first_frame) - 1, 0)
    _set_param(c, "POINT", "UNITS", [units])
    _set_param(c, "POINT", "ANGLE_UNITS", ["deg"])
    if angle_labels:
        _set_param(c, "POINT", "ANGLES", [prefix + n for n in angle_labels])
        _set_param(c, "POINT", "TYPE_GROUPS", ["ANGLES", "ANGLE"])
    ff = max(int(first_frame), 1)
    last = ff + max(n_frames, 1) - 1
    _set_param(c, "TRIAL", "ACTUAL_START_FIELD", [ff % 65536, ff // 65536])
    _set_param(c, "TRIAL", "ACTUAL_END_FIELD", [last % 65536, last // 65536])
    _set_param(c, "TRIAL", "CAMERA_RATE", [float(rate)])
    if prefix:
        _set_param(c, "SUBJECTS", "USES_PREFIXES", [1])
        _set_param(c, "SUBJECTS", "USED", [1])
        _set_param(c, "SUBJECTS", "NAMES", [prefix.rstrip(":")])
        _set_param(c, "SUBJECTS", "LABEL_PREFIXES", [prefix])
    for k, v in (subject or {}).items():
        _set_param(c, "PROCESSING", str(k), [float(v)])
    _set_events(c, events, prefix)
    return c


def _set_events(c, events, prefix=""):
    """The EVENT group from a list of :class:`~mocaptutor.trial.Event`."""
    events = list(events)
    if events:
        t = np.array([e.time for e in events], dtype=float)
        minutes = np.floor(t / 60.0)
        _set_param(c, "EVENT", "USED", [len(events)])
        _set_param(c, "EVENT", "TIMES", np.vstack([minutes, t - 60.0 * minutes]))
        _set_param(c, "EVENT", "LABELS", [e.label or " " for e in events])
        _set_param(c, "EVENT", "CONTEXTS", [e.context or " " for e in events])
        _set_param(c, "EVENT", "DESCRIPTIONS", [" " for _ in events])
        _set_param(c, "EVENT", "SUBJECTS", [prefix.rstrip(":") or " " for _ in events])
        _set_param(c, "EVENT", "ICON_IDS", [0 for _ in events])
        _set_param(c, "EVENT", "GENERIC_FLAGS", [0 for _ in events])


def _write_ezc3d(c, path, inputs=()):
    scale = _param(c, "POINT", "SCALE")
    scale = -abs(float(scale[0])) if scale is not None and len(scale) and float(scale[0]) else -1.0
    c["parameters"]["POINT"]["SCALE"]["value"] = np.array([scale])  # the data are written as floats
    with atomic_output(path, inputs=inputs, suffix=".c3d") as tmp:
        try:
            c.write(tmp)
        except Exception as exc:
            raise DataError(f"{path}: ezc3d could not write it: {exc}") from None
        # ezc3d writes -1 as the header's scale whatever POINT:SCALE says; readers
        # such as the `c3d` package refuse a file where the two disagree
        with open(tmp, "r+b") as f:
            f.seek(12)
            f.write(struct.pack("<f", scale))


def write_trial(trial: Trial, path, inputs=()) -> None:
    """Write a Trial to a C3D file.

    Markers become points; ``outputs`` become points listed in POINT:ANGLES
    (model outputs, as Nexus stores its angles); ``subject`` becomes the
    PROCESSING group; events the EVENT group; the prefix is put back on every
    label. Reading the file back with :func:`read_c3d` gives the same trial
    within float32 precision (data are stored as 4-byte floats).

    Parameters
    ----------
    trial : Trial
    path : str or os.PathLike
        Output file. Written atomically; refused if it is ``trial.source`` or
        one of ``inputs``.
    inputs : sequence of path, optional
        Further files that must not be overwritten.
    """
    points = dict(trial.markers)
    clash = [k for k in trial.outputs if k in points]
    if clash:
        raise DataError(f"{path}: names used both as marker and output: {', '.join(clash)}")
    points.update(trial.outputs)
    c = _ezc3d_from_points(
        points,
        trial.rate,
        trial.units,
        trial.first_frame,
        angle_labels=list(trial.outputs),
        subject=trial.subject,
        events=trial.events,
        prefix=trial.prefix,
    )
    ins = list(inputs) + ([trial.source] if trial.source else [])
    _write_ezc3d(c, path, ins)


def axis_points(name: str, p: np.ndarray, R: np.ndarray, axis_length: float) -> dict:
    """Three axis-tip points of an oriented marker.

    Parameters
    ----------
    name : str
    p : array, shape (F, 3)
        Origin.
    R : array, shape (F, 3, 3)
        Orientation, columns = unit axes in lab coordinates.
    axis_length : float

    Returns
    -------
    dict
        ``NAME_X``, ``NAME_Y``, ``NAME_Z`` -> (F, 3): ``p + axis_length * R[:, :, i]``.
    """
    return {f"{name}_{ax}": p + axis_length * R[:, :, i] for i, ax in enumerate("XYZ")}


def _is_oriented(R: np.ndarray) -> bool:
    eye = np.eye(3)
    good = ~np.isnan(R).any(axis=(1, 2))
    return bool(good.any()) and not np.allclose(R[good], eye, atol=1e-12)


def result_points(result, axis_length=None):
    """Points and angle outputs of a processing result, in the result's units.

    Parameters
    ----------
    result : Result
    axis_length : float, optional
        Length of the axis-tip points, in the result's units; default 100 mm.

    Returns
    -------
    points : dict
        Virtual markers and axis tips, name -> (F, 3).
    angles : dict
        Joint angles and named angle outputs, name -> (F, 3) degrees.
    descriptions : dict
        name -> text saying what the point is (sequence, parent...).
    """
    units = result_units(result)
    if axis_length is None:
        axis_length = 100.0 * unit_scale("mm", units)
    points, angles, desc = {}, {}, {}
    for name in result.names:
        p = np.asarray(result.position(name), dtype=float)
        R = np.asarray(result.orientation(name), dtype=float)
        bad = np.asarray(result.singular(name), dtype=bool)
        p = p.copy()
        p[bad] = np.nan
        points[name] = p
        desc[name] = "virtual marker"
        if _is_oriented(R):
            for k, v in axis_points(name, p, R, axis_length).items():
                v[bad] = np.nan
                points[k] = v
                desc[k] = f"{k[-1].lower()} axis tip of {name}, {axis_length:g} {units}"
    for name, parent, seq in angle_sources(result):
        key = name if name not in points else f"{name}_angles"
        a = np.asarray(result.angles(name), dtype=float)
        angles[key] = a
        desc[key] = f"{seq} angles (deg) of {name}" + (f" relative to {parent}" if parent else "")
    return points, angles, desc


def angle_sources(result):
    """(name, parent, sequence) of every angle series a result offers.

    Joints first (their ``joint`` lines), then the named ``angles`` outputs.
    """
    out = []
    for j in getattr(result, "joints", None) or []:
        name, parent, seq = _joint_fields(j)
        out.append((name, parent, seq))
    script = getattr(result, "script", None)
    for decl in getattr(script, "angle_outputs", None) or []:
        name = getattr(decl, "name", None) or (decl[0] if isinstance(decl, (tuple, list)) else str(decl))
        if any(name == o[0] for o in out):
            continue
        parent = getattr(decl, "proximal", None) or getattr(decl, "parent", None)
        seq = getattr(decl, "sequence", None) or getattr(decl, "seq", "")
        out.append((name, parent, seq))
    return out


def _joint_fields(j):
    name = getattr(j, "name", None) or getattr(j, "child", None)
    if name is None:
        name, parent, seq = (tuple(j) + (None, "ZXY"))[:3]
        return name, parent, seq or "ZXY"
    return name, getattr(j, "parent", None), getattr(j, "sequence", None) or "ZXY"


def result_units(result) -> str:
    u = getattr(result, "units", None)
    if u:
        return normalize_units(u)
    return result.trial.units


def write_c3d(result, path, axis_length: float | None = None, inputs=()) -> None:
    """Write a processing result as a C3D file.

    The file holds the input trial, then every virtual marker the script made;
    each oriented virtual marker also as three axis-tip points ``NAME_X``,
    ``NAME_Y``, ``NAME_Z`` (``origin + R[:, i] * axis_length``); then the joint
    angles (one point per joint, labelled ``JOINT_angles``) and the named angle
    outputs of ``angles`` lines (labelled with their name), all listed in
    POINT:ANGLES. Frames where a virtual marker is singular are gaps. The
    description of each point says what it is (for angles: the sequence and
    the parent). A name that is already taken gets ``_v`` (points) or
    ``_angles`` (angles) appended.

    When the trial was read from a C3D file (``trial.source``) that is still
    there and covers the trial's frames at its rate, the output is that file
    with the new points added: its analog channels (cut to the trial's frames
    when the trial is a sub-range), every parameter group (ANALOG,
    FORCE_PLATFORM, EVENT, PROCESSING, SUBJECTS, MANUFACTURER...), and its
    points with their labels, residuals and units. The file keeps its
    POINT:UNITS (force plate corners, forces and moments are in them): the
    virtual markers and axis tips are converted from the result's units to
    the file's; angles are degrees. Markers, outputs, subject values or
    events that were changed in the trial after reading replace the file's.
    When more than 255 points are written, point descriptions are left out
    (ezc3d cannot write them). If the source cannot be used, a warning says
    why and the file is built from the trial alone, in the result's units,
    without analog data.

    Parameters
    ----------
    result : Result
    path : str or os.PathLike
    axis_length : float, optional
        In the result's units; default 100 mm.
    inputs : sequence of path, optional
        Files that must not be overwritten (the trial's source is always protected).
    """
    trial_in = getattr(result, "_trial_in", None) or result.trial
    src = trial_in.source or result.trial.source
    ins = list(inputs) + [p for p in (src, result.trial.source) if p]
    if src and os.fspath(src).lower().endswith(".c3d"):
        base, why = _source_c3d(src, trial_in)
        if base is not None:
            c = _carry_over(base, result, trial_in, axis_length)
            _write_ezc3d(c, path, ins)
            return
        import warnings

        warnings.warn(
            f"{os.fspath(path)}: analog data and parameters of {src} are not carried over: {why}",
            stacklevel=2,
        )
    _write_c3d_from_trial(result, path, axis_length, ins)


def _source_c3d(src, trial):
    """(ezc3d object of ``src`` cut to the trial's frames, None) or (None, reason)."""
    import ezc3d

    src = os.fspath(src)
    if not os.path.isfile(src):
        return None, "the file is no longer there"
    try:
        check_c3d(src)
        c = ezc3d.c3d(src)
    except DataError as exc:
        return None, str(exc)
    except Exception as exc:
        return None, f"ezc3d could not read it: {exc}"
    rate = _param(c, "POINT", "RATE")
    rate = float(rate[0]) if rate is not None and len(rate) else float(c["header"]["points"]["frame_rate"])
    if not math.isclose(rate, trial.rate, rel_tol=1e-9):
        return None, f"the trial is at {trial.rate:g} Hz, the file at {rate:g} Hz"
    first = _first_frame(c)
    n = c["data"]["points"].shape[2]
    k = trial.first_frame - first
    F = trial.n_frames
    if k < 0 or k + F > n:
        return None, (
            f"the trial's frames {trial.first_frame}-{trial.first_frame + F - 1} are not within the "
            f"file's {first}-{first + n - 1}"
        )
    if k == 0 and F == n:
        return c, ""
    # a sub-range: cut points, their residuals and masks, analogs and rotations alike
    data = c["data"]
    data["points"] = data["points"][:, :, k : k + F]
    meta = data["meta_points"] if "meta_points" in data else {}
    for key, v in list(meta.items()):
        meta[key] = v[:, :, k : k + F]
    an = data["analogs"]
    if an.shape[2]:
        r = an.shape[2] // n
        data["analogs"] = an[:, :, k * r : (k + F) * r]
    rot = data["rotations"] if "rotations" in data else None
    if rot is not None and rot.shape[3]:
        r = rot.shape[3] // n
        data["rotations"] = rot[:, :, :, k * r : (k + F) * r]
    ff, last = trial.first_frame, trial.first_frame + F - 1
    c["header"]["points"]["first_frame"] = max(ff - 1, 0)
    _set_words(c, "TRIAL", "ACTUAL_START_FIELD", ff)
    _set_words(c, "TRIAL", "ACTUAL_END_FIELD", last)
    return c, ""


def _set_words(c, group, name, value):
    words = [value % 65536, value // 65536]
    p = c["parameters"][group].get(name) if group in c["parameters"] else None
    if p is not None and p.get("type") in (1, 2):
        p["value"] = np.array(words, dtype=int)
    else:
        _set_param(c, group, name, words)


def _file_point_names(c, labels):
    """Trial names of an ezc3d object's points, in their order (as :func:`read_c3d` gives them)."""
    prefixes = _prefixes(c, labels)
    return _unique([_strip(s, prefixes) for s in labels]), prefixes


def _carry_over(c, result, trial_in, axis_length):
    """The source file's ezc3d object with the result's points added (see :func:`write_c3d`)."""
    P = c["parameters"]["POINT"]
    data = c["data"]
    pts = np.asarray(data["points"], dtype=float)
    n_orig, F = pts.shape[1], pts.shape[2]
    labels = point_labels(c)[:n_orig]
    labels += [""] * (n_orig - len(labels))
    names, prefixes = _file_point_names(c, labels)
    prefix = prefixes[0] if prefixes else ""
    in_file = _trial_from_ezc3d(c, "<source>", None)
    file_units = in_file.units
    if "meta_points" not in data:
        data["meta_points"] = {}
    meta = data["meta_points"]
    res = np.asarray(meta.get("residuals", np.zeros((1, n_orig, F))), dtype=float)
    if res.shape != (1, n_orig, F):
        res = np.zeros((1, n_orig, F))
    masks = meta.get("camera_masks")
    if masks is None or masks.shape != (7, n_orig, F):
        masks = np.zeros((7, n_orig, F), dtype=bool)

    # the trial as the script saw it: changed markers/outputs replace the file's
    t = trial_in.to_units(file_units)
    index = {n: i for i, n in enumerate(names)}
    extra = {}  # trial markers/outputs the file does not have
    for group, theirs, ours in (("m", t.markers, in_file.markers), ("o", t.outputs, in_file.outputs)):
        for k, v in theirs.items():
            v = np.asarray(v, dtype=float)
            if k not in index:
                extra[k] = (v, group == "o")
                continue
            if np.allclose(v, ours[k], rtol=1e-6, atol=1e-6, equal_nan=True):
                continue
            i = index[k]
            pts[:3, i, :] = v.T
            res[0, i, :] = np.where(np.isnan(v).any(axis=1), -1.0, 0.0)

    s = unit_scale(result_units(result), file_units)
    vpoints, angles, desc = result_points(result, axis_length)
    taken = set(names)
    new, new_desc, new_angles = [], [], []

    def add(name, v, d, is_angle, rename):
        if name in taken:
            name = f"{name}{rename}"
        taken.add(name)
        new.append((name, np.asarray(v, dtype=float)))
        new_desc.append(d)
        if is_angle:
            new_angles.append(name)

    for k, (v, is_out) in extra.items():
        add(k, v, "", is_out, "_2")
    for k, v in vpoints.items():
        add(k, np.asarray(v, dtype=float) * s, desc.get(k, ""), False, "_v")
    for k, v in angles.items():
        add(k, v, desc.get(k, ""), True, "_angles")
    for name, _ in new:
        if len(prefix + name) > 255:
            raise DataError(f"point label {name[:20]!r}... is longer than 255 characters")

    n = n_orig + len(new)
    out = np.zeros((4, n, F))
    out[:, :n_orig] = pts[:4] if pts.shape[0] == 4 else np.vstack([pts, np.ones((1, n_orig, F))])
    out_res = np.zeros((1, n, F))
    out_res[:, :n_orig] = res
    for j, (_, v) in enumerate(new):
        out[:3, n_orig + j, :] = v.T
        out[3, n_orig + j, :] = 1.0
        out_res[0, n_orig + j, :] = np.where(np.isnan(v).any(axis=1), -1.0, 0.0)
    out_masks = np.zeros((7, n, F), dtype=bool)
    out_masks[:, :n_orig] = masks
    data["points"] = out
    meta["residuals"] = out_res
    meta["camera_masks"] = out_masks

    all_labels = labels + [prefix + name for name, _ in new]
    old_desc = _strings(_param(c, "POINT", "DESCRIPTIONS", []))
    k = 2
    while f"DESCRIPTIONS{k}" in P:
        old_desc += _strings(P[f"DESCRIPTIONS{k}"]["value"])
        k += 1
    for key in [key for key in P if re.fullmatch(r"(LABELS|DESCRIPTIONS)\d+", key)]:
        del P[key]
    P["LABELS"]["value"] = list(all_labels)
    if n <= 255:
        old_desc = (old_desc + [""] * n_orig)[:n_orig]
        _set_param(c, "POINT", "DESCRIPTIONS", old_desc + new_desc)
    else:
        # ezc3d 1.7 writes a broken file when more than 255 points have descriptions
        P.pop("DESCRIPTIONS", None)

    if new_angles:
        old = [a for a in _strings(_param(c, "POINT", "ANGLES", [])) if a.strip()]
        _set_param(c, "POINT", "ANGLES", old + [prefix + a for a in new_angles])
        if "TYPE_GROUPS" not in P:
            _set_param(c, "POINT", "TYPE_GROUPS", ["ANGLES", "ANGLE"])
        if "ANGLE_UNITS" not in P:
            _set_param(c, "POINT", "ANGLE_UNITS", ["deg"])

    for key, v in trial_in.subject.items():
        if key not in in_file.subject or not math.isclose(in_file.subject[key], v, rel_tol=1e-6):
            _set_param(c, "PROCESSING", str(key), [float(v)])
    if _event_keys(trial_in.events) != _event_keys(in_file.events):
        if "EVENT" in c["parameters"]:
            ev = c["parameters"]["EVENT"]
            for key in [key for key in ev if key != "__METADATA__"]:
                del ev[key]
        _set_events(c, trial_in.events, prefix)

    rot = data["rotations"] if "rotations" in data else None
    if rot is not None and rot.size == 0 and "ROTATION" not in c["parameters"]:
        del data["rotations"]
    return c


def _event_keys(events):
    return [(e.label, e.context, round(e.time, 5)) for e in events]


def _write_c3d_from_trial(result, path, axis_length, ins) -> None:
    """:func:`write_c3d` without a source file: the trial and the result, in the result's units."""
    units = result_units(result)
    trial = result.trial.to_units(units)
    points = dict(trial.markers)
    vpoints, angles, desc = result_points(result, axis_length)
    for k, v in vpoints.items():
        if k in points:
            k2 = f"{k}_v"
            desc[k2] = desc.pop(k)
            k = k2
        points[k] = v
    angle_labels = list(trial.outputs)
    for k, v in trial.outputs.items():
        points.setdefault(k, v)
    for k, v in angles.items():
        if k in points:
            k2 = f"{k}_angles"
            desc[k2] = desc.pop(k)
            k = k2
        points[k] = v
        angle_labels.append(k)
    c = _ezc3d_from_points(
        points,
        trial.rate,
        units,
        trial.first_frame,
        angle_labels=angle_labels,
        descriptions=desc,
        subject=trial.subject,
        events=trial.events,
        prefix="",
    )
    _write_ezc3d(c, path, ins)
