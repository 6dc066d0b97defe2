"""Writing C3D files: a Trial (:func:`write_trial`) or a processing result (:func:`write_c3d`).

Every write goes through :mod:`mocaptutor.io.safe`: a temporary file in the
output's directory is renamed into place, and an output that is one of the
inputs is refused.
"""
from __future__ import annotations

import math
import os
import re
import struct

import numpy as np

from ..errors import DataError
from ..trial import Trial, normalize_units, unit_scale
from .safe import atomic_output
from .c3d_check import check_c3d
from .c3d_read import read_first_frame, get_param, label_prefixes, as_strings, strip_prefix, trial_from_ezc3d, unique_names, point_labels

# --------------------------------------------------------------------------- writing


def set_param(c, group, name, value, description=""):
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
    c["parameters"].add_parameter(group, p)


def ezc3d_from_points(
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
    set_param(c, "POINT", "UNITS", [units])
    set_param(c, "POINT", "ANGLE_UNITS", ["deg"])
    if angle_labels:
        set_param(c, "POINT", "ANGLES", [prefix + n for n in angle_labels])
        set_param(c, "POINT", "TYPE_GROUPS", ["ANGLES", "ANGLE"])
    ff = max(int(first_frame), 1)
    last = ff + max(n_frames, 1) - 1
    set_param(c, "TRIAL", "ACTUAL_START_FIELD", [ff % 65536, ff // 65536])
    set_param(c, "TRIAL", "ACTUAL_END_FIELD", [last % 65536, last // 65536])
    set_param(c, "TRIAL", "CAMERA_RATE", [float(rate)])
    if prefix:
        set_param(c, "SUBJECTS", "USES_PREFIXES", [1])
        set_param(c, "SUBJECTS", "USED", [1])
        set_param(c, "SUBJECTS", "NAMES", [prefix.rstrip(":")])
        set_param(c, "SUBJECTS", "LABEL_PREFIXES", [prefix])
    for k, v in (subject or {}).items():
        set_param(c, "PROCESSING", str(k), [float(v)])
    _set_events(c, events, prefix)
    return c


def _set_events(c, events, prefix=""):
    """The EVENT group from a list of :class:`~mocaptutor.trial.Event`."""
    events = list(events)
    if events:
        t = np.array([e.time for e in events], dtype=float)
        minutes = np.floor(t / 60.0)
        set_param(c, "EVENT", "USED", [len(events)])
        set_param(c, "EVENT", "TIMES", np.vstack([minutes, t - 60.0 * minutes]))
        set_param(c, "EVENT", "LABELS", [e.label or " " for e in events])
        set_param(c, "EVENT", "CONTEXTS", [e.context or " " for e in events])
        set_param(c, "EVENT", "DESCRIPTIONS", [" " for _ in events])
        set_param(c, "EVENT", "SUBJECTS", [prefix.rstrip(":") or " " for _ in events])
        set_param(c, "EVENT", "ICON_IDS", [0 for _ in events])
        set_param(c, "EVENT", "GENERIC_FLAGS", [0 for _ in events])


def write_ezc3d(c, path, inputs=()):
    scale = get_param(c, "POINT", "SCALE")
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
    c = ezc3d_from_points(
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
    write_ezc3d(c, path, ins)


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
    out = [(j.name, j.parent, j.sequence) for j in getattr(result, "joints", None) or []]
    for a in getattr(getattr(result, "script", None), "angle_outputs", None) or []:
        if all(a.name != o[0] for o in out):
            out.append((a.name, a.proximal, a.sequence))
    return out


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
    trial_in = getattr(result, "input_trial", None) or result.trial
    src = trial_in.source or result.trial.source
    ins = list(inputs) + [p for p in (src, result.trial.source) if p]
    if src and os.fspath(src).lower().endswith(".c3d"):
        base, why = _source_c3d(src, trial_in)
        if base is not None:
            c = _carry_over(base, result, trial_in, axis_length)
            write_ezc3d(c, path, ins)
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
    rate = get_param(c, "POINT", "RATE")
    rate = float(rate[0]) if rate is not None and len(rate) else float(c["header"]["points"]["frame_rate"])
    if not math.isclose(rate, trial.rate, rel_tol=1e-9):
        return None, f"the trial is at {trial.rate:g} Hz, the file at {rate:g} Hz"
    first = read_first_frame(c)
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
        set_param(c, group, name, words)


def _file_point_names(c, labels):
    """Trial names of an ezc3d object's points, in their order (as :func:`read_c3d` gives them)."""
    prefixes = label_prefixes(c, labels)
    return unique_names([strip_prefix(s, prefixes) for s in labels]), prefixes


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
    in_file = trial_from_ezc3d(c, "<source>", None)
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
    old_desc = as_strings(get_param(c, "POINT", "DESCRIPTIONS", []))
    k = 2
    while f"DESCRIPTIONS{k}" in P:
        old_desc += as_strings(P[f"DESCRIPTIONS{k}"]["value"])
        k += 1
    for key in [key for key in P if re.fullmatch(r"(LABELS|DESCRIPTIONS)\d+", key)]:
        del P[key]
    P["LABELS"]["value"] = list(all_labels)
    if n <= 255:
        old_desc = (old_desc + [""] * n_orig)[:n_orig]
        set_param(c, "POINT", "DESCRIPTIONS", old_desc + new_desc)
    else:
        # ezc3d 1.7 writes a broken file when more than 255 points have descriptions
        P.pop("DESCRIPTIONS", None)

    if new_angles:
        old = [a for a in as_strings(get_param(c, "POINT", "ANGLES", [])) if a.strip()]
        set_param(c, "POINT", "ANGLES", old + [prefix + a for a in new_angles])
        if "TYPE_GROUPS" not in P:
            set_param(c, "POINT", "TYPE_GROUPS", ["ANGLES", "ANGLE"])
        if "ANGLE_UNITS" not in P:
            set_param(c, "POINT", "ANGLE_UNITS", ["deg"])

    for key, v in trial_in.subject.items():
        if key not in in_file.subject or not math.isclose(in_file.subject[key], v, rel_tol=1e-6):
            set_param(c, "PROCESSING", str(key), [float(v)])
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

    def add(k, v, suffix):
        """Add a result point; a name the trial already uses gets ``suffix``. Returns the label."""
        if k in points:
            desc[k + suffix] = desc.pop(k)
            k += suffix
        points[k] = v
        return k

    for k, v in vpoints.items():
        add(k, v, "_v")
    angle_labels = list(trial.outputs)
    for k, v in trial.outputs.items():
        points.setdefault(k, v)
    for k, v in angles.items():
        angle_labels.append(add(k, v, "_angles"))
    c = ezc3d_from_points(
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
    write_ezc3d(c, path, ins)
