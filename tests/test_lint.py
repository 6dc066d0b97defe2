"""Lint findings: book punctuation, unused parameters, missing units, markers the trial lacks."""
import numpy as np

import mocaptutor as mt


def test_findings():
    text = "param thigh 15\nparam unused 3\nposition root RHIP LHIP .5,\nmove root 0 -thigh 0\njoint root\njoint ghost root"
    trial = mt.Trial.from_arrays({"RHIP": np.zeros((1, 3)), "LHIPS": np.zeros((1, 3))})
    found = mt.lint(text, trial, source="x.mcs")
    msgs = [f.message for f in found]
    assert any("no units" in m for m in msgs)
    assert any("'unused' is never used" in m for m in msgs)
    assert not any("'thigh' is never used" in m for m in msgs)
    assert any("book punctuation" in m for m in msgs)
    assert any("no marker 'LHIP'; closest labels: LHIPS" in m for m in msgs)
    assert any("'ghost' is not a marker the script makes" in m for m in msgs)
    miss = next(f for f in found if "LHIP'" in f.message)
    assert (miss.line, miss.column, miss.severity) == (3, 20, "error")
    assert str(miss).startswith("x.mcs:3:20: ")


def test_parse_error_is_one_error_finding():
    (f,) = mt.lint("positon a b c 0", source="y.mcs")
    assert f.severity == "error" and f.line == 1 and "did you mean position" in f.message


def test_clean_script_has_no_findings():
    assert mt.lint("units in\nparam a 1\nposition r A B a") == []
