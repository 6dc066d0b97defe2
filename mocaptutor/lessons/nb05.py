"""Notebook 05, the ankle (section 13.5.2): the whole first pass of the right leg and the checkers."""
from __future__ import annotations

import numpy as np

from .nb02 import calibration
from . import best_offset, check_offset, joint_error, notebook_script, OFFSET_TOL
from .answers import expects
from .labwork import StepLab

__all__ = ["ANKLE_SCRIPT", "calibration", "ankle_error", "check_ankle_shift", "LEFT_ANKLE_SCRIPT",
           "best_ankle_shift", "best_left_ankle_shift", "check_left_ankle_shift"]

#: The script, as notebook 05_the_ankle shows it (the one copy).
ANKLE_SCRIPT = notebook_script("05_the_ankle")


def ankle_error(result, truth) -> np.ndarray:
    """Distance of the script's ``rankle`` from the true ankle joint in each frame, shape (F,)."""
    return joint_error(result, truth, "rankle")


#: The left ankle built with the right ankle's tokens; the sign of the move is the exercise.
LEFT_ANKLE_SCRIPT = """\
units in
param lankle_shift 0      # the left ankle joint from LANK along lankle's x

pass 1
position lankle LANK LKNE 0
orient lankle LKNE Y+ LHIP Z+
move lankle lankle_shift 0 0
"""


def best_ankle_shift(student=None) -> float:
    """The ``ankle_shift`` that puts ``rankle`` closest to ``student``'s true ankle joint, inches."""
    return best_offset(ANKLE_SCRIPT, "ankle_shift", "rankle", student)


@expects(best_ankle_shift, tol=OFFSET_TOL)
def check_ankle_shift(value, student=None):
    """Exercise 1: the ``ankle_shift`` that puts ``rankle`` on the true ankle joint (calibration pose)."""
    return check_offset(value, ANKLE_SCRIPT, "ankle_shift", "rankle", "ankle",
                        "like the knee: the ankle marker is on the outside of the ankle.", student)


def best_left_ankle_shift(student=None) -> float:
    """The ``lankle_shift`` of :data:`LEFT_ANKLE_SCRIPT` that puts ``lankle`` closest to
    ``student``'s true left ankle joint, inches."""
    return best_offset(LEFT_ANKLE_SCRIPT, "lankle_shift", "lankle", student)


@expects(best_left_ankle_shift, tol=OFFSET_TOL)
def check_left_ankle_shift(value, student=None):
    """Exercise 2: the ``lankle_shift`` of :data:`LEFT_ANKLE_SCRIPT` (the right ankle's tokens on
    the left leg) that puts ``lankle`` on the true left ankle joint."""
    return check_offset(value, LEFT_ANKLE_SCRIPT, "lankle_shift", "lankle", "left ankle",
                        "x = y × z: work out where lankle's +x points on the left leg (inwards or "
                        "outwards?) before you choose the sign.", student)


# --- the lab exercise: write the ankle's three lines --------------------------------------------
_LAB = StepLab(ANKLE_SCRIPT, "position rankle",
               "position rankle RANK RKNE 0\norient rankle RKNE Y+ RHIP Z+\nmove rankle {value:.2f} 0 0\n",
               "ankle_shift", "rankle", "ankle", best_ankle_shift,
               "start at the ankle marker, give rankle a frame whose x is normal to the "
               "leg plane, and step along x to the joint.", "05")

lab_start, lab_solution, check_lab = _LAB.functions(__name__)
