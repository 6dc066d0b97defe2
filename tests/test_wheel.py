"""Installed, not cloned: the wheel, installed into a fresh virtual environment, used from elsewhere.

The wheel is built from a copy of the source tree, installed (not editable) into a new virtual
environment in a temporary directory, and everything below runs there, in a directory outside
the source tree, with no PYTHONPATH: the README's ten-line block, `mocaptutor run` on a shipped
script and trial by name, `mocaptutor lessons DIR --no-launch`, and notebooks 00, 07 and 10
executed from DIR with nbconvert. The environment sees the machine's site-packages for the
dependencies (so no download), which also hold an editable mocaptutor; every step checks that
the copy in use is the environment's own.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LESSONS = ["00_coordinate_systems.ipynb", "07_the_second_pass.ipynb", "10_real_data.ipynb"]
N_LESSONS = len(list((ROOT / "notebooks").glob("*.ipynb")))

pytestmark = pytest.mark.slow


def readme_block() -> str:
    """The README's ten-line API block."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Ten lines of the API", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def sh(cmd, cwd, env, timeout=600):
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{cmd}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv python, its bin directory, a work directory outside the source tree, an environment)."""
    base = tmp_path_factory.mktemp("wheel")
    assert ROOT not in base.parents
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MOCAPTUTOR_DATA", "PYTHONHOME")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    # build from a clean copy, so nothing of an earlier build in the tree gets in
    src = base / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", "build", "dist", "*.egg-info", "artifacts", "__pycache__", ".ipynb_checkpoints",
        ".pytest_cache", ".hypothesis", "mocaptutor-lessons"))
    dist = base / "dist"
    sh([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", dist, src], cwd=base, env=env)
    (wheel,) = dist.glob("mocaptutor-*.whl")
    venv = base / "venv"
    # no pip of its own: the machine's pip, run by the environment's python, installs into it
    sh([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", venv], cwd=base, env=env)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    py = bindir / ("python.exe" if os.name == "nt" else "python")
    sh([py, "-m", "pip", "install", "-q", "--no-index", "--no-deps", "--force-reinstall", wheel], cwd=base, env=env)
    env["PATH"] = str(bindir) + os.pathsep + env.get("PATH", "")
    env["VIRTUAL_ENV"] = str(venv)
    work = base / "work"
    work.mkdir()
    return py, bindir, work, env, wheel, venv


def test_the_wheel_carries_data_and_lessons_and_stays_small(installed):
    *_, wheel, _ = installed
    size = wheel.stat().st_size
    print(f"\nwheel {wheel.name}: {size / 1e6:.2f} MB")
    assert size < 10e6
    names = zipfile.ZipFile(wheel).namelist()
    data = ROOT / "data"
    want = {f"mocaptutor/_data/{p.relative_to(data).as_posix()}" for p in data.rglob("*") if p.is_file()
            and not any(part.startswith(".") or part == "__pycache__" for part in p.relative_to(data).parts)}
    want |= {f"mocaptutor/_notebooks/{p.name}" for p in (ROOT / "notebooks").glob("*.ipynb")}
    assert want <= set(names), sorted(want - set(names))
    assert any(n.endswith("licenses/BTKData_Copyright.txt") for n in names)
    assert "mocaptutor/widgets/js/editor.js" in names  # the script lab's editor (package data)
    assert not any(n.startswith("mocaptutor/_notebooks/") and not n.endswith(".ipynb") for n in names)


def test_it_is_the_environments_copy(installed):
    py, _, work, env, _, venv = installed
    r = sh([py, "-c", "import mocaptutor as mt; print(mt.__file__); print(mt.paths.data_dir()); "
            "print(mt.paths.notebooks_dir())"], cwd=work, env=env)
    for line in r.stdout.split():
        assert Path(line).resolve().is_relative_to(venv.resolve()), r.stdout
        assert not Path(line).resolve().is_relative_to(ROOT)


def test_every_lesson_module_imports_there(installed):
    """The lessons' checkers read their notebooks through the package, so they import anywhere."""
    py, _, work, env, _, venv = installed
    code = ("import importlib, pkgutil, mocaptutor.lessons as L\n"
            "names = [m.name for m in pkgutil.iter_modules(L.__path__) if m.name.startswith('nb')]\n"
            "for n in names: importlib.import_module('mocaptutor.lessons.' + n)\n"
            "print(len(names), L.__file__)")
    r = sh([py, "-c", code], cwd=work, env=env)
    n, where = r.stdout.split()
    assert int(n) >= 12 and Path(where).resolve().is_relative_to(venv.resolve())


def test_the_readme_block_runs(installed):
    py, _, work, env, *_ = installed
    block = readme_block()
    assert len([l for l in block.splitlines() if l.strip()]) == 10
    r = sh([py, "-c", "import mocaptutor; assert 'site-packages' in mocaptutor.__file__\n" + block], cwd=work, env=env)
    assert "Traceback" not in r.stderr and "chapter_leg.mcs:28:28: trailing ',' is book punctuation" in r.stdout


def test_run_a_shipped_script_on_a_shipped_trial(installed):
    py, bindir, work, env, _, venv = installed
    r = sh([bindir / "mocaptutor", "run", "chapter_leg", "walk", "-o", "out.bvh"], cwd=work, env=env)
    assert "using the shipped script" in r.stderr and str(venv) in r.stderr
    assert (work / "out.bvh").read_text().startswith("HIERARCHY")


def test_lessons_copied_and_notebooks_run_from_there(installed):
    py, bindir, work, env, _, venv = installed
    d = work / "course"
    r = sh([bindir / "mocaptutor", "lessons", d, "--no-launch"], cwd=work, env=env)
    assert f"copied {N_LESSONS} lessons" in r.stderr
    r = sh([bindir / "mocaptutor", "lessons", d, "--no-launch"], cwd=work, env=env)
    assert f"{N_LESSONS} lessons as shipped" in r.stderr
    # which mocaptutor a kernel started from here imports
    probe = {"cells": [{"cell_type": "code", "execution_count": None, "id": "probe", "metadata": {}, "outputs": [],
                        "source": "import mocaptutor, sys\nprint(mocaptutor.__file__)\nprint(mocaptutor.paths.data_dir())"}],
             "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    (d / "probe.ipynb").write_text(json.dumps(probe))
    out = d / "executed"
    sh([py, "-m", "nbconvert", "--to", "notebook", "--execute", "--output-dir", out,
        "--ExecutePreprocessor.timeout=300", "probe.ipynb", *LESSONS], cwd=d, env=env, timeout=900)
    printed = json.loads((out / "probe.ipynb").read_text())["cells"][0]["outputs"][0]["text"]
    for line in "".join(printed).split():
        assert Path(line).resolve().is_relative_to(venv.resolve()), printed
    for name in LESSONS:
        nb = json.loads((out / name).read_text())
        errors = [o for c in nb["cells"] for o in c.get("outputs", []) if o.get("output_type") == "error"]
        assert not errors and any(c.get("outputs") for c in nb["cells"]), name
