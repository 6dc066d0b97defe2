"""Where the shipped data and lessons live, and finding shipped things by name.

The shipped data are the example scripts (``scripts/``), one synthetic trial per
motion (``synthetic/``) and a few small real trials with their licences
(``real/``). The repository keeps them once, in ``data/`` (and the lesson
notebooks in ``notebooks/``); building the wheel copies both into the package
(``mocaptutor/_data/``, ``mocaptutor/_notebooks/``). The data directory is, in
this order:

1. ``$MOCAPTUTOR_DATA``, when set: a directory laid out like ``data/`` (it must
   hold ``scripts/``), which replaces the shipped data entirely;
2. the copy inside the installed package;
3. ``data/`` of the source tree the package is imported from (a checkout, or an
   editable install).

The current directory plays no part, so a notebook or a script finds the same
data from wherever it runs.
"""
from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from .errors import DataError

#: The environment variable naming a data directory that replaces the shipped one.
ENV = "MOCAPTUTOR_DATA"


def _package_dir(sub: str) -> Path:
    return Path(os.fspath(resources.files("mocaptutor"))) / sub


def _source_dir(sub: str) -> Path:
    return Path(__file__).resolve().parents[1] / sub


def data_dir() -> Path:
    """The data directory (the one holding ``scripts/``, ``synthetic/`` and ``real/``).

    Raises
    ------
    DataError
        When ``MOCAPTUTOR_DATA`` names a directory without ``scripts/``, or when
        the package has no data (neither an installed copy nor a source tree).
    """
    env = os.environ.get(ENV)
    if env:
        p = Path(env).expanduser()
        if not (p / "scripts").is_dir():
            raise DataError(f"{ENV}={env}: not a mocaptutor data directory (it needs a scripts/ folder, "
                            f"like data/ of the source tree); unset it to use the shipped data")
        return p
    for p in (_package_dir("_data"), _source_dir("data")):
        if (p / "scripts").is_dir():
            return p
    raise DataError(f"this installation of mocaptutor has no data (no {_package_dir('_data')}); "
                    f"reinstall it from a wheel or a source tree, or set {ENV} to a data directory")


def notebooks_dir() -> Path:
    """The directory of the lesson notebooks shipped with the package.

    Raises
    ------
    DataError
        When the installation has no notebooks.
    """
    for p in (_package_dir("_notebooks"), _source_dir("notebooks")):
        if p.is_dir() and any(p.glob("*.ipynb")):
            return p
    raise DataError(f"this installation of mocaptutor has no lesson notebooks (no {_package_dir('_notebooks')}); "
                    f"reinstall it from a wheel or a source tree")


def is_name(text) -> bool:
    """True when ``text`` can be the name of a shipped thing: no directory part (``'walk'``, ``'chapter_leg.mcs'``)."""
    s = os.fspath(text)
    return bool(s) and os.sep not in s and (os.altsep is None or os.altsep not in s) and s not in (".", "..")


def shipped_scripts() -> dict:
    """Shipped scripts by name: ``{'chapter_leg': Path(.../scripts/chapter_leg.mcs), ...}``."""
    return {p.stem: p for p in sorted((data_dir() / "scripts").glob("*.mcs"))}


def shipped_trials(group: str | None = None) -> dict:
    """Shipped C3D trials by name (the file name without ``.c3d``), in a stable order.

    Parameters
    ----------
    group : str, optional
        Only the trials of one folder: ``'synthetic'``, ``'real'``, or a folder of
        ``real/`` (``'btk_pig_lowerbody'``, ``'cmu_39'``).

    Returns
    -------
    dict
        ``{'walk': Path(.../synthetic/walk.c3d), 'PiG_Motion3_FF': ..., '39_01': ...}``.
    """
    d = data_dir()
    found = {"synthetic": sorted((d / "synthetic").glob("*.c3d"))}
    for sub in sorted(p for p in (d / "real").glob("*") if p.is_dir()):
        found[sub.name] = sorted(sub.glob("*.c3d"))
    if group is None:
        files = [p for ps in found.values() for p in ps]
    elif group == "real":
        files = [p for k, ps in found.items() if k != "synthetic" for p in ps]
    elif group in found:
        files = found[group]
    else:
        raise DataError(f"no shipped group of trials called {group!r} (groups: {', '.join(trial_groups())})")
    return {p.stem: p for p in files}


def trial_groups() -> list:
    """Names of the shipped groups of trials: ``synthetic``, ``real`` and each folder of ``real/``."""
    d = data_dir()
    return ["synthetic", "real"] + sorted(p.name for p in (d / "real").glob("*") if p.is_dir())


def script_path(name: str) -> Path:
    """A shipped script, by name with or without ``.mcs`` (``'chapter_leg'``).

    Raises
    ------
    DataError
        When there is no shipped script of that name (the message lists them).
    """
    return _shipped_file(name, ".mcs", shipped_scripts(), "script file", "script")


def trial_path(name: str) -> Path:
    """A shipped trial, by name with or without ``.c3d`` (``'walk'``, ``'PiG_Motion3_FF'``, ``'39_01'``).

    Raises
    ------
    DataError
        When there is no shipped trial of that name (the message lists them).
    """
    return _shipped_file(name, ".c3d", shipped_trials(), "file", "trial")


def _shipped_file(name, ext, table, missing, kind) -> Path:
    stem = name[: -len(ext)] if name.lower().endswith(ext) else name
    if stem not in table:
        raise DataError(f"{name}: no such {missing}, and no shipped {kind} of that name (shipped {kind}s: "
                        f"{', '.join(table)})")
    return table[stem]


def notebook_path(name: str) -> Path:
    """A shipped lesson notebook (:func:`notebooks_dir`), by name with or without ``.ipynb`` (``'04_the_knee'``)."""
    p = notebooks_dir() / (name if name.endswith(".ipynb") else name + ".ipynb")
    if not p.is_file():
        raise DataError(f"{p}: no such notebook")
    return p


def real_path(*parts: str) -> Path:
    """A file under ``real/`` of the data (``real_path('btk_pig_lowerbody', 'PiG_Motion3_FF.c3d')``)."""
    p = data_dir().joinpath("real", *parts)
    if not p.exists():
        raise DataError(f"{p}: no such file in the shipped real data")
    return p


def synthetic_path(*parts: str) -> Path:
    """A file under ``synthetic/`` of the data."""
    p = data_dir().joinpath("synthetic", *parts)
    if not p.exists():
        raise DataError(f"{p}: no such file in the shipped synthetic data")
    return p
