"""Real Plug-in Gait trials run the documented way (``mocaptutor run ... --static``), and variants
of them that reproduce what goes wrong in gait labs.

For each case the documented command either reaches what Nexus wrote into the files (joint
centres within 0.01 mm, hip and knee angles within 0.01 deg, ankle within 0.1 deg) or prints
a warning that names the parameter, its value and the fix. The variants are made from the
four BTK trials in tmp_path with ``write_trial``.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor import cli
from mocaptutor.io.c3d import read_c3d, write_trial
from mocaptutor.measure import FOOT_OFFSETS, static_foot_offsets

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "real" / "btk_pig_lowerbody"
PIG = ROOT / "data" / "scripts" / "pig_lowerbody.mcs"

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="data/real/btk_pig_lowerbody is missing")


def motion(kind):
    return DATA / f"PiG_Motion3_{kind}.c3d"


def static(kind):
    return DATA / f"PiG_Calibration3_{kind}.c3d"


def run_cli(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def wrap(d):
    return (d + 180.0) % 360.0 - 180.0


def nexus_errors(result_c3d, motion_trial):
    """Largest |difference| from Nexus: (joint centres mm, hip/knee deg, ankle deg)."""
    r = read_c3d(result_c3d)
    m, out = motion_trial.markers, motion_trial.outputs
    centres = max(np.abs(r.markers[S + mine] - m[S + theirs]).max()
                  for S in "LR" for mine, theirs in (("HJC", "FEP"), ("KJC", "FEO"), ("AJC", "TIO")))
    hip_knee = max(np.abs(wrap(r.outputs[f"{S}{j}Angles"] - out[f"{S}{j}AnglesV"])).max()
                   for S in "LR" for j in ("Hip", "Knee"))
    ankle = max(np.abs(wrap(r.outputs[S + "AnkleAngles"] - out[S + "AnkleAnglesV"])).max() for S in "LR")
    return centres, hip_knee, ankle


def assert_nexus(result_c3d, motion_trial):
    c, hk, a = nexus_errors(result_c3d, motion_trial)
    print(f"\n{Path(result_c3d).name}: joint centres {c:.5f} mm, hip/knee {hk:.5f} deg, ankle {a:.5f} deg")
    assert c <= 0.01 and hk <= 0.01 and a <= 0.1, (c, hk, a)


def variant(trial, path, **changes):
    """Write ``trial`` changed by ``changes`` (Trial fields) to ``path``; returns the path."""
    write_trial(dataclasses.replace(trial, source=None, **changes), path)
    return path


def warnings_of(err):
    return [line for line in err.splitlines() if ": warning: " in line]


# --------------------------------------------------------------------------- the four real trials

@pytest.mark.parametrize("kind", ["FF", "noFF"])
def test_documented_command_reaches_nexus(capsys, tmp_path, kind):
    """Flat foot or not: the FlatFoot setting that reproduces the static trial's stored offsets is used."""
    out = tmp_path / "walk.c3d"
    code, _, err = run_cli(capsys, "run", PIG, motion(kind), "--static", static(kind), "-o", out)
    assert code == 0, err
    assert_nexus(out, read_c3d(motion(kind)))
    flat = "0" if kind == "noFF" else "1"
    table = [line for line in err.splitlines() if line.strip().startswith("FlatFoot")]
    assert table and table[0].split()[1] == flat and "static trial" in table[0]
    for k in FOOT_OFFSETS:
        assert any(line.strip().startswith(k) and "static trial" in line for line in err.splitlines()), k
    assert any(line.strip().startswith("LLegLength") and "C3D PROCESSING" in line for line in err.splitlines())
    assert any(line.strip().startswith("HipTheta") and "script default" in line for line in err.splitlines())


def test_api_static_equals_the_command(tmp_path, capsys):
    r = mt.run(mt.load_script(PIG), read_c3d(motion("noFF")), static=read_c3d(static("noFF")))
    assert r.setup.values["FlatFoot"] == 0.0
    sources = {row.name: row.source for row in r.setup.table}
    assert sources["LStaticPlantFlex"] == "static trial" and sources["MarkerDiameter"] == "script default"


def test_processed_without_flat_foot_but_told_flat_foot(capsys, tmp_path):
    """FlatFoot=1 forced on a trial Nexus processed without it: the warning names FlatFoot=0."""
    code, _, err = run_cli(capsys, "run", PIG, motion("noFF"), "--static", static("noFF"),
                           "--param", "FlatFoot=1", "-o", tmp_path / "w.c3d")
    assert code == 0
    w = [line for line in warnings_of(err) if "FlatFoot" in line]
    assert w and "FlatFoot = 1" in w[0] and "--param FlatFoot=0" in w[0], err


def test_marker_diameter_from_the_default_is_warned(capsys, tmp_path):
    code, _, err = run_cli(capsys, "run", PIG, motion("FF"), "-o", tmp_path / "w.c3d")
    assert code == 0
    w = [line for line in warnings_of(err) if "MarkerDiameter" in line]
    assert w and "MarkerDiameter = 14" in w[0] and "--param MarkerDiameter=" in w[0], err


# --------------------------------------------------------------------------- reproduced cases

def test_zero_static_processing_takes_the_motion_values(capsys, tmp_path):
    st = read_c3d(static("FF"))
    zero = variant(st, tmp_path / "static_zero.c3d", subject={k: 0.0 for k in st.subject})
    out = tmp_path / "walk.c3d"
    code, _, err = run_cli(capsys, "run", PIG, motion("FF"), "--static", zero, "-o", out)
    assert code == 0, err
    assert "note:" in err and "LLegLength" in err and "static_zero.c3d has no (or zero)" in err
    assert_nexus(out, read_c3d(motion("FF")))
    # the static trial on its own: the zero measurements are named, with the fix
    code, _, err = run_cli(capsys, "run", PIG, zero, "-o", tmp_path / "s.c3d")
    w = [line for line in warnings_of(err) if "LLegLength = 0" in line]
    assert w and "--param LLegLength=" in w[0], err


def test_degrees_stored_for_radians(capsys, tmp_path):
    """A motion file with the right foot offsets, stored in degrees (as Vicon Workstation does)."""
    m = read_c3d(motion("FF"))
    right = static_foot_offsets(mt.load_script(PIG), read_c3d(static("FF")), params={"FlatFoot": 1})
    subject = dict(m.subject, **{k: float(np.degrees(v)) for k, v in right.items()})
    deg = variant(m, tmp_path / "walk_deg.c3d", subject=subject)
    code, _, err = run_cli(capsys, "run", PIG, deg, "-o", tmp_path / "w.c3d")
    w = [line for line in warnings_of(err) if "LStaticPlantFlex" in line]
    assert code == 0 and w and f"LStaticPlantFlex = {subject['LStaticPlantFlex']:g}" in w[0]
    assert "--param-units deg" in w[0] and "±π" in w[0]
    out = tmp_path / "w2.c3d"
    code, _, err = run_cli(capsys, "run", PIG, deg, "--param-units", "deg", "-o", out)
    assert code == 0 and not [line for line in warnings_of(err) if "±π" in line], err
    assert_nexus(out, m)


def test_vicon_spelling_marker_diameter_is_read(capsys, tmp_path):
    m = read_c3d(motion("FF"))
    spelled = variant(m, tmp_path / "walk_md.c3d", subject=dict(m.subject, **{"Marker Diameter": 14.0}))
    out = tmp_path / "w.c3d"
    code, _, err = run_cli(capsys, "run", PIG, spelled, "--static", static("FF"), "-o", out)
    assert code == 0, err
    assert "MarkerDiameter = 14 is read from PROCESSING:'Marker Diameter'" in err
    assert "is the default" not in err
    assert_nexus(out, m)
    sixteen = variant(m, tmp_path / "walk_16.c3d", subject=dict(m.subject, **{"Marker Diameter": 16.0}))
    r = mt.run(mt.load_script(PIG), read_c3d(sixteen))
    assert r.setup.values["MarkerDiameter"] == 16.0


def test_no_stored_marker_diameter(capsys, tmp_path):
    """The real files store none: the default is used and said so (the Nexus values hold at 14 mm)."""
    out = tmp_path / "w.c3d"
    code, _, err = run_cli(capsys, "run", PIG, motion("FF"), "--static", static("FF"), "-o", out)
    assert code == 0 and "MarkerDiameter = 14 is the default" in err
    assert_nexus(out, read_c3d(motion("FF")))


def test_output_undefined_everywhere_exits_3_naming_command_and_marker(capsys, tmp_path):
    m = read_c3d(motion("FF"))
    mk = dict(m.markers)
    mk["LTOE"] = np.full_like(mk["LTOE"], np.nan)
    bad = variant(m, tmp_path / "no_ltoe.c3d", markers=mk)
    out = tmp_path / "w.c3d"
    code, _, err = run_cli(capsys, "-q", "run", PIG, bad, "-o", out)
    line = [x for x in err.splitlines() if "error:" in x]
    assert code == 3 and line and not out.exists(), err
    assert "output LAnkleAngles is undefined in every frame" in line[0]
    assert "position LFLEX LTIBIA LTOE 1" in line[0] and "LTOE" in line[0]
    code, out_text, _ = run_cli(capsys, "check", PIG, "--trial", bad)
    assert code == 1 and "error: output LAnkleAngles is undefined in every frame" in out_text


def test_output_undefined_in_over_10_percent_is_warned(capsys, tmp_path):
    m = read_c3d(motion("FF"))
    mk = dict(m.markers)
    gap = mk["RTOE"].copy()
    gap[10:60] = np.nan  # 50 of 293 frames, 17%
    mk["RTOE"] = gap
    bad = variant(m, tmp_path / "gap_rtoe.c3d", markers=mk)
    code, _, err = run_cli(capsys, "run", PIG, bad, "-o", tmp_path / "w.c3d")
    w = [x for x in warnings_of(err) if "RAnkleAngles" in x]
    assert code == 0 and w and "in 50 of 293 frames (17%" in w[0] and "RTOE" in w[0], err


# --------------------------------------------------------------------------- per-frame marker choice

def sacrum_trial(m, sacr):
    mk = dict(m.markers, SACR=sacr)
    t = mt.Trial.from_arrays(mk, rate=m.rate, units=m.units, first_frame=m.first_frame)
    t.subject = dict(m.subject)
    t.outputs = dict(m.outputs)
    return t


def test_an_empty_sacr_falls_back_to_the_psis_pair(capsys, tmp_path):
    """SACR is a label but empty in every frame: unless=SACR builds it from LPSI/RPSI everywhere."""
    m = read_c3d(motion("FF"))
    empty = variant(m, tmp_path / "walk_sacr.c3d", markers=dict(m.markers, SACR=np.full((m.n_frames, 3), np.nan)))
    assert "SACR" in read_c3d(empty).markers
    out = tmp_path / "w.c3d"
    code, _, err = run_cli(capsys, "run", PIG, empty, "--static", static("FF"), "-o", out)
    assert code == 0, err
    assert_nexus(out, m)
    code, text, _ = run_cli(capsys, "check", PIG, "--trial", empty)
    assert "error" not in text


def test_a_sacr_missing_in_some_frames_is_replaced_in_exactly_those(capsys):
    m = read_c3d(motion("FF"))
    pig = mt.load_script(PIG)
    mid = (m.markers["LPSI"] + m.markers["RPSI"]) / 2
    sacr = mid + np.array([0.0, 0.0, 30.0])  # a sacrum marker 30 mm above the PSIS midpoint
    gaps = np.zeros(m.n_frames, bool)
    gaps[:40] = gaps[100:130] = True
    sacr[gaps] = np.nan
    t = sacrum_trial(m, sacr)
    results = {e: mt.run(pig, t, engine=e) for e in ("vector", "frame")}
    with_sacr = mt.run(pig, sacrum_trial(m, mid + np.array([0.0, 0.0, 30.0])))
    with_psis = mt.run(pig, m)
    for engine, r in results.items():
        got = r.position("SACR")
        np.testing.assert_allclose(got[gaps], mid[gaps], atol=1e-9)
        np.testing.assert_allclose(got[~gaps], sacr[~gaps], atol=1e-9)
        a = r.angles("LHipAngles")
        np.testing.assert_allclose(a[gaps], with_psis.angles("LHipAngles")[gaps], atol=1e-9)
        np.testing.assert_allclose(a[~gaps], with_sacr.angles("LHipAngles")[~gaps], atol=1e-9)
        assert not np.isnan(a).any(), engine
    for name in ("SACR", "PELVIS", "LHJC", "LKJC", "LFOOT"):
        np.testing.assert_allclose(results["frame"].position(name), results["vector"].position(name), atol=1e-9)
        np.testing.assert_allclose(results["frame"].orientation(name), results["vector"].orientation(name),
                                   atol=1e-12)
    np.testing.assert_allclose(results["frame"].angles("LHipAngles"), results["vector"].angles("LHipAngles"),
                               atol=1e-9)


def test_motion_offsets_of_the_other_flat_foot_setting_are_named(capsys, tmp_path):
    """The walk stores the offsets FlatFoot=0 gives, the static trial those of FlatFoot=1."""
    m = read_c3d(motion("FF"))
    noff = static_foot_offsets(mt.load_script(PIG), read_c3d(static("FF")), params={"FlatFoot": 0})
    walk = variant(m, tmp_path / "walk_noff.c3d", subject=dict(m.subject, **noff))
    code, _, err = run_cli(capsys, "run", PIG, walk, "--static", static("FF"), "-o", tmp_path / "w.c3d")
    w = [x for x in warnings_of(err) if "walk_noff.c3d (" in x]
    assert code == 0 and w and "FlatFoot=0 reproduces them" in w[0] and "--param FlatFoot=0" in w[0], err


def test_a_motion_trial_without_processing_takes_the_static_trials_subject_values(capsys, tmp_path):
    """A walk exported without its PROCESSING group, with a static trial that has it: the static's are used."""
    m = read_c3d(motion("FF"))
    bare = variant(m, tmp_path / "walk_bare.c3d", subject={})
    out = tmp_path / "w.c3d"
    code, _, err = run_cli(capsys, "run", PIG, bare, "--static", static("FF"), "-o", out)
    assert code == 0, err
    notes = [line for line in err.splitlines() if ": note: " in line and "walk_bare.c3d has no (or zero)" in line]
    assert notes and "LLegLength" in notes[0] and "InterAsisDistance" in notes[0], err
    row = [line for line in err.splitlines() if line.strip().startswith("LLegLength")]
    assert row and row[0].split()[1] == "920" and "static trial" in row[0], err
    assert "stores no subject measurement" not in err
    assert_nexus(out, m)


def test_no_stored_subject_measurement_is_warned(capsys, tmp_path):
    """Neither file stores a subject value: the run goes on with the defaults, and says so, naming the fix."""
    m, s = read_c3d(motion("FF")), read_c3d(static("FF"))
    bare = variant(m, tmp_path / "walk_bare.c3d", subject={})
    code, _, err = run_cli(capsys, "run", PIG, bare, "-o", tmp_path / "w.c3d")
    w = [line for line in warnings_of(err) if "subject measurement" in line]
    assert code == 0 and w, err
    assert "walk_bare.c3d stores no subject measurement" in w[0] and "neither" not in w[0] and "LLegLength=900" in w[0]
    assert "--param NAME=VALUE" in w[0]
    bare_static = variant(s, tmp_path / "static_bare.c3d", subject={})
    code, _, err = run_cli(capsys, "run", PIG, bare, "--static", bare_static, "-o", tmp_path / "w2.c3d")
    w = [line for line in warnings_of(err) if "subject measurement" in line]
    assert code == 0 and w and w[0].split(": warning: ")[1].startswith("neither "), err
    assert "walk_bare.c3d nor " in w[0] and "static_bare.c3d stores a subject measurement" in w[0]
    # the shipped trials store them: no such warning
    code, _, err = run_cli(capsys, "run", PIG, motion("FF"), "-o", tmp_path / "w3.c3d")
    assert code == 0 and "subject measurement" not in err


def test_a_marker_missing_from_the_static_trial_is_named_as_the_static_trials(capsys, tmp_path):
    """The motion trial has LTOE; the static trial lacks it: the error says which file, not 'the trial'."""
    s = read_c3d(static("FF"))
    markers = {k: v for k, v in s.markers.items() if k != "LTOE"}
    no_toe = variant(s, tmp_path / "static_no_toe.c3d", markers=markers)
    code, _, err = run_cli(capsys, "run", PIG, motion("FF"), "--static", no_toe, "-o", tmp_path / "w.c3d")
    last = err.strip().splitlines()[-1]
    assert code == 2 and "the static trial" in last and "static_no_toe.c3d has no marker 'LTOE'" in last, err
    assert "pig_lowerbody.mcs:" in last and not (tmp_path / "w.c3d").exists()
    # a static trial in which nothing can be measured: the error names the file
    gone = variant(s, tmp_path / "static_empty.c3d",
                   markers={k: np.full_like(v, np.nan) for k, v in s.markers.items()})
    with pytest.raises(mt.DataError, match="static_empty.c3d: cannot measure .* static trial"):
        mt.run(mt.load_script(PIG), read_c3d(motion("FF")), static=read_c3d(gone))
