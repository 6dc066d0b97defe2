"""Finding the shipped data from a checkout, a notebook directory or MOCAPTUTOR_DATA."""
import pytest

import mocaptutor as mt
from mocaptutor import paths


def test_found_from_notebooks_directory(monkeypatch, tmp_path):
    repo_data = paths.data_dir()
    monkeypatch.chdir(repo_data.parent / "notebooks")
    assert paths.data_dir() == repo_data
    assert paths.script_path("chapter_leg").name == "chapter_leg.mcs"
    assert paths.real_path("btk_pig_lowerbody", "PiG_Motion3_FF.c3d").is_file()


def test_environment_variable_wins(monkeypatch, tmp_path):
    (tmp_path / "scripts").mkdir()
    monkeypatch.setenv("MOCAPTUTOR_DATA", str(tmp_path))
    assert paths.data_dir() == tmp_path
    with pytest.raises(mt.DataError, match="no such script"):
        paths.script_path("nothing")


def test_environment_variable_without_scripts_is_an_error(monkeypatch, tmp_path):
    monkeypatch.setenv("MOCAPTUTOR_DATA", str(tmp_path))
    with pytest.raises(mt.DataError, match="MOCAPTUTOR_DATA.*scripts"):
        paths.data_dir()


def test_the_current_directory_plays_no_part(monkeypatch, tmp_path):
    repo_data = paths.data_dir()
    (tmp_path / "data" / "scripts").mkdir(parents=True)
    monkeypatch.chdir(tmp_path)
    assert paths.data_dir() == repo_data
    assert paths.notebooks_dir() == repo_data.parent / "notebooks"


def test_the_package_copy_comes_before_the_source_tree(monkeypatch, tmp_path):
    # a built package holds mocaptutor/_data and mocaptutor/_notebooks (setup.py copies them)
    (tmp_path / "_data" / "scripts").mkdir(parents=True)
    (tmp_path / "_notebooks").mkdir()
    (tmp_path / "_notebooks" / "00_x.ipynb").write_text("{}")
    monkeypatch.setattr(paths, "_package_dir", lambda sub: tmp_path / sub)
    assert paths.data_dir() == tmp_path / "_data"
    assert paths.notebooks_dir() == tmp_path / "_notebooks"


def test_no_data_at_all_says_what_to_do(monkeypatch, tmp_path):
    monkeypatch.setattr(paths, "_package_dir", lambda sub: tmp_path / "pkg" / sub)
    monkeypatch.setattr(paths, "_source_dir", lambda sub: tmp_path / "src" / sub)
    with pytest.raises(mt.DataError, match="has no data.*MOCAPTUTOR_DATA"):
        paths.data_dir()
    with pytest.raises(mt.DataError, match="no lesson notebooks"):
        paths.notebooks_dir()


def test_names():
    assert paths.is_name("walk") and paths.is_name("chapter_leg.mcs")
    assert not paths.is_name("data/walk.c3d") and not paths.is_name("./walk") and not paths.is_name("..")
    assert list(paths.shipped_scripts()) == ["chapter_leg", "chapter_on_cmu", "chapter_on_pig_markers",
                                             "cluster_exact", "full_body", "pig_lowerbody"]
    synthetic = list(paths.shipped_trials("synthetic"))
    assert synthetic == ["calibration", "frankenstein", "random", "rom", "squat", "straight_leg", "walk", "walk_noisy"]
    assert list(paths.shipped_trials("cmu_39")) == ["39_01"]
    real = list(paths.shipped_trials("real"))
    assert {"PiG_Calibration3_FF", "PiG_Calibration3_noFF", "PiG_Motion3_FF", "PiG_Motion3_noFF", "39_01"} <= set(real)
    assert real == [n for g in paths.trial_groups()[2:] for n in paths.shipped_trials(g)]  # folder by folder
    assert list(paths.shipped_trials()) == synthetic + list(paths.shipped_trials("real"))
    assert paths.trial_path("walk") == paths.trial_path("walk.c3d") == paths.synthetic_path("walk.c3d")
    with pytest.raises(mt.DataError, match="no shipped group"):
        paths.shipped_trials("moon")
    with pytest.raises(mt.DataError, match=r"moonwalk: no such file, and no shipped trial .*walk_noisy"):
        paths.trial_path("moonwalk")


def test_every_shipped_trial_has_its_own_name():
    files = sorted(paths.data_dir().glob("synthetic/*.c3d")) + sorted(paths.data_dir().glob("real/*/*.c3d"))
    stems = [p.stem for p in files]
    assert len(stems) == len(set(stems)), sorted({s for s in stems if stems.count(s) > 1})
    assert len(paths.shipped_trials()) == len(files)
