"""Each student's own performer, so that no exercise's answer is a number printed in the book.

The chapter's numbers (the 45 degrees of the root, the 6 in hip, the -2 in knee and ankle
shifts; section 13.5.2) belong to the book's performer. The exercises of notebooks 02-05
and 09 are asked about another one, drawn from the student's number:

- body proportions within human ranges (``mocaptutor.synth.perform(...,
  proportions="random", seed=student)``);
- a marker placement of its own (:func:`placement`): the back marker sits higher or lower
  than the book's, and the hip, knee and ankle markers further out from the joints, as on
  a person with wider hips, knees and ankles (or a thicker marker base).

The truth of the performance knows where the joints really are, so each checker finds
the right value for that student by running the lesson's own script.
"""
from __future__ import annotations

import inspect
from functools import lru_cache

import numpy as np

__all__ = ["DEFAULT_STUDENT", "placement", "calibration", "walk"]

#: The performer the notebooks are shipped with (a teacher hands out other numbers).
DEFAULT_STUDENT = 1


def placement(student: int) -> dict:
    """Where this student's performer wears its markers, relative to the book's placement.

    Parameters
    ----------
    student : int

    Returns
    -------
    dict of str to (float, float, float)
        Marker name -> displacement in mm in the marker's own segment frame (the
        ``misplace=`` of :func:`mocaptutor.synth.perform`): LBAK 12-30 mm higher or
        lower and 0-15 mm further back; the hip, knee and ankle markers 6-20 mm (each
        within 2 mm of the others, so the leg plane stays parallel to the leg's) further
        out to the side, both sides alike.
    """
    rng = np.random.default_rng([int(student), 13_5])
    up = rng.uniform(12.0, 30.0) * rng.choice([-1.0, 1.0])
    back = rng.uniform(0.0, 15.0)
    side = rng.uniform(6.0, 20.0)          # the leg's markers stand off further, all alike
    hip, knee, ankle = side + rng.uniform(-2.0, 2.0, size=3)
    return {
        "LBAK": (0.0, up, back),
        "RHIP": (hip, 0.0, 0.0), "LHIP": (-hip, 0.0, 0.0),
        "RKNE": (knee, 0.0, 0.0), "LKNE": (-knee, 0.0, 0.0),
        "RANK": (ankle, 0.0, 0.0), "LANK": (-ankle, 0.0, 0.0),
    }


def _perform(motion, student, **kwargs):
    from ..synth import perform

    if "proportions" in inspect.signature(perform).parameters:
        kwargs["proportions"] = "random"
    return perform(motion, seed=int(student), misplace=placement(student), **kwargs)


@lru_cache(maxsize=8)
def calibration(student: int = DEFAULT_STUDENT):
    """``student``'s performer holding the calibration pose (1 s at 30 frames/s, no noise).

    In that pose every true joint angle is zero, which is the chapter's test of a right set
    of parameters (13.5.2, 13.5.6).
    """
    return _perform("calibration", student, seconds=1.0, rate=30.0)


@lru_cache(maxsize=4)
def walk(student: int = DEFAULT_STUDENT):
    """``student``'s performer walking (2 s at 60 frames/s, no noise)."""
    return _perform("walk", student, seconds=2.0, rate=60.0)
