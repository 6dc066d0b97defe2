"""Notebook 05, the ankle (section 13.5.2): the whole first pass of the right leg and the checkers."""
from __future__ import annotations

import numpy as np

from .. import errors
from .nb02 import calibration, run_on_calibration
from . import as_text, check_offset, checker, correct, joint_error, notebook_script, wrong

__all__ = ["ANKLE_SCRIPT", "calibration", "ankle_error", "check_ankle_shift", "check_ankle_axis"]

#: The script, as notebook 05_the_ankle shows it (the one copy).
ANKLE_SCRIPT = notebook_script("05_the_ankle")


def ankle_error(result, truth) -> np.ndarray:
    """Distance of the script's ``rankle`` from the true ankle joint in each frame, shape (F,)."""
    return joint_error(result, truth, "rankle")


def check_ankle_shift(value):
    """Exercise 1: the ``ankle_shift`` that puts ``rankle`` on the true ankle joint (calibration pose)."""
    return check_offset(value, ANKLE_SCRIPT, "ankle_shift", "rankle", "ankle",
                        "like the knee: the ankle marker is on the outside of the ankle.")


@checker(as_text, "answer with an axis token as a string; from the ankle, where is RKNE?",
         "answer with an axis token as a string, e.g. 'x+'.")
def check_ankle_axis(token):
    """Exercise 2: the token in ``orient rankle RKNE ?? RHIP Z+`` that gives rankle rknee's frame."""
    text = ANKLE_SCRIPT.replace("orient rankle RKNE Y+ RHIP Z+", f"orient rankle RKNE {token.strip()} RHIP Z+")
    try:
        r = run_on_calibration(text)
    except errors.MocaptutorError as exc:
        return wrong(f"that orient does not run: {exc}")
    if np.allclose(r.orientation("rankle"), r.orientation("rknee"), atol=1e-6):
        return correct("y+ at the ankle points at the knee marker, the same line as -y of the knee "
                       "pointing at the ankle marker, and both z axes lean towards RHIP: the two "
                       "frames are the same, both normal to one leg plane.")
    return wrong(f"with {token.strip()!r} rankle's frame differs from rknee's: "
                 "which of its axes should point up the shin?")
