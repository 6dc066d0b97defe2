"""The generated trials in ``data/synthetic``: what they are and how to remake them.

Every file is made by :func:`~mocaptutor.synth.perform.perform` with fixed
arguments and a fixed seed, so the set can be regenerated bit for bit on the same
numpy/scipy and compared array by array on any other::

    python -m mocaptutor.synth generate data/synthetic
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .perform import load, perform

__all__ = ["DATASET", "generate", "compare"]

#: File name -> keyword arguments of perform().
DATASET = {
    "frankenstein.c3d": dict(motion="frankenstein", seconds=0.5, rate=100.0, markers="both", seed=0),
    "calibration.c3d": dict(motion="calibration", seconds=1.0, rate=100.0, markers="both", seed=0),
    "walk.c3d": dict(motion="walk", seconds=2.2, rate=100.0, markers="both", seed=1),
    "walk_noisy.c3d": dict(motion="walk", seconds=2.2, rate=100.0, markers="full", seed=1,
                           noise_mm=1.0, tissue_mm=3.0, gaps=3),
    "squat.c3d": dict(motion="squat", seconds=3.0, rate=100.0, markers="both", seed=0),
    "rom.c3d": dict(motion="rom", seconds=6.0, rate=50.0, markers="both", seed=0),
    "straight_leg.c3d": dict(motion="straight_leg", seconds=2.0, rate=100.0, markers="both", seed=0),
    "random.c3d": dict(motion="random", seconds=4.0, rate=60.0, markers="both", seed=0),
}


def generate(directory, names=None) -> list:
    """Write the data set (or the files in ``names``) to ``directory``; returns the paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for fname, kw in DATASET.items():
        if names and fname not in names:
            continue
        path = d / fname
        perform(**kw).save(path)
        out.append(path)
    return out


def compare(a, b, atol: float = 1e-4) -> list:
    """Differences between two files written by :func:`~mocaptutor.synth.perform.save`.

    Parameters
    ----------
    a, b : path
    atol : float
        Tolerance on positions (inches) and angles (degrees).

    Returns
    -------
    list of str
        One line per difference; empty when the files agree.
    """
    pa, pb = load(a), load(b)
    diffs = []
    if pa.settings != pb.settings:
        diffs.append("settings differ")
    if pa.truth.params != pb.truth.params:
        diffs.append("parameters differ")
    if [tuple(vars(j).values()) for j in pa.truth.joints] != [tuple(vars(j).values()) for j in pb.truth.joints]:
        diffs.append("skeletons differ")
    if pa.trial.rate != pb.trial.rate or pa.trial.n_frames != pb.trial.n_frames:
        return diffs + ["rate or frame count differs"]
    if set(pa.trial.markers) != set(pb.trial.markers):
        diffs.append("marker names differ")
    for k in sorted(set(pa.trial.markers) & set(pb.trial.markers)):
        x, y = pa.trial.markers[k], pb.trial.markers[k]
        if not np.allclose(x, y, atol=atol, rtol=0, equal_nan=True):
            diffs.append(f"marker {k} differs")
    for j in pa.truth.names:
        if not np.allclose(pa.truth.position(j), pb.truth.position(j), atol=atol, rtol=0):
            diffs.append(f"true position of {j} differs")
        if not np.allclose(pa.truth.angles(j), pb.truth.angles(j), atol=atol, rtol=0):
            diffs.append(f"true angles of {j} differ")
    return diffs
