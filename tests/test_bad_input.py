"""Bad input that used to get through: one test per case, each with the smallest input.

None of them may end in a signal (a crash in ezc3d), a traceback or exit status 4 (internal
error). The C3D cases run the command in a subprocess, so that a segfault is seen, not fatal.
"""
from __future__ import annotations

import math
import os
import signal
import stat
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor import cli
from mocaptutor.errors import DataError, ScriptError
from mocaptutor.io.c3d import read_c3d, write_trial
from mocaptutor.io.safe import atomic_output, write_text
from mocaptutor.trial import Event

from c3d_bytes import param_offsets

ROOT = Path(__file__).resolve().parents[1]
CAL = ROOT / "data" / "real" / "btk_pig_lowerbody" / "PiG_Calibration3_FF.c3d"
LEG = ROOT / "data" / "scripts" / "chapter_leg.mcs"
STRAIGHT = ROOT / "data" / "synthetic" / "straight_leg.c3d"
WALK = ROOT / "data" / "synthetic" / "walk.c3d"


def command(*argv, env=None):
    """``mocaptutor ARGV`` in a subprocess: (returncode, stderr)."""
    r = subprocess.run([sys.executable, "-c", "import sys; from mocaptutor.cli import main; sys.exit(main())",
                        *map(str, argv)], capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    return r.returncode, r.stderr


def clean_exit(code, err, want):
    assert code >= 0, f"ended by signal {-code}"
    assert "Traceback" not in err and code != 4, err
    assert code == want, (code, err)


def run_cli(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- crashes in ezc3d

def test_point_labels_with_0_dimensions(tmp_path):
    b = bytearray(CAL.read_bytes())
    b[param_offsets(bytes(b))[("POINT", "LABELS")][0] + 1] = 0  # one byte: the number of dimensions
    (tmp_path / "labels0.c3d").write_bytes(b)
    code, err = command("info", tmp_path / "labels0.c3d")
    clean_exit(code, err, 3)
    assert "POINT:LABELS is text with 0 dimensions" in err


def test_point_used_stored_as_char(tmp_path):
    b = bytearray(CAL.read_bytes())
    b[param_offsets(bytes(b))[("POINT", "USED")][0]] = 0xFF  # one byte: the type, -1 = char
    (tmp_path / "usedchar.c3d").write_bytes(b)
    code, err = command("info", tmp_path / "usedchar.c3d")
    clean_exit(code, err, 3)
    assert "POINT:USED" in err and "text" in err


# --------------------------------------------------------------------------- event times

@pytest.mark.parametrize("time", [math.nan, math.inf])
def test_event_time_not_finite_in_info(tmp_path, time):
    t = mt.Trial.from_arrays({"A": np.ones((2, 3))}, rate=100.0, events=[Event("Foot Strike", time, "Left")])
    write_trial(t, tmp_path / "ev.c3d")
    code, err = command("info", tmp_path / "ev.c3d")
    clean_exit(code, err, 0)
    r = subprocess.run([sys.executable, "-c", "import sys; from mocaptutor.cli import main; sys.exit(main())",
                        "info", str(tmp_path / "ev.c3d")], capture_output=True, text=True, cwd=ROOT)
    assert "time is not a finite number" in r.stdout and "Foot Strike" in r.stdout


# --------------------------------------------------------------------------- tolerances

def test_tol_nan_zero_negative_are_refused(capsys, tmp_path):
    for bad in ("nan", "0", "-0.001"):
        with pytest.raises(SystemExit) as e:
            cli.main(["run", str(LEG), str(STRAIGHT), "-o", str(tmp_path / "x.csv"), "--tol", bad])
        assert e.value.code == 2
        assert "--tol" in capsys.readouterr().err
    with pytest.raises(ScriptError, match="tol= must be a sine"):
        mt.parse_script("units in\nposition a RHIP LHIP .5\norient a RKNE y+ LHIP x+ tol=0\n")
    with pytest.raises(ScriptError, match="tol= must be a sine"):
        mt.parse_script("singular flag tol=-1\n")
    with pytest.raises(ValueError, match="must be a sine"):
        mt.run(mt.load_script(LEG), read_c3d(STRAIGHT), tol=float("nan"))
    # and the straight knee stays undefined, not a number
    r = mt.run(mt.load_script(LEG), read_c3d(STRAIGHT))
    assert np.isnan(r.angles("rknee")[r.singular("rknee")]).all() and r.singular("rknee").any()


# --------------------------------------------------------------------------- synth options

@pytest.mark.parametrize("option", [("--rate", "inf"), ("--seconds", "nan"), ("--seconds", "inf"),
                                    ("--seed", "-1"), ("--noise-mm", "nan")])
def test_synth_options_are_refused(capsys, tmp_path, option):
    with pytest.raises(SystemExit) as e:
        cli.main(["synth", "walk", "-o", str(tmp_path / "w.c3d"), *option])
    assert e.value.code == 2 and option[0] in capsys.readouterr().err
    assert not (tmp_path / "w.c3d").exists()


def test_synth_memory_is_estimated_before_it_starts(tmp_path):
    env = dict(os.environ, MOCAPTUTOR_MEMORY_LIMIT_MB="1")
    code, err = command("synth", "walk", "-o", tmp_path / "w.c3d", "--seconds", "1", env=env)
    clean_exit(code, err, 3)
    assert "would need about 3.8 MB of memory, more than the limit of 1.0 MB" in err
    with pytest.raises(ValueError):
        mt.synth.perform("walk", seconds=float("nan"))


@pytest.mark.parametrize("option", [("--scale", "nan"), ("--axis-length", "nan"), ("--axis-length", "-1")])
def test_run_output_options_are_refused(capsys, tmp_path, option):
    out = tmp_path / ("x.bvh" if option[0] == "--scale" else "x.c3d")
    with pytest.raises(SystemExit) as e:
        cli.main(["run", str(LEG), str(WALK), "-o", str(out), *option])
    assert e.value.code == 2 and option[0] in capsys.readouterr().err
    assert not out.exists()


# --------------------------------------------------------------------------- big scripts

def test_20000_joint_lines_parse():
    """Linear in the number of joints (``python -m benchmarks.big_scripts`` prints the times)."""
    n = 20_000
    text = "joint j0\n" + "".join(f"joint j{i} j{i - 1}\n" for i in range(1, n))
    s = mt.parse_script(text)
    assert len(s.joints) == n and s.joints[-1].parent == f"j{n - 2}"
    with pytest.raises(ScriptError, match="form a loop"):
        mt.parse_script("joint a c\njoint b a\njoint c b\n")


def test_50000_position_lines_are_refused_before_the_run(monkeypatch):
    monkeypatch.setenv("MOCAPTUTOR_MEMORY_LIMIT_MB", "100")
    n = 50_000
    text = "position p0 A B 0.5\n" + "".join(f"position p{i} p{i - 1} B 0.5\n" for i in range(1, n))
    script = mt.parse_script(text, source="big.mcs")
    trial = mt.Trial.from_arrays({"A": np.zeros((1000, 3)), "B": np.ones((1000, 3))})
    with pytest.raises(DataError, match=r"running big.mcs \(50000 commands\) over 1000 frames would need "
                                        r"about 6\.8 GB of memory, more than the limit of 100\.0 MB"):
        mt.run(script, trial)


# --------------------------------------------------------------------------- writes

def test_a_killed_write_leaves_a_temporary_that_the_next_write_removes(tmp_path):
    out = tmp_path / "a.txt"
    code = ("import os, signal\nfrom mocaptutor.io.safe import atomic_output\n"
            f"with atomic_output({str(out)!r}) as tmp:\n"
            "    open(tmp, 'w').write('half')\n"
            "    os.kill(os.getpid(), signal.SIGKILL)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT)
    assert r.returncode == -signal.SIGKILL
    left = [p.name for p in tmp_path.iterdir()]
    assert len(left) == 1 and left[0].startswith(".a.txt.mocaptutor-"), left
    write_text(out, "whole\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"] and out.read_text() == "whole\n"


def test_a_read_only_destination_is_not_replaced(tmp_path):
    out = tmp_path / "a.txt"
    out.write_text("keep")
    out.chmod(0o444)
    with pytest.raises(DataError, match="read-only"):
        write_text(out, "new")
    assert out.read_text() == "keep" and stat.S_IMODE(out.stat().st_mode) == 0o444
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]
    other = tmp_path / "b.txt"
    other.write_text("old")
    other.chmod(0o640)
    write_text(other, "new")
    assert other.read_text() == "new" and stat.S_IMODE(other.stat().st_mode) == 0o640


# --------------------------------------------------------------------------- reading

def test_a_0_frame_trial_is_an_error(tmp_path):
    write_trial(mt.Trial.from_arrays({"A": np.ones((1, 3))}), tmp_path / "one.c3d")
    b = bytearray((tmp_path / "one.c3d").read_bytes())
    first = struct.unpack("<H", b[6:8])[0]
    b[8:10] = struct.pack("<H", first - 1)  # header: last frame before the first
    end = param_offsets(bytes(b)).get(("TRIAL", "ACTUAL_END_FIELD"))
    if end is not None:
        b[end[3]: end[3] + 4] = struct.pack("<2H", 0, 0)
    (tmp_path / "zero.c3d").write_bytes(b)
    code, err = command("info", tmp_path / "zero.c3d")
    clean_exit(code, err, 3)
    assert "0 frames" in err


def test_non_utf8_labels_are_latin1_not_surrogates(tmp_path):
    src = CAL.read_bytes()
    i = src.find(b"LASI")
    b = bytearray(src)
    b[i + 1] = 0xE9  # 'é' in Latin-1, not UTF-8
    (tmp_path / "latin.c3d").write_bytes(b)
    t = read_c3d(tmp_path / "latin.c3d")
    assert "LéSI" in t.markers
    for name in t.markers:
        name.encode("utf-8")  # no surrogates


def test_a_utf8_bom_in_a_script_is_accepted(tmp_path, capsys):
    p = tmp_path / "bom.mcs"
    p.write_bytes(b"\xef\xbb\xbfunits in\nposition root RHIP LHIP .5\n")
    s = mt.load_script(p)
    assert s.units == "in" and len(s.commands) == 1
    code, out, _ = run_cli(capsys, "check", p, "--trial", WALK)
    assert (code, out) == (0, "")


def test_big_scripts_benchmark_prints_its_figures(capsys):
    from benchmarks.big_scripts import main

    assert main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "| joint | 5,000 |" in out and "| position | 12,500 |" in out and "needs about 6.8 GB" in out


def test_a_run_without_trace_is_estimated_by_the_markers_it_keeps(monkeypatch):
    # 2,000 moves of one marker over 1,000 frames: a trace keeps 2,000 markers (about 280 MB),
    # a run without one keeps the last (well under the limit)
    monkeypatch.setenv("MOCAPTUTOR_MEMORY_LIMIT_MB", "100")
    text = "position p A B 0.5\n" + "move p 0 0 1\n" * 2_000
    script = mt.parse_script(text, source="moves.mcs")
    trial = mt.Trial.from_arrays({"A": np.zeros((1000, 3)), "B": np.ones((1000, 3))})
    with pytest.raises(DataError, match=r"running moves.mcs \(2001 commands\) over 1000 frames would need"):
        mt.run(script, trial)
    result = mt.run(script, trial, trace=False)
    assert np.allclose(result.position("p")[:, 2], 0.5 + 2_000)
