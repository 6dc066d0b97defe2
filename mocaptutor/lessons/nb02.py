"""Notebook 02, the root (section 13.5.2): the root's script and the checkers.

The script is the chapter's three root commands with the 45 degrees named
``root_tilt`` so that a slider can move it. The exercises are checked on the
synthetic performer's calibration pose, in which every true joint angle is zero.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..runner import run
from ..script import parse_script
from ..synth import perform
from . import checker, correct, notebook_script, number, wrong

__all__ = ["ROOT_SCRIPT", "calibration", "run_on_calibration", "check_tilt",
           "check_untilted_angle"]

#: The script, as notebook 02_the_root shows it (the one copy).
ROOT_SCRIPT = notebook_script("02_the_root")


@lru_cache(maxsize=1)
def calibration():
    """The synthetic performer standing in the calibration pose (1 s at 30 frames/s, no noise)."""
    return perform("calibration", seconds=1.0, rate=30.0, seed=0)


def run_on_calibration(script_text: str, **params):
    """Run ``script_text`` on :func:`calibration` with the given parameter values."""
    return run(parse_script(script_text, source="<lesson>"), calibration().trial, params=params)


def _root_x_angle(tilt: float) -> float:
    """Mean X angle (the middle of ZXY) of the root in the calibration pose, degrees."""
    return float(np.nanmean(run_on_calibration(ROOT_SCRIPT, root_tilt=tilt).angles("root")[:, 1]))


@checker(number, "in the calibration pose the performer stands like the skeleton's rest pose, "
         "so every root angle should be 0: move the slider until X reads 0.",
         "{answer} is not a number of degrees.")
def check_tilt(v):
    """Exercise 1: the ``root_tilt`` that makes the root's angles zero in the calibration pose."""
    x = _root_x_angle(v)
    if abs(x) < 0.5:
        return correct(f"root_tilt = {v:g} puts the root's X angle at {round(x, 2) + 0.0:.2f} degrees; "
                       "LBAK sits 45 degrees above the back direction on this performer.")
    side = "tilted too far" if x > 0 else "not tilted far enough"
    return wrong(f"with root_tilt = {v:g} the root's X angle is {x:.1f} degrees ({side}).")


@checker(number, "run the script with params={'root_tilt': 0} (or drag the slider to 0) "
         "and read the root's X angle; think about its sign too.",
         "{answer} is not a number of degrees.")
def check_untilted_angle(v):
    """Exercise 2: the root's X angle (degrees) in the calibration pose when ``root_tilt`` is 0."""
    x = _root_x_angle(0.0)
    if abs(v - x) < 2.0:
        return correct(f"about {x:.0f} degrees: without the rotate, z aims at LBAK (up and back) "
                       "instead of straight back, so the frame is turned that far about x.")
    if abs(v + x) < 2.0:
        return wrong("right size, wrong sign: the right-hand rule about +x says which way is positive.")
    return wrong(f"not {v:g}: compare the root's z axis with the lab's +Z when root_tilt is 0.")
