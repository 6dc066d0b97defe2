"""What each exercise expects: for the teacher, and for the test that no notebook gives it away.

Every checker of the lesson modules is marked with :func:`expects`, which attaches the
function that computes the expected answer (the same function the checker compares
with) and the checker's tolerance. A teacher sees the solutions of a notebook with::

    python -m mocaptutor.lessons.answers 04          # or: answers(4) in Python

and ``tests/test_lessons_answers.py`` runs every notebook and fails when a number the
checker would accept appears in a cell, or a cell's output, above that checker.
"""
from __future__ import annotations

import importlib
import sys

__all__ = ["expects", "expected", "answers", "checkers"]


def expects(answer, tol=None, reveals=None, choice=False):
    """Mark a checker with how to compute its expected answer.

    Parameters
    ----------
    answer : callable
        ``answer(student=N)`` (or ``answer()`` for an exercise that has no per-student
        performer: a function without a ``student`` parameter) returns the expected
        answer: a number, a string, a set or a dict.
    tol : float or dict of str to float, optional
        The largest difference from a numeric answer the checker accepts (per key for
        a dict answer). None: the answer is not a number.
    reveals : callable, optional
        Returns further numbers whose display would give the answer away (e.g. the
        two RMS values behind a "which knee is closer" question), each with ``tol``
        as its tolerance: ``[(value, tol), ...]``.
    choice : bool
        The answer is one of a few options the notebook must show (an axis token, a
        marker, a parameter, "L" or "R"); seeing it written is not seeing the answer.

    Returns
    -------
    callable
        A decorator that sets ``checker.expected``, ``checker.tol`` and
        ``checker.reveals`` and returns the checker unchanged.
    """
    def mark(checker):
        checker.expected = answer
        checker.tol = tol
        checker.reveals = reveals
        checker.choice = bool(choice)
        return checker

    return mark


def _call(fn, student):
    import inspect

    try:
        takes = "student" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        takes = False
    return fn(student=student) if takes else fn()


def expected(checker, student=None):
    """The answer ``checker`` expects (for the performer of ``student``, where it has one).

    Raises
    ------
    AttributeError
        When the checker is not marked with :func:`expects`.
    """
    from .performers import DEFAULT_STUDENT

    return _call(checker.expected, DEFAULT_STUDENT if student is None else student)


def revealing_numbers(checker, student=None) -> list:
    """Numbers (with tolerances) whose display above the checker would give its answer away.

    Returns
    -------
    list of (float, float)
        The numeric answer itself (every value of a dict answer) and the checker's
        ``reveals``; empty for an answer that is not a number.
    """
    from .performers import DEFAULT_STUDENT

    student = DEFAULT_STUDENT if student is None else student
    value = expected(checker, student)
    out = []
    tol = checker.tol
    if isinstance(value, dict) and isinstance(tol, dict):
        out += [(float(value[k]), float(tol[k])) for k in value if k in tol]
    elif tol is not None and isinstance(value, (int, float)):
        out.append((float(value), float(tol)))
    if checker.reveals is not None:
        out += [(float(v), float(t)) for v, t in _call(checker.reveals, student)]
    return out


def checkers(notebook) -> dict:
    """The marked checkers of one notebook's lesson module, by name, in source order.

    Parameters
    ----------
    notebook : int or str
        4, "04" or "nb04".
    """
    name = str(notebook).removeprefix("nb")
    mod = importlib.import_module(f"mocaptutor.lessons.nb{int(name):02d}")
    found = [(_exercise_number(f), n, f) for n, f in vars(mod).items()
             if n.startswith("check_") and callable(f) and hasattr(f, "expected")
             and getattr(f, "__module__", None) == mod.__name__]
    return {n: f for _, n, f in sorted(found, key=lambda t: t[0])}


def _exercise_number(checker) -> int:
    """The number in the checker's docstring ("Exercise 2: ..."); a lab exercise comes last."""
    import re

    m = re.match(r"\s*Exercise (\d+)", checker.__doc__ or "")
    return int(m.group(1)) if m else 99


def answers(notebook, student=None) -> dict:
    """The expected answer of every exercise of one notebook: checker name -> answer."""
    return {n: expected(f, student) for n, f in checkers(notebook).items()}


def main(argv=None) -> int:
    """``python -m mocaptutor.lessons.answers NOTEBOOK [STUDENT]``: print a notebook's solutions."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m mocaptutor.lessons.answers NOTEBOOK [STUDENT]   e.g. 04 7")
        return 0 if argv else 2
    student = int(argv[1]) if len(argv) > 1 else None
    for name, value in answers(argv[0], student).items():
        if isinstance(value, float):
            value = f"{value:.3f}"
        print(f"{name}: {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
