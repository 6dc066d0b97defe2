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
