"""The exercise checkers of notebooks 06-11 accept right answers, reject wrong ones and never raise."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mocaptutor.lessons import nb06, nb07, nb08, nb09, nb10, nb11

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("0[6-9]_*.ipynb")) + sorted(
    (ROOT / "notebooks").glob("1[01]_*.ipynb"))

GARBAGE = ["", "abc", [], {}, object(), float("nan"), -1e300, True]

# checker, right answers, wrong answers
CASES = [
    (nb06.check_pairs, [12, 12.0], [0, 11, 24, 12.5]),
    (nb07.check_knee_y, [180, -180, 179.0], [0, 90, -90]),
    (nb07.check_thigh_range, [round(nb07.pass1_range(), 2)], [0, 15, 2 * nb07.pass1_range()]),
    (nb08.check_intrinsic, ["XYZ"], ["xyz", "zyx", "ZYX", "ZXY"]),
    (nb08.check_lock, [90, -90, 90.0], [0, 45, 89, 180]),
    (nb08.check_locked_angle, [47, 47.2], [35, 23, 12, 90, -47]),
    (nb06.check_singular_count, [nb06.singular_count()],
     [nb06.singular_count(0.01), nb06.singular_count() + 1, 0]),
    # the student's performer: its own values, not the book's 45, 2, 2, 6
    (nb09.check_params, [nb09.best_params(), {k: round(v, 2) for k, v in nb09.best_params().items()}],
     [dict(nb09.START), {"root_tilt": 45}, {"root_tilt": 45, "knee_offset": 2, "ankle_offset": 2,
                                             "hip_width": 6}]),
    (nb09.check_strongest, ["knee_offset"], ["root_tilt", "hip_width", "ankle_offset", "thigh"]),
    (nb10.check_knee_offset, [58, 58.0], [51, 102, 65]),
    (nb10.check_better_knee, ["R", "r"], ["L", "left", "X"]),
    (nb11.check_rank_joints, [{"rhips", "rknee", "rankle"}, ["rankle", "rknee", "rhips"]],
     [{"rankle"}, {"rknee", "rankle"}, set(nb11.JOINTS), "rknee"]),
]


@pytest.mark.parametrize("check, right, wrong", CASES, ids=[c[0].__module__.rsplit(".", 1)[1] + "."
                                                              + c[0].__name__ for c in CASES])
def test_checker(check, right, wrong):
    none = check(None)
    assert none.ok is None and not none and repr(none).startswith("hint")
    for a in right:
        fb = check(a)
        assert fb.ok is True and repr(fb).startswith("correct"), (a, fb)
    for a in wrong + GARBAGE:
        fb = check(a)
        assert fb.ok is False and not fb, (a, fb)
        assert fb.message


def test_ankle_drop_is_about_two_inches():
    assert nb11.ankle_drop() == pytest.approx(2.0, abs=0.1)


def test_rank_changes_only_the_right_leg():
    assert nb11.changed_by("RANK") == {"rhips", "rknee", "rankle"}


def test_fallback_stripping_keeps_the_commands():
    text = nb06.script_text()
    plain = nb06.without_fallbacks(text)
    assert "fallback=" in text and "fallback=" not in plain
    assert len(plain.splitlines()) == len(text.splitlines())


def test_zplus_variant_changes_one_line():
    s = nb07.chapter_script()
    z = nb07.with_zplus(s)
    diff = [(a, b) for a, b in zip(s.text.splitlines(), z.text.splitlines()) if a != b]
    assert diff == [(nb07.PASS2_KNEE, nb07.PASS2_KNEE_ZPLUS)]


def test_gimbal_ramp_crosses_ninety_exactly():
    r = nb08.gimbal_ramp()
    assert np.any(r[:, 1] == 90.0)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_clean(path):
    nb = json.loads(path.read_text())
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert all(not c["outputs"] and c["execution_count"] is None for c in code)
    sources = ["".join(c["source"]) for c in code]
    answers = [s for s in sources if s.startswith("answer = None")]
    checks = [s for s in sources if s.startswith("lesson.check_")]
    assert 1 <= len(answers) <= 2 and len(checks) == len(answers)
    # the notebook reaches data through the lesson module, not through paths of its own
    assert not any("/work/" in s or "data/real" in s for s in sources)


def test_all_six_notebooks_exist():
    assert [p.name[:2] for p in NOTEBOOKS] == ["06", "07", "08", "09", "10", "11"]
