"""Notebook 12, write your own (section 13.5.7): the performer, the steps and their checkers.

Each student gets a performer of their own (:func:`performer`, seeded), so no answer is a
number printed in the book. They write pass 1 of the chapter's right leg in a
:class:`~mocaptutor.widgets.ScriptLab`, one step at a time (:data:`STEPS`: root, hip, knee,
ankle), and :func:`check` compares their marker with the true joint. When it is off, the
checker works out *what kind* of mistake it is, never what the answer is:

========================  =================================================================
class                     what it means
========================  =================================================================
``missing line``          the marker is not made, or a ``move`` / ``rotate`` is left out
``wrong sign``            the step goes the right distance the opposite way
``wrong axis``            the step is as long as it should be, along another axis
``wrong parameter``       the right direction, the wrong amount (e.g. the book's number,
                          not this performer's measurement)
``used before made``      a line reads or changes a marker made only further down
========================  =================================================================

A step's move (and the root's rotation) is read back from the student's marker in the frame
it should have been made in: the student's displacement ``u`` against the right one ``m``
(both 3-vectors in that frame; a rotation as its rotation vector in degrees) decides the
class (:func:`classify`).

Then the same script meets a straight leg (:func:`straight_leg`: the knee's ``orient`` is
singular, section 13.5.3) and the student picks a policy (:func:`check_policy`), and runs
on a real walk (:func:`real_walk`, :func:`check_real`). Solutions are shown only when asked
for: ``mt.lessons.solution(12, "knee")``.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import correct, hint, wrong

__all__ = ["STEPS", "MARKERS", "LABELLED", "SOLUTIONS", "POLICY_SOLUTION", "performer", "straight_leg", "solving",
           "measurements", "classify", "check", "check_policy", "real_walk", "check_real",
           "POSITION_TOL", "ANGLE_TOL"]

#: The steps, in order; each adds one marker of pass 1 (13.5.2).
STEPS = ("root", "hip", "knee", "ankle")
#: The marker each step makes.
MARKERS = {"root": "root", "hip": "rhips", "knee": "rknee", "ankle": "rankle"}
#: The captured markers the chapter's right-leg script reads: the lab always labels them.
LABELLED = ["RHIP", "LHIP", "LBAK", "RKNE", "RANK"]
#: A marker passes within this distance of its true joint in every frame (inches).
POSITION_TOL = 0.05
#: ... and, for the root and the knee, within this angle of the true frame (degrees).
ANGLE_TOL = 1.0

_HEAD = """\
units in
param root_tilt 45      # the lower-back marker's angle above the back direction
param hip_width 6       # hip joint from the root along the pelvis's x
param knee_offset 2     # knee marker lateral to the knee joint
param ankle_offset 2    # ankle marker lateral to the ankle joint

"""
_LINES = {
    "root": """\
position root RHIP LHIP .5
orient root RHIP x+ LBAK z+
rotate root x+ root_tilt
""",
    "hip": """\
position rhips root RHIP 0
move rhips hip_width 0 0
""",
    "knee": """\
position rknee RKNE RANK 0
orient rknee RANK Y- RHIP Z+
move rknee (-knee_offset) 0 0
""",
    "ankle": """\
position rankle RANK RKNE 0
orient rankle RKNE Y+ RHIP Z+
move rankle (-ankle_offset) 0 0
""",
}
#: The script up to and including each step (the parameter lines hold the book's numbers;
#: the lab sets them to the performer's measurements).
SOLUTIONS = {s: _HEAD + "".join(_LINES[t] for t in STEPS[: i + 1]) for i, s in enumerate(STEPS)}
#: The straight leg: the knee's and the ankle's orients hold the last good second axis.
POLICY_SOLUTION = (SOLUTIONS["ankle"]
                   .replace("orient rknee RANK Y- RHIP Z+", "orient rknee RANK Y- RHIP Z+ policy=hold")
                   .replace("orient rankle RKNE Y+ RHIP Z+", "orient rankle RKNE Y+ RHIP Z+ policy=hold"))
SOLUTIONS["policy"] = POLICY_SOLUTION
#: The real walk (CMU marker names): the front waist markers stand in for the hip markers, the
#: mid-point of the back waist markers for the lower back; they are level, so no tilt.
SOLUTIONS["real"] = (POLICY_SOLUTION.replace("param root_tilt 45 ", "param root_tilt 0  ")
                     .replace("position root RHIP LHIP .5", "position backwaist LBWT RBWT .5\n"
                              "position root RFWT LFWT .5")
                     .replace("LBAK", "backwaist").replace("RHIP", "RFWT"))

#: Every step: the marker, the script that makes the frame its last move (or rotate) is made
#: in, the parameter(s) of that move as a function of the measurements, and whether the
#: marker's own frame is compared with the truth.
_REFERENCE = {
    "root": dict(base="position root RHIP LHIP .5\norient root RHIP x+ LBAK z+\n",
                 rotate=lambda p: (p["root_tilt"], 0.0, 0.0), frame=True),
    "hip": dict(base="position rhips root RHIP 0\n", move=lambda p: (p["hip_width"], 0.0, 0.0),
                frame=False, after="root"),
    "knee": dict(base="position rknee RKNE RANK 0\norient rknee RANK Y- RHIP Z+\n",
                 move=lambda p: (-p["knee_offset"], 0.0, 0.0), frame=True),
    "ankle": dict(base="position rankle RANK RKNE 0\norient rankle RKNE Y+ RHIP Z+\n",
                  move=lambda p: (-p["ankle_offset"], 0.0, 0.0), frame=False),
}


@lru_cache(maxsize=8)
def performer(seed: int = 0):
    """The student's performer: a 2 s walk at 60 Hz with a body of its own (seeded)."""
    import mocaptutor as mt

    return mt.synth.perform("walk", seconds=2.0, rate=60.0, seed=int(seed), proportions="random")


@lru_cache(maxsize=8)
def straight_leg(seed: int = 0):
    """The same performer (same seed, same body) straightening the knee fully, twice."""
    import mocaptutor as mt

    return mt.synth.perform("straight_leg", seconds=2.0, rate=60.0, seed=int(seed),
                            proportions="random")


def measurements(perf) -> dict:
    """What was measured on the performer (13.5.6): the values of the script's parameters."""
    return {k: perf.truth.params[k] for k in ("root_tilt", "hip_width", "knee_offset", "ankle_offset")}


# --------------------------------------------------------------------------------- checking
def classify(u, m, tol) -> str | None:
    """Which mistake turns the right step ``m`` into the student's ``u``?

    Parameters
    ----------
    u, m : array_like, shape (3,)
        The student's displacement and the right one, in the same frame.
    tol : float
        How close counts as equal (same units as ``u``).

    Returns
    -------
    str or None
        None when ``u`` equals ``m``; else ``'missing line'``, ``'wrong sign'``,
        ``'wrong axis'``, ``'wrong parameter'`` or ``'off'`` (none of these).
    """
    u, m = np.asarray(u, float), np.asarray(m, float)
    if np.linalg.norm(u - m) <= tol:
        return None
    nu, nm = np.linalg.norm(u), np.linalg.norm(m)
    if nu <= tol:
        return "missing line"
    if np.linalg.norm(u + m) <= tol:
        return "wrong sign"
    cos = float(u @ m) / (nu * nm) if nm > tol else 0.0
    if abs(nu - nm) <= tol and abs(cos) < 0.99:
        return "wrong axis"
    if cos > 0.999:
        return "wrong parameter"
    return "off"


_HINTS = {
    "missing line": "{marker} sits where its first line puts it: a line that {verb} it is missing.",
    "wrong sign": "{marker} {moved} the right amount but the wrong way: check the sign.",
    "wrong axis": "{marker} {moved} the right amount, but along the wrong axis of its frame.",
    "wrong parameter": "{marker} {moved} the right way but by the wrong amount: use the value "
                       "measured on your performer (a param line), not the book's number.",
    "off": "{marker} is off in a way that is not one step: compare your lines with the chapter's "
           "(13.5.2), one at a time.",
}


def _run(text, trial, params):
    """The student's script on ``trial`` with the measured parameters: (Result or None, error)."""
    import mocaptutor as mt

    try:
        script = mt.parse_script(text, source="<your script>")
        vals = {k: v for k, v in params.items() if k in script.param_defs}
        return mt.run(script, trial, params=vals), None
    except mt.ScriptError as e:
        return None, e


def _text(answer):
    if answer is None:
        return None
    return str(getattr(answer, "text", answer))


def _error_feedback(e):
    msg = e.message
    if any(t in msg for t in ("not a virtual marker made above", "used before it exists",
                              "does not exist at this point")):
        return wrong(f"used before made: line {e.line} uses a marker that no line above it makes "
                     f"(make it first, or move the line down). ({msg})")
    return wrong(f"line {e.line}, column {e.column}: {msg}")


def _step_frame(step, result, trial, params):
    """Base position (F, 3) and frame (F, 3, 3) that the step's last move is made in."""
    import mocaptutor as mt

    ref = _REFERENCE[step]
    if ref.get("after") == "root":
        return result.position("root"), result.orientation("root")
    r = mt.run("units in\n" + ref["base"], trial)
    name = MARKERS[step]
    return r.position(name), r.orientation(name)


def _median(x):
    return np.nanmedian(np.asarray(x, float), axis=0)


def solving() -> bool:
    """Whether the notebook runs with its solutions filled in: ``MOCAPTUTOR_SOLUTIONS=1``.

    Under it every checker raises ``AssertionError`` on an answer that does not pass, so a run
    of the notebook (nbval) fails if a solution is wrong.
    """
    import os

    return os.environ.get("MOCAPTUTOR_SOLUTIONS") == "1"


def _verdict(fb, what):
    if solving() and fb.ok is not True:
        raise AssertionError(f"the solution of {what} does not pass: {fb}")
    return fb


def check(step, answer, perf):
    """Check one step of the student's script (see :func:`_check`); under :func:`solving`, an
    answer that does not pass raises."""
    return _verdict(_check(step, answer, perf), step)


def _check(step, answer, perf):
    """Check one step of the student's script (``answer``: the lab, or its text).

    Parameters
    ----------
    step : {'root', 'hip', 'knee', 'ankle'}
    answer : ScriptLab or str or None
    perf : Performance
        The student's performer (:func:`performer`).

    Returns
    -------
    Feedback
        Right when the step's marker is within :data:`POSITION_TOL` of the true joint in every
        frame (and, for root and knee, its frame within :data:`ANGLE_TOL`); else a hint
        naming the class of the mistake (see the module text), never the expected value.
    """
    from scipy.spatial.transform import Rotation

    from ..compare import joint_errors

    if step not in STEPS:
        raise ValueError(f"step must be one of {', '.join(STEPS)}, not {step!r}")
    text = _text(answer)
    marker = MARKERS[step]
    if text is None or not text.strip():
        return hint(f"write the lines that make {marker} in the lab, then run this cell again.")
    params = measurements(perf)
    result, err = _run(text, perf.trial, params)
    if err is not None:
        return _error_feedback(err)
    earlier = STEPS[: STEPS.index(step)]
    if marker not in result.names:
        return wrong(f"missing line: your script makes no marker {marker!r} yet.")
    for s in earlier:
        if MARKERS[s] not in result.names or not _check(s, text, perf):
            return wrong(f"first get the {s} right: {MARKERS[s]} is what {marker} is built from.")
    e = joint_errors(result, perf.truth, [marker])[marker]
    ref = _REFERENCE[step]
    pos_ok = np.nanmax(e.position) < POSITION_TOL if np.isfinite(e.position).any() else False
    ang_ok = (not ref["frame"]) or (np.nanmax(e.angle) < ANGLE_TOL)
    if pos_ok and ang_ok:
        return correct(f"{marker} is within {POSITION_TOL} in of the true joint in every frame"
                       + (f" and its frame within {ANGLE_TOL:g} degree of the true one." if ref["frame"]
                          else "."))
    pb, Rb = _step_frame(step, result, perf.trial, params)
    Rs = result.orientation(marker)
    if ref["frame"] and np.nanmax(np.ptp(Rs, axis=0)) < 1e-9:
        return wrong(f"missing line: {marker}'s frame is the same in every frame, so it does not "
                     "follow the markers: a captured marker's (the lab's) axes, as position gave "
                     "them. Its orient line is missing.")
    if "rotate" in ref:
        rel = np.swapaxes(Rb, 1, 2) @ Rs
        ok = np.isfinite(rel).all(axis=(1, 2))
        u = _median(Rotation.from_matrix(rel[ok]).as_rotvec(degrees=True)) if ok.any() else np.zeros(3)
        kind = classify(u, ref["rotate"](params), ANGLE_TOL)
        if kind is not None:
            return wrong(f"{kind}: " + _HINTS[kind].format(marker=marker, verb="turns", moved="is turned"))
    elif ref["frame"]:
        turn = _median(e.angle)
        if turn > 150:
            return wrong(f"wrong sign: {marker}'s frame is turned half a turn from the true one: an "
                         "axis of its orient line points the wrong way (check the + and -).")
        if turn > ANGLE_TOL:
            return wrong(f"wrong axis: {marker}'s frame is turned a quarter turn or so from the true "
                         "one: an axis letter of its orient line names the wrong axis.")
    u = _median(np.einsum("fji,fj->fi", Rb, result.position(marker) - pb))
    kind = classify(u, ref["move"](params), POSITION_TOL) if "move" in ref else (
        classify(u, np.zeros(3), POSITION_TOL))
    if kind is None:
        kind = "off"
    return wrong(f"{kind}: " + _HINTS[kind].format(marker=marker, verb="moves", moved="is moved"))


def check_policy(answer, seed: int = 0):
    """The straight leg (see :func:`_check_policy`)."""
    return _verdict(_check_policy(answer, seed), "the straight leg")


def _check_policy(answer, seed: int = 0):
    """The straight leg: the knee's orient must say what to do in its singular frames.

    Right when the script runs on :func:`straight_leg`, the knee's orient was singular (its
    report is there) and every frame of ``rknee`` still has a frame (``hold`` or a fallback).
    """
    text = _text(answer)
    if text is None or not text.strip():
        return hint("run your script on the straight leg and read the report under the editor.")
    perf = straight_leg(seed)
    result, err = _run(text, perf.trial, measurements(perf))
    if err is not None:
        return _error_feedback(err)
    if "rknee" not in result.names:
        return wrong("missing line: your script makes no rknee.")
    reports = [r for r in result.reports if r.marker == "rknee"]
    undefined = ~np.isfinite(result.orientation("rknee")).all(axis=(1, 2))
    if undefined.any():
        return wrong(f"rknee has no frame in {int(undefined.sum())} frames: under the default "
                     "policy (flag) a singular frame is left undefined. Choose a policy on the "
                     "knee's orient line (policy=...).")
    if not reports:
        return wrong("the knee's orient was not singular at all: is it still built from RKNE, RANK "
                     "and RHIP?")
    return correct(f"{reports[0]}; every frame of rknee has a frame now.")


@lru_cache(maxsize=1)
def real_walk():
    """A real walk: subject 39 of the CMU database (data/real/cmu_39), in mm, Z up."""
    from ..io import read_c3d
    from ..paths import real_path

    return read_c3d(real_path("cmu_39", "39_01.c3d"))


def check_real(answer):
    """The real walk (see :func:`_check_real`)."""
    return _verdict(_check_real(answer), "the real walk")


def _check_real(answer):
    """The script on the real walk: it runs, makes the four joints, and each is near its marker.

    Passes when every marker of the four is defined in at least 90 % of the frames and the
    knee and ankle lie within 100 mm of the RKNE and RANK markers (a parameter in the wrong
    unit puts them much further).
    """
    from ..trial import unit_scale

    text = _text(answer)
    if text is None or not text.strip():
        return hint("adapt your script to this trial's marker names, then run this cell again.")
    trial = real_walk()
    result, err = _run(text, trial, getattr(answer, "params", {}))
    if err is not None:
        return _error_feedback(err)
    missing = [m for m in MARKERS.values() if m not in result.names]
    if missing:
        return wrong(f"missing line: your script makes no {', '.join(missing)}.")
    for m in MARKERS.values():
        ok = np.isfinite(result.position(m)).all(axis=1).mean()
        if ok < 0.9:
            return wrong(f"{m} is defined in only {100 * ok:.0f} % of the frames.")
    mm = unit_scale(result.units, "mm")
    for joint, mark in (("rknee", "RKNE"), ("rankle", "RANK")):
        d = np.nanmedian(np.linalg.norm(result.position(joint) - result.trial[mark], axis=1)) * mm
        if d > 100:
            return wrong(f"{joint} is {d:.0f} mm from {mark}: check the units of your parameters.")
    return correct("your script runs on a real walk. Its parameters are still your synthetic "
                   "performer's: section 13.5.6 (and notebook 10) is about measuring them.")
