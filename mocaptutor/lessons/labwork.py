"""The lab exercises of notebooks 02-05: write the step the notebook just showed, in a ScriptLab.

Each notebook starts a :class:`mocaptutor.widgets.ScriptLab` on the student's own performer
in its calibration pose (:mod:`mocaptutor.lessons.performers`), with the lines of the steps
before already typed (:func:`start_text`). The student adds the new step; the checker
compares the joint the step makes with the performer's true joint and, when it is not
there, says what kind of mistake it looks like (missing, not run, left on the marker,
moved the wrong way, moved too far or not far enough), never the line itself.
"""
from __future__ import annotations

import numpy as np

from . import correct, hint, wrong

__all__ = ["check_joint", "check_frame", "start_text", "lab_error", "as_run", "frame_angle",
           "with_solution"]


def with_solution(check, lab, solution: str, what: str):
    """Run ``check(lab)``; when the notebooks run with their solutions filled in
    (``MOCAPTUTOR_SOLUTIONS=1``, as nbval does, see notebook 12), put ``solution`` into the lab
    first and raise if it does not pass."""
    from .nb12 import solving

    if not solving():
        return check(lab)
    if hasattr(lab, "text"):
        lab.text = solution
    else:
        lab = solution
    fb = check(lab)
    if fb.ok is not True:
        raise AssertionError(f"the solution of {what} does not pass: {fb}")
    return fb


def start_text(script: str, keep_until: str) -> str:
    """The lines of ``script`` before the first line that starts with ``keep_until``, without
    its ``joint`` lines (the lab shows joints as the student makes them)."""
    out = []
    for line in script.splitlines():
        if line.strip().startswith(keep_until):
            break
        if not line.strip().startswith("joint"):
            out.append(line)
    while out and not out[-1].strip():
        out.pop()
    return "\n".join(out) + "\n\n"


def as_run(lab, trial):
    """A ScriptLab, a Result, or a script's text (run here on ``trial``) -> (run or lab, error)."""
    if isinstance(lab, str):
        from ..errors import MocaptutorError
        from ..runner import run
        from ..script import parse_script

        try:
            return run(parse_script(lab, source="<lab>"), trial), None
        except MocaptutorError as exc:
            return None, exc
    return lab, getattr(lab, "error", None)


def lab_error(lab, joint, truth):
    """Mean distance (over frames) of ``joint`` in the lab's last good run from the true joint,
    or None when the lab has no such marker."""
    result = getattr(lab, "result", lab)
    if result is None or joint not in getattr(result, "names", ()):
        return None
    d = np.linalg.norm(result.position(joint) - truth.position(joint), axis=1)
    return float(np.nanmean(d)) if np.any(np.isfinite(d)) else float("nan")


def check_joint(lab, joint, what, perf, best_error, offset, step_hint):
    """Verdict on a lab exercise "make ``joint``".

    Parameters
    ----------
    lab : ScriptLab, Result or str
        The student's lab (its last good run is judged), a Result, or a script's text.
    joint : str
        The marker the step must make.
    what : str
        Its name in the messages ("knee").
    perf : Performance
        The performer (its trial runs a text; its truth judges the joint).
    best_error : float
        How close the lesson's own script gets (the planar-leg assumption leaves a little).
    offset : float
        The size of the step from the marker to the joint (distinguishes "left on the
        marker" and "wrong way" from other mistakes).
    step_hint : str
        A hint about the step, without its answer.

    Returns
    -------
    Feedback
    """
    lab, d, early = _first_look(lab, joint, perf, step_hint)
    if early is not None:
        return early
    if not np.isfinite(d):
        return wrong(f"{joint} is undefined in every frame: check the orient's points.")
    if d <= best_error + 0.1:
        return correct(f"{joint} is {d:.2f} in from the true {what} joint, as close as this "
                       "step can get it.")
    off = abs(float(offset))
    if abs(d - off) < 0.35 * off:
        return wrong(f"{joint} is about as far from the true {what} joint as the marker is: "
                     "has it been moved in from the marker?")
    if abs(d - 2 * off) < 0.35 * off:
        return wrong(f"{joint} is about twice as far from the true {what} joint as the marker: "
                     "it was moved the wrong way along that axis.")
    return wrong(f"{joint} is {d:.2f} in from the true {what} joint: look at the axis and the "
                 "size of the move.")


def _first_look(lab, joint, perf, step_hint):
    """What every lab check does first: ``(run, distance of joint from the truth, feedback)``,
    the feedback set (and the rest None) when there is nothing to judge yet."""
    if lab is None:
        return None, None, hint(step_hint)
    lab, err = as_run(lab, perf.trial)
    if err is not None:
        return None, None, wrong(f"the lab's text does not run yet ({err}); fix that line first.")
    d = lab_error(lab, joint, perf.truth)
    if d is None:
        return None, None, hint(f"no marker {joint!r} yet: {step_hint}")
    return lab, d, None


def frame_angle(Ra, Rb) -> np.ndarray:
    """Angle (degrees) of the turn between two series of frames, shape (F,)."""
    rel = np.swapaxes(np.asarray(Ra, float), -1, -2) @ np.asarray(Rb, float)
    c = (np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def check_frame(lab, joint, what, perf, tol_deg, step_hint):
    """Verdict on a lab exercise "make ``joint`` with the true frame": its position within
    0.1 in and its axes within ``tol_deg`` degrees of the truth's, on average."""
    lab, d, early = _first_look(lab, joint, perf, step_hint)
    if early is not None:
        return early
    truth = perf.truth
    result = getattr(lab, "result", lab)
    a = frame_angle(result.orientation(joint), truth.orientation(joint))
    turn = float(np.nanmean(a)) if np.any(np.isfinite(a)) else float("nan")
    if not np.isfinite(turn):
        return wrong(f"{joint} has no frame in any frame of the trial: check the orient.")
    if d > 0.1:
        return wrong(f"{joint} is {d:.2f} in from the true {what}: check where it is positioned.")
    if turn <= tol_deg:
        return correct(f"{joint} is on the true {what} and its axes are within {turn:.2f} degrees "
                       "of the true ones.")
    if turn > 150:
        return wrong(f"{joint} is in the right place but its frame is turned about half a turn: "
                     "look at the signs of the axes.")
    return wrong(f"{joint} is in the right place but its frame is {turn:.1f} degrees off the "
                 "true one: which turn is still missing, and by how much?")


class StepLab:
    """A lab exercise whose step ends by moving the new joint by one parameter: the hip (03),
    the knee (04), the ankle (05). One object gives the lesson module its three functions.

    Parameters
    ----------
    script : str
        The lesson's script (its lines before ``first_line`` start the lab).
    first_line : str
        The first line of the step the student writes.
    lines : str
        The step's lines, with ``{value}`` where the student's performer's number goes.
    param, joint, what : str
        The parameter the step's move uses, the joint it makes, its name in messages.
    best : callable
        ``best(student)``: the lesson's best value of ``param`` for that performer.
    step_hint : str
        A hint about the step that does not give it away.
    notebook : str
        "04": names the exercise in a failed solution's message.

    Attributes
    ----------
    start, solution, check : callable
        ``lab_start()``, ``lab_solution(student)`` and ``check_lab(lab, student)``; see
        :meth:`functions`.
    """

    def __init__(self, script, first_line, lines, param, joint, what, best, step_hint, notebook):
        self.script, self.first_line, self.lines = script, first_line, lines
        self.param, self.joint, self.what, self.best = param, joint, what, best
        self.step_hint, self.notebook = step_hint, notebook

    def start(self) -> str:
        """What the lab starts with: the lesson's script before the step."""
        return start_text(self.script, self.first_line)

    def solution(self, student=None) -> str:
        """The whole lab text with the step written for ``student``'s performer."""
        return self.start() + self.lines.format(value=self.best(student))

    def check(self, lab, student=None):
        """The verdict on ``lab`` (a ScriptLab, a Result or a text) for ``student``'s performer."""
        from . import offset_error
        from .nb02 import calibration

        best = self.best(student)
        reach = offset_error(self.script, self.param, self.joint, best, student)
        perf = calibration(student)
        return with_solution(
            lambda lab: check_joint(lab, self.joint, self.what, perf, reach, best, self.step_hint),
            lab, self.solution(student), f"notebook {self.notebook}'s lab exercise")

    def functions(self, module: str):
        """``lab_start``, ``lab_solution`` and ``check_lab`` for lesson ``module`` (its
        ``__name__``), the checker marked with its solution (:func:`~.answers.expects`)."""
        from .answers import expects

        def lab_start() -> str:
            return self.start()

        def lab_solution(student=None) -> str:
            return self.solution(student)

        def check_lab(lab, student=None):
            return self.check(lab, student)

        lab_start.__doc__ = f"What the lab starts with: the lesson's script before `{self.first_line}`."
        lab_solution.__doc__ = (f"The lab's text with the {self.what} step written for ``student``'s "
                                "performer (the teacher's solution).")
        check_lab.__doc__ = (f"Lab exercise: a ScriptLab on ``student``'s calibration pose whose "
                             f"``{self.joint}`` is on the true {self.what} joint (as close as the "
                             "lesson's own script gets it).")
        for f in (lab_start, lab_solution, check_lab):
            f.__module__ = module
        return lab_start, lab_solution, expects(lab_solution)(check_lab)
