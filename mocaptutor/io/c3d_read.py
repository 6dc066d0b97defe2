"""Reading C3D files into Trials (with ezc3d, after :func:`~mocaptutor.io.c3d_check.check_c3d`).

Captured markers, and the virtual points a capture program such as Vicon Nexus
stored with them, go to ``trial.markers``; points that the file lists as model
outputs (``POINT:ANGLES``, ``FORCES``, ``MOMENTS``, ``POWERS``, ...) go to
``trial.outputs``.
"""
from __future__ import annotations

import os

import numpy as np

from ..errors import DataError
from ..trial import Event, Trial, normalize_units
from .c3d_check import check_c3d

#: POINT parameters whose labels are model outputs rather than positions.
OUTPUT_GROUPS = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")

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
        ``markers`` name -> (F, 3) positions; gaps (NaN or infinite, negative residual
        or a point that is exactly (0, 0, 0)) are NaN. Subject prefixes such as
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
        return trial_from_ezc3d(c, path, units)
    except DataError:
        raise
    except (KeyError, ValueError, IndexError, TypeError) as exc:
        raise DataError(f"{path}: unexpected C3D content: {exc}") from None


def get_param(c, group, name, default=None):
    try:
        return c["parameters"][group][name]["value"]
    except KeyError:
        return default


def _text(s) -> str:
    """A C3D string as text: ezc3d hands on bytes that are not UTF-8 as surrogates; those bytes
    are read as Latin-1 (the 8-bit code page C3D writers of the time used) instead."""
    s = str(s)
    try:
        s.encode("utf-8")
        return s
    except UnicodeEncodeError:
        raw = s.encode("utf-8", "surrogateescape")
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            return raw.decode("latin-1")


def as_strings(v) -> list:
    if v is None:
        return []
    if isinstance(v, str):
        return [_text(v)]
    return [_text(s) for s in v]


def point_labels(c) -> list:
    """All point labels of an ezc3d object, LABELS then LABELS2, LABELS3..., stripped."""
    labels = as_strings(get_param(c, "POINT", "LABELS", []))
    k = 2
    while True:
        more = get_param(c, "POINT", f"LABELS{k}")
        if more is None:
            break
        labels += as_strings(more)
        k += 1
    return [s.strip() for s in labels]


def label_prefixes(c, labels) -> list:
    """Subject label prefixes declared in SUBJECTS, or one common ``name:`` prefix."""
    declared = [p.strip() for p in as_strings(get_param(c, "SUBJECTS", "LABEL_PREFIXES", [])) if p.strip()]
    if declared:
        return declared
    with_colon = [s for s in labels if ":" in s]
    if with_colon and len(with_colon) == len([s for s in labels if s]):
        heads = {s.split(":", 1)[0] + ":" for s in with_colon}
        if len(heads) == 1:
            return list(heads)
    return []


def strip_prefix(label, prefixes):
    for p in prefixes:
        if label.startswith(p):
            return label[len(p) :]
    return label


def unique_names(names):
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


def read_first_frame(c) -> int:
    v = get_param(c, "TRIAL", "ACTUAL_START_FIELD")
    if v is not None and len(v) >= 2:
        ff = int(v[0]) % 65536 + 65536 * (int(v[1]) % 65536)
        if ff > 0:
            return ff
    return int(c["header"]["points"]["first_frame"]) + 1


def trial_from_ezc3d(c, path, units) -> Trial:
    labels = point_labels(c)
    pts = np.asarray(c["data"]["points"], dtype=float)
    if pts.ndim != 3 or pts.shape[2] == 0:
        raise DataError(f"{path}: the file holds 0 frames")
    n_pts = pts.shape[1]
    if len(labels) < n_pts:
        labels += [""] * (n_pts - len(labels))
    labels = labels[:n_pts]
    prefixes = label_prefixes(c, labels)
    names = unique_names([strip_prefix(s, prefixes) for s in labels])

    output_labels = set()
    groups = set(OUTPUT_GROUPS)
    for g in as_strings(get_param(c, "POINT", "TYPE_GROUPS", [])):
        g = g.strip().upper()
        if g and isinstance(get_param(c, "POINT", g), list):
            groups.add(g)
    for g in groups:
        for s in as_strings(get_param(c, "POINT", g, [])):
            output_labels.add(strip_prefix(s.strip(), prefixes))

    try:
        res = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)[0]
    except (KeyError, IndexError):
        res = np.zeros(pts.shape[1:])
    xyz = pts[:3]
    missing = ~np.isfinite(xyz).all(axis=0) | (res < 0) | np.all(xyz == 0, axis=0)  # (P, F); inf too

    markers, outputs = {}, {}
    for i, name in enumerate(names):
        a = np.asfortranarray(xyz[:, i, :].T)  # a copy, one contiguous run per coordinate
        if name in output_labels:
            outputs[name] = a
        else:
            a[missing[i]] = np.nan
            markers[name] = a

    u = as_strings(get_param(c, "POINT", "UNITS", ["mm"]))
    try:
        file_units = normalize_units(u[0] if u and u[0].strip() else "mm")
    except ValueError:
        raise DataError(f"{path}: POINT:UNITS is {u[0]!r}, not a length unit") from None

    rate = get_param(c, "POINT", "RATE")
    rate = float(rate[0]) if rate is not None and len(rate) else float(c["header"]["points"]["frame_rate"])

    subject = {}
    for name, p in c["parameters"].get("PROCESSING", {}).items():
        if not isinstance(p, dict) or "value" not in p:
            continue
        v = p["value"]
        if isinstance(v, np.ndarray) and v.size == 1 and np.issubdtype(v.dtype, np.number):
            subject[name] = float(v.reshape(-1)[0])

    events = []
    used = get_param(c, "EVENT", "USED")
    n_ev = int(used[0]) if used is not None and len(used) else 0
    if n_ev:
        ev_labels = as_strings(get_param(c, "EVENT", "LABELS", []))
        ev_ctx = as_strings(get_param(c, "EVENT", "CONTEXTS", []))
        times = np.asarray(get_param(c, "EVENT", "TIMES", np.zeros((2, 0))), dtype=float).reshape(2, -1)
        for k in range(min(n_ev, times.shape[1])):
            events.append(
                Event(
                    label=ev_labels[k].strip() if k < len(ev_labels) else "",
                    time=float(times[0, k] * 60.0 + times[1, k]),
                    context=ev_ctx[k].strip() if k < len(ev_ctx) else "",
                )
            )

    up = None  # the lab's vertical, as the file's 3D viewer settings give it ("+Z" in Vicon files)
    ys = as_strings(get_param(c, "POINT", "Y_SCREEN", []))
    if ys and ys[0].strip().upper() in ("+X", "+Y", "+Z", "-X", "-Y", "-Z"):
        up = ys[0].strip()[1].lower()

    trial = Trial(
        markers=markers,
        rate=rate,
        units=file_units,
        up=up,
        first_frame=read_first_frame(c),
        subject=subject,
        outputs=outputs,
        events=events,
        prefix=prefixes[0] if prefixes else "",
        source=path,
    )
    if units is not None:
        trial = trial.to_units(units)
    return trial
