"""Notebook 02, the root (section 13.5.2): the root's script and the checkers.

The script is the chapter's three root commands with the 45 degrees named
``root_tilt`` so that a slider can move it. The exercises are checked on the
synthetic performer's calibration pose, in which every true joint angle is zero.
"""
from __future__ import annotations

import numpy as np

from ..runner import run
from ..script import parse_script
from . import checker, correct, notebook_script, number, wrong
from .answers import expects

__all__ = ["ROOT_SCRIPT", "calibration", "run_on_calibration", "check_tilt",
           "check_untilted_angle", "best_tilt", "untilted_angle"]

#: The script, as notebook 02_the_root shows it (the one copy).
ROOT_SCRIPT = notebook_script("02_the_root")


def calibration(student=None):
    """``student``'s performer standing in the calibration pose (1 s at 30 frames/s, no noise).

    Its proportions and marker placement are its own, not the book's
    (:mod:`mocaptutor.lessons.performers`); every true joint angle is zero.
    """
    from .performers import DEFAULT_STUDENT, calibration as _calibration

    return _calibration(DEFAULT_STUDENT if student is None else int(student))


def run_on_calibration(script_text: str, student=None, **params):
    """Run ``script_text`` on ``student``'s :func:`calibration` with the given parameter values."""
    return run(parse_script(script_text, source="<lesson>"), calibration(student).trial, params=params)


def _root_x_angle(tilt: float, student=None) -> float:
    """Mean X angle (the middle of ZXY) of the root in the calibration pose, degrees."""
    return float(np.nanmean(run_on_calibration(ROOT_SCRIPT, student, root_tilt=tilt).angles("root")[:, 1]))


def best_tilt(student=None) -> float:
    """The ``root_tilt`` that makes the root's X angle zero on ``student``'s performer, degrees.

    The X angle falls by one degree per degree of tilt, so one run at tilt 0 gives it."""
    return -_root_x_angle(0.0, student)


@expects(best_tilt, tol=0.5)
@checker(number, "in the calibration pose the performer stands like the skeleton's rest pose, "
         "so every root angle should be 0: move the slider until X reads 0.",
         "{answer} is not a number of degrees.")
def check_tilt(v, student=None):
    """Exercise 1: the ``root_tilt`` that makes the root's angles zero in the calibration pose."""
    x = _root_x_angle(v, student)
    if abs(x) < 0.5:
        return correct(f"root_tilt = {v:g} puts the root's X angle at {round(x, 2) + 0.0:.2f} degrees: "
                       "on this performer LBAK sits that far above the back direction.")
    side = "tilted too far" if x > 0 else "not tilted far enough"
    return wrong(f"with root_tilt = {v:g} the root's X angle is {x:.1f} degrees ({side}).")


def untilted_angle(student=None) -> float:
    """The root's X angle (degrees) in the calibration pose with no rotate (``root_tilt`` 0)."""
    return _root_x_angle(0.0, student)


@expects(untilted_angle, tol=1.0)
@checker(number, "run the script with params={'root_tilt': 0} (or drag the slider to 0) "
         "and read the root's X angle; think about its sign too.",
         "{answer} is not a number of degrees.")
def check_untilted_angle(v, student=None):
    """Exercise 2: the root's X angle (degrees) in the calibration pose when ``root_tilt`` is 0."""
    x = untilted_angle(student)
    if abs(v - x) < 1.0:
        return correct(f"about {x:.0f} degrees: without the rotate, z aims at LBAK (up and back) "
                       "instead of straight back, so the frame is turned that far about x.")
    if abs(v + x) < 1.0:
        return wrong("right size, wrong sign: the right-hand rule about +x says which way is positive.")
    return wrong(f"not {v:g}: compare the root's z axis with the lab's +Z when root_tilt is 0.")


# --- the lab exercise: write the root's three lines -----------------------------------------
def lab_start() -> str:
    """What the lab starts with: the units and the pass, no root yet."""
    from .labwork import start_text

    return start_text(ROOT_SCRIPT, "position root")


def lab_solution(student=None) -> str:
    """The root's three lines for ``student``'s performer (the teacher's solution)."""
    return lab_start() + ("position root RHIP LHIP .5\norient root RHIP x+ LBAK z+\n"
            f"rotate root x+ {best_tilt(student):.2f}\n")


@expects(lab_solution)
def check_lab(lab, student=None):
    """Lab exercise: a ScriptLab on ``student``'s calibration pose whose ``root`` has the true
    root's position and frame (within 1 degree)."""
    from .labwork import check_frame, with_solution

    def check(lab):
        return check_frame(lab, "root", "root", calibration(student), 1.0,
                           "write the three commands that make the root: where it goes, how it is "
                           "aimed, and the turn that brings z to point straight back.")

    return with_solution(check, lab, lab_solution(student), "notebook 02's lab exercise")
