"""mocaptutor lessons: copying the notebooks, never over a changed one, and starting Jupyter."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import mocaptutor as mt
from mocaptutor import cli, paths, workspace

SHIPPED = sorted(p.name for p in paths.notebooks_dir().glob("*.ipynb"))


def lessons(capsys, *argv):
    code = cli.main(["lessons", *map(str, argv)])
    return code, capsys.readouterr().err


@pytest.fixture
def no_jupyter(monkeypatch):
    """Record launches instead of starting Jupyter."""
    calls = []
    monkeypatch.setattr(workspace, "launch", lambda d, **kw: calls.append((Path(d), kw)) or 0)
    return calls


def test_first_run_copies_every_lesson_and_launches(capsys, tmp_path, no_jupyter):
    d = tmp_path / "course"
    code, err = lessons(capsys, d)
    assert code == 0 and f"copied {len(SHIPPED)} lessons" in err
    assert sorted(p.name for p in d.glob("*.ipynb")) == SHIPPED == sorted(
        p.name for p in Path(mt.__file__).parents[1].joinpath("notebooks").glob("*.ipynb"))
    for name in SHIPPED:
        assert (d / name).read_bytes() == (paths.notebooks_dir() / name).read_bytes()
    record = json.loads((d / workspace.MANIFEST).read_text())
    assert sorted(record["notebooks"]) == SHIPPED
    assert no_jupyter == [(d, {"notebook": False, "first": d / SHIPPED[0], "extra": []})]


def test_second_run_leaves_a_changed_notebook_alone_and_says_so(capsys, tmp_path, no_jupyter):
    d = tmp_path / "course"
    assert lessons(capsys, d, "--no-launch")[0] == 0
    mine = d / "04_the_knee.ipynb"
    mine.write_text(mine.read_text().replace('"cells"', '"cells" ', 1))  # the student's edit
    edited = mine.read_bytes()
    for extra in ([], ["--update"]):
        code, err = lessons(capsys, d, "--no-launch", *extra)
        assert code == 0 and mine.read_bytes() == edited
        assert f"{mine}: changed since it was copied; left alone" in err
        assert f"{len(SHIPPED) - 1} lessons as shipped" in err
    code, err = lessons(capsys, d, "--notebook")
    assert no_jupyter[-1][1]["notebook"] is True and mine.read_bytes() == edited


def make_shipped(root, texts):
    root.mkdir(exist_ok=True)
    for p in root.glob("*.ipynb"):
        p.unlink()
    for name, text in texts.items():
        (root / name).write_text(text)


def test_update_adds_new_lessons_and_refreshes_unchanged_ones(tmp_path, monkeypatch):
    src = tmp_path / "shipped"
    monkeypatch.setattr(paths, "notebooks_dir", lambda: src)
    make_shipped(src, {"00_a.ipynb": "a1", "01_b.ipynb": "b1", "02_c.ipynb": "c1"})
    d = tmp_path / "course"
    r = workspace.copy_lessons(d)
    assert r.copied == ["00_a.ipynb", "01_b.ipynb", "02_c.ipynb"] and r.first == d / "00_a.ipynb"
    (d / "01_b.ipynb").write_text("b1 and my notes")
    (d / "02_c.ipynb").unlink()
    # a newer mocaptutor: a changed a, b and c, and a new lesson d
    make_shipped(src, {"00_a.ipynb": "a2", "01_b.ipynb": "b2", "02_c.ipynb": "c2", "03_d.ipynb": "d2"})
    r = workspace.copy_lessons(d)
    assert (r.copied, r.refreshed, r.kept) == ([], [], ["01_b.ipynb"])
    assert r.to_add == ["02_c.ipynb", "03_d.ipynb"] and r.to_refresh == ["00_a.ipynb"]
    assert "--update` would add 02_c.ipynb, 03_d.ipynb and refresh 00_a.ipynb" in "\n".join(r.lines())
    assert (d / "00_a.ipynb").read_text() == "a1" and not (d / "03_d.ipynb").exists()
    r = workspace.copy_lessons(d, update=True)
    assert (r.copied, r.refreshed, r.kept) == (["02_c.ipynb", "03_d.ipynb"], ["00_a.ipynb"], ["01_b.ipynb"])
    assert [(d / n).read_text() for n in ("00_a.ipynb", "01_b.ipynb", "02_c.ipynb", "03_d.ipynb")] == [
        "a2", "b1 and my notes", "c2", "d2"]
    r = workspace.copy_lessons(d, update=True)
    assert r.current == ["00_a.ipynb", "02_c.ipynb", "03_d.ipynb"] and r.kept == ["01_b.ipynb"]


def test_a_file_that_was_there_before_is_left_alone(tmp_path, monkeypatch):
    src = tmp_path / "shipped"
    monkeypatch.setattr(paths, "notebooks_dir", lambda: src)
    make_shipped(src, {"00_a.ipynb": "a1", "01_b.ipynb": "b1"})
    d = tmp_path / "course"
    d.mkdir()
    (d / "00_a.ipynb").write_text("someone else's")
    r = workspace.copy_lessons(d)
    assert r.foreign == ["00_a.ipynb"] and r.copied == ["01_b.ipynb"]
    assert (d / "00_a.ipynb").read_text() == "someone else's"
    assert "was here before and is not the shipped lesson; left alone" in "\n".join(r.lines())
    assert workspace.copy_lessons(d, update=True).foreign == ["00_a.ipynb"]


def test_bad_folders(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("")
    code, err = lessons(capsys, f, "--no-launch")
    assert code == 3 and "is a file" in err
    d = tmp_path / "course"
    d.mkdir()
    (d / workspace.MANIFEST).write_text("{not json")
    code, err = lessons(capsys, d, "--no-launch")
    assert code == 3 and "cannot read the record" in err


def test_jupyter_command_as_root_and_not(monkeypatch):
    monkeypatch.setattr(os, "geteuid", lambda: 0, raising=False)
    cmd = workspace.jupyter_command(first="00_x.ipynb", extra=["--no-browser"])
    assert cmd == [sys.executable, "-m", "jupyterlab", "--allow-root", "--no-browser", "00_x.ipynb"]
    monkeypatch.setattr(os, "geteuid", lambda: 1000, raising=False)
    assert workspace.jupyter_command(notebook=True) == [sys.executable, "-m", "notebook"]


@pytest.mark.slow
@pytest.mark.parametrize("app", ["JupyterLab", "Notebook"])
def test_jupyter_really_starts_in_the_folder(tmp_path, app):
    """The command as a student runs it (as root here, in a container): Jupyter serves the folder."""
    d = tmp_path / "course"
    env = dict(os.environ, PYTHONPATH=str(Path(mt.__file__).parents[1]), JUPYTER_RUNTIME_DIR=str(tmp_path / "rt"))
    log = tmp_path / "jupyter.log"
    with open(log, "w") as err:
        option = ["--notebook"] if app == "Notebook" else []
        proc = subprocess.Popen([sys.executable, "-m", "mocaptutor.cli", "lessons", str(d), *option, "--",
                                 "--no-browser", "--port=0"], env=env, stderr=err, stdout=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline and proc.poll() is None and "is running at" not in log.read_text():
                time.sleep(0.5)
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    text = log.read_text()
    assert f"starting {app}" in text and "00_coordinate_systems.ipynb" in text
    assert "is running at" in text, text[-3000:]
    assert f"Serving notebooks from local directory: {d}" in text
    assert sorted(p.name for p in d.glob("*.ipynb")) == SHIPPED


def test_options_after_dashes_go_to_jupyter(capsys, tmp_path, no_jupyter):
    assert cli.jupyter_options(["lessons", "d", "--notebook", "--", "--port=1", "--ip=0.0.0.0"]) == (
        ["lessons", "d", "--notebook"], ["--port=1", "--ip=0.0.0.0"])
    assert cli.jupyter_options(["run", "s.mcs", "--", "-odd.c3d", "-o", "x"]) == (
        ["run", "s.mcs", "--", "-odd.c3d", "-o", "x"], [])  # elsewhere -- keeps its usual meaning
    code, _ = lessons(capsys, tmp_path / "c", "--notebook", "--", "--no-browser", "--port=8890")
    assert code == 0 and no_jupyter[-1][1] == {"notebook": True, "first": tmp_path / "c" / SHIPPED[0],
                                               "extra": ["--no-browser", "--port=8890"]}
