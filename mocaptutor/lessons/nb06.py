"""Notebook 06, inside ``orient`` (section 13.5.3): the trial, the script variants and the checkers."""
from __future__ import annotations

import re
from functools import lru_cache
from ..paths import script_path
from . import correct, hint, wrong
from .answers import expects

#: The straight-leg trial of the notebook: 2 s at 60 Hz, noise-free, seed 0.
TRIAL = dict(motion="straight_leg", seconds=2.0, rate=60.0, seed=0)


@lru_cache(maxsize=1)
def straight_leg():
    """The synthetic performance used in the notebook (the right knee goes straight)."""
    from mocaptutor import synth

    return synth.perform(TRIAL["motion"], seconds=TRIAL["seconds"], rate=TRIAL["rate"],
                         seed=TRIAL["seed"])


def script_text(name="full_body.mcs") -> str:
    """The text of a bundled script."""
    return script_path(name).read_text()


def without_fallbacks(text: str) -> str:
    """The script with every ``fallback=NAME`` option removed (its orients use the default policy)."""
    return re.sub(r"[ \t]+fallback=\S+", "", text)


def policy_scripts():
    """full_body.mcs three ways: ``{"flag": ..., "hold": ..., "fallback": ...}`` with run options.

    Returns a dict policy -> (Script, run keyword arguments).
    """
    import mocaptutor as mt

    text = script_text()
    plain = mt.parse_script(without_fallbacks(text), source="full_body.mcs (no fallbacks)")
    return {
        "flag": (plain, {"singular": "flag"}),
        "hold": (plain, {"singular": "hold"}),
        "fallback": (mt.parse_script(text, source="full_body.mcs"), {}),
    }


def _whole(value):
    """``value`` as an int when it is a whole number, else None."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return int(v) if v.is_integer() else None


def pairs_count() -> int:
    """Of the 24 (a1, a2) pairs, how many give a third axis equal to +(e1 x e2)."""
    import numpy as np

    from mocaptutor import frames

    e1 = np.array([[1.0, 0.0, 0.0]])
    e2 = np.array([[0.0, 1.0, 0.0]])
    n = 0
    for p1 in pair_tokens():
        a1, a2 = frames.parse_axis(p1[0]), frames.parse_axis(p1[1])
        R = frames.frame_from_axes(e1, a1, e2, a2)
        k = 3 - a1.index - a2.index
        n += bool(np.allclose(R[0, :, k], np.cross(e1[0], e2[0])))
    return n


@expects(pairs_count, tol=0.5)
def check_pairs(answer):
    """Exercise 1: of the 24 (a1, a2) pairs, how many give a third axis equal to +(e1 x e2)?"""
    if answer is None:
        return hint("loop over the 24 pairs, build each frame with frames.frame_from_axes, "
                     "and compare its third column with np.cross(e1, e2).")
    if _whole(answer) == pairs_count():
        return correct("the sign of the third axis depends on the two signs and on whether "
                        "(a1, a2) is in cyclic order x->y->z")
    return wrong("the third axis is +-(e1 x e2): the signs of a1 and a2 and the order "
                 "of the letters each flip it.")


def pair_tokens() -> list:
    """The 24 (a1, a2) token pairs an orient accepts (different letters, any signs)."""
    toks = [f"{c}{s}" for c in "xyz" for s in "+-"]
    return [(a, b) for a in toks for b in toks if a[0] != b[0]]


#: The tolerance of exercise 2 (the script's is 0.01).
WIDER_TOL = 0.08


def singular_count(tol=WIDER_TOL) -> int:
    """Frames of the notebook's trial whose right-knee pass-1 orient has a sine below ``tol``."""
    import numpy as np

    from mocaptutor.singular import singular_measure

    m = straight_leg().trial.markers
    return int(np.sum(singular_measure(m["RKNE"], m["RANK"], m["RHIP"]) < tol))


@expects(singular_count, tol=0.5)
def check_singular_count(answer):
    """Exercise 2: how many frames the knee's orient flags at the wider tolerance :data:`WIDER_TOL`."""
    if answer is None:
        return hint("singular_measure(RKNE, RANK, RHIP) is the sine of the angle at the knee marker "
                    "in every frame; count the frames below the new tolerance.")
    n = _whole(answer)
    if n is None:
        return wrong(f"{answer!r} is not a whole number of frames.")
    want = singular_count()
    if n == want:
        return correct("a wider tolerance flags the nearly straight frames around the straight "
                       "phase too: there the plane exists but is poorly defined, and noise would "
                       "swing it.")
    if n == singular_count(0.01):
        return wrong("that is the count at the script's tolerance 0.01; the question asks about "
                     "the wider one.")
    return wrong(f"{n} is {'too many' if n > want else 'too few'}; count the frames whose sine is "
                 "below the new tolerance.")

