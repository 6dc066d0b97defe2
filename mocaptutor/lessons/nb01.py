"""Notebook 01, the five building blocks (section 13.5.1): a tiny hand-made trial and the checkers.

- :func:`tiny_trial`: three real markers; A and B stand still, C swings a quarter circle
  about the line A-B and back, so that an ``orient`` built from them turns.
- :func:`check_third`, :func:`check_orientation_source`: the exercises.
"""
from __future__ import annotations

import numpy as np

from .. import errors
from ..runner import run
from ..script import parse_script
from ..trial import Trial
from . import as_text, checker, correct, hint, wrong
from .answers import expects

__all__ = ["tiny_trial", "check_third", "check_orientation_source"]


def tiny_trial(n_frames: int = 61, rate: float = 30.0) -> Trial:
    """Markers A (origin), B (4 in along +X) and C (3 in from A, swinging from +Y to +Z and back)."""
    phase = np.sin(np.linspace(0.0, np.pi, n_frames)) * (np.pi / 2)
    a = np.zeros((n_frames, 3))
    b = np.tile([4.0, 0.0, 0.0], (n_frames, 1))
    c = np.stack([np.zeros(n_frames), 3.0 * np.cos(phase), 3.0 * np.sin(phase)], axis=1)
    return Trial.from_arrays({"A": a, "B": b, "C": c}, rate=rate, units="in")


def _run(text: str):
    return run(parse_script("units in\n" + text, source="<answer>"), tiny_trial())


@expects(lambda: "position third A B (1/3)")
@checker(as_text, "use `position` with a portion: `position NEW FROM TO PORTION` "
         "(a portion may be an expression in parentheses).",
         "answer with the command as a string, e.g. \"position ...\".")
def check_third(command):
    """Exercise 1: one command (or a few lines) that puts a marker ``third`` one third of the way from A to B."""
    try:
        mine = _run(command)
    except errors.MocaptutorError as exc:
        return wrong(f"the command does not run: {exc}")
    if "third" not in mine.names:
        return wrong("no marker named `third` was made.")
    want = _run("position third A B (1/3)")
    if np.allclose(mine.position("third"), want.position("third"), atol=1e-9):
        return correct("`third` sits 4/3 in from A along the line to B, in every frame.")
    got = mine.position("third")[0]
    return wrong(f"`third` ends up at {np.round(got, 3).tolist()} in frame 0; "
                 "A is at the origin and B 4 in along +X.")


@expects(lambda: "C", choice=True)
def check_orientation_source(answer):
    """Exercise 2: after ``position q C m 0.5``, whose orientation does q have? (a marker name)"""
    if answer is None:
        return hint("answer with a marker name as a string; read the rule for `position` again.")
    name = str(answer).strip()
    r = _run("position m A B .5\norient m B x+ C y+\nposition q C m 0.5")
    same_as_c = np.allclose(r.orientation("q"), np.eye(3))
    same_as_m = np.allclose(r.orientation("q"), r.orientation("m"))
    if name == "C" and same_as_c and not same_as_m:
        return correct("q takes the orientation of marker2 (C, a real marker: the identity), "
                       "not of m, whatever the portion is.")
    if name.lower() == "c":
        return wrong("marker names are case-sensitive here: the real markers are upper case.")
    return wrong(f"not {name!r}: `position` always copies the orientation of its second argument.")
