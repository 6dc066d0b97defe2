"""Re-running an edited script with previous=: only the commands from the edit on are computed,
and the numbers equal a run from scratch."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mocaptutor as mt
from mocaptutor.paths import script_path

SCRIPT = mt.load_script(script_path("chapter_leg")).text
PERF = mt.synth.perform("walk", seconds=0.5, rate=40, seed=2)


def _same(a, b):
    assert a.names == b.names
    for m in a.names:
        np.testing.assert_array_equal(a.position(m), b.position(m))
        np.testing.assert_array_equal(a.orientation(m), b.orientation(m))
        np.testing.assert_array_equal(a.singular(m), b.singular(m))
    assert [(r.line, r.text, list(r.frames)) for r in a.reports] == \
        [(r.line, r.text, list(r.frames)) for r in b.reports]


NUMBERED = [i for i, c in enumerate(mt.parse_script(SCRIPT).commands) if c.kind in ("move", "position")]


@settings(max_examples=15, deadline=None)
@given(st.sampled_from(NUMBERED), st.floats(-3, 3).filter(lambda v: abs(v) > 1e-3))
def test_an_edited_number_recomputes_from_its_command_on(k, delta):
    old = mt.parse_script(SCRIPT)
    first = mt.run(old, PERF.trial)
    c = old.commands[k]
    lines = SCRIPT.splitlines()
    words = lines[c.line - 1].split()
    # change the last number of the line (a move's z, a position's portion)
    last = words[-1].rstrip(",.")
    try:
        value = float(last)
    except ValueError:
        return  # a parameter name; numbers only here
    words[-1] = repr(value + delta)
    lines[c.line - 1] = " ".join(words)
    new = mt.parse_script("\n".join(lines) + "\n")
    again = mt.run(new, PERF.trial, previous=first)
    assert again.recomputed and min(again.recomputed) == k
    _same(again, mt.run(new, PERF.trial))


def test_another_axis_or_another_marker_is_another_command():
    text = "units in\nposition root RHIP LHIP .5\norient root RHIP x+ LBAK z+\nmove root 1 0 0\n"
    first = mt.run(text, PERF.trial)
    for edit in (text.replace("LBAK z+", "LBAK y+"), text.replace("RHIP x+", "LHIP x-"),
                 text.replace("orient root RHIP x+ LBAK z+", "orient root RHIP x+ LBAK z+ policy=hold")):
        again = mt.run(edit, PERF.trial, previous=first)
        assert again.recomputed == [1, 2], edit
        _same(again, mt.run(edit, PERF.trial))
    # a line inserted above moves every later command to another index: all recomputed
    again = mt.run(text.replace("units in\n", "units in\nposition x RHIP LHIP 0\n"), PERF.trial,
                   previous=first)
    assert again.recomputed == [0, 1, 2, 3]
    # another unit converts the trial differently: nothing is re-used
    assert mt.run(text.replace("units in", "units mm"), PERF.trial, previous=first).recomputed == [0, 1, 2]


def test_angles_follow_the_edited_joint_lines():
    text = SCRIPT
    first = mt.run(text, PERF.trial)
    a = first.angles("rknee")
    edit = text.replace("joint rknee rhips ZXY", "joint rknee rhips XYZ")
    again = mt.run(edit, PERF.trial, previous=first)
    assert again.recomputed == []            # no marker changed ...
    b = again.angles("rknee")                # ... but the angles are measured in another sequence
    np.testing.assert_allclose(b, mt.run(edit, PERF.trial).angles("rknee"))
    assert np.abs(b - a).max() > 1


def test_a_comment_or_blank_line_moves_a_singular_report_with_its_command():
    straight = mt.synth.perform("straight_leg", seconds=1.0, rate=30, seed=1)
    text = SCRIPT
    first = mt.run(text, straight.trial)
    assert first.reports
    edit = text.replace("pass 1\n", "pass 1\n# a new comment\n\n")
    again = mt.run(edit, straight.trial, previous=first)
    assert again.recomputed == []
    _same(again, mt.run(edit, straight.trial))
