"""Notebook 12's checkers: the right script passes, each class of mistake gets its own hint,
and no hint gives the answer away."""
import re

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor.lessons import nb12

@pytest.fixture(autouse=True)
def _answers_not_solutions(monkeypatch):
    """These tests give wrong answers on purpose: not the notebook's solution mode."""
    monkeypatch.delenv("MOCAPTUTOR_SOLUTIONS", raising=False)


SEEDS = [12, 7]  # performers whose measurements are all unlike the book's numbers


def _mistakes(sol):
    """step -> [(class, script)]: one wrong script per class of mistake."""
    r, h, k, a = (sol[s] for s in nb12.STEPS)
    return {
        "root": [
            ("missing line", r.replace("rotate root x+ root_tilt\n", "")),
            ("missing line", r.replace("orient root RHIP x+ LBAK z+\n", "")),
            ("wrong sign", r.replace("x+ root_tilt", "x- root_tilt")),
            ("wrong axis", r.replace("x+ root_tilt", "z+ root_tilt")),
            ("wrong parameter", r.replace("x+ root_tilt", "x+ 45")),
            ("used before made", r.replace("position root RHIP LHIP .5\n", "")),
        ],
        "hip": [
            ("missing line", h.replace("move rhips hip_width 0 0\n", "")),
            ("wrong sign", h.replace("hip_width 0 0", "(-hip_width) 0 0")),
            ("wrong axis", h.replace("hip_width 0 0", "0 hip_width 0")),
            ("wrong parameter", h.replace("hip_width 0 0", "6 0 0")),
            ("used before made", h.replace("position rhips root RHIP 0\n", "")),
            ("used before made", h.replace("position rhips root RHIP 0\n", "")
             .replace("position root RHIP", "position rhips root RHIP 0\nposition root RHIP")),
        ],
        "knee": [
            ("missing line", k.replace("move rknee (-knee_offset) 0 0\n", "")),
            ("missing line", k.replace("orient rknee RANK Y- RHIP Z+\n", "")),
            ("wrong sign", k.replace("(-knee_offset) 0 0", "knee_offset 0 0")),
            ("wrong sign", k.replace("RANK Y- RHIP", "RANK Y+ RHIP")),
            ("wrong axis", k.replace("(-knee_offset) 0 0", "0 0 (-knee_offset)")),
            ("wrong axis", k.replace("RHIP Z+\nmove rknee", "RHIP X+\nmove rknee")),
            ("wrong parameter", k.replace("(-knee_offset) 0 0", "-2 0 0")),
            ("used before made", k.replace("position rknee RKNE RANK 0\n", "")),
        ],
        "ankle": [
            ("missing line", a.replace("move rankle (-ankle_offset) 0 0\n", "")),
            ("wrong sign", a.replace("(-ankle_offset) 0 0", "ankle_offset 0 0")),
            ("wrong axis", a.replace("(-ankle_offset) 0 0", "0 (-ankle_offset) 0")),
            ("wrong parameter", a.replace("(-ankle_offset) 0 0", "-2 0 0")),
            ("used before made", a.replace("position rankle RANK RKNE 0\n", "")),
        ],
    }


def _spellings(v):
    """Ways a value could be written in a hint."""
    out = set()
    for x in (v, -v):
        out |= {f"{x:g}", f"{x:.2f}", f"{x:.1f}", f"{x:.3f}", repr(x)}
    return out


@pytest.mark.parametrize("seed", SEEDS)
def test_right_answers_pass(seed):
    perf = nb12.performer(seed)
    for step in nb12.STEPS:
        fb = nb12.check(step, mt.lessons.solution(12, step), perf)
        assert fb.ok is True, (step, fb)
    # a lab can be checked as well as its text
    lab = mt.widgets.ScriptLab(perf.trial, mt.lessons.solution(12, "ankle"), truth=perf.truth,
                               params=nb12.measurements(perf), plots=False)
    assert lab.error is None and nb12.check("ankle", lab, perf)


@pytest.mark.parametrize("seed", SEEDS)
def test_each_mistake_gets_its_own_hint_and_no_hint_gives_the_answer(seed):
    perf = nb12.performer(seed)
    m = nb12.measurements(perf)
    # the performer's values are not the book's, so the book's numbers are wrong answers
    assert abs(m["root_tilt"] - 45) > 1 and abs(m["hip_width"] - 6) > 0.05
    assert abs(m["knee_offset"] - 2) > 0.05 and abs(m["ankle_offset"] - 2) > 0.05
    answers = set().union(*(_spellings(v) for v in m.values()))
    for step, cases in _mistakes(nb12.SOLUTIONS).items():
        seen = {}
        for kind, text in cases:
            assert text != nb12.SOLUTIONS[step], (step, kind)
            fb = nb12.check(step, text, perf)
            assert fb.ok is False, (step, kind, fb)
            assert fb.message.startswith(kind + ":"), (step, kind, fb.message)
            numbers = set(re.findall(r"-?\d+(?:\.\d+)?", fb.message))
            assert not numbers & answers, (step, kind, fb.message)
            seen.setdefault(kind, set()).add(fb.message)
        assert len(seen) == len({k for k, _ in cases})  # every class met
        # different classes never share a hint
        firsts = [next(iter(v)) for v in seen.values()]
        assert len(set(firsts)) == len(firsts)


def test_unanswered_and_earlier_steps():
    perf = nb12.performer(SEEDS[0])
    assert nb12.check("knee", None, perf).ok is None
    assert nb12.check("knee", "", perf).ok is None
    fb = nb12.check("knee", nb12.SOLUTIONS["hip"], perf)
    assert fb.ok is False and fb.message.startswith("missing line")
    broken_root = nb12.SOLUTIONS["knee"].replace("x+ root_tilt", "x- root_tilt")
    fb = nb12.check("knee", broken_root, perf)
    assert fb.ok is False and "first get the root right" in fb.message
    fb = nb12.check("hip", nb12.SOLUTIONS["hip"].replace("RHIP 0", "RHIPP 0"), perf)
    assert fb.ok is False and "did you mean RHIP" in fb.message
    with pytest.raises(ValueError):
        nb12.check("elbow", "", perf)


def test_straight_leg_policy():
    seed = SEEDS[0]
    assert nb12.straight_leg(seed).settings["dimensions"] == nb12.performer(seed).settings["dimensions"]
    assert nb12.check_policy(None, seed).ok is None
    fb = nb12.check_policy(nb12.SOLUTIONS["ankle"], seed)      # the default policy, flag
    assert fb.ok is False and "policy" in fb.message
    fb = nb12.check_policy(mt.lessons.solution(12, "policy"), seed)
    assert fb.ok is True and "singular" in fb.message


def test_real_walk():
    assert nb12.check_real(None).ok is None
    fb = nb12.check_real(nb12.SOLUTIONS["policy"])         # the synthetic names are not there
    assert fb.ok is False and "RHIP" in fb.message
    assert nb12.check_real(mt.lessons.solution(12, "real")).ok is True
    fb = nb12.check_real(mt.lessons.solution(12, "real").replace("units in", "units mm")
                         .replace("param knee_offset 2 ", "param knee_offset 200"))
    assert fb.ok is False and "units" in fb.message


def test_solution_lookup():
    assert mt.lessons.solution(12, "knee") == nb12.SOLUTIONS["knee"]
    assert "move rknee" in nb12.SOLUTIONS["knee"] and "rankle" not in nb12.SOLUTIONS["knee"]
    with pytest.raises(KeyError, match="solutions: root"):
        mt.lessons.solution(12, "elbow")
    with pytest.raises(KeyError):
        mt.lessons.solution(99, "knee")


def test_solution_mode_raises_on_an_answer_that_does_not_pass(monkeypatch):
    perf = nb12.performer(SEEDS[0])
    monkeypatch.setenv("MOCAPTUTOR_SOLUTIONS", "1")
    assert nb12.solving()
    assert nb12.check("hip", nb12.SOLUTIONS["hip"], perf)
    with pytest.raises(AssertionError, match="solution of hip"):
        nb12.check("hip", nb12.SOLUTIONS["root"], perf)
