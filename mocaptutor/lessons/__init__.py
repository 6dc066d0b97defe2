"""Exercise checkers for the notebooks in notebooks/, one module per notebook (nb00 ... nb11).

A notebook ends with an exercise cell (``answer = None``) and a check cell, e.g.
``nb02.check_tilt(answer)``. A checker never raises on a student's answer: it returns a
:class:`Feedback` that shows as one line of text in the notebook and is true only when
the answer is right. ``None`` (not answered yet) gives a hint.

The lesson modules only arrange data for a lesson and check answers; every computation
is a call into the library. A script a notebook shows exists once, in the notebook: its
lesson module reads it from there (:func:`notebook_script`), so the two cannot drift apart.
"""
from __future__ import annotations

import ast
import functools
import json

__all__ = ["Feedback", "correct", "wrong", "hint", "joint_error", "check_offset", "notebook_script", "checker",
           "number", "as_text", "as_dict", "solution", "best_offset", "offset_error", "OFFSET_TOL"]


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


@functools.lru_cache(maxsize=None)
def notebook_script(name: str) -> str:
    """The script text notebook ``name`` shows: the first string with a ``position`` command
    that one of its code cells assigns to a name (``text = \"\"\"...\"\"\"``)."""
    from ..errors import DataError
    from ..paths import notebook_path

    path = notebook_path(name)
    for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
        try:
            body = ast.parse("".join(cell["source"])).body if cell["cell_type"] == "code" else []
        except SyntaxError:
            continue
        for node in body:
            value = getattr(node, "value", None) if isinstance(node, ast.Assign) else None
            if isinstance(value, ast.Constant) and isinstance(value.value, str) and "position " in value.value:
                return value.value
    raise DataError(f"{path}: no cell assigns a script's text")


def checker(read, hint_text: str, not_text: str):
    """Make an exercise checker from a function of the answer as ``read`` reads it.

    ``read`` (:func:`number`, :func:`as_text`, :func:`as_dict`, ...) gives the value or None.
    The checker answers ``None`` (no answer yet) with ``hint_text`` and an answer ``read``
    cannot read with ``not_text`` (``{answer}`` in it stands for the answer's repr). Further
    arguments (a student's number) are handed on to the check.
    """
    def make(check):
        @functools.wraps(check)
        def checked(answer, *args, **kwargs):
            if answer is None:
                return hint(hint_text)
            value = read(answer)
            if value is None:
                return wrong(not_text.replace("{answer}", repr(answer)))
            return check(value, *args, **kwargs)
        return checked
    return make


def as_text(answer):
    """A string answer as it is, else None."""
    return answer if isinstance(answer, str) else None


def as_dict(answer):
    """A dict answer as it is, else None."""
    return answer if isinstance(answer, dict) else None


def number(value):
    """A student's answer as a finite float, or None."""
    import math

    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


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

    if value is None:
        return hint(hint_text)
    v = number(value)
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
