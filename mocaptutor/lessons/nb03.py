"""Notebook 03, the hip (section 13.5.2): the script up to the right hip, and the checkers.

The hip joint is placed at the root and moved along the root's own x axis by
``hip_width`` (the chapter's 6 inches). The exercises are checked against the
synthetic performer's true hip joint in the calibration pose.
"""
from __future__ import annotations

import numpy as np

from ..runner import run
from ..script import parse_script

from .nb02 import calibration
from . import (best_offset, check_offset, checker, correct, joint_error, notebook_script,
               number, wrong, OFFSET_TOL)
from .answers import expects
from .labwork import StepLab

__all__ = ["HIP_SCRIPT", "calibration", "hip_error", "check_hip_width"]

#: The script, as notebook 03_the_hip shows it (the one copy).
HIP_SCRIPT = notebook_script("03_the_hip")


def hip_error(result, truth) -> np.ndarray:
    """Distance of the script's ``rhips`` from the true right hip joint in each frame, shape (F,)."""
    return joint_error(result, truth, "rhips")


def best_hip_width(student=None) -> float:
    """The ``hip_width`` that puts ``rhips`` on ``student``'s true hip joint, inches."""
    return best_offset(HIP_SCRIPT, "hip_width", "rhips", student)


@expects(best_hip_width, tol=OFFSET_TOL)
def check_hip_width(value, student=None):
    """Exercise 1: the ``hip_width`` that puts ``rhips`` on the true hip joint (calibration pose)."""
    return check_offset(value, HIP_SCRIPT, "hip_width", "rhips", "hip",
                        "try a few values with the slider or with mt.run(..., params={'hip_width': w}) "
                        "and watch hip_error.", student)


# --- the lab exercise: write the hip's two lines ---------------------------------------------
_LAB = StepLab(HIP_SCRIPT, "position rhips",
               "position rhips root RHIP 0\nmove rhips {value:.2f} 0 0\n",
               "hip_width", "rhips", "hip", best_hip_width,
               "put rhips at the root with the root's frame, then move it along that "
               "frame's x by your performer's hip width.", "03")

lab_start, lab_solution, check_lab = _LAB.functions(__name__)


# --- exercise 2: the same point, another frame ------------------------------------------------
#: The walk the notebook shows (the book's performer).
WALK = dict(seconds=2.0, rate=60.0, seed=1)
#: The hip's first line with its markers swapped: the same point, but RHIP's orientation.
SWAPPED = ("position rhips root RHIP 0", "position rhips RHIP root 1")


def swapped_error() -> float:
    """Mean distance (in) over the notebook's walk of rhips from the true hip joint when the
    script says ``position rhips RHIP root 1`` (the same point, RHIP's orientation)."""
    from ..synth import perform

    walk = perform("walk", **WALK)
    text = HIP_SCRIPT.replace(*SWAPPED)
    r = run(parse_script(text, source="<lesson>"), walk.trial)
    return float(np.nanmean(hip_error(r, walk.truth)))


@expects(swapped_error, tol=0.01)
@checker(number, "replace the line in the script text (text.replace(...)), run it on the walk, "
         "and average nb03.hip_error over the frames.",
         "{answer} is not a length in inches.")
def check_swapped(v):
    """Exercise 2: the mean distance from the true hip over the walk with the swapped line."""
    want = swapped_error()
    if abs(v - want) <= 0.01:
        return correct("the point is the same, but RHIP is a real marker with no frame of its own "
                       "(the lab's axes), so the move goes along the lab's x while the pelvis turns.")
    if abs(v) < 0.01:
        return wrong("0 is the error of the chapter's line; the question is about the swapped one.")
    return wrong(f"{v:g} in is {'too much' if v > want else 'too little'}: average over every frame "
                 "of the walk.")
