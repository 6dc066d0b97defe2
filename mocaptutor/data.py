"""The trials shipped with mocaptutor, by name.

``mt.data.trial("walk")`` is the one way to get a shipped trial; a file of your
own is read with ``mt.read_c3d(path)``. The two stay apart on purpose: a path
that does not exist is an error of ``read_c3d`` and never quietly becomes a
shipped trial of the same name. (Scripts are the one exception:
``mt.load_script("chapter_leg")`` takes a shipped script's name where no such
file exists; the script's ``source`` says which file was read.)

Names are file names without ``.c3d``:

- synthetic, one per motion of :mod:`mocaptutor.synth`: ``frankenstein``,
  ``calibration``, ``walk``, ``walk_noisy``, ``squat``, ``rom``,
  ``straight_leg``, ``random``;
- real (sources and licences in ``real/README.md`` and ``real/licenses/`` of
  :func:`mocaptutor.paths.data_dir`): ``PiG_Calibration3_FF``,
  ``PiG_Calibration3_noFF``, ``PiG_Motion3_FF``, ``PiG_Motion3_noFF`` (Vicon
  Nexus Plug-in Gait, lower body) and ``39_01`` (a CMU database walk).

Set ``MOCAPTUTOR_DATA`` to a directory laid out like the shipped one to use
other data under the same names.
"""
from __future__ import annotations

from pathlib import Path

from . import paths

__all__ = ["trial", "trials", "path"]


def trial(name: str, units: str | None = None):
    """Read a shipped trial.

    Parameters
    ----------
    name : str
        ``'walk'``, ``'PiG_Motion3_FF'``, ``'39_01'``... (see :func:`trials`).
    units : str, optional
        Convert to these units (``'mm'``, ``'in'``...), as :func:`mocaptutor.read_c3d`.

    Returns
    -------
    Trial

    Raises
    ------
    DataError
        When there is no shipped trial of that name (the message lists them).
    """
    from .io import read_c3d

    return read_c3d(path(name), units=units)


def trials(group: str | None = None) -> list:
    """Names of the shipped trials, of every group or of one (``'synthetic'``, ``'real'``, ``'cmu_39'``...)."""
    return list(paths.shipped_trials(group))


def path(name: str) -> Path:
    """The file of a shipped trial (for tools that want a path)."""
    return paths.trial_path(name)
