"""A processing result as a CSV table, one row per frame.

Layout (comma-separated, ``.`` decimal point, one header row, no index)::

    frame,time,root.x,root.y,root.z,...,rknee.Z,rknee.X,rknee.Y,...

- ``frame``: the C3D frame number (``trial.first_frame`` + row index);
  ``time``: seconds from the first frame.
- ``NAME.x NAME.y NAME.z``: lab position of every virtual marker, in the
  result's units, in the order the script made them (lower-case ``x y z``).
- ``JOINT.A JOINT.B JOINT.C``: the joint's angles in degrees, one column per
  rotation of its Euler sequence, named by the sequence's letters as written in
  the script: ``rknee.Z rknee.X rknee.Y`` for ``ZXY`` (intrinsic; first
  rotation first), ``rknee.z rknee.x rknee.y`` for extrinsic ``zxy``. A
  sequence that repeats a letter (``ZXZ``) gets ``.Z1 .X .Z2``. Named angle
  outputs (``angles`` lines) follow the joints.
- Missing values (singular or gap frames) are empty cells.

Read it back with e.g. ``numpy.genfromtxt(path, delimiter=",", names=True)``
or pandas.
"""
from __future__ import annotations

import io as _io

import numpy as np

from .c3d import angle_sources, result_units
from .safe import write_text


def angle_columns(name: str, sequence: str) -> list:
    """Column names of a joint's three angles.

    Parameters
    ----------
    name : str
    sequence : str
        Euler sequence, e.g. ``'ZXY'``.

    Returns
    -------
    list of str, length 3

    Examples
    --------
    >>> angle_columns("rknee", "ZXY")
    ['rknee.Z', 'rknee.X', 'rknee.Y']
    >>> angle_columns("r", "ZXZ")
    ['r.Z1', 'r.X', 'r.Z2']
    """
    seq = sequence or "ZXY"
    letters = list(seq)
    out = []
    for i, ch in enumerate(letters):
        if letters.count(ch) > 1:
            k = letters[: i + 1].count(ch)
            out.append(f"{name}.{ch}{k}")
        else:
            out.append(f"{name}.{ch}")
    return out


def result_table(result):
    """The CSV's columns and values.

    Returns
    -------
    columns : list of str, length C
    values : ndarray, shape (F, C)
        NaN where a value is missing.
    """
    trial = result.trial
    F = trial.n_frames
    cols = ["frame", "time"]
    blocks = [
        (trial.first_frame + np.arange(F)).reshape(F, 1).astype(float),
        (np.arange(F) / trial.rate).reshape(F, 1),
    ]
    for name in result.names:
        p = np.array(result.position(name), dtype=float)
        bad = np.asarray(result.singular(name), dtype=bool)
        p[bad] = np.nan
        cols += [f"{name}.x", f"{name}.y", f"{name}.z"]
        blocks.append(p)
    for name, _parent, seq in angle_sources(result):
        cols += angle_columns(name, seq)
        blocks.append(np.asarray(result.angles(name), dtype=float))
    return cols, np.hstack(blocks)


def format_table(columns, values) -> str:
    """CSV text of a table; integers for the frame column, empty cells for NaN."""
    buf = _io.StringIO()
    buf.write(",".join(columns) + "\n")
    for row in values:
        cells = []
        for j, v in enumerate(row):
            if np.isnan(v):
                cells.append("")
            elif j == 0:
                cells.append(str(int(v)))
            else:
                cells.append(repr(float(v)))
        buf.write(",".join(cells) + "\n")
    return buf.getvalue()


def write_csv(result, path, inputs=()) -> None:
    """Write a result as CSV (layout in the module docstring).

    Parameters
    ----------
    result : Result
    path : str or os.PathLike
        Written atomically; refused if it is the trial's source or in ``inputs``.
    inputs : sequence of path, optional
    """
    cols, values = result_table(result)
    src = getattr(result.trial, "source", None)
    write_text(path, format_table(cols, values), inputs=list(inputs) + ([src] if src else []))


__all__ = ["angle_columns", "format_table", "result_table", "write_csv", "result_units"]
