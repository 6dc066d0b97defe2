"""How far a result's virtual markers are from the true joints of a performer.

A synthetic performer (:func:`mocaptutor.synth.perform`) comes with the answer, so a
script a student writes can be measured, joint by joint: where the marker is against
where the joint is (a distance in the result's length unit), and how its frame is turned
against the joint's frame (the angle of the rotation between them, in degrees).

>>> import mocaptutor as mt
>>> perf = mt.synth.perform("walk", seconds=0.5, rate=60, seed=1)
>>> r = mt.run("units in\\nposition root RHIP LHIP .5\\norient root RHIP x+ LBAK z+\\nrotate root x+ 45",
...            perf.trial)
>>> e = joint_errors(r, perf.truth)
>>> bool(e["root"].position.max() < 1e-9), bool(e["root"].angle.max() < 1e-6)
(True, True)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["JointError", "joint_errors", "frame_angle"]


@dataclass(frozen=True)
class JointError:
    """Errors of one marker against its true joint, per frame.

    Attributes
    ----------
    position : ndarray, shape (F,)
        Distance from the true joint, in the result's units (NaN where either is undefined).
    angle : ndarray, shape (F,)
        Angle of the rotation from the true frame to the marker's frame, degrees, in [0, 180].
    """

    position: np.ndarray
    angle: np.ndarray


def frame_angle(Ra, Rb) -> np.ndarray:
    """Angle of the rotation that turns frame ``Ra`` into ``Rb``, degrees.

    Parameters
    ----------
    Ra, Rb : ndarray, shape (F, 3, 3)
        Columns = unit axes.

    Returns
    -------
    ndarray, shape (F,)
        In [0, 180]; NaN where either frame is NaN. Computed as
        ``2 arcsin(|Ra - Rb| / (2 sqrt 2))`` (Frobenius norm), which equals
        ``arccos((trace(Ra^T Rb) - 1) / 2)`` but keeps its precision near zero.
    """
    d = np.linalg.norm(np.asarray(Ra, float) - np.asarray(Rb, float), axis=(-2, -1))
    return np.degrees(2.0 * np.arcsin(np.clip(d / (2.0 * np.sqrt(2.0)), 0.0, 1.0)))


def joint_errors(result, truth, names=None) -> dict:
    """Position and orientation error of every result marker that names a true joint.

    Parameters
    ----------
    result : Result
    truth : mocaptutor.synth.Truth
        Converted to the result's units first.
    names : list of str, optional
        Which markers (default: every virtual marker of the result that the truth has).

    Returns
    -------
    dict of str to JointError
    """
    units = getattr(result, "units", None)
    if units and hasattr(truth, "to_units"):
        truth = truth.to_units(units)
    have = set(truth.names)
    names = [n for n in (result.names if names is None else names) if n in have and n in result.names]
    out = {}
    for n in names:
        d = np.linalg.norm(result.position(n) - truth.position(n), axis=-1)
        out[n] = JointError(d, frame_angle(truth.orientation(n), result.orientation(n)))
    return out
