"""Exercise checkers for the notebooks in notebooks/, one module per notebook (nb00 ... nb11).

A notebook ends with an exercise cell (``answer = None``) and a check cell, e.g.
``nb02.check_tilt(answer)``. A checker never raises on a student's answer: it returns a
:class:`Feedback` that shows as one line of text in the notebook and is true only when
the answer is right. ``None`` (not answered yet) gives a hint.

The lesson modules only arrange data for a lesson and check answers; every computation
is a call into the library.
"""
from __future__ import annotations

__all__ = ["Feedback", "correct", "wrong", "hint", "joint_error", "check_offset", "best_offset",
           "offset_error", "OFFSET_TOL", "solution"]


def solution(notebook: int, step: str) -> str:
    """The solution of an exercise, shown only when asked for: ``solution(12, "knee")``.

    Parameters
    ----------
    notebook : int
        The notebook's number; its lesson module (``nb12``) holds a ``SOLUTIONS`` dict.
    step : str
        The exercise (for notebook 12: ``root``, ``hip``, ``knee``, ``ankle``, ``policy``, ``real``).

    Returns
    -------
    str
        The script text.
    """
    import importlib

    try:
        module = importlib.import_module(f"{__name__}.nb{int(notebook):02d}")
    except ModuleNotFoundError:
        raise KeyError(f"there is no notebook {notebook}") from None
    solutions = getattr(module, "SOLUTIONS", {})
    if step not in solutions:
        have = ", ".join(solutions) or "none"
        raise KeyError(f"notebook {notebook} has no solution {step!r} (solutions: {have})")
    return solutions[step]


class Feedback:
    """The verdict on one answer.

    Attributes
    ----------
    ok : bool or None
        True (right), False (wrong) or None (no answer yet).
    message : str
    """

    __slots__ = ("ok", "message")

    def __init__(self, ok, message: str):
        self.ok = ok
        self.message = message

    def __bool__(self) -> bool:
        return self.ok is True

    def __repr__(self) -> str:
        mark = {True: "correct", False: "not yet", None: "hint"}[self.ok]
        return f"{mark}: {self.message}"

    def _repr_html_(self) -> str:
        import html

        colour = {True: "#1a7f37", False: "#b35900", None: "#555"}[self.ok]
        return f'<p style="color:{colour}">{html.escape(repr(self))}</p>'


def correct(message: str) -> Feedback:
    return Feedback(True, message)


def wrong(message: str) -> Feedback:
    return Feedback(False, message)


def hint(message: str) -> Feedback:
    return Feedback(None, message)


def joint_error(result, truth, joint: str):
    """Distance of a script's joint from the performer's true joint in each frame, shape (F,)."""
    import numpy as np

    return np.linalg.norm(result.position(joint) - truth.position(joint), axis=1)


def best_offset(script: str, param: str, joint: str, student=None) -> float:
    """The value of ``param`` that puts ``joint`` closest to the true joint (mean distance over
    the frames of ``student``'s calibration pose, :mod:`mocaptutor.lessons.performers`)."""
    return _best_offset(script, param, joint, _student(student))


def _student(student):
    from .performers import DEFAULT_STUDENT

    return DEFAULT_STUDENT if student is None else int(student)


def offset_error(script: str, param: str, joint: str, value: float, student=None) -> float:
    """Mean distance (in) of ``joint`` from the true joint with ``param`` = ``value``, in
    ``student``'s calibration pose."""
    import numpy as np

    from ..runner import run
    from ..script import parse_script
    from .performers import calibration

    perf = calibration(_student(student))
    r = run(parse_script(script, source="<lesson>"), perf.trial, params={param: float(value)})
    return float(np.nanmean(joint_error(r, perf.truth, joint)))


_OFFSETS = {}


def _best_offset(script, param, joint, student):
    key = (script, param, joint, student)
    if key not in _OFFSETS:
        from scipy.optimize import minimize_scalar

        from ..script import parse_script

        start = float(parse_script(script, source="<lesson>").params[param])
        fit = minimize_scalar(lambda v: offset_error(script, param, joint, v, student),
                              bounds=(start - 12.0, start + 12.0), method="bounded",
                              options={"xatol": 1e-5})
        _OFFSETS[key] = float(fit.x)
    return _OFFSETS[key]


#: How far (in) from the best value an answer to an offset exercise may be.
OFFSET_TOL = 0.05


def check_offset(value, script: str, param: str, joint: str, what: str, hint_text: str,
                 student=None) -> Feedback:
    """An exercise "which value of ``param`` puts ``joint`` on the true joint?", asked about
    ``student``'s performer in its calibration pose.

    Right within :data:`OFFSET_TOL` of the best value (:func:`best_offset`); ``what`` names
    the joint in the messages. No message states the best value.
    """
    from .nb02 import _number

    if value is None:
        return hint(hint_text)
    v = _number(value)
    if v is None:
        return wrong(f"{value!r} is not a length in inches.")
    best = best_offset(script, param, joint, student)
    err = offset_error(script, param, joint, v, student)
    if abs(v - best) <= OFFSET_TOL:
        return correct(f"{param} = {v:g} in: {joint} is {err:.3f} in from the true {what} joint, "
                       "as close as this script can put it.")
    side = "too large" if v > best else "too small"
    return wrong(f"with {param} = {v:g} in, {joint} is {err:.2f} in from the true {what} joint "
                 f"(the value is {side}).")
