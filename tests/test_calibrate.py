"""Tests for mocaptutor.calibrate (section 13.5.6) on the synthetic performer, whose parameters are known."""
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor import calibrate as C
from mocaptutor import synth
from mocaptutor.synth.report import FLEXION_JOINTS, angle_errors

SCRIPTS = Path(__file__).resolve().parent.parent / "data" / "scripts"
UPPER = ["root", "spine", "neck", "rshoulder", "relbow", "rwrist", "lshoulder", "lelbow", "lwrist"]
LEGS = ["rhips", "rknee", "rankle", "lhips", "lknee", "lankle"]
THIGH = {"rhips": ["RKNE", "RTHI", "RTHA", "RTHB", "RTHC"], "lhips": ["LKNE", "LTHI", "LTHA", "LTHB", "LTHC"]}
TRUE = synth.true_params(synth.Body.default())
MM = 1 / 25.4  # inches per mm


@pytest.fixture(scope="module")
def script():
    return mt.load_script(SCRIPTS / "full_body.mcs")


@pytest.fixture(scope="module")
def rom():
    return synth.perform("rom", seconds=6.0, rate=60.0, noise_mm=1.0, tissue_mm=3.0, markers="both", seed=4)


@pytest.fixture(scope="module")
def walk():
    return synth.perform("walk", seconds=2.2, rate=60.0, noise_mm=1.0, seed=5)


def off20(names):
    return {n: 1.2 * TRUE[n] for n in names}


# --------------------------------------------------------------------------- 1. known pose


def test_pose_fit_noise_free_recovers_parameters(script):
    # the calibration pose keeps each leg in a plane normal to the pelvis x axis (no hip
    # abduction or rotation), so the planar-leg rules of 13.5.2 are exact and the leg
    # parameters come back as exactly as the trunk's and the arms'
    cal = synth.perform("calibration", seconds=0.25, rate=60.0)
    free = ["root_tilt", "lumbar", "shoulder_width", "upper_arm",
            "hip_width", "knee_offset", "ankle_offset", "thigh", "shin"]
    fit = C.fit_pose(script, cal.trial, cal.truth, free=free, start=off20(free), joints=UPPER + LEGS)
    assert fit.success
    for n in free:
        assert abs(fit.values[n] - TRUE[n]) < 1e-4, (n, fit.values[n])
    assert fit.rms < 1e-6
    assert fit.params["foot"] == TRUE["foot"]          # not fitted: the script's value
    assert "undetermined" not in str(fit) and fit.null_space == []


def test_pose_fit_reports_what_the_leg_pose_cannot_tell(script):
    cal = synth.perform("calibration", seconds=0.1, rate=60.0)
    free = ["foot", "heel_back", "heel_height", "shin"]
    fit = C.fit_pose(script, cal.trial, cal.truth, free=free, joints=LEGS)
    # with the feet level the toe joint lies on the ankle's line to the toe marker, so the
    # foot's length and the heel marker's distance behind the ankle change no angle
    assert set(fit.undetermined) == {"foot", "heel_back"}
    assert fit.values["foot"] == TRUE["foot"] and fit.values["heel_back"] == TRUE["heel_back"]
    # the shin and the heel markers' height only act together (through the ankle's flexion)
    (comb,) = fit.null_space
    assert set(k for k, w in comb.items() if abs(w) > 0.5) == {"shin", "heel_height"}
    assert abs(comb["shin"] + comb["heel_height"]) < 1e-3
    assert "undetermined by this pose" in str(fit) and "not separable" in str(fit)


def test_pose_fit_with_noise(script):
    cal = synth.perform("calibration", seconds=1.0, rate=120.0, noise_mm=1.0, seed=2)
    free = ["root_tilt", "shoulder_width", "upper_arm", "hip_width", "knee_offset", "ankle_offset"]
    fit = C.fit_pose(script, cal.trial, cal.truth, free=free, start=off20(free),
                     joints=UPPER + LEGS,
                     bounds={"upper_arm": (5, 20)})
    for n in free:
        assert abs(fit.values[n] - TRUE[n]) < 0.1, (n, fit.values[n])
    # the offsets are what a static pose determines well; the bone lengths it sees only
    # through the small knee and ankle bends (about 3 deg per inch), so with 1 mm noise they
    # are left to the statistics of a motion (test_bone_lengths_from_walk_within_1mm)
    for n in ("hip_width", "knee_offset", "ankle_offset", "shoulder_width"):
        assert abs(fit.values[n] - TRUE[n]) < 2.5 * MM, (n, fit.values[n])


def test_pose_fit_reports_what_the_pose_cannot_tell(script):
    cal = synth.perform("calibration", seconds=0.1, rate=60.0)
    free = ["torso", "hand", "lumbar", "shoulder_height", "root_tilt"]
    fit = C.fit_pose(script, cal.trial, cal.truth, free=free, joints=UPPER)
    # the neck's position and the finger's do not change any angle
    assert set(fit.undetermined) == {"torso", "hand"}
    assert fit.values["torso"] == TRUE["torso"]
    # with the spine straight, lumbar and shoulder_height only act through their sum
    (comb,) = fit.null_space
    assert set(k for k, w in comb.items() if abs(w) > 0.5) == {"lumbar", "shoulder_height"}
    assert abs(comb["lumbar"] + comb["shoulder_height"]) < 1e-3
    text = str(fit)
    assert "undetermined by this pose" in text and "not separable" in text


def test_pose_error_linearisation_matches_a_refit(script):
    cal = synth.perform("calibration", seconds=0.1, rate=60.0)
    free = ["root_tilt", "shoulder_width", "upper_arm"]
    fit = C.fit_pose(script, cal.trial, cal.truth, free=free, joints=UPPER)
    known = {j: cal.truth.angles(j).copy() for j in UPPER}
    known["relbow"][:, 1] += 2.0                     # elbow flexion off by 2 degrees
    refit = C.fit_pose(script, cal.trial, known, free=free, joints=UPPER)
    for n in free:
        moved = refit.values[n] - fit.values[n]
        assert moved == pytest.approx(fit.pose_error[n][("relbow", 1)], abs=0.02 + 0.25 * abs(moved))  # first order
    assert fit.pose_error_worst["upper_arm"][1][0] in UPPER
    assert fit.pose_error_rss["upper_arm"] >= abs(fit.pose_error["upper_arm"][("relbow", 1)])


def test_pose_fit_known_angles_forms(script):
    cal = synth.perform("frankenstein", seconds=0.05, rate=60.0)
    # all zero (None or 0) and an explicit dict agree; the straight legs are singular and left out
    a = C.fit_pose(script, cal.trial, None, free=["root_tilt"], start={"root_tilt": 40}, joints=["root"])
    b = C.fit_pose(script, cal.trial, {"root": (0, 0, 0)}, free=["root_tilt"], start={"root_tilt": 40})
    assert a.values["root_tilt"] == pytest.approx(45, abs=1e-6)
    assert b.values["root_tilt"] == pytest.approx(45, abs=1e-6)
    with pytest.raises(mt.ScriptError):
        C.fit_pose(script, cal.trial, None, free=["no_such"])
    with pytest.raises(mt.DataError):
        C.fit_pose(script, cal.trial, {"root": np.zeros((7, 3))}, free=["root_tilt"])


def test_pose_fit_bounds_hold(script):
    cal = synth.perform("calibration", seconds=0.1, rate=60.0)
    fit = C.fit_pose(script, cal.trial, cal.truth, free=["shoulder_width"], joints=UPPER,
                     start={"shoulder_width": 9}, bounds={"shoulder_width": (8, 10)})
    assert fit.values["shoulder_width"] == pytest.approx(8.0, abs=1e-6)


# --------------------------------------------------------------------------- 2. self-calibration


def test_length_params_inferred_from_pass_two(script):
    bones = {(b.parent, b.child): b for b in C.length_params(script)}
    assert bones[("rhips", "rknee")].param == "thigh"
    assert bones[("lknee", "lankle")].param == "shin"
    assert bones[("spine", "neck")].param == "torso" and bones[("spine", "neck")].coef == 1.0
    assert bones[("relbow", "rwrist")].param == "forearm"
    # pass 1 puts the toe `foot` in front of the heel marker: measuring it would be circular
    assert bones[("rankle", "rtoe")].circular
    assert not bones[("rhips", "rknee")].circular
    chapter = mt.load_script(SCRIPTS / "chapter_leg.mcs")
    # the right leg keeps the chapter's numbers (`move rknee 0 -15 0`), the left one has parameters
    assert {(b.param, b.child) for b in C.length_params(chapter)} == {("thigh", "lknee"), ("shin", "lankle")}


def test_bone_lengths_from_walk_within_1mm(script):
    walk = synth.perform("walk", seconds=2.2, rate=120.0, noise_mm=1.0, seed=1)
    est = C.estimate_lengths(script, walk.trial)
    assert set(est) == {"thigh", "shin", "torso", "upper_arm", "forearm"}
    for n, e in est.items():
        assert abs(e.value - TRUE[n]) < 1.0 * MM, (n, e.value)
        assert 0 < e.spread < 0.2 and e.iqr > 0
    # an explicit mapping gives the same numbers
    own = C.estimate_lengths(script, walk.trial, {"thigh": [("rhips", "rknee"), ("lhips", "lknee")]})
    assert own["thigh"].value == pytest.approx(est["thigh"].value)


def test_functional_hip_centre_within_5mm(script, rom):
    for joint, x in (("rhips", 6.0), ("lhips", -6.0)):
        fc = C.functional_centre(script, rom.trial, joint, THIGH[joint])
        assert fc.proximal == "root"
        for c in (fc.sphere, fc.score):
            assert np.linalg.norm(c - [x, 0, 0]) < 5 * MM, (joint, c)
        assert "SCoRE" in str(fc) and "sphere" in str(fc)
    # two markers: a sphere fit only
    fc = C.functional_centre(script, rom.trial, "rhips", ["RKNE", "RTHI"])
    assert fc.score is None and np.linalg.norm(fc.sphere - [6, 0, 0]) < 5 * MM


def test_sphere_and_score_exact_on_clean_data():
    rng = np.random.default_rng(0)
    F = 200
    from scipy.spatial.transform import Rotation

    Rp = Rotation.from_rotvec(rng.normal(0, 0.2, (F, 3))).as_matrix()
    pp = rng.normal(0, 1, (F, 3))
    Rl = Rotation.from_rotvec(rng.normal(0, 0.6, (F, 3))).as_matrix()
    Rd = Rp @ Rl
    cp = np.array([1.0, -2.0, 0.5])
    cd = np.array([0.0, 3.0, -1.0])
    pd = pp + Rp @ cp - Rd @ cd
    local = [np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 2.0])]
    pts = np.stack([pd + Rd @ v for v in local])
    centre, radii, rms = C.sphere_fit(np.einsum("fji,kfj->kfi", Rp, pts - pp))
    assert np.allclose(centre, cp, atol=1e-8) and rms < 1e-8
    assert np.allclose(radii, [np.linalg.norm(v - cd) for v in local], atol=1e-8)
    o, R = C.segment_frames(pts)
    c_p, c_d, rms = C.score_fit(pp, Rp, o, R)
    assert np.allclose(c_p, cp, atol=1e-8) and rms < 1e-8


def test_centre_params_hip_width(script, rom):
    fcs = {j: C.functional_centre(script, rom.trial, j, m) for j, m in THIGH.items()}
    values, residual = C.centre_params(script, fcs)
    assert set(values) == {"hip_width"}
    assert abs(values["hip_width"] - 6.0) < 5 * MM
    assert set(residual) == {"rhips", "lhips"} and all(r.shape == (3,) for r in residual.values())
    exact, res = C.centre_params(script, {"rhips": [6.5, 0, 0], "lhips": [-6.5, 0, 0]})
    assert exact["hip_width"] == pytest.approx(6.5) and np.allclose(res["rhips"], 0)


def test_self_calibration_from_rom_then_walk(script, rom, walk):
    names = ["thigh", "shin", "torso", "upper_arm", "forearm", "hip_width"]
    start = off20(names)
    sc = C.self_calibrate(script, rom.trial, params=start, centres=THIGH)
    assert set(sc.values) == set(names)
    for n in names:
        assert abs(sc.values[n] - TRUE[n]) < 5 * MM, (n, sc.values[n])
    true_params = {n: TRUE[n] for n in script.params}
    e_true = angle_errors(mt.run(script, walk.trial, params=true_params), walk.truth, FLEXION_JOINTS)
    e_self = angle_errors(mt.run(script, walk.trial, params=sc.params), walk.truth, FLEXION_JOINTS)
    e_off = angle_errors(mt.run(script, walk.trial, params=start), walk.truth, FLEXION_JOINTS)
    for j in FLEXION_JOINTS:  # x = flexion in ZXY
        assert e_self[j][0][1] <= e_true[j][0][1] + 1.0, (j, e_self[j][0][1], e_true[j][0][1])
    assert max(e_off[j][0][1] for j in FLEXION_JOINTS) > 5.0   # the 20 % error mattered
    assert "hip_width" in str(sc)


def test_find_problems_floor_and_jumps(script):
    w = synth.perform("walk", seconds=1.1, rate=60.0, noise_mm=1.0, seed=1)
    assert C.find_problems(script, w.trial) == []
    probs = C.find_problems(script, w.trial, params={"shin": 14 * 1.2})
    floor = [p for p in probs if p.kind == "floor"]
    assert {p.joint for p in floor} == {"rankle", "lankle"}
    assert all(p.suspect == "shin" and p.worst > 0 for p in floor)
    # a knee marker that jumps 1.5 in for ten frames
    m = {k: v.copy() for k, v in w.trial.markers.items()}
    m["RKNE"][20:30] += [0.0, 0.0, 1.5]
    bad = mt.Trial.from_arrays(m, rate=w.trial.rate, units=w.trial.units)
    jumps = [p for p in C.find_problems(script, bad) if p.kind == "length"]
    assert any(p.joint == "rknee" and all(20 <= a and b <= 30 for a, b in p.frames) for p in jumps)
    assert all(str(p) for p in jumps)


# --------------------------------------------------------------------------- 3. sensitivity


def test_sensitivity_central_difference(script, walk):
    s = C.sensitivity(script, walk.trial, "thigh")
    # thigh length: a longer thigh moves the knee, so the shank's and foot's angles change; not the arms
    assert s.rms["rknee"].max() > 0.5 and s.rms["relbow"].max() == 0.0
    r0 = mt.run(script, walk.trial)
    r1 = mt.run(script, walk.trial, params={"thigh": TRUE["thigh"] + 0.01}, previous=r0)
    fd = (r1.angles("rknee") - r0.angles("rknee")) / 0.01
    assert np.allclose(s.derivative["rknee"], fd, atol=0.05 * np.abs(fd).max() + 1e-6)
    assert s.largest(1)[0][0] in ("rknee", "rankle", "lknee", "lankle")
    assert "thigh" in str(s)
    tab = C.sensitivity_table(script, walk.trial, ["knee_offset", "root_tilt"])
    assert tab["knee_offset"]["rhips"] > 1.0 and tab["knee_offset"]["relbow"] == 0.0
    assert tab["root_tilt"]["spine"] > 0.5


# --------------------------------------------------------------------------- writing scripts


def test_fitted_script_replaces_values_and_keeps_comments(script, tmp_path):
    text = C.fitted_script(script, {"thigh": 15.1234567, "hip_width": 5.5}, ["method: test", "trial: x.c3d"])
    new = mt.parse_script(text)
    assert new.params["thigh"] == pytest.approx(15.123457) and new.params["hip_width"] == 5.5
    assert new.params["shin"] == script.params["shin"]
    line = next(ln for ln in text.splitlines() if ln.startswith("param hip_width"))
    assert line.endswith("# hip joint from the root along x")
    assert text.startswith("# --- calibration")
    again = C.fitted_script(new, {"thigh": 15.0}, ["second"])   # the old block is replaced
    assert again.count("# --- calibration") == 1 and "second" in again and "x.c3d" not in again
    out = tmp_path / "fitted.mcs"
    src = tmp_path / "in.mcs"
    src.write_text(script.text)
    s2 = mt.load_script(src)
    C.write_fitted_script(out, s2, {"thigh": 16}, ["n"])
    assert mt.load_script(out).params["thigh"] == 16
    with pytest.raises(mt.DataError):
        C.write_fitted_script(src, s2, {"thigh": 16})
    assert mt.load_script(src).params["thigh"] == 15


# --------------------------------------------------------------------------- command line


def _cli(argv):
    import argparse

    from mocaptutor.calibrate_cli import add_calibrate_command

    parser = argparse.ArgumentParser(prog="mocaptutor")
    add_calibrate_command(parser.add_subparsers())
    args = parser.parse_args(["calibrate"] + [str(a) for a in argv])
    return args.handler(args)


def test_cli_pose_and_self(tmp_path, capsys):
    cal = tmp_path / "cal.c3d"
    synth.save(synth.perform("calibration", seconds=0.1, rate=60.0), cal)
    out = tmp_path / "fitted.mcs"
    src = SCRIPTS / "full_body.mcs"
    assert _cli([src, cal, "--known", "truth", "--free", "root_tilt", "shoulder_width", "torso",
                 "--joints", *UPPER, "--param", "root_tilt=40", "--bounds", "shoulder_width=5:9", "-o", out]) == 0
    fitted = mt.load_script(out)
    assert fitted.params["root_tilt"] == pytest.approx(45, abs=1e-4)
    assert fitted.params["torso"] == 16            # undetermined: not written
    text = out.read_text()
    assert "trial: cal.c3d" in text and "undetermined by this pose" in text and str(tmp_path) not in text
    first = text
    assert _cli([src, cal, "--known", "truth", "--free", "root_tilt", "shoulder_width", "torso",
                 "--joints", *UPPER, "--param", "root_tilt=40", "--bounds", "shoulder_width=5:9", "-o", out]) == 0
    assert out.read_text() == first                # reproducible: no date
    with pytest.raises(mt.DataError):
        _cli([out, cal, "--free", "root_tilt", "-o", out])
    with pytest.raises(mt.ScriptError):
        _cli([src, cal, "--free", "no_such", "-o", tmp_path / "x.mcs"])
    rom = tmp_path / "rom.c3d"
    synth.save(synth.perform("rom", seconds=2.0, rate=30.0, markers="both", seed=1), rom)
    out2 = tmp_path / "self.mcs"
    assert _cli([src, rom, "--method", "self", "--centre", "rhips=" + ",".join(THIGH["rhips"]),
                 "--free", "hip_width", "thigh", "-o", out2]) == 0
    p = mt.load_script(out2).params
    assert p["hip_width"] == pytest.approx(6, abs=0.02) and p["thigh"] == pytest.approx(15, abs=0.02)
    assert "functional centre" in out2.read_text()
    assert "hip_width" in capsys.readouterr().out
