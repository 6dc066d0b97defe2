"""The shipped synthetic trials are up to date, small, and the command line works."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mocaptutor.synth import load
from mocaptutor.synth.__main__ import main
from mocaptutor.synth.dataset import DATASET, compare, generate

DATA = Path(__file__).resolve().parents[1] / "data" / "synthetic"


def test_every_motion_has_a_file():
    from mocaptutor.synth import MOTIONS

    assert {kw["motion"] for kw in DATASET.values()} == set(MOTIONS)


@pytest.mark.parametrize("fname", sorted(DATASET))
def test_shipped_file_is_small_and_up_to_date(fname, tmp_path):
    mine = DATA / fname
    assert mine.is_file(), f"run: python -m mocaptutor.synth generate data/synthetic"
    assert mine.stat().st_size < 1_000_000
    (fresh,) = generate(tmp_path, names=[fname])
    assert compare(mine, fresh) == [], "run: python -m mocaptutor.synth generate data/synthetic"


def test_compare_notices_a_difference(tmp_path):
    from mocaptutor.synth import perform

    a, b = tmp_path / "a.c3d", tmp_path / "b.c3d"
    perform("walk", seconds=0.3, rate=50, seed=1).save(a)
    perform("walk", seconds=0.3, rate=50, seed=2).save(b)
    diffs = compare(a, b)
    assert "settings differ" in diffs and any(d.startswith("marker") for d in diffs)


def test_cli_make_and_script(tmp_path, capsys):
    out = tmp_path / "w.c3d"
    assert main(["make", "squat", "-o", str(out), "--seconds", "0.5", "--rate", "50", "--noise-mm", "1",
                 "--seed", "4", "--markers", "cluster"]) == 0
    p = load(out)
    assert p.settings["motion"] == "squat" and p.settings["noise_mm"] == 1.0 and p.trial.n_frames == 25
    assert "PELA" in p.trial.markers
    capsys.readouterr()
    assert main(["script"]) == 0
    assert capsys.readouterr().out == (DATA.parent / "scripts" / "cluster_exact.mcs").read_text()


def test_module_runs_as_a_program(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(DATA.parents[1]))
    r = subprocess.run([sys.executable, "-m", "mocaptutor.synth", "make", "walk", "-o", str(tmp_path / "x.c3d"),
                        "--seconds", "0.2", "--rate", "50"], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "x.c3d").is_file()
