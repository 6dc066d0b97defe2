"""Plug-in Gait lower body on real Vicon Nexus trials (data/real/btk_pig_lowerbody).

Two scripts are checked against what Nexus itself wrote into the files:

- data/scripts/pig_lowerbody.mcs, the Conventional Gait Model written with mocaptutor's
  building blocks plus ``chord``: joint centres to 0.01 mm, hip and knee angles to 0.01 deg,
  ankle angles to 0.1 deg, on the FlatFoot (FF) and the no-FlatFoot (noFF) trials.
- data/scripts/chapter_on_pig_markers.mcs, the chapter's two-pass method (13.5.4) with only
  position / move / orient: knee flexion compared with Nexus's by correlation and RMS
  (``pytest -s`` prints them).
"""
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor.io.c3d import read_c3d
from mocaptutor.measure import FOOT_OFFSETS, measure_pig_static, static_foot_offsets

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "real" / "btk_pig_lowerbody"
SCRIPTS = ROOT / "data" / "scripts"
TRIALS = ["PiG_Motion3_FF", "PiG_Calibration3_FF", "PiG_Motion3_noFF", "PiG_Calibration3_noFF"]

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="data/real/btk_pig_lowerbody is missing")


def wrap(d):
    return (d + 180.0) % 360.0 - 180.0


_trials = {}


def trial(name):
    if name not in _trials:
        _trials[name] = read_c3d(DATA / f"{name}.c3d")
    return _trials[name]


@pytest.fixture(scope="module")
def pig():
    return mt.load_script(SCRIPTS / "pig_lowerbody.mcs")


@pytest.fixture(scope="module")
def chapter():
    return mt.load_script(SCRIPTS / "chapter_on_pig_markers.mcs")


def flat_foot(name):
    # FlatFoot is a script parameter (default 1). The files do not store the option, so the
    # caller sets it: params={"FlatFoot": 0} for the trials Nexus processed without it.
    return {"FlatFoot": 0.0 if name.endswith("noFF") else 1.0}


def static_of(name):
    return "PiG_Calibration3_" + name.rsplit("_", 1)[1]


_offsets = {}


def offsets(pig, name):
    """Foot offsets measured on the static trial that goes with ``name``."""
    st = static_of(name)
    if st not in _offsets:
        _offsets[st] = static_foot_offsets(pig, trial(st), params=flat_foot(st))
    return _offsets[st]


@pytest.mark.parametrize("kind", ["FF", "noFF"])
def test_static_foot_offsets_reproduce_nexus(pig, kind):
    name = "PiG_Calibration3_" + kind
    found = offsets(pig, name)
    for k in FOOT_OFFSETS:
        assert found[k] == pytest.approx(trial(name).subject[k], abs=1e-5), k


@pytest.mark.parametrize("name", TRIALS)
def test_pig_script_reproduces_nexus(pig, name):
    t = trial(name)
    # The motion files' own PROCESSING copies of the four foot offsets are not the ones Nexus
    # applied to them; the values measured on the matching static trial are, so they are passed
    # with params= (which overrides the trial's subject values). Everything else (leg lengths,
    # widths, inter-ASIS distance) comes from the trial's own PROCESSING group.
    params = dict(flat_foot(name), **offsets(pig, name))
    r = mt.run(pig, t, params=params)
    assert not r.reports
    m, out = t.markers, t.outputs
    worst = {}
    for S in "LR":
        for mine, theirs in (("HJC", "FEP"), ("KJC", "FEO"), ("AJC", "TIO")):
            err = np.abs(r.position(S + mine) - m[S + theirs]).max()
            worst[S + mine] = err
            assert err < 0.01, (S + mine, err)
        for j in ("Hip", "Knee"):
            err = np.abs(wrap(r.angles(f"{S}{j}Angles") - out[f"{S}{j}AnglesV"])).max()
            worst[S + j] = err
            assert err < 0.01, (S + j, err)
        # A calibration (standing) trial: Nexus writes the ankle angles of the static foot,
        # the one the offsets are measured against (heel to toe, levelled when FlatFoot is on),
        # so that is the output compared there; a motion trial uses the corrected dynamic foot.
        ankle = "AnkleAnglesStatic" if "Calibration" in name else "AnkleAngles"
        err = np.abs(wrap(r.angles(S + ankle) - out[S + "AnkleAnglesV"])).max()
        worst[S + "Ankle"] = err
        assert err < 0.1, (S + ankle, err)
    print(f"\n{name}: max |error| " + ", ".join(f"{k} {v:.5f}" for k, v in worst.items())
          + " (mm for joint centres, degrees for angles)")


def test_pig_script_handles_a_sacrum_marker(pig):
    """A trial with SACR instead of the PSIS pair runs unchanged (the unless=SACR line)."""
    t = trial("PiG_Motion3_FF")
    mk = {k: v for k, v in t.markers.items() if k not in ("LPSI", "RPSI")}
    mk["SACR"] = (t.markers["LPSI"] + t.markers["RPSI"]) / 2
    t2 = mt.Trial.from_arrays(mk, rate=t.rate, units=t.units)
    t2.subject = dict(t.subject)
    a = mt.run(pig, t, params=offsets(pig, "PiG_Motion3_FF"))
    b = mt.run(pig, t2, params=offsets(pig, "PiG_Motion3_FF"))
    np.testing.assert_allclose(b.angles("LHipAngles"), a.angles("LHipAngles"), atol=1e-9)


# ------------------------------------------------------------------ the chapter's method

def knee_flexion_stats(script, motion, params):
    r = mt.run(script, motion, params=params)
    stats = {}
    for S in "LR":
        mine = r.angles(S + "KneeFlexion")[:, 0]
        theirs = motion.outputs[S + "KneeAnglesV"][:, 0]
        stats[S] = (float(np.corrcoef(mine, theirs)[0, 1]), float(np.sqrt(np.mean((mine - theirs) ** 2))),
                    float(np.mean(mine - theirs)))
    return stats


def literal(script):
    """The chapter's pass 2 as printed in 13.5.4: bones turned by the hip-knee-ankle plane.

    (The printed shank line aims z at the hip with Z-; that only turns the shank frame half a
    turn about its own long axis, which leaves flexion alone, so z+ is used on both lines.)
    """
    text = script.text
    for s in "rl":
        text = text.replace(f"orient {s}hips {s}knee y- {s}klat x+", f"orient {s}hips {s}knee y- {s}ankle z+")
        text = text.replace(f"orient {s}knee {s}ankle y- {s}alat x+", f"orient {s}knee {s}ankle y- {s}hips z+")
    assert text != script.text
    return mt.parse_script(text, source="chapter_literal")


def test_chapter_script_uses_only_the_building_blocks(chapter):
    assert {c.kind for c in chapter.commands} <= {"position", "move", "orient", "rotate", "copy"}
    assert list(chapter.passes) == ["1", "2"]
    assert [j.name for j in chapter.joints if j.parent is None] == ["root"]


def test_chapter_method_knee_flexion(chapter):
    static = trial("PiG_Calibration3_FF")
    params = measure_pig_static(chapter, static)
    print("\nparameters measured on PiG_Calibration3_FF:",
          ", ".join(f"{k} {v:.1f}" for k, v in params.items()))
    for name in ("PiG_Motion3_FF", "PiG_Motion3_noFF"):
        for label, script in (("chapter_on_pig_markers", chapter), ("literal pass 2", literal(chapter))):
            stats = knee_flexion_stats(script, trial(name), params)
            print(f"{name} {label}: " + "; ".join(
                f"{S} knee flexion r={c:.4f} RMS={rms:.2f} deg (mean diff {b:+.2f})" for S, (c, rms, b) in stats.items()))
            for S, (c, rms, _) in stats.items():
                assert c >= 0.98 and rms <= 5.0, (name, label, S, c, rms)


def test_literal_pass_2_flips_on_the_hyperextended_static_knee(chapter):
    """13.5.3's straight-leg singularity in real data.

    In the standing trial the left knee is slightly hyperextended (Nexus: about -7 deg). The
    hip-knee-ankle plane then lies the other way round, the literal pass 2 turns the bones
    over, and reports +7 deg: it measures the angle between thigh and shank without its sign.
    The lateral direction taken from the wand markers keeps the sign.
    """
    static = trial("PiG_Calibration3_FF")
    params = measure_pig_static(chapter, static)
    theirs = static.outputs["LKneeAnglesV"][:, 0]
    assert theirs.mean() < -5
    lit = mt.run(literal(chapter), static, params=params).angles("LKneeFlexion")[:, 0]
    ours = mt.run(chapter, static, params=params).angles("LKneeFlexion")[:, 0]
    print(f"\nstanding trial, left knee: Nexus {theirs.mean():+.1f}, chapter_on_pig_markers "
          f"{ours.mean():+.1f}, literal pass 2 {lit.mean():+.1f} deg")
    assert np.all(np.sign(lit) == -np.sign(theirs))
    assert np.abs(ours - theirs).max() < 3.0
