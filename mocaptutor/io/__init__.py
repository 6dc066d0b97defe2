"""Reading trials and writing results: C3D, BVH, CSV and OpenSim's TRC and MOT.

=================  ==============================================================
:func:`read_c3d`    C3D file -> :class:`~mocaptutor.trial.Trial`
:func:`write_trial` Trial -> C3D file
:func:`write_c3d`   processing result -> C3D (input + virtual markers, axes, angles)
:func:`write_bvh`   processing result -> BVH (skeleton from the script's ``joint`` lines)
:func:`write_csv`   processing result -> CSV (one row per frame)
:func:`write_trc`   trial or result -> OpenSim TRC markers (:func:`read_trc` reads them back)
:func:`write_mot`   result or fit -> OpenSim MOT angles (:func:`read_mot` reads them back)
:func:`write_result` picks C3D, BVH or CSV from the file's extension
=================  ==============================================================

Every writer is atomic and refuses to overwrite its input (:mod:`.safe`).
"""
from __future__ import annotations

import importlib
import os

from ..errors import DataError

# The readers and writers are imported when first used (BVH needs scipy, the C3D writer and CSV
# are not needed to read a trial), so the first read_c3d stays quick.
_NAMES = {"read_c3d": ".c3d_read", "check_c3d": ".c3d_check", "write_c3d": ".c3d", "write_trial": ".c3d",
          "write_bvh": ".bvh", "write_csv": ".csv",
          "read_mot": ".opensim", "read_trc": ".opensim", "write_mot": ".opensim", "write_trc": ".opensim"}
_FORMATS = {".c3d": "write_c3d", ".bvh": "write_bvh", ".csv": "write_csv"}


def __getattr__(name):
    if name in _NAMES:
        value = getattr(importlib.import_module(_NAMES[name], __name__), name)
        globals()[name] = value
        return value
    if name == "WRITERS":  # output formats by file extension
        return {ext: __getattr__(fn) for ext, fn in _FORMATS.items()}
    raise AttributeError(f"module 'mocaptutor.io' has no attribute {name!r}")


def read_trial(path, units=None):
    """Read a trial file (C3D) into a Trial; see :func:`read_c3d`."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext != ".c3d":
        raise DataError(f"{os.fspath(path)}: cannot read {ext or 'files without extension'}; use a .c3d file")
    return __getattr__("read_c3d")(path, units=units)


def write_result(result, path, **options):
    """Write a processing result in the format given by ``path``'s extension.

    Parameters
    ----------
    result : Result
    path : str or os.PathLike
        Ends in ``.c3d``, ``.bvh`` or ``.csv``.
    **options
        Passed to the writer (e.g. ``order=`` and ``fill=`` for BVH).
    """
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in _FORMATS:
        raise ValueError(
            f"{os.fspath(path)}: unknown output format {ext or '(no extension)'!r}; "
            f"use one of {', '.join(_FORMATS)}"
        )
    writer = __getattr__(_FORMATS[ext])
    return writer(result, path, **options)


__all__ = [
    "check_c3d", "read_c3d", "read_trial", "write_bvh", "write_c3d", "write_csv",
    "write_result", "write_trial", "WRITERS", "write_trc", "read_trc", "write_mot", "read_mot",
]
