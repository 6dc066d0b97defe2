"""Notebook 00, coordinate systems (section 13.5 and 13.5.1): data for the figures and checkers.

- :func:`lab_tripod`: one tripod at the origin, aligned with the lab (the chapter's axes).
- :func:`turning_tripod`: a tripod that turns a full circle about one of its own axes,
  next to a fixed lab tripod, for the right-hand rule.
- :func:`truth_data`: the synthetic performer's true joint frames, ready to draw.
- :func:`check_forward`, :func:`check_turn`: the exercises.
"""
from __future__ import annotations

import numpy as np

from .. import frames
from ..widgets.data import MotionData
from . import checker, correct, wrong
from .answers import expects

__all__ = ["lab_tripod", "turning_tripod", "truth_data", "axis_vector", "check_forward",
           "check_turn"]

_NAMES = {"x+": "right", "x-": "left", "y+": "up", "y-": "down", "z+": "back (behind the performer)",
          "z-": "forward (where the performer faces)"}


_LAB = frames.Marker.captured(np.zeros((1, 3)))  # one frame at the origin, aligned with the lab


def lab_tripod() -> MotionData:
    """A single tripod at the origin whose axes are the lab's (one frame, inches)."""
    return MotionData(positions={"lab": np.zeros((1, 3))},
                      orientations={"lab": frames.identity(1)}, rate=1.0, units="in")


def turning_tripod(axis: str = "y+", n_frames: int = 73, rate: float = 12.0) -> MotionData:
    """A tripod ``turning`` one full turn about its own ``axis`` (right-hand rule), and a fixed ``lab`` tripod.

    Frame i is turned by 360 * i / (n_frames - 1) degrees, through :func:`mocaptutor.frames.rotate`.
    """
    ax = frames.parse_axis(axis)
    degrees = np.linspace(0.0, 360.0, n_frames)
    turned = np.stack([frames.rotate(_LAB, ax, d).orientation[0] for d in degrees])
    return MotionData(
        positions={"lab": np.tile([-1.5, 0.0, 0.0], (n_frames, 1)),
                   "turning": np.tile([1.5, 0.0, 0.0], (n_frames, 1))},
        orientations={"lab": frames.identity(n_frames), "turning": turned},
        rate=rate, units="in")


def truth_data(performance) -> MotionData:
    """The captured markers and the true joint frames of a synthetic performance, as drawable data."""
    truth = performance.truth
    bones = [(j.name, j.parent) for j in truth.joints if j.parent is not None]
    return MotionData(real=dict(performance.trial.markers), positions=dict(truth.positions),
                      orientations=dict(truth.orientations), bones=bones, rate=truth.rate,
                      units=truth.units)


def axis_vector(answer) -> np.ndarray | None:
    """A unit lab direction from an axis token (``"z-"``) or a 3-vector; None if it is neither."""
    if isinstance(answer, str):
        try:
            a = frames.parse_axis(answer.strip())
        except ValueError:
            return None
        v = np.zeros(3)
        v[a.index] = a.sign
        return v
    try:
        v = np.asarray(answer, dtype=float).reshape(3)
    except (TypeError, ValueError):
        return None
    n = np.linalg.norm(v)
    return v / n if n > 0 else None


def _token(v) -> str:
    i = int(np.argmax(np.abs(v)))
    return "xyz"[i] + ("+" if v[i] > 0 else "-")


@expects(lambda: "z-", choice=True)
@checker(axis_vector, "answer with an axis token such as 'x+'; remember which way +Z points.",
         "{answer} is not an axis token (x+ x- y+ y- z+ z-) or a 3-vector.")
def check_forward(v):
    """Exercise 1: the signed lab axis the performer faces in the chapter's conventions."""
    if np.allclose(v, [0.0, 0.0, -1.0], atol=1e-6):
        return correct("+Z points backwards, so the performer faces -Z (the feet point along -Z too).")
    return wrong(f"{_token(v)} points {_NAMES[_token(v)].split(' (')[0]}; "
                 "the chapter's +Z points backwards.")


@expects(lambda: "y-", choice=True)
@checker(axis_vector, "curl the fingers of your right hand about +x, thumb along +x: where does z go?",
         "{answer} is not an axis token (x+ x- y+ y- z+ z-) or a 3-vector.")
def check_turn(v):
    """Exercise 2: after ``rotate m x+ 90`` (m starting aligned with the lab), where does m's z axis point?"""
    z = frames.rotate(_LAB, frames.parse_axis("x+"), 90.0).orientation[0][:, 2]
    if np.allclose(v, z, atol=1e-6):
        return correct(f"z turns from back to {_token(z)} ({_NAMES[_token(z)]}); "
                       "the root's `rotate root x+ 45` goes half of that way (13.5.2).")
    return wrong(f"not {_token(v)}: with the thumb along +x, the fingers carry y towards z; "
                 "follow z a quarter turn further.")
