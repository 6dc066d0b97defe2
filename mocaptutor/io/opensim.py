"""OpenSim's text formats: markers as ``.trc``, angles as ``.mot``.

OpenSim's inverse kinematics reads marker trajectories from a TRC file and writes joint
coordinates to a MOT ("storage") file; pyCGM2 and OpenCap exchange the same two. Both are
tab-separated text:

- **TRC** (track row column): a ``PathFileType 4 (X/Y/Z) <name>`` line; a line naming the
  header fields (``DataRate CameraRate NumFrames NumMarkers Units OrigDataRate
  OrigDataStartFrame OrigNumFrames``) and a line with their values; a line ``Frame# Time`` and
  every marker name over its three columns; a line ``X1 Y1 Z1 X2 ...``; a blank line; then
  one row per frame (frame number, time in seconds, x y z per marker, an empty cell where a
  marker was not seen).
- **MOT**: a name line, ``version=1``, ``nRows=``, ``nColumns=``, ``inDegrees=yes``, a free
  note, ``endheader``, a line of column labels starting with ``time``, then one row per frame.
  Here the columns are the root's position (``root_tx``, ``root_ty``, ``root_tz``, in metres
  as OpenSim's translations are) and every joint's angles in degrees in its own sequence,
  named ``<joint>_<axis>`` (``rknee_Z rknee_X rknee_Y``; a repeated letter of a proper Euler
  sequence gets its position, ``rknee_Z1 rknee_X rknee_Z3``).

Writers go through :func:`mocaptutor.io.safe.atomic_output`; the readers are for checking
what was written and for files from elsewhere.
"""
from __future__ import annotations

import os

import numpy as np

from ..errors import DataError
from ..trial import Trial, unit_scale
from .safe import write_text

__all__ = ["write_trc", "read_trc", "write_mot", "read_mot", "mot_labels"]

_TRC_FIELDS = ("DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
               "OrigDataStartFrame", "OrigNumFrames")


def _num(v) -> str:
    return "" if not np.isfinite(v) else f"{v:.6f}"


def write_trc(source, path, *, markers=None, inputs=()) -> None:
    """Write marker trajectories as a TRC file.

    Parameters
    ----------
    source : Trial, Result or Fit
        A trial, or a result whose trial (in the script's units) is written.
    path : str or os.PathLike
    markers : list of str, optional
        Default: every marker of the trial, in its order.
    inputs : iterable of path
        Files that must not be overwritten (the trial's own file is always added).
    """
    trial = getattr(source, "trial", source)
    names = list(trial.markers) if markers is None else list(markers)
    missing = [m for m in names if m not in trial.markers]
    if missing:
        raise DataError(f"{os.fspath(path)}: the trial has no marker {missing[0]!r}")
    if any(not n or any(c in n for c in "\t\r\n") for n in names):
        raise DataError(f"{os.fspath(path)}: a marker name is empty or holds a tab or line break")
    F = trial.n_frames
    first = int(trial.first_frame)
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{os.path.basename(os.fspath(path))}",
             "\t".join(_TRC_FIELDS),
             f"{trial.rate:g}\t{trial.rate:g}\t{F}\t{len(names)}\t{trial.units}\t{trial.rate:g}\t{first}\t{F}",
             "Frame#\tTime\t" + "\t".join(f"{n}\t\t" for n in names).rstrip("\t"),
             "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(names) + 1)),
             ""]
    data = np.concatenate([trial.markers[n] for n in names], axis=1) if names else np.zeros((F, 0))
    t = trial.time
    for f in range(F):
        lines.append(f"{first + f}\t{t[f]:.6f}\t" + "\t".join(_num(v) for v in data[f]))
    write_text(path, "\n".join(lines) + "\n", inputs=list(inputs) + [trial.source])


def read_trc(path) -> Trial:
    """Read a TRC file as a Trial (units from the header; empty cells and NaN are gaps).

    Raises
    ------
    DataError
        A missing header line, a count that does not match (marker names against NumMarkers,
        rows against NumFrames: a truncated file), or a value that is not a number, naming the
        file and line.
    """
    path = os.fspath(path)
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise DataError(f"{path}:1: not a TRC file (the first line must start with PathFileType)")
    fields = lines[1].rstrip("\r").split("\t")
    values = lines[2].rstrip("\r").split("\t")
    head = dict(zip(fields, values))
    try:
        rate, n_markers = float(head["DataRate"]), int(head["NumMarkers"])
        units = head.get("Units", "mm").strip()
        first = int(head.get("OrigDataStartFrame", 1))
    except (KeyError, ValueError):
        raise DataError(f"{path}:3: the header needs DataRate and NumMarkers as numbers") from None
    cells = lines[3].rstrip("\r").split("\t")
    names = [c for c in cells[2:] if c.strip()]
    if len(names) != n_markers:
        raise DataError(f"{path}:4: {len(names)} marker names, the header says NumMarkers {n_markers}")
    rows = []
    for n, ln in enumerate(lines[5:], start=6):
        ln = ln.rstrip("\r")
        if not ln.strip():
            continue
        c = ln.split("\t")
        c = c + [""] * (2 + 3 * n_markers - len(c))
        try:
            rows.append([float(v) if v.strip() else np.nan for v in c[2:2 + 3 * n_markers]])
        except ValueError:
            raise DataError(f"{path}:{n}: a value is not a number") from None
    stated = head.get("NumFrames", "").strip()
    if stated and stated.isdigit() and int(stated) != len(rows):
        raise DataError(f"{path}: the header says NumFrames {stated}, the file has {len(rows)} rows"
                        + (" (truncated?)" if len(rows) < int(stated) else ""))
    data = np.array(rows, dtype=float).reshape(len(rows), 3 * n_markers)
    markers = {m: data[:, 3 * i:3 * i + 3] for i, m in enumerate(names)}
    return Trial(markers=markers, rate=rate, units=units, first_frame=first, source=path)


def mot_labels(joint: str, sequence: str) -> list:
    """Column labels of a joint's three angles, e.g. ``['rknee_Z', 'rknee_X', 'rknee_Y']``."""
    s = sequence.upper()
    return [f"{joint}_{c}" + (str(i + 1) if s.count(c) > 1 else "") for i, c in enumerate(s)]


def write_mot(result, path, *, joints=None, inputs=()) -> None:
    """Write a result's root position and joint angles as an OpenSim MOT file.

    Parameters
    ----------
    result : Result or Fit
    path : str or os.PathLike
    joints : list of str, optional
        Joints whose angles (relative to the parent, in the joint's sequence) are written;
        default the root and every joint with a parent.
    inputs : iterable of path
        Files that must not be overwritten (the trial's own file is always added).

    Notes
    -----
    Undefined values (a singular frame of the processor) are written as ``nan``, which
    OpenSim reads as missing.
    """
    tree = {j.name: j for j in result.joints}
    root = next((j.name for j in result.joints if j.parent is None), None)
    if joints is None:
        joints = ([root] if root else []) + [j.name for j in result.joints if j.parent is not None]
    labels, cols = [], []
    if root is not None:
        p = result.position(root) * unit_scale(result.units, "m")
        labels += [f"{root}_tx", f"{root}_ty", f"{root}_tz"]
        cols.append(p)
    for j in joints:
        if j not in tree:
            raise DataError(f"{os.fspath(path)}: {j!r} is not a joint of the result")
        labels += mot_labels(j, tree[j].sequence)
        cols.append(result.angles(j))
    data = np.concatenate(cols, axis=1) if cols else np.zeros((result.n_frames, 0))
    t = result.time
    name = os.path.splitext(os.path.basename(os.fspath(path)))[0]
    lines = [name, "version=1", f"nRows={result.n_frames}", f"nColumns={len(labels) + 1}", "inDegrees=yes",
             "Angles in degrees in each joint's Euler sequence (scipy convention) relative to its parent;"
             " root translations in metres.", "endheader", "time\t" + "\t".join(labels)]
    for f in range(result.n_frames):
        lines.append(f"{t[f]:.6f}\t" + "\t".join("nan" if not np.isfinite(v) else f"{v:.6f}" for v in data[f]))
    write_text(path, "\n".join(lines) + "\n", inputs=list(inputs) + [getattr(result.trial, "source", None)])


def read_mot(path):
    """Read a MOT (or STO) file.

    Returns
    -------
    header : dict of str to str
        ``key=value`` lines of the header (``nRows``, ``inDegrees``, ...).
    columns : dict of str to array, shape (F,)
        Every column by its label, ``time`` first.
    """
    path = os.fspath(path)
    with open(path, encoding="utf-8") as f:
        lines = [ln.rstrip("\r") for ln in f.read().split("\n")]
    try:
        end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    except StopIteration:
        raise DataError(f"{path}: no endheader line: not a MOT/STO file") from None
    header = dict(ln.split("=", 1) for ln in lines[:end] if "=" in ln)
    labels = lines[end + 1].split("\t")
    rows = []
    for n, ln in enumerate(lines[end + 2:], start=end + 3):
        if not ln.strip():
            continue
        c = ln.split("\t")
        if len(c) != len(labels):
            raise DataError(f"{path}:{n}: {len(c)} values, the label line has {len(labels)}")
        try:
            rows.append([float(v) for v in c])
        except ValueError:
            raise DataError(f"{path}:{n}: a value is not a number") from None
    data = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    if "nRows" in header and int(header["nRows"]) != len(rows):
        raise DataError(f"{path}: the header says nRows={header['nRows']}, the file has {len(rows)} rows")
    return header, {lab: data[:, i] for i, lab in enumerate(labels)}
