"""Notebook 07, the second pass (section 13.5.4): the trial, the Z+ variant and the checkers."""
from __future__ import annotations

from functools import lru_cache
import numpy as np

from ..angles import angle_difference
from ..paths import script_path
from . import checker, correct, number, wrong
from .answers import expects

#: The chapter's knee line of pass 2, and the same line with the sign of Z the first pass uses.
PASS2_KNEE = "orient rknee rankle Y- rhips Z-"
PASS2_KNEE_ZPLUS = "orient rknee rankle Y- rhips Z+"


@lru_cache(maxsize=1)
def walk():
    """2.2 s of walking at 60 Hz with 1 mm noise and 8 mm soft-tissue artefact (seed 1)."""
    from mocaptutor import synth

    return synth.perform("walk", seconds=2.2, rate=60.0, noise_mm=1.0, tissue_mm=8.0, seed=1)


@lru_cache(maxsize=1)
def chapter_script():
    """data/scripts/chapter_leg.mcs, parsed."""
    import mocaptutor as mt

    return mt.load_script(script_path("chapter_leg.mcs"))


def with_zplus(script):
    """The script with the chapter's pass-2 knee line turned from ``Z-`` to ``Z+``."""
    import mocaptutor as mt

    text = script.text
    if PASS2_KNEE not in text:
        raise ValueError(f"the script has no line {PASS2_KNEE!r}")
    return mt.parse_script(text.replace(PASS2_KNEE, PASS2_KNEE_ZPLUS),
                           source=f"{script.source} (knee Z+)")


def knee_y() -> float:
    """The median over frames of the knee's y angle (ZXY, third) after the chapter's pass 2, degrees."""
    import mocaptutor as mt

    return float(np.median(mt.run(chapter_script(), walk().trial).angles("rknee")[:, 2]))


@expects(knee_y, tol=5.0, reveals=lambda: [(knee_y() - 360.0 * np.sign(knee_y()), 5.0)])
@checker(number, "read result.angles('rknee')[:, 2] (ZXY: the third number is about y).",
         "{answer} is not a number of degrees.")
def check_knee_y(v):
    """Exercise 1: the knee's y angle (degrees) after pass 2 of the chapter's script."""
    y = knee_y()
    if abs(angle_difference(v, y)) < 5.0:
        return correct(f"about {y:.0f} degrees: Z- instead of Z+ turns the knee frame half a turn "
                       "about its own y axis, a difference of convention, not of motion.")
    return wrong("look at the third column of the knee's angles: the x axis flipped between passes.")


def pass1_range(joint="lknee") -> float:
    """max - min over the frames of the pass-1 distance from ``joint`` to its parent."""
    import mocaptutor as mt

    d = mt.run(chapter_script(), walk().trial, passes="1").bone_lengths()[joint]
    return float(np.nanmax(d) - np.nanmin(d))


@expects(lambda: pass1_range("lknee"), tol=0.02)
@checker(number, "run pass 1 only (passes='1') and look at bone_lengths()['lknee']: "
         "its largest minus its smallest value.",
         "{answer} is not a length.")
def check_thigh_range(v):
    """Exercise 2: how much (inches, max - min) the left thigh's pass-1 length varies."""
    want = pass1_range("lknee")
    if abs(v - want) <= 0.02:
        return correct(f"{want:.2f} in of a 15 in bone: the markers slide on the skin. After pass 2 "
                       "the range is 0.")
    if abs(v) < 1e-6:
        return wrong("0 is the range after pass 2; the question is about pass 1.")
    return wrong(f"{v:g} in is {'too much' if v > want else 'too little'}; take max - min of the "
                 "pass-1 lengths of lknee.")
