"""The mocaptutor command: every sub-command, every exit code, each class of error message."""
from __future__ import annotations

import argparse
import hashlib
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor import cli
from mocaptutor.io.c3d import read_c3d, result_points

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "data" / "scripts"
LEG = SCRIPTS / "chapter_leg.mcs"
WALK = ROOT / "data" / "synthetic" / "walk.c3d"
SQUAT = ROOT / "data" / "synthetic" / "squat.c3d"
STRAIGHT = ROOT / "data" / "synthetic" / "straight_leg.c3d"
PIG = ROOT / "data" / "real" / "btk_pig_lowerbody"
CMU = ROOT / "data" / "real" / "cmu_39" / "39_01.c3d"
REAL = sorted((ROOT / "data" / "real").glob("*/*.c3d"))
#: a script that runs on each real trial
REAL_SCRIPT = {p: SCRIPTS / ("chapter_on_cmu.mcs" if p == CMU else "chapter_on_pig_markers.mcs") for p in REAL}


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def sha(p):
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


def one_error_line(err):
    lines = [l for l in err.splitlines() if l.strip()]
    assert len(lines) == 1 and lines[0].startswith("mocaptutor: error: "), err
    assert "Traceback" not in err
    return lines[0]


# --------------------------------------------------------------------------- help, version


def test_help_has_examples_and_exit_codes(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "examples:" in out and "mocaptutor run" in out and "exit status" in out
    for cmd in ("run", "check", "info", "synth"):
        with pytest.raises(SystemExit):
            cli.main([cmd, "--help"])
        assert "usage: mocaptutor " + cmd in capsys.readouterr().out


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"mocaptutor {mt.__version__}"


def test_entry_point_subprocess():
    p = subprocess.run([sys.executable, "-m", "mocaptutor.cli", "--version"], capture_output=True, text=True)
    assert p.returncode == 0 and "mocaptutor" in p.stdout


# --------------------------------------------------------------------------- exit 2: usage


@pytest.mark.parametrize(
    "argv, pattern",
    [
        ([], "required"),
        (["frobnicate"], "invalid choice"),
        (["run", LEG, WALK], "-o/--output"),
        (["run", LEG, WALK, "-o", "x.c3d", "--param", "thigh"], "NAME=VALUE"),
        (["run", LEG, WALK, "-o", "x.c3d", "--param", "thigh=long"], "must be a number"),
        (["run", LEG, WALK, "-o", "x.c3d", "--singular", "maybe"], "invalid choice"),
    ],
)
def test_argparse_usage_errors_exit_2(capsys, argv, pattern):
    with pytest.raises(SystemExit) as e:
        cli.main([str(a) for a in argv])
    assert e.value.code == 2
    assert pattern in capsys.readouterr().err


def test_usage_errors_found_later_exit_2(capsys, tmp_path):
    code, _, err = run(capsys, "run", LEG, WALK, "-o", tmp_path / "x.c3d", "--param", "femur=3")
    assert code == 2 and "no parameter femur" in one_error_line(err) and "thigh" in err
    code, _, err = run(capsys, "run", LEG, WALK, "-o", tmp_path / "x.txt")
    assert code == 2 and ".c3d, .bvh or .csv" in one_error_line(err)
    code, _, err = run(capsys, "run", LEG, WALK, "-o", tmp_path / "x.c3d", "--format", "csv")
    assert code == 2 and "does not match" in one_error_line(err)
    code, _, err = run(capsys, "run", tmp_path / "none.mcs", WALK, "-o", tmp_path / "x.c3d")
    assert code == 2 and "no such script" in one_error_line(err)
    code, _, err = run(capsys, "run", LEG, WALK, "-o", tmp_path / "x.bvh", "--order", "XXY")
    assert code == 2 and "permutation" in one_error_line(err)
    code, _, err = run(capsys, "synth", "moonwalk", "-o", tmp_path / "m.c3d")
    assert code == 2 and "unknown motion" in one_error_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- exit 2: script errors


def test_script_syntax_error_exit_2(capsys, tmp_path):
    bad = tmp_path / "bad.mcs"
    bad.write_text("units in\nposition root RHIP\n")
    code, _, err = run(capsys, "run", bad, WALK, "-o", tmp_path / "x.c3d")
    line = one_error_line(err)
    assert code == 2 and f"{bad}:2:" in line
    assert not (tmp_path / "x.c3d").exists()


def test_singular_error_policy_exit_3(capsys, tmp_path):
    # undefined frames are a data condition: the same exit status as --fill report
    code, _, err = run(capsys, "run", LEG, STRAIGHT, "-o", tmp_path / "x.c3d", "--singular", "error")
    line = one_error_line(err)
    assert code == 3 and f"{LEG}:35:1: orient is singular" in line and "first at frame" in line
    assert not (tmp_path / "x.c3d").exists()


def test_missing_marker_is_a_script_error(capsys, tmp_path):
    code, _, err = run(capsys, "run", LEG, CMU, "-o", tmp_path / "x.c3d")
    assert code == 2 and "RHIP" in one_error_line(err)


# --------------------------------------------------------------------------- exit 3: data errors


def test_data_errors_exit_3(capsys, tmp_path):
    code, _, err = run(capsys, "info", tmp_path / "nope.c3d")
    assert code == 3 and "no such file" in one_error_line(err)
    empty = tmp_path / "empty.c3d"
    empty.write_bytes(b"")
    code, _, err = run(capsys, "info", empty)
    assert code == 3 and "empty" in one_error_line(err)
    code, _, err = run(capsys, "run", LEG, empty, "-o", tmp_path / "x.c3d")
    assert code == 3 and "empty" in one_error_line(err)
    code, _, err = run(capsys, "check", LEG, "--trial", empty)
    assert code == 3 and "empty" in one_error_line(err)
    code, _, err = run(capsys, "info", tmp_path / "walk.trc")
    assert code == 3


def test_output_equal_to_input_is_refused(capsys, tmp_path):
    src = tmp_path / "walk.c3d"
    shutil.copy(WALK, src)
    before = sha(src)
    code, _, err = run(capsys, "run", LEG, src, "-o", src)
    assert code == 3 and "refusing to overwrite" in one_error_line(err)
    code, _, err = run(capsys, "run", LEG, src, "-o", tmp_path / "sub" / ".." / "walk.c3d")
    assert code == 3
    assert sha(src) == before
    # and the script itself
    code, _, err = run(capsys, "run", LEG, src, "-o", LEG)
    assert code == 2  # .mcs is no output format


def test_skeleton_missing_for_bvh_exit_3(capsys, tmp_path):
    # (pig_lowerbody.mcs now has a skeleton: a script without joint lines stands in for it)
    bare = tmp_path / "bare.mcs"
    bare.write_text("units mm\nposition PELVIS RASI LASI 0.5\n")
    code, _, err = run(capsys, "run", bare, PIG / "PiG_Motion3_FF.c3d", "-o", tmp_path / "x.bvh")
    assert code == 3 and "no joints" in one_error_line(err)
    assert one_error_line(err).startswith(f"mocaptutor: error: {bare}: the script declares no joints")


def test_pig_script_exports_to_bvh(capsys, tmp_path):
    code, _, err = run(capsys, "-q", "run", SCRIPTS / "pig_lowerbody.mcs", PIG / "PiG_Motion3_FF.c3d",
                       "-o", tmp_path / "x.bvh", "--up", "z")
    assert code == 0, err
    text = (tmp_path / "x.bvh").read_text()
    assert "ROOT PELVIS" in text and "JOINT LFOOTJ" in text and "Frames: 293" in text


def test_corrupt_files_through_the_cli(tmp_path):
    src = (PIG / "PiG_Calibration3_FF.c3d").read_bytes()
    rng = np.random.default_rng(7)
    cases = [src[:300], src[: len(src) // 2], src[:-1], rng.bytes(3000), b"\x02\x50" + rng.bytes(5000)]
    for i, b in enumerate(cases):
        p = tmp_path / f"c{i}.c3d"
        p.write_bytes(b)
        r = subprocess.run([sys.executable, "-m", "mocaptutor.cli", "info", str(p)], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 3, (i, r.stderr)
        assert r.stderr.startswith("mocaptutor: error: ") and len(r.stderr.strip().splitlines()) == 1


# --------------------------------------------------------------------------- exit 4 and --debug


def test_internal_error_exit_4_and_debug_traceback(capsys, monkeypatch):
    def boom(args):
        raise ZeroDivisionError("bug")

    monkeypatch.setattr(cli, "cmd_info", boom)
    code, _, err = run(capsys, "info", WALK)
    assert code == 4 and "internal error: ZeroDivisionError: bug" in one_error_line(err)
    code, _, err = run(capsys, "--debug", "info", WALK)
    assert code == 4 and "Traceback" in err
    code, _, err = run(capsys, "info", tmp := WALK.parent / "nope.c3d", "--debug")
    assert code == 4  # still the monkeypatched command


# --------------------------------------------------------------------------- check


def test_check_findings_exit_1(capsys):
    code, out, _ = run(capsys, "check", LEG, "--strict")
    assert code == 1
    assert run(capsys, "check", LEG)[:2] == (0, out)  # warnings alone: listed, exit 0
    lines = out.splitlines()
    assert lines and all(l.startswith(f"{LEG}:") for l in lines)
    assert any("book punctuation" in l for l in lines)
    import re

    assert all(re.match(rf"{re.escape(str(LEG))}:\d+:\d+: (warning|error): ", l) for l in lines)


def test_check_missing_markers_and_syntax(capsys, tmp_path):
    code, out, _ = run(capsys, "check", LEG, "--trial", CMU)
    assert code == 1 and "the trial has no marker 'RHIP'" in out
    bad = tmp_path / "bad.mcs"
    bad.write_text("units in\norient root RHIP q+ LBAK z+\n")
    code, out, _ = run(capsys, "check", bad)
    assert code == 1 and out.startswith(f"{bad}:2:") and "error" in out


def test_check_clean_script_exit_0(capsys, tmp_path):
    good = tmp_path / "good.mcs"
    good.write_text("units in\nparam w 6\nposition root RHIP LHIP .5\nmove root w 0 0\n")
    code, out, err = run(capsys, "check", good, "--trial", WALK)
    assert (code, out) == (0, "")
    code, _, err = run(capsys, "check", tmp_path / "nope.mcs")
    assert code == 2 and "no such script" in one_error_line(err)


# --------------------------------------------------------------------------- info


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_info_on_real_trials(capsys, path):
    code, out, _ = run(capsys, "info", path)
    t = read_c3d(path)
    assert code == 0
    assert f"frames:      {t.n_frames}" in out and f"rate:        {t.rate:g} Hz" in out
    assert "units:       mm" in out and f"markers:     {len(t.markers)}" in out
    if path.name.startswith("PiG"):
        assert "InterAsisDistance = 245.2" in out and "LKneeAnglesV" in out
    if path.name.startswith("PiG_Motion"):
        assert "events:      12" in out and "Foot Strike" in out
    if path == CMU:
        assert "prefix:      SteveWalk:" in out


# --------------------------------------------------------------------------- run


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_run_on_real_trials(capsys, tmp_path, path):
    before = sha(path)
    for ext in (".c3d", ".bvh", ".csv"):
        out = tmp_path / f"o{ext}"
        code, _, err = run(capsys, "-q", "run", REAL_SCRIPT[path], path, "-o", out)
        assert code == 0, err
        assert out.stat().st_size > 0
    assert sha(path) == before
    back = read_c3d(tmp_path / "o.c3d")
    assert back.n_frames == read_c3d(path).n_frames


def test_run_c3d_round_trip_with_two_readers(capsys, tmp_path):
    import c3d
    import ezc3d

    src = tmp_path / "walk.c3d"
    shutil.copy(WALK, src)
    before = sha(src)
    out = tmp_path / "out.c3d"
    code, _, err = run(capsys, "run", LEG, src, "-o", out, "--param", "thigh=16")
    assert code == 0, err
    assert sha(src) == before
    result = mt.run(mt.load_script(LEG), read_c3d(src), params={"thigh": 16.0})
    pts, ang, _ = result_points(result)

    e = ezc3d.c3d(str(out))
    labels = [s.strip() for s in e["parameters"]["POINT"]["LABELS"]["value"]]
    # the output keeps the input's units (mm); the script's are inches
    assert e["parameters"]["POINT"]["UNITS"]["value"] == ["mm"]
    data = e["data"]["points"]
    angles_group = [s.strip() for s in e["parameters"]["POINT"]["ANGLES"]["value"]]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with open(out, "rb") as f:
            r = c3d.Reader(f)
            c_labels = [s.strip() for s in r.point_labels]
            c_frames = np.array([p[:, :3] for _, p, _ in r.read_frames()])
    assert c_labels == labels
    for k, v in {**pts, **ang}.items():
        i = labels.index(k)
        s = 1 / 25.4 if k in pts else 1.0  # points to inches; angles are degrees
        np.testing.assert_allclose(data[:3, i, :].T * s, v, rtol=2e-7, atol=1e-4, equal_nan=True)
        ok = ~np.isnan(v).any(axis=1)
        np.testing.assert_allclose(c_frames[ok, i, :] * s, v[ok], rtol=2e-7, atol=1e-4)
    assert {f"{j.name}_angles" for j in result.joints} <= set(angles_group)
    for n in result.names:
        if n != "root":
            assert f"{n}_X" in labels
    # --param reached the script: the knee is 16 in below the hip
    d = np.linalg.norm(data[:3, labels.index("rknee"), :] - data[:3, labels.index("rhips"), :], axis=0) / 25.4
    assert np.allclose(d, 15.0, atol=1e-4) or np.allclose(d, 16.0, atol=1e-4)


def test_run_batch_to_directory_with_progress(capsys, tmp_path):
    outdir = tmp_path / "res"
    code, _, err = run(capsys, "run", LEG, WALK, SQUAT, "-o", outdir, "--format", "bvh")
    assert code == 0, err
    # the trials' results and the batch's summary table
    assert sorted(p.name for p in outdir.iterdir()) == ["squat-chapter_leg.bvh", "summary.csv", "walk-chapter_leg.bvh"]
    assert "2/2" in err  # tqdm's bar
    code, _, err = run(capsys, "-q", "run", LEG, WALK, SQUAT, "-o", tmp_path / "res2", "--format", "csv")
    assert code == 0 and err == ""
    code, _, err = run(capsys, "run", LEG, WALK, WALK, "-o", tmp_path / "res3")
    assert code == 2 and "same output" in one_error_line(err)


def test_run_batch_continues_after_a_bad_trial(capsys, tmp_path):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"nonsense")
    code, _, err = run(capsys, "-q", "run", LEG, bad, WALK, "-o", tmp_path / "res")
    assert code == 3 and "bad.c3d" in err
    assert (tmp_path / "res" / "walk-chapter_leg.c3d").is_file()


def test_run_reports_singular_frames_and_bvh_fill(capsys, tmp_path):
    code, _, err = run(capsys, "run", LEG, STRAIGHT, "-o", tmp_path / "s.c3d")
    assert code == 0 and "singular" in err
    code, _, err = run(capsys, "-q", "run", LEG, STRAIGHT, "-o", tmp_path / "s.bvh", "--fill", "report")
    assert code == 3 and "undefined" in one_error_line(err)
    code, _, _ = run(capsys, "-q", "run", LEG, STRAIGHT, "-o", tmp_path / "s.bvh", "--fill", "interpolate")
    assert code == 0


# --------------------------------------------------------------------------- synth


def test_synth(capsys, tmp_path):
    out = tmp_path / "w.c3d"
    code, _, err = run(capsys, "synth", "walk", "-o", out, "--seconds", "0.5", "--rate", "60")
    assert code == 0, err
    t = read_c3d(out)
    assert t.n_frames == 30 and t.rate == 60
    code, _, err = run(capsys, "synth", "walk", "-o", tmp_path / "w.txt")
    assert code == 2


def test_synth_not_available(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "mocaptutor.synth.perform", None)
    code, _, err = run(capsys, "synth", "walk", "-o", tmp_path / "w.c3d")
    assert code == 3 and "not available" in one_error_line(err)


def test_a_new_subcommand_is_one_function(capsys, monkeypatch):
    monkeypatch.setattr(cli, "_SUBCOMMANDS", list(cli._SUBCOMMANDS))

    @cli.subcommand
    def add_hello(sub):
        sub.add_parser("hello", help="say hello")
        return lambda args: print("hello") or 0

    code, out, _ = run(capsys, "hello")
    assert code == 0 and out == "hello\n"


# --------------------------------------------------------------------------- calibrate


def test_calibrate_says_when_the_trial_is_not_in_the_known_pose(capsys, tmp_path):
    # a Vicon static trial is not the chapter script's zero pose: the fit ends 49 deg off
    out = tmp_path / "f.mcs"
    code, so, se = run(capsys, "calibrate", SCRIPTS / "chapter_on_pig_markers.mcs", PIG / "PiG_Calibration3_FF.c3d",
                       "--known", "zero", "--free", "lkneeoff", "-o", out)
    assert code == 0 and out.exists()
    warning = [ln for ln in se.splitlines() if ln.startswith("warning:")]
    assert len(warning) == 1 and "deg RMS" in warning[0] and "--known" in warning[0]
    assert "not to be trusted" in warning[0]
    # a fit that reaches its pose says nothing of the kind
    code, so, se = run(capsys, "calibrate", SCRIPTS / "full_body.mcs", ROOT / "data" / "synthetic" / "calibration.c3d",
                       "--known", "truth", "--free", "knee_offset", "-o", tmp_path / "g.mcs")
    assert code == 0 and "warning:" not in se


def test_calibrate_command_writes_a_fitted_script(capsys, tmp_path):
    cal = ROOT / "data" / "synthetic" / "calibration.c3d"
    before = sha(cal)
    out = tmp_path / "fitted.mcs"
    code, so, se = run(capsys, "calibrate", SCRIPTS / "full_body.mcs", cal, "--known", "truth",
                       "--free", "root_tilt", "knee_offset", "--param", "knee_offset=2.4", "-q", "-o", out)
    assert code == 0, se
    fitted = mt.load_script(out)
    assert abs(fitted.params["knee_offset"] - 2.0) < 1e-3 and abs(fitted.params["root_tilt"] - 45) < 1e-2
    assert "calibration" in out.read_text().splitlines()[0]
    assert sha(cal) == before
    code, so, se = run(capsys, "calibrate", out, cal, "--free", "thigh", "-o", out)
    assert code == 3 and "input" in one_error_line(se)


def test_calibrate_help_is_plain_text_and_every_synth_option_has_help(capsys):
    with pytest.raises(SystemExit):
        cli.main(["calibrate", "--help"])
    out = capsys.readouterr().out
    assert "``" not in out and ":func:" not in out and "pose (default)" in out
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for action in sub.choices["synth"]._actions:
        assert action.help, action.dest


def test_several_trials_to_one_file_makes_no_directory(capsys, tmp_path):
    out = tmp_path / "single.bvh"
    code, _, err = run(capsys, "run", LEG, WALK, STRAIGHT, "-o", out)
    assert code == 2 and "cannot go to one .bvh file" in one_error_line(err)
    assert not out.exists()


def test_messages_have_no_script_placeholder(capsys, tmp_path):
    code, _, err = run(capsys, "calibrate", tmp_path / "nope.mcs", WALK, "-o", tmp_path / "f.mcs")
    assert code == 2 and "<script>" not in err and f"{tmp_path / 'nope.mcs'}: no such script file" in err


# --------------------------------------------------------------------------- shipped names, batches


def test_shipped_script_and_trial_by_name(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "run", "chapter_leg", "walk", "-o", "out.bvh")
    assert code == 0, err
    assert f"chapter_leg: no such file here; using the shipped script {LEG}" in err
    assert f"walk: no such file here; using the shipped trial {WALK}" in err
    assert "walk: 220 frames, 0 undefined, 0 singular -> out.bvh" in err
    ref = tmp_path / "ref.bvh"
    assert run(capsys, "-q", "run", LEG, WALK, "-o", ref)[0] == 0
    assert (tmp_path / "out.bvh").read_bytes() == ref.read_bytes()
    code, out, err = run(capsys, "info", "39_01")
    assert code == 0 and f"file:        {CMU}" in out and "shipped trial" in err
    code, out, err = run(capsys, "check", "chapter_leg", "--trial", "walk")
    assert code == 0 and out.startswith(f"{LEG}:") and ": warning: " in out  # the book's punctuation
    assert run(capsys, "check", "chapter_leg", "--trial", "walk", "--strict")[0] == 1
    code, _, err = run(capsys, "run", "chapterleg", "walk", "-o", "x.c3d")
    assert code == 2 and "no shipped script of that name (shipped scripts: chapter_leg" in one_error_line(err)
    code, _, err = run(capsys, "info", "wlak")
    assert code == 3 and "wlak: no such file, and no shipped trial of that name" in one_error_line(err)


def test_a_file_always_wins_and_says_so(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shutil.copyfile(SQUAT, tmp_path / "walk")
    shutil.copyfile(LEG, tmp_path / "chapter_leg")
    code, _, err = run(capsys, "run", "chapter_leg", "walk", "-o", "out.c3d")
    assert code == 0, err
    assert "chapter_leg: using the file here, not the shipped script of that name" in err
    assert "walk: using the file here, not the shipped trial of that name" in err
    assert read_c3d(tmp_path / "out.c3d").n_frames == read_c3d(SQUAT).n_frames != read_c3d(WALK).n_frames


def test_batch_of_directories_and_groups_with_jobs(capsys, tmp_path):
    trials = tmp_path / "trials"
    trials.mkdir()
    for p in (WALK, SQUAT, STRAIGHT):
        shutil.copyfile(p, trials / p.name)
    out1, out2 = tmp_path / "one", tmp_path / "two"
    code, _, err1 = run(capsys, "run", LEG, trials, "-o", out1, "--format", "csv")
    assert code == 0, err1
    code, _, err2 = run(capsys, "run", LEG, trials, "-o", out2, "--format", "csv", "--jobs", "2")
    assert code == 0, err2
    names = ["squat-chapter_leg.csv", "straight_leg-chapter_leg.csv", "summary.csv", "walk-chapter_leg.csv"]
    assert sorted(p.name for p in out1.iterdir()) == sorted(p.name for p in out2.iterdir()) == names
    for n in names[:2] + names[3:]:
        assert (out1 / n).read_bytes() == (out2 / n).read_bytes(), n
    for err in (err1, err2):
        lines = err.replace("\r", "\n").splitlines()
        # one line per trial, naming it; the singular notes name their trial too
        for t in ("squat", "straight_leg", "walk"):
            assert sum(l.startswith(f"{t}: ") and " frames, " in l for l in lines) == 1, (t, err)
        notes = [l for l in lines if "is singular in" in l]
        assert len(notes) == 2 and all(l.startswith("straight_leg: chapter_leg.mcs: line 3") for l in notes)
        assert "3/3" in err
    rows = (out2 / "summary.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("trial,source,output,status,frames,seconds,undefined_frames,")
    assert [r.split(",")[0] for r in rows[1:]] == ["squat", "straight_leg", "walk"]
    # a shipped group; a single trial written into a directory; a summary where asked for
    code, _, err = run(capsys, "-q", "run", LEG, "synthetic", "-o", tmp_path / "all", "--jobs", "2")
    # the Frankenstein pose has no output defined in any frame: refused, the other 7 written
    assert code == 3 and len(list((tmp_path / "all").glob("*.c3d"))) == 7
    assert one_error_line(err).startswith("mocaptutor: error: frankenstein: ") and "in every frame" in err
    code, _, err = run(capsys, "-q", "run", LEG, "walk", "-o", tmp_path / "w.c3d", "--summary", tmp_path / "w.csv")
    assert code == 0 and (tmp_path / "w.csv").read_text().count("\n") == 2
    code, _, err = run(capsys, "-q", "run", LEG, WALK, "-o", tmp_path / "w2.c3d", "--summary", WALK)
    assert code == 3 and "refusing to overwrite" in one_error_line(err)
    with pytest.raises(SystemExit) as e:
        run(capsys, "run", LEG, "walk", "-o", tmp_path / "x", "--jobs", "0")
    assert e.value.code == 2 and "--jobs: expected a whole number >= 1, got '0'" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    code, _, err = run(capsys, "run", LEG, empty, "-o", tmp_path / "x")
    assert code == 3 and "no .c3d files" in one_error_line(err)


def test_batch_errors_name_their_trial_and_the_rest_goes_on(capsys, tmp_path):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"nonsense")
    code, _, err = run(capsys, "run", LEG, bad, CMU, WALK, "-o", tmp_path / "res", "--jobs", "2")
    assert code == 3
    assert sum(l.startswith("mocaptutor: error: bad: ") for l in err.splitlines()) == 1
    assert sum(l.startswith("mocaptutor: error: 39_01: ") and "RHIP" in l for l in err.splitlines()) == 1
    assert (tmp_path / "res" / "walk-chapter_leg.c3d").is_file()
    import csv

    rows = list(csv.DictReader((tmp_path / "res" / "summary.csv").open()))
    assert [r["status"].split(":")[0] for r in rows] == ["error", "error", "ok"]


def test_a_refused_trial_prints_its_notes_then_one_error(capsys, tmp_path):
    out = tmp_path / "f.c3d"
    code, _, err = run(capsys, "run", LEG, "frankenstein", "-o", out)
    lines = err.splitlines()
    assert code == 3 and not out.exists()
    assert lines[-1].startswith("mocaptutor: error: ") and "is undefined in every frame" in lines[-1]
    assert lines[-1].endswith("more outputs); nothing written")
    assert sum("is singular in 50 frames" in l and l.startswith("frankenstein: chapter_leg.mcs: ") for l in lines) == 4
    code, _, err = run(capsys, "-q", "run", LEG, "frankenstein", "-o", out)
    assert code == 3 and "nothing written" in one_error_line(err)
