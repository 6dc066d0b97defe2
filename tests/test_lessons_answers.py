"""No notebook gives an exercise's answer away before its checker, and no hint contains it.

Every notebook is run from a fresh kernel; then, for each cell that calls a checker
(``nb04.check_knee_shift(answer, STUDENT)``), the expected answer is taken from the checker
itself (:func:`mocaptutor.lessons.answers.revealing_numbers`) and searched for in the
source and the text outputs of every cell above it. A number there "gives the answer away"
when the checker would accept it (it lies within the checker's tolerance). A string answer
gives itself away when it appears quoted, as a student would type it, unless it is one of a
few options the question must list (``@expects(..., choice=True)``: an axis token, a marker,
"L" or "R"). Figures are pictures: the numbers in their titles cannot be read here, so the
lessons keep answers out of titles (see notebooks/README.md).
"""
from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import pytest

from mocaptutor.lessons import Feedback, answers
from mocaptutor.lessons.performers import DEFAULT_STUDENT

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
PATHS = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))

_NUMBER = re.compile(r"(?<![\w.])[-−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
_CHECK = re.compile(r"\b(\w+)\.(check_\w+)\(")
_STEP_CHECK = re.compile(r"\b(\w+)\.check\(\s*[\"'](\w+)[\"']")
_IMPORT = re.compile(r"from mocaptutor\.lessons import ([\w ,]+)")
_STUDENT = re.compile(r"^STUDENT\s*=\s*(\d+)", re.M)


@pytest.fixture(autouse=True)
def _as_a_student(monkeypatch):
    """The checkers as a student meets them: notebooks/conftest.py asks nbval's runs (and so
    this process) to fill in the lab solutions, which would turn a hint into a verdict."""
    monkeypatch.delenv("MOCAPTUTOR_SOLUTIONS", raising=False)


def numbers_in(text: str) -> list:
    """Every decimal number written in ``text``."""
    return [float(m.group().replace("−", "-")) for m in _NUMBER.finditer(text)]


def test_numbers_in_reads_what_a_reader_reads():
    assert numbers_in("knee_shift -2.76 in, 13.5.2, nb04, [ 0.5 -1. ] x=3e-3 −4") == \
        [-2.76, 13.5, 0.5, -1.0, 3e-3, -4.0]


def _lesson_modules(sources) -> dict:
    """Alias -> lesson module name, from the notebook's ``from mocaptutor.lessons import ...``."""
    out = {}
    for src in sources:
        for m in _IMPORT.finditer(src):
            for part in m.group(1).split(","):
                words = part.split()
                if words and re.fullmatch(r"nb\d\d", words[0]):
                    out[words[-1]] = words[0]
    return out


def _text(cell) -> str:
    """A cell's source and the text of its outputs (stream, text/plain, html, errors)."""
    parts = ["".join(cell.get("source", ""))]
    for out in cell.get("outputs", []):
        if "text" in out:
            parts.append("".join(out["text"]))
        data = out.get("data", {})
        for kind in ("text/plain", "text/html", "text/markdown", "text/latex"):
            if kind in data:
                parts.append("".join(data[kind]))
        if out.get("output_type") == "error":
            parts.append("\n".join(out.get("traceback", [])))
    return "\n".join(parts)


def _giveaways(checker, student, text) -> list:
    found = []
    for value, tol in answers.revealing_numbers(checker, student):
        found += [x for x in numbers_in(text) if abs(x - value) <= tol]
    want = answers.expected(checker, student)
    if isinstance(want, str) and not getattr(checker, "choice", False):
        for q in ("'", '"'):
            if f"{q}{want}{q}".lower() in text.lower():
                found.append(f"{q}{want}{q}")
    return found


@functools.lru_cache(maxsize=None)
def _run(path):
    """The notebook run from a fresh kernel, as a student runs it (once per session: two tests
    read it). notebooks/conftest.py asks nbval's runs to fill in the lab solutions; this run
    does not, so the kernel starts without ``MOCAPTUTOR_SOLUTIONS``."""
    import os

    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(str(path), as_version=4)
    saved = os.environ.pop("MOCAPTUTOR_SOLUTIONS", None)
    try:
        NotebookClient(nb, timeout=180, kernel_name="python3",
                       resources={"metadata": {"path": str(path.parent)}}).execute()
    finally:
        if saved is not None:
            os.environ["MOCAPTUTOR_SOLUTIONS"] = saved
    return nb


def _solution_lines(module, key) -> list:
    """The lines a step of a lesson with ``SOLUTIONS`` (notebook 12) adds to the step before it."""
    sols = list(module.SOLUTIONS)
    text = module.SOLUTIONS[key]
    before = set()
    for k in sols[: sols.index(key)]:
        before |= set(module.SOLUTIONS[k].splitlines())
    return [ln for ln in text.splitlines()
            if ln.strip() and not ln.lstrip().startswith("#") and ln not in before]


@pytest.mark.slow
@pytest.mark.parametrize("path", PATHS, ids=[p.stem for p in PATHS])
def test_no_answer_appears_above_its_checker(path):
    nb = _run(path)
    cells = nb.cells
    sources = ["".join(c.source) for c in cells]
    modules = _lesson_modules(sources)
    m = _STUDENT.search("\n".join(sources))
    student = int(m.group(1)) if m else DEFAULT_STUDENT
    import importlib

    checked = 0
    problems = []
    for i, cell in enumerate(cells):
        if cell.cell_type != "code":
            continue
        # a lesson that keeps its lab solutions as text (notebook 12): a step's own lines must
        # not all appear in one cell above its check
        steps = [(a, k) for a, k in _STEP_CHECK.findall(sources[i]) if a in modules]
        steps += [(a, n.removeprefix("check_")) for a, n in _CHECK.findall(sources[i])
                  if a in modules and not hasattr(getattr(importlib.import_module(
                      f"mocaptutor.lessons.{modules[a]}"), n, None), "expected")]
        for alias, key in steps:
            module = importlib.import_module(f"mocaptutor.lessons.{modules[alias]}")
            assert key in getattr(module, "SOLUTIONS", {}), \
                f"{modules[alias]}: no @expects and no SOLUTIONS[{key!r}] for cell {i}"
            checked += 1
            lines = _solution_lines(module, key)
            for k in range(i):
                text = _text(cells[k])
                if lines and all(ln in text for ln in lines):
                    problems.append(f"cell {k} shows the solution of {key} (cell {i})")
        for alias, name in _CHECK.findall(sources[i]):
            if alias not in modules:
                continue
            checker = getattr(importlib.import_module(f"mocaptutor.lessons.{modules[alias]}"), name)
            if not hasattr(checker, "expected"):
                continue                        # checked above, by its SOLUTIONS
            checked += 1
            for k in range(i):
                for hit in _giveaways(checker, student, _text(cells[k])):
                    problems.append(f"cell {k} shows {hit!r}, the answer of {name} (cell {i})")
    # a notebook without exercises (13, beside the processor) has nothing to give away
    assert checked or not (_CHECK.search("\n".join(sources)) or _STEP_CHECK.search("\n".join(sources)))
    assert not problems, "\n".join(problems)


CHECKERS = [(f"nb{n:02d}", name, fn) for n in range(12) for name, fn in answers.checkers(n).items()]


@pytest.mark.parametrize("module,name,checker", CHECKERS, ids=[f"{m}.{n}" for m, n, _ in CHECKERS])
def test_a_hint_never_contains_the_answer(module, name, checker):
    fb = checker(None)
    assert isinstance(fb, Feedback) and fb.ok is None
    assert not _giveaways(checker, DEFAULT_STUDENT, fb.message), fb.message


@pytest.mark.parametrize("module,name,checker", CHECKERS, ids=[f"{m}.{n}" for m, n, _ in CHECKERS])
def test_the_expected_answer_is_accepted(module, name, checker):
    want = answers.expected(checker)
    assert checker(want).ok is True, (want, checker(want))


@pytest.mark.parametrize("module,name,checker", CHECKERS, ids=[f"{m}.{n}" for m, n, _ in CHECKERS])
def test_a_wrong_answer_gets_a_message_without_the_answer(module, name, checker):
    want = answers.expected(checker)
    if isinstance(want, (int, float)) and not isinstance(want, bool):
        wrong = want + 3.0 * (checker.tol or 1.0) + 1.0
    elif isinstance(want, dict):
        wrong = {k: v + 5.0 for k, v in want.items()}
    else:
        return
    fb = checker(wrong)
    assert fb.ok is False
    assert not _giveaways(checker, DEFAULT_STUDENT, fb.message), fb.message


def test_the_teacher_sees_every_solution(capsys):
    assert answers.main(["04"]) == 0
    out = capsys.readouterr().out
    assert "check_knee_shift:" in out and "check_lateral_axis: x+" in out


def test_a_per_student_performer_changes_the_answers():
    from mocaptutor.lessons import nb02, nb04

    tilts = {round(nb02.best_tilt(s), 2) for s in (1, 2, 3)}
    shifts = {round(nb04.best_knee_shift(s), 2) for s in (1, 2, 3)}
    assert len(tilts) == 3 and len(shifts) == 3
    assert all(abs(t - 45.0) > 0.5 for t in tilts) and all(abs(s + 2.0) > 0.05 for s in shifts)


def test_every_notebook_is_covered():
    names = {p.stem[:2] for p in PATHS}
    assert {f"{n:02d}" for n in range(13)} <= names
    for p in PATHS:
        if p.stem[:2] not in {f"{n:02d}" for n in range(13)}:
            continue                    # later notebooks (13) may have no checked exercises
        nb = json.loads(p.read_text())
        src = "".join("".join(c["source"]) for c in nb["cells"])
        assert _CHECK.search(src) or _STEP_CHECK.search(src), p.name


_MINUS_ZERO = re.compile(r"(?<![\w.])-0(?:\.0*)?(?![\d.eE])")


def test_minus_zero_is_recognised():
    assert _MINUS_ZERO.findall("[-0.  -5.7 -0.00] -0.5 -0.05 x-0 -0") == ["-0.", "-0.00", "-0"]


@pytest.mark.slow
@pytest.mark.parametrize("path", PATHS, ids=[p.stem for p in PATHS])
def test_no_output_reads_minus_zero(path):
    """A rounded value that is zero reads 0, never -0 or -0.00 (a student reads a sign into it)."""
    nb = _run(path)
    bad = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            text = _text(cell)[len("".join(cell.source)):]
            bad += [f"cell {i}: {m}" for m in _MINUS_ZERO.findall(text)]
    assert not bad, bad
