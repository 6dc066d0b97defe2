"""Notebook 11, the pros and cons (section 13.5.7): the experiments' trials and the checkers."""
from __future__ import annotations

from functools import lru_cache
import numpy as np

from ..angles import angle_difference

from ..paths import script_path
from . import checker, correct, hint, number, wrong
from .answers import expects

#: Joints shown in the locality and feed-forward tables.
JOINTS = ["root", "rhips", "rknee", "rankle", "lhips", "lknee", "lankle", "spine", "rshoulder"]

#: How far a marker is stuck in the wrong place in the locality experiment (mm, in its segment).
MISPLACE_MM = (0.0, 0.0, -20.0)

#: Leg lengths 1 in too long, for the end-effector experiment.
LONG_LEGS = {"thigh": 16.0, "shin": 15.0}

_WALK = dict(seconds=2.2, rate=60.0, seed=5)


@lru_cache(maxsize=1)
def full_body():
    """data/scripts/full_body.mcs, parsed."""
    import mocaptutor as mt

    return mt.load_script(script_path("full_body.mcs"))


@lru_cache(maxsize=8)
def walk(misplaced: str | None = None):
    """A noise-free walk (2.2 s, 60 Hz, seed 5); ``misplaced``: one marker stuck 20 mm off."""
    from mocaptutor import synth

    misplace = {misplaced: MISPLACE_MM} if misplaced else None
    return synth.perform("walk", misplace=misplace, **_WALK)


def reversed_trial(trial):
    """The same markers played backwards in time."""
    import mocaptutor as mt

    return mt.Trial.from_arrays({k: v[::-1].copy() for k, v in trial.markers.items()},
                                rate=trial.rate, units=trial.units)


def angle_change(a, b, joints=None) -> dict:
    """Largest absolute angle difference (degrees) per joint between two results."""
    out = {}
    for j in joints or JOINTS:
        d = angle_difference(a.angles(j), b.angles(j))
        out[j] = float(np.nanmax(np.abs(d)))
    return out


def changed_by(marker: str, threshold: float = 0.01) -> set:
    """Joints of :data:`JOINTS` whose angles move by more than ``threshold`` degrees when
    ``marker`` is misplaced."""
    import mocaptutor as mt

    s = full_body()
    ch = angle_change(mt.run(s, walk().trial), mt.run(s, walk(marker).trial))
    return {j for j, v in ch.items() if v > threshold}


@expects(lambda: changed_by("RANK"))
def check_rank_joints(answer):
    """Exercise 1: the joints (of JOINTS) whose angles change when RANK is misplaced."""
    if answer is None:
        return hint("run the script on walk('RANK') and on walk(), and compare the angles of "
                    "every joint in lesson.JOINTS (more than 0.01 degrees counts).")
    try:
        names = {str(x) for x in answer} if not isinstance(answer, str) else {answer}
    except TypeError:
        return wrong("give a set of joint names, e.g. {'rknee'}.")
    want = changed_by("RANK")
    if names == want:
        return correct("the knee and ankle read RANK directly, and pass 2 aims the hip with the "
                       "ankle as its second point: locality, but not strictly one joint.")
    extra, missing = names - want, want - names
    parts = []
    if extra:
        parts.append(f"{', '.join(sorted(extra))} did not change")
    if missing:
        parts.append(f"a joint you left out did change ({len(missing)} missing)")
    return wrong("; ".join(parts) + ".")


#: The leg lengths of exercise 2: thigh 0.7 in and shin 0.45 in longer than the performer's.
EXERCISE_LEGS = {"thigh": 15.7, "shin": 14.45}


def ankle_drop(legs=None) -> float:
    """How much lower (in) the right ankle's lowest point is with ``legs`` (default
    :data:`LONG_LEGS`) than the truth's."""
    import mocaptutor as mt

    w = walk()
    r = mt.run(full_body(), w.trial, params=LONG_LEGS if legs is None else legs)
    return float(np.nanmin(w.truth.position("rankle")[:, 1]) - np.nanmin(r.position("rankle")[:, 1]))


def _drop_verdict(v, want, tol, extra):
    """The verdict on an answer ``v`` to "how much lower is the ankle's lowest point"."""
    if abs(v - want) <= tol:
        return correct(f"about {want:.2f} in: {extra} goes straight into the floor, because "
                       "nothing in the method pulls the foot back to where its markers are.")
    if abs(v + want) <= tol:
        return wrong("right size, wrong sign: the question asks how much *lower* it is.")
    return wrong("not quite: take the truth's lowest ankle height minus the processed one.")


@expects(lambda: ankle_drop(EXERCISE_LEGS), tol=0.05)
@checker(number, "run with params=lesson.EXERCISE_LEGS and compare the lowest y of rankle with "
         "the truth's lowest.",
         "{answer} is not a length.")
def check_drop(v):
    """Exercise 2: how many inches lower the ankle's lowest point is with :data:`EXERCISE_LEGS`."""
    return _drop_verdict(v, ankle_drop(EXERCISE_LEGS), 0.05, "the extra length of both bones")


def walk_with_gaps(gaps: dict):
    """The same walk with marker gaps ``{name: [(start, stop), ...]}`` (frames, 0-based)."""
    from mocaptutor import synth

    return synth.perform("walk", gaps=gaps, **_WALK)
