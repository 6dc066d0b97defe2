"""The chapter's method on a CMU database walk (data/real/cmu_39), against the AMC angles.

39_01.c3d holds the markers (41-marker set, mm, 120 Hz); 39.asf / 39_01.amc hold the
skeleton and angles the database's own processing fitted to them (also 120 Hz, 378 frames).
AMC frame k (numbered from 1) is C3D frame k - 1: the ankle joint of the AMC skeleton follows
the ankle marker best with no shift (checked below). In the AMC, 'rtibia rx' is knee flexion
in degrees and 'rfemur rx' is minus hip flexion.

``pytest -s`` prints the correlation and RMS difference of knee and hip flexion.
"""
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor.io.c3d import read_c3d
from mocaptutor.measure import bone_lengths, mean_distance

from amc import forward_kinematics, read_amc, read_asf

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "real" / "cmu_39"

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="data/real/cmu_39 is missing")


@pytest.fixture(scope="module")
def cmu():
    trial = read_c3d(DATA / "39_01.c3d")
    bones, info = read_asf(DATA / "39.asf")
    frames, motion = read_amc(DATA / "39_01.amc", bones)
    pos, _ = forward_kinematics(bones, info, motion)
    # ASF length unit: 1/length inches. AMC axes: x = performer's left, y up, z forward; the
    # C3D's: X forward (this walk goes along +X), Y left, Z up.
    mm = 25.4 / info["length"]
    joints = {k: mm * np.stack([v[:, 2], v[:, 0], v[:, 1]], axis=1) for k, v in pos.items()}
    script = mt.load_script(ROOT / "data" / "scripts" / "chapter_on_cmu.mcs")
    # Self-calibration on the walk itself (13.5.6): the pelvis width, then the pass-1 bone
    # lengths averaged over all frames.
    params = {"width": mean_distance(trial, "LFWT", "RFWT")}
    lengths = bone_lengths(script, trial, params=params)
    params.update(lthigh=lengths["lknee"], rthigh=lengths["rknee"],
                  lshin=lengths["lankle"], rshin=lengths["rankle"])
    result = mt.run(script, trial, params=params)
    return dict(trial=trial, frames=frames, motion=motion, joints=joints, script=script,
                params=params, result=result)


def stats(mine, theirs):
    return (float(np.corrcoef(mine, theirs)[0, 1]), float(np.sqrt(np.mean((mine - theirs) ** 2))),
            float(np.mean(mine - theirs)))


def test_frames_line_up(cmu):
    t = cmu["trial"]
    assert t.rate == 120.0 and t.units == "mm"
    assert len(cmu["frames"]) == t.n_frames and cmu["frames"][0] == 1
    ank, A = t.markers["RANK"], cmu["joints"]["rtibia"]
    spread = {}
    for lag in range(-3, 4):
        d = A[max(lag, 0):len(A) + min(lag, 0)] - ank[max(-lag, 0):len(ank) + min(-lag, 0)]
        spread[lag] = np.linalg.norm(d - d.mean(0), axis=1).mean()
    assert min(spread, key=spread.get) == 0
    assert spread[0] < 6.0


def test_amc_knee_angle_is_the_angle_between_its_bones(cmu):
    """No hidden constant: 'rtibia rx' is exactly the angle between the AMC femur and tibia."""
    J = cmu["joints"]
    for s in "rl":
        thigh = J[s + "femur"] - J[s + "hipjoint"]
        shank = J[s + "tibia"] - J[s + "femur"]
        c = np.einsum("fi,fi->f", thigh, shank) / np.linalg.norm(thigh, axis=1) / np.linalg.norm(shank, axis=1)
        np.testing.assert_allclose(np.degrees(np.arccos(c)), np.abs(cmu["motion"][s + "tibia"][:, 0]), atol=1e-3)


def test_chapter_method_against_amc(cmu):
    r, m = cmu["result"], cmu["motion"]
    assert not r.reports
    print("\nparameters found on the walk:", ", ".join(f"{k} {v:.1f}" for k, v in cmu["params"].items()))
    for S in "RL":
        s = S.lower()
        knee = stats(r.angles(S + "KneeFlexion")[:, 0], m[s + "tibia"][:, 0])
        hip = stats(r.angles(S + "HipFlexion")[:, 0], -m[s + "femur"][:, 0])
        print(f"39_01 {S} knee flexion r={knee[0]:.4f} RMS={knee[1]:.2f} deg (mean diff {knee[2]:+.2f}); "
              f"hip flexion r={hip[0]:.4f} RMS={hip[1]:.2f} deg (mean diff {hip[2]:+.2f})")
        # Below the 0.98 / 5 deg aimed at; see test_knee_marker_slides_in_the_amc_skeleton.
        assert knee[0] > 0.95 and knee[1] < 12.0
        assert hip[0] > 0.97 and hip[1] < 10.0


def test_knee_marker_slides_in_the_amc_skeleton(cmu):
    """Why the knee agreement stops near r = 0.96.

    The method ties the knee centre rigidly to the knee marker. The AMC skeleton was fitted to
    all markers at once: the ankle marker stays put in its tibia (spread about 1 mm) but the
    knee marker moves back and forth by about 17 mm (standard deviation) in the femur, so the
    two knee centres differ by an amount that changes with the stride.
    """
    t, J = cmu["trial"], cmu["joints"]
    bones, info = read_asf(DATA / "39.asf")
    _, Rw = forward_kinematics(bones, info, cmu["motion"])
    to_c3d = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], dtype=float)
    for s in "rl":
        S = s.upper()

        def spread(marker, bone, origin):
            R = to_c3d @ Rw[s + bone]
            local = np.einsum("fji,fj->fi", R, t.markers[S + marker] - J[s + origin])
            return local.std(axis=0).max()

        assert spread("ANK", "tibia", "femur") < 3.0
        assert spread("KNE", "femur", "hipjoint") > 10.0
