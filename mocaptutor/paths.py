"""Where the shipped data lives: scripts, synthetic trials and real trials.

The lessons and examples read ``data/`` of a mocaptutor checkout. It is found,
in this order, from the environment variable ``MOCAPTUTOR_DATA``, from the
current directory and its parents (a notebook runs in ``notebooks/``, beside
``data/``), and from the source tree the package was installed from.
"""
from __future__ import annotations

import os
from pathlib import Path

from .errors import DataError


def data_dir() -> Path:
    """The ``data/`` directory (the one holding ``scripts/``)."""
    candidates = []
    env = os.environ.get("MOCAPTUTOR_DATA")
    if env:
        candidates.append(Path(env))
    here = Path.cwd().resolve()
    candidates += [p / "data" for p in (here, *here.parents)]
    candidates.append(Path(__file__).resolve().parents[1] / "data")
    for c in candidates:
        if (c / "scripts").is_dir():
            return c
    raise DataError("cannot find mocaptutor's data/ directory (with data/scripts/ in it): run from a "
                    "mocaptutor checkout or set MOCAPTUTOR_DATA to its data/ directory")


def script_path(name: str) -> Path:
    """A shipped script, by file name with or without ``.mcs`` (``'chapter_leg'``)."""
    p = data_dir() / "scripts" / (name if name.endswith(".mcs") else name + ".mcs")
    if not p.is_file():
        have = ", ".join(sorted(q.stem for q in (data_dir() / "scripts").glob("*.mcs")))
        raise DataError(f"{p}: no such script (shipped scripts: {have})")
    return p


def notebook_path(name: str) -> Path:
    """A lesson notebook beside ``data/``, by name with or without ``.ipynb`` (``'04_the_knee'``)."""
    p = data_dir().parent / "notebooks" / (name if name.endswith(".ipynb") else name + ".ipynb")
    if not p.is_file():
        raise DataError(f"{p}: no such notebook")
    return p


def real_path(*parts: str) -> Path:
    """A file under ``data/real/`` (``real_path('btk_pig_lowerbody', 'PiG_Motion3_FF.c3d')``)."""
    p = data_dir().joinpath("real", *parts)
    if not p.exists():
        raise DataError(f"{p}: no such file under data/real/")
    return p


def synthetic_path(*parts: str) -> Path:
    """A file under ``data/synthetic/``."""
    p = data_dir().joinpath("synthetic", *parts)
    if not p.exists():
        raise DataError(f"{p}: no such file under data/synthetic/")
    return p
