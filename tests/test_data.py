"""Shipped trials and scripts by name: mt.data.trial(name), mt.load_script(name); a file always wins."""
import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor import paths


def test_a_shipped_trial_by_name_is_the_file_read():
    t = mt.data.trial("walk")
    f = mt.read_c3d(paths.synthetic_path("walk.c3d"))
    assert t.n_frames == f.n_frames == 220 and t.labels == f.labels
    np.testing.assert_array_equal(t.markers["RKNE"], f.markers["RKNE"])
    assert mt.data.path("walk") == paths.synthetic_path("walk.c3d")
    assert mt.data.trial("PiG_Motion3_FF", units="m").units == "m"


def test_trials_lists_every_shipped_trial():
    assert mt.data.trials("cmu_39") == ["39_01"]
    names = mt.data.trials()
    assert names == list(paths.shipped_trials()) and len(names) >= 13
    assert {"walk", "straight_leg", "PiG_Calibration3_noFF", "39_01"} <= set(names)
    with pytest.raises(mt.DataError, match="no shipped trial.*39_01"):
        mt.data.trial("wakl")


def test_read_c3d_takes_files_only(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(mt.DataError, match="walk.c3d"):
        mt.read_c3d("walk.c3d")


def test_load_script_by_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    a = mt.load_script("chapter_leg")
    b = mt.load_script("chapter_leg.mcs")
    assert a.text == b.text == paths.script_path("chapter_leg").read_text()
    assert a.source == str(paths.script_path("chapter_leg"))
    with pytest.raises(mt.ScriptError, match="no shipped script of that name.*full_body"):
        mt.load_script("chapterleg")
    with pytest.raises(mt.ScriptError, match="cannot read"):
        mt.load_script(tmp_path / "sub" / "chapter_leg.mcs")  # a path is never a name


def test_a_file_wins_over_a_shipped_script(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "chapter_leg").write_text("param thigh 3\nposition root RHIP LHIP 0.5\n")
    mine = mt.load_script("chapter_leg")
    assert mine.params == {"thigh": 3.0} and mine.source == "chapter_leg"
    (tmp_path / "chapter_leg.mcs").write_text("param shin 4\n")
    assert mt.load_script("chapter_leg.mcs").params == {"shin": 4.0}
